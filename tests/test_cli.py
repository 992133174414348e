"""replicate.py as a user runs it: bad flags get one line and exit code 2; a quick run writes CSVs and
figures into --out; the bytes do not depend on the number of workers."""

from __future__ import annotations

import pytest

from curgen.results import SCHEMAS, csv_path, read_csv
from tests.conftest import replicate


@pytest.mark.e2e
def test_a_bad_flag_gets_one_line_and_exit_2_from_the_process_itself(repo):
    """The one case run in a fresh interpreter, as a user runs it; every other bad flag is parsed in-process
    (`cli_error`), here and in tests/test_runner.py."""
    run = replicate(repo, "--seeds", "two")
    assert run.returncode == 2
    assert run.stdout == ""
    assert run.stderr.strip() == ("replicate.py: error: argument --seeds: 'two' is not an integer; it must be a "
                                  "positive integer up to 1,000")
    assert "Traceback" not in run.stderr


@pytest.mark.parametrize(("setting", "message"), [
    ("nope=1", "--set 'nope=1': key 'nope' is unknown: the run config has the fields seeds, "),
    ("bandit.pessimism=-1", "--set 'bandit.pessimism=-1': bandit.pessimism = -1.0 is not allowed: it must be a "
                            "number >= 0"),
    ("bandit.pessimism", "give KEY=VALUE"),
    ("policy=paper", "set the teacher with --teacher"),
])  # every other message of a key or a value: tests/test_config.py, without a process each
def test_bad_set_one_line_exit_2_nothing_written(cli_error, tmp_path, setting, message):
    out = tmp_path / "out"
    code, stdout, stderr = cli_error("--set", setting, "--quick", "--out", str(out))
    assert code == 2 and stdout == "" and not out.exists()
    assert len(stderr.strip().splitlines()) == 1 and message in stderr, stderr
    assert stderr.startswith("replicate.py: error: ")


@pytest.mark.e2e
def test_set_reaches_the_run_and_its_manifest(repo, tmp_path):
    """--set applies after --quick and the other flags; the manifest records the command and the resolved
    config, the teachers' settings included."""
    import json

    run = replicate(repo, "--only", "baseline", "--quick", "--readings", "literal", "--set", "baseline_stride=990",
                    "--set", "seeds=1", "--set", "bandit.pessimism=1", "--workers", "1", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    df = read_csv(csv_path(tmp_path / "results", "baseline"), SCHEMAS["baseline"])
    assert len(df) == 10 and set(df["seed"]) == {0} and set(df["reading"]) == {"literal"}
    entry = json.loads((tmp_path / "results" / "manifest.json").read_text())["experiments"]["baseline"]
    assert "--set baseline_stride=990" in entry["command"]
    config = entry["config"]
    assert (config["baseline_stride"], config["seeds"], config["readings"]) == (990, 1, ["literal"])
    assert config["bandit"]["pessimism"] == 1.0 and config["tscl"]["window"] == 10
    assert {"retrieval", "dqn_mc"} <= set(config)


def test_out_is_a_file(cli_error, tmp_path):
    path = tmp_path / "file"
    path.write_text("x")
    code, _, stderr = cli_error("--out", str(path), "--quick")
    assert code == 2 and "is a file" in stderr and len(stderr.splitlines()) == 1


def test_help(cli_error):
    code, stdout, _ = cli_error("--help")
    assert code == 0 and "--figures-only" in stdout


@pytest.mark.e2e
def test_quick_baseline_end_to_end(repo, tmp_path, quick_run, quick_run_log):
    """The quick run's baseline: its rows, its figure, the lines saying where they went; then its figure redrawn
    alone from the CSV, to the same bytes."""
    import shutil

    out = tmp_path / "out"
    shutil.copytree(quick_run[0], out)
    df = read_csv(csv_path(out / "results", "baseline"), SCHEMAS["baseline"])
    assert len(df) == 2 * 2 * 100  # readings x seeds x every 99th task
    png = out / "figures" / "baseline.png"
    drawn = png.read_bytes()
    assert len(drawn) > 10_000
    assert f"wrote {csv_path(quick_run[0] / 'results', 'baseline')}" in quick_run_log
    assert f"drew {quick_run[0] / 'figures' / 'baseline.png'}" in quick_run_log
    png.unlink()
    redraw = replicate(repo, "--figures-only", "--only", "baseline", "--out", str(out))
    assert redraw.returncode == 0, redraw.stderr
    assert png.read_bytes() == drawn


def csv_bytes(out) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((out / "results").glob("*.csv.gz"))}


@pytest.mark.e2e
def test_quick_end_to_end_every_experiment_and_figure(quick_run, quick_run_one_worker):
    """`--quick` runs every experiment under a minute into --out; then every CSV has its schema and every
    figure exists; `--workers 1` gives the same bytes as `--workers 2`, and `--no-figures` draws nothing."""
    from curgen.run.units import schema_of
    from curgen.studies.experiments import PAPER

    out, _ = quick_run
    for experiment in PAPER:
        df = read_csv(csv_path(out / "results", experiment), schema_of(experiment))
        assert set(df["reading"]) == {"literal", "goal-reward"} and set(df["seed"]) == {0, 1}
    pngs = {p.name for p in (out / "figures").glob("*.png")}
    assert pngs == {"baseline.png", "fig1a.png", "fig1b_literal.png", "fig1b_goal-reward.png",
                    "fig1c_literal.png", "fig1c_goal-reward.png"}
    assert csv_bytes(quick_run_one_worker) == csv_bytes(out) and len(csv_bytes(out)) == len(PAPER)
    assert not list(quick_run_one_worker.rglob("*.png"))


def test_figures_only_on_missing_csv(replicate_main, tmp_path):
    code, _, stderr = replicate_main("--figures-only", "--out", str(tmp_path))
    assert code == 2 and "file not found" in stderr and len(stderr.splitlines()) == 1


@pytest.mark.e2e
def test_a_figure_needing_another_experiments_csv_is_skipped_not_failed(repo, tmp_path, quick_run, replicate_main):
    """`--only ablation --out DIR` writes the ablation's CSV; its figures also read the main runs' CSVs, which
    are not in DIR: each skipped module gets one line saying what to run, and the exit code is 0. Redrawing
    with --figures-only still fails on the missing file, in one line, and draws them once the main runs' CSVs
    are there."""
    import shutil

    run = replicate(repo, "--quick", "--only", "ablation", "--workers", "1", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    from curgen.run.units import schema_of

    read_csv(csv_path(tmp_path / "results", "ablation"), schema_of("ablation"))
    skipped = [line for line in run.stderr.splitlines() if "did not draw" in line]
    assert len(skipped) == 2 and all("--only interpolation --out" in line for line in skipped)
    assert "Traceback" not in run.stderr
    code, _, stderr = replicate_main("--figures-only", "--only", "ablation", "--out", str(tmp_path))
    assert code == 2 and "file not found" in stderr and len(stderr.splitlines()) == 1, stderr
    for path in (quick_run[0] / "results").glob("*.csv.gz"):
        shutil.copy(path, tmp_path / "results")
    code, _, stderr = replicate_main("--figures-only", "--only", "ablation", "--out", str(tmp_path))
    assert code == 0, stderr
    pngs = {p.name for p in (tmp_path / "figures").glob("*.png")}
    drawn = {f"{prefix}_{r}.png" for prefix in ("ablation", "curriculum_map") for r in ("literal", "goal-reward")}
    assert drawn <= pngs


def test_figures_only_all_redraws_the_studies_run_apart_whose_csvs_are_there(tmp_path):
    """--all runs no study that takes --only alone (the ablation, the teachers study, the generalization curve),
    but `--figures-only --all` redraws their figures where their CSVs are in --out."""
    import replicate as script
    from curgen.studies.experiments import EXPERIMENTS

    apart = [name for name, e in EXPERIMENTS.items() if not e.in_all]
    assert {"ablation", "teachers", "generalization"} <= set(apart)
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "ablation.csv.gz").write_bytes(b"")
    every = [name for name, e in EXPERIMENTS.items() if e.in_all]
    assert script.parse_args(["--all", "--out", str(tmp_path)]).only == every
    assert script.parse_args(["--figures-only", "--all", "--out", str(tmp_path)]).only == [*every, "ablation"]


@pytest.mark.e2e
def test_quick_all_runs_the_studies_too(repo, tmp_path, quick_run):
    """`--quick --all` runs every study too, reusing the paper's experiments' units of a `--quick` run in the same
    --out. That a unit's bytes do not depend on the process it ran in, the runner's and not a study's property, is
    `test_quick_end_to_end_every_experiment_and_figure`'s, whose experiments include the DQN teacher's."""
    import shutil

    from curgen.config import QUICK
    from curgen.run.units import plan, schema_of
    from curgen.studies.experiments import EXPERIMENTS, PAPER

    every = [name for name, e in EXPERIMENTS.items() if e.in_all]
    out = tmp_path / "all"
    shutil.copytree(quick_run[0], out)
    run = replicate(repo, "--quick", "--all", "--workers", "1", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert f"{len(plan(QUICK, PAPER))} of {len(plan(QUICK, every))} units already complete" in run.stderr
    assert len(csv_bytes(out)) == len(every)
    assert not {"ablation", "teachers", "generalization"} & set(every)  # each its own --only study
    for experiment in every:
        read_csv(csv_path(out / "results", experiment), schema_of(experiment))
    pngs = {p.name for p in (out / "figures").glob("*.png")}
    assert {"zero_shot.png", "long_run.png", "sensitivity.png"} <= pngs
    assert not any(name.startswith(("ablation", "curriculum_map")) for name in pngs)


def test_the_run_line_names_the_seeds_its_units_run():
    """The teachers study runs seeds from 10 on: the line a run opens with names its units' seeds, not 0..N-1,
    in the words paper.md uses (tests/test_generalization.py reads such a line from a run)."""
    from curgen.analysis.labels import seeds_text

    assert seeds_text([0, 1, 2, 10, 11, 13]) == "0..2, 10, 11, 13"
    assert seeds_text(range(10, 20)) == "10..19" and seeds_text([10]) == "10"


def _tree_bytes(folder) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.e2e
def test_a_run_without_out_leaves_the_committed_results_and_figures_as_they_are(repo, tmp_path, quick_run):
    """README's first command, `python replicate.py` (here with --quick), in a copy of the repo: its CSVs and
    figures go to replication/, and the committed results/ and figures/ keep every byte. A run that replaced
    them would, on another CPU type, give the teacher's CSVs other bits, and the second command's tests of
    paper.md against results/ would fail. The copy's units come from the suite's quick run, so only the CSVs are
    assembled and the figures drawn."""
    import shutil

    copy = tmp_path / "clone"
    ignore = shutil.ignore_patterns("__pycache__", "units")
    for folder in ("curgen", "figures", "results"):
        shutil.copytree(repo / folder, copy / folder, ignore=ignore)
    shutil.copy(repo / "replicate.py", copy)
    shutil.copytree(quick_run[0] / "results" / "units", copy / "replication" / "results" / "units")
    committed = {folder: _tree_bytes(copy / folder) for folder in ("results", "figures")}
    run = replicate(copy, "--quick")
    assert run.returncode == 0, run.stderr
    assert "units already complete" in run.stderr
    assert {folder: _tree_bytes(copy / folder) for folder in ("results", "figures")} == committed
    out = copy / "replication"
    assert f"wrote {csv_path(out / 'results', 'interpolation')}" in run.stderr
    assert csv_bytes(out) == csv_bytes(quick_run[0])
    drawn = {p.name for p in (quick_run[0] / "figures").glob("*.png")}
    assert drawn and {p.name for p in (out / "figures").glob("*.png")} == drawn
    assert f"this run is in {out} (results/, figures/); the committed results/ and figures/ are as they were" in (
        run.stderr)
    assert "--quick's budget is too small to compare" in run.stderr and run.stdout == ""


def test_the_default_out_is_a_folder_of_its_own_that_git_ignores(repo, tmp_path, monkeypatch):
    """Without --out a run writes replication/ in the repo, which git ignores; the committed results/ and
    figures/ are written by `--out .` from the repo's root alone."""
    import replicate as script

    assert script.DEFAULT_OUT == repo / "replication"
    assert "replication/" in (repo / ".gitignore").read_text().splitlines()
    monkeypatch.setattr(script, "DEFAULT_OUT", tmp_path / "replication")  # parsing makes its folders
    assert script.parse_args(["--quick"]).out == tmp_path / "replication"
    assert (tmp_path / "replication" / "results").is_dir()


def _claims_run(out):
    """What `_beside_the_committed` reads of a run's flags: a default run's, into ``out``."""
    import argparse

    return argparse.Namespace(out=out, only=["baseline", "natural", "interpolation", "extrapolation"], quick=False,
                              teacher=None, settings=[])


def test_a_run_of_the_claims_ends_with_them_beside_the_committed_ones(repo, tmp_path, capsys):
    """A run into a folder of its own ends with its claims set beside the committed run's
    (curgen.report.compare), here the AMD EPYC run kept in results/epyc: the table on stdout, one line saying
    they agree on stderr."""
    import replicate as script

    script._beside_the_committed(_claims_run(tmp_path), repo / "results" / "epyc")
    out, err = capsys.readouterr()
    assert out.splitlines()[0].startswith("| claim | reading | measure | committed results/ [95% CI] | this run")
    assert "8 of 8 measures agree" in out
    assert "the claims of this run agree with the committed run's" in err


def test_claims_that_cannot_be_compared_get_one_line_and_the_run_stands(repo, tmp_path, capsys):
    """A run whose episodes differ from the committed run's, or that runs another teacher, says in one line why
    its claims are not compared; `--out .` (the repo itself) says it wrote the committed files."""
    import replicate as script
    from tests import helpers

    results = tmp_path / "results"
    helpers.write(results, "interpolation", helpers.run("interpolation", "paper", "literal", 0, [5, 4]))
    helpers.write(results, "extrapolation", helpers.extrapolation_run("extrapolation", "paper", "literal", 0, 4))
    script._beside_the_committed(_claims_run(tmp_path), results)
    out, err = capsys.readouterr()
    assert out == "" and "its claims are not set beside the committed run's: " in err
    assert "compare runs of the same length" in err
    run = _claims_run(tmp_path)
    run.teacher = "tscl"
    script._beside_the_committed(run, results)
    assert "--teacher runs another teacher" in capsys.readouterr().err
    run = _claims_run(repo)
    script._beside_the_committed(run, results)
    out, err = capsys.readouterr()
    assert out == "" and err.strip() == ("replicate.py: wrote the committed results/ and figures/ "
                                         "(`git diff --stat` shows what changed)")
