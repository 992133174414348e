"""The tables of paper.md, each ``name_table(results) -> str`` (markdown) computed from the CSVs in ``results``
alone; `curgen.report.blocks` registers them. The tables arrange and write; every number and rule is the
analysis's: which rows a number is taken on `curgen.analysis.selection`'s, the search's limits
`curgen.analysis.limits`', the marks, the closest teachers and the ablation's best `curgen.analysis.marks`', the
headline's rows `curgen.analysis.headline`'s; how a number is written is `curgen.report.format`'s. What those rules
know of the built-in teachers they are handed here (`ROSTER`), from `curgen.teachers`; what each teacher of a
study is handed, the tables read from its run's manifest (`curgen.analysis.added.priors`), and a teacher of one's
own joins the teachers study's table by `curgen.analysis.added.joined`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from datetime import datetime
from pathlib import Path

import pandas as pd

from curgen.analysis import composition, headline, limits
from curgen.analysis.added import Priors, joined, priors
from curgen.analysis.labels import seeds_text
from curgen.analysis.marks import (
    MARKS,
    Held,
    Roster,
    best_variant,
    judged_marks,
    study_rows,
    variant_means,
)
from curgen.analysis.selection import (
    ablation_runs,
    crossing,
    last_episodes,
    mean_steps,
    measured,
    natural_by_relation,
    on_seeds,
    paired_comparison,
    paired_means,
    paired_ratio,
    ratio_rows,
    shorter_run,
    summed_baseline_steps,
    summed_comparison,
    summed_ratio,
    sweep_parts,
    verdict_limit,
)
from curgen.analysis.stats import verdict
from curgen.catalog import BY_NAME
from curgen.config import RunConfig
from curgen.report.format import (
    CROSSING_HEADER,
    ci,
    comparison_text,
    crossing_cell,
    crossing_text,
    curricula_text,
    estimate_ci,
    share_text,
)
from curgen.results import load
from curgen.studies.experiments import EXPERIMENTS, NEW_TEACHERS
from curgen.teachers import FIXED, FORMS, HANDED, REGISTRY
from curgen.world.gridworld import RELATIONS

ROSTER = Roster(tuple(REGISTRY), HANDED, frozenset(FIXED), frozenset(t for name in NEW_TEACHERS for t in FORMS[name]))
"""What the analysis's rules know of the built-in teachers (`curgen.analysis.marks.Roster`), from their registry."""


def in_registry_order(names) -> list[str]:
    """The distinct teacher names of a results column, in the order of `curgen.teachers.REGISTRY` (the paper's
    teacher, its variants, the new teachers, then the fixed curricula); a user's own teachers after them."""
    return ROSTER.in_order(names)


def _paired(part: pd.DataFrame) -> tuple[str, str, str]:
    """Mean cost, mean paired target-only cost and their ratio, each with its 95% CI over seeds (`paired_means`),
    as text."""
    cost, baseline, r = paired_means(part)
    return ci(cost), ci(baseline), ci(r, digits=3)


def baseline_table(results: Path) -> str:
    """Mean target-only cost by reading and room relation, 95% CI over seeds."""
    df = load(results, "baseline", "baseline")
    lines = ["| reading | relation | tasks | seeds | mean steps [95% CI] | capped |", "|---|---|---|---|---|---|"]
    for reading in df["reading"].unique():
        part = df[df["reading"] == reading]
        for rel in RELATIONS:
            sub = part[part["relation"] == rel]
            steps, n_seeds = mean_steps(sub)
            lines.append(f"| {reading} | {rel} | {sub['task'].nunique()} | {n_seeds} | "
                         f"{ci(steps)} | {int(sub['capped'].sum())} |")
    return "\n".join(lines)


def claims_table(results: Path) -> str:
    """The paper's two claims, per reading: crossing episode, ratio to target-only, verdict."""
    lines = [f"| claim | reading | seeds | episodes | {CROSSING_HEADER} | teacher / target-only, "
             "last 500 episodes [95% CI] | verdict | share of the limit's saving |",
             "|---|---|---|---|---|---|---|---|"]
    for experiment in ("interpolation", "extrapolation"):
        df = load(results, experiment)
        for reading in df["reading"].unique():
            part = df[df["reading"] == reading]
            on = measured(part, experiment)
            c = crossing(on)
            r = paired_ratio(last_episodes(part, experiment))
            held = verdict(r, c, verdict_limit(part, experiment))
            lines.append(f"| {experiment} | {reading} | {part['seed'].nunique()} | {part['episode'].nunique()} | "
                         f"{crossing_cell(c, on)} | {ci(r, digits=3)} | {held} | "
                         f"{_share(results, reading, experiment, last_episodes(part, experiment))} |")
    return "\n".join(lines)


def natural_table(results: Path) -> str:
    """The hand-designed curriculum against target-only on the same tasks and paired seeds."""
    lines = ["| reading | relation | tasks | target-only steps [95% CI] | natural curriculum steps [95% CI] | "
             "natural / target-only [95% CI] |", "|---|---|---|---|---|---|"]
    for reading, rel, part in natural_by_relation(load(results, "natural")):
        cost, baseline, r = _paired(part)
        lines.append(f"| {reading} | {rel} | {part['task'].nunique()} | {baseline} | {cost} | {r} |")
    return "\n".join(lines)


def curricula_table(results: Path, top: int = 3) -> str:
    """The most frequent learned curricula by room relation over the last 500 episodes of interpolation."""
    df = load(results, "interpolation")
    lines = ["| reading | relation | most frequent curricula, last 500 episodes (share) | mean sources | "
             "teacher / target-only [95% CI] |", "|---|---|---|---|---|"]
    for reading in df["reading"].unique():
        part = last_episodes(df[df["reading"] == reading], "interpolation")
        for rel in RELATIONS:
            sub = part[part["relation"] == rel]
            listed = curricula_text(composition.shares(sub["curriculum"], top))
            lines.append(f"| {reading} | {rel} | {listed} | {sub['n_sources'].mean():.2f} | "
                         f"{ci(paired_ratio(sub), digits=3)} |")
    return "\n".join(lines)


def _share(results: Path, reading: str, experiment: str, rows: pd.DataFrame, limit: str = limits.YARDSTICK) -> str:
    """The share of the attainable saving under ``limit`` of a curriculum measured by ``rows`` (its last 500
    episodes, or its frozen episodes) on ``experiment``'s targets (`limits.scope_of` the run), on the limit's own
    population of targets (`limits.judge`, `format.share_text`); '-' without a search study of the reading."""
    search = limits.load_optional(results)
    if search is None or not (search["reading"] == reading).any():
        return "-"
    return share_text(limits.judge(rows, search, reading, limits.scope_of(experiment), limit))


def _comparison_row(results: Path, experiment: str, reading: str, teacher: str, part: pd.DataFrame) -> str:
    """One row of a comparison table: seeds, crossing episode and ratio over the last 500 episodes (of the test
    phase, for extrapolation), the mean number of sources there, and the share of the attainable saving."""
    on = measured(part, experiment)
    c = crossing(on)
    last = last_episodes(part, experiment)
    r = paired_ratio(last)
    return (f"| {experiment} | {reading} | {teacher} | {part['seed'].nunique()} | {crossing_cell(c, on)} | "
            f"{ci(r, digits=3)} | {last['n_sources'].mean():.2f} | "
            f"{_share(results, reading, experiment, last, ROSTER.yardstick(teacher))} |")


def ablation_table(results: Path) -> str:
    """Every teacher variant against target-only, on the ablation's seeds; the paper's teacher is the main
    runs restricted to the same seeds."""
    ablation = load(results, "ablation")
    lines = [f"| experiment | reading | teacher | seeds | {CROSSING_HEADER} | teacher / target-only, "
             "last 500 episodes [95% CI] | mean sources | share of the limit's saving |",
             "|---|---|---|---|---|---|---|---|"]
    for experiment in ("interpolation", "extrapolation"):
        both = ablation_runs(load(results, experiment), ablation, experiment)
        for reading in both["reading"].unique():
            for teacher in in_registry_order(both["teacher"]):
                part = both[(both["reading"] == reading) & (both["teacher"] == teacher)]
                lines.append(_comparison_row(results, experiment, reading, teacher, part))
    return "\n".join(lines)


def baselines_table(results: Path) -> str:
    """The paper's teacher beside the natural, random and goal-blind curricula on the same targets and paired
    student seeds (goal-blind from the ablation's seeds), each set against the paper's teacher on its seeds
    (`paired_comparison`)."""
    frames = [load(results, e) for e in ("interpolation", "extrapolation", "natural", "random")]
    ablation = load(results, "ablation")
    frames.append(ablation[ablation["teacher"] == "goal-blind"])
    df = pd.concat(frames, ignore_index=True)
    lines = [f"| experiment | reading | curriculum | seeds | {CROSSING_HEADER} | curriculum / target-only, "
             "last 500 episodes [95% CI] | mean sources | share of the limit's saving | against the paper's DQN, "
             "same seeds [95% CI] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for experiment in ("interpolation", "extrapolation"):
        for reading in df["reading"].unique():
            at = df[(df["experiment"] == experiment) & (df["reading"] == reading)]
            paper = at[at["teacher"] == "paper"]
            for teacher in in_registry_order(at["teacher"]):
                part = at[at["teacher"] == teacher]
                against = None if teacher == "paper" or paper.empty else paired_comparison(
                    last_episodes(part, experiment), last_episodes(on_seeds(paper, part), experiment))
                lines.append(f"{_comparison_row(results, experiment, reading, teacher, part)} "
                             f"{comparison_text(against)} |")
    return "\n".join(lines)


def long_run_table(results: Path) -> str:
    """The best ablation variant on interpolation: its longer run beside its 2000-episode run (same seeds), with
    the interpolation claim's verdict."""
    long = load(results, "long-run")
    ablation = load(results, "ablation")
    short = shorter_run(long, ablation)
    lines = ["| reading | teacher | episodes | seeds | crossing episode [95% CI] | teacher / target-only, last 500 "
             "episodes [95% CI] | mean sources | verdict | share of the limit's saving |",
             "|---|---|---|---|---|---|---|---|---|"]

    means = variant_means(ablation)
    best = best_variant(means)
    for reading in long["reading"].unique():
        # Both rows are runs of interpolation (the long run is the same run made longer): its claim's limit.
        for part in (short[short["reading"] == reading], long[long["reading"] == reading]):
            if part.empty:
                continue
            last = last_episodes(part, "interpolation")
            c, r = crossing(part), paired_ratio(last)
            lines.append(f"| {reading} | {part['teacher'].iloc[0]} | {part['episode'].nunique():,} | "
                         f"{part['seed'].nunique()} | {crossing_cell(c, part)} | {ci(r, digits=3)} | "
                         f"{last['n_sources'].mean():.2f} | {verdict(r, c, verdict_limit(part, 'interpolation'))} | "
                         f"{_share(results, reading, 'long-run', last)} |")
    ranking = ", ".join(f"{t} {m:.3f}" for t, m in sorted(means.items(), key=lambda item: item[1]))
    lines.append(f"\nAblation variants by their ratio averaged over the four (run, reading) cells of the ablation "
                 f"table: {ranking}. Best: {best}; the long run's: {', '.join(long['teacher'].unique())}.")
    return "\n".join(lines)


def sensitivity_table(results: Path) -> str:
    """Curriculum cost / paired target-only cost against the goal reward R: the natural and random curricula on
    every task of the sweep, the best teacher variant over the last 500 episodes of interpolation; and the
    episodes in which the student hit its step cap, whose costs are lower bounds."""
    df = load(results, "sensitivity")
    lines = ["| R | curriculum | seeds | target-only steps, mean | curriculum / target-only: all tasks [95% CI] | "
             "same rooms | adjacent rooms | diagonal rooms | capped episodes: curriculum, target-only |",
             "|---|---|---|---|---|---|---|---|---|"]
    for teacher, reward, sums in sweep_parts(df):
        cells = [f"{summed_baseline_steps(sums):,.0f}", ci(summed_ratio(sums), digits=3)]
        cells += [f"{summed_ratio(sums[sums['relation'] == rel]).estimate:.3f}" for rel in RELATIONS]
        cells.append(f"{int(sums['capped'].sum())}, {int(sums['baseline_capped'].sum())}")
        lines.append(f"| {reward:g} | {teacher} | {sums['seed'].nunique()} | {' | '.join(cells)} |")
    return "\n".join(lines)


def composition_table(results: Path) -> str:
    """What each curriculum is made of on interpolation, by reading and room relation: curriculum length and
    target-first share early and late in training, and the late sources by kind (curgen.analysis.composition)."""
    table = composition.summary(composition.load(results)).set_index(["reading", "teacher", "relation", "span"])
    lines = [f"| reading | curriculum | relation | mean sources, first {composition.EARLY} \u2192 last "
             f"{composition.LATE} episodes | target first | late sources: on path | off path | dynamic | "
             "late static sources on path (chance) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for reading, teacher, relation in dict.fromkeys(key[:3] for key in table.index):
        early, late = (table.loc[(reading, teacher, relation, w)] for w in composition.SPANS)
        lines.append(f"| {reading} | {teacher} | {relation} | {early['mean_sources']:.2f} \u2192 "
                     f"{late['mean_sources']:.2f} | {early['target_first']:.0%} \u2192 {late['target_first']:.0%} | "
                     f"{late['on_path']:.0%} | {late['off_path']:.0%} | {late['dynamic']:.0%} | "
                     f"{composition.static_on_path(late['on_path'], late['off_path']):.0%} "
                     f"({composition.on_path_chance(relation):.0%}) |")
    return "\n".join(lines)


def zero_shot_table(results: Path) -> str:
    """The paper's frozen teachers, random and natural curricula on the test tasks (zero-shot.csv, the main runs'
    seeds), against target-only on the same tasks and paired student seeds, with the verdict of "the curriculum
    is cheaper than target-only" (`verdict`). The teachers study's frozen teachers are in `teachers_table`."""
    df = measured(load(results, "zero-shot"), "zero-shot")
    lines = ["| reading | curriculum | tasks | seeds | steps [95% CI] | target-only steps [95% CI] | "
             "curriculum / target-only [95% CI] | mean sources | verdict | share of the limit's saving |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for reading in df["reading"].unique():
        for teacher in in_registry_order(df["teacher"]):
            part = df[(df["reading"] == reading) & (df["teacher"] == teacher)]
            cost, baseline, r = _paired(part)
            lines.append(f"| {reading} | {teacher} | {part['task'].nunique()} | {part['seed'].nunique()} | "
                         f"{cost} | {baseline} | {r} | {part['n_sources'].mean():.2f} | "
                         f"{verdict(paired_ratio(part), None, None)} | "
                         f"{_share(results, reading, 'zero-shot', part, ROSTER.yardstick(teacher))} |")
    return "\n".join(lines)


def shares_table(results: Path) -> str:
    """The summary of the search study's limits: per reading, what the paper's teacher and the natural
    curriculum cost against target-only on the paper's two runs, the per-task limit and the rooms-level reference
    at the CMDP's cap for their targets, and the share of each one's saving they attain, on its population of
    targets (`_share`)."""
    frames = [load(results, e) for e in ("interpolation", "extrapolation")]
    natural = load(results, "natural")
    lines = ["| reading | curriculum | run | curriculum / target-only, last 500 episodes [95% CI] | "
             "per-task limit at the cap [95% CI] | share of its saving [95% CI] | "
             "rooms-level reference at the cap [95% CI] | share of its saving [95% CI] |",
             "|---|---|---|---|---|---|---|---|"]
    for reading in frames[0]["reading"].unique():
        for name, rows in (("paper", pd.concat(frames)), ("natural", natural)):
            for experiment in ("interpolation", "extrapolation"):
                part = rows[(rows["experiment"] == experiment) & (rows["reading"] == reading)]
                last = last_episodes(part, experiment)
                cells = []
                for limit in (limits.YARDSTICK, limits.ROOMS_REFERENCE):
                    found = limits.search_limits(results, limit).get((reading, limits.scope_of(experiment)))
                    cells += ["-" if found is None else ci(found, digits=3),
                              _share(results, reading, experiment, last, limit)]
                lines.append(f"| {reading} | {name} | {experiment} | {ci(paired_ratio(last), digits=3)} | "
                             f"{' | '.join(cells)} |")
    return "\n".join(lines)


def handed_text(teacher: str, handed: Mapping[str, Priors] = HANDED) -> str:
    """What a teacher's inputs encode beyond the CMDP's observation, the rooms and the source tasks, as a cell:
    'nothing', or its priors joined by ' + '; 'not stated' where ``handed`` (teacher -> its priors, or None where
    its author did not say; default the built-in teachers', `curgen.teachers.HANDED`) has no word for it, as for a
    teacher loaded from a file of its own that declares nothing: such a teacher is never taken for blind."""
    priors = handed.get(teacher)
    if priors is None:
        return "not stated"
    return " + ".join(priors) or "nothing"


def teachers_table(results: Path, added: Path | None = None) -> str:
    """The teachers study (teachers.csv alone: every learned teacher in each of its forms, the paper's teacher and
    its tuned variant, and the natural curriculum, on the study's own seeds), per reading and test: what each is
    handed (as its run's manifest records it, `curgen.analysis.added.priors`), crossing, ratio to target-only
    (last 500 episodes; extrapolation: of the test phase; zero-shot: every unseen test task, frozen), verdict,
    share of the attainable saving at the CMDP's cap on the limit's targets (`_share`); the marks are the marks
    table's (`marks_table`), one set for the whole report. ``added``: a results folder whose teachers.csv holds
    teachers of one's own run alone on the study's seeds, each one more row after the study's, checked to pair with
    it first (`curgen.analysis.added.joined`, ValueError where they do not)."""
    study = joined(results, added)
    lines = [f"| reading | test | curriculum | handed | seeds | {CROSSING_HEADER} | "
             "curriculum / target-only [95% CI] | verdict | against natural, same seeds [95% CI] | "
             "share of the limit's saving [95% CI] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for row in study_rows(study.rows, limits.load_optional(results), ROSTER):
        lines.append(f"| {row.reading} | {row.run} | {row.teacher} | {handed_text(row.teacher, study.handed)} | "
                     f"{row.seeds} | {crossing_cell(row.crossing, row.measured)} | {ci(row.ratio, digits=3)} | "
                     f"{row.verdict} | {comparison_text(row.against_natural)} | "
                     f"{'-' if row.judgement is None else share_text(row.judgement)} |")
    return "\n".join(lines)


def yardsticks_table(results: Path) -> str:
    """The teachers study against both yardsticks of the search, each on its own population of targets
    (`limits.judge`): per reading, run and curriculum, its ratio to target-only on the limit's targets, the
    limit's ratio and the share of its saving, for the per-task limit at the cap (every learned teacher's) and
    for the rooms-level reference (a fixed curriculum's). '-' without a search study of the reading."""
    search = limits.load_optional(results)
    df = load(results, "teachers")
    lines = ["| reading | test | curriculum | on the per-task limit's targets: curriculum / target-only [95% CI] | "
             "per-task limit [95% CI] | share of its saving [95% CI] | on the rooms-level reference's targets | "
             "rooms-level reference [95% CI] | share of its saving [95% CI] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for reading in df["reading"].unique():
        if search is None or not (search["reading"] == reading).any():
            continue
        for run in ("interpolation", "extrapolation", "zero-shot"):
            at = df[(df["reading"] == reading) & (df["experiment"] == run)]
            for teacher in in_registry_order(at["teacher"]):
                rows = ratio_rows(at[at["teacher"] == teacher], run)
                cells = []
                for limit in (limits.YARDSTICK, limits.ROOMS_REFERENCE):
                    judged = limits.judge(rows, search, reading, limits.scope_of(run), limit)
                    cells += [ci(judged.ratio, digits=3), ci(judged.limit, digits=3), share_text(judged)]
                lines.append(f"| {reading} | {run} | {teacher} | {' | '.join(cells)} |")
    return "\n".join(lines) + ("\n\nThe per-task limit is measured on the beam's tasks, the rooms-level reference on "
                               "every sampled task; a run on the test pair is restricted to the limit's tasks, a "
                               "run over every task reweighted to its room pairs' shares (`curgen.analysis.limits."
                               "judge`). No share is given where the limit saves under "
                               f"{limits.MIN_SAVING:.0%} of target-only's cost.")


def _generalization_limits(results: Path, reading: str) -> str:
    """The search's limits' ratios on the test pair, as text under the generalization table: what the curve is
    measured against ('' without search.csv)."""
    found = [f"{text} {ci(limits.search_limits(results, name)[(reading, 'test')], digits=3)}"
             for name, text in (("rooms-cap", "one curriculum per room pair"),
                                ("per-task-cap", "one curriculum per task"))
             if (reading, "test") in limits.search_limits(results, name)]
    return "; ".join(found)


def generalization_table(results: Path) -> str:
    """The generalization curve (generalization.csv): per reading, each learned teacher's zero-shot ratio to
    target-only on the unseen test tasks after each train phase length, with its 95% CI over seeds; then the
    natural curriculum on the same tasks and seeds, and the search's limits on the test pair (at most 5 sources)."""
    df = load(results, "generalization")
    out = []
    for reading in df["reading"].unique():
        at = df[df["reading"] == reading]
        lengths = sorted(int(n) for n in at["train_episodes"].unique() if n > 0)
        lines = [f"| reading | teacher | handed | seeds | {' | '.join(f'after {n} train episodes' for n in lengths)} |",
                 "|---|---|---|---|" + "---|" * len(lengths)]
        learned = at[at["train_episodes"] > 0]
        handed = priors(results, "generalization", learned["teacher"])
        for teacher in in_registry_order(learned["teacher"]):
            part = learned[learned["teacher"] == teacher]
            cells = [ci(summed_ratio(part[part["train_episodes"] == n]), digits=3) for n in lengths]
            lines.append(f"| {reading} | {teacher} | {handed_text(teacher, handed)} | {part['seed'].nunique()} | "
                         f"{' | '.join(cells)} |")
        fixed = at[at["train_episodes"] == 0]
        references = [f"{t} curriculum (not learned) {ci(summed_ratio(fixed[fixed['teacher'] == t]), digits=3)}"
                      for t in in_registry_order(fixed["teacher"])]
        search = _generalization_limits(results, reading)
        out.append("\n".join(lines) + f"\n\nOn the same tasks and seeds ({reading}): {'; '.join(references)}. "
                   + (f"Limits on the test pair, at most 5 sources (search.csv): {search}." if search else ""))
    return "\n\n".join(out)


def generalization_natural_table(results: Path) -> str:
    """The generalization curve against the natural curriculum (generalization.csv): per reading, each learned
    teacher after each train phase length over the natural curriculum on the same tasks and seeds, the ratio of
    their ratios to target-only [95% CI], the seeds on which the teacher is the cheaper, and the interval's word."""
    df = load(results, "generalization")
    out = []
    for reading in df["reading"].unique():
        at = df[df["reading"] == reading]
        lengths = sorted(int(n) for n in at["train_episodes"].unique() if n > 0)
        natural = at[(at["train_episodes"] == 0) & (at["teacher"] == "natural")]
        if natural.empty:
            continue
        learned = at[at["train_episodes"] > 0]
        lines = [f"| reading | teacher | handed | {' | '.join(f'after {n} train episodes' for n in lengths)} |",
                 "|---|---|---|" + "---|" * len(lengths)]
        handed = priors(results, "generalization", learned["teacher"])
        for teacher in in_registry_order(learned["teacher"]):
            part = learned[learned["teacher"] == teacher]
            cells = [comparison_text(summed_comparison(part[part["train_episodes"] == n], natural)) for n in lengths]
            lines.append(f"| {reading} | {teacher} | {handed_text(teacher, handed)} | {' | '.join(cells)} |")
        out.append("\n".join(lines))
    return "\n\n".join(out)


def marks_table(results: Path) -> str:
    """Each mark of `marks.MARKS`, for the closest teacher (the lowest ratio) of each group of `marks.MARK_GROUPS`
    (`marks.judged_marks`): what it asks, the teacher, what it is handed, its measurement, and whether the mark is
    met, missed or inconclusive by the interval rule. Zero-shot after 200 train episodes and interpolation come
    from the teachers study (teachers.csv, its seeds; the natural curriculum on the same seeds); zero-shot after
    the longest train phase from the generalization curve (generalization.csv, its seeds)."""
    lines = ["| reading | mark | judged for | closest teacher | handed | seeds | measured [95% CI] | judged |",
             "|---|---|---|---|---|---|---|---|"]
    for found in judged_marks(results, ROSTER):
        if found.mark == "zero-shot-200":
            text = (f"zero-shot after 200 train episodes: at most {MARKS['zero-shot-200']:.2f}, and cheaper than the "
                    "natural curriculum on the same seeds")
            measured_text = f"{ci(found.ratio, digits=3)}; against natural {comparison_text(found.versus)}"
        elif found.mark == "zero-shot-longest":
            text = f"zero-shot after {found.longest} train episodes: at most {MARKS['zero-shot-longest']:.2f}"
            measured_text = ci(found.ratio, digits=3)
        elif found.mark == "interpolation":
            highest, latest = MARKS["interpolation"]
            text = (f"interpolation: at most {highest:.2f} over the last 500 episodes, below target-only for good by "
                    f"episode {latest}")
            measured_text = f"{ci(found.ratio, digits=3)}, crossing {crossing_text(found.crossing)}"
        else:
            text, measured_text = "interpolation: an interval wholly below 1", ci(found.ratio, digits=3)
        lines.append(f"| {found.reading} | {text} | {found.group} | {found.teacher} | {handed_text(found.teacher)} | "
                     f"{found.seeds} | {measured_text} | {found.judged} |")
    return "\n".join(lines) + ("\n\nJudged: 'met' where the interval lies wholly at or below the mark (and the "
                               "crossing's interval by its episode), 'missed' where it lies wholly above, "
                               "'inconclusive' where it straddles.")


HEADLINE_LIMITS = {"rooms-cap": "limit: one curriculum per room pair, at most 5 sources",
                   "per-task-cap": "limit: one curriculum per task, at most 5 sources (the tasks its beam search "
                                   "sampled)"}
"""The search's limits the headline lists (`curgen.analysis.headline.LIMITS`) -> their row labels."""


def _headline_label(row: headline.Row) -> tuple[str, str]:
    """A headline row's (label, seeds) cells: the curriculum, what it is handed, and whose seeds (the fresh seeds
    of its goal-reward zero-shot cells first, where the rerun gave them, `headline.FRESH`)."""
    seeds = f"{seeds_text(row.seeds)} ({row.where})"
    if row.fresh:
        seeds = f"zero-shot: {seeds_text(row.fresh)} (fresh); the rest: {seeds}"
    if row.kind == "paper":
        return f"the paper's DQN, `paper` (handed {handed_text('paper')})", seeds
    if row.kind == "pick":
        return f"{row.title}: `{row.name}` (handed {handed_text(row.name)})", seeds
    if row.kind == "natural":
        return f"natural curriculum (handed {handed_text('natural')}; not learned)", seeds
    return HEADLINE_LIMITS[row.name], seeds


def headline_table(results: Path) -> str:
    """The first screen of paper.md: per curriculum of `curgen.analysis.headline.headline`, its ratio to
    target-only [95% CI] and verdict on interpolation (last 500 episodes), extrapolation (last 500 test episodes)
    and zero-shot (every unseen test task, frozen) under the goal-reward reading, its zero-shot ratio to the
    natural curriculum on the same seeds and tasks, and its three verdicts under the literal reading (every run's
    comparison with the natural curriculum: `versus_natural_table`)."""
    runs = headline.RUNS

    def cell(found: Held) -> str:
        return "-" if found is None else f"{ci(found[0], digits=3)}: {found[1]}"

    lines = ["| goal-reward reading: curriculum | seeds | interpolation, last 500 episodes: curriculum / "
             "target-only [95% CI]: verdict | extrapolation, last 500 test episodes | zero-shot, every unseen test "
             "task | zero-shot against natural, same seeds and tasks: ratio [95% CI], seeds on which it is cheaper "
             "| literal reading, same curricula: verdicts (interpolation / extrapolation / zero-shot) |",
             "|---|---|---|---|---|---|---|"]
    for row in headline.headline(results, ROSTER):
        label, seeds = _headline_label(row)
        goal = row.cells.get("goal-reward", dict.fromkeys(runs))
        literal = row.cells.get("literal")
        verdicts = "-" if literal is None else " / ".join("-" if literal[run] is None else literal[run][1]
                                                         for run in runs)
        against = row.natural.get("goal-reward", {}).get("zero-shot")
        lines.append(f"| {label} | {seeds} | {' | '.join(cell(goal[run]) for run in runs)} | "
                     f"{comparison_text(against)} | {verdicts} |")
    return "\n".join(lines) + (
        "\n\nVerdict: of \"cheaper than target-only\", holding when the interval lies wholly below 1 and "
        "inconclusive where it reaches 1; interpolation also asks a curriculum that learns for a crossing whose "
        "interval lies by episode 600, and judges one that does not (the natural curriculum, a limit: no learning "
        "curve) by its ratio alone. Handed: what the teacher's inputs encode beyond the CMDP's "
        "observation, the room of each cell and the source tasks (the protocol: \"What each teacher is handed\"). "
        "Best: of every learned teacher of the kind in every study that froze teachers on the unseen pair, the "
        "lowest goal-reward zero-shot ratio, each on its own study's seeds (`headline.best_of_kinds`); the "
        "representation study runs no extrapolation and keeps no learning curve for a crossing. A limit's "
        f"interpolation is on all {sum(limits.POPULATION.values())} tasks (the per-task limit on the tasks its "
        "beam search sampled), its extrapolation and "
        f"zero-shot on the test pair {limits.TEST_PAIR} "
        f"({limits.POPULATION[limits.TEST_PAIR]} tasks; the limits on the search's sample of them), each against "
        "the natural curriculum on its own tasks and seeds. Fresh: seeds no design or tuning decision saw, on which "
        "the representation study reran the teachers study's picks zero-shot (preregistered, docs/preregistration.md; "
        "taking the headline's cells from it was decided after its results). Their original zero-shot numbers are "
        "in the teachers study's table and the rerun's hypothesis H6 (Appendix A.8).")


def versus_natural_table(results: Path) -> str:
    """Every curriculum of `curgen.analysis.headline.headline` but the natural one against the natural curriculum
    on the same seeds and tasks, per reading and run: the ratio of their ratios to target-only [95% CI], the seeds
    on which it is the cheaper, and the interval's word (`stats.cheaper`)."""
    lines = ["| curriculum | reading | interpolation, last 500 episodes | extrapolation, last 500 test episodes | "
             "zero-shot, every unseen test task |", "|---|---|---|---|---|"]
    for row in headline.headline(results, ROSTER):
        for reading, against in row.natural.items():
            if any(found is not None for found in against.values()):
                lines.append(f"| {_headline_label(row)[0]} | {reading} | "
                             f"{' | '.join(comparison_text(against[run]) for run in headline.RUNS)} |")
    return "\n".join(lines) + ("\n\nEach cell: the curriculum's ratio to target-only over the natural curriculum's, "
                               "on the same seeds and tasks [95% CI], the seeds on which it is the cheaper, and the "
                               "interval's word: cheaper, costlier or inconclusive. Goal-reward zero-shot, on the "
                               "headline's fresh seeds where it gives them.")


DQN_SETTINGS = ("teacher", "dqn_mc")
"""The RunConfig fields of the DQN teachers' settings (`curgen.config.DQNNetworkConfig` and its ``arithmetic``)."""


def runs_table(results: Path) -> str:
    """The runs behind results/, from manifest.json: command, backend, code, machine, the arithmetic of the DQN
    teachers it ran (`DQNNetworkConfig.arithmetic`, torch's in a manifest from before the field; "-" for a run of
    no such teacher), start, duration, and how many of its units it computed and how many it reused from an earlier,
    interrupted invocation (whose time the duration does not include)."""
    entries = json.loads((Path(results) / "manifest.json").read_text())["experiments"]
    runs: dict[tuple, list[str]] = {}
    units: dict[tuple, list[dict]] = {}
    arithmetic: dict[tuple, set[str]] = {}
    for experiment, entry in entries.items():
        cpu = entry.get("machine", {}).get("cpu_model") or "not recorded"
        key = (entry["command"], entry["backend"], entry["code_version"], cpu, entry["started"], entry["finished"])
        runs.setdefault(key, []).append(experiment)
        units.setdefault(key, []).extend(entry.get("units", []))
        built = EXPERIMENTS[experiment].teachers(RunConfig()) if experiment in EXPERIMENTS else ()
        for field in {BY_NAME[name].settings for name in built if name in BY_NAME} & set(DQN_SETTINGS):
            config = entry.get("config", {}).get(field, {})
            arithmetic.setdefault(key, set()).add(config.get("arithmetic", "torch"))
    lines = ["| experiments | command | backend | code | CPU | DQN arithmetic | started (UTC) | took | "
             "units computed, reused |", "|---|---|---|---|---|---|---|---|---|"]
    for key, experiments in runs.items():
        command, backend, code, cpu, started, finished = key
        took = datetime.fromisoformat(finished) - datetime.fromisoformat(started)
        reused = sum(bool(u.get("reused")) for u in units[key])
        dqn = ", ".join(sorted(arithmetic.get(key, {"-"})))
        lines.append(f"| {', '.join(experiments)} | `{command}` | {backend} | {code} | {cpu} | {dqn} | {started} | "
                     f"{took.total_seconds() / 60:.1f} min | {len(units[key]) - reused}, {reused} |")
    return "\n".join(lines)


def search_table(results: Path) -> str:
    """Per reading and scope, target-only steps and each stage-2 ratio to target-only with its 95% CI: natural,
    rooms-only best (one curriculum per room pair, at most 3 sources), rooms-level best at the cap (at most 5),
    the stage-1 winner, the per-task best (cross-fitted among the stage-1 top k), the stage-1 winner's own stage-1
    estimate (biased low: the winner's curse), and on the test pair the curriculum transferred from the other
    diagonal pairs by symmetry. Then the most frequent best curricula (`search_curricula_table`) and the
    rooms-level curricula at the cap (`search_cap_table`)."""
    df = limits.load(results)
    table = limits.ratios(df).set_index(["reading", "scope", "kind"])
    lines = ["| reading | targets | tasks | target-only steps [95% CI] | natural / target-only | rooms-only best / "
             "target-only | rooms-level best, at most 5 sources / target-only | stage-1 winner / target-only | "
             "per-task best / target-only | stage-1 winner, stage-1 estimate | transferred by symmetry / "
             "target-only |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for reading in df["reading"].unique():
        stage1 = df[(df["reading"] == reading) & (df["stage"] == "stage1")]
        for scope, label in limits.SCOPES.items():
            def cell(kind: str, digits: int = 3, scope=scope, reading=reading) -> str:
                key = (reading, scope, kind)
                return estimate_ci(table.loc[key, ["ratio", "low", "high"]], digits) if key in table.index else "-"
            winner = limits.stage1_ratio(limits.in_scope(stage1[stage1["kind"] == "top-1"], scope))
            lines.append(f"| {reading} | {label} | {table.loc[(reading, scope, 'target-only'), 'tasks']} | "
                         f"{cell('target-only', 0)} | {cell('natural')} | {cell('rooms-only')} | "
                         f"{cell('rooms-cap')} | {cell('top-1')} | {cell('best')} | {winner:.3f} | "
                         f"{cell('transfer')} |")
    return ("\n".join(lines) + "\n\n" + search_pairs_table(df) + "\n\n" + search_curricula_table(df) + "\n\n"
            + search_cap_table(df))


SEARCH_PAIRS = (("transfer", "rooms-only", ("test",)), ("rooms-cap", "rooms-only", tuple(limits.SCOPES)))
"""The search's curricula the report compares, (kind, reference kind, scopes): the curriculum transferred by
symmetry against the test pair's own rooms-only best, and up to 5 sources against at most 3."""


def search_pairs_table(df: pd.DataFrame) -> str:
    """The comparisons of `SEARCH_PAIRS` on the search's own tasks and stage-2 seeds (`limits.relative_comparison`):
    the ratio of the two kinds' ratios to target-only [95% CI], the seeds on which the first is the cheaper, and the
    interval's word."""
    lines = ["| reading | targets | curriculum | against | ratio of ratios [95% CI], seeds cheaper |",
             "|---|---|---|---|---|"]
    for reading in df["reading"].unique():
        stage2 = df[(df["reading"] == reading) & (df["stage"] == "stage2")]
        for kind, reference, scopes in SEARCH_PAIRS:
            for scope in scopes:
                mine = limits.in_scope(stage2[stage2["kind"] == kind], scope)
                theirs = limits.in_scope(stage2[stage2["kind"] == reference], scope)
                if mine.empty or theirs.empty:
                    continue
                theirs = theirs[theirs["task"].isin(set(mine["task"]))]
                found = limits.relative_comparison(mine, theirs)
                lines.append(f"| {reading} | {limits.SCOPES[scope]} | {kind} | {reference} | "
                             f"{comparison_text(found)} |")
    return "\n".join(lines)


def search_curricula_table(df: pd.DataFrame, top: int = 3) -> str:
    """Per reading and relation of search.csv's rows ``df``: the most frequent stage-1 winners over the sampled
    tasks (share of tasks), and the rooms-only curriculum of each room pair."""
    lines = ["| reading | relation | most frequent per-task winners (share of tasks) | rooms-only curriculum of "
             "each room pair |", "|---|---|---|---|"]
    for reading in df["reading"].unique():
        part = df[df["reading"] == reading]
        winners = part[(part["stage"] == "stage1") & (part["kind"] == "top-1")]
        rooms = part[(part["stage"] == "stage2") & (part["kind"] == "rooms-only")].drop_duplicates("pair")
        for relation in RELATIONS:
            shares = composition.shares(winners.loc[winners["relation"] == relation, "curriculum"], top)
            pairs = rooms[rooms["relation"] == relation]
            lines.append(f"| {reading} | {relation} | {curricula_text(shares)} | "
                         + "; ".join(f"{p}: `{c}`" for p, c in zip(pairs["pair"], pairs["curriculum"], strict=True))
                         + " |")
    return "\n".join(lines)


def search_cap_table(df: pd.DataFrame) -> str:
    """Per reading and relation of search.csv's rows ``df``: the rooms-level curriculum at the cap of each room
    pair, and its stage-1 cost over the rooms-only curriculum's (`limits.cap_picks`)."""
    lines = ["| reading | relation | rooms-level curriculum at the cap of each room pair (stage-1 cost / "
             "rooms-only's) |", "|---|---|---|"]
    for reading in df["reading"].unique():
        picks = limits.cap_picks(df, reading)
        for relation in RELATIONS:
            at = picks[picks["relation"] == relation]
            lines.append(f"| {reading} | {relation} | "
                         + "; ".join(f"{p}: `{c}` ({ratio:.3f})"
                                     for p, c, ratio in zip(at["pair"], at["curriculum"], at["ratio"], strict=True))
                         + " |")
    return "\n".join(lines)


def long_table(results: Path) -> str:
    """Do 4 or 5 sources beat 3? On the beam search's tasks, stage 2: the stage-1 winner of at most 3 sources, the
    beam's best 4- and 5-source curricula, and the per-task best at the cap (cross-fitted among the stage-1 top k
    and the beam's longer curricula: `limits.cap_kinds`, the per-task-cap limit), each over target-only and then
    over the stage-1 winner (paired on the same seeds; below 1: cheaper than the best of at most 3 sources), 95%
    CIs over seeds."""
    df = limits.load(results)
    lines = None
    for reading in df["reading"].unique():
        stage2 = df[(df["reading"] == reading) & (df["stage"] == "stage2")]
        lengths = sorted({int(k.removeprefix("long-")) for k in stage2["kind"] if k.startswith("long-")})
        if not lengths:
            continue
        short, kinds = min(lengths) - 1, ["top-1", *(f"long-{n}" for n in lengths)]
        names = [f"at most {short} sources", *(f"{n} sources" for n in lengths),
                 f"per-task best, at most {max(lengths)}"]
        if lines is None:
            lines = ["| reading | targets | tasks | " + " | ".join(f"{n} / target-only" for n in names) + " | "
                     + " | ".join(f"{n} / at most {short}" for n in names[1:]) + " |",
                     "|---" * (2 * len(names) + 2) + "|"]
        stage2 = stage2[stage2["task"].isin(limits.beam_tasks(stage2))]
        stage2 = pd.concat([stage2, limits.cross_fitted_best(stage2, limits.cap_kinds(stage2), "long-best")],
                           ignore_index=True)
        for scope, label in limits.SCOPES.items():
            part = limits.in_scope(stage2, scope)
            winner = part[part["kind"] == "top-1"]
            columns = [part[part["kind"] == k] for k in [*kinds, "long-best"]]
            cells = ([estimate_ci(limits.paired_ratio(c)) for c in columns]
                     + [estimate_ci(limits.relative_ratio(c, winner)) for c in columns[1:]])
            lines.append(f"| {reading} | {label} | {winner['task'].nunique()} | " + " | ".join(cells) + " |")
    return "no longer curricula in search.csv" if lines is None else "\n".join(lines)
