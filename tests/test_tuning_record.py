"""The committed tuning record, results/tuning.csv.gz (scripts/tuning_record.py), against what
scripts/teachers-tuning.md says of it: its schema, that it holds tuning seeds only, and that every kept-setting
number the .md prints for a teacher in it is the CSV's, to the printed precision, or else that the .md's table
"Rerun of the kept settings" states that number beside the CSV's. Reads two small files: seconds."""

from __future__ import annotations

import re

import pandas as pd
import pytest

from curgen.analysis.selection import per_seed_means
from curgen.analysis.stats import ratio_intervals, ratio_of_means

COLUMNS = ["teacher", "setting", "reading", "run", "seed", "mean_cost", "mean_baseline_cost", "episodes"]
EPISODES = {"interpolation": 500, "extrapolation": 500, "zero-shot": 625}
"""Episodes a run's ratio is taken over: the last 500 (of extrapolation's test phase), or every zero-shot task."""
SECTIONS = {"Curriculum bandit": "curriculum-bandit+symmetry", "Retrieval teacher": "retrieval+symmetry",
            "TSCL": "tscl+symmetry+model", "DQN with Monte-Carlo returns": "dqn-mc+symmetry",
            "The paper's DQN": "paper-tuned", "Factored cost model": "factored+symmetry+map"}
"""Heading of a teacher's section in the .md (its start) -> the teacher whose kept row it holds."""
NUMBER = r"\d+\.\d{3}"


@pytest.fixture(scope="module")
def record(repo) -> pd.DataFrame:
    return pd.read_csv(repo / "results" / "tuning.csv.gz")


@pytest.fixture(scope="module")
def md(repo) -> list[str]:
    return (repo / "scripts" / "teachers-tuning.md").read_text().splitlines()


def cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def column_key(header: str) -> tuple[str, str] | None:
    """(reading, run) of a kept-row table's column ("GR interp.", "lit. zero-shot [95% CI]"), None for others."""
    reading = {"GR": "goal-reward", "lit.": "literal"}.get(header.split(" ")[0])
    run = next((r for key, r in (("interp", "interpolation"), ("extrap", "extrapolation"), ("zero-shot", "zero-shot"))
                if key in header), None)
    return None if reading is None or run is None or "crossing" in header else (reading, run)


def tables_under(md: list[str], heading: str) -> list[tuple[list[str], list[list[str]]]]:
    """(header, rows) of every table in the section whose heading starts with ``heading``."""
    start = next(i for i, line in enumerate(md) if re.match(rf"#+ {re.escape(heading)}", line))
    level = md[start].split(" ")[0]
    out, i = [], start + 1
    while i < len(md) and not (md[i].startswith("#") and len(md[i].split(" ")[0]) <= len(level)):
        if md[i].startswith("|") and i + 1 < len(md) and md[i + 1].startswith("|---"):
            header, rows, i = cells(md[i]), [], i + 2
            while i < len(md) and md[i].startswith("|"):
                rows.append(cells(md[i]))
                i += 1
            out.append((header, rows))
        i += 1
    return out


def stated(record: pd.DataFrame) -> dict[tuple[str, str, str], str]:
    """(teacher, reading, run) -> the CSV's ratio and interval as the .md prints them. The record was written
    with the plain percentile bootstrap, before the report's intervals became expanded ones, so its intervals
    are checked by the method it used (`stats.ratio_intervals`' 'percentile', the same resamples)."""
    out = {}
    for (teacher, reading, run), part in record.groupby(["teacher", "reading", "run"]):
        means = per_seed_means(part.rename(columns={"mean_cost": "cost", "mean_baseline_cost": "baseline_cost"}))
        low, high = ratio_intervals(means.to_numpy()[None])["percentile"][0]
        estimate = ratio_of_means(means.to_numpy())
        out[teacher, reading, run] = f"{estimate:.3f} [{low:.3f}, {high:.3f}]"
    return out


def seeds_of(part: pd.DataFrame) -> str:
    seeds = sorted(part["seed"])
    return f"{seeds[0]}..{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else " ".join(map(str, seeds))


def rerun_table(md: list[str]) -> dict[tuple[str, str, str], dict[str, str]]:
    [(header, rows)] = tables_under(md, "Rerun of the kept settings")[:1]
    return {(row[0].strip("`"), row[1], row[2]): dict(zip(header, row, strict=True)) for row in rows}


def test_schema_and_tuning_seeds_only(record):
    assert list(record.columns) == COLUMNS
    assert len(record) and not record.isna().any().any()
    assert record["seed"].dtype.kind == "i" and record["episodes"].dtype.kind == "i"
    assert (record["seed"] >= 100).all()  # seeds 0..19 are the reported runs'
    assert set(record["setting"]) == {"kept"}
    assert set(record["run"]) <= set(EPISODES) and set(record["reading"]) <= {"goal-reward", "literal"}
    assert (record["episodes"] == record["run"].map(EPISODES)).all()
    assert not record.duplicated(["teacher", "setting", "reading", "run", "seed"]).any()
    assert (record["mean_cost"] > 0).all() and (record["mean_baseline_cost"] > 0).all()
    # Every (teacher, reading, run) has the same seeds as the teacher's other runs: ratios are over one seed set.
    for teacher, part in record.groupby("teacher"):
        assert part.groupby(["reading", "run"])["seed"].apply(tuple).nunique() == 1, teacher


def test_rerun_table_states_the_csv(record, md):
    table, csv = rerun_table(md), stated(record)
    assert set(table) == set(csv)
    for key, row in table.items():
        assert row["rerun [95% CI]"] == csv[key], key
        assert row["seeds"] == seeds_of(record[(record["teacher"] == key[0]) & (record["reading"] == key[1])
                                               & (record["run"] == key[2])]), key


def test_kept_rows_agree_with_the_csv_or_say_both(record, md):
    """Each kept row of a teacher's section (its first cell ends "kept)"), and each row of "Results on the tuning
    seeds", prints the CSV's number where the CSV has that teacher, reading and run; a number that differs is quoted
    in the rerun table's "record" cell, beside the CSV's, and that row's "agrees" says "no". A (teacher, reading,
    run) that the record never printed says "not recorded" there, and "-"."""
    csv, table = stated(record), rerun_table(md)
    agrees: dict[tuple[str, str, str], list[bool]] = {}

    def check(teacher: str, reading: str, run: str, cell: str) -> None:
        key = (teacher, reading, run)
        if key not in csv or not re.match(NUMBER, cell):
            return
        printed = re.match(rf"{NUMBER}( \[{NUMBER}, {NUMBER}\])?", cell).group(0)
        expected = csv[key] if "[" in printed else csv[key].split(" ")[0]
        assert printed == expected or printed in table[key]["record"], (key, printed, expected)
        agrees.setdefault(key, []).append(printed == expected)

    for heading, teacher in SECTIONS.items():
        if teacher not in set(record["teacher"]):
            continue
        kept = [(header, row) for header, rows in tables_under(md, heading) for row in rows if "kept)" in row[0]]
        assert len(kept) == 1, heading
        header, row = kept[0]
        for name, cell in zip(header, row, strict=True):
            if (key := column_key(name)) is not None:
                check(teacher, *key, cell)
    [(header, rows)] = tables_under(md, "Results on the tuning seeds")
    runs = {name: run for name in header for run in EPISODES if name.startswith(run)}
    for row in rows:
        values = dict(zip(header, row, strict=True))
        for name, run in runs.items():
            check(values["teacher"].strip("`"), values["reading"], run, values[name])
    for key, row in table.items():
        if key in agrees:
            assert row["agrees"] == ("yes" if all(agrees[key]) else "no"), key
        else:
            assert row["record"].startswith("not recorded") and row["agrees"] == "-", key


def test_the_scripts_refuse_reported_seeds(repo, monkeypatch):
    """Both tuning scripts stop before running anything when given a seed below 100 (run in this process: the
    refusal is their argument check, before any computing)."""
    import importlib.util
    import sys

    monkeypatch.syspath_prepend(str(repo / "scripts"))  # the scripts import tuning_record beside them
    for script in ("teachers_tuning.py", "dqn_tuning.py", "representation_tuning.py"):
        spec = importlib.util.spec_from_file_location(script.removesuffix(".py"), repo / "scripts" / script)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        monkeypatch.setattr(sys, "argv", [script, *(["tscl"] if script == "teachers_tuning.py" else []),
                                          "--seeds", "19", "100"])
        with pytest.raises(SystemExit, match="seeds from 100 on"):
            module.main()


def test_the_representation_studys_kept_settings_are_its_records(repo, monkeypatch):
    """Each representation-study teacher's setting in the catalog is the one its tuning record keeps: of its
    learner's three, the lowest ratio on the held-out pair (scripts/representation_tuning.py), on seeds from 100."""
    import importlib.util

    from curgen import catalog

    monkeypatch.syspath_prepend(str(repo / "scripts"))
    script = repo / "scripts" / "representation_tuning.py"
    spec = importlib.util.spec_from_file_location("representation_tuning", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    from tuning_record import ratios, read

    record = read(module.RECORD)
    assert record["seed"].min() >= 100 and set(record["run"]) == {module.RUN}
    kept = module.kept(ratios(record))
    assert set(kept) == set(catalog.KEPT)
    for name, label in kept.items():
        assert dict(module.GRID[module.learner_of(name)])[label] == catalog.KEPT[name], name
