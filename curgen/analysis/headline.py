"""The headline's numbers from the CSVs alone (`headline`): which curricula it sets side by side, and for each its
ratio to target-only with its interval and verdict on each run, and its comparison with the natural curriculum on
the same seeds and tasks. The report writes them (`curgen.report.tables.headline_table`,
`versus_natural_table`); the study's best frozen teacher is `curgen.analysis.marks.closest`, the rule the
headline figure draws its best by.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import pandas as pd

from curgen.analysis import limits, representation
from curgen.analysis.marks import Held, Roster, closest, held, versus
from curgen.analysis.selection import study_only, verdict_limit
from curgen.analysis.stats import verdict
from curgen.results import csv_path, load

RUNS = ("interpolation", "extrapolation", "zero-shot")
"""The headline's columns: the paper's two claims and the frozen test."""
LIMITS = ("rooms-cap", "per-task-cap")
"""The search's limits the headline lists (keys of `limits.LIMITS`)."""
PICKS = ("best blind teacher", "best teacher with priors", "best from the literature with priors")
"""The titles of the teachers study's teachers the headline lists (`headline`)."""
FRESH = "representation"
"""The experiment that reruns the headline's learned curricula and the natural curriculum zero-shot on seeds no
design decision saw (docs/preregistration.md, "The confirmatory rerun of the headline"). The picks are chosen on
the teachers study's seeds and confirmed on these: where results holds it, a curriculum it reran takes its
goal-reward zero-shot cell and its comparison with natural from it. Interpolation and extrapolation stay on the
original seeds: the rerun runs no extrapolation, and stores interpolation as 500-episode sums, which have no
learning curve for a crossing."""


class Row(NamedTuple):
    """One curriculum of the headline."""

    kind: str
    """'paper' (the paper's DQN), 'pick' (a teacher of the study, `PICKS`), 'natural' or 'limit'."""
    name: str
    """The teacher's name, or for a limit its key of `limits.LIMITS`."""
    title: str
    """A pick's title (`PICKS`); '' for any other row."""
    where: str
    """Whose seeds: 'main runs', 'teachers study', or 'search, stage 2'."""
    seeds: tuple[int, ...]
    """Its seeds, ascending."""
    cells: dict[str, dict[str, Held]]
    """Reading -> run (`RUNS`) -> its ratio to target-only and verdict."""
    natural: dict
    """Reading -> run -> its `stats.Comparison` with the natural curriculum on the same seeds and tasks (None
    where there is none)."""
    fresh: tuple[int, ...] = ()
    """The seeds of its goal-reward zero-shot cell and comparison where FRESH reran it, ascending; () where
    those are on ``seeds`` too."""


def _row(kind: str, title: str, where: str, frames: dict[str, pd.DataFrame], naturals: dict[str, pd.DataFrame] | None,
         teacher: str, readings: list[str]) -> Row:
    """The row of ``teacher`` in the rows ``frames`` (run -> rows holding that run's), set against the natural
    curriculum's rows ``naturals`` (run -> rows on the same seeds; None for the natural curriculum)."""
    parts = {run: rows[(rows["experiment"] == run) & (rows["teacher"] == teacher)] for run, rows in frames.items()}
    seeds = set().union(*(set(part["seed"]) for part in parts.values()))
    cells, against = {}, {}
    for reading in readings:
        mine = {run: part[part["reading"] == reading] for run, part in parts.items()}
        cells[reading] = {run: held(rows, run) for run, rows in mine.items()}
        against[reading] = {run: None if naturals is None else versus(
            rows, naturals[run][(naturals[run]["experiment"] == run) & (naturals[run]["teacher"] == "natural")
                                & (naturals[run]["reading"] == reading)], run) for run, rows in mine.items()}
    return Row(kind, teacher, title, where, tuple(sorted(int(s) for s in seeds)), cells, against)


def _limit_row(search: pd.DataFrame, results: Path, name: str, readings: list[str]) -> Row:
    """A limit's row from its intervals (each run's on the scope of its targets, `limits.scope_of`; its verdict
    asking no crossing) and its comparison with the natural curriculum on its own tasks and stage-2 seeds."""
    found = limits.search_limits(results, name)
    cells, against = {}, {}
    for reading in readings:
        ratios = {run: found.get((reading, limits.scope_of(run))) for run in RUNS}
        cells[reading] = {run: None if r is None else (r, verdict(r)) for run, r in ratios.items()}
        against[reading] = {run: None if r is None else limits.against_natural(search, reading, limits.scope_of(run),
                                                                                name)
                            for run, r in ratios.items()}
    seeds = tuple(sorted(int(s) for s in set(search.loc[search["stage"] == "stage2", "seed"])))
    return Row("limit", name, "", "search, stage 2", seeds, cells, against)


def headline(results: Path, roster: Roster) -> list[Row]:
    """The headline's curricula: the paper's DQN (the main runs); of the teachers study's learned teachers (its
    own runs of the main runs' curricula aside, `study_only`), the best handed nothing (blind), the best with
    priors, and the best from the literature with priors where that is another, best being the lowest zero-shot
    ratio under the goal-reward reading (`closest`); the natural curriculum (the main runs); and where results
    holds search.csv, the search's limits `LIMITS` (on every task for interpolation, on the test pair for
    extrapolation and zero-shot). Each learned row is set against the natural curriculum on its own seeds: the
    main runs' natural curriculum for the paper's DQN, the teachers study's for the study's teachers, the
    search's for a limit."""
    main = {run: load(results, run) for run in RUNS}
    natural = load(results, "natural")
    everything = load(results, "teachers")
    study = study_only(everything)
    readings = list(dict.fromkeys(main["interpolation"]["reading"]))
    main_natural = {"interpolation": natural, "extrapolation": natural, "zero-shot": main["zero-shot"]}
    study_natural = dict.fromkeys(RUNS, everything)
    in_study = dict.fromkeys(RUNS, study)
    rows = [_row("paper", "", "main runs", main, main_natural, "paper", readings)]
    frozen = study[(study["experiment"] == "zero-shot") & (study["reading"] == "goal-reward")]
    fresh = load(results, FRESH) if csv_path(results, FRESH).exists() else None
    for title, (teacher, where) in best_of_kinds(frozen, fresh, roster).items():
        if where == "teachers study":
            rows.append(_row("pick", title, where, in_study, study_natural, teacher, readings))
        else:
            rows.append(_represented_row(title, fresh, teacher))
    rows.append(_row("natural", "", "main runs", main_natural, None, "natural", readings))
    if fresh is not None:
        rows = _on_fresh_seeds(rows, fresh)
    if csv_path(results, "search").exists():
        search = limits.load(results)
        rows += [_limit_row(search, results, name, readings) for name in LIMITS]
    return rows


KINDS = {PICKS[0]: Roster.blind, PICKS[1]: Roster.with_priors, PICKS[2]: Roster.from_literature}
"""The headline's kinds of teacher -> how a roster picks them from a study's teachers."""


def best_of_kinds(frozen: pd.DataFrame, fresh: pd.DataFrame | None, roster: Roster) -> dict[str, tuple[str, str]]:
    """The one rule that picks the headline's best of each kind (`KINDS`): of every learned teacher of that kind in
    every study that froze teachers on the unseen pair, the lowest goal-reward zero-shot ratio to target-only, each
    on its own study's seeds (the teachers study's rows ``frozen``, the representation study's ``fresh`` where
    there is one; its rerun of the headline's curricula aside, which the teachers study ran first). Title ->
    (teacher, the study whose seeds chose it); the literature's best is listed only where it is another teacher."""
    candidates: dict[str, tuple[float, str]] = {}
    for teacher in roster.learned(frozen["teacher"]):
        candidates[teacher] = (closest(frozen, "zero-shot", [teacher]).ratio.estimate, "teachers study")
    if fresh is not None:
        fresh = fresh[(fresh["reading"] == "goal-reward").to_numpy()]
        for teacher in roster.learned(fresh["teacher"]):
            if teacher not in candidates and teacher not in representation.HEADLINE:
                candidates[teacher] = (representation.ratio(fresh, teacher, "zero-shot").estimate, FRESH_STUDY)
    picks: dict[str, tuple[str, str]] = {}
    for title, kind in KINDS.items():
        among = kind(roster, candidates)
        if not among:
            continue
        best = min(among, key=lambda t: candidates[t][0])  # the first in the roster's order among equals
        if title != PICKS[2] or best not in {t for t, _ in picks.values()}:
            picks[title] = (best, candidates[best][1])
    return picks


FRESH_STUDY = "representation study, whose seeds chose and tested it"
"""Where a pick from the representation study ran: the study whose seeds both chose and tested it."""


def _represented_row(title: str, fresh: pd.DataFrame, teacher: str) -> Row:
    """A pick from the representation study: its goal-reward zero-shot and interpolation ratios on the study's seeds
    (the last 500 of 2000 episodes), set against the natural curriculum on the same seeds. The study runs no
    extrapolation and keeps no learning curve, so its interpolation, a learner's, asks a crossing it cannot show:
    'inconclusive' at best."""
    fresh = fresh[(fresh["reading"] == "goal-reward").to_numpy()]
    cells, against = {}, {}
    for run in RUNS:
        if run == "extrapolation":
            cells[run], against[run] = None, None
            continue
        r = representation.ratio(fresh, teacher, run)
        cells[run] = (r, verdict(r, None, verdict_limit(fresh[(fresh["teacher"] == teacher).to_numpy()], run)))
        against[run] = representation.versus(fresh, teacher, "natural", run)
    seeds = tuple(sorted(int(x) for x in set(fresh.loc[fresh["teacher"] == teacher, "seed"])))
    return Row("pick", teacher, title, FRESH_STUDY, seeds, {"goal-reward": cells}, {"goal-reward": against})


def _on_fresh_seeds(rows: list[Row], fresh: pd.DataFrame) -> list[Row]:
    """``rows`` with the goal-reward zero-shot cell of each curriculum the FRESH rerun ``fresh`` holds, and its
    comparison with the natural curriculum, taken on the rerun's seeds (`FRESH`)."""
    fresh = fresh[(fresh["reading"] == "goal-reward").to_numpy()]
    out = []
    for row in rows:
        if row.name not in set(fresh["teacher"]) or "goal-reward" not in row.cells or row.where == FRESH_STUDY:
            out.append(row)
            continue
        ratio = representation.ratio(fresh, row.name, "zero-shot")
        cells = {**row.cells, "goal-reward": {**row.cells["goal-reward"], "zero-shot": (ratio, verdict(ratio))}}
        against = None if row.kind == "natural" else representation.versus(fresh, row.name, "natural", "zero-shot")
        natural_cells = {**row.natural, "goal-reward": {**row.natural["goal-reward"], "zero-shot": against}}
        seeds = tuple(sorted(int(s) for s in set(fresh.loc[fresh["teacher"] == row.name, "seed"])))
        out.append(row._replace(cells=cells, natural=natural_cells, fresh=seeds))
    return out


def best_frozen(study: pd.DataFrame):
    """The teachers study's best frozen teacher in teachers.csv's rows ``study`` (one reading): of the teachers
    the main runs do not run (`study_only`), in the CSV's order, the `closest` on the zero-shot episodes; None
    where there is none. The headline picks its best blind teacher and its best with priors by the same rule."""
    frozen = study_only(study[study["experiment"] == "zero-shot"])
    if frozen.empty:
        return None
    return closest(frozen, "zero-shot", list(dict.fromkeys(frozen["teacher"])))
