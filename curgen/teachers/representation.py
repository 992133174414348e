"""How a teacher sees its target: five representations of a target task, each a fixed-width float vector, so that
one learner can be run on each and the learner told apart from what it is shown.

The paper feeds its DQN's task stream the target's four coordinates and says that this lets the teacher "zero-shot
produce curricula for novel unseen tasks" (section 4). Whether a curriculum carries to an unseen room pair depends
on the learner and on the representation at once; the representation study crosses the two. The representations,
by name (``REPRESENTATIONS``), and what each is handed beyond the information protocol (`curgen.teachers`):

- ``coordinates``: (start x, start y, goal x, goal y) / 9, the paper's task features. Blind.
- ``rooms``: which room start and goal lie in, one-hot (4 + 4). Blind: the room of each cell is the protocol's.
- ``geometry``: the target's displacement and distances from its coordinates alone, and how far its cells lie from
  each source's rooms, no walls: (goal - start) / 9 (2), |goal - start| / 9 per axis (2), the Manhattan distance /
  18; for each static source S(a>b), the Manhattan distance from the start to the nearest cell of room a and from
  the goal to the nearest cell of room b, / 9 (16); the start's distance to the goal's room, / 9 (the dynamic
  source's cells). Blind: rooms, the sources' rooms and distances between coordinates are the protocol's.
- ``map``: the target as the map sees it: for each static source, whether it is a move along a shortest room path
  from the start's room to the goal's, and whether it is such a move backwards (8 + 8); the start's distance to
  the door it leaves by, the goal's to the door it is entered by, the goal's to its room's nearer and farther door,
  / 8 (4, `curgen.teachers.roompaths.door_distances`); the room distance, one-hot (3). Handed the map (door cells,
  room paths); a static source is named in the world's frame, so it is not invariant under the symmetries.
- ``frame``: the coordinates in the target's canonical frame of the square's symmetries (`curgen.teachers.frame`),
  / 9 (4). Handed the symmetries. A learner shown it works in that frame (``in_frame``): the student's Q-table is
  permuted into it and the learner's actions are canonical, mapped back to the world's for the target, for
  otherwise the same features would ask for different world sources on a target and on its images.

Every vector is built on first use (`vectors`), so a blind representation never reads the map or the symmetries,
as tests/test_protocol.py checks of every blind teacher. `pair_coverage` says, for each representation, how far the
extrapolation test pair's targets lie inside the train pairs' (`in_distribution`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from curgen.catalog import REPRESENTED
from curgen.world import gridworld as gw
from curgen.world.gridworld import STATIC_SOURCES

SCALE = float(gw.SIZE - 1)
"""Coordinates and Manhattan distances per axis are divided by the largest coordinate, 9 (the CMDP's coord_scale)."""


@dataclass(frozen=True)
class Representation:
    """One representation of a target task."""

    name: str
    dim: int
    """Width of its vectors."""
    in_frame: bool = False
    """Whether a learner shown it works in the target's canonical frame (Q-table and actions)."""

    @property
    def handed(self) -> tuple[str, ...]:
        """What it encodes beyond the information protocol, in the words and order of `curgen.catalog.PRIORS`
        (`curgen.catalog.REPRESENTED`, which the catalog's teachers are labelled by)."""
        return REPRESENTED[self.name]


REPRESENTATIONS: dict[str, Representation] = {r.name: r for r in (
    Representation("coordinates", 4),
    Representation("rooms", 8),
    Representation("geometry", 5 + 2 * len(STATIC_SOURCES) + 1),
    Representation("map", 2 * len(STATIC_SOURCES) + 4 + 3),
    Representation("frame", 4, in_frame=True),
)}
"""Representation name -> its definition, in the order the study and the report list them (that of
`curgen.catalog.REPRESENTED`)."""


def _coordinates(start: int, goal: int) -> np.ndarray:
    (sx, sy), (gx, gy) = gw.coords(start), gw.coords(goal)
    return np.array([sx, sy, gx, gy], dtype=np.float64) / SCALE


def _rooms(start: int, goal: int) -> np.ndarray:
    return np.concatenate([np.eye(4)[gw.ROOM_OF[start]], np.eye(4)[gw.ROOM_OF[goal]]])


@cache
def _room_distances() -> np.ndarray:
    """float64 (100, 4): the Manhattan distance from each cell to the nearest cell of each room, from coordinates
    alone (no walls)."""
    xy = np.array([gw.coords(c) for c in range(gw.N_CELLS)])
    return np.array([[np.abs(xy[gw.room_cells(room)] - xy[c]).sum(axis=1).min() for room in range(4)]
                     for c in range(gw.N_CELLS)], dtype=np.float64)


def _to_room(cell: int, room: int) -> float:
    return float(_room_distances()[cell, room])


def _geometry(start: int, goal: int) -> np.ndarray:
    (sx, sy), (gx, gy) = gw.coords(start), gw.coords(goal)
    dx, dy = gx - sx, gy - sy
    own = [dx / SCALE, dy / SCALE, abs(dx) / SCALE, abs(dy) / SCALE, gw.manhattan(start, goal) / (2 * SCALE)]
    sources = [d / SCALE for a, b in STATIC_SOURCES for d in (_to_room(start, a), _to_room(goal, b))]
    return np.array([*own, *sources, _to_room(start, int(gw.ROOM_OF[goal])) / SCALE])


def _map(start: int, goal: int) -> np.ndarray:
    from curgen.teachers.roompaths import door_distances, moves  # the map's features, read only when shown it

    a, b = int(gw.ROOM_OF[start]), int(gw.ROOM_OF[goal])
    forward, backward, _ = moves(a, b)
    doors = door_distances(gw.task_id(start, goal))
    return np.concatenate([forward, backward, doors, np.eye(3)[gw.ROOM_DISTANCE[a, b]]]).astype(np.float64)


def _frame(start: int, goal: int) -> np.ndarray:
    from curgen.teachers import frame  # the symmetries, read only when shown them

    return _coordinates(*frame.canonical_cells(gw.task_id(start, goal)))


_BUILD = {"coordinates": _coordinates, "rooms": _rooms, "geometry": _geometry, "map": _map, "frame": _frame}


def check_name(name: str) -> None:
    if name not in REPRESENTATIONS:
        raise ValueError(f"representation {name!r} is not allowed: it must be one of {list(REPRESENTATIONS)}")


@cache
def vectors(name: str) -> np.ndarray:
    """Every target task's vector under representation ``name``: float32 (9900, dim), row = task id, read-only."""
    check_name(name)
    table = np.array([_BUILD[name](int(s), int(g)) for s, g in gw.TASKS], dtype=np.float32)
    table.flags.writeable = False
    return table


def vector(name: str, task: int) -> np.ndarray:
    """Target ``task``'s vector under representation ``name``: float32 (dim,), read-only."""
    return vectors(name)[task]


@dataclass(frozen=True)
class Coverage:
    """How far one set of targets (the test pair's) lies inside another's (the train pairs') under a
    representation."""

    equal: float
    """Share of the test targets whose vector equals some train target's."""
    near: float
    """Share of the test targets whose nearest train vector lies within the train vectors' typical
    nearest-neighbour distance (``typical``)."""
    typical: float
    """Median, over the distinct train vectors, of the Euclidean distance to the nearest other distinct one."""


TOLERANCE = 1e-6
"""Distances within it count as equal: the vectors are float32, their features multiples of 1/9, 1/8 or 1/18."""


def _nearest(points: np.ndarray, against: np.ndarray, exclude_self: bool = False) -> np.ndarray:
    """Euclidean distance from each row of ``points`` to the nearest row of ``against``, float64 (n,); with
    ``exclude_self`` (``points`` is ``against``) to the nearest other row.

    The candidates come from the expanded square |p|^2 + |a|^2 - 2 p.a, one matrix product per block of rows; the
    distance is then the smallest of the candidates' squared differences, summed as differences, so that equal
    distances come out equal (the expanded square's rounding would tell them apart)."""
    out = np.empty(len(points))
    norms = (against * against).sum(axis=1)
    for lo in range(0, len(points), 256):
        block = points[lo:lo + 256]
        rough = (block * block).sum(axis=1)[:, None] + norms[None, :] - 2.0 * block @ against.T
        if exclude_self:
            rough[np.arange(len(block)), np.arange(lo, lo + len(block))] = np.inf
        for i, row in enumerate(rough):
            near = np.flatnonzero(row <= row.min() + 1e-9)
            out[lo + i] = np.sqrt((((block[i] - against[near]) ** 2).sum(axis=1)).min())
    return out


def in_distribution(name: str, train: np.ndarray, test: np.ndarray) -> Coverage:
    """`Coverage` of the target ids ``test`` by the target ids ``train`` under representation ``name``: exact
    matches, and nearness measured against the train vectors' own spacing."""
    table = vectors(name).astype(np.float64)
    train_vectors = np.unique(table[train], axis=0)
    typical = float(np.median(_nearest(train_vectors, train_vectors, exclude_self=True))) \
        if len(train_vectors) > 1 else 0.0
    nearest = _nearest(table[test], train_vectors)
    return Coverage(equal=float(np.mean(nearest <= TOLERANCE)),
                    near=float(np.mean(nearest <= typical + TOLERANCE)), typical=typical)


def pair_coverage(name: str) -> Coverage:
    """`in_distribution` of the extrapolation test pair (TL -> BR, 625 targets) by its train pairs (9275)."""
    train, test = gw.split()
    return in_distribution(name, train, test)
