"""The representation study: each learner shown each representation of its target, zero-shot on the unseen pair
(left) and in interpolation's last 500 episodes (right), as its cost over the paired target-only cost with its 95%
bootstrap interval over seeds; the natural curriculum on the same seeds as a band, and zero-shot the search's
per-task limit on the test pair. One PNG, representation.png, from representation.csv and search.csv. Each teacher
keeps its colour of every figure (`figures.style.color`), its learner's hue in a shade per representation; a
learner has one marker, and its legend entry shows that marker in each of its teachers' colours
(`legend_entries`)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D

from curgen import catalog
from curgen.analysis import representation as study
from curgen.analysis.limits import search_limits
from curgen.results import load
from figures.style import FONT, SMALL_FONT, color, draw_limit, legend_below, plt, save, target_only_line

READS: tuple[str, ...] = ("search", "representation")
"""Experiments whose CSVs `main` reads."""
MARKERS = dict(zip(catalog.LEARNERS, ("o", "s", "^"), strict=True))
"""Each learner's marker."""
DODGE = 0.22
"""How far apart, in groups, the learners' points of one representation sit."""


def legend_entries() -> dict[str, tuple[Line2D, ...]]:
    """Learner -> its legend entry: its marker in the colour of each of its teachers, in the order of the x-axis."""
    return {learner: tuple(Line2D([], [], marker=MARKERS[learner], markersize=6, linestyle="none",
                                  color=color(study.name(learner, representation)))
                           for representation in catalog.REPRESENTED)
            for learner in catalog.LEARNERS}


def plot(rows, axes, limit=None):
    """The study's rows on two axes (zero-shot, interpolation), each point labelled with its teacher; ``limit``: the
    per-task limit's Interval on the test pair, drawn zero-shot, or None. Returns the axes."""
    learners = tuple(catalog.LEARNERS)
    shown = tuple(catalog.REPRESENTED)
    for ax, test in zip(axes, study.TESTS, strict=True):
        for i, learner in enumerate(learners):
            for j, representation in enumerate(shown):
                teacher = study.name(learner, representation)
                r = study.ratio(rows, teacher, test)
                x = j + DODGE * (i - (len(learners) - 1) / 2)
                ax.errorbar([x], [r.estimate], yerr=[[r.estimate - r.low], [r.high - r.estimate]], capsize=3,
                            marker=MARKERS[learner], markersize=6, color=color(teacher), linestyle="none",
                            label=teacher)
        natural = study.ratio(rows, "natural", test)
        ax.axhspan(natural.low, natural.high, color=color("natural"), alpha=0.15)
        ax.axhline(natural.estimate, color=color("natural"), linewidth=1.5, label="natural curriculum")
        if test == "zero-shot" and limit is not None:
            draw_limit(ax, limit, label="per-task limit at the cap, test pair")
        target_only_line(ax, "target only")
        ax.set_xticks(np.arange(len(shown)),
                      [f"{name}\n{' + '.join(catalog.REPRESENTED[name]) or 'blind'}" for name in shown])
        part = study.taken_rows(rows, test)
        one = part[(part["teacher"] == part["teacher"].iloc[0]) & (part["seed"] == part["seed"].iloc[0])]
        if test == "zero-shot":
            title = f"zero-shot on the unseen test pair ({int(one['episodes'].sum())} targets)"
        else:
            run = rows[(rows["experiment"] == test) & (rows["teacher"] == one["teacher"].iloc[0])
                       & (rows["seed"] == one["seed"].iloc[0])]
            title = f"interpolation, last {int(one['episodes'].sum())} of {int(run['episodes'].sum())} episodes"
        ax.set_title(title, fontsize=FONT)
        ax.tick_params(labelsize=SMALL_FONT)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("cost / paired target-only cost")
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/representation.png from results_dir/representation.csv and search.csv."""
    rows = load(results_dir, "representation")
    by = search_limits(results_dir, "per-task-cap", ("test",))
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.8), sharey=True)
    plot(rows, axes, by.get(("goal-reward", "test")))
    teachers = {study.name(learner, shape) for learner in catalog.LEARNERS for shape in catalog.REPRESENTED}
    # The lines by their own handles, the points by their learner's (`legend_entries`).
    lines = {label: handle for ax in axes for handle, label in zip(*ax.get_legend_handles_labels(), strict=True)
             if label not in teachers}
    legend_below(fig, axes, ncol=3, fontsize=FONT, entries={**legend_entries(), **lines},
                 handler_map={tuple: HandlerTuple(ndivide=None, pad=0.1)}, handlelength=5)
    return save(fig, Path(figures_dir) / "representation.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
