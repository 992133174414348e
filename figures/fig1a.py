"""Figure 1(a): one target task in the four-room gridworld, drawn from the layout in `curgen.world.gridworld`.

Cells are unit squares, cell (x, y) spanning [x, x + 1] x [y, y + 1], with y growing downwards as in the
gridworld's coordinates (row 0 at the top). Walls are thin: they lie on the lines between rooms, with a
one-cell gap at each door. As in the paper, the red arrow is the agent (at the start) and the green circle is
the goal.
"""

from __future__ import annotations

import sys
from pathlib import Path

from matplotlib.lines import Line2D

from curgen.world.gridworld import DOORS, ROOM, ROOM_NAMES, SIZE, cell, relation, room_of
from figures.style import FONT, SMALL_FONT, plt, save

READS: tuple[str, ...] = ()
"""Experiments whose CSVs `main` reads, in run order (none: the layout comes from curgen.world.gridworld)."""

START = (1, 1)
GOAL = (8, 7)


def wall_segments() -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The inner walls as ((x0, y0), (x1, y1)) segments in cell units: the two lines between the rooms, each
    cut at the doors of `DOORS` (a door between horizontal neighbours opens the vertical line over one row; one
    between vertical neighbours opens the horizontal line over one column)."""
    vertical_gaps = sorted(a[1] for _, _, a, b in DOORS if a[1] == b[1])  # rows where x = ROOM is open
    horizontal_gaps = sorted(a[0] for _, _, a, b in DOORS if a[0] == b[0])  # columns where y = ROOM is open
    segments = []
    for gaps, along_x in ((vertical_gaps, False), (horizontal_gaps, True)):
        cuts = [0, *[c for g in gaps for c in (g, g + 1)], SIZE]
        for lo, hi in zip(cuts[::2], cuts[1::2], strict=True):
            if hi > lo:
                segments.append(((lo, ROOM), (hi, ROOM)) if along_x else ((ROOM, lo), (ROOM, hi)))
    return segments


def plot(ax=None, start: tuple[int, int] = START, goal: tuple[int, int] = GOAL):
    """Draw the gridworld with the task from ``start`` to ``goal`` ((x, y) cells); returns the Axes."""
    start_cell, goal_cell = cell(*start), cell(*goal)  # validates both
    if start_cell == goal_cell:
        raise ValueError(f"start == goal == {start}: a task must start and end on different cells")
    if ax is None:
        _, ax = plt.subplots(figsize=(7.4, 4.9))
    for k in range(SIZE + 1):
        ax.plot([k, k], [0, SIZE], color="0.85", linewidth=0.8, zorder=1)
        ax.plot([0, SIZE], [k, k], color="0.85", linewidth=0.8, zorder=1)
    for (x0, y0), (x1, y1) in wall_segments():
        ax.plot([x0, x1], [y0, y1], color="black", linewidth=4, solid_capstyle="butt", zorder=3)
    ax.plot([0, SIZE, SIZE, 0, 0], [0, 0, SIZE, SIZE, 0], color="black", linewidth=4, solid_capstyle="projecting",
            zorder=3)
    for room, name in enumerate(ROOM_NAMES):  # in each room's outer corner, clear of the doors
        right, bottom = room % 2, room // 2
        ax.text(SIZE - 0.12 if right else 0.12, SIZE - 0.08 if bottom else 0.08, name, ha="right" if right else "left",
                va="bottom" if bottom else "top", fontsize=11, color="0.55", fontweight="bold", zorder=2)
    sx, sy = start
    ax.annotate("", xy=(sx + 0.88, sy + 0.5), xytext=(sx + 0.12, sy + 0.5), zorder=4,
                arrowprops={"arrowstyle": "simple,head_width=1.1,head_length=0.9,tail_width=0.45",
                            "color": "#d62728", "linewidth": 0})
    gx, gy = goal
    ax.add_patch(plt.Circle((gx + 0.5, gy + 0.5), 0.32, color="#2ca02c", zorder=4))
    ax.set_xlim(-0.15, SIZE + 0.15)
    ax.set_ylim(SIZE + 0.15, -0.15)  # y grows downwards: row 0 at the top, as in the gridworld's coordinates
    ax.set_aspect("equal")
    ax.set_xticks([k + 0.5 for k in range(SIZE)], [str(k) for k in range(SIZE)])
    ax.set_yticks([k + 0.5 for k in range(SIZE)], [str(k) for k in range(SIZE)])
    ax.tick_params(length=0, labelsize=SMALL_FONT, labeltop=True, labelbottom=False)
    ax.xaxis.set_label_position("top")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    for spine in ax.spines.values():
        spine.set_visible(False)
    rel = relation(start_cell, goal_cell)
    handles = [Line2D([], [], marker=">", color="#d62728", linestyle="none", markersize=10,
                      label=f"agent at start {start} ({ROOM_NAMES[room_of(start_cell)]})"),
               Line2D([], [], marker="o", color="#2ca02c", linestyle="none", markersize=10,
                      label=f"goal {goal} ({ROOM_NAMES[room_of(goal_cell)]}), {rel} room"),
               Line2D([], [], color="black", linewidth=3, label="wall (gaps are the doors)")]
    # Right of the grid, so that the figure is as wide as paper.md's column and its grid no taller than it needs.
    ax.legend(handles=handles, loc="center left", bbox_to_anchor=(1.03, 0.5), ncol=1, fontsize=FONT, frameon=False,
              labelspacing=1.2)
    return ax


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/fig1a.png. ``results_dir`` is unused (the layout comes from curgen.world.gridworld); it keeps
    the signature every figure module shares."""
    del results_dir
    ax = plot()
    return save(ax.figure, Path(figures_dir) / "fig1a.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
