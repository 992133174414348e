"""Reward sensitivity: the natural and random curricula's cost over the paired target-only cost as the goal
reward R varies, overall and by room relation, with 95% bootstrap intervals over seeds, and the best teacher
variant on interpolation at the R it was run at; below, the natural curriculum again, alone on a y-axis of its own
(`ZOOMED`); one PNG from sensitivity.csv."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.labels import FIXED
from curgen.analysis.selection import summed_ratio, sweep_parts
from curgen.analysis.stats import LAST
from curgen.results import load
from curgen.world import gridworld as gw
from figures.style import FONT, SMALL_FONT, color, plt, save, target_only_line

READS: tuple[str, ...] = ("sensitivity",)
"""Experiments whose CSVs `main` reads, in run order."""

RELATIONS = ("all", *gw.RELATIONS)
"""The panels' columns: every task of the sweep, then each room relation."""
ZOOMED = "natural"
"""The curriculum drawn again alone, in a row of its own, on a y-axis of its own range: beside the random
curriculum's, which reaches 4 at some R, its rise and fall about 1 would be flattened."""
READING_MARKS = {0.0: "literal", 10.0: "goal-reward"}
"""The goal rewards of the two readings the main runs use, marked on the x-axis."""


def ratios(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (teacher, relation, goal_reward) of sensitivity.csv's rows ``df``: the paired ratio and its CI
    over seeds, on the sums `curgen.analysis.selection.sweep_parts` takes (a learning teacher: of the last LAST
    episodes of its run)."""
    rows = []
    for teacher, reward, sums in sweep_parts(df):
        for relation in RELATIONS:
            sub = sums if relation == "all" else sums[sums["relation"] == relation]
            estimate, low, high = summed_ratio(sub) if len(sub) else (np.nan,) * 3
            rows.append({"teacher": teacher, "relation": relation, "goal_reward": reward, "ratio": estimate,
                         "low": low, "high": high, "seeds": sub["seed"].nunique()})
    return pd.DataFrame(rows).sort_values(["teacher", "relation", "goal_reward"], kind="stable")


def _fixed_line(ax, line: pd.DataFrame, teacher: str):
    """A fixed curriculum's ratios against R, with their 95% band."""
    x = line["goal_reward"].to_numpy()
    ax.plot(x, line["ratio"], color=color(teacher), marker="o", markersize=3.5, label=teacher)
    ax.fill_between(x, line["low"], line["high"], color=color(teacher), alpha=0.2, linewidth=0)


def _mark_readings(ax):
    """The R of the two readings, a dashed line each, named at the panel's foot."""
    for reward, name in READING_MARKS.items():
        ax.axvline(reward, color="0.6", linewidth=0.8, linestyle="--")
        ax.text(reward, 0.02, f" {name}", transform=ax.get_xaxis_transform(), fontsize=SMALL_FONT, color="0.4",
                va="bottom", rotation=90)


def plot(df: pd.DataFrame, axes=None):
    """Two rows of four panels (all tasks, then each room relation, named above the columns) of the sweep's ratios
    against R: above, every curriculum; below, the natural curriculum alone (`ZOOMED`) on its own y-axis, as the
    row's y-label says. Returns the (2, 4) axes."""
    if axes is None:
        _, axes = plt.subplots(2, len(RELATIONS), figsize=(11, 6.6), sharex=True, sharey="row",
                               gridspec_kw={"hspace": 0.22})
    table = ratios(df)
    for column, relation in enumerate(RELATIONS):
        ax, zoom = axes[0][column], axes[1][column]
        rows = table[table["relation"] == relation]
        for teacher in dict.fromkeys(df["teacher"]):
            line = rows[rows["teacher"] == teacher]
            if teacher in FIXED:  # run at every R of the sweep: a line; a learning teacher, at the R it ran at
                _fixed_line(ax, line, teacher)
            else:
                x = line["goal_reward"].to_numpy()
                err = np.vstack([line["ratio"] - line["low"], line["high"] - line["ratio"]])
                ax.errorbar(x, line["ratio"], yerr=None if np.isnan(err).any() else err, color=color(teacher),
                            marker="s", markersize=5, linestyle="none", capsize=3,
                            label=f"{teacher} (interpolation, last {LAST})")
        natural = rows[rows["teacher"] == ZOOMED]
        if len(natural):
            _fixed_line(zoom, natural, ZOOMED)
        ax.set_title("all tasks" if relation == "all" else f"{relation} rooms", fontsize=FONT)
        for panel in (ax, zoom):
            _mark_readings(panel)
            target_only_line(panel)
            panel.grid(alpha=0.3)
            panel.tick_params(labelbottom=True, labelsize=SMALL_FONT)
        zoom.set_xlabel("goal reward R")
    axes[0][0].set_ylabel("curriculum cost / target-only cost")
    axes[1][0].set_ylabel(f"{ZOOMED} curriculum alone:\ncost / target-only cost")
    handles, labels = axes[0][0].get_legend_handles_labels()
    axes[0][0].figure.legend(handles, labels, fontsize=FONT, loc="upper center", ncol=len(labels),
                             bbox_to_anchor=(0.5, 0.02), frameon=False)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/sensitivity.png from results_dir/sensitivity.csv."""
    df = load(results_dir, "sensitivity")
    axes = plot(df)
    return save(axes[0][0].figure, Path(figures_dir) / "sensitivity.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
