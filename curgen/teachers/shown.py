"""The paper's DQN shown another representation of its target: its Q-table stream and its learning unchanged, its
task stream fed `curgen.teachers.representation`'s vector of the target in place of the four coordinates.

`ShownDQN` wraps a `curgen.teachers.dqn.DQNTeacher` (or its stacked form) built for the representation's width
(`TeacherConfig.representation`) and hands it, for each CMDP observation, the observation it learns from: the
student's Q-table (400 values, as the CMDP scales them) then the representation's vector of the target
(``info["target"]``). A representation in the target's canonical frame (``in_frame``, the symmetries') also puts
the Q-table and the actions in that frame, as ``dqn-mc+symmetry`` does: the Q-table permuted
(`curgen.teachers.frame.canonical_q`), the action mask and every action mapped between the frames
(`curgen.teachers.base.InCanonicalFrame`); otherwise the frame is never read.

The wrapped teacher keeps its step convention, its generators and its replay; only what it is shown changes. The
stacked teacher recognises the state it prefetched values for by identity, so the observation built for a
transition's next state is the same object the next `act` hands on.
"""

from __future__ import annotations

import numpy as np

from curgen.cmdp import Q_DIM
from curgen.teachers import representation
from curgen.teachers.base import InCanonicalFrame
from curgen.teachers.dqn import DQNTeacher


class ShownDQN(InCanonicalFrame):
    """``inner``, a DQN teacher whose config's ``representation`` is ``name``, acting on the CMDP's observations:
    see the module docstring."""

    def __init__(self, inner: DQNTeacher, name: str) -> None:
        representation.check_name(name)
        if inner.config.representation != name:
            raise ValueError(f"the wrapped teacher is built for representation {inner.config.representation!r}, "
                             f"not {name!r}")
        self.inner = inner
        self.representation = name
        self.symmetry = representation.REPRESENTATIONS[name].in_frame
        self.vectors = representation.vectors(name)
        self.label = inner.label
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def learning(self) -> bool:
        return self.inner.learning

    @learning.setter
    def learning(self, value: bool) -> None:
        self.inner.learning = value

    @property
    def epsilon(self) -> float:
        return self.inner.epsilon

    def observation(self, obs: np.ndarray, info: dict) -> np.ndarray:
        """The observation the wrapped teacher reads, float32 (400 + dim,): the Q-table (in the target's canonical
        frame when the representation is) then the target's vector. The same object for the same ``obs``."""
        if self._last is not None and self._last[0] is obs:
            return self._last[1]
        task = int(info["target"])
        q = np.asarray(obs[:Q_DIM], dtype=np.float32)
        if self.symmetry:
            from curgen.teachers import frame  # the symmetries, read only by a representation in their frame

            q = frame.canonical_q(task, q)
        own = np.concatenate([q, self.vectors[task]]).astype(np.float32)
        self._last = (obs, own)
        return own

    def own_info(self, info: dict) -> dict:
        """``info`` with its action mask in the frame the wrapped teacher acts in."""
        if not self.symmetry:
            return info
        from curgen.teachers import frame

        mask = np.asarray(info["action_mask"], dtype=bool)
        return {**info, "action_mask": mask[frame.INVERSE_ACTION_MAP[frame.frame_of(int(info["target"]))]]}

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        own = self.inner.act(self.observation(obs, info), self.own_info(info), explore)
        return self.to_world(int(info["target"]), own)

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        task = int(info["target"])
        return self.inner.observe(self.observation(obs, info), self.own_info(info), self.to_own(task, int(action)),
                                  reward, self.observation(next_obs, next_info), self.own_info(next_info), done)
