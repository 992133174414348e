"""The rules that judge the teachers, each stated once: the marks set before the teacher built to generalize was run
(`MARKS`) and how a measurement meets them (`judged_marks`), which teachers a mark is judged for
(`MARK_GROUPS`, from a `Roster`), the closest of a set of teachers (`closest`, the lowest ratio to target-only;
the headline's best and the headline figure's are this rule), one run of the teachers study (`study_run`), a
curriculum against the natural one (`versus`), and the ablation's best variant (`variant_means`, `best_variant`).

What the rules need to know of the teachers (the registry's order, what each is handed, which are fixed, which
come from the literature) is handed in as a `Roster`: the analysis imports no teacher, and the report builds the
roster from `curgen.teachers`. The numbers are `curgen.analysis.selection`'s and `curgen.analysis.stats`'; the
words they are written in are the report's.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from curgen.analysis import limits
from curgen.analysis.selection import (
    crossing,
    last_episodes,
    measured,
    paired_comparison,
    paired_ratio,
    ratio_rows,
    summed_ratio,
    verdict_limit,
)
from curgen.analysis.stats import Comparison, Crossing, Interval, as_mark, both, cheaper, mark, verdict
from curgen.results import load


class Roster(NamedTuple):
    """What the rules know of the teachers: handed in by the caller, which reads it from `curgen.teachers`."""

    order: tuple[str, ...]
    """Every known teacher's name, in the registry's order (the paper's teacher, its variants, the new teachers,
    the fixed curricula)."""
    handed: Mapping[str, tuple[str, ...]]
    """Teacher -> the priors it is handed beyond the CMDP's observation, the rooms and the source tasks (() for a
    blind teacher); a teacher loaded from a file of its own is not in it."""
    fixed: frozenset[str]
    """The curricula that are not learned."""
    literature: frozenset[str] = frozenset()
    """The forms of the teachers from the literature (the teachers study's new teachers)."""

    def in_order(self, names: Iterable[str]) -> list[str]:
        """The distinct names of ``names`` in the registry's order; a user's own teachers after them."""
        rank = {name: i for i, name in enumerate(self.order)}
        # A column is deduplicated as it is, not walked name by name in Python (a study's column has 870,000).
        values = names if isinstance(names, pd.Series) else pd.Series(list(names), dtype=object)
        return sorted(values.unique(), key=lambda name: rank.get(name, len(rank)))

    def learned(self, names: Iterable[str]) -> list[str]:
        """The learned teachers among ``names``, in the registry's order."""
        return [t for t in self.in_order(names) if t not in self.fixed]

    def blind(self, names: Iterable[str]) -> list[str]:
        """The learned teachers among ``names`` handed nothing beyond the CMDP's observation, the rooms and the
        source tasks: a teacher loaded from a file, which states nothing, is not among them."""
        return [t for t in self.learned(names) if self.handed.get(t, ("unknown",)) == ()]

    def with_priors(self, names: Iterable[str]) -> list[str]:
        """The learned teachers among ``names`` handed a prior."""
        return [t for t in self.learned(names) if self.handed.get(t)]

    def yardstick(self, teacher: str | None = None) -> str:
        """The limit (a key of `limits.LIMITS`) a curriculum's share of the attainable saving is taken against: the
        rooms-level reference for a fixed curriculum, which chooses by the rooms alone; the per-task limit for
        every learned teacher, which sees the target's cells (`limits.YARDSTICK`)."""
        return limits.ROOMS_REFERENCE if teacher in self.fixed else limits.YARDSTICK

    def from_literature(self, names: Iterable[str]) -> list[str]:
        """The learned teachers among ``names`` handed a prior that are forms of a teacher from the literature."""
        return [t for t in self.with_priors(names) if t in self.literature]


# --- one run of the teachers study, and the closest of its teachers ---

class StudyRow(NamedTuple):
    """One curriculum in one run of the teachers study, with every number and judgement of its row."""

    reading: str
    run: str
    """interpolation, extrapolation or zero-shot."""
    teacher: str
    seeds: int
    """Distinct seeds of its rows."""
    crossing: Crossing | None
    """Its crossing (`study_run`); None for a frozen run."""
    measured: pd.DataFrame
    """The rows the crossing was taken on (`selection.measured`): where its episodes start."""
    ratio: Interval
    """Its cost over its paired target-only cost on `study_run`'s rows, 95% CI over seeds."""
    verdict: str
    """`stats.verdict` of the ratio and crossing, with the crossing limit it asks of this curriculum
    (`selection.verdict_limit`: of a learner in interpolation)."""
    against_natural: Comparison | None
    """`versus` the natural curriculum on the same seeds; None for the natural curriculum itself."""
    judgement: limits.Judgement | None
    """Its share of the saving of its yardstick (`Roster.yardstick`, `limits.judge`); None without a search
    study of the reading."""


def study_rows(rows: pd.DataFrame, search: pd.DataFrame | None, roster: Roster) -> list[StudyRow]:
    """Every row of the teachers study's table from its rows ``rows`` (the curriculum schema; teachers of one's own
    included, `curgen.analysis.added.joined`) and search.csv's rows ``search`` (None without one): per reading (in
    the rows' order), run and curriculum (in the roster's order)."""
    found = []
    for reading in rows["reading"].unique():
        searched = search is not None and bool((search["reading"] == reading).any())
        for run in ("interpolation", "extrapolation", "zero-shot"):
            at = rows[(rows["reading"] == reading) & (rows["experiment"] == run)]
            natural = at[at["teacher"] == "natural"]
            for teacher in roster.in_order(at["teacher"]):
                part = at[at["teacher"] == teacher]
                c, taken, r = study_run(part, run)
                judgement = (limits.judge(taken, search, reading, limits.scope_of(run), roster.yardstick(teacher))
                             if searched else None)
                found.append(StudyRow(reading, run, teacher, int(part["seed"].nunique()), c, measured(part, run), r,
                                      verdict(r, c, verdict_limit(part, run)),
                                      None if teacher == "natural" else versus(part, natural, run), judgement))
    return found


def study_run(part: pd.DataFrame, run: str) -> tuple[Crossing | None, pd.DataFrame, Interval]:
    """One curriculum's rows ``part`` of one run of the teachers study: its crossing (None for a frozen run, which
    has no learning curve to cross), the rows its ratio is taken over (the last 500 episodes; every unseen test
    task when frozen) and that ratio to target-only."""
    rows = ratio_rows(part, run)
    c = None if run == "zero-shot" else crossing(measured(part, run))
    return c, rows, paired_ratio(rows)


class Closest(NamedTuple):
    """The teacher of lowest ratio to target-only among some (`closest`)."""

    teacher: str
    crossing: Crossing | None
    """Its crossing (`study_run`; None for a frozen run)."""
    ratio: Interval
    tied: list[str]
    """The other teachers whose ratio ties with its (a teacher that always picks target-only has exactly 1)."""


def closest(rows: pd.DataFrame, run: str, names: Iterable[str]) -> Closest:
    """Of the teachers ``names`` in one run's rows (one reading), the one with the lowest ratio to target-only
    (`study_run`), the first of ``names`` among equals, with the teachers that tie with it."""
    found = [(t, *study_run(rows[rows["teacher"] == t], run)) for t in names]
    if not found:
        raise ValueError("closest needs at least one teacher")
    teacher, c, _, r = min(found, key=lambda f: f[3].estimate)
    tied = [t for t, _, _, other in found if t != teacher
            and np.isclose(other.estimate, r.estimate, rtol=1e-12, atol=0.0)]
    return Closest(teacher, c, r, tied)


def versus(part: pd.DataFrame, natural: pd.DataFrame, run: str) -> Comparison | None:
    """A curriculum's rows ``part`` of ``run`` (one reading) against the natural curriculum's on the same seeds:
    `paired_comparison` of the rows each ratio is taken over; None where either is missing or the seeds differ."""
    if part.empty or natural.empty or set(part["seed"]) != set(natural["seed"]):
        return None
    return paired_comparison(ratio_rows(part, run), ratio_rows(natural, run))


Held = tuple[Interval, str] | None
"""A run's ratio to target-only and its verdict (`stats.verdict`); None where there is no such run."""


def held(part: pd.DataFrame, run: str) -> Held:
    """One curriculum's rows ``part`` of ``run`` (one reading): its ratio to target-only (`study_run`) and the
    verdict the run's other tables give it (`selection.verdict_limit`: a learner's interpolation with its crossing
    limit, a curriculum that does not learn by its ratio alone)."""
    if part.empty:
        return None
    c, _, r = study_run(part, run)
    return r, verdict(r, c, verdict_limit(part, run))


# --- the marks set before the teachers were run ---

MARKS = {"zero-shot-200": 0.55, "zero-shot-longest": 0.50, "interpolation": (0.55, 300)}
"""The marks set for a teacher built to generalize under the goal-reward reading, before it was run: the highest
zero-shot ratio to target-only after the paper's 200 train episodes (and cheaper than the natural curriculum on
the same seeds), after the longest train phase of the generalization curve, and the highest interpolation ratio
over the last 500 episodes with the latest crossing episode. Under the literal reading the mark is that some
learned teacher's interpolation interval lies wholly below 1. Each is judged by the interval rule (`stats.mark`)."""

MARK_GROUPS = {"a blind learned teacher": Roster.blind, "a learned teacher with priors": Roster.with_priors}
"""Who a goal-reward mark is judged for -> how they are picked from a run's teachers (a `Roster` method). The
marks were set for a blind teacher; the closest teacher with priors is judged by the same rule beside it, its
priors named."""


class Judged(NamedTuple):
    """One mark of `MARKS` judged for the closest teacher of one group (`judged_marks`)."""

    reading: str
    mark: str
    """The key of `MARKS` (or 'literal', the literal reading's mark)."""
    group: str
    """A key of `MARK_GROUPS`, or 'any learned teacher'."""
    teacher: str
    seeds: int
    """The number of the teacher's seeds in the rows it was judged on."""
    ratio: Interval
    judged: str
    """'met', 'missed' or 'inconclusive'."""
    versus: Comparison | None = None
    """Zero-shot after 200 train episodes: the teacher against the natural curriculum on the same seeds."""
    crossing: Crossing | None = None
    """Interpolation: the teacher's crossing."""
    longest: int | None = None
    """Zero-shot after the longest train phase: its length in train episodes."""


def judged_marks(results: Path, roster: Roster) -> list[Judged]:
    """Each mark of MARKS, for the closest teacher (the lowest ratio) of each group of `MARK_GROUPS`, judged by the
    interval rule: zero-shot after 200 train episodes and interpolation from the teachers study (teachers.csv,
    its seeds; the natural curriculum on the same seeds), zero-shot after the longest train phase from the
    generalization curve (generalization.csv, its seeds); then the literal reading's mark for any learned
    teacher."""
    study = load(results, "teachers")
    goal = study[study["reading"] == "goal-reward"]
    out: list[Judged] = []

    def seeds(rows: pd.DataFrame, teacher: str) -> int:
        return rows.loc[rows["teacher"] == teacher, "seed"].nunique()

    zero_shot = goal[goal["experiment"] == "zero-shot"]
    natural = zero_shot[zero_shot["teacher"] == "natural"]
    highest = MARKS["zero-shot-200"]
    for group, pick in MARK_GROUPS.items():
        if not pick(roster, zero_shot["teacher"]):
            continue
        teacher, _, r, _ = closest(zero_shot, "zero-shot", pick(roster, zero_shot["teacher"]))
        against = paired_comparison(measured(zero_shot[zero_shot["teacher"] == teacher], "zero-shot"),
                                    measured(natural, "zero-shot"))
        out.append(Judged("goal-reward", "zero-shot-200", group, teacher, seeds(zero_shot, teacher), r,
                          both(mark(r, highest), as_mark(cheaper(against.ratio))), versus=against))

    curve = load(results, "generalization")
    at = curve[curve["reading"] == "goal-reward"]
    longest = int(at["train_episodes"].max())
    last = at[at["train_episodes"] == longest]
    highest = MARKS["zero-shot-longest"]
    for group, pick in MARK_GROUPS.items():
        ratios = {t: summed_ratio(last[last["teacher"] == t]) for t in pick(roster, last["teacher"])}
        if ratios:
            teacher = min(ratios, key=lambda t: ratios[t].estimate)
            out.append(Judged("goal-reward", "zero-shot-longest", group, teacher, seeds(last, teacher),
                              ratios[teacher], mark(ratios[teacher], highest), longest=longest))

    interpolation = goal[goal["experiment"] == "interpolation"]
    highest, latest = MARKS["interpolation"]
    for group, pick in MARK_GROUPS.items():
        if not pick(roster, interpolation["teacher"]):
            continue
        teacher, c, r, _ = closest(interpolation, "interpolation", pick(roster, interpolation["teacher"]))
        out.append(Judged("goal-reward", "interpolation", group, teacher, seeds(interpolation, teacher), r,
                          mark(r, highest, c, latest), crossing=c))

    literal = study[(study["reading"] == "literal") & (study["experiment"] == "interpolation")]
    teacher, _, r, _ = closest(literal, "interpolation", roster.learned(literal["teacher"]))
    out.append(Judged("literal", "literal", "any learned teacher", teacher, seeds(literal, teacher), r,
                      as_mark(verdict(r))))
    return out


# --- the ablation's best variant ---

def variant_means(ablation: pd.DataFrame) -> dict[str, float]:
    """Each ablation variant (ablation.csv's rows) -> its ratio to target-only over the last 500 episodes (of the
    test phase, for extrapolation) averaged over the four (run, reading) cells of the ablation table, in the CSV's
    order."""
    def cell(rows: pd.DataFrame, experiment: str, reading: str) -> float:
        part = rows[(rows["experiment"] == experiment) & (rows["reading"] == reading)]
        return paired_ratio(last_episodes(part, experiment)).estimate

    return {teacher: float(np.mean([cell(rows, e, r) for e in ("interpolation", "extrapolation")
                                    for r in rows["reading"].unique()]))
            for teacher, rows in ablation.groupby("teacher", sort=False)}


def best_variant(means: Mapping[str, float]) -> str:
    """The variant of lowest mean ratio (`variant_means`), the first among equals."""
    return min(means, key=means.get)
