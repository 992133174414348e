"""The representation study's blocks of paper.md: the learner-by-representation table, zero-shot and in
interpolation, beside how far the unseen pair lies in each representation's train distribution; and every
preregistered hypothesis and mark (docs/preregistration.md) with the intervals it rests on
(`curgen.analysis.representation`)."""

from __future__ import annotations

from pathlib import Path

from curgen import catalog
from curgen.analysis import representation as study
from curgen.analysis.stats import verdict
from curgen.report.format import comparison_text, estimate_ci
from curgen.results import MissingResults, load


def _cell(rows, teacher: str, test: str) -> str:
    r = study.ratio(rows, teacher, test)
    return f"{estimate_ci(r)}: {verdict(r)}"


def representation_table(results: Path) -> str:
    """Per representation (rows) and learner (columns): the teacher's zero-shot ratio to target-only on the 625
    unseen TL>BR targets and its interpolation ratio over the last 500 episodes, 95% CI over the study's seeds, with
    the verdict; and the shares of the unseen pair's target vectors equal to a train target's and within the train
    vectors' typical spacing of one (in-distribution.csv)."""
    rows = load(results, "representation")
    coverage = load(results, "in-distribution").set_index("representation")
    learners = tuple(catalog.LEARNERS)
    seeds = sorted(rows["seed"].unique())
    head = (["representation", "handed", "unseen targets equal to a train target / within its spacing"]
            + [f"`{lr}` zero-shot" for lr in learners] + [f"`{lr}` interpolation" for lr in learners])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for shown, handed in catalog.REPRESENTED.items():
        c = coverage.loc[shown]
        cells = [f"`{shown}`", " + ".join(handed) or "nothing", f"{c['equal']:.0%} / {c['near']:.0%}"]
        cells += [_cell(rows, study.name(lr, shown), test) for test in study.TESTS for lr in learners]
        lines.append("| " + " | ".join(cells) + " |")
    natural = f"{_cell(rows, 'natural', 'zero-shot')} zero-shot, {_cell(rows, 'natural', 'interpolation')} in " \
              f"interpolation"
    lines += ["", f"Seeds {seeds[0]}..{seeds[-1]}, goal-reward reading. Each cell: the teacher "
                  "`learner@representation` (followed by what it is handed), its cost over its paired target-only "
                  "cost [95% CI over seeds]: verdict by the interval rule. The natural curriculum on the same "
                  f"seeds and targets: {natural}."]
    return "\n".join(lines)


def representation_natural_table(results: Path) -> str:
    """Each teacher of the study against the natural curriculum zero-shot, on the same seeds and targets: the ratio
    of their ratios to target-only [95% CI], the seeds on which the teacher is the cheaper, the word by the
    interval rule."""
    rows = load(results, "representation")
    learners = tuple(catalog.LEARNERS)
    lines = ["| representation | " + " | ".join(f"`{lr}` / natural, zero-shot" for lr in learners) + " |",
             "|---|" + "---|" * len(learners)]
    for shown in catalog.REPRESENTED:
        cells = [comparison_text(study.versus(rows, study.name(lr, shown), "natural", "zero-shot"))
                 for lr in learners]
        lines.append(f"| `{shown}` | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def hypotheses_table(results: Path) -> str:
    """Every hypothesis and mark of docs/preregistration.md, in its order, with its outcome and the intervals."""
    rows = load(results, "representation")
    original = {experiment: load(results, experiment) for experiment in ("zero-shot", "teachers")}
    try:
        search = load(results, "search")
    except MissingResults:
        search = None
    lines = ["| | preregistered | outcome | on seeds " + "..".join(map(str, (rows["seed"].min(), rows["seed"].max())))
             + " |", "|---|---|---|---|"]
    for j in study.judged(rows, original, search):
        lines.append(f"| {j.label} | {j.claim} | {j.outcome} | {j.evidence} |")
    return "\n".join(lines)
