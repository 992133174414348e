"""The numbers of paper.md, computed from the CSVs in results/ alone.

paper.md holds generated blocks between ``<!-- report:NAME -->`` and ``<!-- /report -->``. Regenerate them with

    python -m curgen.report --write paper.md

and tests/test_paper.py checks that every block in paper.md equals what the committed CSVs give, so the
report cannot drift from the results.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis import limits
from curgen.analysis.limits import long_table, search_table
from curgen.analysis.stats import (
    LAST,
    Crossing,
    Interval,
    bootstrap_ci,
    last_episodes,
    paired_ratio,
    sweep_parts,
    verdict,
)
from curgen.analysis.stats import crossing as crossing_of
from curgen.config import StudentConfig
from curgen.report.claims import CLAIM_BLOCKS
from curgen.results import ResultsError, csv_path, load, write_atomic
from curgen.world.gridworld import RELATIONS

REPO = Path(__file__).resolve().parents[2]
BLOCK = re.compile(r"(<!-- report:(?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /report -->)", re.DOTALL)


def in_registry_order(names) -> list[str]:
    """The distinct teacher names of a results column, in the order of `curgen.teachers.REGISTRY` (the paper's
    teacher, its variants, the new teachers, then the fixed curricula); a user's own teachers after them."""
    from curgen.teachers import REGISTRY

    rank = {name: i for i, name in enumerate(REGISTRY)}
    return sorted(dict.fromkeys(names), key=lambda name: rank.get(name, len(rank)))


def _ci(interval: Interval, digits: int = 0) -> str:
    return f"{interval.estimate:,.{digits}f} [{interval.low:,.{digits}f}, {interval.high:,.{digits}f}]"


def baseline_table(results: Path) -> str:
    """Mean target-only cost by reading and room relation, 95% CI over seeds."""
    df = load(results, "baseline", "baseline")
    lines = ["| reading | relation | tasks | seeds | mean steps [95% CI] | capped |", "|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(df["reading"]):
        part = df[df["reading"] == reading]
        for rel in RELATIONS:
            sub = part[part["relation"] == rel]
            per_seed = sub.groupby("seed")["steps"].mean().to_numpy()
            lines.append(f"| {reading} | {rel} | {sub['task'].nunique()} | {len(per_seed)} | "
                         f"{_ci(bootstrap_ci(per_seed))} | {int(sub['capped'].sum())} |")
    return "\n".join(lines)


CROSSING_LIMIT = 600
"""A crossing by this episode counts as the paper's "after having seen 300 tasks" (twice its figure)."""


def _curriculum(results: Path, experiment: str) -> pd.DataFrame:
    return load(results, experiment)


def _optional(results: Path, experiment: str) -> list[pd.DataFrame]:
    """[the rows of ``experiment``] if results holds its CSV, else []: for the studies a table includes when
    they were run."""
    return [_curriculum(results, experiment)] if csv_path(results, experiment).exists() else []


def _matrix(df: pd.DataFrame, column: str) -> np.ndarray:
    """Per-seed series of a column, float64 (n_seeds, n_episodes)."""
    return df.pivot(index="seed", columns="episode", values=column).to_numpy(dtype=np.float64)


def crossing(df: pd.DataFrame) -> Crossing:
    """`curgen.analysis.stats.crossing` of a run's rows (one reading, one curriculum): the episode from which its
    smoothed cost stays below the paired target-only cost. Episode numbers are the CSV's."""
    return crossing_of(_matrix(df, "cost"), _matrix(df, "baseline_cost"), np.sort(df["episode"].unique()))


def _paired(part: pd.DataFrame) -> tuple[str, str, str]:
    """Mean cost, mean paired target-only cost and their ratio, each with its 95% CI over seeds, as text."""
    per_seed = part.groupby("seed")[["cost", "baseline_cost"]].mean()
    return (_ci(bootstrap_ci(per_seed["cost"].to_numpy())), _ci(bootstrap_ci(per_seed["baseline_cost"].to_numpy())),
            _ci(paired_ratio(part), digits=3))


def _crossing_text(c: Crossing) -> str:
    text = "never" if c.episode is None else f"{c.episode}"
    if not np.isnan(c.low):
        text += f" [{c.low:.0f}, {c.high:.0f}]"
    if c.never > 0:
        text += f" (no crossing in {c.never:.0%} of resamples)"
    return text


def claims_table(results: Path) -> str:
    """The paper's two claims, per reading: crossing episode, ratio to target-only, verdict."""
    lines = ["| claim | reading | seeds | episodes | crossing episode [95% CI] | teacher / target-only, "
             "last 500 episodes [95% CI] | verdict | share of attainable saving |", "|---|---|---|---|---|---|---|---|"]
    for experiment, limit in (("interpolation", CROSSING_LIMIT), ("extrapolation", None)):
        df = _curriculum(results, experiment)
        for reading in dict.fromkeys(df["reading"]):
            part = df[df["reading"] == reading]
            # Figure 1(c)'s averages restart where the test tasks begin; so does the crossing.
            c = crossing(part[part["phase"] == "test"] if experiment == "extrapolation" else part)
            r = paired_ratio(last_episodes(part, experiment))
            lines.append(f"| {experiment} | {reading} | {part['seed'].nunique()} | {part['episode'].nunique()} | "
                         f"{_crossing_text(c)} | {_ci(r, digits=3)} | {verdict(r, c.episode, limit)} | "
                         f"{_share(results, reading, experiment, r)} |")
    return "\n".join(lines)


def natural_by_relation(results: Path):
    """(reading, relation, rows) of the natural curriculum on interpolation's targets, per reading, for each room
    relation and then 'all'."""
    df = load(results, "natural")
    df = df[df["experiment"] == "interpolation"]
    for reading in dict.fromkeys(df["reading"]):
        part = df[df["reading"] == reading]
        for rel in (*RELATIONS, "all"):
            yield reading, rel, part if rel == "all" else part[part["relation"] == rel]


def natural_table(results: Path) -> str:
    """The hand-designed curriculum against target-only on the same tasks and paired seeds."""
    lines = ["| reading | relation | tasks | target-only steps [95% CI] | natural curriculum steps [95% CI] | "
             "natural / target-only [95% CI] |", "|---|---|---|---|---|---|"]
    for reading, rel, part in natural_by_relation(results):
        cost, baseline, r = _paired(part)
        lines.append(f"| {reading} | {rel} | {part['task'].nunique()} | {baseline} | {cost} | {r} |")
    return "\n".join(lines)


def curricula_table(results: Path, top: int = 3) -> str:
    """The most frequent learned curricula by room relation over the last 500 episodes of interpolation."""
    df = _curriculum(results, "interpolation")
    lines = ["| reading | relation | most frequent curricula, last 500 episodes (share) | mean sources | "
             "teacher / target-only [95% CI] |", "|---|---|---|---|---|"]
    for reading in dict.fromkeys(df["reading"]):
        part = df[df["reading"] == reading]
        part = part[part["episode"] > part["episode"].max() - LAST]
        for rel in RELATIONS:
            sub = part[part["relation"] == rel]
            shares = sub["curriculum"].value_counts(normalize=True).head(top)
            listed = "; ".join(f"`{c}` ({v:.0%})" for c, v in shares.items())
            lines.append(f"| {reading} | {rel} | {listed} | {sub['n_sources'].mean():.2f} | "
                         f"{_ci(paired_ratio(sub), digits=3)} |")
    return "\n".join(lines)


def _limits(results: Path) -> dict[tuple[str, str], Interval]:
    """(reading, scope) -> the rooms-only limit of the search study with its interval: the lowest ratio to
    target-only a teacher that knows only the target's rooms could reach (`curgen.analysis.limits`), over every task
    ('all') or on the test pair ('test'). Empty when results holds no search study."""
    if not csv_path(results, "search").exists():
        return {}
    table = limits.ratios(limits.load(results))
    table = table[table["kind"] == limits.LIMITS["rooms-only"]]
    return {(row.reading, row.scope): Interval(row.ratio, row.low, row.high) for row in table.itertuples()
            if row.scope in ("all", "test")}


def _share(results: Path, reading: str, experiment: str, ratio: Interval) -> str:
    """The share of the attainable saving (issue 12) of a curriculum whose cost over target-only is ``ratio`` on
    ``experiment``'s targets: (1 - ratio) / (1 - rooms-only limit), against every task's limit for interpolation
    and the test pair's for the runs whose ratio is taken on test tasks. '-' without a limit, or when the
    limit's interval reaches 1: where no saving is shown to be attainable there is none to share."""
    found = _cached_limits(results).get((reading, "all" if experiment in ("interpolation", "long-run") else "test"))
    if found is None or not found.high < 1:
        return "-"
    return f"{limits.share_of_saving(ratio.estimate, found.estimate):.0%}"


_LIMITS: dict[tuple[str, float], dict] = {}


def _cached_limits(results: Path) -> dict[tuple[str, str], Interval]:
    # Every teacher table asks for the same limits, and computing them bootstraps every search ratio: once per
    # version of the search CSV.
    path = csv_path(results, "search")
    key = (str(Path(results).resolve()), path.stat().st_mtime if path.exists() else 0.0)
    if key not in _LIMITS:
        _LIMITS[key] = _limits(results)
    return _LIMITS[key]


def _comparison_row(results: Path, experiment: str, reading: str, teacher: str, part: pd.DataFrame) -> str:
    """One row of a comparison table: seeds, crossing episode and ratio over the last 500 episodes (of the test
    phase, for extrapolation), the mean number of sources there, and the share of the attainable saving."""
    c = crossing(part[part["phase"] == "test"] if experiment == "extrapolation" else part)
    last = last_episodes(part, experiment)
    r = paired_ratio(last)
    return (f"| {experiment} | {reading} | {teacher} | {part['seed'].nunique()} | {_crossing_text(c)} | "
            f"{_ci(r, digits=3)} | {last['n_sources'].mean():.2f} | {_share(results, reading, experiment, r)} |")


def ablation_table(results: Path) -> str:
    """Every teacher variant against target-only, on the ablation's seeds; the paper's teacher is the main
    runs restricted to the same seeds."""
    ablation = _curriculum(results, "ablation")
    seeds = sorted(ablation["seed"].unique())
    lines = ["| experiment | reading | teacher | seeds | crossing episode [95% CI] | teacher / target-only, "
             "last 500 episodes [95% CI] | mean sources | share of attainable saving |",
             "|---|---|---|---|---|---|---|---|"]
    for experiment in ("interpolation", "extrapolation"):
        main_runs = _curriculum(results, experiment)
        both = pd.concat([main_runs[main_runs["seed"].isin(seeds)],
                          ablation[ablation["experiment"] == experiment]], ignore_index=True)
        for reading in dict.fromkeys(both["reading"]):
            for teacher in in_registry_order(both["teacher"]):
                part = both[(both["reading"] == reading) & (both["teacher"] == teacher)]
                lines.append(_comparison_row(results, experiment, reading, teacher, part))
    return "\n".join(lines)


def baselines_table(results: Path) -> str:
    """The paper's teacher beside the natural, random and goal-blind curricula on the same targets and paired
    student seeds (goal-blind from the ablation's seeds)."""
    frames = [_curriculum(results, e) for e in ("interpolation", "extrapolation")]
    for name in ("natural", "random"):
        frames.append(_curriculum(results, name))
    ablation = _curriculum(results, "ablation")
    frames.append(ablation[ablation["teacher"] == "goal-blind"])
    frames += _optional(results, "teachers")
    df = pd.concat(frames, ignore_index=True)
    lines = ["| experiment | reading | curriculum | seeds | crossing episode [95% CI] | curriculum / target-only, "
             "last 500 episodes [95% CI] | mean sources | share of attainable saving |",
             "|---|---|---|---|---|---|---|---|"]
    for experiment in ("interpolation", "extrapolation"):
        for reading in dict.fromkeys(df["reading"]):
            for teacher in in_registry_order(df["teacher"]):
                part = df[(df["experiment"] == experiment) & (df["reading"] == reading) & (df["teacher"] == teacher)]
                if part.empty:
                    continue
                lines.append(_comparison_row(results, experiment, reading, teacher, part))
    return "\n".join(lines)


def long_run_table(results: Path) -> str:
    """The best ablation variant on interpolation: its longer run beside its 2000-episode run (same seeds), with
    the interpolation claim's verdict."""
    long = _curriculum(results, "long-run")
    ablation = _curriculum(results, "ablation")
    short = ablation[(ablation["experiment"] == "interpolation") & ablation["teacher"].isin(set(long["teacher"]))]
    lines = ["| reading | teacher | episodes | seeds | crossing episode [95% CI] | teacher / target-only, last 500 "
             "episodes [95% CI] | mean sources | verdict | share of attainable saving |",
             "|---|---|---|---|---|---|---|---|---|"]

    def cell(rows: pd.DataFrame, experiment: str, reading: str) -> float:
        part = rows[(rows["experiment"] == experiment) & (rows["reading"] == reading)]
        return paired_ratio(last_episodes(part, experiment)).estimate

    means = {teacher: np.mean([cell(rows, e, r) for e in ("interpolation", "extrapolation")
                               for r in dict.fromkeys(rows["reading"])])
             for teacher, rows in ablation.groupby("teacher", sort=False)}
    best = min(means, key=means.get)
    for reading in dict.fromkeys(long["reading"]):
        for part in (short[short["reading"] == reading], long[long["reading"] == reading]):
            if part.empty:
                continue
            last = last_episodes(part, "interpolation")
            c, r = crossing(part), paired_ratio(last)
            lines.append(f"| {reading} | {part['teacher'].iloc[0]} | {part['episode'].nunique():,} | "
                         f"{part['seed'].nunique()} | {_crossing_text(c)} | {_ci(r, digits=3)} | "
                         f"{last['n_sources'].mean():.2f} | {verdict(r, c.episode, CROSSING_LIMIT)} | "
                         f"{_share(results, reading, 'long-run', r)} |")
    ranking = ", ".join(f"{t} {m:.3f}" for t, m in sorted(means.items(), key=lambda item: item[1]))
    lines.append(f"\nAblation variants by their ratio averaged over the four (run, reading) cells of the ablation "
                 f"table: {ranking}. Best: {best}; the long run's: {', '.join(dict.fromkeys(long['teacher']))}.")
    return "\n".join(lines)


def sensitivity_table(results: Path) -> str:
    """Curriculum cost / paired target-only cost against the goal reward R: the natural and random curricula on
    every task of the sweep, the best teacher variant over the last 500 episodes of interpolation; and the
    episodes in which the student hit its step cap, whose costs are lower bounds."""
    df = _curriculum(results, "sensitivity")
    # A capped target-only run stops at exactly max_steps (the CSV has no flag for the paired baseline).
    cap = StudentConfig().max_steps
    lines = ["| R | curriculum | seeds | target-only steps, mean | curriculum / target-only: all tasks [95% CI] | "
             "same rooms | adjacent rooms | diagonal rooms | capped episodes: curriculum, target-only |",
             "|---|---|---|---|---|---|---|---|---|"]
    for teacher, reward, part in sweep_parts(df):
        cells = [f"{part['baseline_cost'].mean():,.0f}", _ci(paired_ratio(part), digits=3)]
        cells += [f"{paired_ratio(part[part['relation'] == rel])[0]:.3f}" for rel in RELATIONS]
        cells.append(f"{int(part['capped'].sum())}, {int((part['baseline_cost'] >= cap).sum())}")
        lines.append(f"| {reward:g} | {teacher} | {part['seed'].nunique()} | {' | '.join(cells)} |")
    return "\n".join(lines)


def composition_table(results: Path) -> str:
    """What each curriculum is made of on interpolation, by reading and room relation: curriculum length and
    target-first share early and late in training, and the late sources by kind (curgen.analysis.composition)."""
    from curgen.analysis import composition

    table = composition.summary(composition.load(results)).set_index(["reading", "teacher", "relation", "span"])
    lines = [f"| reading | curriculum | relation | mean sources, first {composition.EARLY} \u2192 last "
             f"{composition.LATE} episodes | target first | late sources: on path (chance) | off path | dynamic |",
             "|---|---|---|---|---|---|---|---|"]
    for reading, teacher, relation in dict.fromkeys(key[:3] for key in table.index):
        early, late = (table.loc[(reading, teacher, relation, w)] for w in composition.SPANS)
        lines.append(f"| {reading} | {teacher} | {relation} | {early['mean_sources']:.2f} \u2192 "
                     f"{late['mean_sources']:.2f} | {early['target_first']:.0%} \u2192 {late['target_first']:.0%} | "
                     f"{late['on_path']:.0%} ({composition.on_path_chance(relation):.0%}) | {late['off_path']:.0%} | "
                     f"{late['dynamic']:.0%} |")
    return "\n".join(lines)


def zero_shot_table(results: Path) -> str:
    """Frozen teachers, random and natural curricula on the test tasks, against target-only on the same tasks
    and paired student seeds, with the verdict of "the curriculum is cheaper than target-only" (`verdict`)."""
    df = pd.concat([_curriculum(results, "zero-shot"), *_optional(results, "teachers")], ignore_index=True)
    df = df[df["phase"] == "zero-shot"]
    lines = ["| reading | curriculum | tasks | seeds | steps [95% CI] | target-only steps [95% CI] | "
             "curriculum / target-only [95% CI] | mean sources | verdict | share of attainable saving |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(df["reading"]):
        for teacher in in_registry_order(df["teacher"]):
            part = df[(df["reading"] == reading) & (df["teacher"] == teacher)]
            cost, baseline, r = _paired(part)
            lines.append(f"| {reading} | {teacher} | {part['task'].nunique()} | {part['seed'].nunique()} | "
                         f"{cost} | {baseline} | {r} | {part['n_sources'].mean():.2f} | "
                         f"{verdict(paired_ratio(part), None, None)} | "
                         f"{_share(results, reading, 'zero-shot', paired_ratio(part))} |")
    return "\n".join(lines)


def shares_table(results: Path) -> str:
    """The summary of the search study's limits: per reading, what the paper's teacher and the natural
    curriculum cost against target-only on the paper's two runs, and what share of the attainable saving (the
    rooms-only limit of their targets) that is."""
    frames = [_curriculum(results, e) for e in ("interpolation", "extrapolation")]
    natural = _curriculum(results, "natural")
    lines = ["| reading | curriculum | run | curriculum / target-only, last 500 episodes [95% CI] | "
             "rooms-only limit [95% CI] | share of attainable saving |", "|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(frames[0]["reading"]):
        for name, rows in (("paper", pd.concat(frames)), ("natural", natural)):
            for experiment in ("interpolation", "extrapolation"):
                part = rows[(rows["experiment"] == experiment) & (rows["reading"] == reading)]
                r = paired_ratio(last_episodes(part, experiment))
                limit = _cached_limits(results).get((reading, "all" if experiment == "interpolation" else "test"))
                shown = "-" if limit is None else _ci(limit, digits=3)
                lines.append(f"| {reading} | {name} | {experiment} | {_ci(r, digits=3)} | {shown} | "
                             f"{_share(results, reading, experiment, r)} |")
    return "\n".join(lines)


EARLIER_CPU = "epyc"
"""Subfolder of results/ holding the main runs of the earlier canonical run on another CPU type (an AMD EPYC),
kept so that what is reproducible across CPU types is a number of this report, not a claim."""


def cross_cpu_table(results: Path) -> str:
    """`curgen.report.compare.compare` of the main runs against the same runs made on another CPU type (results/epyc):
    per claim and reading, both runs' crossing and ratio with their intervals, and whether they agree."""
    from curgen.report.compare import compare

    def cpu(folder: Path) -> str:
        entry = json.loads((Path(folder) / "manifest.json").read_text())["experiments"]["interpolation"]
        return str(entry.get("machine", {}).get("cpu_model") or "AMD EPYC (model not recorded then)")

    return compare(Path(results), Path(results) / EARLIER_CPU, (cpu(results), cpu(Path(results) / EARLIER_CPU)))


GOALS = {("goal-reward", "interpolation"): (0.60, 300), ("goal-reward", "zero-shot"): (0.60, None)}
"""Issue 13's marks under the goal-reward reading: (highest ratio to target-only, latest crossing episode or
None); under the literal reading the mark of every run is an interval wholly below 1."""


def goal_met(reading: str, run: str, ratio: Interval, cross: int | None) -> str:
    """'met' or 'not met' for issue 13's mark of (reading, run), '-' where there is none (extrapolation under
    the goal-reward reading)."""
    if reading == "literal":
        return "met" if ratio.high < 1 else "not met"
    if (reading, run) not in GOALS:
        return "-"
    highest, latest = GOALS[(reading, run)]
    crossed = latest is None or (cross is not None and cross <= latest)
    return "met" if ratio.estimate <= highest and crossed else "not met"


def _teacher_runs(results: Path) -> pd.DataFrame:
    """The rows of every learned teacher and of the natural curriculum on the three tests: teachers.csv, and the
    paper's teacher and natural curriculum from the main runs on the same seeds."""
    new = _curriculum(results, "teachers")
    seeds = set(new["seed"])
    frames = [new]
    for experiment in ("interpolation", "extrapolation", "natural", "zero-shot"):
        rows = _curriculum(results, experiment)
        frames.append(rows[rows["teacher"].isin(["paper", "natural"]) & rows["seed"].isin(seeds)])
    return pd.concat(frames, ignore_index=True)


def teachers_table(results: Path) -> str:
    """Every teacher of issue 13 beside the paper's teacher and the natural curriculum, per reading and test:
    crossing, ratio to target-only (last 500 episodes; extrapolation: of the test phase; zero-shot: every unseen
    test task, frozen), verdict, share of the attainable saving, and whether issue 13's mark is met."""
    df = _teacher_runs(results)
    lines = ["| reading | test | curriculum | seeds | crossing episode [95% CI] | curriculum / target-only [95% CI] | "
             "verdict | share of attainable saving | mark |", "|---|---|---|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(df["reading"]):
        for run in ("interpolation", "extrapolation", "zero-shot"):
            at = df[(df["reading"] == reading) & (df["experiment"] == run)]
            for teacher in in_registry_order(at["teacher"]):
                part = at[at["teacher"] == teacher]
                if run == "zero-shot":
                    c, rows = None, part[part["phase"] == "zero-shot"]
                else:
                    c, rows = crossing(part[part["phase"] == "test"] if run == "extrapolation" else part), None
                    rows = last_episodes(part, run)
                r = paired_ratio(rows)
                limit = CROSSING_LIMIT if run == "interpolation" else None
                cross = None if c is None else c.episode
                lines.append(f"| {reading} | {run} | {teacher} | {part['seed'].nunique()} | "
                             f"{'-' if c is None else _crossing_text(c)} | {_ci(r, digits=3)} | "
                             f"{verdict(r, cross, limit)} | {_share(results, reading, run, r)} | "
                             f"{goal_met(reading, run, r, cross)} |")
    return "\n".join(lines)


def runs_table(results: Path) -> str:
    """The runs behind results/, from manifest.json: command, backend, code, machine, start, duration, and how
    many of its units it computed and how many it reused from an earlier, interrupted invocation (whose time the
    duration does not include)."""
    from datetime import datetime

    entries = json.loads((Path(results) / "manifest.json").read_text())["experiments"]
    runs: dict[tuple, list[str]] = {}
    units: dict[tuple, list[dict]] = {}
    for experiment, entry in entries.items():
        cpu = entry.get("machine", {}).get("cpu_model") or "not recorded"
        key = (entry["command"], entry["backend"], entry["code_version"], cpu, entry["started"], entry["finished"])
        runs.setdefault(key, []).append(experiment)
        units.setdefault(key, []).extend(entry.get("units", []))
    lines = ["| experiments | command | backend | code | CPU | started (UTC) | took | units computed, reused |",
             "|---|---|---|---|---|---|---|---|"]
    for (command, backend, code, cpu, started, finished), experiments in runs.items():
        took = datetime.fromisoformat(finished) - datetime.fromisoformat(started)
        reused = sum(bool(u.get("reused")) for u in units[(command, backend, code, cpu, started, finished)])
        total = len(units[(command, backend, code, cpu, started, finished)])
        lines.append(f"| {', '.join(experiments)} | `{command}` | {backend} | {code} | {cpu} | {started} | "
                     f"{took.total_seconds() / 60:.1f} min | {total - reused}, {reused} |")
    return "\n".join(lines)


BLOCKS: dict[str, Callable[[Path], str]] = {"runs": runs_table, "baseline": baseline_table, "natural": natural_table,
                                             "claims": claims_table, "curricula": curricula_table,
                                             "zero-shot": zero_shot_table, "ablation": ablation_table,
                                             "baselines": baselines_table, "long-run": long_run_table,
                                             "sensitivity": sensitivity_table, "composition": composition_table}
BLOCKS.update(CLAIM_BLOCKS, search=search_table, shares=shares_table, teachers=teachers_table,
              **{"search-long": long_table, "cross-cpu": cross_cpu_table})
"""Block name -> function of the results folder giving the block's markdown; which experiments' CSVs each reads
is declared with the experiments (`sources`)."""


def sources(name: str) -> tuple[str, ...]:
    """The experiments whose CSVs block ``name`` reads, in run order: those that list it in their
    `curgen.studies.experiments.Experiment.blocks`."""
    from curgen.studies.experiments import EXPERIMENTS

    return tuple(e.name for e in EXPERIMENTS.values() if name in e.blocks)


def provenance(results: Path, experiments: tuple[str, ...]) -> str:
    """Where a block's CSVs come from, per results/manifest.json: the run's commit, code version and date."""
    path = Path(results) / "manifest.json"
    try:
        entries = json.loads(path.read_text())["experiments"]
    except (OSError, ValueError, KeyError, TypeError):
        return "no manifest.json beside the CSVs"
    parts = []
    for experiment in experiments:
        entry = entries.get(experiment)
        if entry is None:
            parts.append(f"{experiment}: not in manifest.json")
            continue
        commit = (entry.get("git_commit") or "unknown")[:10] + ("+dirty" if entry.get("git_dirty") else "")
        parts.append(f"{experiment}: commit {commit}, code {entry.get('code_version')}, "
                     f"{str(entry.get('finished', ''))[:10]}")
    return f"results/manifest.json ({'; '.join(parts)})" if parts else "results/manifest.json"


def render(name: str, results: Path = REPO / "results") -> str:
    """The markdown of block ``name``, with the command that regenerates it and the manifest it comes from."""
    if name not in BLOCKS:
        raise ValueError(f"report block {name!r} is unknown: choose from {sorted(BLOCKS)}")
    return (f"{BLOCKS[name](Path(results))}\n\n<sub>`python -m curgen.report {name}` from "
            f"{provenance(Path(results), sources(name))}</sub>\n")


def update(text: str, results: Path = REPO / "results") -> str:
    """``text`` with every generated block replaced by what ``results`` gives now."""
    return BLOCK.sub(lambda m: m.group(1) + render(m.group("name"), results) + m.group(4), text)


def blocks(text: str) -> dict[str, str]:
    """Name -> body of every generated block in ``text``."""
    return {m.group("name"): m.group("body") for m in BLOCK.finditer(text)}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.exit(2, f"curgen.report: error: {message}\n")  # one line, never a usage dump


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(description="Print report blocks, or rewrite them in a markdown file.")
    parser.add_argument("names", nargs="*", help=f"blocks to print (default: all): {', '.join(BLOCKS)}")
    parser.add_argument("--results", type=Path, default=REPO / "results", help="folder of the CSVs")
    parser.add_argument("--write", type=Path, metavar="MARKDOWN", help="rewrite the blocks of this file in place")
    parser.add_argument("--compare", type=Path, metavar="DIR",
                        help="check the claims of the run in DIR against --results' (curgen.report.compare); exit 1 if not")
    args = parser.parse_args(argv)
    if args.compare:
        if args.write or args.names:
            parser.error("--compare cannot be combined with --write or block names")
        from curgen.report.compare import main as compare_main

        return compare_main([str(args.compare), "--reference", str(args.results)])
    try:
        if args.write:
            try:
                text = args.write.read_text()
            except (OSError, UnicodeDecodeError) as error:
                raise ValueError(f"--write {str(args.write)!r}: cannot read it as markdown "
                                 f"({getattr(error, 'strerror', None) or error})") from None
            write_atomic(args.write, update(text, args.results).encode())
            print(f"updated {args.write}", file=sys.stderr)
            return 0
        for name in args.names or BLOCKS:
            print(render(name, args.results))
    except (ResultsError, ValueError) as error:
        print(f"curgen.report: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
