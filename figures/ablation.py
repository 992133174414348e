"""Teacher ablation: each variant's smoothed curriculum cost over the paired target-only cost, interpolation
and extrapolation, one PNG per reading, from ablation.csv (the variants) and interpolation.csv /
extrapolation.csv (the paper's teacher, on the ablation's seeds)."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from figures.style import (
    READING_TITLES,
    SMOOTHING,
    effective_window,
    plt,
    ratio_curve,
    read_curricula,
    save_per_reading,
)

COLORS = ("#c44e52", "#4c72b0", "#55a868", "#8172b2", "#ccb974", "#64b5cd", "#937860")


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING):
    """Two panels (interpolation, extrapolation test phase) of one reading's rows; returns the axes."""
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    for ax, experiment in zip(axes, ("interpolation", "extrapolation"), strict=True):
        rows = df[df["experiment"] == experiment]
        if experiment == "extrapolation":
            rows = rows[rows["phase"] == "test"]
        for color, teacher in zip(COLORS, dict.fromkeys(rows["teacher"]), strict=False):
            part = rows[rows["teacher"] == teacher]
            used = effective_window(part["episode"].nunique(), window)
            episodes, ratio = ratio_curve(part, used)
            ax.plot(episodes, ratio, color=color, linewidth=1.5 if teacher == "paper" else 1.1, label=teacher)
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
        ax.set_title(f"{experiment}{' (test phase)' if experiment == 'extrapolation' else ''}", fontsize=10)
        ax.set_xlabel("CMDP episode")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("teacher cost / target-only cost\n(trailing moving averages, mean over seeds)")
    axes[0].legend(fontsize=8, loc="upper right", framealpha=0.9)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/ablation_<reading>.png from results_dir/ablation.csv and the main runs beside it."""
    ablation = read_curricula(results_dir, "ablation")
    seeds = set(ablation["seed"])
    main_runs = [read_curricula(results_dir, e) for e in ("interpolation", "extrapolation")]
    df = pd.concat([*(m[m["seed"].isin(seeds)] for m in main_runs), ablation], ignore_index=True)
    used = effective_window(df["episode"].nunique())

    def draw(part: pd.DataFrame, reading: str):
        fig = plot(part)[0].figure
        fig.suptitle(f"Teacher ablation \u2014 {READING_TITLES.get(reading, reading)}; seeds "
                     f"{', '.join(map(str, sorted(seeds)))}; trailing {used}-episode averages "
                     "(below 1: cheaper than target-only)", fontsize=11, y=1.02)
        return fig

    return save_per_reading(df, figures_dir, "ablation", draw)

if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
