"""A plain-Python Sarsa(lambda) student: the test oracle for the numba kernel and its speed reference.

It is written independently of `curgen.world.student` (explicit trace dictionary, multiplicative decay) but
implements the same algorithm and consumes the same random stream: NumPy's legacy Mersenne Twister, which
numba's generator reproduces draw for draw. Never used by the experiments.
"""

from __future__ import annotations

import numpy as np

from curgen.world.gridworld import Task
from curgen.world.student import StudentSettings, TrainResult


def epsilon_greedy(q: np.ndarray, s: int, epsilon: float, rng: np.random.RandomState) -> int:
    """Action in cell s of q (100, 4): random with probability epsilon, else greedy, ties uniformly."""
    if rng.random_sample() < epsilon:
        return min(int(rng.random_sample() * 4), 3)
    values = [float(v) for v in q[s]]
    best = max(values)
    tied = [a for a, v in enumerate(values) if v == best]
    if len(tied) == 1:
        return tied[0]
    return tied[min(int(rng.random_sample() * len(tied)), len(tied) - 1)]


def train(q: np.ndarray, task: Task, config: StudentSettings, seed: int, env=None, env_options=None) -> TrainResult:
    """Train q (float64 (100, 4), updated in place) on ``task`` exactly as `Student.train` does.

    With ``env`` (a `curgen.world.fourrooms.FourRoomsEnv`) every transition and reward comes from the Gymnasium env,
    reset with ``env_options`` and the episode's start, instead of from the task's arrays.
    """
    rng = np.random.RandomState(seed)

    def transition(s: int, a: int) -> tuple[int, float, bool]:
        if env is not None:
            s2, r, terminated, _, _ = env.step(a)
            return int(s2), float(r), bool(terminated)
        s2 = int(task.successors[s, a])
        done = bool(task.terminal[s2])
        return s2, (-1.0 + config.goal_reward if done else -1.0), done

    gamma_lam = config.gamma * config.lam
    steps = episodes = 0
    gaps: list[int] = []
    while True:
        n = len(task.starts)
        start = int(task.starts[min(int(rng.random_sample() * n), n - 1)]) if n > 1 else int(task.starts[0])
        s = start
        if env is not None:
            env.reset(options={**(env_options or {}), "start": start})
        a = epsilon_greedy(q, s, config.epsilon, rng)
        traces: dict[tuple[int, int], list] = {}  # (cell, action) -> [trace, age in steps]
        length = 0
        while True:
            s2, r, done = transition(s, a)
            if done:
                td = r - q[s, a]
            else:
                a2 = epsilon_greedy(q, s2, config.epsilon, rng)
                td = r + config.gamma * q[s2, a2] - q[s, a]
            traces[(s, a)] = [1.0, 0]  # replacing trace
            step = config.alpha * td
            for (ts, ta), (e, _) in traces.items():
                q[ts, ta] += step * e
            for key in list(traces):
                traces[key][0] *= gamma_lam
                traces[key][1] += 1
                if traces[key][1] >= config.trace_horizon:
                    del traces[key]
            steps += 1
            length += 1
            if done:
                break
            if steps >= config.max_steps:
                return TrainResult(steps, episodes, True)
            s, a = s2, a2
        gaps.append(length - int(task.reference[start]))
        episodes += 1
        n = config.convergence_episodes
        if episodes >= n and sum(gaps[-n:]) <= n * task.delta:
            return TrainResult(steps, episodes, False)
        if steps >= config.max_steps:
            return TrainResult(steps, episodes, True)
