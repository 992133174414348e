"""The domain's selection rules, each stated once: which rows of the results frames (curgen.results' curriculum
schema) a crossing, a ratio or a mean is taken on. `curgen.analysis.stats` computes on what these hand it; the
report, the figures and the scripts call these rather than restate a rule.

    measured          extrapolation on its test phase, zero-shot on its frozen episodes, any other run whole
    last_episodes     the last LAST episodes of a learning run (of what is measured)
    first_episodes    the first LAST episodes of a run
    on_seeds          rows restricted to another study's seeds (the main runs on the ablation's)
    ablation_runs     the paper's teacher on the ablation's seeds beside every variant, for one run
    shorter_run       the long run's teacher in its 2000-episode ablation run
    per_seed_means    each seed's mean cost and mean paired target-only cost; paired_means, their means over seeds
    mean_steps        the target-only baseline's mean steps over seeds
    paired_ratio      their ratio with its interval over seeds; paired_ratio_of_ratios, one over another;
                      ratios_by, one per group of rows
    crossing          when a run's smoothed cost drops below target-only's for good
    crossing_limit    the episode a claim's crossing must come by, where it has one
    learns, verdict_limit   whether a curriculum learns, and so whether its verdict asks that crossing of it
    natural_by_relation   the natural curriculum on interpolation's targets, by room relation
    per_task_cheaper  the share of targets on which a curriculum's mean cost is below target-only's
    sweep_parts       each curriculum at each goal reward of the sensitivity sweep, as per-seed sums
    sweep_sums        rows of the sensitivity schema summed per seed and room relation
    summed_baseline_steps   target-only's mean steps over the episodes such rows sum
    summed_ratio      the paired ratio with its interval over seeds, from rows that each sum episodes (the sweep's,
                      the generalization curve's)
    companions        the curricula that are not learned, read from their CSVs, on one run's targets
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.curves import seed_matrix
from curgen.analysis.labels import FIXED
from curgen.analysis.stats import (
    LAST,
    Comparison,
    Crossing,
    Interval,
    bootstrap_ci,
    comparison,
    ratio_interval,
)
from curgen.analysis.stats import crossing as crossing_of
from curgen.results import SCHEMAS, SUMMED, csv_path, read_csv
from curgen.world.gridworld import RELATIONS

MEASURED_PHASE = {"extrapolation": "test", "zero-shot": "zero-shot"}
"""Run -> the one phase it is measured on. Extrapolation's test phase: Figure 1(c)'s averages restart where the
test tasks begin, and the train tasks before them are another distribution. Zero-shot's frozen episodes: its
train phase is the teacher learning, the claim is about what it builds afterwards without learning."""
CROSSING_LIMIT = 600
"""A crossing by this episode counts as the paper's "after having seen 300 tasks" (twice its figure)."""


def measured(part: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """The rows of ``part`` (one run's, or several runs' of ``experiment``) that its crossing and ratio are
    measured on: those of its MEASURED_PHASE, every row of a run without one."""
    phase = MEASURED_PHASE.get(experiment)
    return part if phase is None else part[part["phase"] == phase]


def last_episodes(part: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """The episodes a learning run's ratio is taken over: its last LAST, of those `measured`."""
    return measured(part[part["episode"] > part["episode"].max() - LAST], experiment)


def ratio_rows(part: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """The rows a run's ratio to target-only is taken over: every frozen episode of zero-shot, the last LAST
    measured episodes of a run that learns."""
    return measured(part, experiment) if experiment == "zero-shot" else last_episodes(part, experiment)


def first_episodes(part: pd.DataFrame) -> pd.DataFrame:
    """The first LAST episodes of a run: what its last LAST are set against to see whether it improves."""
    return part[part["episode"] < part["episode"].min() + LAST]


MAIN_RUNS = ("paper", "natural")
"""Curricula of the paper's main runs (seeds 0..9) that the teachers study also runs on its own seeds."""


def study_only(teachers: pd.DataFrame) -> pd.DataFrame:
    """The rows of teachers.csv without its runs of MAIN_RUNS: what a table or figure beside the main runs adds
    from the study, so that no curriculum's rows mix the main runs' seeds with the study's."""
    return teachers[~teachers["teacher"].isin(MAIN_RUNS)]


def on_seeds(rows: pd.DataFrame, of: pd.DataFrame) -> pd.DataFrame:
    """The rows of ``rows`` whose seed ``of`` has: e.g. the main runs on the seeds of the ablation, so that the
    paper's teacher is compared with the variants on the same targets and student seeds."""
    return rows[rows["seed"].isin(set(of["seed"]))]


def ablation_runs(main: pd.DataFrame, ablation: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """The paper's teacher (``main``, the rows of run ``experiment``) on the ablation's seeds, then every ablation
    variant's rows of that run."""
    return pd.concat([on_seeds(main, ablation), ablation[ablation["experiment"] == experiment]], ignore_index=True)


def shorter_run(long: pd.DataFrame, ablation: pd.DataFrame) -> pd.DataFrame:
    """The 2000-episode interpolation run, in the ablation's rows, of the teacher of the long run (long-run.csv's
    rows ``long``): the same targets and seeds, stopped earlier."""
    return ablation[(ablation["experiment"] == "interpolation") & ablation["teacher"].isin(set(long["teacher"]))]


def per_seed_means(df: pd.DataFrame) -> pd.DataFrame:
    """Each seed's mean ``cost`` and mean paired ``baseline_cost``: a frame indexed by seed, ascending, with those
    two columns."""
    return df.groupby("seed")[["cost", "baseline_cost"]].mean()


def paired_ratio(df: pd.DataFrame) -> Interval:
    """Mean ``cost`` over mean paired ``baseline_cost`` of a frame with a ``seed`` column: the ratio of per-seed
    means, and its bootstrap interval resampling seeds (`stats.ratio_interval`)."""
    return ratio_interval(per_seed_means(df).to_numpy())


def paired_means(df: pd.DataFrame) -> tuple[Interval, Interval, Interval]:
    """Mean ``cost``, mean paired ``baseline_cost`` and their ratio (`paired_ratio`) of a frame with a ``seed``
    column, each with its 95% bootstrap interval over seeds (`stats.bootstrap_ci` of the per-seed
    means)."""
    per_seed = per_seed_means(df)
    return (bootstrap_ci(per_seed["cost"].to_numpy()), bootstrap_ci(per_seed["baseline_cost"].to_numpy()),
            paired_ratio(df))


def mean_steps(df: pd.DataFrame) -> tuple[Interval, int]:
    """The mean of each seed's mean ``steps`` (the target-only baseline's rows) with its 95% bootstrap
    interval over seeds (`stats.bootstrap_ci`), and the number of seeds."""
    per_seed = df.groupby("seed")["steps"].mean().to_numpy()
    return bootstrap_ci(per_seed), len(per_seed)


def per_task_cheaper(df: pd.DataFrame) -> tuple[float, int]:
    """The share of the distinct targets of ``df`` on which the mean ``cost`` over the rows (the seeds that ran
    the target) is below their mean paired ``baseline_cost``, and the number of distinct targets."""
    per_task = df.groupby("task")[["cost", "baseline_cost"]].mean()
    return float((per_task["cost"] < per_task["baseline_cost"]).mean()), len(per_task)


def ratios_by(df: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """`paired_ratio` of each group of ``df``'s rows by the columns ``keys``, in order of first appearance: one
    row per group with the ``keys`` columns, then ratio, low and high."""
    rows = []
    for key, part in df.groupby(keys, sort=False):
        estimate, low, high = paired_ratio(part)
        rows.append({**dict(zip(keys, key if isinstance(key, tuple) else (key,), strict=True)),
                     "ratio": estimate, "low": low, "high": high})
    return pd.DataFrame(rows)


def paired_ratio_of_ratios(num: pd.DataFrame, den: pd.DataFrame) -> Interval:
    """``paired_ratio(num)`` over ``paired_ratio(den)``, and its 95% bootstrap interval resampling seeds
    with a seed's four means (cost and paired target-only cost of each frame) kept together. Both frames need the
    same seeds: the comparison is within seeds."""
    return paired_comparison(num, den).ratio


def paired_comparison(num: pd.DataFrame, den: pd.DataFrame) -> Comparison:
    """Two curricula's rows on the same seeds (and so the same targets and student seeds): `stats.comparison` of
    their per-seed means, the ratio of their ratios to target-only with its interval and the seeds on which
    ``num`` is the cheaper. Raises ValueError where their seeds differ."""
    return _compared(per_seed_means(num), per_seed_means(den))


def _compared(a: pd.DataFrame, b: pd.DataFrame) -> Comparison:
    """`stats.comparison` of two curricula's per-seed (cost, baseline_cost) means, indexed by seed; ValueError
    where their seeds differ."""
    if not a.index.equals(b.index):
        raise ValueError(f"a ratio of ratios needs the same seeds in both frames: {list(a.index)} and {list(b.index)}")
    return comparison(np.column_stack([a.to_numpy(), b.to_numpy()]))


def crossing(df: pd.DataFrame) -> Crossing:
    """`curgen.analysis.stats.crossing` of a run's rows (one reading, one curriculum; `measured` first where the
    run has a test phase): the episode from which its smoothed cost stays below the paired target-only cost.
    Episode numbers are the CSV's."""
    _, episodes, cost = seed_matrix(df, "cost")
    return crossing_of(cost, seed_matrix(df, "baseline_cost")[2], episodes)


def crossing_limit(experiment: str) -> int | None:
    """The episode by which a learning curriculum's crossing must come for the claim of ``experiment`` to hold:
    CROSSING_LIMIT for interpolation (the paper's "after having seen 300 tasks"), None for any other run, whose
    claim asks for no crossing. A verdict takes its limit from `verdict_limit`, which asks it of learners alone."""
    return CROSSING_LIMIT if experiment == "interpolation" else None


def learns(rows: pd.DataFrame) -> bool:
    """Whether the curriculum of ``rows`` (a results frame of one curriculum) is learned: its teacher is not one of
    the curricula that are not learned (`labels.FIXED`, the natural and random curricula). A teacher the catalog
    does not know (one of a user's own) is taken to learn."""
    return not set(rows["teacher"].unique()) <= set(FIXED)


def verdict_limit(rows: pd.DataFrame, experiment: str) -> int | None:
    """`stats.verdict`'s ``limit`` for the curriculum of ``rows`` on ``experiment``, the one place a verdict's
    crossing is asked or not: `crossing_limit` for a curriculum that learns (`learns`), whose cost falls below
    target-only's as it learns, and the claim is when; None for one that does not, judged by its ratio's interval
    alone in interpolation as in every other run. A fixed curriculum's cost has no learning curve, so its
    "crossing" would only say from when two noisy moving averages stay apart (the natural curriculum is cheaper
    than target-only almost throughout), and the search's limits are such curricula too."""
    return crossing_limit(experiment) if learns(rows) else None


def natural_by_relation(natural: pd.DataFrame) -> Iterator[tuple[str, str, pd.DataFrame]]:
    """(reading, relation, rows) of the natural curriculum (the rows of natural.csv) on interpolation's targets,
    per reading in CSV order, for each room relation and then 'all'."""
    df = natural[natural["experiment"] == "interpolation"]
    for reading in dict.fromkeys(df["reading"]):
        part = df[df["reading"] == reading]
        for rel in (*RELATIONS, "all"):
            yield reading, rel, part if rel == "all" else part[part["relation"] == rel]


def sweep_sums(rows: pd.DataFrame) -> pd.DataFrame:
    """Rows of the sensitivity schema summed per (seed, relation), both ascending: a frame with those two columns
    and `curgen.results.SUMMED`. A fixed curriculum's stored rows are such sums already; a learning teacher's
    rows, one per episode, become them."""
    return rows.groupby(["seed", "relation"])[list(SUMMED)].sum().reset_index()


def summed_means(sums: pd.DataFrame) -> pd.DataFrame:
    """Each seed's mean ``cost`` and mean paired ``baseline_cost`` from rows that each sum ``episodes`` episodes
    (`sweep_sums`, or rows of the generalization schema), a sum over its episodes over their number:
    `per_seed_means` of the episodes they sum, to the last bit, since the sums are exact integers and each mean
    one division."""
    per_seed = sums.groupby("seed")[["cost", "baseline_cost", "episodes"]].sum()
    return per_seed[["cost", "baseline_cost"]].div(per_seed["episodes"], axis=0)


def summed_baseline_steps(sums: pd.DataFrame) -> float:
    """The paired target-only runs' mean cost in steps over every episode the rows ``sums`` sum (`sweep_sums`'
    rows): their summed ``baseline_cost`` over their summed ``episodes``."""
    return float(sums["baseline_cost"].sum() / sums["episodes"].sum())


def summed_ratio(sums: pd.DataFrame) -> Interval:
    """`paired_ratio` of the episodes that the rows ``sums`` sum (`summed_means`): mean cost over mean paired
    target-only cost, and its bootstrap interval resampling seeds."""
    return ratio_interval(summed_means(sums).to_numpy())


def summed_comparison(num: pd.DataFrame, den: pd.DataFrame) -> Comparison:
    """`paired_comparison` of the episodes that two curricula's summed rows (`summed_means`) sum, on the same
    seeds: the ratio of their ratios to target-only, its interval, and the seeds on which ``num`` is the cheaper."""
    return _compared(summed_means(num), summed_means(den))


def sweep_parts(df: pd.DataFrame) -> Iterator[tuple[str, float, pd.DataFrame]]:
    """(teacher, goal reward, sums) of each curriculum at each R of sensitivity.csv, in CSV order, R ascending:
    `sweep_sums` of a fixed curriculum's rows (every task of the sweep), of a learning teacher's last LAST episodes
    of its run."""
    for reward in sorted(df["goal_reward"].unique()):
        at = df[df["goal_reward"] == reward]
        for teacher in dict.fromkeys(at["teacher"]):
            part = at[at["teacher"] == teacher]
            learning = (part["phase"] == "online").all()
            yield teacher, reward, sweep_sums(last_episodes(part, "interpolation") if learning else part)


def companions(results_dir: Path, experiment: str) -> dict[str, pd.DataFrame]:
    """The curricula that are not learned (`labels.FIXED`: results_dir/natural.csv, random.csv) on
    ``experiment``'s targets, to set beside a teacher, for the CSVs that exist: name -> rows."""
    found = {}
    for name in FIXED:
        path = csv_path(results_dir, name)
        if path.exists():
            df = read_csv(path, SCHEMAS["curriculum"])
            found[name] = df[df["experiment"] == experiment]
    return found
