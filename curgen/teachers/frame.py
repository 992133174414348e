"""The target's frame: the symmetries of the four-room world, used by teachers to see a target and the
sources relative to it.

The world is invariant under the 8 symmetries of the square (`curgen.world.symmetry`, the one implementation
of them, which says what each does to cells, rooms, moves and the tasks a curriculum trains).

`frame_of(task)` picks, for a target, the symmetry that carries it to its *canonical* orientation: the start
room to TL, and the goal room to TL (same room), TR (adjacent) or BR (diagonal). Where two symmetries do that
(same room, diagonal rooms: the reflection about the TL-BR diagonal keeps both rooms), the one that puts the
start cell on or above that diagonal (x >= y) is taken, then the goal cell (x >= y); this is a tie-break on
the target's own cells. A teacher that keys what it learns on canonical actions (`to_canonical`) and maps its
choice back (`to_world`) learns one thing for all targets that are the same up to symmetry: e.g. every
diagonal target, including the extrapolation test set's TL -> BR targets, shares one canonical context. This
uses the world's geometry (a property of the environment), not any curriculum; but it is more than the CMDP
tells a teacher, so it is a prior, "symmetry" in `curgen.teachers.HANDED`: only a form handed it (its label
says "+symmetry") reads this module, and tests/test_protocol.py checks that no blind form does.
"""

from __future__ import annotations

import numpy as np

from curgen.world import gridworld as gw
from curgen.world.gridworld import DYNAMIC, N_TASK_KINDS, TARGET  # noqa: F401  (the frame's actions are the CMDP's)
from curgen.world.symmetry import (  # noqa: F401  (the frame's maps are the world's symmetries)
    ACTION_MAP,
    CELL_MAP,
    INVERSE_ACTION_MAP,
    N_SYMMETRIES,
    Q_PERMUTATION,
    ROOM_MAP,
)
from curgen.world.symmetry import MOVE_MAP as STUDENT_ACTION_MAP  # noqa: F401

N_ACTIONS = N_TASK_KINDS
RELATION_INDEX = {name: i for i, name in enumerate(gw.RELATIONS)}
CANONICAL_GOAL_ROOM = (0, 1, 3)
"""Goal room of a canonical target for each relation (index of gw.RELATIONS): TL, TR, BR; start room TL."""


def _frames() -> tuple[np.ndarray, np.ndarray]:
    frames = np.empty(len(gw.TASKS), dtype=np.int64)
    relations = np.empty(len(gw.TASKS), dtype=np.int64)
    for task, (start, goal) in enumerate(gw.TASKS):
        rel = RELATION_INDEX[gw.relation(int(start), int(goal))]
        best = None
        for g in range(N_SYMMETRIES):
            s, t = CELL_MAP[g, start], CELL_MAP[g, goal]
            if gw.ROOM_OF[s] != 0 or gw.ROOM_OF[t] != CANONICAL_GOAL_ROOM[rel]:
                continue
            (sx, sy), (tx, ty) = gw.coords(int(s)), gw.coords(int(t))
            key = (sx >= sy, tx >= ty, -g)
            if best is None or key > best[0]:
                best = (key, g)
        frames[task], relations[task] = best[1], rel
    return frames, relations


TASK_FRAME, TASK_RELATION = _frames()
"""int64 (9900,) each: the canonical symmetry of every target task, and its relation (index of gw.RELATIONS)."""


def frame_of(task: int) -> int:
    """The symmetry (0..7) that carries target ``task`` to its canonical orientation."""
    return int(TASK_FRAME[task])


def relation_of(task: int) -> int:
    """Room relation of target ``task``: 0 same, 1 adjacent, 2 diagonal (gw.RELATIONS)."""
    return int(TASK_RELATION[task])


def to_canonical(task: int, action: int) -> int:
    """The canonical action (action in the target's canonical frame) of world action ``action``."""
    return int(ACTION_MAP[TASK_FRAME[task], action])


def to_world(task: int, canonical_action: int) -> int:
    """The world action of ``canonical_action`` for target ``task``: the inverse of `to_canonical`."""
    return int(INVERSE_ACTION_MAP[TASK_FRAME[task], canonical_action])


def canonical_cells(task: int) -> tuple[int, int]:
    """(start, goal) cells of target ``task`` in its canonical frame."""
    start, goal = gw.TASKS[task]
    g = TASK_FRAME[task]
    return int(CELL_MAP[g, start]), int(CELL_MAP[g, goal])


def canonical_q(task: int, q: np.ndarray) -> np.ndarray:
    """The student's Q-table ``q`` (..., 400), cell-major, in target ``task``'s canonical frame."""
    return q[..., Q_PERMUTATION[TASK_FRAME[task]]]
