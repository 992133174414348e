"""curgen: reference implementation of Narvekar & Stone (2020), Generalizing Curricula for RL.

Importing curgen registers two Gymnasium environments:
``curgen/Curriculum-v0`` (the curriculum MDP, `curgen.cmdp.CurriculumEnv`) and ``curgen/FourRooms-v0``
(one navigation task, `curgen.world.fourrooms.FourRoomsEnv`).
"""

import gymnasium as _gym

for _id, _entry in (("curgen/Curriculum-v0", "curgen.cmdp:CurriculumEnv"),
                    ("curgen/FourRooms-v0", "curgen.world.fourrooms:FourRoomsEnv")):
    if _id not in _gym.registry:
        _gym.register(id=_id, entry_point=_entry)
