"""What every teacher module shares: the curriculum-policy interface, `CurriculumPolicy`, which lives with the
episode loop that runs it (`curgen.cmdp`, a layer below the teachers) and is named here for the teachers, the
checks a teacher factory makes of its arguments, and the actions of a form handed the symmetries
(`InCanonicalFrame`).
"""

from __future__ import annotations

from curgen.checks import check_int
from curgen.cmdp import CurriculumPolicy
from curgen.teachers import frame

__all__ = ["CurriculumPolicy", "InCanonicalFrame", "check_max_length", "check_planned"]


class InCanonicalFrame:
    """A teacher that learns in the target's canonical frame when handed the symmetries (``symmetry`` True,
    `curgen.teachers.frame`) and in the world's otherwise: its actions between the two frames. A blind form's are
    the identity, and it never reads the frame, so the protocol test can forbid the frame to it."""

    symmetry: bool

    def to_own(self, task: int, action: int) -> int:
        """The world's ``action`` on target ``task`` in the frame the teacher learns in."""
        return frame.to_canonical(task, action) if self.symmetry else action

    def to_world(self, task: int, action: int) -> int:
        """The teacher's ``action`` on target ``task``, in the world's frame."""
        return frame.to_world(task, action) if self.symmetry else action


def check_planned(planned_episodes: int) -> None:
    """The check every teacher factory makes of the episodes its run plans: a positive integer."""
    check_int("planned_episodes", planned_episodes, 1)


def check_max_length(max_length: int, max_sources: int) -> None:
    """A teacher's longest curriculum must fit the CMDP's source cap (`CMDPConfig.max_sources`)."""
    check_int("max_length", max_length, 0, max_sources, f" (the CMDP caps curricula at {max_sources} sources)")
