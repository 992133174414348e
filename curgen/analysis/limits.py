"""The numbers of the `search` study from results/search.csv.gz alone: how far short curricula can take
the student below target-only, for a teacher that knows the target exactly, or only its rooms, and what share of
that saving a teacher attains.

Every number is a stage-2 number: measured on seeds that took no part in selecting the curricula. A ratio is the
mean over stage-2 seeds of each seed's mean curriculum cost over the mean of its mean paired target-only cost,
with a 95% percentile bootstrap over seeds (`curgen.analysis.stats`). Means over tasks are weighted: a task weighs its
(start room, goal room) pair's number of tasks (`curgen.world.gridworld.pair_population`: 600 same-room, 625
otherwise) over the pair's sampled tasks, so each relation weighs its share of the 9900 tasks (same 2400, adjacent
5000, diagonal 2500) although the sample holds equally many tasks of each, and the test pair (top-left to
bottom-right) weighs 625 of the diagonal 2500. The markdown of these numbers is the report's
(`curgen.report.tables.search_table`, `long_table`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.stats import Interval, bootstrap_means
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


def load(results: Path) -> pd.DataFrame:
    """results/search.csv.gz, validated against its schema."""
    return results_load(results, "search", "search")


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
        present = stage2.loc[stage2["kind"].str.fullmatch(TOP), "kind"].unique()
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


def _stage2(df: pd.DataFrame) -> pd.DataFrame:
    stage2 = df[df["stage"] == "stage2"]
    return pd.concat([stage2, cross_fitted_best(stage2)], ignore_index=True)


def beam_tasks(rows: pd.DataFrame) -> set[int]:
    """The tasks of ``rows`` that the beam search ran (those with a long-L curriculum)."""
    return set(rows.loc[rows["kind"].str.startswith("long-"), "task"])


def relative_ratio(rows: pd.DataFrame, reference: pd.DataFrame) -> Interval:
    """Weighted mean cost of ``rows`` over that of ``reference`` (same tasks and seeds), 95% CI over seeds."""
    return bootstrap_means(np.column_stack([per_seed(rows)[:, 0], per_seed(reference)[:, 0]]))


def stage1_ratio(rows: pd.DataFrame) -> float:
    """Weighted stage-1 ratio of one kind's stage-1 rows (sums over the stage-1 seeds): no interval, the point
    is how far it sits below the same curricula's stage-2 ratio (the winner's curse)."""
    w = _weights(rows)
    return float((w * rows["cost"]).sum() / (w * rows["baseline_cost"]).sum())


def ratios(df: pd.DataFrame) -> pd.DataFrame:
    """Every ratio to target-only of the report and the figure, stage 2: one row per (reading, scope, kind) with
    columns reading, scope, kind, tasks, ratio, low, high. Kinds: natural, rooms-only, top-1, best (per-task,
    cross-fitted), transfer (test scope only), long-L (the beam's best L-source curricula) and beam-top-1 (top-1
    on the beam's tasks, to compare with them). Plus kind target-only, whose ratio columns hold its mean steps."""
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


LIMITS = {"natural": "natural", "rooms-only": "rooms-only", "per-task": "best", "transfer": "transfer"}
"""Names of `attainable`'s limits -> the kinds they are measured by."""


def attainable(results: Path, reading: str, scope: str) -> dict[str, float]:
    """The ratios to target-only against which a teacher's saving is measured, for ``reading`` and ``scope`` ('all':
    every task, weighted; 'test': the test pair; or a relation): 'rooms-only' (the limit for a teacher that knows
    only the rooms, which a learned teacher's share should be taken against), 'per-task' (a teacher that knows the
    task exactly), 'natural', and for 'test' also 'transfer'."""
    df = load(results)
    if reading not in set(df["reading"]):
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


def rooms_only_limits(df: pd.DataFrame) -> dict[tuple[str, str], Interval]:
    """(reading, scope) -> the rooms-only limit with its interval: the lowest ratio to target-only a teacher that
    knows only the target's rooms could reach, over every task ('all') or on the test pair ('test'), from the
    rows of search.csv."""
    table = ratios(df)
    table = table[table["kind"] == LIMITS["rooms-only"]]
    return {(row.reading, row.scope): Interval(row.ratio, row.low, row.high) for row in table.itertuples()
            if row.scope in ("all", "test")}


def scope_of(experiment: str) -> str:
    """The scope whose limit a run's ratio is held against: every task ('all') for the runs on interpolation's
    targets (interpolation and its longer run), the test pair ('test') for the runs measured on the test tasks
    (extrapolation, zero-shot)."""
    return "all" if experiment in ("interpolation", "long-run") else "test"
