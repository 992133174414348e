"""What every teacher module shares: the curriculum-policy interface, `CurriculumPolicy`, which lives with the
episode loop that runs it (`curgen.cmdp`, a layer below the teachers) and is named here for the teachers, and
the checks a teacher factory makes of its arguments.
"""

from __future__ import annotations

from curgen.checks import check_int
from curgen.cmdp import CurriculumPolicy

__all__ = ["CurriculumPolicy", "check_max_length", "check_planned"]


def check_planned(planned_episodes: int) -> None:
    """The check every teacher factory makes of the episodes its run plans: a positive integer."""
    check_int("planned_episodes", planned_episodes, 1)


def check_max_length(max_length: int, max_sources: int) -> None:
    """A teacher's longest curriculum must fit the CMDP's source cap (`CMDPConfig.max_sources`)."""
    check_int("max_length", max_length, 0, max_sources, f" (the CMDP caps curricula at {max_sources} sources)")
