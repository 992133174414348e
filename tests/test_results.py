"""Results I/O: the stored format (derived columns left out and restored, deterministic gzip), atomic writes,
damaged CSVs reported in one line instead of read as data, and `load`'s memory of the files it read."""

from __future__ import annotations

import gzip

import pandas as pd
import pytest

from curgen import results
from curgen.results import SCHEMAS, ResultsError, csv_path, load, read_csv, stored, write_csv
from curgen.studies.experiments import EXPERIMENTS
from curgen.world import gridworld as gw

SCHEMA = SCHEMAS["baseline"]
ROW = {"reading": "literal", "goal_reward": 0.0, "seed": 0, "task": 1, "start_x": 0, "start_y": 0,
       "goal_x": 2, "goal_y": 0, "relation": "same", "steps": 40, "episodes": 7, "capped": False}
HEADER = ",".join(stored(SCHEMA))


def test_round_trip(tmp_path):
    df = pd.DataFrame([ROW, {**ROW, "task": 2, "capped": True, "goal_x": 3}])
    write_csv(df, tmp_path / "b.csv", SCHEMA)
    back = read_csv(tmp_path / "b.csv", SCHEMA, rows=2)
    pd.testing.assert_frame_equal(back, df.astype(back.dtypes.to_dict()))
    assert not list(tmp_path.glob(".*tmp"))


def test_text_comes_back_categorical_and_a_relation_may_be_set_to_any(tmp_path):
    """The analysis compares text columns with names thousands of times: `read_csv` makes them categorical."""
    write_csv(pd.DataFrame([ROW]), tmp_path / "b.csv", SCHEMA)
    back = read_csv(tmp_path / "b.csv", SCHEMA)
    assert [c for c in back if isinstance(back[c].dtype, pd.CategoricalDtype)] == ["reading", "relation"]
    assert list(back["relation"].cat.categories) == sorted(gw.RELATIONS)
    back.loc[0, "relation"] = "diagonal"
    assert back.loc[0, "relation"] == "diagonal"


def test_stored_columns_leave_out_what_others_determine(tmp_path):
    assert list(stored(SCHEMA)) == ["reading", "seed", "task", "steps", "episodes", "capped"]
    write_csv(pd.DataFrame([ROW]), tmp_path / "b.csv", SCHEMA)
    assert (tmp_path / "b.csv").read_text() == f"{HEADER}\nliteral,0,1,40,7,False\n"


def test_derived_columns_are_restored_by_hand():
    # Task 9899 starts on cell 99 (9, 9) and ends on cell 98 (8, 9): same room. A sweep reading R=5.
    row = {"experiment": "sensitivity", "teacher": "natural", "reading": "R=5", "seed": 1, "episode": 0,
           "phase": "sweep", "task": 9899, "curriculum": "D T", "n_sources": 1, "source_steps": 30,
           "target_steps": 12, "baseline_cost": 50, "capped": False, "epsilon": 0.0}
    from curgen.results import derive

    whole = derive(pd.DataFrame([row]), SCHEMAS["curriculum"]).iloc[0]
    assert (whole["start_x"], whole["start_y"], whole["goal_x"], whole["goal_y"]) == (9, 9, 8, 9)
    assert whole["relation"] == "same" and whole["goal_reward"] == 5.0 and whole["cost"] == 42
    diagonal = gw.task_id(gw.cell(0, 0), gw.cell(9, 9))
    assert derive(pd.DataFrame([{**row, "task": diagonal, "reading": "goal-reward"}]),
                  SCHEMAS["curriculum"]).iloc[0][["relation", "goal_reward"]].tolist() == ["diagonal", 10.0]


def test_gzip_is_deterministic_and_pandas_opens_it_in_one_line(tmp_path):
    df = pd.DataFrame([ROW, {**ROW, "seed": 1}])
    write_csv(df, csv_path(tmp_path / "a", "baseline"), SCHEMA)
    write_csv(df, csv_path(tmp_path / "b", "baseline"), SCHEMA)
    a, b = (csv_path(tmp_path / d, "baseline").read_bytes() for d in "ab")
    assert a == b and a[:2] == b"\x1f\x8b" and gzip.decompress(a).decode().startswith(HEADER)
    assert len(pd.read_csv(csv_path(tmp_path / "a", "baseline"))) == 2
    pd.testing.assert_frame_equal(load(tmp_path / "a", "baseline", "baseline"), read_csv(
        csv_path(tmp_path / "b", "baseline"), SCHEMA))


@pytest.mark.parametrize(("text", "message"), [
    ("", "not a readable CSV"),
    ("reading,seed\nliteral,0\n", "do not match the stored schema"),
    (HEADER + "\n", "no rows"),
    (HEADER + "\nliteral,0,1,forty,7,False\n", "column 'steps'"),
    (HEADER + "\nliteral,0,1,40,7,maybe\n", "column 'capped'"),
    (HEADER + "\nliteral,0,1,40.5,7,False\n", "column 'steps'"),
    (HEADER + "\nliteral,0,1,40\n", "column"),
    (HEADER + "\nliteral,0,9900,40,7,False\n", "not a task id"),
    (HEADER + "\nstrict,0,1,40,7,False\n", "reading 'strict' is unknown"),
])
def test_damaged_csv(tmp_path, text, message):
    path = tmp_path / "b.csv"
    path.write_text(text)
    with pytest.raises(ResultsError, match=message) as info:
        read_csv(path, SCHEMA)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_damaged_gzip(tmp_path):
    path = csv_path(tmp_path, "baseline")
    path.write_bytes(gzip.compress(f"{HEADER}\nliteral,0,1,40,7,False\n".encode())[:-12])  # truncated
    with pytest.raises(ResultsError, match="not a readable CSV") as info:
        read_csv(path, SCHEMA)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


SENSITIVITY = SCHEMAS["sensitivity"]
SWEEP_ROW = "sensitivity,natural,R=5,0,sweep,same,25,-1,-1,,25,44329,52394,109240,0,0,0.0"
"""A fixed curriculum's sums over its 25 episodes on same-room tasks: no episode, task or curriculum of its own."""
ONLINE_ROW = "interpolation,mask-forced+time-aware,R=5,0,online,diagonal,1,7,7363,S(TL>TR) T,1,1600,4589,6363,0,0,0.02"
"""One episode of a learning teacher."""


def test_sensitivity_rows_round_trip(tmp_path):
    path = csv_path(tmp_path, "sensitivity")
    path.write_bytes(gzip.compress(f"{','.join(stored(SENSITIVITY))}\n{SWEEP_ROW}\n{ONLINE_ROW}\n".encode()))
    df = load(tmp_path, "sensitivity")
    assert list(df.columns) == list(SENSITIVITY) and df["curriculum"].tolist() == ["", "S(TL>TR) T"]
    assert df["cost"].tolist() == [44329 + 52394, 1600 + 4589] and set(df["goal_reward"]) == {5.0}
    write_csv(df, tmp_path / "again.csv.gz", SENSITIVITY)
    assert gzip.decompress((tmp_path / "again.csv.gz").read_bytes()) == gzip.decompress(path.read_bytes())


@pytest.mark.parametrize(("row", "message"), [
    (SWEEP_ROW.replace(",same,", ",sideways,"), "line 2, column 'relation': not a room relation"),
    (SWEEP_ROW.replace(",25,-1,", ",0,-1,"), "line 2, column 'episodes': fewer than 1 episode"),
    (SWEEP_ROW.replace(",25,-1,", ",2.5,-1,"), "line 2, column 'episodes': bad value"),
    (SWEEP_ROW.replace(",0,0,0.0", ",26,0,0.0"), "line 2, column 'capped': not a count of the row's episodes"),
    (SWEEP_ROW.replace(",0,0,0.0", ",0,-1,0.0"), "line 2, column 'baseline_capped': not a count"),
    (ONLINE_ROW.replace(",7363,", ",9900,"), "line 2, column 'task': not a task id"),
    (ONLINE_ROW.replace(",R=5,", ",R=x,"), "column 'reading'"),
    (SWEEP_ROW.rsplit(",", 3)[0], "column"),
])
def test_damaged_sensitivity_csv(tmp_path, row, message):
    """A damaged sensitivity.csv, whose sweep rows are sums no other column checks, is one line naming the file,
    the line and the column."""
    path = csv_path(tmp_path, "sensitivity")
    path.write_bytes(gzip.compress(f"{','.join(stored(SENSITIVITY))}\n{row}\n{ONLINE_ROW}\n".encode()))
    with pytest.raises(ResultsError, match=message) as info:
        load(tmp_path, "sensitivity")
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_row_count(tmp_path):
    write_csv(pd.DataFrame([ROW]), tmp_path / "b.csv", SCHEMA)
    with pytest.raises(ResultsError, match="1 rows, expected 2"):
        read_csv(tmp_path / "b.csv", SCHEMA, rows=2)


RESULTS_BUDGET = 25_000_000
"""Bytes the committed results/ may take: a clone stays small, so a file that stores what no reader reads (every
episode of a run whose readers take sums) shows here."""


def test_the_committed_results_fit_their_budget(repo):
    files = [p for p in (repo / "results").rglob("*") if p.is_file() and "units" not in p.relative_to(repo).parts]
    sizes = sorted(((p.stat().st_size, p.name) for p in files), reverse=True)
    assert sum(size for size, _ in sizes) <= RESULTS_BUDGET, f"results/ takes {sum(s for s, _ in sizes):,} bytes, " \
        f"over {RESULTS_BUDGET:,}; the largest: {sizes[:3]}"


def test_load_knows_each_experiments_schema(repo):
    for name in ("baseline", "search", "interpolation", "sensitivity"):
        df = load(repo / "results", name)
        assert list(df.columns) == list(SCHEMAS[EXPERIMENTS[name].schema])
        pd.testing.assert_frame_equal(df, load(repo / "results", name, EXPERIMENTS[name].schema))
    with pytest.raises(ValueError, match="kind 'nope' is unknown"):
        load(repo / "results", "baseline", "nope")


def test_load_reads_a_file_once_and_every_rewrite_again(tmp_path, monkeypatch):
    reads = []
    monkeypatch.setattr(results, "read_csv", lambda path, schema: reads.append(path) or read_csv(path, schema))
    path = csv_path(tmp_path, "baseline")
    write_csv(pd.DataFrame([ROW]), path, SCHEMA)
    first = load(tmp_path, "baseline")
    again = load(tmp_path, "baseline")
    assert len(reads) == 1 and again is not first
    pd.testing.assert_frame_equal(again, first)
    write_csv(pd.DataFrame([ROW, {**ROW, "task": 2}]), path, SCHEMA)
    assert len(load(tmp_path, "baseline")) == 2 and len(reads) == 2


def test_what_one_caller_changes_no_other_load_sees(tmp_path):
    write_csv(pd.DataFrame([ROW]), csv_path(tmp_path, "baseline"), SCHEMA)
    changed = load(tmp_path, "baseline")
    changed["steps"] = 0
    changed.loc[0, "relation"] = "diagonal"
    del changed["capped"]
    fresh = load(tmp_path, "baseline")
    assert fresh.loc[0, "steps"] == 40 and fresh.loc[0, "relation"] == "same" and "capped" in fresh


def test_load_keeps_only_its_last_files(tmp_path):
    for i in range(results._LOADED_FILES + 2):
        write_csv(pd.DataFrame([{**ROW, "task": i + 1}]), csv_path(tmp_path / str(i), "baseline"), SCHEMA)
        load(tmp_path / str(i), "baseline")
    assert len(results._LOADED) == results._LOADED_FILES
    assert not any(str(tmp_path / "0") in key[0] for key in results._LOADED)


def test_a_missing_file_is_named_and_not_remembered(tmp_path):
    with pytest.raises(results.MissingResults):
        load(tmp_path, "baseline")
    write_csv(pd.DataFrame([ROW]), csv_path(tmp_path, "baseline"), SCHEMA)
    assert len(load(tmp_path, "baseline")) == 1
