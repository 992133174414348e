"""What a results column's labels say, read the same way by the report and the figures: the priors a teacher's
label carries (``tscl+symmetry+model``), the curricula that are not learned, and a set of seeds as text. The
figures may not import `curgen.teachers`, so the names the teachers' registry uses are written here once for
every reader of results (`PRIORS` and `FIXED`, equal to `curgen.teachers.PRIORS` and `FIXED`: a test holds them
equal).
"""

from __future__ import annotations

PRIORS: tuple[str, ...] = ("symmetry", "map", "model", "design")
"""The words a teacher's label carries for what it is handed beyond the protocol, in the order a label names
them."""


FIXED: tuple[str, ...] = ("natural", "random")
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
    """Seeds (any iterable of ints, repeats allowed) as first, ``through``, last when more than two run without a
    gap, else listed: [0, 1, 2, 3] -> '0..3', [0, 2, 3] -> '0, 2, 3', [3] -> '3'. ``through``: '..' in markdown
    and most figures; a figure may set it as type sets a range, with an en dash."""
    seeds = sorted(int(s) for s in set(seeds))
    if len(seeds) > 2 and seeds[-1] - seeds[0] == len(seeds) - 1:
        return f"{seeds[0]}{through}{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)
