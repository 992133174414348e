"""Curricula that are not learned: the natural (hand-designed) one and a uniformly random one. Both are
`curgen.cmdp.CurriculumPolicy`s, so they run through the same CMDP episode loop as every learned
teacher: same tasks, same paired student seeds."""

from __future__ import annotations

import numpy as np

from curgen.cmdp import DYNAMIC, N_ACTIONS, TARGET
from curgen.config import RunConfig
from curgen.seeding import curriculum_seed
from curgen.world import gridworld as gw


def natural_actions(task_id: int) -> list[int]:
    """The hand-designed curriculum the paper's sources were built for ("use the static sources to navigate
    to the goal room, and follow with the dynamic source task to complete the path"), then the target."""
    start, goal = (int(c) for c in gw.TASKS[task_id])
    rooms = gw.room_path(gw.room_of(start), gw.room_of(goal))
    hops = [gw.STATIC_SOURCES.index((a, b)) for a, b in zip(rooms, rooms[1:], strict=False)]
    return [*hops, DYNAMIC, TARGET]


class NaturalCurriculum:
    """Plays `natural_actions` of the episode's target; never explores, never learns."""

    epsilon = 0.0
    learning = False

    def __init__(self, label: str = "natural") -> None:
        self.label = label

    def act(self, obs, info, explore: bool = True) -> int:
        actions = natural_actions(info["target"])
        return actions[min(info["n_sources"], len(actions) - 1)]

    def observe(self, *transition) -> None:
        raise RuntimeError("the natural curriculum does not learn; the episode loop never calls observe")


class RandomCurriculum:
    """Uniformly random CMDP actions (under the CMDP's own source cap), from its own seeded generator."""

    epsilon = 1.0
    learning = False

    def __init__(self, seed: int, label: str = "random") -> None:
        self.rng = np.random.default_rng(seed)
        self.label = label

    def act(self, obs, info, explore: bool = True) -> int:
        return int(self.rng.integers(N_ACTIONS))

    def observe(self, *transition) -> None:
        raise RuntimeError("the random curriculum does not learn; the episode loop never calls observe")


def natural(config: RunConfig, planned_episodes: int, seed: int) -> NaturalCurriculum:
    """The hand-designed curriculum (`natural_actions`)."""
    return NaturalCurriculum()


def uniform(config: RunConfig, planned_episodes: int, seed: int) -> RandomCurriculum:
    """Uniformly random actions, seeded from the run seed."""
    return RandomCurriculum(curriculum_seed(seed))
