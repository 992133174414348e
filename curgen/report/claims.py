"""The blocks of paper.md behind its prose claims: each computes, from the committed CSVs alone, the number or the
verdict a sentence of the report rests on, so that the sentence stays checked when the results change.

Every block is ``name_table(results) -> str`` (markdown); `curgen.report.blocks` registers them beside the tables
of `curgen.report.tables`. Verdicts are `curgen.analysis.stats.verdict`'s one rule throughout: "holds" when a
ratio's 95% CI lies wholly below 1 (and, where the claim asks one of a curriculum that learns, the crossing's CI
lies by `curgen.analysis.selection.verdict_limit`), "does not hold" when it lies at or above 1 (or the crossing's
CI after the limit), "inconclusive" otherwise; from fewer seeds than cover, a decisive word says it is
descriptive. A comparison of two curricula or of two spans of a run is judged on the ratio of their two cost ratios
(`curgen.analysis.selection.paired_ratio_of_ratios`), by the same rule.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from curgen.analysis import composition
from curgen.analysis.curves import share_below
from curgen.analysis.selection import (
    ablation_runs,
    crossing,
    first_episodes,
    last_episodes,
    measured,
    natural_by_relation,
    paired_ratio,
    paired_ratio_of_ratios,
    per_task_cheaper,
    verdict_limit,
)
from curgen.analysis.stats import Interval, verdict
from curgen.config import CMDPConfig
from curgen.report.format import CROSSING_HEADER, ci, crossing_cell
from curgen.results import load
from curgen.world.gridworld import RELATIONS

MAX_SOURCES = CMDPConfig().max_sources
"""The cap on sources per curriculum: an exact repeat of one source is this many copies of it."""
TIME_FEATURE = "time-aware"
"""Suffix of the name of an ablation variant that feeds the time feature; its counterpart is the name without
the suffix (and its "+"), or the paper's teacher for the suffix alone."""


def _ratio(r: Interval) -> str:
    return ci(r, digits=3)


def _learned(zero_shot: pd.DataFrame) -> list[str]:
    """Teachers of zero-shot.csv that learned before being frozen (they have train-phase rows), in CSV order."""
    return list(dict.fromkeys(zero_shot.loc[zero_shot["phase"] == "train", "teacher"]))


def _extrapolation_runs(results: Path) -> pd.DataFrame:
    """Extrapolation rows of the paper's teacher (all its seeds) and of every ablation variant (the ablation's
    seeds), in that order."""
    ablation = load(results, "ablation")
    return pd.concat([load(results, "extrapolation"), ablation[ablation["experiment"] == "extrapolation"]],
                     ignore_index=True)


def selection_table(results: Path) -> str:
    """Each teacher that the zero-shot test freezes, learning on the test tasks (extrapolation, as the paper's
    Figure 1(c)) beside frozen after the train phase (zero-shot), with how it was chosen."""

    runs = _extrapolation_runs(results)
    zero_shot = load(results, "zero-shot")
    frozen = measured(zero_shot, "zero-shot")
    variants = [t for t in dict.fromkeys(runs["teacher"]) if t != "paper"]
    lines = ["| reading | teacher | chosen | extrapolation, learning on the test tasks: seeds | teacher / target-only, "
             "last 500 test episodes [95% CI] | verdict | frozen after the train phase (zero-shot): seeds | "
             "teacher / target-only, every test task [95% CI] | verdict |", "|---|---|---|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(frozen["reading"]):
        at = runs[runs["reading"] == reading]
        ratios = {t: paired_ratio(last_episodes(at[at["teacher"] == t], "extrapolation")) for t in dict.fromkeys(
            at["teacher"])}
        ranked = sorted(variants, key=lambda t: ratios[t].estimate)
        for teacher in _learned(zero_shot):
            if teacher not in ratios:
                continue
            if teacher == "paper":
                chosen = "the paper's"
            else:
                rank = ranked.index(teacher) + 1
                chosen = (f"among {len(variants)} ablation variants, after their results (rank {rank} of "
                          f"{len(variants)} on this ratio)")
            r = ratios[teacher]
            z = frozen[(frozen["reading"] == reading) & (frozen["teacher"] == teacher)]
            rz = paired_ratio(z)
            lines.append(f"| {reading} | {teacher} | {chosen} | {at.loc[at['teacher'] == teacher, 'seed'].nunique()} | "
                         f"{_ratio(r)} | {verdict(r)} | {z['seed'].nunique()} | {_ratio(rz)} | {verdict(rz)} |")
    return "\n".join(lines)


def repeats_table(results: Path) -> str:
    """Share of the late curricula of interpolation (the last 500 episodes of each run) that are one source
    MAX_SOURCES times, and that hold one source at least MAX_SOURCES - 1 times, by reading, teacher and room
    relation."""
    interpolation = load(results, "interpolation")
    ablation = load(results, "ablation")
    df = pd.concat([interpolation, ablation[ablation["experiment"] == "interpolation"]], ignore_index=True)
    df = df[composition.span_mask(df, "late")]
    most = composition.most_repeated(df["curriculum"])
    n = MAX_SOURCES
    header = " | ".join(f"{rel}: {n}\u00d7 one source | {rel}: \u2265{n - 1}\u00d7" for rel in RELATIONS)
    lines = [f"| reading | teacher | late episodes | {header} |", "|---|---|---|" + "---|" * 2 * len(RELATIONS)]
    for reading in dict.fromkeys(df["reading"]):
        for teacher in composition.teacher_order(df):
            mask = ((df["reading"] == reading) & (df["teacher"] == teacher)).to_numpy()
            cells = []
            for rel in RELATIONS:
                m = most[mask & (df["relation"] == rel).to_numpy()]
                cells += [f"{(m == n).mean():.0%}", f"{(m >= n - 1).mean():.0%}"] if len(m) else ["\u2013"] * 2
            lines.append(f"| {reading} | {teacher} | {int(mask.sum())} | {' | '.join(cells)} |")
    return "\n".join(lines)


def time_feature_table(results: Path) -> str:
    """Each ablation variant that feeds the time feature against its counterpart without it, on the same seeds,
    targets and student seeds: their ratios over the last 500 episodes (of the test phase, for extrapolation) and
    the ratio of the two, whose verdict is that of "the time feature makes curricula cheaper"."""

    ablation = load(results, "ablation")
    lines = ["| experiment | reading | without the feature | with it | seeds | without: teacher / target-only "
             "[95% CI] | with: teacher / target-only [95% CI] | with / without [95% CI] | verdict: the feature "
             "helps |", "|---|---|---|---|---|---|---|---|---|"]
    pairs = [((t.removesuffix(TIME_FEATURE).rstrip("+") or "paper"), t)
             for t in dict.fromkeys(ablation["teacher"]) if t.endswith(TIME_FEATURE)]
    for experiment in ("interpolation", "extrapolation"):
        both = ablation_runs(load(results, experiment), ablation, experiment)
        for reading in dict.fromkeys(both["reading"]):
            for without, with_ in pairs:
                a, b = (last_episodes(both[(both["reading"] == reading) & (both["teacher"] == t)], experiment)
                        for t in (without, with_))
                rr = paired_ratio_of_ratios(b, a)
                lines.append(f"| {experiment} | {reading} | {without} | {with_} | {b['seed'].nunique()} | "
                             f"{_ratio(paired_ratio(a))} | {_ratio(paired_ratio(b))} | {_ratio(rr)} | "
                             f"{verdict(rr)} |")
    return "\n".join(lines)


def natural_crossing_table(results: Path) -> str:
    """When the natural curriculum's moving average drops below target-only's for good, with its interval, on
    both runs' targets (extrapolation: the test phase, averages restarting there, as Figure 1(c)); the share of
    episodes at which the seed-mean moving average lies below; its ratio and the claim's verdict, which asks no
    crossing of a curriculum that does not learn (`verdict_limit`)."""
    df = load(results, "natural")
    lines = [f"| experiment | reading | seeds | {CROSSING_HEADER} | episodes with its moving average below "
             "target-only's | natural / target-only, last 500 episodes [95% CI] | verdict |",
             "|---|---|---|---|---|---|---|"]
    for experiment in ("interpolation", "extrapolation"):
        for reading in dict.fromkeys(df["reading"]):
            part = measured(df[(df["experiment"] == experiment) & (df["reading"] == reading)], experiment)
            c = crossing(part)
            below = share_below(part)
            r = paired_ratio(last_episodes(part, experiment))
            lines.append(f"| {experiment} | {reading} | {part['seed'].nunique()} | {crossing_cell(c, part)} | "
                         f"{below:.1%} | {_ratio(r)} | {verdict(r, c, verdict_limit(part, experiment))} |")
    return "\n".join(lines)


def drift_table(results: Path) -> str:
    """The paper's teacher early and late in interpolation: its ratio over the first and the last 500 episodes,
    and the ratio of the two, whose verdict is that of the paper's "the curricula produced gradually improve"."""

    df = load(results, "interpolation")
    lines = ["| reading | seeds | teacher / target-only, first 500 episodes [95% CI] | last 500 episodes [95% CI] | "
             "last / first [95% CI] | verdict: gradually improve |", "|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(df["reading"]):
        part = df[df["reading"] == reading]
        first, last = first_episodes(part), last_episodes(part, "interpolation")
        rr = paired_ratio_of_ratios(last, first)
        lines.append(f"| {reading} | {part['seed'].nunique()} | {_ratio(paired_ratio(first))} | "
                     f"{_ratio(paired_ratio(last))} | {_ratio(rr)} | {verdict(rr)} |")
    return "\n".join(lines)


def first_visits_table(results: Path) -> str:
    """Extrapolation over the last 500 test episodes, all of them beside only the first visit of each test task
    (the teacher keeps learning in the test phase, so a later visit retrains a target it has already built a
    curriculum for): the paper's teacher on all its seeds, each ablation variant on the ablation's."""

    runs = _extrapolation_runs(results)
    runs = runs.assign(first=composition.first_visit(runs))
    lines = ["| reading | teacher | seeds | last 500 test episodes: teacher / target-only [95% CI] | verdict | "
             "first visits among them | first visits only: teacher / target-only [95% CI] | verdict |",
             "|---|---|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(runs["reading"]):
        for teacher in dict.fromkeys(runs["teacher"]):
            last = last_episodes(runs[(runs["reading"] == reading) & (runs["teacher"] == teacher)], "extrapolation")
            firsts = last[last["first"]]
            r, rf = paired_ratio(last), paired_ratio(firsts)
            lines.append(f"| {reading} | {teacher} | {last['seed'].nunique()} | {_ratio(r)} | {verdict(r)} | "
                         f"{len(firsts) / len(last):.0%} | {_ratio(rf)} | {verdict(rf)} |")
    return "\n".join(lines)


def per_task_table(results: Path) -> str:
    """The natural curriculum on interpolation's targets, by room relation: its ratio to target-only and verdict,
    and the share of distinct targets on which its mean cost over the seeds that ran the target is below the mean
    paired target-only cost."""
    lines = ["| reading | relation | tasks | runs per task, mean | tasks on which it is cheaper than target-only | "
             "natural / target-only [95% CI] | verdict |", "|---|---|---|---|---|---|---|"]
    for reading, rel, part in natural_by_relation(load(results, "natural")):
        cheaper, n_tasks = per_task_cheaper(part)
        r = paired_ratio(part)
        lines.append(f"| {reading} | {rel} | {n_tasks} | {len(part) / n_tasks:.2f} | {cheaper:.0%} | "
                     f"{_ratio(r)} | {verdict(r)} |")
    return "\n".join(lines)
