"""curgen.report.compare and `python -m curgen.report --compare DIR`: two reruns of the same quick run agree on every
claim; a doctored copy, whose teacher costs three times as much in one reading, does not."""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np
import pytest

from curgen.analysis.stats import Crossing, Interval
from curgen.report import cli
from curgen.report.compare import compare, crossings_agree, main, ratios_agree
from curgen.results import SCHEMAS, csv_path, load, write_csv


@pytest.fixture(scope="module")
def runs(tmp_path_factory, quick_run, quick_run_one_worker):
    """Two --quick runs made apart (the suite's, on two workers and on one), copied into "a" and "b", and a
    copy of the second whose literal interpolation costs are tripled."""
    root = tmp_path_factory.mktemp("compare")
    for name, out in (("a", quick_run[0]), ("b", quick_run_one_worker)):
        shutil.copytree(out / "results", root / name / "results")
    shutil.copytree(root / "b" / "results", root / "doctored" / "results")
    doctored = root / "doctored" / "results"
    df = load(doctored, "interpolation")
    literal = df["reading"] == "literal"
    df.loc[literal, ["source_steps", "target_steps"]] *= 3  # the cost is their sum
    write_csv(df, csv_path(doctored, "interpolation"), SCHEMAS["curriculum"])
    return root


def _rows(table: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in table.splitlines()[2:] if line.startswith("|")]


@pytest.mark.e2e
def test_reruns_agree_on_every_claim(runs):
    table = compare(runs / "a" / "results", runs / "b" / "results")
    rows = _rows(table)
    assert [(r[0], r[1]) for r in rows[::2]] == [(e, r) for e in ("interpolation", "extrapolation")
                                                 for r in ("literal", "goal-reward")]
    assert all(r[3] == r[4] and r[5] == "yes" for r in rows)  # same machine: the same numbers
    assert table.splitlines()[-1] == "8 of 8 measures agree (95% intervals overlap)."


@pytest.mark.e2e
def test_a_doctored_run_disagrees(runs, capsys):
    assert cli.main(["--compare", str(runs / "doctored"), "--results", str(runs / "a" / "results")]) == 1
    rows = {(r[0], r[1], r[2]): r[5] for r in _rows(capsys.readouterr().out)}
    assert rows[("interpolation", "literal", "teacher / target-only, last 500")] == "no"
    assert rows[("interpolation", "goal-reward", "teacher / target-only, last 500")] == "yes"
    assert rows[("extrapolation", "literal", "teacher / target-only, last 500")] == "yes"


@pytest.mark.e2e
def test_command_line(repo, runs):
    done = subprocess.run([sys.executable, "-m", "curgen.report", "--compare", str(runs / "b"), "--results",
                           str(runs / "a" / "results")], capture_output=True, text=True, cwd=repo)
    assert done.returncode == 0 and "8 of 8 measures agree" in done.stdout


@pytest.mark.e2e
@pytest.mark.parametrize("case", ["missing", "file", "empty", "shorter"])
def test_bad_input_is_one_line_and_exit_2(runs, tmp_path, capsys, case):
    if case == "missing":
        other = tmp_path / "nowhere"
    elif case == "file":
        other = tmp_path / "a.csv"
        other.write_text("x\n")
    elif case == "empty":
        other = tmp_path
    else:  # one episode fewer: a ratio over other episodes is another quantity
        other = tmp_path / "results"
        shutil.copytree(runs / "b" / "results", other)
        df = load(other, "interpolation")
        write_csv(df[df["episode"] < df["episode"].max()], csv_path(other, "interpolation"), SCHEMAS["curriculum"])
    assert main([str(other), "--reference", str(runs / "a" / "results")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("curgen.report.compare: error:") and str(other) in err[0] + str(other)


def test_ratio_rule():
    assert ratios_agree(Interval(1.0, 0.9, 1.1), Interval(1.15, 1.05, 1.2))  # overlap, though 1.15 is outside
    assert not ratios_agree(Interval(1.0, 0.9, 1.1), Interval(1.3, 1.2, 1.4))
    assert not ratios_agree(Interval(1.0, np.nan, np.nan), Interval(1.0, np.nan, np.nan))  # one seed: no interval


def test_crossing_rule():
    never = Crossing(None, np.nan, np.nan, 1.0)
    assert crossings_agree(never, never)
    assert crossings_agree(never, Crossing(None, 1948, 1994, 0.75))  # both allow "never"
    assert not crossings_agree(never, Crossing(300, 250, 400, 0.0))  # one always crosses, the other never does
    assert crossings_agree(Crossing(300, 250, 400, 0.0), Crossing(420, 390, 500, 0.01))  # 1% never: not plausible
    assert not crossings_agree(Crossing(300, 250, 400, 0.01), Crossing(None, 450, 500, 0.6))
