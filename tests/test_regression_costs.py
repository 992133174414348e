"""Golden costs: any change to the world, the student or the seeding that moves a step count fails here.
Values were produced by this code at the commit that added them; change them only with a reason in the
commit message."""

from __future__ import annotations

from dataclasses import replace

import pytest

from curgen.config import RunConfig, StudentConfig
from curgen.studies.experiments import run_baseline
from curgen.world import gridworld as gw
from curgen.world.student import Student

# (start, goal, student seed) -> (steps, episodes) under each goal reward.
GOLDEN_STEPS = {
    0.0: [(0, 99, 0, 15550, 118), (0, 1, 1, 52, 17), (23, 77, 2, 8187, 74), (44, 55, 3, 8758, 99),
          (12, 17, 4, 5964, 59), (90, 9, 5, 15483, 115)],
    10.0: [(0, 99, 0, 6516, 51), (0, 1, 1, 16, 11), (23, 77, 2, 2481, 22), (44, 55, 3, 2639, 27),
           (12, 17, 4, 773, 12), (90, 9, 5, 6290, 48)],
}

# Total target-only steps by room relation over every 33rd task, run seed 0.
GOLDEN_BASELINE = {
    "literal": {"adjacent": 930926, "diagonal": 747924, "same": 179611},
    "goal-reward": {"adjacent": 239409, "diagonal": 266081, "same": 79836},
}


@pytest.mark.parametrize("goal_reward", sorted(GOLDEN_STEPS))
def test_golden_step_counts(goal_reward):
    config = StudentConfig(goal_reward=goal_reward)
    for start, goal, seed, steps, episodes in GOLDEN_STEPS[goal_reward]:
        result = Student(config).train(gw.target_task(start, goal), seed)
        assert (result.steps, result.episodes) == (steps, episodes), (start, goal, seed)


@pytest.mark.parametrize("reading", sorted(GOLDEN_BASELINE))
def test_golden_baseline_by_relation(reading):
    df = run_baseline(replace(RunConfig(), baseline_stride=33), reading, 0)
    assert len(df) == 300 and not df["capped"].any()
    assert df.groupby("relation")["steps"].sum().to_dict() == GOLDEN_BASELINE[reading]
