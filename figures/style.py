"""Shared look of the figures."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # no screen here, and figures must draw identically everywhere

import io  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402

from curgen.results import write_atomic  # noqa: E402

RELATION_COLORS = {"same": "#4c72b0", "adjacent": "#dd8452", "diagonal": "#55a868"}
READING_TITLES = {"literal": "literal reading (goal reward 0)", "goal-reward": "goal-reward reading (+10 at goal)"}


def save(fig: plt.Figure, path) -> None:
    """Write a figure as PNG with fixed metadata, so redrawing the same CSV gives the same bytes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    write_atomic(path, buffer.getvalue())


def save_per_reading(df, figures_dir, prefix: str, draw) -> list[Path]:
    """For each reading of ``df`` (in order of first appearance), save ``draw(rows of that reading, reading)``,
    a Figure, as figures_dir/<prefix>_<reading>.png; returns the paths."""
    paths = []
    for reading in dict.fromkeys(df["reading"]):
        path = Path(figures_dir) / f"{prefix}_{reading}.png"
        save(draw(df[df["reading"] == reading], reading), path)
        paths.append(path)
    return paths
