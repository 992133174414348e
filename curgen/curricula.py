"""Curriculum policies that are not learned, with the teacher's interface (`act`, `observe`, `epsilon`), so
they run through the same CMDP harness as the DQN teacher: same tasks, same paired student seeds."""

from __future__ import annotations

import numpy as np

from curgen import gridworld as gw
from curgen.cmdp import DYNAMIC, N_ACTIONS, TARGET


def room_path(start_room: int, goal_room: int) -> list[int]:
    """Rooms from start_room to goal_room along a shortest path of doors. Between diagonal rooms both paths
    are two doors long; the tie is broken horizontally first (TL -> TR -> BR, BR -> BL -> TL, ...)."""
    if start_room == goal_room:
        return [start_room]
    if frozenset((start_room, goal_room)) in gw.ADJACENT:
        return [start_room, goal_room]
    via = start_room ^ 1  # the room beside start_room in the same row (bit 0 of a room index is its column)
    return [start_room, via, goal_room]


def natural_actions(task_id: int) -> list[int]:
    """The hand-designed curriculum the paper's sources were built for ("use the static sources to navigate
    to the goal room, and follow with the dynamic source task to complete the path"), then the target."""
    start, goal = (int(c) for c in gw.TASKS[task_id])
    rooms = room_path(gw.room_of(start), gw.room_of(goal))
    hops = [gw.STATIC_SOURCES.index((a, b)) for a, b in zip(rooms, rooms[1:], strict=False)]
    return [*hops, DYNAMIC, TARGET]


class NaturalCurriculum:
    """Plays `natural_actions` of the episode's target; never explores, never learns."""

    epsilon = 0.0

    def act(self, obs, info, explore: bool = True) -> int:
        actions = natural_actions(info["target"])
        return actions[min(info["n_sources"], len(actions) - 1)]

    def observe(self, *args, **kwargs) -> None:
        return None


class RandomCurriculum:
    """Uniformly random CMDP actions (under the CMDP's own source cap), from its own seeded generator."""

    epsilon = 1.0

    def __init__(self, seed: int):
        self.rng = np.random.default_rng(seed)

    def act(self, obs, info, explore: bool = True) -> int:
        return int(self.rng.integers(N_ACTIONS))

    def observe(self, *args, **kwargs) -> None:
        return None
