"""What a results column's labels say, read the same way by the report and the figures: the priors a teacher's
label carries (``tscl+symmetry+model``), the curricula that are not learned, and a set of seeds as text. The
figures and the analysis may not import `curgen.teachers`, so they read the names from `curgen.catalog`, as the
teachers' registry does.
"""

from __future__ import annotations

from curgen.catalog import PRIORS, TEACHERS

__all__ = ["PRIORS", "FIXED", "base_name", "has_prior", "seeds_text"]

FIXED: tuple[str, ...] = tuple(teacher.name for teacher in TEACHERS if teacher.kind == "fixed")
"""The curricula that are not learned, in the registry's order."""


def base_name(teacher: str) -> str:
    """A teacher's name without the priors its label carries: 'tscl+symmetry+model' -> 'tscl'; a combination of
    ablation variants keeps its name: 'mask-forced+time-aware'."""
    first, *rest = teacher.split("+")
    return "+".join([first, *(part for part in rest if part not in PRIORS)])


def has_prior(teacher: str) -> bool:
    """Whether the label says the teacher is handed a prior ('+symmetry', '+map', '+model', '+design')."""
    return any(part in PRIORS for part in teacher.split("+")[1:])


def seeds_text(seeds, through: str = "..") -> str:
    """Seeds (any iterable of ints, repeats allowed) in ascending order, each run of more than two without a gap
    as first, ``through``, last, the others listed: [0, 1, 2, 3] -> '0..3', [0, 2, 3] -> '0, 2, 3', [3] -> '3',
    [0, 1, 2, 10, 11, 13] -> '0..2, 10, 11, 13'. ``through``: '..' in markdown, the CLI and most figures; a figure
    may set it as type sets a range, with an en dash."""
    runs: list[list[int]] = []
    for seed in sorted(int(s) for s in set(seeds)):
        if runs and seed == runs[-1][-1] + 1:
            runs[-1].append(seed)
        else:
            runs.append([seed])
    return ", ".join(f"{run[0]}{through}{run[-1]}" if len(run) > 2 else ", ".join(map(str, run)) for run in runs)
