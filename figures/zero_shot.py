"""Zero-shot transfer: every frozen teacher, and the random and natural curricula, on the unseen test tasks, as cost
over the paired target-only cost with 95% bootstrap intervals over seeds, one panel per reading: the paper's
experiments' curricula from zero-shot.csv and the teachers study's frozen teachers from teachers.csv (where it
exists), grouped by the seeds they ran on, since a comparison across groups is across seeds. Dots on a ratio
axis centred on 1, the target-only line, so that 1.00 and 1.05 read apart; the search's rooms-level limit at the
cap on the test pair, from search.csv where it exists."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.analysis.labels import seeds_text
from curgen.analysis.limits import ROOMS_REFERENCE, search_limits
from curgen.analysis.selection import measured, ratios_by, study_only
from curgen.results import csv_path, load
from figures.style import (
    FONT,
    READING_TITLES,
    legend_below,
    plot_ratio_dots,
    plt,
    save,
)

READS: tuple[str, ...] = ("zero-shot", "teachers", "search")
"""Experiments whose CSVs `main` reads, in run order (teachers and search where present)."""

GROUPS = {"zero-shot": "the paper's experiments", "teachers": "the teachers study"}
"""Experiment whose CSV a group comes from -> its name on the figure."""


def ratios(df: pd.DataFrame) -> pd.DataFrame:
    """Per curriculum ('teacher' column, within its 'group' where the rows have one): ratio of mean cost to mean
    target-only cost, with its bootstrap CI over seeds, of the zero-shot episodes of one reading (`ratios_by`)."""
    return ratios_by(df, ["group", "teacher"] if "group" in df else ["teacher"])


def plot(df: pd.DataFrame, ax=None, limit=None):
    """Dots of one reading's zero-shot ratios, grouped by the rows' 'group' where they have one, with the search's
    ``limit`` on the test pair where given; returns the Axes."""
    if ax is None:
        _, ax = plt.subplots(figsize=(10, 4))
    plot_ratio_dots(ax, ratios(df), limit)
    ax.set_ylabel("zero-shot cost / target-only cost")
    return ax


def frozen_rows(results_dir: Path) -> pd.DataFrame:
    """The frozen episodes of every zero-shot run: zero-shot.csv's, and teachers.csv's teachers that the paper's
    experiments do not run (`study_only`, so no curriculum's rows mix two groups' seeds) where teachers.csv exists;
    column 'group' names each group and its seeds."""
    runs = [("zero-shot", load(results_dir, "zero-shot"))]
    if csv_path(results_dir, "teachers").exists():
        study = load(results_dir, "teachers")
        runs.append(("teachers", study_only(study[study["experiment"] == "zero-shot"])))
    df = pd.concat([measured(rows, "zero-shot").assign(source=source) for source, rows in runs], ignore_index=True)
    names = {source: f"{GROUPS[source]}, seeds {seeds_text(part['seed'])}"
             for source, part in df.groupby("source", sort=False)}
    return df.assign(group=df["source"].map(names)).drop(columns="source")


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/zero_shot.png from results_dir/zero-shot.csv and, where they exist, teachers.csv and
    search.csv: one panel per reading."""
    df = frozen_rows(results_dir)
    found = search_limits(results_dir, ROOMS_REFERENCE)
    readings = list(dict.fromkeys(df["reading"]))
    n_names = df.groupby("group")["teacher"].nunique().sum()
    fig, axes = plt.subplots(len(readings), 1, figsize=(max(7.0, 0.55 * n_names + 2), 3.6 * len(readings)),
                             squeeze=False)
    axes = axes[:, 0]
    for ax, reading in zip(axes, readings, strict=True):
        part = df[df["reading"] == reading]
        plot(part, ax, found.get((reading, "test")))
        counts = ", ".join(f"{n} test tasks" for n in sorted(set(part.groupby("group")["task"].nunique())))
        ax.set_title(f"{READING_TITLES.get(reading, reading)} \u2014 {counts}", fontsize=FONT, pad=18)
    fig.subplots_adjust(hspace=0.75)
    legend_below(fig, list(axes), ncol=2, fontsize=FONT)
    return save(fig, Path(figures_dir) / "zero_shot.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
