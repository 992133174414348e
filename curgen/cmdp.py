"""The curriculum MDP (paper, section 2.2 and section 4) as a Gymnasium environment.

A CMDP state is the student's knowledge, its Q-table, together with the target task it must finally solve
(the universal value function's goal). An action is a task to train the student on next, until convergence;
the cost is the student steps that took.

Observation: float32 (404,): the Q-table (100 cells x 4 actions, cell-major) divided by ``q_scale``, then the
target's (start x, start y, goal x, goal y) divided by ``coord_scale``.
Actions, Discrete(10): 0..7 the static sources (`gridworld.STATIC_SOURCES`), 8 the dynamic source of the
current target, 9 the target. Training the target ends the episode. After ``max_sources`` source actions the
next step trains the target whatever the action (the step is marked ``forced`` in info).

info carries the episode index under ``"cmdp_episode"``: ``"episode"`` is the key Gymnasium's
RecordEpisodeStatistics and Stable-Baselines3's Monitor reserve for their episode-statistics dict. The allowed
actions are both ``info["action_mask"]`` and the method ``action_masks()``, the convention of sb3-contrib's
MaskablePPO.

Bounds of the observation space. The task features are exact: coordinates are 0..9, so with the default
``coord_scale`` = 9 they lie in [0, 1] (in [0, 9 / coord_scale] in general). The Q-table features keep
(-inf, inf), because no finite bound follows from the student's update rule. One-step Sarsa (lam = 0) would
give one: Q(s, a) <- (1 - alpha) Q(s, a) + alpha (r + Q(s', a')) is a convex combination plus alpha r, so
each step widens the range of the table by at most alpha |r|, and a CMDP episode takes at most
(max_sources + 1) x max_steps student steps. With traces (lam = 0.7) a step moves every entry x still in the
trace by alpha lam**age(x) (r + Q(s', a') - Q(s, a)), an error measured on the current pair, not on x: with
Q(s, a) at the table's maximum and Q(s', a') at its minimum, x at the minimum moves below it by alpha lam
times the whole range, so the range can grow by a factor (1 + 2 alpha lam) per step, and over 1.2 million
steps that bound is not finite even in float64. (Sequences that repeat one loop of the grid contract, and in
practice the table stays near minus the steps to go, but neither is a proof.)

`run_episode` is the episode loop every curriculum policy (`CurriculumPolicy`, the interface every teacher
implements) runs in.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import gymnasium as gym
import numpy as np

from curgen.config import READINGS, CMDPConfig, StudentConfig
from curgen.seeding import student_seed, task_rng
from curgen.world import gridworld as gw
from curgen.world.gridworld import resolve_task
from curgen.world.student import Student


@runtime_checkable
class CurriculumPolicy(Protocol):
    """A teacher: chooses the next CMDP action and, if it learns, learns from the transitions it caused. The
    interface every teacher, learned or fixed, offers the episode loop (`run_episode`); it lives here, with the
    loop, so that the CMDP depends on no layer above it.

    A curriculum policy maps the CMDP state (the student's Q-table and the target task) to the next task. The
    loop calls, per CMDP step: ``act(obs, info, explore)``; the environment trains the student on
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


N_STATIC = len(gw.STATIC_SOURCES)
DYNAMIC = gw.DYNAMIC
TARGET = gw.TARGET
N_ACTIONS = gw.N_TASK_KINDS
"""CMDP actions: the static sources, the dynamic source, the target (the world's tasks, in its order)."""
Q_DIM = gw.N_CELLS * gw.N_MOVES
"""Q-table features of an observation: 100 cells x 4 student moves."""
TASK_DIM = 4
"""Target-task features of an observation: start (x, y) and goal (x, y)."""
OBS_DIM = Q_DIM + TASK_DIM
ACTION_NAMES = gw.TASK_NAMES
"""Readable label of each CMDP action, e.g. 'S(TL>TR)', 'D', 'T'."""


class CurriculumEnv(gym.Env):
    """The CMDP over one student per episode.

    Keyword arguments: ``reading`` (a key of READINGS) or an explicit ``student`` config; ``tasks``, the
    sequence of target task ids that episodes without ``options={"task": ...}`` take in turn (cycled; default:
    a shuffle of all 9900 derived from ``seed``); ``seed``, the run seed that every student seed derives from.

    Each episode starts a fresh student (Q = 0). The student's training at step k of episode e is seeded with
    ``student_seed(seed, e, k)``; the target-only baseline of episode e uses step 0's seed, so a curriculum
    that trains the target first costs exactly that baseline.
    """

    metadata = {"render_modes": []}

    def __init__(self, reading: str = "literal", tasks: Sequence[int] | None = None, seed: int = 0,
                 student: StudentConfig | None = None, cmdp: CMDPConfig | None = None):
        if reading not in READINGS:
            raise ValueError(f"reading {reading!r} is unknown: choose from {list(READINGS)}")
        self.student_config = student if student is not None else StudentConfig(goal_reward=READINGS[reading])
        self.config = cmdp if cmdp is not None else CMDPConfig()
        self._explicit_tasks = None if tasks is None else np.array([resolve_task(t) for t in tasks], dtype=np.int64)
        if self._explicit_tasks is not None and len(self._explicit_tasks) == 0:
            raise ValueError("tasks is empty: give at least one target task")
        # Q-table features unbounded, task features in [0, 9 / coord_scale]: see the module docstring.
        low = np.concatenate([np.full(Q_DIM, -np.inf), np.zeros(TASK_DIM)]).astype(np.float32)
        high = np.concatenate([np.full(Q_DIM, np.inf), np.full(TASK_DIM, (gw.SIZE - 1) / self.config.coord_scale)])
        self.observation_space = gym.spaces.Box(low, high.astype(np.float32), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(N_ACTIONS)
        self._set_run_seed(seed)
        self.student: Student | None = None
        self.target: int | None = None

    def _set_run_seed(self, seed: int) -> None:
        self.run_seed = int(seed)
        self.tasks = (self._explicit_tasks if self._explicit_tasks is not None
                      else task_rng(self.run_seed).permutation(len(gw.TASKS)))
        self.episode = -1  # index of the current episode; reset() advances it
        self._next_in_sequence = 0

    # --- Gymnasium API ---

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._set_run_seed(seed)
        options = options or {}
        unknown = set(options) - {"task"}
        if unknown:
            raise ValueError(f"reset options {sorted(unknown)} are unknown: the only option is 'task'")
        if "task" in options:
            self.target = resolve_task(options["task"])
        else:
            self.target = int(self.tasks[self._next_in_sequence % len(self.tasks)])
            self._next_in_sequence += 1
        self.episode += 1
        self.step_index = 0
        self.n_sources = 0
        self.student = Student(self.student_config)
        start, goal = (int(c) for c in gw.TASKS[self.target])
        self._target_task = gw.target_task(start, goal, self.student_config.delta)
        self._dynamic_task = gw.dynamic_source(goal, self.student_config.delta)
        (sx, sy), (gx, gy) = gw.coords(start), gw.coords(goal)
        self._target_features = np.array([sx, sy, gx, gy], dtype=np.float32) / np.float32(self.config.coord_scale)
        return self._observation(), {"action_mask": self.action_mask(), "n_sources": 0, "target": self.target,
                                     "cmdp_episode": self.episode}

    def step(self, action):
        if self.student is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not allowed: it must be an integer in 0..{N_ACTIONS - 1}")
        forced = self.n_sources >= self.config.max_sources and int(action) != TARGET
        executed = TARGET if forced else int(action)
        task = self._task(executed)
        result = self.student.train(task, student_seed(self.run_seed, self.episode, self.step_index))
        self.step_index += 1
        terminated = executed == TARGET
        if not terminated:
            self.n_sources += 1
        info = {"action": int(action), "executed": executed, "task": task.name, "forced": forced,
                "steps": result.steps, "episodes": result.episodes, "capped": result.capped,
                "n_sources": self.n_sources, "action_mask": self.action_mask(), "target": self.target,
                "cmdp_episode": self.episode}
        return self._observation(), -result.steps / self.config.reward_scale, terminated, False, info

    # --- helpers ---

    def action_mask(self) -> np.ndarray:
        """Actions allowed in the current state, bool (10,): only the target once the sources are used up."""
        mask = np.ones(N_ACTIONS, dtype=np.bool_)
        if self.n_sources >= self.config.max_sources:
            mask[:TARGET] = False
        return mask

    def action_masks(self) -> np.ndarray:
        """`action_mask` under the name sb3-contrib's MaskablePPO calls (through ``get_wrapper_attr``)."""
        return self.action_mask()

    def _task(self, action: int) -> gw.Task:
        if action == TARGET:
            return self._target_task
        if action == DYNAMIC:
            return self._dynamic_task
        return gw.static_source(action, self.student_config.delta)

    def _observation(self) -> np.ndarray:
        q = self.student.q.reshape(-1).astype(np.float32) / np.float32(self.config.q_scale)
        return np.concatenate([q, self._target_features])


def _copy_info(info: dict) -> dict:
    return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in info.items()}


def run_episode(env: gym.Env, policy: CurriculumPolicy, options: dict | None = None, explore: bool = True,
                seed: int | None = None) -> list[dict]:
    """One CMDP episode (one curriculum) of ``policy`` in ``env``, through the Gymnasium API only:
    ``reset(seed, options)``, then act, step and, while ``policy.learning``, observe, until terminated or
    truncated.

    A step the environment overrode (the target forced after the source cap) is observed as the action it
    executed (``info["executed"]``), so a learner remembers what happened, not what it asked. explore=False asks
    the policy for its best guess (the frozen zero-shot test). Returns one record per step: ``action`` (int, as
    asked), ``reward`` (float, the CMDP's reward), ``epsilon`` (the policy's rate before it acted; 0.0 without
    explore), ``loss`` (what ``observe`` returned, or None), ``terminated``, ``truncated`` and ``info`` (a copy
    of the step's info dict).
    """
    obs, info = env.reset(seed=seed, options=options)
    records = []
    while True:
        epsilon = policy.epsilon if explore else 0.0
        action = policy.act(obs, info, explore=explore)
        next_obs, reward, terminated, truncated, next_info = env.step(action)
        executed = int(next_info.get("executed", action))
        loss = (policy.observe(obs, info, executed, reward, next_obs, next_info, terminated) if policy.learning
                else None)
        records.append({
            "action": action, "reward": float(reward), "epsilon": epsilon, "loss": loss,
            "terminated": bool(terminated), "truncated": bool(truncated), "info": _copy_info(next_info),
        })  # fmt: skip
        if terminated or truncated:
            return records
        obs, info = next_obs, next_info
