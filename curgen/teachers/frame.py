"""The target's frame: the symmetries of the four-room world, used by teachers to see a target and the
sources relative to it.

The world (`curgen.world.gridworld`) is invariant under the 8 symmetries of the square (the dihedral group D4):
the 10x10 grid, the room split and the doors in the middle of each shared edge all map onto themselves. A
symmetry maps rooms to rooms, so it maps each static source S(a>b) to the static source S(g(a)>g(b)); it
leaves the dynamic source and the target as they are (both are defined by the target). Under a symmetry the
student's cost is the same in distribution (its ties and exploration draws are uniform over actions).

`frame_of(task)` picks, for a target, the symmetry that carries it to its *canonical* orientation: the start
room to TL, and the goal room to TL (same room), TR (adjacent) or BR (diagonal). Where two symmetries do that
(same room, diagonal rooms: the reflection about the TL-BR diagonal keeps both rooms), the one that puts the
start cell on or above that diagonal (x >= y) is taken, then the goal cell (x >= y); this is a tie-break on
the target's own cells. A teacher that keys what it learns on canonical actions (`to_canonical`) and maps its
choice back (`to_world`) learns one thing for all targets that are the same up to symmetry: e.g. every
diagonal target, including the extrapolation test set's TL -> BR targets, shares one canonical context. This
uses the world's geometry (a property of the environment), not any curriculum.
"""

from __future__ import annotations

import numpy as np

from curgen.cmdp import DYNAMIC, N_ACTIONS, TARGET  # noqa: F401  (the frame's actions are the CMDP's)
from curgen.world import gridworld as gw

RELATION_INDEX = {name: i for i, name in enumerate(gw.RELATIONS)}
CANONICAL_GOAL_ROOM = (0, 1, 3)
"""Goal room of a canonical target for each relation (index of gw.RELATIONS): TL, TR, BR; start room TL."""


def _transform(g: int, x: int, y: int) -> tuple[int, int]:
    """Symmetry g (0..7) of the square applied to cell (x, y): bit 2 transposes, bit 0 mirrors x, bit 1 y."""
    last = gw.SIZE - 1
    if g & 4:
        x, y = y, x
    if g & 1:
        x = last - x
    if g & 2:
        y = last - y
    return x, y


def _cell_maps() -> np.ndarray:
    maps = np.empty((8, gw.N_CELLS), dtype=np.int64)
    for g in range(8):
        for c in range(gw.N_CELLS):
            maps[g, c] = gw.cell(*_transform(g, *gw.coords(c)))
    return maps


CELL_MAP = _cell_maps()
"""int64 (8, 100): CELL_MAP[g, c] is the image of cell c under symmetry g."""
ROOM_MAP = np.array([[gw.ROOM_OF[CELL_MAP[g, gw.room_cells(r)[0]]] for r in range(4)] for g in range(8)])
"""int64 (8, 4): ROOM_MAP[g, r] is the image of room r under symmetry g."""
ACTION_MAP = np.array([[gw.STATIC_SOURCES.index((int(ROOM_MAP[g, a]), int(ROOM_MAP[g, b])))
                        for a, b in gw.STATIC_SOURCES] + [DYNAMIC, TARGET] for g in range(8)])
"""int64 (8, 10): ACTION_MAP[g, a] is the CMDP action that symmetry g maps action a to."""
INVERSE_ACTION_MAP = np.argsort(ACTION_MAP, axis=1)
"""int64 (8, 10): the inverse permutation of each row of ACTION_MAP."""


def _frames() -> tuple[np.ndarray, np.ndarray]:
    frames = np.empty(len(gw.TASKS), dtype=np.int64)
    relations = np.empty(len(gw.TASKS), dtype=np.int64)
    for task, (start, goal) in enumerate(gw.TASKS):
        rel = RELATION_INDEX[gw.relation(int(start), int(goal))]
        best = None
        for g in range(8):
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


def _student_action_maps() -> np.ndarray:
    maps = np.empty((8, gw.N_MOVES), dtype=np.int64)
    for g in range(8):
        for a, (dx, dy) in enumerate(gw.MOVES):
            # The image of a move is the difference of the images of its two ends (away from the border).
            x0, y0 = _transform(g, 4, 4)
            x1, y1 = _transform(g, 4 + dx, 4 + dy)
            maps[g, a] = gw.MOVES.index((x1 - x0, y1 - y0))
    return maps


STUDENT_ACTION_MAP = _student_action_maps()
"""int64 (8, 4): STUDENT_ACTION_MAP[g, a] is the student action (up, down, left, right) that symmetry g maps
move a to."""
Q_PERMUTATION = np.array([np.argsort((CELL_MAP[g][:, None] * gw.N_MOVES + STUDENT_ACTION_MAP[g][None, :])
                                     .reshape(-1)) for g in range(8)])
"""int64 (8, 400): a Q-table flattened cell-major, ``q``, seen in frame g is ``q[Q_PERMUTATION[g]]``: entry
(g(c), g(a)) of the result is entry (c, a) of ``q``."""


def canonical_q(task: int, q: np.ndarray) -> np.ndarray:
    """The student's Q-table ``q`` (..., 400), cell-major, in target ``task``'s canonical frame."""
    return q[..., Q_PERMUTATION[TASK_FRAME[task]]]
