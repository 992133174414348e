"""What the teacher teaches: for each curriculum (the paper's teacher, each ablation variant, the teachers study's
teachers, the natural curriculum) the share of episodes with each kind of task (curgen.analysis.composition.KINDS) at
each position of the curriculum, by the target's room relation, early and late in training, from the interpolation
rows of interpolation.csv, ablation.csv, teachers.csv and natural.csv.

Two PNGs per reading, so that a cell's number reads at paper.md's width (`figures.style.EMBED_WIDTH`):
curriculum_map_<reading>.png,
the paper's teacher and its ablation variants (`GROUPS`), and curriculum_map_teachers_<reading>.png, the teachers
study's teachers (where teachers.csv exists); the natural curriculum, the aimed curriculum by design, is the last
row of each."""

from __future__ import annotations

import sys
import textwrap
from fractions import Fraction
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.ticker import PercentFormatter

from curgen import results
from curgen.analysis import composition
from curgen.analysis.labels import seeds_text
from curgen.world.gridworld import RELATIONS
from figures.style import READING_TITLES, SMALL_FONT, plt, save_per_reading

READS: tuple[str, ...] = ("natural", "interpolation", "ablation", "teachers")
"""Experiments whose CSVs `main` reads, in run order (natural and teachers where present: `composition.load`)."""

GROUPS = {"": "the paper's DQN teacher and its ablation variants", "teachers": "the teachers study's teachers"}
"""Each PNG's file-name infix (curriculum_map_<infix>_<reading>.png; none for the first) -> what its rows are."""
NATURAL = "natural"
"""The curriculum drawn last in every PNG: on-path sources, then the dynamic source, then the target, by design."""
WIDTH = 10.8
"""The figure's width in inches, the same for every number of rows, so that a cell's number is the same size in
every map: shown at paper.md's width (`figures.style.EMBED_WIDTH`), about 9.5 px high."""
ROW_HEIGHT = 0.95
"""Inches per row of panels (one curriculum)."""
NUMBER_SIZE = SMALL_FONT
"""The font size of a cell's number, the smallest text; the other text is a point or two larger."""

CMAP = "YlGnBu"
"""One sequential colormap for every panel, on the fixed range [0, 1] of a share."""
HIDDEN = 0.005
"""Cells whose share is below this (which would print as 0%) are left unannotated, to cut clutter."""
EVERY = "all"
"""A cell's text where every episode has that kind of task there: three digits (100) would not fit a cell at the
others' size; a share short of every episode prints at most 99."""
DARK = 0.55
"""Shares above this are drawn dark by CMAP, so their numbers are printed in white."""
RELATION_TITLES = {"same": "targets within one room", "adjacent": "targets in adjacent rooms",
                   "diagonal": "targets in diagonal rooms"}
SPAN_TITLES = {"early": f"early (first {composition.EARLY})", "late": f"late (last {composition.LATE})"}
"""A column's title: the span's episodes of each run."""


def seeds_caption(df: pd.DataFrame) -> str:
    """The seeds behind each row of panels, teachers with the same seeds grouped, e.g. 'paper, natural: seeds
    0–9; mask-forced, time-aware: seeds 0–4': what a map's caption in paper.md says of its seeds."""
    groups: dict[str, list[str]] = {}
    for teacher in composition.teacher_order(df):
        groups.setdefault(seeds_text(df.loc[df["teacher"] == teacher, "seed"], through="\u2013"), []).append(teacher)
    return "; ".join(f"{', '.join(teachers)}: seeds {seeds}" for seeds, teachers in groups.items())


def _wrap(name: str, width: int = 12) -> str:
    """A teacher's name broken after '+' and at hyphens into lines of at most ``width`` characters where it
    can be, so a row label fits beside its own row of panels."""
    return "\n".join(textwrap.fill(part, width) for part in name.replace("+", "+\n").splitlines())


def cell_text(share: float) -> str:
    """A cell's text: its share in percent, rounded but at most 99 short of every episode, or `EVERY`."""
    return EVERY if share >= 1.0 else f"{min(round(100 * share), 99):.0f}"


def _heatmap(ax, shares: np.ndarray):
    """Draw one (len(KINDS), N_POSITIONS) share array with its percentages; returns the image."""
    image = ax.imshow(np.ma.masked_invalid(shares), cmap=CMAP, vmin=0.0, vmax=1.0, aspect="auto")
    if np.isnan(shares).all():
        ax.text(0.5, 0.5, "no episodes", transform=ax.transAxes, ha="center", va="center", fontsize=NUMBER_SIZE)
    for (k, p), share in np.ndenumerate(shares):
        if share >= HIDDEN:
            ax.text(p, k, cell_text(share), ha="center", va="center", fontsize=NUMBER_SIZE,
                    color="white" if share > DARK else "black")
    # No ticks on inner panels: the outer panels label them all, and tick objects are most of the drawing time.
    ax.set_xticks([])
    ax.set_yticks([])
    return image


def plot(df: pd.DataFrame):
    """Panels of one reading's rows: one row per teacher (`composition.teacher_order`), one column per (room
    relation, training window); returns the Axes, an (n_teachers, len(RELATIONS) * len(WINDOWS)) array. The
    figure also holds a colorbar, the relation headers and, above the row labels, the reading."""
    if df["reading"].nunique() != 1:
        raise ValueError(f"plot wants the rows of one reading, got {sorted(df['reading'].unique())}")
    teachers = composition.teacher_order(df)
    windows = {window: composition.span_mask(df, window) for window in composition.SPANS}
    relations = {rel: (df["relation"] == rel).to_numpy() for rel in RELATIONS}
    n_windows = len(composition.SPANS)
    # A narrow blank column between relations keeps each relation's two windows together by eye; the last
    # column is the colorbar's.
    ratios = []
    for i in range(len(RELATIONS)):
        ratios += [1.0] * n_windows + ([0.12] if i < len(RELATIONS) - 1 else [0.1, 0.07])
    height = ROW_HEIGHT * len(teachers) + 1.3
    fig = plt.figure(figsize=(WIDTH, height))
    # Fixed margins in inches: room above the panels for the window titles and relation headers, left of them for
    # the row labels and the kinds, so that the figure keeps its width and its text its size.
    grid = fig.add_gridspec(len(teachers), len(ratios), width_ratios=ratios, wspace=0.06, hspace=0.14,
                            top=1 - 0.85 / height, bottom=0.45 / height, left=1.75 / WIDTH, right=1 - 0.35 / WIDTH)
    columns = [(rel, window, i * (n_windows + 1) + j)
               for i, rel in enumerate(RELATIONS) for j, window in enumerate(composition.SPANS)]
    axes = np.empty((len(teachers), len(columns)), dtype=object)
    for r, teacher in enumerate(teachers):
        is_teacher = (df["teacher"] == teacher).to_numpy()
        for c, (rel, window, g) in enumerate(columns):
            ax = axes[r, c] = fig.add_subplot(grid[r, g])
            mask = is_teacher & windows[window] & relations[rel]
            image = _heatmap(ax, composition.position_shares(df[mask]))
            if r == 0:
                ax.set_title(SPAN_TITLES[window], fontsize=NUMBER_SIZE + 0.5)
            if r == len(teachers) - 1:
                ax.set_xticks(range(composition.N_POSITIONS), range(1, composition.N_POSITIONS + 1),
                              fontsize=NUMBER_SIZE)
                ax.tick_params(axis="x", length=0)
                if c == 0:
                    ax.set_xlabel("position in curriculum", fontsize=NUMBER_SIZE + 0.5)
        axes[r, 0].set_yticks(range(len(composition.KINDS)), composition.KINDS, fontsize=NUMBER_SIZE)
        axes[r, 0].tick_params(axis="y", length=0)
        axes[r, 0].set_ylabel(_wrap(teacher), fontsize=NUMBER_SIZE + 1, fontweight="bold", rotation=0, ha="right",
                              va="center", labelpad=4)
    for i, rel in enumerate(RELATIONS):
        left, right = axes[0, i * n_windows].get_position(), axes[0, (i + 1) * n_windows - 1].get_position()
        chance = Fraction(composition.on_path_chance(rel)).limit_denominator(8)
        fig.text((left.x0 + right.x1) / 2, left.y1 + 0.27 / fig.get_figheight(),
                 f"{RELATION_TITLES[rel]}\n(chance on path: {chance})", ha="center", va="bottom",
                 fontsize=NUMBER_SIZE + 1.5)
    reading = str(df["reading"].iloc[0])
    fig.text(0.1 / WIDTH, left.y1 + 0.27 / fig.get_figheight(),
             READING_TITLES.get(reading, reading).replace(" (", "\n("), ha="left", va="bottom",
             fontsize=NUMBER_SIZE + 1.5, fontweight="bold")
    span = slice(1, -1) if len(teachers) > 2 else slice(None)  # the middle rows, when there are any
    bar = fig.colorbar(image, cax=fig.add_subplot(grid[span, -1]), format=PercentFormatter(xmax=1))
    bar.set_label("share of episodes", fontsize=NUMBER_SIZE + 0.5)
    bar.ax.tick_params(labelsize=NUMBER_SIZE)
    return axes


def groups(df: pd.DataFrame, variants) -> dict[str, list[str]]:
    """The rows of each PNG (`GROUPS`' infix -> teachers in `composition.teacher_order`): the paper's teacher and
    the ablation's ``variants``, then the teachers study's others, the natural curriculum last in each; a group
    with no teacher but the natural curriculum is left out."""
    order = composition.teacher_order(df)
    first = [t for t in order if t == "paper" or t in set(variants)]
    rest = [t for t in order if t not in first and t != NATURAL]
    natural = [NATURAL] if NATURAL in order else []
    return {infix: rows + natural for infix, rows in zip(GROUPS, (first, rest), strict=True) if rows}


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/curriculum_map_<reading>.png (the paper's teacher and its ablation variants) and, with
    teachers.csv, curriculum_map_teachers_<reading>.png (the teachers study's), from results_dir's
    interpolation.csv, ablation.csv, teachers.csv and natural.csv (see `composition.load`)."""
    df = composition.load(Path(results_dir))
    variants = results.load(Path(results_dir), "ablation")["teacher"].unique()  # read already: `results.load` keeps it
    paths = []
    for infix, teachers in groups(df, variants).items():

        def draw(part: pd.DataFrame, reading: str, infix: str = infix):
            return plot(part)[0, 0].figure

        paths += save_per_reading(df[df["teacher"].isin(teachers)], figures_dir,
                                  "_".join(("curriculum_map", infix)) if infix else "curriculum_map", draw)
    return paths


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
