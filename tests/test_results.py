"""Results I/O: atomic writes, and damaged CSVs reported in one line instead of read as data."""

from __future__ import annotations

import pandas as pd
import pytest

from curgen.results import SCHEMAS, ResultsError, read_csv, write_csv

SCHEMA = SCHEMAS["baseline"]
ROW = {"reading": "literal", "goal_reward": 0.0, "seed": 0, "task": 1, "start_x": 0, "start_y": 0,
       "goal_x": 2, "goal_y": 0, "relation": "same", "steps": 40, "episodes": 7, "capped": False}


def test_round_trip(tmp_path):
    df = pd.DataFrame([ROW, {**ROW, "task": 2, "capped": True}])
    write_csv(df, tmp_path / "b.csv", SCHEMA)
    back = read_csv(tmp_path / "b.csv", SCHEMA, rows=2)
    pd.testing.assert_frame_equal(back, df.astype(back.dtypes.to_dict()))
    assert not list(tmp_path.glob(".*tmp"))


@pytest.mark.parametrize(("text", "message"), [
    ("", "not a readable CSV"),
    ("reading,seed\nliteral,0\n", "do not match the schema"),
    (",".join(SCHEMA) + "\n", "no rows"),
    (",".join(SCHEMA) + "\nliteral,0.0,0,1,0,0,2,0,same,forty,7,False\n", "column 'steps'"),
    (",".join(SCHEMA) + "\nliteral,0.0,0,1,0,0,2,0,same,40,7,maybe\n", "column 'capped'"),
    (",".join(SCHEMA) + "\nliteral,0.0,0,1,0,0,2,0,same,40.5,7,False\n", "column 'steps'"),
    (",".join(SCHEMA) + "\nliteral,0.0,0,1,0,0,2,0,same,40\n", "column"),
])
def test_damaged_csv(tmp_path, text, message):
    path = tmp_path / "b.csv"
    path.write_text(text)
    with pytest.raises(ResultsError, match=message) as info:
        read_csv(path, SCHEMA)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_row_count(tmp_path):
    write_csv(pd.DataFrame([ROW]), tmp_path / "b.csv", SCHEMA)
    with pytest.raises(ResultsError, match="1 rows, expected 2"):
        read_csv(tmp_path / "b.csv", SCHEMA, rows=2)
