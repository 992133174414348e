"""The map as a teacher handed it sees a target: which static sources are moves along a shortest room path from the
start's room to the goal's, and how far the target's cells lie from the doors of such a path. The factored teacher's
features and the representation study's ``map`` representation are built from these; a teacher reading them is
handed the map (`curgen.teachers`' protocol), and tests/test_protocol.py guards the world's facts they read.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from curgen.world import gridworld as gw
from curgen.world.gridworld import STATIC_SOURCES

DOOR_SCALE = 8.0
"""Largest Manhattan distance within a room: door distances are divided by it."""


@cache
def door_distances(task: int) -> tuple[float, float, float, float]:
    """(start to the door it leaves by, goal to the door it is entered by, goal to its room's nearer door, to its
    farther door), each / DOOR_SCALE: the doors of a shortest room path, the nearest of them where there are two
    (0 for a target within one room)."""
    start, goal = (int(c) for c in gw.TASKS[task])
    a, b = int(gw.ROOM_OF[start]), int(gw.ROOM_OF[goal])
    d = gw.ROOM_DISTANCE
    forward = [(r, o) for r, o in STATIC_SOURCES if d[a, r] + 1 + d[o, b] == d[a, b]]
    leave = min((gw.manhattan(start, gw.door_cell(o, a)) for r, o in forward if r == a), default=0)
    enter = min((gw.manhattan(goal, gw.door_cell(r, b)) for r, o in forward if o == b), default=0)
    doors = sorted(gw.manhattan(goal, gw.door_cell(r, b)) for r, o in STATIC_SOURCES if o == b)
    return leave / DOOR_SCALE, enter / DOOR_SCALE, doors[0] / DOOR_SCALE, doors[-1] / DOOR_SCALE


def moves(start_room: int, goal_room: int) -> tuple[np.ndarray, np.ndarray, list[tuple[int, ...]]]:
    """For a target from ``start_room`` to ``goal_room``: which static sources are a move along a shortest room path
    (bool (8,)), which are such a move backwards (bool (8,)), and each shortest path as the static sources of its
    moves in order (one path of one move for adjacent rooms, two of two for diagonal ones, none within a room)."""
    d = gw.ROOM_DISTANCE
    forward = np.array([d[start_room, r] + 1 + d[o, goal_room] == d[start_room, goal_room] for r, o in STATIC_SOURCES])
    backward = np.array([d[start_room, o] + 1 + d[r, goal_room] == d[start_room, goal_room] for r, o in STATIC_SOURCES])
    paths: list[tuple[int, ...]] = [()]
    for _ in range(d[start_room, goal_room]):
        paths = [p + (s,) for p in paths for s in np.flatnonzero(forward)
                 if STATIC_SOURCES[s][0] == (STATIC_SOURCES[p[-1]][1] if p else start_room)]
    return forward, backward, [p for p in paths if p]
