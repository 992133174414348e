"""The four-room gridworld of the paper's section 4 as arrays: layout, target tasks, source tasks, splits.

Coordinates are (x, y) with x the column (0..9, left to right) and y the row (0..9, top to bottom); a cell's
index is ``y * 10 + x``. The rooms are the 5x5 quadrants: 0 top-left (TL), 1 top-right (TR), 2 bottom-left
(BL), 3 bottom-right (BR). Walls are thin: a wall lies between two cells, so all 100 cells are positions.
Each pair of adjacent rooms shares one door, in the middle of their shared edge (cell offset 2 of 0..4).

A task, whatever its kind, is the same five arrays (`Task`), which is all the student's kernel sees.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import numpy as np

from curgen.checks import check_int

SIZE = 10
ROOM = 5
N_CELLS = SIZE * SIZE
N_MOVES = 4
"""The student's moves (its actions; the CMDP's actions are tasks, `curgen.cmdp.N_ACTIONS`)."""
MOVE_NAMES = ("up", "down", "left", "right")
# (dx, dy) of each action; y grows downwards.
MOVES = ((0, -1), (0, 1), (-1, 0), (1, 0))
ROOM_NAMES = ("TL", "TR", "BL", "BR")
RELATIONS = ("same", "adjacent", "diagonal")
"""Room relations of a task, in order of the doors between its rooms (0, 1, 2): the cases of Eq. 2's delta."""
DELTA = (0, 5, 10)
"""Slack of Eq. 2 in steps for each relation (paper: 0 same, 5 adjacent, 10 diagonal)."""
DOOR_OFFSET = 2

# Each door as (room a, room b, cell in a, cell in b): a horizontal neighbour pair for rooms side by side,
# a vertical one for rooms one above the other.
DOORS: tuple[tuple[int, int, tuple[int, int], tuple[int, int]], ...] = (
    (0, 1, (ROOM - 1, DOOR_OFFSET), (ROOM, DOOR_OFFSET)),
    (2, 3, (ROOM - 1, ROOM + DOOR_OFFSET), (ROOM, ROOM + DOOR_OFFSET)),
    (0, 2, (DOOR_OFFSET, ROOM - 1), (DOOR_OFFSET, ROOM)),
    (1, 3, (ROOM + DOOR_OFFSET, ROOM - 1), (ROOM + DOOR_OFFSET, ROOM)),
)
ADJACENT = frozenset(frozenset((a, b)) for a, b, _, _ in DOORS)

# The eight static sources, one per (room, adjacent room), in a fixed order that is also the order of the
# teacher's first eight actions.
STATIC_SOURCES: tuple[tuple[int, int], ...] = tuple(
    (room, other) for room in range(4) for other in range(4) if frozenset((room, other)) in ADJACENT
)


def cell(x: int, y: int) -> int:
    """Index of the cell at column x, row y."""
    _check_coord(x, y)
    return y * SIZE + x


def cell_index(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """`cell` of arrays of columns and rows, unchecked: int64 like x."""
    return np.asarray(y) * SIZE + np.asarray(x)


def coords(c: int) -> tuple[int, int]:
    """(x, y) of cell index c."""
    _check_cell(c)
    return c % SIZE, c // SIZE


def room_of(c: int) -> int:
    """Room (0 TL, 1 TR, 2 BL, 3 BR) that cell c lies in."""
    x, y = coords(c)
    return 2 * (y >= ROOM) + (x >= ROOM)


def room_cells(room: int) -> np.ndarray:
    """The 25 cells of a room, ascending, int64 (25,)."""
    return np.flatnonzero(ROOM_OF == room)


def manhattan(a: int, b: int) -> int:
    """||a - b||_1 between two cells, in steps."""
    (ax, ay), (bx, by) = coords(a), coords(b)
    return abs(ax - bx) + abs(ay - by)


def room_distance(a: int, b: int) -> int:
    """Doors between rooms a and b along a shortest path: 0 same, 1 adjacent, 2 diagonal (the rooms form a
    ring of four, so no pair is farther than two doors)."""
    if a == b:
        return 0
    return 1 if frozenset((a, b)) in ADJACENT else 2


ROOM_DISTANCE = np.array([[room_distance(a, b) for b in range(4)] for a in range(4)])
"""`room_distance` of every (room a, room b), int64 (4, 4): an index into RELATIONS, for lookups over arrays of
tasks."""


def room_path(start_room: int, goal_room: int) -> list[int]:
    """Rooms from start_room to goal_room along a shortest path of doors. Between diagonal rooms both paths
    are two doors long; the tie is broken horizontally first (TL -> TR -> BR, BR -> BL -> TL, ...)."""
    doors = room_distance(start_room, goal_room)
    if doors < 2:
        return [start_room] if doors == 0 else [start_room, goal_room]
    via = start_room ^ 1  # the room beside start_room in the same row (bit 0 of a room index is its column)
    return [start_room, via, goal_room]


def relation(start: int, goal: int) -> str:
    """Room relation of a task between cells start and goal: one of RELATIONS."""
    return RELATIONS[room_distance(room_of(start), room_of(goal))]


def _check_coord(x: int, y: int) -> None:
    if not (0 <= x < SIZE and 0 <= y < SIZE):
        raise ValueError(f"cell ({x}, {y}) is out of range: x and y must lie in 0..{SIZE - 1}")


def _check_cell(c: int) -> None:
    if not (isinstance(c, int | np.integer) and 0 <= c < N_CELLS):
        raise ValueError(f"cell {c!r} is out of range: a cell index must lie in 0..{N_CELLS - 1}")


def _successors(open_doors: frozenset[frozenset[int]]) -> np.ndarray:
    """Next cell of every (cell, action), int64 (100, 4). A move across the border, across a wall, or through
    a door not in ``open_doors`` leaves the agent where it is."""
    succ = np.empty((N_CELLS, N_MOVES), dtype=np.int64)
    for c in range(N_CELLS):
        x, y = c % SIZE, c // SIZE
        for a, (dx, dy) in enumerate(MOVES):
            nx, ny = x + dx, y + dy
            succ[c, a] = c
            if not (0 <= nx < SIZE and 0 <= ny < SIZE):
                continue
            n = ny * SIZE + nx
            ra, rb = ROOM_OF[c], ROOM_OF[n]
            if ra != rb and not _is_open_door(c, n, open_doors):
                continue
            succ[c, a] = n
    return succ


def _is_open_door(a: int, b: int, open_doors: frozenset[frozenset[int]]) -> bool:
    for ra, rb, ca, cb in DOORS:
        door = {ca[1] * SIZE + ca[0], cb[1] * SIZE + cb[0]}
        if {a, b} == door:
            return frozenset((ra, rb)) in open_doors
    return False


DYNAMIC = len(STATIC_SOURCES)
"""Index of the dynamic source among the tasks a curriculum trains (the CMDP's action 8)."""
TARGET = DYNAMIC + 1
"""Index of the target task among them (the CMDP's action 9): training it ends a curriculum."""
N_SOURCES = DYNAMIC + 1
"""Source tasks a curriculum draws from: the 8 static sources and the dynamic source (indices 0..8)."""
N_TASK_KINDS = TARGET + 1
"""Every task a curriculum can train: the sources and the target (the CMDP's 10 actions)."""
SOURCE_NAMES: tuple[str, ...] = tuple(f"S({ROOM_NAMES[a]}>{ROOM_NAMES[b]})" for a, b in STATIC_SOURCES)
"""Name of each static source, in STATIC_SOURCES order, e.g. 'S(TL>TR)'."""
TASK_NAMES: tuple[str, ...] = (*SOURCE_NAMES, "D", "T")
"""Names of the tasks a curriculum is made of, in the order of the CMDP's actions: the static sources, the
dynamic source 'D', the target 'T'. The results' ``curriculum`` column spells curricula in them."""

ROOM_OF = np.array([2 * ((c // SIZE) >= ROOM) + ((c % SIZE) >= ROOM) for c in range(N_CELLS)], dtype=np.int64)
SUCCESSORS = _successors(ADJACENT)
"""Dynamics of every target task: all four doors open, int64 (100, 4)."""


def door_cell(room: int, other: int) -> int:
    """The cell on ``other``'s side of the door between two adjacent rooms."""
    for ra, rb, ca, cb in DOORS:
        if (ra, rb) == (room, other):
            return cell(*cb)
        if (rb, ra) == (room, other):
            return cell(*ca)
    raise ValueError(f"rooms {room} and {other} are not adjacent: adjacent pairs are {sorted(map(sorted, ADJACENT))}")


@dataclass(frozen=True, eq=False)
class Task:
    """One task as the student's kernel sees it.

    successors: int64 (100, 4), next cell of each (cell, action) under this task's open doors.
    terminal: bool (100,), cells that end an episode on entry (the goal; for a static source, the adjacent room).
    starts: int64 (n,), cells an episode starts on, drawn uniformly.
    reference: int64 (100,), reference length of Eq. 2 for an episode that starts on each cell, in steps.
    delta: the slack of Eq. 2, in steps.
    name: readable label, e.g. 'T', 'D', 'S(TL>TR)'.
    """

    successors: np.ndarray
    terminal: np.ndarray
    starts: np.ndarray
    reference: np.ndarray
    delta: int
    name: str

    def __post_init__(self) -> None:
        # Tasks are cached and shared; read-only arrays also give the kernel a single specialisation.
        for array in (self.successors, self.terminal, self.starts, self.reference):
            array.flags.writeable = False


def delta_of(rel: str, deltas: tuple[int, int, int] = DELTA) -> int:
    """Slack of Eq. 2 for a room relation (paper: 0 same, 5 adjacent, 10 diagonal)."""
    return deltas[RELATIONS.index(rel)]


def target_task(start: int, goal: int, deltas: tuple[int, int, int] = DELTA) -> Task:
    """The navigation task from ``start`` to ``goal`` with every door open; reference ||start - goal||_1."""
    _check_cell(start)
    _check_cell(goal)
    if start == goal:
        raise ValueError(f"start == goal == {start}: a target task must start and end on different cells")
    return Task(SUCCESSORS, _goal_mask(goal), np.array([start], dtype=np.int64), _distances_to(goal),
                delta_of(relation(start, goal), deltas), "T")


@cache
def _goal_mask(goal: int) -> np.ndarray:
    terminal = np.zeros(N_CELLS, dtype=np.bool_)
    terminal[goal] = True
    terminal.flags.writeable = False
    return terminal


@cache
def _distances_to(goal: int) -> np.ndarray:
    distances = np.array([manhattan(c, goal) for c in range(N_CELLS)], dtype=np.int64)
    distances.flags.writeable = False
    return distances


@cache
def static_source(index: int, deltas: tuple[int, int, int] = DELTA) -> Task:
    """Static source ``index`` (0..7, see STATIC_SOURCES): start anywhere in a room, end on entering one
    adjacent room; every other corridor blocked. Reference: distance to the door cell on the far side."""
    check_int("static source", index, 0, len(STATIC_SOURCES) - 1)
    room, other = STATIC_SOURCES[index]
    far = door_cell(room, other)
    return Task(_successors(frozenset({frozenset((room, other))})), ROOM_OF == other, room_cells(room),
                _distances_to(far), delta_of("adjacent", deltas), SOURCE_NAMES[index])


@cache
def dynamic_source(goal: int, deltas: tuple[int, int, int] = DELTA) -> Task:
    """The dynamic source of a target whose goal is ``goal``: start anywhere in the goal's room but the goal,
    end on the goal, every corridor out of the room blocked; delta of the same room."""
    _check_cell(goal)
    starts = room_cells(ROOM_OF[goal])
    return Task(_successors(frozenset()), _goal_mask(goal), starts[starts != goal], _distances_to(goal),
                delta_of("same", deltas), "D")


def all_tasks() -> np.ndarray:
    """Every target task as (start, goal) cells, start-major, start != goal: int64 (9900, 2). A task's id is
    its row."""
    pairs = [(s, g) for s in range(N_CELLS) for g in range(N_CELLS) if s != g]
    return np.array(pairs, dtype=np.int64)


TASKS = all_tasks()


def task_id(start: int, goal: int) -> int:
    """Row of (start, goal) in all_tasks()."""
    _check_cell(start)
    _check_cell(goal)
    if start == goal:
        raise ValueError(f"start == goal == {start}: a target task must start and end on different cells")
    return start * (N_CELLS - 1) + (goal if goal < start else goal - 1)


ROOM_PAIRS: tuple[tuple[int, int], ...] = tuple((a, b) for a in range(4) for b in range(4))
"""Every (start room, goal room) of a target task, start-major: 4 same-room, 8 adjacent and 4 diagonal pairs."""
TEST_PAIR = (0, 3)
"""The rooms of the extrapolation test set: start in the top-left room, goal in the bottom-right room (paper)."""


def pair_name(pair: tuple[int, int]) -> str:
    """A room pair as the results write it: 'TL>BR' for (0, 3)."""
    return f"{ROOM_NAMES[pair[0]]}>{ROOM_NAMES[pair[1]]}"


def pair_relation(pair: tuple[int, int]) -> str:
    """Room relation of a (start room, goal room) pair: one of RELATIONS."""
    return RELATIONS[room_distance(*pair)]


@cache
def pair_tasks(pair: tuple[int, int]) -> np.ndarray:
    """Ids of every target task from room pair[0] to room pair[1], ascending, read-only int64: (600,) within one
    room (a start never equals its goal), (625,) between two."""
    rooms = ROOM_OF[TASKS]
    ids = np.flatnonzero((rooms[:, 0] == pair[0]) & (rooms[:, 1] == pair[1]))
    ids.flags.writeable = False
    return ids


def pair_population(pair: tuple[int, int]) -> int:
    """Target tasks of a room pair (start room, goal room): 600 within one room, 625 between two."""
    return len(pair_tasks(tuple(pair)))


def resolve_task(task) -> int:
    """A target task id from an id or a (start, goal) pair of cells."""
    if isinstance(task, int | np.integer) and not isinstance(task, bool):
        if not 0 <= task < len(TASKS):
            raise ValueError(f"task {task!r} is out of range: a task id must lie in 0..{len(TASKS) - 1}")
        return int(task)
    if isinstance(task, Sequence | np.ndarray) and len(task) == 2:
        return task_id(int(task[0]), int(task[1]))
    raise ValueError(f"task {task!r} is not allowed: give a task id or a (start, goal) pair of cells")


def split() -> tuple[np.ndarray, np.ndarray]:
    """Task ids of the extrapolation split: (train (9275,), test (625,)), each ascending int64. The test set
    is every task of TEST_PAIR: it starts in the top-left room and ends in the bottom-right room (paper)."""
    test = (ROOM_OF[TASKS[:, 0]] == TEST_PAIR[0]) & (ROOM_OF[TASKS[:, 1]] == TEST_PAIR[1])
    return np.flatnonzero(~test), np.flatnonzero(test)
