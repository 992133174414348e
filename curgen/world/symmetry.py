"""The 8 symmetries of the square (the dihedral group D4), the one implementation the search and the teachers use.

The four-room world is invariant under each of them: the 10x10 grid, the split into 5x5 rooms and the doors in
the middle of the rooms' shared edges all map onto themselves, and the student's exploration treats its four
moves alike (its ties and random moves are uniform), so a task's cost and its image's are equal in distribution
(tests/test_symmetry.py checks every cell, room, move, source and target task).

Symmetry ``g`` (0..7) acts on a cell (x, y) in three bits: bit 2 transposes (x, y -> y, x), then bit 0 mirrors x
(x -> 9 - x) and bit 1 mirrors y. As a matrix on a cell's centred coordinates (2x - 9, 2y - 9) it is
``MATRICES[g]``, named ``NAMES[g]``.

What a symmetry does to each kind of thing, as lookup tables:
- cells: ``CELL_MAP`` (8, 100); rooms: ``ROOM_MAP`` (8, 4); the student's moves: ``MOVE_MAP`` (8, 4);
- the tasks a curriculum trains (the CMDP's actions, `gridworld.TASK_NAMES` order): ``ACTION_MAP`` (8, 10). A
  static source S(a>b) maps to S(g(a)>g(b)); the dynamic source and the target are defined by the target task
  and map to themselves;
- target tasks: ``TASK_MAP`` (8, 9900); a Q-table flattened cell-major: ``Q_PERMUTATION`` (8, 400).
"""

from __future__ import annotations

import numpy as np

from curgen.checks import check_int
from curgen.world import gridworld as gw

N_SYMMETRIES = 8
NAMES = ("identity", "mirror-x", "mirror-y", "rotate-180", "transpose", "rotate-90", "rotate-270", "anti-transpose")
"""Name of each symmetry, by index."""


def transform(g: int, x: int, y: int) -> tuple[int, int]:
    """Symmetry ``g`` (0..7) applied to cell (x, y): bit 2 transposes, then bit 0 mirrors x and bit 1 mirrors y."""
    check_int("symmetry", g, 0, N_SYMMETRIES - 1)
    last = gw.SIZE - 1
    if g & 4:
        x, y = y, x
    if g & 1:
        x = last - x
    if g & 2:
        y = last - y
    return x, y


def _matrix(g: int) -> np.ndarray:
    """The 2x2 integer matrix of ``g`` on centred coordinates (2x - 9, 2y - 9)."""
    swap = np.array([[0, 1], [1, 0]]) if g & 4 else np.eye(2, dtype=np.int64)
    return np.diag([-1 if g & 1 else 1, -1 if g & 2 else 1]) @ swap


MATRICES = np.array([_matrix(g) for g in range(N_SYMMETRIES)], dtype=np.int64)
"""int64 (8, 2, 2): MATRICES[g] maps a cell's centred coordinates to its image's."""
CELL_MAP = np.array([[gw.cell(*transform(g, *gw.coords(c))) for c in range(gw.N_CELLS)]
                     for g in range(N_SYMMETRIES)], dtype=np.int64)
"""int64 (8, 100): CELL_MAP[g, c] is the image of cell c under symmetry g."""
ROOM_MAP = np.array([[gw.ROOM_OF[CELL_MAP[g, gw.room_cells(r)[0]]] for r in range(4)] for g in range(N_SYMMETRIES)],
                    dtype=np.int64)
"""int64 (8, 4): ROOM_MAP[g, r] is the image of room r under symmetry g."""
MOVE_MAP = np.array([[gw.MOVES.index(tuple(int(v) for v in MATRICES[g] @ np.array(move))) for move in gw.MOVES]
                     for g in range(N_SYMMETRIES)], dtype=np.int64)
"""int64 (8, 4): MOVE_MAP[g, a] is the student move (up, down, left, right) that symmetry g maps move a to (a move
is a difference of centred coordinates, so the matrix maps it)."""
ACTION_MAP = np.array([[gw.STATIC_SOURCES.index((int(ROOM_MAP[g, a]), int(ROOM_MAP[g, b])))
                        for a, b in gw.STATIC_SOURCES] + [gw.DYNAMIC, gw.TARGET] for g in range(N_SYMMETRIES)],
                      dtype=np.int64)
"""int64 (8, 10): ACTION_MAP[g, a] is the task (CMDP action) that symmetry g maps task a to."""
INVERSE_ACTION_MAP = np.argsort(ACTION_MAP, axis=1)
"""int64 (8, 10): the inverse permutation of each row of ACTION_MAP."""
TASK_MAP = np.array([[gw.task_id(int(CELL_MAP[g, s]), int(CELL_MAP[g, t])) for s, t in gw.TASKS]
                     for g in range(N_SYMMETRIES)], dtype=np.int64)
"""int64 (8, 9900): TASK_MAP[g, i] is the id of the image of target task i under symmetry g."""
Q_PERMUTATION = np.array([np.argsort((CELL_MAP[g][:, None] * gw.N_MOVES + MOVE_MAP[g][None, :]).reshape(-1))
                          for g in range(N_SYMMETRIES)])
"""int64 (8, 400): a Q-table flattened cell-major, ``q``, seen in frame g is ``q[Q_PERMUTATION[g]]``: entry
(g(c), g(a)) of the result is entry (c, a) of ``q``."""
INVERSE = np.array([next(h for h in range(N_SYMMETRIES) if (CELL_MAP[h][CELL_MAP[g]] == np.arange(gw.N_CELLS)).all())
                    for g in range(N_SYMMETRIES)], dtype=np.int64)
"""int64 (8,): INVERSE[g] is the symmetry that undoes g."""


def map_cell(g: int, c: int) -> int:
    """Image of cell ``c`` under symmetry ``g``."""
    return int(CELL_MAP[g, c])


def map_room(g: int, room: int) -> int:
    """Image of a room (0 TL, 1 TR, 2 BL, 3 BR) under symmetry ``g``."""
    return int(ROOM_MAP[g, room])


def map_move(g: int, a: int) -> int:
    """Image of the student's move ``a`` (index into `gridworld.MOVES`) under symmetry ``g``."""
    return int(MOVE_MAP[g, a])


def map_action(g: int, action: int) -> int:
    """Image of a task a curriculum trains (a CMDP action, 0..9) under symmetry ``g``."""
    return int(ACTION_MAP[g, action])


def map_curriculum(g: int, actions: tuple[int, ...]) -> tuple[int, ...]:
    """Image of a curriculum (a sequence of CMDP actions) under symmetry ``g``."""
    return tuple(int(ACTION_MAP[g, a]) for a in actions)


def map_task(g: int, task: int) -> int:
    """Id of the image of target task ``task`` under symmetry ``g``."""
    return int(TASK_MAP[g, task])


def between(source: tuple[int, int], image: tuple[int, int]) -> list[int]:
    """The symmetries that take room pair ``source`` (start room, goal room) to room pair ``image``, ascending
    (two for diagonal pairs)."""
    return [g for g in range(N_SYMMETRIES) if (ROOM_MAP[g, source[0]], ROOM_MAP[g, source[1]]) == tuple(image)]
