"""A teacher of one's own beside the committed teachers study, without rerunning it (`curgen.analysis.added`,
``python -m curgen.report teachers --add DIR``, ``python -m figures.teachers --add DIR``): its rows must pair with
the study's natural curriculum or be refused in one line, it is one more row judged by the rules of every other,
and what its author declares it is handed reaches the table through the run's manifest."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from curgen import teachers
from curgen.analysis import added as adding
from curgen.config import RunConfig
from curgen.report import blocks, cli, tables
from curgen.results import SCHEMAS, csv_path, load, write_csv
from curgen.run import provenance
from curgen.run.units import plan
from figures import style
from figures import teachers as figure
from tests.helpers import few, rows, write
from tests.test_teachers_report import teacher_rows

MINE = "my-teacher"
"""The stand-in's label: the committed study's tscl rows under a name of their own."""


def add(folder, frame, handed=None):
    """Write ``frame`` as folder/teachers.csv.gz, and with ``handed`` (label -> list of priors or None) a manifest
    whose teachers entry records it, as a run writes it (`curgen.run.provenance.write_manifest`)."""
    write_csv(frame, csv_path(folder, "teachers"), SCHEMAS["curriculum"])
    if handed is not None:
        (folder / "manifest.json").write_text(json.dumps({"experiments": {"teachers": {"handed": handed}}}))
    return folder


# --- on the committed study: the stand-in is the study's own tscl rows, relabelled ---

@pytest.fixture(scope="module")
def study(repo):
    return load(repo / "results", "teachers")


@pytest.fixture(scope="module")
def stand_in(study):
    """The committed tscl rows as a run of one's own teacher writes them: every test, reading and seed."""
    return study[study["teacher"] == "tscl"].assign(teacher=MINE).reset_index(drop=True)


@pytest.fixture(scope="module")
def run_dir(stand_in, tmp_path_factory):
    folder = tmp_path_factory.mktemp("my-run") / "results"
    folder.mkdir()
    return add(folder, stand_in)


def test_the_merged_table_is_the_committed_block_and_one_row_more_judged_as_the_others(repo, run_dir, capsys):
    assert cli.main(["teachers", "--add", str(run_dir)]) == 0
    table, footer = capsys.readouterr().out.split("\n\n<sub>")
    assert footer == f"`python -m curgen.report teachers --add {run_dir}`</sub>\n\n"
    committed = blocks.blocks((repo / "paper.md").read_text())["teachers"].split("\n\n<sub>")[0].splitlines()
    merged = table.splitlines()
    assert [line for line in merged if f"| {MINE} |" not in line] == committed
    mine = [line for line in merged if f"| {MINE} |" in line]
    tscl = [line for line in committed if "| tscl |" in line]
    assert len(mine) == len(tscl) == 6  # two readings, three tests
    # Its rows are tscl's: the same numbers, verdicts, shares and marks by the same rules; what it is handed, its
    # author did not say.
    assert mine == [line.replace("| tscl | nothing |", f"| {MINE} | not stated |") for line in tscl]
    assert f"| goal-reward | zero-shot | {MINE} | not stated | 10 |" in table
    # One more row after the study's, the natural curriculum's included, in each (reading, test).
    for line in mine:
        at = merged.index(line)
        assert "| natural |" in merged[at - 1] and line.split("|")[1:3] == merged[at - 1].split("|")[1:3]


def first_row(frame, experiment="extrapolation", reading="goal-reward", seed=10):
    return frame.index[(frame["experiment"] == experiment) & (frame["reading"] == reading)
                       & (frame["seed"] == seed)][0]


def shifted(frame, column, by):
    frame = frame.copy()
    frame.loc[first_row(frame), column] += by
    return frame


@pytest.mark.parametrize(("change", "words"), [
    (lambda f: f[f["experiment"] != "zero-shot"], "experiments ['interpolation', 'extrapolation'] against"),
    (lambda f: f[f["reading"] == "literal"], "readings ['literal'] against ['literal', 'goal-reward']"),
    (lambda f: f[f["seed"] != 19], "seeds 10..18 against 10..19 (interpolation, literal)"),
    (lambda f: f.drop(index=first_row(f)), "episodes "),
    (lambda f: pd.concat([f, f.loc[[first_row(f)]]]), "appears 2 times over (extrapolation, goal-reward, seed 10)"),
    (lambda f: shifted(f, "task", 1), "task differs on 1 of "),
    (lambda f: shifted(f, "baseline_cost", 1), "baseline_cost differs on 1 of "),
    (lambda f: f.assign(phase=f["phase"].replace({"test": "train"})), "phase differs on "),
])
def test_rows_that_do_not_pair_with_the_natural_curriculum_say_what_differs(study, stand_in, change, words):
    error = adding.pairing_error(study[study["teacher"] == "natural"], change(stand_in))
    assert error is not None and words in error and "\n" not in error, error


def test_the_stand_in_pairs(study, stand_in):
    assert adding.pairing_error(study[study["teacher"] == "natural"], stand_in) is None


@pytest.mark.parametrize(("label", "words"), [
    ("tscl", "teacher 'tscl' is a built-in teacher's label"),
    ("natural", "teacher 'natural' is a built-in teacher's label"),
])
def test_a_label_of_the_study_is_refused_in_one_line_and_exit_2(repo, stand_in, tmp_path, capsys, label, words):
    add(tmp_path, stand_in.assign(teacher=label))
    assert cli.main(["teachers", "--add", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.startswith("curgen.report: error: ") and words in captured.err
    assert captured.err.count("\n") == 1


def test_unpaired_rows_are_one_line_and_exit_2(repo, stand_in, tmp_path, capsys):
    add(tmp_path, stand_in[stand_in["seed"] != 19])
    assert cli.main(["teachers", "--add", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == (f"curgen.report: error: {csv_path(tmp_path, 'teachers')}: teacher '{MINE}' does not pair with "
                   "the teachers study's natural curriculum in "
                   f"{csv_path(repo / 'results', 'teachers')}: seeds 10..18 against 10..19 "
                   "(interpolation, literal)\n")


def exit_code(argv) -> int:
    """`python -m curgen.report`'s exit code for ``argv``, whether it returns it or exits with it."""
    try:
        return cli.main(argv)
    except SystemExit as exit_:
        return exit_.code


@pytest.mark.parametrize("argv", [
    ["claims", "--add", "DIR"],  # a block that takes no added teacher
    ["--add", "DIR", "--write", "paper.md"],  # paper.md holds the committed study alone
    ["--add", "DIR", "--compare", "DIR"],
    ["teachers", "--add", "DIR/no-such-folder"],  # no teachers.csv.gz there
])
def test_add_where_it_does_not_apply_is_one_line_and_exit_2(tmp_path, capsys, argv):
    assert exit_code([a.replace("DIR", str(tmp_path)) for a in argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.startswith("curgen.report: error: ")
    assert captured.err.count("\n") == 1


def test_the_help_says_how_to_add_a_teacher_and_draw_it(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "--add DIR" in help_text and "python -m figures.teachers --add DIR" in help_text
    with pytest.raises(SystemExit):
        figure.cli(["--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "--add DIR" in help_text and "python -m curgen.report teachers --add DIR" in help_text


# --- on a small study whose answers are known by hand (tests/test_teachers_report.py's) ---

@pytest.fixture
def small(tmp_path):
    """The teachers study on seeds 10 and 11: tscl 80 and 70, natural 90, over baselines of 100; and a folder of
    one's own teacher on the same seeds, 60."""
    results = tmp_path / "results"
    write(results, "teachers", *(frame for seed, cost in ((10, 80), (11, 70)) for frame in
                                 (*teacher_rows("tscl", seed, cost), *teacher_rows("natural", seed, 90, frozen=False))))
    mine = tmp_path / "my-run" / "results"
    write(mine, "teachers", *(frame for seed in (10, 11) for frame in teacher_rows(MINE, seed, 60, frozen=False)))
    return results, mine


@pytest.mark.parametrize(("handed", "cell"), [
    (None, "not stated"),  # no manifest: a run that records nothing
    ({MINE: None}, "not stated"),  # the author did not say
    ({MINE: []}, "nothing"),  # declared blind
    ({MINE: ["symmetry", "map"]}, "symmetry + map"),
])
def test_what_the_author_declares_reaches_the_table_and_undeclared_is_never_blind(small, handed, cell):
    results, mine = small
    if handed is not None:
        (mine / "manifest.json").write_text(json.dumps({"experiments": {"teachers": {"handed": handed}}}))
    got = {(r[1], r[2]): r[3:9] for r in rows(tables.teachers_table(results, mine))}
    assert got[("interpolation", MINE)] == [cell, "2", "0 [0, 0]", "0.600 [0.600, 0.600]", few("holds"),
                                            f"0.667 [0.667, 0.667], 2 of 2 seeds: {few('cheaper')}"]
    assert got[("interpolation", "tscl")][0] == "nothing" and got[("interpolation", "natural")][0] == "design"
    study = adding.joined(results, mine)
    assert study.added == (MINE,)
    assert (tables.ROSTER._replace(handed=study.handed).blind(study.rows["teacher"]) == ["tscl"]
            + ([MINE] if cell == "nothing" else []))


def test_the_manifest_speaks_for_a_built_in_teacher_and_the_catalog_where_it_is_silent(tmp_path):
    (tmp_path / "manifest.json").write_text(json.dumps({"experiments": {"teachers": {"handed": {"tscl": ["model"]}},
                                                                        "natural": {}}}))
    assert adding.priors(tmp_path, "teachers", ["tscl", "natural", MINE]) == {"tscl": ("model",),
                                                                             "natural": ("design",), MINE: None}
    (tmp_path / "manifest.json").write_text(json.dumps({"experiments": {"teachers": {"handed": {MINE: ["doors"]}}}}))
    with pytest.raises(ValueError, match="not a list of the priors"):
        adding.priors(tmp_path, "teachers", [MINE])


def test_the_figure_draws_the_added_teacher_in_a_spare_colour(small, tmp_path):
    results, mine = small
    paths = figure.main(results, mine.parent / "figures", added=mine)
    assert [p.relative_to(tmp_path) for p in paths] == [mine.parent.relative_to(tmp_path) / "figures"
                                                        / "teachers_literal.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert paths[0].read_bytes() != figure.main(results, tmp_path / "alone")[0].read_bytes()
    df = adding.joined(results, mine).rows
    curve_axes, dot_ax = figure.plot(df[df["reading"] == "literal"])
    assert [ax.get_title(loc="left") for ax in curve_axes[:, 0]] == ["tscl", MINE]
    assert style.color(MINE) in style.SPARE_COLORS
    assert [line.get_color() for line in curve_axes[1, 0].get_lines() if len(line.get_xdata()) > 2] == [
        style.color(MINE), style.color("natural")]  # its curve, beside the natural curriculum's
    assert [t.get_text() for t in dot_ax.get_xticklabels()] == ["tscl", "natural", MINE]
    style.plt.close("all")


def test_the_figure_command_draws_into_the_runs_figures_and_refuses_unpaired_rows(small, capsys):
    results, mine = small
    assert figure.cli([str(results), "--add", str(mine)]) == 0
    assert (mine.parent / "figures" / "teachers_literal.png").exists()
    write(mine, "teachers", *(frame for frame in teacher_rows(MINE, 10, 60, frozen=False)))
    with pytest.raises(SystemExit) as exit_:
        figure.cli([str(results), "--add", str(mine)])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.startswith("figures.teachers: error: ") and err.count("\n") == 1
    assert "seeds 10 against 10, 11" in err


@pytest.mark.parametrize("argv", [[], ["--unknown"]], ids=["no-figures-folder", "unknown-flag"])
def test_the_figure_command_refuses_bad_arguments_in_one_line(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        figure.cli(argv)
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.startswith("figures.teachers: error: ") and err.count("\n") == 1


# --- what the author declares, checked when loaded and recorded by the run ---

def teacher_file(folder, handed_line: str = ""):
    path = folder / "mine.py"
    path.write_text("from curgen.teachers.fixed import natural\n\n\ndef mine(config, planned_episodes, seed):\n"
                    "    return natural(config, planned_episodes, seed)\n" + handed_line)
    return path


@pytest.mark.parametrize("line", ['mine.handed = ("symmetry", "doors")\n', 'mine.handed = "symmetry"\n',
                                  'mine.handed = ["map"]\n'])
def test_a_declaration_outside_the_priors_is_refused_when_loaded(tmp_path, line):
    with pytest.raises(ValueError, match=r"mine.handed = .* is not a tuple of the priors") as error:
        teachers.load(f"{teacher_file(tmp_path, line)}:mine")
    assert "\n" not in str(error.value)


@pytest.mark.parametrize(("line", "recorded"), [("", None), ("mine.handed = ()\n", []),
                                                ('mine.handed = ("map", "symmetry")\n', ["symmetry", "map"])])
def test_the_manifest_records_what_each_teacher_is_handed(tmp_path, line, recorded):
    spec = f"{teacher_file(tmp_path, line)}:mine"
    assert provenance.handed("interpolation", RunConfig(policy=spec)) == {"mine": recorded}
    assert provenance.handed("zero-shot", RunConfig()) == {"paper": [], "mask-forced": [], "random": [],
                                                            "natural": ["design"]}


def test_write_manifest_stores_the_handed_map_per_experiment(tmp_path):
    config = RunConfig()
    units = plan(config, ["natural"])
    provenance.write_manifest(tmp_path, config, units, provenance.RunSummary(), ["--only", "natural"], "local")
    entry = json.loads((tmp_path / "manifest.json").read_text())["experiments"]["natural"]
    assert entry["handed"] == {"natural": ["design"]}
    assert adding.priors(tmp_path, "natural", ["natural"]) == {"natural": ("design",)}


def test_no_added_teacher_leaves_the_study_as_it_is(small):
    results, _ = small
    study = adding.joined(results)
    assert study.added == () and set(study.rows["teacher"]) == {"tscl", "natural"}
    assert np.array_equal(study.rows["cost"], load(results, "teachers")["cost"])
