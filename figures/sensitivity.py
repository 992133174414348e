"""Reward sensitivity: the natural and random curricula's cost over the paired target-only cost as the goal
reward R varies, overall and by room relation, with 95% bootstrap intervals over seeds, and the best teacher
variant on interpolation at the R it was run at; one PNG from sensitivity.csv."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.selection import summed_ratio, sweep_parts
from curgen.analysis.stats import LAST
from curgen.results import load
from figures.style import color, plt, save, target_only_line

READS: tuple[str, ...] = ("sensitivity",)
"""Experiments whose CSVs `main` reads, in run order."""

RELATIONS = ("all", "same", "adjacent", "diagonal")
FIXED = ("natural", "random")
"""The curricula that are not learned, drawn as lines over every R of the sweep; a learning teacher is drawn as
points at the R it was run at."""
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


def plot(df: pd.DataFrame, axes=None):
    """Four panels (all tasks, then each room relation) of the sweep's ratios against R; returns the axes."""
    if axes is None:
        _, axes = plt.subplots(1, len(RELATIONS), figsize=(15, 4), sharey=True)
    table = ratios(df)
    for ax, relation in zip(axes, RELATIONS, strict=True):
        rows = table[table["relation"] == relation]
        for teacher in dict.fromkeys(df["teacher"]):
            line = rows[rows["teacher"] == teacher]
            x = line["goal_reward"].to_numpy()
            if teacher in FIXED:
                ax.plot(x, line["ratio"], color=color(teacher), marker="o", markersize=3.5, label=teacher)
                ax.fill_between(x, line["low"], line["high"], color=color(teacher), alpha=0.2, linewidth=0)
            else:
                err = np.vstack([line["ratio"] - line["low"], line["high"] - line["ratio"]])
                ax.errorbar(x, line["ratio"], yerr=None if np.isnan(err).any() else err, color=color(teacher),
                            marker="s", markersize=5, linestyle="none", capsize=3,
                            label=f"{teacher} (interpolation, last {LAST})")
        for reward, name in READING_MARKS.items():
            ax.axvline(reward, color="0.6", linewidth=0.8, linestyle="--")
            ax.text(reward, 0.02, f" {name}", transform=ax.get_xaxis_transform(), fontsize=7, color="0.4",
                    va="bottom", rotation=90)
        target_only_line(ax)
        ax.set_title("all tasks" if relation == "all" else f"{relation} rooms", fontsize=10)
        ax.set_xlabel("goal reward R")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("curriculum cost / target-only cost")
    handles, labels = axes[0].get_legend_handles_labels()
    axes[0].figure.legend(handles, labels, fontsize=9, loc="upper center", ncol=len(labels),
                          bbox_to_anchor=(0.5, 0.0), frameon=False)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/sensitivity.png from results_dir/sensitivity.csv."""
    df = load(results_dir, "sensitivity")
    axes = plot(df)
    seeds = sorted(df["seed"].unique())
    # A fixed curriculum runs every task of the sweep once per seed and R: the episodes its rows sum.
    sweep = df[df["phase"] == "sweep"]
    tasks = int(sweep.groupby(["teacher", "reading", "seed"])["episodes"].sum().max()) if len(sweep) else 0
    axes[0].figure.suptitle(
        f"Reward sensitivity \u2014 natural and random curricula on {tasks:,} tasks, seeds "
        f"{', '.join(map(str, seeds))}; 95% percentile bootstrap over seeds (below 1: cheaper than target-only)",
        fontsize=11, y=1.03)
    return save(axes[0].figure, Path(figures_dir) / "sensitivity.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
