"""The numbers of the `search` study from results/search.csv.gz alone: how far curricula can take the student
below target-only, for a teacher that knows the target exactly, or only its rooms, and what share of that saving
a teacher attains (`judge`).

Every number is a stage-2 number: measured on seeds that took no part in selecting the curricula. A ratio is the
mean over stage-2 seeds of each seed's mean curriculum cost over the mean of its mean paired target-only cost,
with a 95% bootstrap interval over seeds (`curgen.analysis.stats`). Means over tasks are weighted: a task weighs its
(start room, goal room) pair's number of tasks (`curgen.world.gridworld.pair_population`: 600 same-room, 625
otherwise) over the pair's sampled tasks, so each relation weighs its share of the 9900 tasks (same 2400, adjacent
5000, diagonal 2500) although the sample holds equally many tasks of each, and the test pair (top-left to
bottom-right) weighs 625 of the diagonal 2500. The markdown of these numbers is the report's
(`curgen.report.tables.search_table`, `long_table`; a judgement's cell `curgen.report.format.share_text`).

The limits (`LIMITS`): per room pair, the one curriculum cheapest over the pair's sampled tasks on the stage-1
seeds among those of at most 3 sources (rooms-only) or of at most 5, the CMDP's cap (rooms-cap: the rooms-level
reference, `ROOMS_REFERENCE`); per task, the cross-fitted best of its stage-1 top 3 (per-task) or of those and the
beam's 4- and 5-source curricula, on the beam's tasks only (per-task-cap: the limit of every learned teacher,
`YARDSTICK`, since each sees the target's cells); and the natural and the transferred curricula.
"""

from __future__ import annotations

import re
import weakref
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from curgen import results as stored
from curgen.analysis.stats import (
    CI_SEED,
    LEVEL,
    N_RESAMPLES,
    Comparison,
    Interval,
    bootstrap_means,
    comparison,
    percentile_interval,
    ratio_of_means,
    resample_seeds,
)
from curgen.results import load as results_load
from curgen.world import gridworld as gw

POPULATION: dict[str, int] = {gw.pair_name(pair): gw.pair_population(pair) for pair in gw.ROOM_PAIRS}
"""Room pair, named as search.csv's ``pair`` column ('TL>BR') -> its number of target tasks."""
TEST_PAIR = gw.pair_name(gw.TEST_PAIR)
"""The extrapolation test pair as search.csv names it."""


def _tasks_of(relation: str) -> int:
    return sum(gw.pair_population(pair) for pair in gw.ROOM_PAIRS if gw.pair_relation(pair) == relation)


SCOPES: dict[str, str] = {**{rel: f"{rel} rooms ({_tasks_of(rel)})" for rel in gw.RELATIONS},
                          "all": f"all {sum(POPULATION.values())}",
                          "test": f"test, {TEST_PAIR} ({POPULATION[TEST_PAIR]})"}
"""Scope -> its row label: the three relations, every task, and the test pair."""
TOP = r"top-\d+"
LONG = r"long-\d+"


def load(results: Path) -> pd.DataFrame:
    """results/search.csv.gz, validated against its schema."""
    return results_load(results, "search", "search")


def load_optional(results: Path) -> pd.DataFrame | None:
    """`load`, or None where results holds no search.csv: for the tables and figures that add the search's limits
    when it was run."""
    return load(results) if stored.csv_path(results, "search").exists() else None


def in_scope(df: pd.DataFrame, scope: str) -> pd.DataFrame:
    """The rows of ``df`` whose task lies in ``scope`` (a key of SCOPES)."""
    if scope not in SCOPES:
        raise ValueError(f"scope {scope!r} is unknown: choose from {list(SCOPES)}")
    if scope == "all":
        return df
    if scope == "test":
        return df[df["pair"] == TEST_PAIR]
    return df[df["relation"] == scope]


def _weights(rows: pd.DataFrame) -> pd.Series:
    """Each row's task weight: its pair's population over the pair's tasks among ``rows``."""
    sampled = rows.groupby("pair")["task"].transform("nunique")
    return rows["pair"].map(POPULATION) / sampled


def per_seed(rows: pd.DataFrame) -> np.ndarray:
    """Weighted mean cost and weighted mean paired target-only cost of each seed, float64 (n_seeds, 2), seeds
    ascending, from stage-2 rows of one curriculum kind."""
    w = _weights(rows)
    sums = pd.DataFrame({"seed": rows["seed"], "w": w, "cost": w * rows["cost"], "base": w * rows["baseline_cost"]})
    sums = sums.groupby("seed")[["w", "cost", "base"]].sum()
    return np.column_stack([sums["cost"] / sums["w"], sums["base"] / sums["w"]])


def paired_ratio(rows: pd.DataFrame) -> Interval:
    """(ratio, low, high): weighted cost over weighted target-only cost, 95% bootstrap over seeds."""
    return bootstrap_means(per_seed(rows))


def cross_fitted_best(stage2: pd.DataFrame, kinds: list[str] | None = None, label: str = "best") -> pd.DataFrame:
    """Per task, the best of its candidates ``kinds`` (default: its stage-1 top-k, in rank order), chosen without
    letting a seed both choose and measure: the stage-2 seeds (ascending) are split into alternate halves, and a
    seed of one half gets the candidate with the lowest mean cost on the other half (ties to the earlier of
    ``kinds``). Tasks lacking any of ``kinds`` are left out. Returns those rows, kind ``label``."""
    if kinds is None:
        present = [k for k in stage2["kind"].unique() if re.fullmatch(TOP, k)]
        kinds = sorted(present, key=lambda k: int(k.removeprefix("top-")))
    rows = stage2[stage2["kind"].isin(kinds)]
    complete = rows.groupby("task")["kind"].nunique() == len(kinds)
    rows = rows[rows["task"].isin(complete.index[complete])]
    seeds = sorted(rows["seed"].unique())
    if len(seeds) < 2:
        raise ValueError("cross_fitted_best needs at least 2 stage-2 seeds")
    rows = rows.assign(half=rows["seed"].map({s: i % 2 for i, s in enumerate(seeds)}),
                       rank=rows["kind"].map({k: i for i, k in enumerate(kinds)}))
    means = rows.groupby(["task", "half", "rank"], as_index=False)["cost"].mean()
    # idxmin keeps the first minimum, and the frame is sorted by rank within (task, half).
    chosen = means.loc[means.groupby(["task", "half"])["cost"].idxmin(), ["task", "half", "rank"]]
    chosen = chosen.assign(half=1 - chosen["half"])  # what one half chose serves the other
    picked = rows.merge(chosen, on=["task", "half", "rank"])
    return picked.drop(columns=["half", "rank"]).assign(kind=label)


def cap_kinds(stage2: pd.DataFrame) -> list[str]:
    """The candidates of the per-task limit at the cap among ``stage2``'s kinds: the stage-1 top-k in rank order,
    then the beam's long-L by length (each of at most long_max_sources sources)."""
    kinds = set(stage2["kind"])
    top = sorted((k for k in kinds if re.fullmatch(TOP, k)), key=lambda k: int(k.removeprefix("top-")))
    return top + sorted((k for k in kinds if re.fullmatch(LONG, k)), key=lambda k: int(k.removeprefix("long-")))


def _stage2(df: pd.DataFrame, derived: tuple[str, ...] = ("best", "long-best")) -> pd.DataFrame:
    """The stage-2 rows of ``df`` and the cross-fitted kinds ``derived``: 'best' (per task, of its stage-1 top k)
    and 'long-best' (per beam task, of those and the beam's longer curricula)."""
    stage2 = df[df["stage"] == "stage2"]
    frames = [stage2]
    if "best" in derived:
        frames.append(cross_fitted_best(stage2))
    beam = beam_tasks(stage2)
    if "long-best" in derived and beam:
        on_beam = stage2[stage2["task"].isin(beam)]
        frames.append(cross_fitted_best(on_beam, cap_kinds(on_beam), "long-best"))
    return pd.concat(frames, ignore_index=True)


def beam_tasks(rows: pd.DataFrame) -> set[int]:
    """The tasks of ``rows`` that the beam search ran (those with a long-L curriculum)."""
    long = [k for k in rows["kind"].unique() if k.startswith("long-")]
    return set(rows.loc[rows["kind"].isin(long), "task"])


def relative_ratio(rows: pd.DataFrame, reference: pd.DataFrame) -> Interval:
    """Weighted mean cost of ``rows`` over that of ``reference`` (same tasks and seeds), 95% CI over seeds."""
    return bootstrap_means(np.column_stack([per_seed(rows)[:, 0], per_seed(reference)[:, 0]]))


def relative_comparison(rows: pd.DataFrame, reference: pd.DataFrame) -> Comparison:
    """Two kinds' stage-2 rows on the same tasks and seeds (`stats.comparison` of their weighted per-seed means):
    the ratio of their ratios to target-only, its interval, and the seeds on which ``rows`` is the cheaper."""
    mine, theirs = per_seed(rows), per_seed(reference)
    if len(mine) != len(theirs) or set(rows["task"]) != set(reference["task"]):
        raise ValueError("a relative comparison needs the same tasks and seeds in both kinds")
    return comparison(np.column_stack([mine, theirs]))


def stage1_ratio(rows: pd.DataFrame) -> float:
    """Weighted stage-1 ratio of one kind's stage-1 rows (sums over the stage-1 seeds): no interval, the point
    is how far it sits below the same curricula's stage-2 ratio (the winner's curse)."""
    w = _weights(rows)
    return float((w * rows["cost"]).sum() / (w * rows["baseline_cost"]).sum())


def cap_picks(df: pd.DataFrame, reading: str) -> pd.DataFrame:
    """The rooms-level curriculum at the cap of each room pair for ``reading``, from search.csv's rows ``df``: one
    row per pair (search.csv's order) with columns relation, pair, curriculum, and ratio, its stage-1 cost over the
    rooms-only curriculum's (the cheapest of at most 3 sources: the pair's sampled tasks, the stage-1 seeds; 1
    where the cap's pick is the rooms-only curriculum)."""
    pairs = df[(df["reading"] == reading) & (df["stage"] == "stage1-pair")]
    cap = pairs[pairs["kind"] == "rooms-cap"]
    short = pairs[pairs["kind"] == "pair"].sort_values("cost", kind="stable").drop_duplicates("pair")
    short = short.set_index("pair")["cost"]
    return pd.DataFrame({"relation": cap["relation"].to_numpy(), "pair": cap["pair"].to_numpy(),
                         "curriculum": cap["curriculum"].to_numpy(),
                         "ratio": [cost / short[p] for p, cost in zip(cap["pair"], cap["cost"], strict=True)]})


def ratios(df: pd.DataFrame) -> pd.DataFrame:
    """Every ratio to target-only of the report and the figure, stage 2: one row per (reading, scope, kind) with
    columns reading, scope, kind, tasks, ratio, low, high. Kinds: natural, rooms-only, rooms-cap, top-1, best
    (per-task, cross-fitted), transfer (test scope only), long-L (the beam's best L-source curricula), long-best
    (per beam task, cross-fitted at the cap) and beam-top-1 (top-1 on the beam's tasks, to compare with them).
    Plus kind target-only, whose ratio columns hold its mean steps."""
    rows = []
    for reading in dict.fromkeys(df["reading"]):
        stage2 = _stage2(df[df["reading"] == reading])
        beam = beam_tasks(stage2)
        stage2 = pd.concat([stage2, stage2[(stage2["kind"] == "top-1") & stage2["task"].isin(beam)]
                            .assign(kind="beam-top-1")], ignore_index=True)
        for scope in SCOPES:
            part = in_scope(stage2, scope)
            for kind in dict.fromkeys(part["kind"]):
                if kind == "transfer" and scope != "test":
                    continue  # it exists for the test pair alone
                sub = part[part["kind"] == kind]
                if kind == "target-only":
                    estimate = bootstrap_means(per_seed(sub)[:, 1])
                else:
                    estimate = paired_ratio(sub)
                rows.append({"reading": reading, "scope": scope, "kind": kind, "tasks": sub["task"].nunique(),
                             "ratio": estimate[0], "low": estimate[1], "high": estimate[2]})
    return pd.DataFrame(rows)


LIMITS = {"natural": "natural", "rooms-only": "rooms-only", "rooms-cap": "rooms-cap", "per-task": "best",
          "per-task-cap": "long-best", "transfer": "transfer"}
"""Names of `attainable`'s limits -> the kinds they are measured by. rooms-only and per-task pick among curricula
of at most 3 sources; rooms-cap and per-task-cap among those of at most 5, the CMDP's cap (per-task-cap on the
beam's tasks alone, 16 per stratum)."""
YARDSTICK = "per-task-cap"
"""The limit a learned teacher's share of the attainable saving is taken against: what a teacher that knows the
target exactly could reach with the curricula the CMDP lets it build (up to 5 sources). Every learned teacher here
sees the target's cells and may choose a curriculum per task, so it is held to the per-task limit."""
ROOMS_REFERENCE = "rooms-cap"
"""The rooms-level reference: one curriculum per room pair, up to 5 sources. It is the yardstick of a curriculum
that chooses by the rooms alone (the natural curriculum) and a reference for the others, not a limit of theirs:
a teacher that chooses per task can pass it."""
MIN_SAVING = 0.05
"""No share is given where the limit saves less than this fraction of target-only's cost: a share then divides by
a saving within the noise of either ratio (shares of -800% and more under the literal reading)."""


def attainable(results: Path, reading: str, scope: str) -> dict[str, float]:
    """The ratios to target-only against which a teacher's saving is measured, for ``reading`` and ``scope`` ('all':
    every task, weighted; 'test': the test pair; or a relation): 'rooms-cap' (the limit for a teacher that knows
    only the rooms and builds up to 5 sources, which a learned teacher's share should be taken against, see
    `judge`), 'rooms-only' (the same among at most 3 sources), 'per-task' and, where the beam ran,
    'per-task-cap' (a teacher that knows the task exactly), 'natural', and for 'test' also 'transfer'."""
    df = load(results)
    if reading not in set(df["reading"].unique()):
        raise ValueError(f"reading {reading!r} is not in search.csv: it has {list(dict.fromkeys(df['reading']))}")
    if scope not in SCOPES:
        raise ValueError(f"scope {scope!r} is unknown: choose from {list(SCOPES)}")
    table = ratios(df[df["reading"] == reading])
    table = table[table["scope"] == scope]
    by_kind = dict(zip(table["kind"], table["ratio"], strict=True))
    return {name: float(by_kind[kind]) for name, kind in LIMITS.items() if kind in by_kind}


def share_of_saving(ratio: float, limit: float) -> float:
    """Share of the attainable saving a curriculum with ``ratio`` (its cost over target-only) realises:
    (1 - ratio) / (1 - limit), 1 at the limit, 0 at target-only, negative when it costs more than target-only.
    NaN when the limit saves nothing (limit >= 1): there is no saving to share."""
    if limit >= 1:
        return float("nan")
    return (1.0 - ratio) / (1.0 - limit)


def limit_intervals(df: pd.DataFrame, limit: str = YARDSTICK,
                    scopes: tuple[str, ...] = ("all", "test")) -> dict[tuple[str, str], Interval]:
    """(reading, scope) -> ``limit`` (a key of LIMITS) with its interval, for each of ``scopes`` (keys of SCOPES;
    by default every task, 'all', and the test pair, 'test') where the limit has rows, from the rows of
    search.csv: the ratio `ratios` gives the limit's kind, measured on the limit's own rows alone (`limit_rows`'
    rows), without the search's other kinds."""
    if limit not in LIMITS:
        raise ValueError(f"limit {limit!r} is unknown: choose from {list(LIMITS)}")
    kind = LIMITS[limit]
    found = {}
    for reading in dict.fromkeys(df["reading"]):
        stage2 = _stage2(df[df["reading"] == reading], (kind,) if kind in ("best", "long-best") else ())
        for scope in scopes:
            if kind == "transfer" and scope != "test":
                continue  # it exists for the test pair alone
            rows = in_scope(stage2, scope)
            rows = rows[rows["kind"] == kind]
            if len(rows):
                found[(reading, scope)] = paired_ratio(rows)
    return found


_FOUND: dict[tuple, dict[tuple[str, str], Interval]] = {}
"""`search_limits`' answers by (version of search.csv, limit, scopes): each bootstraps the limit's ratios, and the
report's tables and the figures ask for the same ones many times."""


def search_limits(results: Path, limit: str = YARDSTICK,
                  scopes: tuple[str, ...] = ("all", "test")) -> dict[tuple[str, str], Interval]:
    """`limit_intervals` of results/search.csv.gz (a copy; computed once per version of the file,
    `curgen.results.file_key`); empty where results holds no search.csv."""
    version = stored.file_key(stored.csv_path(results, "search"))
    if version is None:
        return {}
    key = (version, limit, tuple(scopes))
    if key not in _FOUND:
        _FOUND[key] = limit_intervals(load(results), limit, tuple(scopes))
    return dict(_FOUND[key])


def limit_values(interval: Interval | None) -> tuple[float, ...]:
    """The finite ends and estimate of ``interval``, what a panel's y-range must hold to show it (none for None)."""
    return () if interval is None else tuple(v for v in interval if np.isfinite(v))


def rooms_only_limits(df: pd.DataFrame) -> dict[tuple[str, str], Interval]:
    """`limit_intervals` of the rooms-only limit (at most 3 sources): the lowest ratio to target-only a teacher
    that knows only the target's rooms could reach with such curricula."""
    return limit_intervals(df, "rooms-only")


def scope_of(experiment: str) -> str:
    """The scope whose limit a run's ratio is held against: every task ('all') for the runs on interpolation's
    targets (interpolation and its longer run), the test pair ('test') for the runs measured on the test tasks
    (extrapolation, zero-shot)."""
    return "all" if experiment in ("interpolation", "long-run") else "test"


# --- a curriculum against a limit, on the same population ---

POPULATIONS = ("tasks", "pairs")
"""How `judge` puts a curriculum's rows on its limit's population: 'tasks', only the rows on the limit's sampled
tasks, each task weighted as the limit weighs it; 'pairs', every row in the scope, each room pair weighted by its
population share as the limit weighs its pairs."""
_PAIR_NAMES = np.array([gw.pair_name(pair) for pair in gw.ROOM_PAIRS])
_PAIR_INDEX = np.array([[gw.ROOM_PAIRS.index((start, goal)) for goal in range(4)] for start in range(4)])
"""(start room, goal room) -> the index of their pair in gridworld.ROOM_PAIRS."""


def pair_of(tasks) -> np.ndarray:
    """The room pair of each task id, named as search.csv's ``pair`` column ('TL>BR'): str (n,)."""
    rooms = gw.ROOM_OF[gw.TASKS[np.asarray(tasks, dtype=np.int64)]]
    return _PAIR_NAMES[_PAIR_INDEX[rooms[:, 0], rooms[:, 1]]]


class Judgement(NamedTuple):
    """A curriculum's cost against a limit's, on the same population of targets (`judge`)."""

    status: str
    """'share': ``share`` says it; 'beyond': the curriculum's ratio is below the limit's (a share above 100%
    only says the limit is not one); 'no saving': the limit's interval reaches 1, so no saving is shown to be
    attainable and a share would divide by noise; 'little': the limit saves less than `MIN_SAVING` of
    target-only's cost, too little for a share to mean anything."""
    share: Interval
    """(1 - ratio) / (1 - limit) and its 95% interval, resampling the curriculum's and the limit's seeds apart."""
    ratio: Interval
    """The curriculum's cost over its paired target-only cost on the limit's population, 95% CI over its seeds."""
    limit: Interval
    """The limit's ratio to target-only (as `ratios` has it), 95% CI over the stage-2 seeds."""
    tasks: int
    """Distinct target tasks of the curriculum's rows that entered."""
    population: str
    """How the rows were put on the limit's population: a value of POPULATIONS."""


_LIMIT_ROWS: dict[tuple[int, str, str, str], tuple[weakref.ref, pd.DataFrame]] = {}
"""`limit_rows` already taken, by (id of the search frame, reading, scope, limit), with a weak reference that
tells the same frame from a later one at the same address. The report judges some three hundred curricula
against a handful of limits, and cross-fitting a limit's rows is most of a judgement's cost."""


def limit_rows(search: pd.DataFrame, reading: str, scope: str, limit: str = YARDSTICK) -> pd.DataFrame:
    """The stage-2 rows of search.csv (``search``) that measure ``limit`` (a key of LIMITS) for ``reading`` on
    ``scope`` (a key of SCOPES). A pure function of a frame nobody edits in place (`curgen.results.load` hands
    every reader the same one), so the rows for one frame are taken once (`_LIMIT_ROWS`); do not edit them."""
    if limit not in LIMITS:
        raise ValueError(f"limit {limit!r} is unknown: choose from {list(LIMITS)}")
    if scope not in SCOPES:
        raise ValueError(f"scope {scope!r} is unknown: choose from {list(SCOPES)}")
    key = (id(search), reading, scope, limit)
    taken = _LIMIT_ROWS.get(key)
    if taken is None or taken[0]() is not search:
        for gone in [k for k, (frame, _) in _LIMIT_ROWS.items() if frame() is None]:
            del _LIMIT_ROWS[gone]  # rows of a frame no longer in use
        _LIMIT_ROWS[key] = taken = (weakref.ref(search), _limit_rows(search, reading, scope, limit))
    return taken[1]


def _limit_rows(search: pd.DataFrame, reading: str, scope: str, limit: str) -> pd.DataFrame:
    """`limit_rows`, taken."""
    df = search[search["reading"] == reading]
    if df.empty:
        raise ValueError(f"reading {reading!r} is not in search.csv: it has {list(dict.fromkeys(search['reading']))}")
    kind = LIMITS[limit]
    rows = in_scope(_stage2(df, (kind,) if kind in ("best", "long-best") else ()), scope)
    rows = rows[rows["kind"] == kind]
    if rows.empty:
        raise ValueError(f"limit {limit!r} has no rows for scope {scope!r} in search.csv")
    return rows


def against_natural(search: pd.DataFrame, reading: str, scope: str, limit: str) -> Comparison:
    """``limit`` (a key of LIMITS) against the natural curriculum on the limit's own tasks and stage-2 seeds, for
    ``reading`` on ``scope``: `relative_comparison` of the two kinds' rows."""
    rows = limit_rows(search, reading, scope, limit)
    natural = limit_rows(search, reading, scope, "natural")
    return relative_comparison(rows, natural[natural["task"].isin(set(rows["task"]))])


def matched_per_seed(rows: pd.DataFrame, reference: pd.DataFrame, population: str) -> tuple[np.ndarray, int]:
    """Each seed's weighted mean cost and weighted mean paired target-only cost of a curriculum's ``rows``
    (columns seed, task, cost or source_steps and target_steps, baseline_cost), put on the population of
    ``reference`` (a limit's stage-2 rows, `limit_rows`) as ``population`` says (a value of POPULATIONS): float64
    (n_seeds, 2), seeds ascending, and the number of distinct tasks that entered.

    'tasks': rows on the reference's tasks only, first averaged per (seed, task) so a task met twice in a seed
    counts once, then weighted as `per_seed` weighs the reference's tasks (its pair's population over the pair's
    tasks in the reference), over the tasks each seed has. 'pairs': rows on the reference's room pairs, averaged
    per (seed, pair), then weighted by the pair's population (`POPULATION`), over the pairs each seed has."""
    if population not in POPULATIONS:
        raise ValueError(f"population {population!r} is unknown: choose from {list(POPULATIONS)}")
    cost = rows["cost"] if "cost" in rows else rows["source_steps"] + rows["target_steps"]
    frame = pd.DataFrame({"seed": rows["seed"].to_numpy(), "task": rows["task"].to_numpy(),
                          "pair": pair_of(rows["task"]), "cost": cost.to_numpy(dtype=np.float64),
                          "base": rows["baseline_cost"].to_numpy(dtype=np.float64)})
    if population == "tasks":
        frame = frame[frame["task"].isin(set(reference["task"]))]
        sampled = reference.drop_duplicates("task")
        unit, weight = "task", pd.Series((sampled["pair"].map(POPULATION)
                                          / sampled.groupby("pair")["task"].transform("size")).to_numpy(),
                                         index=sampled["task"].to_numpy())
    else:
        frame = frame[frame["pair"].isin(set(reference["pair"]))]
        unit, weight = "pair", pd.Series(POPULATION)
    if frame.empty:
        raise ValueError(f"no row of the curriculum lies on the limit's {'tasks' if unit == 'task' else 'room pairs'}")
    means = frame.groupby(["seed", unit], as_index=False)[["cost", "base"]].mean()
    w = means[unit].map(weight).to_numpy(dtype=np.float64)
    sums = pd.DataFrame({"seed": means["seed"], "w": w, "cost": w * means["cost"], "base": w * means["base"]})
    sums = sums.groupby("seed")[["w", "cost", "base"]].sum()
    return np.column_stack([sums["cost"] / sums["w"], sums["base"] / sums["w"]]), int(frame["task"].nunique())


def share_interval(curriculum: np.ndarray, limit: np.ndarray, level: float = LEVEL,
                   n_resamples: int = N_RESAMPLES, seed: int = CI_SEED) -> Interval:
    """The share of the attainable saving, (1 - r_c) / (1 - r_l) with r the `ratio_of_means` of per-seed (cost,
    target-only cost) pairs of the curriculum (``curriculum``: float (n, 2)) and of the limit (``limit``: float
    (m, 2)), and its bootstrap interval: each resample draws the curriculum's seeds and the limit's seeds apart
    (they are different seeds, measured apart), with two streams, so that even when n == m the two draws are not
    the same indices. Resamples in which the limit saves nothing have no share and are left out (few of them
    wherever the limit's own interval lies below 1); NaN bounds when either has a single seed or no resample
    keeps a saving. The quantiles are `stats.percentile_interval`'s for the fewer of the two samples' seeds, min(n,
    m), the one that widens the interval most and so what its coverage rests on; its ``seeds`` is that number."""
    curriculum, limit = np.asarray(curriculum, dtype=np.float64), np.asarray(limit, dtype=np.float64)
    estimate = share_of_saving(ratio_of_means(curriculum), ratio_of_means(limit))
    seeds = min(len(curriculum), len(limit))
    if seeds < 2:
        return Interval(estimate, float("nan"), float("nan"), seeds)
    c = curriculum[resample_seeds(len(curriculum), n_resamples, seed)].mean(axis=1)
    m = limit[resample_seeds(len(limit), n_resamples, seed + 1)].mean(axis=1)
    saving = 1.0 - m[:, 0] / m[:, 1]
    kept = saving > 0
    if not kept.any():
        return Interval(estimate, float("nan"), float("nan"), seeds)
    resampled = (1.0 - c[kept, 0] / c[kept, 1]) / saving[kept]
    return Interval(estimate, *percentile_interval(resampled, seeds, level), seeds)


def judge(rows: pd.DataFrame, search: pd.DataFrame, reading: str, scope: str, limit: str = YARDSTICK,
          population: str | None = None) -> Judgement:
    """A curriculum's share of the saving attainable under ``limit`` (a key of LIMITS; default the learned
    teachers' YARDSTICK), on the limit's own population of targets.

    ``rows``: the curriculum's measured rows (seed, task, cost or source_steps and target_steps, baseline_cost),
    e.g. a run's last 500 episodes or zero-shot's frozen episodes (`curgen.analysis.selection` picks them);
    ``search``: search.csv's rows (`load`); ``scope``: a key of SCOPES, the limit's targets (`scope_of` a run);
    ``population``: a value of POPULATIONS, by default 'tasks' for the test pair and 'pairs' otherwise:

    - on the test pair, the search measured its limits on a sample of the 625 test tasks, and a run measured on
      test tasks (zero-shot's 625, extrapolation's test phase) holds those tasks too: restricting the run to
      them compares the two on the very same targets, which removes the task-sampling difference between a
      48-task and a 625-task mean (worth several points of share);
    - over every task (or a relation), a run's targets are drawn from all 9900 (interpolation's last 500
      episodes of a shuffle) and meet the search's 192 sampled tasks a few times per seed at most, too few to
      restrict to; both the limit's weighted mean and the run's pair-weighted mean estimate the same quantity,
      the mean over the scope's tasks with each room pair at its population share, so the run is reweighted to
      exactly those pair shares (each seed's pair means, weighted by POPULATION), not left to its own draw.

    The share's interval resamples the curriculum's seeds and the limit's stage-2 seeds apart (`share_interval`);
    the task samples themselves are held fixed, as in every interval of the study. The status is 'no saving'
    where the limit's ratio interval reaches 1 (the attainable saving's interval does not exclude 0), 'little' where
    the limit saves less than `MIN_SAVING`, 'beyond' where the curriculum's ratio is below the limit's, 'share'
    otherwise."""
    if population is None:
        population = "tasks" if scope == "test" else "pairs"
    reference = limit_rows(search, reading, scope, limit)
    mine, tasks = matched_per_seed(rows, reference, population)
    theirs = per_seed(reference)
    ratio, bound = bootstrap_means(mine), bootstrap_means(theirs)
    share = share_interval(mine, theirs)
    if not bound.high < 1:
        status = "no saving"
    elif 1 - bound.estimate < MIN_SAVING:
        status = "little"
    elif ratio.estimate < bound.estimate and not np.isclose(ratio.estimate, bound.estimate, rtol=1e-9, atol=0.0):
        status = "beyond"  # below the limit by more than float rounding (the limit's own rows are at it)
    else:
        status = "share"
    return Judgement(status, share, ratio, bound, tasks, population)
