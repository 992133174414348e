"""One four-room task as a Gymnasium environment, for users who bring their own student.

Observation: the agent's cell, Discrete(100) (index y * 10 + x). Actions, Discrete(4): up, down, left, right.
Reward: -1 per step, plus ``goal_reward`` on the step that reaches the goal. Its dynamics are the arrays the
student's numba kernel uses (`gridworld.Task`); tests/test_cmdp.py runs Sarsa(lambda) through this env and
through the kernel and gets identical Q-tables.

reset options: ``{"task": id or (start, goal)}`` a target task (the default: task 0);
``{"source": i}`` static source i in 0..7; ``{"source": 8, "goal": cell}`` the dynamic source of a goal;
``"start": cell`` overrides the start (otherwise uniform over the task's starts, from the env's generator).
"""

from __future__ import annotations

import gymnasium as gym

from curgen.world import gridworld as gw


def task_from_options(options: dict, deltas: tuple[int, int, int] = gw.DELTA) -> gw.Task:
    """The `gridworld.Task` that FourRoomsEnv.reset's options describe."""
    unknown = set(options) - {"task", "source", "goal", "start"}
    if unknown:
        raise ValueError(f"reset options {sorted(unknown)} are unknown: use task, source, goal, start")
    if "source" in options:
        source = options["source"]
        if source == gw.DYNAMIC:
            if "goal" not in options:
                raise ValueError("source 8 (the dynamic source) needs a 'goal' cell")
            return gw.dynamic_source(int(options["goal"]), deltas)
        return gw.static_source(source, deltas)
    start, goal = (int(c) for c in gw.TASKS[gw.resolve_task(options.get("task", 0))])
    return gw.target_task(start, goal, deltas)


class FourRoomsEnv(gym.Env):
    """A navigation task in the four-room world; ``goal_reward`` is the reading's R."""

    metadata = {"render_modes": []}

    def __init__(self, goal_reward: float = 0.0):
        self.goal_reward = float(goal_reward)
        self.observation_space = gym.spaces.Discrete(gw.N_CELLS)
        self.action_space = gym.spaces.Discrete(gw.N_MOVES)
        self.task: gw.Task | None = None
        self.cell = -1

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        self.task = task_from_options(options)
        if "start" in options:
            start = int(options["start"])
            gw.coords(start)
            if self.task.terminal[start]:
                raise ValueError(f"start {start} is a terminal cell of this task: choose a non-terminal cell")
        else:
            start = int(self.task.starts[self.np_random.integers(len(self.task.starts))])
        self.cell = start
        return self.cell, {"task": self.task.name}

    def step(self, action):
        if self.task is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not allowed: it must be an integer in 0..3")
        self.cell = int(self.task.successors[self.cell, int(action)])
        done = bool(self.task.terminal[self.cell])
        return self.cell, -1.0 + (self.goal_reward if done else 0.0), done, False, {}
