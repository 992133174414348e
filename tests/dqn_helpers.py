"""What the teacher tests share: a small DQN config, fake CMDP transitions, and parameter snapshots."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from curgen.cmdp import N_ACTIONS, OBS_DIM
from curgen.config import TeacherConfig

SMALL = TeacherConfig(hidden=16, batch_size=8, learning_starts=5, target_network_update_freq=3)
"""A DQN small enough for tests of its arithmetic: 16 units, batch 8."""


def fake_transitions(n: int, seed: int = 0) -> list[tuple]:
    """n random (obs, info, action, reward, next_obs, next_info, done) in the CMDP's format."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        ns = i % 6
        mask = np.ones(N_ACTIONS, dtype=bool)
        mask[:9] = ns + 1 < 5
        out.append((
            rng.random(OBS_DIM, dtype=np.float32), {"action_mask": np.ones(N_ACTIONS, bool), "n_sources": ns},
            int(rng.integers(N_ACTIONS)), float(-rng.random()),
            rng.random(OBS_DIM, dtype=np.float32), {"action_mask": mask, "n_sources": ns + 1},
            ns == 5,
        ))  # fmt: skip
    return out


def params(net: nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in net.parameters()]


def same(a: list[torch.Tensor], b: list[torch.Tensor]) -> bool:
    return all(torch.equal(x, y) for x, y in zip(a, b, strict=True))
