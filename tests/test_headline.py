"""paper.md's headline table on a small results folder whose answers are known by hand: which curricula it lists,
each one's three ratios and verdicts and its ratio to the natural curriculum on the same seeds, the best teachers
of the study picked by their zero-shot ratio (blind, with priors, and from the literature with priors), and the
search's limits on each run's targets."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen import catalog
from curgen.analysis import labels, limits
from curgen.report import blocks
from curgen.report import tables as report
from curgen.results import SCHEMAS, csv_path, write_csv
from curgen.world import gridworld as gw
from tests.helpers import extrapolation_run, few, rows, run, write

HOLDS, FAILS, CHEAPER, COSTLIER = (few(w) for w in ("holds", "does not hold", "cheaper", "costlier"))
"""The decisive words as this folder's two seeds give them: too few for a verdict to stand (`stats.covering`)."""
LATE = np.where(np.arange(1300) < 700, 200, 50)
"""Twice the baseline of 100 until episode 700, half after: its 50-episode average stays below from episode 733,
after the crossing limit of 600."""
TEST_TASKS = gw.split()[1][:2]
"""Two tasks of the test pair (top-left to bottom-right)."""
OTHER_TASKS = np.flatnonzero(limits.pair_of(np.arange(len(gw.TASKS))) == "TL>TR")[:2]
"""Two tasks of an adjacent pair that weighs as much as the test pair (625 tasks each)."""


def frozen(teacher: str, reading: str, seed: int, cost: int) -> pd.DataFrame:
    """A frozen run: 3 zero-shot test episodes, each costing ``cost`` against 100."""
    return run("zero-shot", teacher, reading, seed, [cost] * 3, phase="zero-shot", tasks=np.arange(1000, 1003))


def study_rows(teacher: str, seed: int, cost: int) -> list[pd.DataFrame]:
    """One teacher of the teachers study, goal-reward reading: ``cost`` in every episode of its three runs."""
    return [run("interpolation", teacher, "goal-reward", seed, [cost] * 600),
            extrapolation_run("extrapolation", teacher, "goal-reward", seed, cost),
            frozen(teacher, "goal-reward", seed, cost)]


def search_rows(kind: str, test_ratio: float, other_ratio: float) -> list[dict]:
    """search.csv's stage-2 rows of one kind on seeds 1000 and 1001: the test pair's tasks at ``test_ratio`` of a
    target-only cost of 1000, the other pair's at ``other_ratio``."""
    pairs = {gw.pair_name(p): gw.pair_relation(p) for p in gw.ROOM_PAIRS}
    out = []
    for tasks, ratio in ((TEST_TASKS, test_ratio), (OTHER_TASKS, other_ratio)):
        for task, pair in zip(tasks, limits.pair_of(tasks), strict=True):
            out += [{"reading": "goal-reward", "goal_reward": 0.0, "stage": "stage2", "kind": kind, "task": int(task),
                     "relation": pairs[pair], "pair": pair, "seed": seed, "runs": 1, "curriculum": "T",
                     "n_sources": 0, "source_steps": 0, "target_steps": round(1000 * ratio),
                     "cost": round(1000 * ratio), "baseline_cost": 1000, "capped": False} for seed in (1000, 1001)]
    return out


def make_results(folder, factored: int | None) -> None:
    """Baselines cost 100. The main runs, seeds 0 and 1: the paper's DQN 130 on interpolation, 110 on
    extrapolation's test phase, 90 zero-shot (goal-reward), and 120, 105, 100 (literal); the natural curriculum
    LATE on interpolation (half the baseline over the last 500 episodes, crossing too late), 80 on
    extrapolation, 85 zero-shot, and 110 on literal interpolation alone. The teachers study, seeds 10 and 11,
    goal-reward: blind tscl 95 and dqn-mc 85 and 87 by seed (0.860 [0.850, 0.870]); with priors
    tscl+symmetry+model 60 and curriculum-bandit+symmetry 70; its own runs of the paper's DQN (50) and natural
    curriculum (40), which the headline must not pick and each study teacher is set against; and
    ``factored+symmetry+map`` where given. The search: the rooms-level limit at the cap 0.5 on the test pair and 0.7
    on the other (0.6 over both), the per-task limit at the cap 0.4 and 0.55 (0.475), cross-fitted between a
    stage-1 winner and a 4-source curriculum, and the natural curriculum 0.8 and 0.9."""
    write(folder, "interpolation", *(run("interpolation", "paper", r, s, [c] * 600)
                                     for r, c in (("goal-reward", 130), ("literal", 120)) for s in (0, 1)))
    write(folder, "extrapolation", *(extrapolation_run("extrapolation", "paper", r, s, c)
                                     for r, c in (("goal-reward", 110), ("literal", 105)) for s in (0, 1)))
    write(folder, "zero-shot", *(frozen(t, r, s, c) for t, r, c in (("paper", "goal-reward", 90),
                                                                      ("paper", "literal", 100),
                                                                      ("natural", "goal-reward", 85)) for s in (0, 1)))
    write(folder, "natural", *(run("interpolation", "natural", "goal-reward", s, LATE) for s in (0, 1)),
          *(run("interpolation", "natural", "literal", s, [110] * 600) for s in (0, 1)),
          *(extrapolation_run("extrapolation", "natural", "goal-reward", s, 80) for s in (0, 1)))
    costs = {"paper": (50, 50), "natural": (40, 40), "tscl": (95, 95), "dqn-mc": (85, 87),
             "tscl+symmetry+model": (60, 60), "curriculum-bandit+symmetry": (70, 70)}
    if factored is not None:
        costs["factored+symmetry+map"] = (factored, factored)
    write(folder, "teachers", *(frame for teacher, by_seed in costs.items()
                                for seed, cost in zip((10, 11), by_seed, strict=True)
                                for frame in study_rows(teacher, seed, cost)))
    search = [*search_rows("rooms-cap", 0.5, 0.7), *search_rows("top-1", 0.45, 0.65),
              *search_rows("long-4", 0.4, 0.55), *search_rows("natural", 0.8, 0.9)]
    write_csv(pd.DataFrame(search), csv_path(folder, "search"), SCHEMAS["search"])


PAPER = ["the paper's DQN, `paper` (handed nothing)", "0, 1 (main runs)", f"1.300 [1.300, 1.300]: {FAILS}",
         f"1.100 [1.100, 1.100]: {FAILS}", f"0.900 [0.900, 0.900]: {HOLDS}",
         f"1.059 [1.059, 1.059], 0 of 2 seeds: {COSTLIER}",  # 90 against the main runs' natural 85, zero-shot
         f"{FAILS} / {FAILS} / {FAILS}"]
DQN_MC = ["best blind teacher: `dqn-mc` (handed nothing)", "10, 11 (teachers study)",
          f"0.860 [0.850, 0.870]: {HOLDS}", f"0.860 [0.850, 0.870]: {HOLDS}", f"0.860 [0.850, 0.870]: {HOLDS}",
          f"2.150 [2.125, 2.175], 0 of 2 seeds: {COSTLIER}", "- / - / -"]  # against the study's natural 40
TSCL = ["tscl+symmetry+model` (handed symmetry + model)", "10, 11 (teachers study)",
        *[f"0.600 [0.600, 0.600]: {HOLDS}"] * 3, f"1.500 [1.500, 1.500], 0 of 2 seeds: {COSTLIER}", "- / - / -"]
NATURAL = ["natural curriculum (handed design; not learned)", "0, 1 (main runs)",
           f"0.500 [0.500, 0.500]: {HOLDS}",  # not learned: no crossing asked of it, though it comes after the limit
           f"0.800 [0.800, 0.800]: {HOLDS}", f"0.850 [0.850, 0.850]: {HOLDS}", "-", f"{FAILS} / - / -"]
LIMITS = [["limit: one curriculum per room pair, at most 5 sources", "1000, 1001 (search, stage 2)",
           f"0.600 [0.600, 0.600]: {HOLDS}", *[f"0.500 [0.500, 0.500]: {HOLDS}"] * 2,
           f"0.625 [0.625, 0.625], 2 of 2 seeds: {CHEAPER}", "- / - / -"],  # 0.5 against the search's natural 0.8
          ["limit: one curriculum per task, at most 5 sources (the tasks its beam search sampled)",
           "1000, 1001 (search, stage 2)",
           f"0.475 [0.475, 0.475]: {HOLDS}", *[f"0.400 [0.400, 0.400]: {HOLDS}"] * 2,
           f"0.500 [0.500, 0.500], 2 of 2 seeds: {CHEAPER}", "- / - / -"]]
FACTORED = ["best teacher with priors: `factored+symmetry+map` (handed symmetry + map)", "10, 11 (teachers study)",
            *[f"0.500 [0.500, 0.500]: {HOLDS}"] * 3, f"1.250 [1.250, 1.250], 0 of 2 seeds: {COSTLIER}", "- / - / -"]


@pytest.mark.parametrize(("factored", "expected"), [
    (None, [PAPER, DQN_MC, ["best teacher with priors: `" + TSCL[0], *TSCL[1:]], NATURAL, *LIMITS]),
    # the best with priors is not from the literature: the literature's best follows it
    (50, [PAPER, DQN_MC, FACTORED, ["best from the literature with priors: `" + TSCL[0], *TSCL[1:]], NATURAL,
          *LIMITS]),
    # not the best with priors: no row of its own
    (65, [PAPER, DQN_MC, ["best teacher with priors: `" + TSCL[0], *TSCL[1:]], NATURAL, *LIMITS]),
])
def test_the_headline_lists_each_curriculum_once_with_its_three_ratios(tmp_path, factored, expected):
    make_results(tmp_path, factored)
    table = report.headline_table(tmp_path)
    assert rows(table) == expected
    assert len(rows(table)) <= 8
    assert table.splitlines()[0].startswith("| goal-reward reading: curriculum | seeds | interpolation")


def represented(folder, ratios: dict[str, tuple[float, float]]) -> None:
    """representation.csv on seeds 250 and 251, which no reported run uses: each teacher's (zero-shot,
    interpolation) ratio to a target-only cost of 100, one summed row a test and seed (625 frozen tasks; the last
    500-episode window)."""
    rows = [{"experiment": test, "teacher": teacher, "reading": "goal-reward", "goal_reward": 10.0, "seed": seed,
             "phase": "zero-shot" if test == "zero-shot" else "online", "episodes": n, "episode": episode,
             "task": -1, "curriculum": "", "n_sources": 0, "source_steps": 0, "target_steps": round(n * 100 * ratio),
             "cost": round(n * 100 * ratio), "baseline_cost": n * 100, "capped": 0, "baseline_capped": 0}
            for teacher, pair in ratios.items() for seed in (250, 251)
            for test, ratio, n, episode in (("zero-shot", pair[0], 625, -1), ("interpolation", pair[1], 500, 1999))]
    write_csv(pd.DataFrame(rows), csv_path(folder, "representation"), SCHEMAS["representation"])


def test_one_rule_picks_the_best_of_a_kind_over_every_study_and_says_whose_seeds_chose_it(tmp_path):
    """A blind learner of the representation study at 0.5 zero-shot beats the teachers study's dqn-mc (0.86): it is
    the best blind teacher, chosen and tested on the representation study's seeds, with no extrapolation and an
    interpolation that, keeping no learning curve, shows no crossing; its comparison is with the natural
    curriculum on those seeds."""
    make_results(tmp_path, None)
    represented(tmp_path, {"pooled@coordinates": (0.5, 0.6), "natural": (0.4, 0.5)})
    got = {r[0]: r[1:] for r in rows(report.headline_table(tmp_path))}
    assert got["best blind teacher: `pooled@coordinates` (handed nothing)"] == [
        "250, 251 (representation study, whose seeds chose and tested it)", "0.600 [0.600, 0.600]: inconclusive", "-",
        f"0.500 [0.500, 0.500]: {HOLDS}", f"1.250 [1.250, 1.250], 0 of 2 seeds: {COSTLIER}", "-"]
    assert not any(label.startswith("best blind teacher: `dqn-mc`") for label in got)


def test_every_headline_row_is_set_against_the_natural_curriculum_on_its_own_seeds(tmp_path):
    make_results(tmp_path, 50)
    got = {(r[0], r[1]): r[2:] for r in rows(report.versus_natural_table(tmp_path))}
    paper = got[("the paper's DQN, `paper` (handed nothing)", "goal-reward")]
    # interpolation: 130 against the natural curriculum's LATE (50 over the last 500 episodes), same seeds
    assert paper[0] == f"2.600 [2.600, 2.600], 0 of 2 seeds: {COSTLIER}"
    assert ("natural curriculum (handed design; not learned)", "goal-reward") not in got


def test_the_headline_is_a_block_read_in_run_order():
    assert blocks.BLOCKS["headline"].reads == ("natural", "interpolation", "extrapolation", "zero-shot", "teachers",
                                               "search", "representation")
    # The labels table, what each teacher is handed, then the headline: the first screen, printed first.
    assert list(blocks.BLOCKS)[:2] == ["labels", "headline"]


@pytest.mark.parametrize(("seeds", "expected"), [(range(10), "0..9"), ([10, 11], "10, 11"), ([0, 2, 3], "0, 2, 3"),
                                                 ([1000 + i for i in range(30)], "1000..1029"), ([3], "3"),
                                                 ([2, 1, 0, 1], "0..2")])
def test_seeds_read_as_a_range_where_they_have_no_gap(seeds, expected):
    assert labels.seeds_text(seeds) == expected


def fresh_rows(costs: dict[str, int], seeds=(20, 21)) -> pd.DataFrame:
    """representation.csv's zero-shot rows: each curriculum's frozen run of 3 test tasks summed, ``cost`` against
    100 a task."""
    return pd.DataFrame([{"experiment": "zero-shot", "teacher": teacher, "reading": "goal-reward", "goal_reward": 10.0,
                          "seed": seed, "phase": "zero-shot", "episodes": 3, "episode": 0, "task": -1,
                          "curriculum": "", "n_sources": 3, "source_steps": 0, "target_steps": 3 * cost,
                          "cost": 3 * cost, "baseline_cost": 300, "capped": 0, "baseline_capped": 0}
                         for teacher, cost in costs.items() for seed in seeds])


def test_the_rerun_on_fresh_seeds_gives_the_zero_shot_cells_of_the_curricula_it_ran(tmp_path):
    make_results(tmp_path, 50)
    write_csv(fresh_rows({"paper": 95, "factored+symmetry+map": 45, "natural": 60}),
              csv_path(tmp_path, "representation"), SCHEMAS["representation"])
    found = {row[0]: row for row in rows(report.headline_table(tmp_path))}
    paper = found[PAPER[0]]
    assert paper[1] == "zero-shot: 20, 21 (fresh); the rest: 0, 1 (main runs)"
    assert paper[2:4] == PAPER[2:4] and paper[6] == PAPER[6]  # learning runs and the literal reading as they were
    assert paper[4:6] == [f"0.950 [0.950, 0.950]: {HOLDS}",
                          f"1.583 [1.583, 1.583], 0 of 2 seeds: {COSTLIER}"]  # 95 against the rerun's natural 60
    assert found[FACTORED[0]][4:6] == [f"0.450 [0.450, 0.450]: {HOLDS}",
                                       f"0.750 [0.750, 0.750], 2 of 2 seeds: {CHEAPER}"]
    assert found[NATURAL[0]][1].startswith("zero-shot: 20, 21 (fresh)") and found[NATURAL[0]][4] == \
        f"0.600 [0.600, 0.600]: {HOLDS}"
    assert found[DQN_MC[0]] == DQN_MC  # not rerun: its seeds and cells stay the teachers study's


def test_the_natural_curriculum_has_one_interpolation_verdict_in_the_headline_and_the_representation_table(
        tmp_path):
    """The natural curriculum does not learn, so both tables judge its interpolation by its ratio's interval alone:
    at LATE on the main runs' seeds (half target-only's cost over the last 500 episodes, its moving average below
    only after the crossing limit) the headline says what the representation table says of it at the same ratio
    on the study's seeds, where a summed window has no curve to cross."""
    from curgen.report import representation as representation_report
    from curgen.studies.experiments import REPRESENTATION_TEACHERS

    make_results(tmp_path, None)
    costs = dict.fromkeys((*REPRESENTATION_TEACHERS, "natural"), 50)
    windows = fresh_rows(costs).assign(experiment="interpolation", phase="online", episodes=500, episode=1499,
                                       n_sources=500, target_steps=50 * 500, cost=50 * 500, baseline_cost=100 * 500)
    write_csv(pd.concat([fresh_rows(costs), windows], ignore_index=True), csv_path(tmp_path, "representation"),
              SCHEMAS["representation"])
    write_csv(pd.DataFrame([{"reading": "goal-reward", "representation": name, "handed": "+".join(handed), "dim": 4,
                             "train_tasks": 9275, "test_tasks": 625, "typical": 0.1, "equal": 0.0, "near": 0.5}
                            for name, handed in catalog.REPRESENTED.items()]),
              csv_path(tmp_path, "in-distribution"), SCHEMAS["in-distribution"])
    natural = {row[0]: row for row in rows(report.headline_table(tmp_path))}[NATURAL[0]]
    in_headline = natural[2].split(": ", 1)[1]
    sentence = representation_report.representation_table(tmp_path).rsplit("targets: ", 1)[1]
    in_study = sentence.split(" zero-shot, ", 1)[1].removesuffix(" in interpolation.").split(": ", 1)[1]
    assert natural[2].startswith("0.500 [0.500, 0.500]") and in_headline == in_study == HOLDS
