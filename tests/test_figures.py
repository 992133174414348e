"""Figure modules: the curve arithmetic by hand, PNGs drawn from small synthetic CSVs, damaged CSVs reported, no
figure module importing the experiments, each module reading the CSVs it declares, and the figures a run draws."""

from __future__ import annotations

import ast
import gzip
import importlib
import inspect
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path
from unittest import mock

import numpy as np
import pandas as pd
import pytest

import curgen.results
from curgen.analysis import curves, labels, selection
from curgen.analysis.selection import paired_ratio
from curgen.results import SCHEMAS, ResultsError, csv_path, write_csv
from curgen.studies.experiments import EXPERIMENTS, sensitivity_rows
from figures import (
    DRAWN_BY,
    ablation,
    drawn_by,
    fig1a,
    fig1b,
    fig1c,
    for_experiments,
    long_run,
    sensitivity,
    style,
    zero_shot,
)

MODULES = tuple(sorted(p.stem for p in (Path(__file__).parents[1] / "figures").glob("*.py") if p.stem != "__init__"))
"""Every module of figures/."""
HELPERS = ("style",)
"""Modules of figures/ that draw no figure of their own."""
# Modules that run (or build) experiments: a figure must be redrawable from committed CSVs alone.
RUNNING = ("curgen.studies.experiments", "curgen.cmdp", "curgen.teachers", "curgen.world.student",
           "curgen.run.runner", "torch")


def curriculum_frame(experiment: str, n_seeds: int = 3, n_episodes: int = 30, n_train: int | None = None):
    """A synthetic curriculum CSV frame: both readings, ``n_seeds`` seeds, ``n_episodes`` episodes each; with
    ``n_train``, episodes from n_train on are the test phase."""
    rng = np.random.default_rng(0)
    rows = []
    for reading, goal_reward in (("literal", 0.0), ("goal-reward", 10.0)):
        for seed in range(n_seeds):
            for episode in range(n_episodes):
                phase = "online" if n_train is None else ("train" if episode < n_train else "test")
                baseline = int(rng.integers(2000, 6000))
                cost = int(baseline * (1.5 - episode / n_episodes) + rng.integers(0, 500))
                rows.append({"experiment": experiment, "teacher": "paper", "reading": reading,
                             "goal_reward": goal_reward, "seed": seed,
                             "episode": episode, "phase": phase, "task": episode * 7, "start_x": 1, "start_y": 1,
                             "goal_x": 8, "goal_y": 7, "relation": "diagonal", "curriculum": "S(TL>TR) D T",
                             "n_sources": 2, "source_steps": cost // 3, "target_steps": cost - cost // 3,
                             "cost": cost, "baseline_cost": baseline, "capped": False, "epsilon": 0.02})
    return pd.DataFrame(rows)


@pytest.fixture
def interpolation_csv(tmp_path) -> Path:
    path = csv_path(tmp_path / "results", "interpolation")
    write_csv(curriculum_frame("interpolation"), path, SCHEMAS["curriculum"])
    return path


@pytest.fixture
def extrapolation_csv(tmp_path) -> Path:
    path = csv_path(tmp_path / "results", "extrapolation")
    write_csv(curriculum_frame("extrapolation", n_train=12), path, SCHEMAS["curriculum"])
    return path


def test_fig1c_boundary_is_the_first_test_episode():
    df = curriculum_frame("extrapolation", n_seeds=2, n_episodes=20, n_train=7)
    assert fig1c.phase_boundary(df) == 7
    assert fig1c.phase_boundary(df[df["phase"] == "train"]) is None
    shuffled = df.sample(frac=1.0, random_state=0)
    assert fig1c.phase_boundary(shuffled) == 7


def _assert_pngs(paths, expected):
    assert [p.name for p in paths] == expected
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size > 10_000


def test_fig1b_main_draws_one_png_per_reading(interpolation_csv, tmp_path):
    paths = fig1b.main(interpolation_csv.parent, tmp_path / "figures")
    _assert_pngs(paths, ["fig1b_literal.png", "fig1b_goal-reward.png"])


def test_fig1c_main_draws_one_png_per_reading(extrapolation_csv, tmp_path):
    paths = fig1c.main(extrapolation_csv.parent, tmp_path / "figures")
    _assert_pngs(paths, ["fig1c_literal.png", "fig1c_goal-reward.png"])


def test_fig1a_main_ignores_the_results(tmp_path):
    paths = fig1a.main(tmp_path / "does-not-exist", tmp_path / "figures")
    _assert_pngs(paths, ["fig1a.png"])


def test_figures_redraw_to_identical_bytes(extrapolation_csv, tmp_path):
    first = [p.read_bytes() for p in fig1c.main(extrapolation_csv.parent, tmp_path / "a")]
    second = [p.read_bytes() for p in fig1c.main(extrapolation_csv.parent, tmp_path / "b")]
    assert first == second


def test_fig1a_walls_leave_one_gap_per_door():
    segments = fig1a.wall_segments()
    # Two inner lines of length 10, each cut by two one-cell doors: 2 * (10 - 2) cells of wall.
    assert sum(abs(x1 - x0) + abs(y1 - y0) for (x0, y0), (x1, y1) in segments) == 16
    assert len(segments) == 6


def test_plot_wants_one_reading():
    df = curriculum_frame("interpolation", n_seeds=2, n_episodes=10)
    with pytest.raises(ValueError, match="one reading"):
        fig1b.plot(df)


@pytest.mark.parametrize(("module", "experiment"), [(fig1b, "interpolation"), (fig1c, "extrapolation")])
def test_damaged_csv_raises_results_error(module, experiment, interpolation_csv, tmp_path):
    lines = gzip.decompress(interpolation_csv.read_bytes()).decode().splitlines()
    damaged = csv_path(tmp_path / "damaged", experiment)
    damaged.parent.mkdir()
    damaged.write_bytes(gzip.compress(("\n".join([lines[0], lines[1].replace(",False,", ",maybe,"), *lines[2:]])
                                       + "\n").encode()))
    with pytest.raises(ResultsError, match="column 'capped'"):
        module.main(damaged.parent, tmp_path / "figures")
    truncated = csv_path(tmp_path / "truncated", experiment)
    truncated.parent.mkdir()
    truncated.write_bytes(gzip.compress((lines[0].rsplit(",", 1)[0] + "\n" + "\n".join(lines[1:3]) + "\n").encode()))
    with pytest.raises(ResultsError, match="do not match the stored schema"):
        module.main(truncated.parent, tmp_path / "figures")
    with pytest.raises(ResultsError, match="file not found"):
        module.main(tmp_path / "missing", tmp_path / "figures")


def test_figure_modules_import_no_experiment_code(repo):
    for name in MODULES:
        tree = ast.parse((repo / "figures" / f"{name}.py").read_text())
        imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
        imported |= {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module}
        assert not [m for m in imported if m.startswith(RUNNING)], (name, imported)
    code = (f"import sys; sys.path.insert(0, {str(repo)!r}); "
            + "; ".join(f"import figures.{name}" for name in MODULES)
            + f"; print([m for m in sys.modules if m.startswith({RUNNING!r})])")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=repo, check=True)
    assert run.stdout.strip() == "[]", run.stdout + run.stderr


def test_every_figure_module_is_drawn_by_one_experiment():
    assert sorted(DRAWN_BY) == sorted(set(MODULES) - set(HELPERS))
    assert {by for name in DRAWN_BY for by in drawn_by(name)} <= set(EXPERIMENTS)
    # The headline is redrawn by the frozen tests' runs, each an experiment it reads; the paper's experiments
    # alone lack the zero-shot CSV it needs.
    assert set(drawn_by("headline")) == {"zero-shot", "teachers"}
    assert set(drawn_by("headline")) <= set(importlib.import_module("figures.headline").READS)
    assert drawn_by("fig1b") == ("interpolation",)


def test_a_run_draws_its_experiments_figures_in_order():
    assert for_experiments(EXPERIMENTS) == ["baseline", "fig1a", "fig1b", "fig1c", "zero_shot", "headline",
                                            "ablation", "curriculum_map", "long_run", "sensitivity", "teachers",
                                            "search", "representation", "generalization"]
    # The order is the run's, each figure once, where it is first drawn; an experiment that draws nothing adds
    # nothing.
    assert for_experiments(["ablation", "natural", "interpolation", "ablation"]) == ["ablation", "curriculum_map",
                                                                                     "fig1a", "fig1b"]
    assert for_experiments(["zero-shot"]) == ["zero_shot", "headline"]
    assert for_experiments(["teachers"]) == ["teachers", "headline"]
    assert for_experiments(["random"]) == []


def test_each_figure_reads_the_csvs_it_declares(repo, monkeypatch, tmp_path):
    """Every figure's main, on the committed results (which hold every CSV, so the optional ones are read too;
    a study's CSV that is not committed yet is a tiny run's), reads the experiments of its READS, in run order.
    Drawing is replaced by a mock: the reads are the point."""
    from tests.test_generalization import SEED, TINY

    results = tmp_path / "results"
    results.mkdir()
    for path in (repo / "results").glob("*.csv.gz"):
        (results / path.name).symlink_to(path)
    if not csv_path(results, "generalization").exists():
        write_csv(EXPERIMENTS["generalization"].run(replace(TINY, generalization_lengths=(1,)), "goal-reward", SEED),
                  csv_path(results, "generalization"), SCHEMAS["generalization"])
    real_key, real_read = curgen.results.file_key, selection.read_csv
    seen: list[str] = []

    def recording_key(path):
        """Every `load` asks for its file's key, whether it parses the file or remembers it."""
        seen.append(Path(path).name.removesuffix(".csv.gz"))
        return real_key(path)

    def recording(path, *args, **kwargs):
        seen.append(Path(path).name.removesuffix(".csv.gz"))
        return real_read(path, *args, **kwargs)

    # Import every module before patching figures.style: a module first imported under the patch would bind the
    # patched save for good, and monkeypatch would restore it to that.
    modules = {name: importlib.import_module(f"figures.{name}") for name in DRAWN_BY}
    monkeypatch.setattr(curgen.results, "file_key", recording_key)
    monkeypatch.setattr(selection, "read_csv", recording)  # `selection.companions`' reads
    monkeypatch.setattr(style, "save", lambda fig, path: [Path(path)])
    order = list(EXPERIMENTS)
    for name, module in modules.items():
        monkeypatch.setattr(module, "plot", mock.MagicMock())
        if hasattr(module, "save"):
            monkeypatch.setattr(module, "save", lambda fig, path: [Path(path)])
        seen.clear()
        module.main(results, tmp_path)
        assert list(module.READS) == sorted(set(seen), key=order.index), name
    style.plt.close("all")


def test_figure_modules_keep_the_contract_and_import_no_other_figure_or_the_report(repo):
    """Every figure module has plot and main(results_dir, figures_dir), any further parameter keyword-only with a
    default (the teachers figure's added teacher); none imports another figure module or curgen.report (what
    they share is figures.style)."""
    for name in sorted(set(MODULES) - set(HELPERS)):
        module = importlib.import_module(f"figures.{name}")
        assert callable(module.plot), name
        parameters = list(inspect.signature(module.main).parameters.values())
        assert [p.name for p in parameters[:2]] == ["results_dir", "figures_dir"], name
        assert all(p.kind is p.KEYWORD_ONLY and p.default is not p.empty for p in parameters[2:]), name
        tree = ast.parse((repo / "figures" / f"{name}.py").read_text())
        imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module}
        imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
        others = {m for m in imported if m.startswith("figures.") and m != "figures.style"}
        assert not others and "curgen.report" not in imported, (name, imported)


def _relabel(frame, experiment, teacher, phase=None):
    frame = frame.assign(experiment=experiment, teacher=teacher)
    return frame if phase is None else frame.assign(phase=phase)


def test_ablation_main_draws_one_png_per_reading(interpolation_csv, extrapolation_csv, tmp_path):
    results = interpolation_csv.parent
    frames = [_relabel(curriculum_frame("interpolation", n_seeds=2), "interpolation", "mask-forced"),
              _relabel(curriculum_frame("extrapolation", n_train=12, n_seeds=2), "extrapolation", "mask-forced")]
    write_csv(pd.concat(frames, ignore_index=True), csv_path(results, "ablation"), SCHEMAS["curriculum"])
    paths = ablation.main(results, tmp_path / "figures")
    _assert_pngs(paths, ["ablation_literal.png", "ablation_goal-reward.png"])


def test_zero_shot_main_and_ratios(tmp_path):
    frames = [_relabel(curriculum_frame("zero-shot"), "zero-shot", t, "zero-shot") for t in ("paper", "natural")]
    df = pd.concat(frames, ignore_index=True)
    write_csv(df, csv_path(tmp_path, "zero-shot"), SCHEMAS["curriculum"])
    _assert_pngs(zero_shot.main(tmp_path, tmp_path / "figures"), ["zero_shot.png"])
    table = zero_shot.ratios(df[df["reading"] == "literal"])
    part = df[(df["reading"] == "literal") & (df["teacher"] == "paper")]
    by_seed = part.groupby("seed")[["cost", "baseline_cost"]].mean()
    expected = by_seed["cost"].mean() / by_seed["baseline_cost"].mean()
    assert table.loc[table["teacher"] == "paper", "ratio"].item() == pytest.approx(expected)
    assert (table["low"] <= table["ratio"]).all() and (table["ratio"] <= table["high"]).all()


def test_fig1b_draws_the_natural_curriculum_when_its_csv_is_there(interpolation_csv, tmp_path):
    natural = _relabel(curriculum_frame("interpolation"), "interpolation", "natural")
    write_csv(natural, csv_path(interpolation_csv.parent, "natural"), SCHEMAS["curriculum"])
    paths = fig1b.main(interpolation_csv.parent, tmp_path / "figures")
    _assert_pngs(paths, ["fig1b_literal.png", "fig1b_goal-reward.png"])
    found = selection.companions(interpolation_csv.parent, "interpolation")
    assert set(found) == {"natural"} and len(found["natural"]) == len(natural)
    assert selection.companions(interpolation_csv.parent, "extrapolation")["natural"].empty  # other run's targets only
    rows = curriculum_frame("interpolation")
    literal = rows[rows["reading"] == "literal"]
    with_natural = fig1b.plot(literal, others={"natural": natural[natural["reading"] == "literal"]})
    without = fig1b.plot(literal)
    # Both panels, the cost and the ratio to target-only, gain the natural curriculum's curve.
    assert [len(ax.get_lines()) for ax in with_natural] == [len(ax.get_lines()) + 1 for ax in without]
    labels = [t.get_text() for t in with_natural[0].figure.legends[0].get_texts()]
    assert any("natural" in label for label in labels)
    style.plt.close("all")


def test_sensitivity_main_and_ratios(tmp_path):
    """The figure's ratios, from sensitivity.csv as a sweep stores it (each fixed curriculum's episodes summed per
    seed and relation, the teacher's one per episode), equal those of the episodes it sums."""
    fixed, sums = [], []
    for reward in (0.0, 10.0):
        base = curriculum_frame("sensitivity").query("reading == 'literal'").assign(reading=f"R={reward:g}",
                                                                                   goal_reward=reward)
        for name in ("natural", "random"):
            episodes = _relabel(base, "sensitivity", name, "sweep")
            fixed.append(episodes)
            sums += [sensitivity_rows([part.reset_index(drop=True)], None, ("diagonal",), 200_000)
                     for _, part in episodes.groupby("seed")]
    teacher = _relabel(curriculum_frame("interpolation", n_episodes=600).query("reading == 'literal'"),
                       "interpolation", "mask-forced+time-aware").assign(reading="R=0")
    write_csv(pd.concat([*sums, sensitivity_rows([], teacher, (), 200_000)], ignore_index=True),
              csv_path(tmp_path, "sensitivity"), SCHEMAS["sensitivity"])
    _assert_pngs(sensitivity.main(tmp_path, tmp_path / "figures"), ["sensitivity.png"])
    table = sensitivity.ratios(curgen.results.load(tmp_path, "sensitivity"))
    assert len(table) == (2 * 2 + 1) * len(sensitivity.RELATIONS)
    # A learning teacher's ratio is over its last LAST episodes; a fixed curriculum's over every task.
    last = teacher[teacher["episode"] >= 100].groupby("seed")[["cost", "baseline_cost"]].mean()
    row = table[(table["teacher"] == "mask-forced+time-aware") & (table["relation"] == "all")]
    assert row["ratio"].item() == pytest.approx(last["cost"].mean() / last["baseline_cost"].mean())
    df = pd.concat(fixed, ignore_index=True)
    natural = df[(df["teacher"] == "natural") & (df["goal_reward"] == 10.0)]
    row = table[(table["teacher"] == "natural") & (table["relation"] == "diagonal") & (table["goal_reward"] == 10.0)]
    assert tuple(row[["ratio", "low", "high"]].iloc[0]) == tuple(paired_ratio(natural))
    assert table.loc[table["relation"] == "same", "ratio"].isna().all()  # the synthetic tasks are all diagonal


def test_long_run_main_draws_beside_the_ablation_run(tmp_path):
    teacher = "mask-forced+time-aware"
    long = _relabel(curriculum_frame("interpolation", n_episodes=60), "interpolation", teacher)
    ablation = _relabel(curriculum_frame("interpolation", n_episodes=20), "interpolation", teacher)
    write_csv(long, csv_path(tmp_path, "long-run"), SCHEMAS["curriculum"])
    _assert_pngs(long_run.main(tmp_path, tmp_path / "figures"), ["long_run.png"])
    axes = long_run.plot(long, ablation)
    assert [len(ax.get_lines()) for ax in axes] == [3, 3]  # two runs and the line at 1
    write_csv(ablation, csv_path(tmp_path, "ablation"), SCHEMAS["curriculum"])
    _assert_pngs(long_run.main(tmp_path, tmp_path / "figures"), ["long_run.png"])


def test_one_colour_per_curriculum_in_every_figure(repo):
    """Every teacher of the registry, the target-only baseline and the search's curricula have their colour in
    figures.style; curricula drawn together never share one; a form with a prior keeps its blind form's colour,
    dashed; and no figure module names a colour of its own."""
    from curgen.teachers import FIXED, PRIORS, REGISTRY

    assert labels.PRIORS == PRIORS and labels.FIXED == FIXED  # both read from curgen.catalog
    assert all(labels.base_name(name) in style.COLORS for name in REGISTRY)
    drawn_together = [
        ("target-only", "paper", "natural", "random", "mask-forced", "paper-tuned", "tscl", "curriculum-bandit",
         "retrieval", "dqn-mc", "factored", "rooms-cap", "long-best"),  # zero-shot, the teachers study
        ("target-only", "paper", "mask-forced", "time-aware", "mask-forced+time-aware", "slow-exploration",
         "learning-starts-1000", "goal-blind", "rooms-cap"),  # the ablation
        ("target-only", "natural", "rooms-only", "rooms-cap", "best", "beam-top-1", "long-4", "long-5",
         "long-best")]  # the search
    for names in drawn_together:
        assert len({style.color(name) for name in names}) == len(names), names
    styles = style.line_style(["tscl", "tscl+symmetry+model", "mask-forced+time-aware"])
    assert styles["tscl"] == {"color": style.COLORS["tscl"], "linestyle": "-"}
    assert styles["tscl+symmetry+model"] == {"color": style.COLORS["tscl"], "linestyle": "--"}
    # A combination of ablation variants is a curriculum of its own, not a form with a prior.
    assert styles["mask-forced+time-aware"] == {"color": style.COLORS["mask-forced+time-aware"], "linestyle": "-"}
    assert style.color("my-teacher") == style.color("my-teacher+symmetry") in style.SPARE_COLORS
    for name in MODULES:
        if name not in (*HELPERS, "fig1a"):  # fig1a draws no curriculum: its agent and goal are the paper's colours
            source = (repo / "figures" / f"{name}.py").read_text()
            assert not re.search(r"[\"']#[0-9a-fA-F]{6}[\"']", source), name


def test_clip_early_leaves_out_the_first_episodes_and_says_so():
    _, ax = style.plt.subplots()
    episodes = np.arange(100)
    spiky = np.full(100, 2.0)
    spiky[0] = 50.0
    full = curves.full_windows(100, 10)
    clipped = style.clip_early(ax, [("spiky", episodes, spiky, spiky, spiky, full)], keep=(1.0,))
    assert clipped == [("spiky", 0, 50.0)]
    low, high = ax.get_ylim()
    assert low < 1.0 and 2.0 < high < 3.0  # 1 is kept in view, the spike is not
    style.mark_clipped(ax, clipped, 10)
    assert "reach 50 (spiky, episode 0)" in ax.texts[-1].get_text()
    # A spike after the windows fill sets the range like any other point: nothing is clipped.
    late = np.full(100, 2.0)
    late[50] = 50.0
    assert style.clip_early(ax, [("late", episodes, late, late, late, full)], bottom=0.0) == []
    assert ax.get_ylim()[0] == 0.0 and ax.get_ylim()[1] > 50.0
    style.plt.close("all")


def test_fig1b_draws_the_search_limit_on_its_ratio_panel(interpolation_csv):
    from curgen.analysis.stats import Interval

    literal = curriculum_frame("interpolation").query("reading == 'literal'")
    cost_ax, ratio_ax = fig1b.plot(literal, limit=Interval(0.6, 0.55, 0.65))
    assert style.LIMIT_SHORT in [line.get_label() for line in ratio_ax.get_lines()]
    assert style.LIMIT_SHORT not in [line.get_label() for line in cost_ax.get_lines()]
    assert ratio_ax.get_ylim()[0] < 0.55  # the limit's band is in view
    # Drawn above the line at 1, which it can sit on (the literal reading's), and named right of the panel.
    limit = next(line for line in ratio_ax.get_lines() if line.get_label() == style.LIMIT_SHORT)
    at_one = next(line for line in ratio_ax.get_lines() if line.get_label() == style.CURVE_LABELS["target-only"])
    assert limit.get_zorder() > max(at_one.get_zorder(), *(line.get_zorder() for line in cost_ax.get_lines()))
    assert any(t.get_text() == "limit\n0.60" for t in ratio_ax.texts)
    style.plt.close("all")


def test_zero_shot_draws_every_teacher_grouped_by_its_seeds(tmp_path):
    """zero-shot.csv's curricula on their seeds, and the teachers study's frozen teachers on its own, each
    curriculum in one group only: the study's runs of the paper's teacher are not mixed in."""
    main_runs = pd.concat([_relabel(curriculum_frame("zero-shot", n_seeds=2), "zero-shot", t, "zero-shot")
                           for t in ("paper", "natural")], ignore_index=True)
    study = pd.concat([_relabel(curriculum_frame("zero-shot", n_seeds=2), "zero-shot", t, "zero-shot")
                       for t in ("tscl", "tscl+symmetry+model", "paper")], ignore_index=True)
    study = study.assign(seed=study["seed"] + 10)
    write_csv(main_runs, csv_path(tmp_path, "zero-shot"), SCHEMAS["curriculum"])
    _assert_pngs(zero_shot.main(tmp_path, tmp_path / "figures"), ["zero_shot.png"])  # without teachers.csv
    write_csv(study, csv_path(tmp_path, "teachers"), SCHEMAS["curriculum"])
    df = zero_shot.frozen_rows(tmp_path)
    table = zero_shot.ratios(df[df["reading"] == "literal"])
    assert list(zip(table["group"], table["teacher"], strict=True)) == [
        ("the paper's experiments, seeds 0, 1", "paper"), ("the paper's experiments, seeds 0, 1", "natural"),
        ("the teachers study, seeds 10, 11", "tscl"), ("the teachers study, seeds 10, 11", "tscl+symmetry+model")]
    _assert_pngs(zero_shot.main(tmp_path, tmp_path / "figures"), ["zero_shot.png"])


def test_baseline_draws_each_mean_beside_its_box():
    """A skewed relation's mean can sit on its box's whisker cap: it is drawn right of the box, at the mean."""
    from figures import baseline

    rows = [{"reading": "literal", "relation": relation, "steps": steps, "seed": 0, "task": i}
            for relation, values in (("same", [5, 6, 7, 8, 2000]), ("adjacent", [50, 60, 70]),
                                     ("diagonal", [90, 100, 110]))
            for i, steps in enumerate(values)]
    ax = baseline.plot(pd.DataFrame(rows))
    means = [line for line in ax.get_lines() if line.get_marker() == "D"]
    assert [float(line.get_xdata()[0]) for line in means] == pytest.approx(
        [x + baseline.MEAN_OFFSET for x in (1, 2, 3)])
    assert [float(line.get_ydata()[0]) for line in means] == pytest.approx([2026 / 5, 60, 100])
    assert baseline.MEAN_OFFSET > baseline.BOX_HALF  # clear of the box and its caps
    style.plt.close("all")


def test_sensitivity_draws_the_natural_curriculum_again_on_its_own_axis(tmp_path):
    sums = []
    for reward in (0.0, 10.0):
        base = curriculum_frame("sensitivity").query("reading == 'literal'").assign(reading=f"R={reward:g}",
                                                                                   goal_reward=reward)
        for name in ("natural", "random"):
            sums += [sensitivity_rows([part.reset_index(drop=True)], None, ("diagonal",), 200_000)
                     for _, part in _relabel(base, "sensitivity", name, "sweep").groupby("seed")]
    write_csv(pd.concat(sums, ignore_index=True), csv_path(tmp_path, "sensitivity"), SCHEMAS["sensitivity"])
    axes = sensitivity.plot(curgen.results.load(tmp_path, "sensitivity"))
    assert np.shape(axes) == (2, len(sensitivity.RELATIONS))
    drawn = [[line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")] for ax in axes[1]]
    assert all(labels[0] == sensitivity.ZOOMED and "random" not in labels for labels in drawn)
    assert axes[1][0].get_shared_y_axes().joined(axes[1][0], axes[1][1])  # one axis along the row
    assert not axes[1][0].get_shared_y_axes().joined(axes[0][0], axes[1][0])  # not the random curriculum's
    style.plt.close("all")


def _study_frame(teachers) -> pd.DataFrame:
    """The teachers study's three tests for each of ``teachers``, on synthetic episodes."""
    frames = []
    for teacher in teachers:
        frames += [_relabel(curriculum_frame("interpolation", n_seeds=2), "interpolation", teacher),
                   _relabel(curriculum_frame("extrapolation", n_seeds=2, n_train=12), "extrapolation", teacher),
                   _relabel(curriculum_frame("zero-shot", n_seeds=2), "zero-shot", teacher, "zero-shot")]
    return pd.concat(frames, ignore_index=True)


def test_teachers_figure_is_one_row_of_banded_curves_per_teacher():
    from figures import teachers

    names = ["paper", "tscl", "tscl+symmetry+model", "factored+symmetry+map", "natural"]
    assert teachers.families(names) == {"paper": ["paper"], "tscl": ["tscl", "tscl+symmetry+model"],
                                        "factored": ["factored+symmetry+map"]}
    assert teachers.family_title(["tscl", "tscl+symmetry+model"]) == "tscl (solid), tscl+symmetry+model (dashed)"
    assert teachers.family_title(["factored+symmetry+map"]) == "factored+symmetry+map (dashed)"
    df = _study_frame(names)
    curve_axes, dot_ax = teachers.plot(df[df["reading"] == "literal"])
    assert curve_axes.shape == (3, 2)
    for ax, forms in zip(curve_axes[:, 0], (["paper"], ["tscl", "tscl+symmetry+model"], ["factored+symmetry+map"]),
                         strict=True):
        curves = [line for line in ax.get_lines() if len(line.get_xdata()) > 2]
        # Each form and the natural curriculum beside it, each with its band over seeds.
        assert len(curves) == len(forms) + 1 == len(ax.collections)
        assert [line.get_linestyle() for line in curves[:len(forms)]] == [
            "--" if labels.has_prior(form) else "-" for form in forms]
    assert curve_axes[0, 0].get_shared_y_axes().joined(curve_axes[0, 0], curve_axes[2, 0])
    assert [t.get_text() for t in dot_ax.get_xticklabels()] == names
    style.plt.close("all")


def test_curriculum_maps_split_the_ablation_from_the_teachers_study(tmp_path):
    from figures import curriculum_map
    from tests.helpers import run, write

    def runs(teacher, seeds):
        return [run("interpolation", teacher, "literal", seed, [100] * 8, curricula="S(TL>TR) D T")
                for seed in seeds]

    write(tmp_path, "interpolation", *runs("paper", (0, 1)))
    write(tmp_path, "ablation", *runs("goal-blind", (0, 1)))
    write(tmp_path, "natural", *runs("natural", (0, 1)))
    write(tmp_path, "teachers", *runs("tscl", (10, 11)), *runs("paper", (10, 11)))
    from curgen.analysis import composition

    df = composition.load(tmp_path)
    assert curriculum_map.groups(df, ["goal-blind"]) == {"": ["paper", "goal-blind", "natural"],
                                                         "teachers": ["tscl", "natural"]}
    assert curriculum_map.groups(df[df["teacher"] != "tscl"], ["goal-blind"]) == {
        "": ["paper", "goal-blind", "natural"]}
    paths = curriculum_map.main(tmp_path, tmp_path / "figures")
    _assert_pngs(paths, ["curriculum_map_literal.png", "curriculum_map_teachers_literal.png"])
    # About the same width whatever the rows (the tight bounding box trims a little), so that a cell's number is
    # the same size in every map shown at a page's width.
    inches = [curriculum_map.plot(df[df["teacher"].isin(rows)])[0, 0].figure.get_size_inches()[0]
              for rows in curriculum_map.groups(df, ["goal-blind"]).values()]
    assert inches == [curriculum_map.WIDTH] * 2
    widths = [int.from_bytes(path.read_bytes()[16:20], "big") for path in paths]
    assert max(widths) < 1.1 * min(widths)
    style.plt.close("all")
