"""The claim blocks of paper.md (curgen.report.claims), and the tables they sit beside, on small results folders
whose right answers are known by hand (tests/helpers.py)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen.analysis import composition
from curgen.analysis.selection import CROSSING_LIMIT
from curgen.report import claims, tables
from curgen.world.gridworld import RELATIONS
from tests.helpers import extrapolation_run, few, rows, run, write


def test_selection_sets_learning_on_the_test_tasks_beside_frozen(tmp_path):
    # Learning on the test tasks: the paper's teacher 1.2 (does not hold), mask-forced 0.9 (holds), ranked 2nd
    # of three variants; frozen: mask-forced 0.8 on one seed and 1.2 on the other, so its interval spans 1. Two
    # seeds: every decisive verdict is descriptive.
    write(tmp_path, "extrapolation", *(extrapolation_run("extrapolation", "paper", "literal", s, 120) for s in (0, 1)))
    write(tmp_path, "ablation", *(extrapolation_run("extrapolation", t, "literal", s, c)
                                  for t, c in (("mask-forced", 90), ("a", 80), ("b", 110)) for s in (0, 1)))
    write(tmp_path, "zero-shot",
          *(run("zero-shot", t, "literal", s, [100] * 2, phase="train") for t in ("paper", "mask-forced")
            for s in (0, 1)),
          *(run("zero-shot", "paper", "literal", s, [130] * 3, phase="zero-shot") for s in (0, 1)),
          run("zero-shot", "mask-forced", "literal", 0, [80] * 3, phase="zero-shot"),
          run("zero-shot", "mask-forced", "literal", 1, [120] * 3, phase="zero-shot"),
          *(run("zero-shot", "natural", "literal", s, [50] * 3, phase="zero-shot") for s in (0, 1)))
    got = rows(claims.selection_table(tmp_path))
    assert [r[:2] for r in got] == [["literal", "paper"], ["literal", "mask-forced"]]  # not the natural curriculum
    paper, masked = got
    assert paper[2:] == ["the paper's", "2", "1.200 [1.200, 1.200]", few("does not hold"), "2",
                         "1.300 [1.300, 1.300]", few("does not hold")]
    assert "among 3 ablation variants" in masked[2] and "rank 2 of 3" in masked[2]
    assert masked[3:] == ["2", "0.900 [0.900, 0.900]", few("holds"), "2", "1.000 [0.800, 1.200]", "inconclusive"]


def test_repeats_counts_one_source_repeated_in_the_late_window_only(tmp_path):
    five = "S(TL>TR) S(TL>TR) S(TL>TR) S(TL>TR) S(TL>TR) T"
    four = "S(TL>TR) S(TL>TR) D S(TL>TR) S(TL>TR) T"
    dynamic = "D D D D D T"
    mixed = "S(TL>TR) S(TR>TL) S(TL>TR) S(TR>TL) D T"
    # Seed 0, same-room targets: 100 early episodes of five-fold repeats, then the last 500: 20% one source five
    # times (the dynamic source counts), 30% one source four times, 50% neither.
    same = [five] * 100 + [five] * 60 + [dynamic] * 40 + [four] * 150 + [mixed] * 150 + ["T"] * 100
    # Seed 1: 500 episodes, all late, adjacent and diagonal targets in turn.
    other = run("interpolation", "paper", "literal", 1, [1] * 500, curricula=[four, "T"] * 250)
    other["relation"] = ["adjacent", "diagonal"] * 250
    write(tmp_path, "interpolation", run("interpolation", "paper", "literal", 0, [1] * 600, curricula=same,
                                         relation="same"), other)
    variant = run("interpolation", "mask-forced", "literal", 0, [1] * 300, curricula=five)
    variant["relation"] = ["same", "adjacent"] * 150
    write(tmp_path, "ablation", variant, extrapolation_run("extrapolation", "mask-forced", "literal", 0, 100))
    got = rows(claims.repeats_table(tmp_path))
    assert got[0] == ["literal", "paper", "1000", "20%", "50%", "0%", "100%", "0%", "0%"]
    # The variant has no diagonal target, and its extrapolation run is not interpolation.
    assert got[1] == ["literal", "mask-forced", "300", "100%", "100%", "100%", "100%", "\u2013", "\u2013"]


def test_repeats_late_window_per_relation(tmp_path):
    five = "S(BR>BL) S(BR>BL) S(BR>BL) S(BR>BL) S(BR>BL) T"
    mixed = [five if i % 4 == 0 else "T" for i in range(500)]  # 25% five-fold
    write(tmp_path, "interpolation", pd.concat([
        run("interpolation", "paper", "goal-reward", 0, [1] * 500, curricula=mixed, relation=rel, tasks=None)
        .assign(episode=np.arange(500) * 3 + k) for k, rel in enumerate(RELATIONS)], ignore_index=True))
    write(tmp_path, "ablation", extrapolation_run("extrapolation", "x", "goal-reward", 0, 100))
    # 1500 episodes: the last 500 hold a third of each relation's rows, in the same 1-in-4 pattern up to rounding.
    (got,) = rows(claims.repeats_table(tmp_path))
    assert got[:3] == ["goal-reward", "paper", "500"]
    assert all(cell in ("25%", "26%", "24%") for cell in got[3:])


def test_time_feature_pairs_each_variant_with_its_counterpart(tmp_path):
    seeds = (0, 1)
    # The main runs have a seed more than the ablation; the table uses the ablation's seeds only.
    write(tmp_path, "interpolation", *(run("interpolation", "paper", "literal", s, [100 if s < 2 else 10] * 3)
                                       for s in (0, 1, 2)))
    write(tmp_path, "extrapolation", *(extrapolation_run("extrapolation", "paper", "literal", s, 100)
                                       for s in seeds))
    costs = {"time-aware": 90, "mask-forced": 80, "mask-forced+time-aware": 100}
    write(tmp_path, "ablation",
          *(run("interpolation", t, "literal", s, [c] * 3) for t, c in costs.items() for s in seeds),
          *(extrapolation_run("extrapolation", t, "literal", s, c) for t, c in costs.items() for s in seeds))
    got = rows(claims.time_feature_table(tmp_path))
    assert [r[:4] for r in got] == [[e, "literal", a, b] for e in ("interpolation", "extrapolation")
                                    for a, b in (("paper", "time-aware"), ("mask-forced", "mask-forced+time-aware"))]
    assert got[0][4:] == ["2", "1.000 [1.000, 1.000]", "0.900 [0.900, 0.900]", "0.900 [0.900, 0.900]",
                          few("holds")]
    assert got[1][4:] == ["2", "0.800 [0.800, 0.800]", "1.000 [1.000, 1.000]", "1.250 [1.250, 1.250]",
                          few("does not hold")]


def test_natural_crossing_asks_no_crossing_of_a_curriculum_that_does_not_learn(tmp_path):
    n = 1300
    # literal: cheaper throughout, so it crosses at 0. goal-reward: twice the baseline until episode 700, half
    # after; a 50-episode average of 2s and 0.5s is below 1 with at most 16 of the 2s, so from episode 733 on,
    # past CROSSING_LIMIT. The natural curriculum does not learn, so its verdict is its ratio's alone: half the
    # baseline over the last 500 episodes holds, however late its moving average stays below.
    late = np.where(np.arange(n) < 700, 200, 50)
    write(tmp_path, "natural",
          *(run("interpolation", "natural", "literal", s, [90] * n) for s in (0, 1)),
          *(run("interpolation", "natural", "goal-reward", s, late) for s in (0, 1)),
          *(extrapolation_run("extrapolation", "natural", r, s, 90, train_cost=300) for r in ("literal", "goal-reward")
            for s in (0, 1)))
    got = rows(claims.natural_crossing_table(tmp_path))
    assert CROSSING_LIMIT < 733
    # The natural curriculum does not learn: no crossing cell, and no crossing asked of its verdict.
    assert got[0] == ["interpolation", "literal", "2", "-", "100.0%", "0.900 [0.900, 0.900]", few("holds")]
    assert got[1] == ["interpolation", "goal-reward", "2", "-", f"{(n - 733) / n:.1%}",
                      "0.500 [0.500, 0.500]", few("holds")]
    # Extrapolation: the test phase alone, so the costly train phase does not count.
    assert got[2] == ["extrapolation", "literal", "2", "-", "100.0%", "0.900 [0.900, 0.900]", few("holds")]


def test_drift_compares_the_first_and_last_500_episodes(tmp_path):
    improving = np.r_[np.full(500, 120), np.full(500, 90)]
    worsening = np.r_[np.full(500, 100), np.full(500, 130)]
    write(tmp_path, "interpolation", *(run("interpolation", "paper", "literal", s, improving) for s in (0, 1)),
          *(run("interpolation", "paper", "goal-reward", s, worsening) for s in (0, 1)))
    got = rows(claims.drift_table(tmp_path))
    assert got[0] == ["literal", "2", "1.200 [1.200, 1.200]", "0.900 [0.900, 0.900]", "0.750 [0.750, 0.750]",
                      few("holds")]
    assert got[1] == ["goal-reward", "2", "1.000 [1.000, 1.000]", "1.300 [1.300, 1.300]", "1.300 [1.300, 1.300]",
                      few("does not hold")]


def test_first_visit_is_per_run_and_in_episode_order():
    a = run("extrapolation", "paper", "literal", 0, [1] * 6, tasks=[1, 2, 1, 3, 2, 1])
    b = run("extrapolation", "paper", "literal", 1, [1] * 3, tasks=[1, 1, 2])
    df = pd.concat([a, b], ignore_index=True).iloc[::-1]  # rows out of episode order
    assert composition.first_visit(df).sort_index().tolist() == [True, True, False, True, False, False,
                                                               True, False, True]


def test_shares_are_the_most_frequent_curricula_first():
    found = composition.shares(pd.Series(["D T", "T", "D T", "S(TL>TR) T", "D T", "T"]), 2)
    assert found.to_dict() == {"D T": 0.5, "T": pytest.approx(1 / 3)}


def test_most_repeated_counts_the_most_frequent_source_and_not_the_target():
    curricula = pd.Series(["D D D D D T", "S(TL>TR) D S(TL>TR) T", "T", "D D D D D T"])
    assert composition.most_repeated(curricula).tolist() == [5, 2, 0, 5]


def test_first_visits_restricts_the_ratio_to_first_visits(tmp_path):
    # Test tasks 1, 2, 3, 1, 2, 4: first visits cost 200, repeats 50, against a baseline of 100. All six:
    # (4 x 200 + 2 x 50) / 6 / 100 = 1.5; first visits alone (4 of 6): 2.0.
    tasks, cost = [1, 2, 3, 1, 2, 4], [200, 200, 200, 50, 50, 200]

    def extrapolation(teacher: str, seed: int) -> pd.DataFrame:
        return pd.concat([run("extrapolation", teacher, "literal", seed, [100] * 2, phase="train", tasks=[7, 8]),
                          run("extrapolation", teacher, "literal", seed, cost, phase="test", tasks=tasks,
                              first_episode=2)], ignore_index=True)

    write(tmp_path, "extrapolation", *(extrapolation("paper", s) for s in (0, 1)))
    write(tmp_path, "ablation", *(extrapolation("mask-forced", s) for s in (0, 1)))
    got = rows(claims.first_visits_table(tmp_path))
    assert [r[:2] for r in got] == [["literal", "paper"], ["literal", "mask-forced"]]
    assert got[0][2:] == ["2", "1.500 [1.500, 1.500]", few("does not hold"), "67%", "2.000 [2.000, 2.000]",
                          few("does not hold")]


def test_per_task_shares_tasks_cheaper_on_their_mean_over_seeds(tmp_path):
    # Adjacent targets: task 10 (seeds 0 and 1: 5 and 7 against 6 and 6, a tie on the means, not cheaper), 11
    # (4 against 6), 12 (8 against 6), 13 (seed 1: 5 against 6): cheaper on 2 of 4.
    adjacent = [run("interpolation", "natural", "literal", 0, [5, 4, 8], baseline=6, tasks=[10, 11, 12]),
                run("interpolation", "natural", "literal", 1, [7, 5], baseline=6, tasks=[10, 13])]
    same = [run("interpolation", "natural", "literal", s, [3], baseline=6, tasks=[20], relation="same")
            for s in (0, 1)]
    diagonal = [run("interpolation", "natural", "literal", s, [9], baseline=6, tasks=[30], relation="diagonal")
                for s in (0, 1)]
    write(tmp_path, "natural", *adjacent, *same, *diagonal,
          extrapolation_run("extrapolation", "natural", "literal", 0, 1))  # not interpolation: ignored
    got = {r[1]: r for r in rows(claims.per_task_table(tmp_path))}
    # Ratio: per-seed means 17/3 and 6 over 6 and 6: 35/36; per seed 17/18 and 1, so the interval reaches 1.
    assert got["adjacent"] == ["literal", "adjacent", "4", "1.25", "50%", "0.972 [0.944, 1.000]", "inconclusive"]
    assert got["same"][2:] == ["1", "2.00", "100%", "0.500 [0.500, 0.500]", few("holds")]
    assert got["diagonal"][4:] == ["0%", "1.500 [1.500, 1.500]", few("does not hold")]
    assert got["all"][2:5] == ["6", "1.50", "50%"]


def test_zero_shot_table_gives_each_curriculum_the_verdict(tmp_path):
    write(tmp_path, "zero-shot",
          *(run("zero-shot", "paper", "literal", s, [100] * 2, phase="train") for s in (0, 1)),
          run("zero-shot", "paper", "literal", 0, [80] * 3, phase="zero-shot"),
          run("zero-shot", "paper", "literal", 1, [120] * 3, phase="zero-shot"),
          *(run("zero-shot", "natural", "literal", s, [60] * 3, phase="zero-shot") for s in (0, 1)),
          *(run("zero-shot", "random", "literal", s, [110] * 3, phase="zero-shot") for s in (0, 1)))
    got = {r[1]: r[-2:] for r in rows(tables.zero_shot_table(tmp_path))}
    # The verdict, then the share of the attainable saving: '-' without a search study in the folder.
    assert got == {"paper": ["inconclusive", "-"], "natural": [few("holds"), "-"],
                   "random": [few("does not hold"), "-"]}


def test_long_run_table_gives_the_interpolation_verdict(tmp_path):
    # The longer run: cheaper from its first episode (holds); its 2000-episode run in the ablation: cheaper, but
    # every resample crosses only after CROSSING_LIMIT (does not hold).
    late = np.where(np.arange(1300) < 700, 200, 50)  # crosses at episode 733, as in the natural-crossing test
    write(tmp_path, "ablation", *(run("interpolation", "m", "literal", s, late) for s in (0, 1)),
          *(extrapolation_run("extrapolation", "m", "literal", s, 90) for s in (0, 1)))
    write(tmp_path, "long-run", *(run("interpolation", "m", "literal", s, [80] * 600) for s in (0, 1)))
    got = rows(tables.long_run_table(tmp_path))
    assert [(r[2], r[4], r[-2], r[-1]) for r in got[:2]] == [("1,300", "733 [733, 733]", few("does not hold"), "-"),
                                                             ("600", "0 [0, 0]", few("holds"), "-")]
