"""README's "Add your own teacher", done exactly as it says: its file written outside the repo, its command run
(with --quick), and the CSVs and curves it promises checked; and the registry's rules for such a file."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys

import pytest

from curgen import teachers
from curgen.results import load


def readme_section(repo) -> str:
    text = (repo / "README.md").read_text()
    return text[text.index("## Add your own teacher"):text.index("## Tests and benchmarks")]


@pytest.mark.e2e
def test_the_readme_example_runs_as_documented(repo, tmp_path):
    section = readme_section(repo)
    code = re.search(r"```python\n(# my_teacher\.py\n.*?)```", section, re.DOTALL).group(1)
    command = re.search(r"```bash\n(python replicate\.py [^\n]*)\n```", section).group(1)
    (tmp_path / "my_teacher.py").write_text(code)
    argv = shlex.split(command)
    assert argv[:2] == ["python", "replicate.py"]
    run = subprocess.run([sys.executable, str(repo / "replicate.py"), *argv[2:], "--quick"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    out = tmp_path / argv[argv.index("--out") + 1]
    for experiment in ("interpolation", "extrapolation"):
        df = load(out / "results", experiment)
        assert set(df["teacher"]) == {"dynamic_or_not"}
        assert set(df["curriculum"]) <= {"T", "D T"} and df["curriculum"].nunique() == 2  # it tries both arms
        target_first = df["curriculum"] == "T"
        assert (df.loc[target_first, "cost"] == df.loc[target_first, "baseline_cost"]).all()  # paired seeds
    natural = load(out / "results", "natural")
    assert set(natural["teacher"]) == {"natural"}
    pngs = {p.name for p in (out / "figures").glob("*.png")}
    assert {f"fig1{k}_{r}.png" for k in "bc" for r in ("literal", "goal-reward")} <= pngs
    again = subprocess.run([sys.executable, str(repo / "replicate.py"), *argv[2:], "--quick", "--no-figures",
                            "--workers", "1"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and "units already complete" in again.stderr  # resumable like any unit
    (tmp_path / "my_teacher.py").write_text(code + "\n# edited\n")
    teacher = argv[argv.index("--teacher") + 1]
    edited = subprocess.run([sys.executable, str(repo / "replicate.py"), "--teacher", teacher, "--only",
                             "interpolation", "--quick", "--no-figures", "--workers", "1", "--out", str(out)],
                            cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert edited.returncode == 0 and "units already complete" not in edited.stderr  # the key hashes the file


@pytest.mark.parametrize(("source", "spec", "message"), [
    (None, "missing.py:make", "is not a file"),
    ("x = 1\n", "{path}:make", "defines no callable 'make'"),
    ("raise RuntimeError('boom')\n", "{path}:make", "importing .* failed: RuntimeError: boom"),
    ("def paper(config, n, seed):\n    return None\n", "{path}:paper", "built-in teacher's name"),
    (None, "no-colon", "is unknown"),
])
def test_a_bad_teacher_file_gets_one_line(tmp_path, source, spec, message):
    path = tmp_path / "t.py"
    if source is not None:
        path.write_text(source)
    with pytest.raises(ValueError, match=message):
        teachers.resolve(spec.format(path=path))


def test_bad_teacher_flag_is_one_line_exit_2(cli_error, tmp_path):
    code, _, stderr = cli_error("--teacher", str(tmp_path / "nope.py:make"), "--quick", "--out", str(tmp_path / "o"))
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "is not a file" in stderr
    assert not (tmp_path / "o").exists()


def test_the_readme_comparison_commands_take_their_flags(repo, tmp_path, monkeypatch, capsys):
    """README's comparison with the teachers study, command by command: the run's flags parse with the example
    teacher, whose declared priors load, and the table's and the figure's commands take --add (each says in one
    line, exit 2, that the folder has no run yet). The comparison itself: tests/test_add_teacher.py."""
    import replicate as script
    from curgen.report import cli
    from figures import teachers as figure

    section = readme_section(repo)
    (tmp_path / "my_teacher.py").write_text(re.search(r"```python\n(# my_teacher\.py\n.*?)```", section,
                                                      re.DOTALL).group(1))
    block = re.search(r"```bash\n(python replicate\.py [^\n]*--only teachers[^\n]*\n.*?)```", section, re.DOTALL)
    run, table, draw = (shlex.split(line.partition("#")[0]) for line in block.group(1).splitlines())
    monkeypatch.chdir(tmp_path)
    args = script.parse_args(run[2:])
    assert args.only == ["teachers"] and args.teacher.endswith("my_teacher.py:dynamic_or_not")
    assert teachers.REGISTRY["dynamic_or_not"].handed == ("map",)
    assert table[:3] == ["python", "-m", "curgen.report"] and cli.main(table[3:]) == 2
    assert draw[:3] == ["python", "-m", "figures.teachers"]
    with pytest.raises(SystemExit) as stopped:
        figure.cli(draw[3:])
    assert stopped.value.code == 2
    errors = capsys.readouterr().err.strip().splitlines()
    assert len(errors) == 2 and all("my-run" in line for line in errors), errors
