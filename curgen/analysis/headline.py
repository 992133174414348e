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
from curgen.analysis.selection import study_only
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
    blind, priors, literature = (roster.blind(frozen["teacher"]), roster.with_priors(frozen["teacher"]),
                                 roster.from_literature(frozen["teacher"]))
    picks: dict[str, str] = {}
    if blind:
        picks[PICKS[0]] = closest(frozen, "zero-shot", blind).teacher
    if priors:
        picks[PICKS[1]] = closest(frozen, "zero-shot", priors).teacher
    if literature and closest(frozen, "zero-shot", literature).teacher not in picks.values():
        picks[PICKS[2]] = closest(frozen, "zero-shot", literature).teacher
    for title, teacher in picks.items():
        rows.append(_row("pick", title, "teachers study", in_study, study_natural, teacher, readings))
    rows.append(_row("natural", "", "main runs", main_natural, None, "natural", readings))
    if csv_path(results, FRESH).exists():
        rows = _on_fresh_seeds(rows, load(results, FRESH))
    if csv_path(results, "search").exists():
        search = limits.load(results)
        rows += [_limit_row(search, results, name, readings) for name in LIMITS]
    return rows


def _on_fresh_seeds(rows: list[Row], fresh: pd.DataFrame) -> list[Row]:
    """``rows`` with the goal-reward zero-shot cell of each curriculum the FRESH rerun ``fresh`` holds, and its
    comparison with the natural curriculum, taken on the rerun's seeds (`FRESH`)."""
    fresh = fresh[(fresh["reading"] == "goal-reward").to_numpy()]
    out = []
    for row in rows:
        if row.name not in set(fresh["teacher"]) or "goal-reward" not in row.cells:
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
