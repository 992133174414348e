"""The curriculum-policy interface: what every teacher, learned or fixed, offers the CMDP's episode loop
(`curgen.cmdp.run_episode`).

A curriculum policy maps the CMDP state (the student's Q-table and the target task, see `curgen.cmdp`) to the
next task. The loop calls, per CMDP step: ``act(obs, info, explore)``; the environment trains the student on
the chosen task; then, only while ``learning`` is true, ``observe(obs, info, action, reward, next_obs,
next_info, done)`` with the action the environment *executed* (the target, when the source cap forced it).

What the policy may read: ``obs`` float32 (404,), the student's Q-table scaled by ``CMDPConfig.q_scale`` then
the target's four coordinates scaled by ``coord_scale``; ``info`` holds ``"target"`` (task id),
``"n_sources"`` (sources trained so far this episode, 0..max_sources), ``"action_mask"`` (bool (10,), the
actions the environment will execute as asked) and ``"cmdp_episode"`` (episode index); after a step also
``"executed"``, ``"steps"`` (student steps of that task: the cost), ``"task"`` (its name) and ``"forced"``.
The reward is minus the step's student steps divided by ``CMDPConfig.reward_scale``.

Rules a policy keeps: every random draw comes from generators it seeded from the seed its factory was given;
nothing it uses may come from outside its own run (another seed's run, the search study's table, the natural
curriculum's results).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from curgen.checks import check_int


@runtime_checkable
class CurriculumPolicy(Protocol):
    """A teacher: chooses the next CMDP action and, if it learns, learns from the transitions it caused."""

    label: str
    """Its name in the results' ``teacher`` column, e.g. 'paper', 'natural'."""

    learning: bool
    """Whether the episode loop passes it transitions (`observe`). A learned policy starts True; setting it
    False freezes it (the zero-shot test does so after the train phase). A fixed curriculum is always False."""

    @property
    def epsilon(self) -> float:
        """Exploration rate of its next exploring `act`, recorded per episode in the results (0.0 for a policy
        that never acts at random, 1.0 for a uniformly random one)."""
        ...

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        """The next CMDP action in 0..9 for observation ``obs`` float32 (404,) and its ``info``. ``explore``
        False asks for its best guess: no exploration draws (greedy, posterior mean, ...)."""
        ...

    def observe(self, obs: np.ndarray, info: dict, action: int, reward: float, next_obs: np.ndarray,
                next_info: dict, done: bool) -> object:
        """Learn from one transition: ``action`` is the executed action, ``done`` the CMDP's ``terminated``.
        The return value is ignored by the loop (the DQN returns its minibatch loss, for tests)."""
        ...


def check_planned(planned_episodes: int) -> None:
    """The check every teacher factory makes of the episodes its run plans: a positive integer."""
    check_int("planned_episodes", planned_episodes, 1)


def check_max_length(max_length: int, max_sources: int) -> None:
    """A teacher's longest curriculum must fit the CMDP's source cap (`CMDPConfig.max_sources`)."""
    check_int("max_length", max_length, 0, max_sources, f" (the CMDP caps curricula at {max_sources} sources)")
