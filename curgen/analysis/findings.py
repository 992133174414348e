"""The report's conclusions as named findings, each computed from the CSVs over the whole roster of its study.

A finding is what one sentence of paper.md or README.md concludes: a verdict, a comparison, a count such as
"5 of 9" or a universal such as "no blind teacher ...". ``compute(results, roster)`` gives every finding's
`Finding` (its value, and the numbers behind it); `curgen.report.bind` checks each sentence bound to a finding
against its value, so that a sentence whose numbers stop supporting it fails the suite and stops
``python -m curgen.report --write``. The rules are the analysis's own (`stats.verdict`, `stats.cheaper`,
`marks.held`, `marks.versus`, `representation.ratio`); a finding only counts and names what they give.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from functools import cached_property
from pathlib import Path
from typing import NamedTuple

import pandas as pd

from curgen import catalog
from curgen.analysis import limits, representation
from curgen.analysis.labels import seeds_text
from curgen.analysis.marks import Roster, best_variant, held, judged_marks, variant_means, versus
from curgen.analysis.selection import (
    crossing,
    last_episodes,
    measured,
    paired_ratio,
    summed_comparison,
    summed_ratio,
    verdict_limit,
)
from curgen.analysis.stats import Comparison, Crossing, Interval, cheaper, plain, verdict
from curgen.results import csv_path, load


class Finding(NamedTuple):
    """One computed conclusion."""

    value: str
    """What a bound sentence states, in the words it states it: a verdict, a count 'k of n', a name list."""
    evidence: str
    """The numbers it rests on, for the report's findings table and for a failing check's message."""


class Data:
    """The committed results a finding reads, each CSV loaded once per `compute`, with the roster of teachers."""

    def __init__(self, results: Path, roster: Roster):
        self.results, self.roster = Path(results), roster

    def load(self, name: str) -> pd.DataFrame:
        return load(self.results, name)

    def has(self, name: str) -> bool:
        return csv_path(self.results, name).exists()

    @cached_property
    def teachers(self) -> pd.DataFrame:
        return self.load("teachers")

    @cached_property
    def zero_shot(self) -> pd.DataFrame:
        return self.load("zero-shot")

    @cached_property
    def represented(self) -> pd.DataFrame:
        rows = self.load("representation")
        return rows[(rows["reading"] == "goal-reward").to_numpy()]

    @cached_property
    def search(self) -> pd.DataFrame | None:
        return limits.load_optional(self.results)

    @cached_property
    def marks(self) -> list:
        """`marks.judged_marks`: every mark for the closest teacher of each group."""
        return judged_marks(self.results, self.roster)

    @cached_property
    def preregistered(self) -> list:
        """`representation.judged`: every preregistered hypothesis and mark of the representation study."""
        return representation.judged(self.represented, {"zero-shot": self.zero_shot, "teachers": self.teachers},
                                     self.search)

    def study(self, run: str, reading: str = "goal-reward") -> pd.DataFrame:
        """The teachers study's rows of one run and reading."""
        t = self.teachers
        return t[((t["experiment"] == run) & (t["reading"] == reading)).to_numpy()]

    def study_verdict(self, teacher: str, run: str, reading: str = "goal-reward") -> tuple[Interval, str]:
        part = self.study(run, reading)
        return held(part[(part["teacher"] == teacher).to_numpy()], run)

    def study_versus(self, teacher: str, other: str = "natural", run: str = "zero-shot",
                     reading: str = "goal-reward") -> Comparison:
        """``teacher`` against ``other`` in one run of the teachers study, on the same seeds and tasks."""
        part = self.study(run, reading)
        return versus(part[(part["teacher"] == teacher).to_numpy()], part[(part["teacher"] == other).to_numpy()],
                      run)


FINDINGS: dict[str, tuple[str, Callable[[Data], Finding]]] = {}
"""Finding name -> (the question it answers, its function of the results)."""


def finding(name: str, question: str):
    """Register a function of `Data` as the finding ``name``."""
    def register(function: Callable[[Data], Finding]) -> Callable[[Data], Finding]:
        if name in FINDINGS:
            raise ValueError(f"finding {name!r} is registered twice")
        FINDINGS[name] = (question, function)
        return function
    return register


def compute(results: Path, roster: Roster, names: Iterable[str] | None = None) -> dict[str, Finding]:
    """Every finding (or those ``names``) from the CSVs in ``results``; a finding whose CSVs are missing is left
    out."""
    data = Data(results, roster)
    out = {}
    for name in FINDINGS if names is None else names:
        if name not in FINDINGS:
            raise ValueError(f"finding {name!r} is unknown: choose from {sorted(FINDINGS)}")
        try:
            out[name] = FINDINGS[name][1](data)
        except FileNotFoundError:
            continue
    return out


# --- words ---

def text(r: Interval) -> str:
    """An interval as the tables write it: estimate [low, high], three decimals."""
    return f"{r.estimate:.3f} [{r.low:.3f}, {r.high:.3f}]"


def of(words: list[str], wanted: str) -> str:
    """'k of n': how many of ``words`` are ``wanted``."""
    return f"{sum(w == wanted for w in words)} of {len(words)}"


def names(found: Iterable[str]) -> str:
    """A list of names as a finding's value: 'none', or the names joined by ', ' in their order."""
    found = list(found)
    return ", ".join(found) if found else "none"


def _listed(pairs: Iterable[tuple[str, Interval, str]]) -> str:
    return "; ".join(f"{who} {text(r)}: {word}" for who, r, word in pairs)


def counted(found: list[tuple[str, Interval, str]], wanted: str) -> Finding:
    """How many of the judged (who, interval, word) ``found`` read ``wanted``, 'k of n', with every interval."""
    return Finding(of([w for _, _, w in found], wanted), _listed(found))


def paper_claim(part: pd.DataFrame, experiment: str) -> tuple[Crossing, Interval, str]:
    """The paper's teacher on one of its claims (one reading's rows of interpolation.csv or extrapolation.csv):
    its crossing, its ratio over the last 500 episodes and the verdict by the crossing limit of the claim."""
    c = crossing(measured(part, experiment))
    r = paired_ratio(last_episodes(part, experiment))
    return c, r, verdict(r, c, verdict_limit(part, experiment))


# --- do the claims replicate? ---

def _claims(data: Data) -> list[tuple[str, Interval, str]]:
    out = []
    for experiment in ("interpolation", "extrapolation"):
        df = data.load(experiment)
        for reading in df["reading"].unique():
            _, r, word = paper_claim(df[(df["reading"] == reading).to_numpy()], experiment)
            out.append((f"{experiment}, {reading}", r, word))
    return out


@finding("claims-hold", "Of the paper's two claims under each reading, how many hold for its teacher?")
def claims_hold(data: Data) -> Finding:
    found = _claims(data)
    return counted(found, "holds")


@finding("claims-fail", "Of the paper's two claims under each reading, how many are shown not to hold?")
def claims_fail(data: Data) -> Finding:
    found = _claims(data)
    return counted(found, "does not hold")


def _frozen(data: Data, teacher: str) -> list[tuple[str, Interval, str]]:
    """``teacher`` frozen on the test pair: zero-shot.csv's runs (the main runs' seeds, each reading), then the
    preregistered rerun on fresh seeds where representation.csv holds it."""
    df = measured(data.zero_shot, "zero-shot")
    out = []
    for reading in df["reading"].unique():
        part = df[((df["reading"] == reading) & (df["teacher"] == teacher)).to_numpy()]
        r = paired_ratio(part)
        out.append((f"{reading}, seeds {seeds_text(part['seed'])}", r, verdict(r)))
    if data.has("representation") and teacher in set(data.represented["teacher"]):
        r = representation.ratio(data.represented, teacher, "zero-shot")
        out.append((f"goal-reward, seeds {_fresh_seeds(data, teacher)}", r, verdict(r)))
    return out


@finding("paper-zero-shot-holds", "Frozen after its train phase, on how many seed sets and readings is the paper's "
         "teacher cheaper than target-only on the unseen pair?")
def paper_zero_shot_holds(data: Data) -> Finding:
    found = _frozen(data, "paper")
    return counted(found, "holds")


@finding("mask-forced-zero-shot-holds", "Frozen, on how many readings is the `mask-forced` variant cheaper than "
         "target-only on the unseen pair?")
def mask_forced_zero_shot(data: Data) -> Finding:
    found = _frozen(data, "mask-forced")
    return counted(found, "holds")


@finding("ablation-best-variant", "Which of the ablation's variants of the paper's teacher has the lowest mean ratio "
         "to target-only over its runs and readings?")
def ablation_best(data: Data) -> Finding:
    means = variant_means(data.load("ablation"))
    return Finding(best_variant(means), "; ".join(f"{t}: {m:.3f}" for t, m in means.items()))


@finding("ablation-first-two", "Which two of the ablation's variants have the lowest mean ratios to target-only over "
         "its runs and readings, in order?")
def ablation_first_two(data: Data) -> Finding:
    means = variant_means(data.load("ablation"))
    return Finding(names(sorted(means, key=means.get)[:2]), "; ".join(f"{t}: {m:.3f}" for t, m in means.items()))


# --- what is attainable ---

def _limits(data: Data, reading: str, runs: tuple[str, ...]) -> list[tuple[str, Interval, str]]:
    out = []
    for name in ("rooms-cap", "per-task-cap"):
        found = limits.search_limits(data.results, name)
        for run in runs:
            r = found.get((reading, limits.scope_of(run)))
            if r is not None:
                out.append((f"{name}, {run}", r, verdict(r)))
    return out


@finding("goal-reward-limits-hold", "Under the goal-reward reading, in how many of the limits' runs does the best "
         "curriculum the search finds beat target-only?")
def goal_reward_limits(data: Data) -> Finding:
    found = _limits(data, "goal-reward", ("interpolation", "extrapolation", "zero-shot"))
    return counted(found, "holds")


@finding("literal-limits-test-pair-hold", "Under the literal reading, does any limit beat target-only on the test "
         "pair?")
def literal_limits(data: Data) -> Finding:
    found = _limits(data, "literal", ("zero-shot",))
    return counted(found, "holds")


@finding("natural-zero-shot-holds", "Under the goal-reward reading, on how many seed sets is the natural curriculum "
         "cheaper than target-only on the test pair?")
def natural_zero_shot(data: Data) -> Finding:
    found = [f for f in _frozen(data, "natural") if f[0].startswith("goal-reward")]
    return counted(found, "holds")


@finding("natural-literal-holds", "Under the literal reading, in how many of the three tests is the natural "
         "curriculum cheaper than target-only?")
def natural_literal(data: Data) -> Finding:
    natural = data.load("natural")
    found = []
    for run in ("interpolation", "extrapolation"):
        part = natural[((natural["experiment"] == run) & (natural["reading"] == "literal")).to_numpy()]
        r = paired_ratio(last_episodes(part, run))
        found.append((run, r, verdict(r)))
    found += [f for f in _frozen(data, "natural") if f[0].startswith("literal")]
    return counted(found, "holds")


# --- what carries a curriculum to unseen tasks ---

def _study_frozen(data: Data, teachers: list[str]) -> list[tuple[str, Interval, str]]:
    return [(t, *data.study_verdict(t, "zero-shot")) for t in teachers]


def _study_blind(data: Data) -> list[str]:
    return [t for t in data.roster.blind(data.study("zero-shot")["teacher"]) if t != "paper"]


@finding("study-blind-zero-shot-holds", "Frozen on the unseen pair, how many of the teachers study's blind teachers "
         "are cheaper than target-only?")
def study_blind(data: Data) -> Finding:
    found = _study_frozen(data, _study_blind(data))
    return counted(found, "holds")


@finding("study-priors-zero-shot-holds", "Frozen on the unseen pair, how many of the teachers study's teachers "
         "handed a prior are cheaper than target-only?")
def study_priors(data: Data) -> Finding:
    found = _study_frozen(data, data.roster.with_priors(data.study("zero-shot")["teacher"]))
    return counted(found, "holds")


@finding("study-at-target-alone", "Which of the teachers study's blind teachers, frozen, train the target alone on "
         "every unseen task (a ratio of exactly 1)?")
def study_target_alone(data: Data) -> Finding:
    part = data.study("zero-shot")
    frozen = measured(part, "zero-shot")
    alone = [t for t in _study_blind(data) if (frozen.loc[frozen["teacher"] == t, "n_sources"] == 0).all()]
    sources = frozen.groupby("teacher")["n_sources"].mean()
    return Finding(names(alone), "; ".join(f"{t}: mean sources {sources[t]:.2f}" for t in _study_blind(data)))


def _against_natural(data: Data, teachers: list[str]) -> list[tuple[str, Interval, str]]:
    out = []
    for t in teachers:
        c = data.study_versus(t)
        out.append((f"{t} / natural", c.ratio, cheaper(c.ratio)))
    return out


@finding("study-cheaper-than-natural", "Frozen on the unseen pair, which learned teachers of the teachers study are "
         "cheaper than the natural curriculum on the same seeds?")
def study_cheaper_than_natural(data: Data) -> Finding:
    found = _against_natural(data, data.roster.learned(data.study("zero-shot")["teacher"]))
    return Finding(names(w.split(" / ")[0] for w, _, c in found if c == "cheaper"), _listed(found))


def _represented(data: Data, teachers: list[str], test: str = "zero-shot") -> list[tuple[str, Interval, str]]:
    return [(t, r, verdict(r)) for t in teachers for r in [representation.ratio(data.represented, t, test)]]


def _crossed(learners: Iterable[str], represented: Iterable[str]) -> list[str]:
    return [representation.name(lr, r) for lr in learners for r in represented]


@finding("representation-blind-holds", "Frozen on the unseen pair, how many of the representation study's blind "
         "teachers are cheaper than target-only?")
def representation_blind(data: Data) -> Finding:
    found = _represented(data, _crossed(catalog.LEARNERS, representation.BLIND))
    return counted(found, "holds")


@finding("representation-blind-cheaper-than-natural", "Frozen on the unseen pair, how many of the representation "
         "study's blind teachers are cheaper than the natural curriculum on the same seeds?")
def representation_blind_natural(data: Data) -> Finding:
    found = []
    for t in _crossed(catalog.LEARNERS, representation.BLIND):
        c = representation.versus(data.represented, t, "natural", "zero-shot")
        found.append((f"{t} / natural", c.ratio, cheaper(c.ratio)))
    return counted(found, "cheaper")


@finding("representation-cheaper-than-natural", "Frozen on the unseen pair, which teachers of the representation "
         "study's run (the crossed teachers and the headline's curricula) are cheaper than the natural curriculum "
         "on the same seeds?")
def representation_natural(data: Data) -> Finding:
    found = []
    for t in [t for t in data.represented["teacher"].unique() if t != "natural"]:
        c = representation.versus(data.represented, t, "natural", "zero-shot")
        found.append((t, c.ratio, cheaper(c.ratio)))
    return Finding(names(t for t, _, w in found if w == "cheaper"), _listed(found))


def _learner(data: Data, learner: str, represented: Iterable[str] = tuple(catalog.REPRESENTED)):
    return _represented(data, _crossed((learner,), represented))


@finding("dqn-representations-hold", "Frozen on the unseen pair, under how many representations is the paper's DQN "
         "cheaper than target-only?")
def dqn_holds(data: Data) -> Finding:
    found = _learner(data, "dqn")
    return counted(found, "holds")


@finding("dqn-representations-inconclusive", "Frozen on the unseen pair, under how many representations is the "
         "paper's DQN's ratio to target-only inconclusive?")
def dqn_inconclusive(data: Data) -> Finding:
    found = _learner(data, "dqn")
    return counted(found, "inconclusive")


@finding("dqn-frame-against-coordinates", "Is the paper's DQN shown the canonical frame cheaper zero-shot than shown "
         "the coordinates, on the same seeds and tasks?")
def dqn_frame(data: Data) -> Finding:
    c = representation.versus(data.represented, representation.name("dqn", "frame"),
                              representation.name("dqn", "coordinates"), "zero-shot")
    return Finding(cheaper(c.ratio), f"{text(c.ratio)}, cheaper on {c.cheaper} of {c.seeds} seeds")


@finding("pooled-blind-holds", "Frozen on the unseen pair, under how many blind representations is `pooled`, the "
         "curriculum bandit's model pooled over targets, cheaper than target-only?")
def pooled_blind(data: Data) -> Finding:
    found = _learner(data, "pooled", representation.BLIND)
    return counted(found, "holds")


@finding("stages-blind-holds", "Frozen on the unseen pair, under how many blind representations is `stages` cheaper "
         "than target-only?")
def stages_blind(data: Data) -> Finding:
    found = _learner(data, "stages", representation.BLIND)
    return counted(found, "holds")


def _fresh_seeds(data: Data, teacher: str) -> str:
    """The seeds on which the representation study ran ``teacher``, as text."""
    return seeds_text(data.represented.loc[(data.represented["teacher"] == teacher).to_numpy(), "seed"])


def _then_and_now(data: Data, teacher: str, other: str) -> Finding:
    """``teacher`` against ``other`` zero-shot on the teachers study's seeds, then on the representation study's
    fresh ones: 'word, then word'."""
    then = data.study_versus(teacher, other)
    now = representation.versus(data.represented, teacher, other, "zero-shot")
    study = data.study("zero-shot")
    return Finding(f"{cheaper(then.ratio)}, then {cheaper(now.ratio)}",
                   f"{teacher} / {other}, seeds {seeds_text(study.loc[study['teacher'] == teacher, 'seed'])}: "
                   f"{text(then.ratio)}; seeds {_fresh_seeds(data, teacher)}: {text(now.ratio)}, cheaper on "
                   f"{now.cheaper} of {now.seeds}")


@finding("factored-against-natural", "Frozen on the unseen pair, is `factored+symmetry+map` cheaper than the "
         "natural curriculum, on the teachers study's seeds and on the fresh ones?")
def factored_natural(data: Data) -> Finding:
    return _then_and_now(data, "factored+symmetry+map", "natural")


@finding("paper-tuned-against-paper", "Frozen on the unseen pair, is `paper-tuned` cheaper than the paper's DQN, on "
         "their original seeds and on the fresh ones?")
def paper_tuned_paper(data: Data) -> Finding:
    return _then_and_now(data, "paper-tuned", "paper")


# --- the generalization curve ---

@finding("generalization-blind-at-target-alone", "Which blind teachers of the generalization curve stay at exactly "
         "the target alone's cost, however long they train?")
def generalization_flat(data: Data) -> Finding:
    curve = data.load("generalization")
    curve = curve[(curve["reading"] == "goal-reward").to_numpy()]
    blind = [t for t in data.roster.blind(curve["teacher"]) if t != "paper"]
    flat = [t for t in blind if (curve.loc[curve["teacher"] == t, "n_sources"] == 0).all()]
    flat = [t for t in blind if (curve.loc[curve["teacher"] == t, "cost"]
                                 == curve.loc[curve["teacher"] == t, "baseline_cost"]).all()]
    return Finding(names(flat), "; ".join(f"{t}: {summed_ratio(curve[curve['teacher'] == t]).estimate:.3f} over "
                                          "every length" for t in flat))


@finding("generalization-cheaper-than-natural", "After the longest train phase, which teachers of the "
         "generalization curve are cheaper than the natural curriculum on the same seeds?")
def generalization_natural(data: Data) -> Finding:
    curve = data.load("generalization")
    curve = curve[(curve["reading"] == "goal-reward").to_numpy()]
    last = curve[(curve["train_episodes"] == curve["train_episodes"].max()).to_numpy()]
    natural = curve[((curve["train_episodes"] == 0) & (curve["teacher"] == "natural")).to_numpy()]
    found = []
    for t in data.roster.learned(last["teacher"]):
        c = summed_comparison(last[(last["teacher"] == t).to_numpy()], natural)
        found.append((t, c.ratio, cheaper(c.ratio)))
    # Five seeds: the words are descriptive (`stats.described`), and the finding says where each lies.
    return Finding(names(t for t, _, w in found if plain(w) == "cheaper"), _listed(found))


# --- the marks and the preregistered hypotheses ---

def _mark(data: Data, mark: str, group: str) -> Finding:
    for judged in data.marks:
        if judged.mark == mark and judged.group == group:
            return Finding(judged.judged, f"{judged.teacher}: {text(judged.ratio)}")
    raise ValueError(f"no mark {mark!r} for {group!r}")


for _key, _group, _name in (("zero-shot-200", "a blind learned teacher", "mark-zero-shot-blind"),
                            ("zero-shot-200", "a learned teacher with priors", "mark-zero-shot-priors"),
                            ("zero-shot-longest", "a blind learned teacher", "mark-longest-blind"),
                            ("zero-shot-longest", "a learned teacher with priors", "mark-longest-priors"),
                            ("interpolation", "a blind learned teacher", "mark-interpolation-blind"),
                            ("interpolation", "a learned teacher with priors", "mark-interpolation-priors"),
                            ("literal", "any learned teacher", "mark-literal")):
    finding(_name, f"The mark {_key!r}, judged for {_group}: met, missed or inconclusive?")(
        lambda data, key=_key, group=_group: _mark(data, key, group))


def _preregistered(data: Data, label: str) -> Finding:
    for judged in data.preregistered:
        if judged.label == label:
            return Finding(judged.outcome, judged.evidence)
    raise ValueError(f"no preregistered {label!r}")


for _label in ("H1", "H2", "H3", "H4", "H5", "H6", "mark 1", "mark 2", "mark 3"):
    finding(f"preregistered-{_label.replace(' ', '-')}", f"The representation study's preregistered {_label}: its "
            "outcome?")(lambda data, label=_label: _preregistered(data, label))

