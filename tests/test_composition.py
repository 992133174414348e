"""What the teacher teaches: task kinds on hand-picked targets, position shares and the summary of a
hand-built frame with known answers, the loader, and the curriculum-map figure drawn from tiny CSVs."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from curgen.analysis import composition as cp
from curgen.results import SCHEMAS, csv_path, write_csv
from curgen.world import gridworld as gw
from figures import curriculum_map

TL, TR, BL, BR = range(4)
STATIC = [f"S({gw.ROOM_NAMES[a]}>{gw.ROOM_NAMES[b]})" for a, b in gw.STATIC_SOURCES]
# Cells (x, y) in each room, for building targets.
CELL_IN = {TL: (1, 1), TR: (7, 2), BL: (2, 7), BR: (8, 7)}
OTHER_CELL_IN = {TL: (3, 3), TR: (6, 0), BL: (0, 9), BR: (5, 5)}


def row(curriculum: str, start_room: int, goal_room: int, **columns) -> dict:
    """One schema-conforming curriculum row whose target goes from start_room to goal_room."""
    (sx, sy) = CELL_IN[start_room]
    (gx, gy) = OTHER_CELL_IN[goal_room] if goal_room == start_room else CELL_IN[goal_room]
    start, goal = gw.cell(sx, sy), gw.cell(gx, gy)
    n_sources = len(curriculum.split()) - 1
    base = {"experiment": "interpolation", "teacher": "paper", "reading": "literal", "goal_reward": 0.0,
            "seed": 0, "episode": 0, "phase": "online", "task": gw.task_id(start, goal), "start_x": sx,
            "start_y": sy, "goal_x": gx, "goal_y": gy, "relation": gw.relation(start, goal),
            "curriculum": curriculum, "n_sources": n_sources, "source_steps": 100 * n_sources,
            "target_steps": 50, "cost": 100 * n_sources + 50, "baseline_cost": 300, "capped": False,
            "epsilon": 0.1}
    return base | columns


# Four episodes with hand-computed kind codes (0 on path, 1 off path, 2 dynamic, 3 target, -1 none).
HAND = [
    (row("S(TL>TR) S(TR>TL) D T", TL, BR), [0, 1, 2, 3, -1, -1]),
    (row("T", TL, TL), [3, -1, -1, -1, -1, -1]),
    (row("S(TL>TR) T", TL, TR), [0, 3, -1, -1, -1, -1]),
    (row(" ".join(["S(BR>BL)"] * 5 + ["T"]), BL, BR), [1, 1, 1, 1, 1, 3]),
]


def test_diagonal_target_has_both_two_door_paths_on_path():
    for token in ("S(TL>TR)", "S(TR>BR)", "S(TL>BL)", "S(BL>BR)"):
        assert cp.kind_of(token, TL, BR) == "on path", token
    for token in ("S(TR>TL)", "S(BR>TR)", "S(BL>TL)", "S(BR>BL)"):
        assert cp.kind_of(token, TL, BR) == "off path", token
    assert cp.on_path_moves(TL, BR) == {(TL, TR), (TR, BR), (TL, BL), (BL, BR)}
    assert cp.on_path_moves(BR, TL) == {(BR, TR), (TR, TL), (BR, BL), (BL, TL)}


def test_same_room_target_has_every_static_source_off_path():
    for room in range(4):
        assert [cp.kind_of(token, room, room) for token in STATIC] == ["off path"] * 8
        assert cp.on_path_moves(room, room) == frozenset()


def test_adjacent_target_has_its_one_door_on_path():
    assert cp.on_path_moves(TL, TR) == {(TL, TR)}
    assert cp.kind_of("S(TL>TR)", TL, TR) == "on path"
    assert cp.kind_of("S(TR>TL)", TL, TR) == "off path"  # the door, crossed the wrong way
    assert cp.kind_of("S(BL>BR)", TL, TR) == "off path"
    assert cp.on_path_moves(BR, BL) == {(BR, BL)}


def test_on_path_counts_and_chance_by_relation():
    counts = {(s, g): len(cp.on_path_moves(s, g)) for s in range(4) for g in range(4)}
    for (s, g), n in counts.items():
        assert n == {0: 0, 1: 1, 2: 4}[gw.room_distance(s, g)], (s, g)
    assert [cp.on_path_chance(rel) for rel in gw.RELATIONS] == [0.0, 1 / 8, 1 / 2]
    with pytest.raises(ValueError, match="unknown room relation"):
        cp.on_path_chance("far")


def test_sources_and_target_kinds_do_not_depend_on_the_target():
    for s in range(4):
        for g in range(4):
            assert cp.kind_of("D", s, g) == "dynamic" and cp.kind_of("T", s, g) == "target"
    with pytest.raises(ValueError, match="unknown curriculum task 'S\\(TL>BR\\)'"):
        cp.kind_of("S(TL>BR)", TL, BR)


def test_kind_codes_of_the_hand_built_frame():
    df = pd.DataFrame([r for r, _ in HAND])
    np.testing.assert_array_equal(cp.kind_codes(df), [codes for _, codes in HAND])
    assert cp.kind_codes(df).dtype == np.int8


def test_position_shares_by_hand():
    df = pd.DataFrame([r for r, _ in HAND])
    shares = cp.position_shares(df)
    assert shares.shape == (len(cp.KINDS), cp.N_POSITIONS) == (4, 6) and shares.dtype == np.float64
    expected = np.array([[2, 0, 0, 0, 0, 0],   # on path
                         [1, 2, 1, 1, 1, 0],   # off path
                         [0, 0, 1, 0, 0, 0],   # dynamic
                         [1, 1, 0, 1, 0, 1]]) / 4  # target
    np.testing.assert_allclose(shares, expected)
    # A column sums to the share of curricula at least p + 1 tasks long (lengths 4, 1, 2, 6).
    np.testing.assert_allclose(shares.sum(axis=0), [1, 3 / 4, 2 / 4, 2 / 4, 1 / 4, 1 / 4])
    assert np.isnan(cp.position_shares(df.iloc[:0])).all()


def test_too_long_a_curriculum_is_refused():
    df = pd.DataFrame([row(" ".join(["D"] * 6 + ["T"]), TL, BR)])
    with pytest.raises(ValueError, match="at most 6"):
        cp.kind_codes(df)


def test_spans_are_the_first_200_and_last_500_episodes_of_each_run():
    long = pd.DataFrame({"experiment": "interpolation", "teacher": "paper", "reading": "literal", "seed": 0,
                         "episode": np.arange(800)})
    short = long.iloc[:300].assign(seed=1)
    df = pd.concat([long, short], ignore_index=True)
    early, late = cp.span_mask(df, "early"), cp.span_mask(df, "late")
    assert df.loc[early & (df["seed"] == 0), "episode"].tolist() == list(range(200))
    assert df.loc[late & (df["seed"] == 0), "episode"].tolist() == list(range(300, 800))
    assert df.loc[early & (df["seed"] == 1), "episode"].tolist() == list(range(200))
    assert df.loc[late & (df["seed"] == 1), "episode"].tolist() == list(range(300))  # shorter than 500
    with pytest.raises(ValueError, match="unknown span"):
        cp.span_mask(df, "middle")


def hand_frame() -> pd.DataFrame:
    """Two readings (goal-reward first) and three teachers (natural first): the HAND rows for the paper's
    teacher, natural-style rows for 'natural', target-only rows for 'mask-forced'."""
    rows = []
    for reading in ("goal-reward", "literal"):
        for teacher in ("natural", "mask-forced", "paper"):
            if teacher == "paper":
                picked = [r for r, _ in HAND]
            elif teacher == "natural":
                picked = [row("S(TL>TR) S(TR>BR) D T", TL, BR), row("D T", TL, TL)]
            else:
                picked = [row("T", TL, BR), row("T", BL, BR)]
            rows += [r | {"reading": reading, "teacher": teacher, "episode": i} for i, r in enumerate(picked)]
    return pd.DataFrame(rows)


def test_summary_row_order_and_values():
    table = cp.summary(hand_frame())
    assert list(table.columns) == ["reading", "teacher", "span", "relation", "episodes", "mean_sources",
                                   "target_first", "on_path", "off_path", "dynamic"]
    keys = list(table[["reading", "teacher", "span"]].drop_duplicates().itertuples(index=False, name=None))
    assert keys == [(reading, teacher, span) for reading in ("goal-reward", "literal")
                    for teacher in ("paper", "mask-forced", "natural") for span in ("early", "late")]
    paper = table[(table["reading"] == "literal") & (table["teacher"] == "paper") & (table["span"] == "late")]
    assert paper["relation"].tolist() == ["same", "adjacent", "diagonal"]
    assert paper["episodes"].tolist() == [1, 2, 1]
    adjacent = paper.iloc[1]
    # Adjacent: 'S(TL>TR) T' (1 on-path source) and five reversed doors 'S(BR>BL) ... T' (5 off path).
    assert adjacent["mean_sources"] == pytest.approx(3.0)
    assert adjacent["target_first"] == 0.0
    assert (adjacent["on_path"], adjacent["off_path"], adjacent["dynamic"]) == pytest.approx((1 / 6, 5 / 6, 0))
    diagonal = paper.iloc[2]
    assert (diagonal["on_path"], diagonal["off_path"], diagonal["dynamic"]) == pytest.approx((1 / 3,) * 3)
    same = paper.iloc[0]
    assert same["target_first"] == 1.0 and same["mean_sources"] == 0.0
    assert np.isnan([same["on_path"], same["off_path"], same["dynamic"]]).all()  # no source to share out
    natural = table[(table["teacher"] == "natural") & (table["span"] == "early") & (table["reading"] == "literal")]
    assert natural["relation"].tolist() == ["same", "diagonal"]  # groups without episodes are left out
    assert natural[["on_path", "off_path", "dynamic"]].to_numpy().tolist() == [[0, 0, 1], [2 / 3, 0, 1 / 3]]
    pd.testing.assert_frame_equal(table, cp.summary(hand_frame()))


def tiny_results(folder, n_episodes: int = 6, with_natural: bool = True):
    """interpolation.csv (paper), ablation.csv (one variant, interpolation and extrapolation rows) and
    natural.csv in ``folder``, two readings and two seeds each, curricula drawn at random from a few."""
    rng = np.random.default_rng(0)
    curricula = ["T", "S(TL>TR) T", "S(TR>TL) D T", "S(TL>BL) S(BL>BR) D T", " ".join(["S(BL>TL)"] * 5 + ["T"])]
    rooms = [(TL, TL), (TL, TR), (TL, BR), (BR, BL)]

    def frame(experiment, teacher):
        rows = []
        for reading in ("literal", "goal-reward"):
            for seed in range(2):
                for episode in range(n_episodes):
                    start_room, goal_room = rooms[rng.integers(len(rooms))]
                    rows.append(row(curricula[rng.integers(len(curricula))], start_room, goal_room,
                                    experiment=experiment, teacher=teacher, reading=reading, seed=seed,
                                    episode=episode, goal_reward=10.0 if reading == "goal-reward" else 0.0))
        return pd.DataFrame(rows)

    write_csv(frame("interpolation", "paper"), csv_path(folder, "interpolation"), SCHEMAS["curriculum"])
    ablation = pd.concat([frame("interpolation", "goal-blind"), frame("extrapolation", "goal-blind")])
    write_csv(ablation, csv_path(folder, "ablation"), SCHEMAS["curriculum"])
    if with_natural:
        write_csv(frame("interpolation", "natural"), csv_path(folder, "natural"), SCHEMAS["curriculum"])
    return csv_path(folder, "ablation")


def test_load_keeps_interpolation_rows_of_the_three_csvs(tmp_path):
    tiny_results(tmp_path)
    df = cp.load(tmp_path)
    assert set(df["experiment"]) == {"interpolation"}
    assert list(df["teacher"].unique()) == ["paper", "goal-blind", "natural"]
    assert len(df) == 3 * 2 * 2 * 6
    bare = tmp_path / "bare"
    bare.mkdir()
    tiny_results(bare, with_natural=False)
    assert list(cp.load(bare)["teacher"].unique()) == ["paper", "goal-blind"]


def test_curriculum_map_draws_one_png_per_reading_and_redraws_identically(tmp_path):
    csv = tiny_results(tmp_path / "results")
    first = curriculum_map.main(csv.parent, tmp_path / "a")
    assert [p.name for p in first] == ["curriculum_map_literal.png", "curriculum_map_goal-reward.png"]
    for path in first:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
    second = curriculum_map.main(csv.parent, tmp_path / "b")
    assert [p.read_bytes() for p in first] == [p.read_bytes() for p in second]
    with pytest.raises(ValueError, match="one reading"):
        curriculum_map.plot(cp.load(tmp_path / "results"))


def test_curriculum_map_axes_and_captions(tmp_path):
    df = cp.load(tiny_results(tmp_path).parent)
    axes = curriculum_map.plot(df[df["reading"] == "literal"])
    assert axes.shape == (3, len(gw.RELATIONS) * len(cp.SPANS))
    assert [ax.get_ylabel() for ax in axes[:, 0]] == ["paper", "goal-blind", "natural"]
    assert [t.get_text() for t in axes[0, 0].get_yticklabels()] == list(cp.KINDS)
    assert not axes[0, 1].get_yticklabels() and not axes[0, 0].get_xticklabels()  # labels on outer axes only
    assert curriculum_map.seeds_caption(df) == "paper, goal-blind, natural: seeds 0, 1"
    assert curriculum_map._wrap("mask-forced+time-aware") == "mask-forced+\ntime-aware"
    curriculum_map.plt.close(axes[0, 0].figure)


def test_composition_and_figure_import_no_experiment_code(repo):
    running = ("curgen.studies.experiments", "curgen.cmdp", "curgen.teachers", "curgen.world.student",
               "curgen.run.runner", "torch")
    # composition is pure pandas/numpy: not even matplotlib, so the report's tables can use it cheaply.
    for module, banned in (("curgen.analysis.composition", (*running, "matplotlib")),
                           ("figures.curriculum_map", running)):
        code = (f"import sys; sys.path.insert(0, {str(repo)!r}); import {module}; "
                f"print([m for m in sys.modules if m.startswith({banned!r})])")
        run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=repo, check=True)
        assert run.stdout.strip() == "[]", (module, run.stdout + run.stderr)
