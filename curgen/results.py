"""CSV schemas, the stored format, atomic writes and validated reads of results.

Every result is tidy long format with a fixed, ordered set of columns (``SCHEMAS``). What is stored leaves out
the columns that other columns determine (`derived`: a task's coordinates and room relation from its id, the
goal reward from the reading, a curriculum's cost from its source and target steps), so a canonical run's
results stay small enough to commit; `read_csv` restores them, so every reader sees the whole schema. An
experiment's results are ``results/<experiment>.csv.gz`` (`csv_path`), gzip written deterministically (no name,
no time stamp), which ``pandas.read_csv`` opens as it is; `load` returns them whole in one line.

The reward-sensitivity sweep stores its fixed curricula's episodes as sums per seed and room relation
(SCHEMAS["sensitivity"], each row with the number of ``episodes`` it sums), the generalization curve its frozen
test episodes as sums per teacher, train phase length and seed; every other row is one episode, task or
curriculum.

A read checks the columns, their types and that the file is not empty, and raises `ResultsError` with one line
naming the file and the problem: a damaged CSV is reported, never read as data. `load` keeps the last few files
it read, keyed by their path and their stat, so that the report's many tables over one CSV parse it once.
"""

from __future__ import annotations

import gzip
import os
import tempfile
from collections import OrderedDict
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.config import goal_reward_of
from curgen.world import gridworld as gw

# Column -> dtype kind: "i" integer, "f" float, "b" bool, "s" string, "t" string that may be empty.
_TASK_COLUMNS = {"task": "i", "start_x": "i", "start_y": "i", "goal_x": "i", "goal_y": "i", "relation": "s"}

SCHEMAS: dict[str, dict[str, str]] = {
    "baseline": {
        "reading": "s", "goal_reward": "f", "seed": "i", **_TASK_COLUMNS,
        "steps": "i", "episodes": "i", "capped": "b",
    },
    "curriculum": {
        "experiment": "s", "teacher": "s", "reading": "s", "goal_reward": "f", "seed": "i", "episode": "i",
        "phase": "s",
        **_TASK_COLUMNS, "curriculum": "s", "n_sources": "i", "source_steps": "i", "target_steps": "i",
        "cost": "i", "baseline_cost": "i", "capped": "b", "epsilon": "f",
    },
    # The generalization curve (curgen.studies.experiments.run_generalization): per teacher, train phase length
    # and seed, the sums over the frozen zero-shot episodes of a teacher trained for ``train_episodes`` CMDP
    # episodes first (0 for the natural curriculum, which does not learn); ``episodes`` says how many each row
    # sums. Its readers take only per-seed means, and one row per episode (140,625 in the canonical run) would
    # take 1.8 MB of the results budget for them. capped and baseline_capped count the episodes, as in the sweep.
    "generalization": {
        "teacher": "s", "reading": "s", "goal_reward": "f", "seed": "i", "train_episodes": "i", "episodes": "i",
        "n_sources": "i", "source_steps": "i", "target_steps": "i", "cost": "i", "baseline_cost": "i",
        "capped": "i", "baseline_capped": "i",
    },
    # The curriculum search (curgen/studies/search/study.py documents each column). It lives here, beside the
    # others, so that figures/search.py can read the CSV without importing the student.
    "search": {
        "reading": "s", "goal_reward": "f", "stage": "s", "kind": "s", "task": "i", "relation": "s", "pair": "s",
        "seed": "i", "runs": "i", "curriculum": "s", "n_sources": "i", "source_steps": "i", "target_steps": "i",
        "cost": "i", "baseline_cost": "i", "capped": "b",
    },
    # The reward-sensitivity sweep (curgen.studies.experiments.run_sensitivity). Every row sums the ``episodes``
    # CMDP episodes of one curriculum, reading, seed and room relation. A fixed curriculum's row (phase 'sweep')
    # sums all its episodes on the sweep's tasks of that relation: episode and task -1, no curriculum, epsilon
    # their mean. Its readers take only sums over seeds and relations, and one row per episode (594,000 in the
    # canonical run) would make the file 23 times as large. A learning teacher's row (phase 'online') is one
    # episode, with its episode, task, curriculum and epsilon: its readers take a run's last episodes. capped
    # counts the episodes in which the student hit its step cap; baseline_capped, the paired target-only runs
    # that did (their cost is then exactly max_steps).
    "sensitivity": {
        "experiment": "s", "teacher": "s", "reading": "s", "goal_reward": "f", "seed": "i", "phase": "s",
        "relation": "s", "episodes": "i", "episode": "i", "task": "i", "curriculum": "t", "n_sources": "i",
        "source_steps": "i", "target_steps": "i", "cost": "i", "baseline_cost": "i", "capped": "i",
        "baseline_capped": "i", "epsilon": "f",
    },
    # The representation study (curgen.studies.experiments.run_representation). Interpolation rows (phase
    # 'online') each sum ``episodes`` (500) episodes of one run from its first, ``episode``: task -1, no curriculum;
    # its readers take the last 500 episodes and the coarse curve of the windows, and one row per interpolation
    # episode (320,000 in the canonical run) would take about 4 MB of the results budget. A frozen run's zero-shot
    # test is one row (phase 'zero-shot') summing its ``episodes`` test tasks, task -1, no curriculum, which is all
    # its ratios and comparisons read; and one row per test task of the search's sample of the test pair (phase
    # 'sampled', with its curriculum: 48 of 625), the tasks a share of the search's limits is taken on. One row per
    # test task (125,000 in the canonical run) took 1.6 MB.
    "representation": {
        "experiment": "s", "teacher": "s", "reading": "s", "goal_reward": "f", "seed": "i", "phase": "s",
        "episodes": "i", "episode": "i", "task": "i", "curriculum": "t", "n_sources": "i", "source_steps": "i",
        "target_steps": "i", "cost": "i", "baseline_cost": "i", "capped": "i", "baseline_capped": "i",
    },
    # Where the zero-shot test's targets lie against its train targets' under each representation of the
    # representation study (curgen.studies.experiments.run_in_distribution, curgen.teachers.representation):
    # ``equal`` the share of the test targets whose vector equals a train target's, ``near`` the share within
    # ``typical`` (the median distance between a distinct train vector and its nearest other) of one.
    "in-distribution": {
        "reading": "s", "representation": "s", "handed": "t", "dim": "i", "train_tasks": "i", "test_tasks": "i",
        "typical": "f", "equal": "f", "near": "f",
    },
    # How often each bootstrap interval of a ratio covers (scripts/interval_coverage.py, no experiment of the
    # registry): per cell of the committed results (source CSV, run, curriculum, reading), its seeds' per-seed
    # means taken as a population, and per interval method and number of seeds drawn from it, the shares of
    # draws whose interval covers the population's ratio, lies wholly above it (truth_below), wholly below it
    # (truth_above) or is undefined, and the intervals' widths (`curgen.analysis.stats.Coverage`).
    "coverage": {
        "source": "s", "experiment": "s", "teacher": "s", "reading": "s", "population_seeds": "i",
        "population_ratio": "f", "method": "s", "n_seeds": "i", "draws": "i", "covered": "f", "truth_below": "f",
        "truth_above": "f", "undefined": "f", "mean_width": "f", "median_width": "f",
    },
}
"""Schema of each kind of CSV."""
EPISODE_SUMS: tuple[str, ...] = ("n_sources", "source_steps", "target_steps", "cost", "baseline_cost", "capped")
"""The curriculum-row columns a row of the sensitivity or the generalization schema sums over its episodes."""
SUMMED: tuple[str, ...] = ("episodes", *EPISODE_SUMS, "baseline_capped")
"""The numbers a row of those schemas holds for its episodes: how many, the sums of EPISODE_SUMS, and how many
paired target-only runs were capped."""
SCHEMA_OF: dict[str, str] = {"baseline": "baseline", "search": "search", "sensitivity": "sensitivity",
                             "generalization": "generalization", "representation": "representation",
                             "in-distribution": "in-distribution"}
"""The kind of CSV (a key of SCHEMAS) of the experiments whose rows are not one curriculum episode each; every
other experiment's rows are curriculum rows. The experiment registry (`curgen.studies.experiments.Experiment.schema`)
reads it."""


def schema_name(experiment: str) -> str:
    """The kind of CSV (a key of SCHEMAS) that experiment ``experiment`` writes."""
    return SCHEMA_OF.get(experiment, "curriculum")

TASK_DERIVED = ("start_x", "start_y", "goal_x", "goal_y", "relation")
"""A task's columns that follow from its id (in a schema whose rows are each one target task)."""


def derived(schema: dict[str, str]) -> tuple[str, ...]:
    """The columns of ``schema`` that are not stored, because `derive` computes them from the stored ones: the
    goal reward (from the reading), a cost that is source plus target steps, and, where every row is one target
    task, that task's coordinates and room relation (from its id)."""
    columns = ["goal_reward"]
    if "start_x" in schema:
        columns += TASK_DERIVED
    if {"cost", "source_steps", "target_steps"} <= set(schema):
        columns.append("cost")
    return tuple(c for c in schema if c in columns)


def stored(schema: dict[str, str]) -> dict[str, str]:
    """The columns of ``schema`` that a results file holds, in order."""
    skip = derived(schema)
    return {c: k for c, k in schema.items() if c not in skip}


def goal_rewards(readings: pd.Series) -> dict[str, float]:
    """`goal_reward_of` each distinct reading of a column (a results file has a handful, in millions of rows)."""
    return {reading: goal_reward_of(reading) for reading in readings.unique()}


def derive(df: pd.DataFrame, schema: dict[str, str]) -> pd.DataFrame:
    """``df`` (the stored columns) with the `derived` columns of ``schema`` computed, in schema order."""
    wanted = derived(schema)
    columns = {"goal_reward": df["reading"].map(goal_rewards(df["reading"])).to_numpy(dtype=np.float64)}
    if "start_x" in wanted:
        cells = gw.TASKS[df["task"].to_numpy(dtype=np.int64)]
        start, goal = cells[:, 0], cells[:, 1]
        columns.update(start_x=start % gw.SIZE, start_y=start // gw.SIZE, goal_x=goal % gw.SIZE,
                       goal_y=goal // gw.SIZE,
                       relation=np.array(gw.RELATIONS)[gw.ROOM_DISTANCE[gw.ROOM_OF[start], gw.ROOM_OF[goal]]])
    if "cost" in wanted:
        columns["cost"] = df["source_steps"].to_numpy() + df["target_steps"].to_numpy()
    return conform(df.assign(**{c: columns[c] for c in wanted}), schema)


def csv_path(results_dir: Path, experiment: str) -> Path:
    """Where the results of ``experiment`` live: results_dir/<experiment>.csv.gz."""
    return Path(results_dir) / f"{experiment}.csv.gz"


def gzip_bytes(data: bytes) -> bytes:
    """``data`` gzip-compressed with no file name and time stamp 0, so equal data give equal bytes (with the
    same zlib; the CSV inside is what is reproducible everywhere)."""
    return gzip.compress(data, compresslevel=9, mtime=0)


_UMASK = os.umask(0)
os.umask(_UMASK)


class ResultsError(ValueError):
    """A results file is missing, damaged or does not match its schema."""


class MissingResults(ResultsError):
    """A results file is not there (``path``)."""

    def __init__(self, path: Path) -> None:
        super().__init__(f"{path}: file not found (run `python replicate.py` to create it)")
        self.path = path


RELATION = pd.CategoricalDtype(sorted(gw.RELATIONS))
"""The ``relation`` column's type (its categories in text order, as any other text column's)."""


def conform(df: pd.DataFrame, schema: dict[str, str]) -> pd.DataFrame:
    """``df`` with exactly the schema's columns, in order, cast to their types."""
    missing = [c for c in schema if c not in df.columns]
    if missing:
        raise ResultsError(f"missing columns {missing}")
    casts = {"i": "int64", "f": "float64", "b": "bool", "s": "str", "t": "str"}
    return df[list(schema)].astype({c: casts[k] for c, k in schema.items()}).reset_index(drop=True)


def to_csv_bytes(df: pd.DataFrame) -> bytes:
    """The CSV text of a frame, as bytes: the one place that fixes the format, so equal frames give equal
    bytes."""
    return df.to_csv(index=False, lineterminator="\n").encode()


def write_atomic(path: Path, data: bytes, durable: bool = True) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, fsync, then rename, so an
    interrupted run leaves either the old file or the new one, never half of one. ``durable=False`` skips the
    fsync, for files whose loss in a crash only costs recomputation."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's 0600 would make results unreadable to others
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            if durable:
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv(df: pd.DataFrame, path: Path, schema: dict[str, str]) -> None:
    """Write the stored columns of ``df`` (a frame of ``schema``) atomically; gzip-compressed if ``path`` ends in
    .gz (as `csv_path` does)."""
    data = to_csv_bytes(conform(df, stored(schema)))
    write_atomic(path, gzip_bytes(data) if Path(path).suffix == ".gz" else data)


_LOADED: OrderedDict[tuple, pd.DataFrame] = OrderedDict()
"""(path, its stat, kind) -> the frame `load` read from it, most recently used last."""
_LOADED_FILES = 6
"""How many files `load` keeps: the report's largest tables read at most this many CSVs in turn (teachers.csv
alone is about 450 MB in memory)."""


def file_key(path: Path) -> tuple | None:
    """What identifies one version of the file at ``path``: its resolved path, inode, size and modification time
    in nanoseconds (an atomic rewrite changes the inode; any rewrite the time); None if there is no file."""
    try:
        status = path.stat()
    except OSError:
        return None
    return str(path.resolve()), status.st_ino, status.st_size, status.st_mtime_ns


def load(results_dir: Path, experiment: str, kind: str | None = None) -> pd.DataFrame:
    """The results of ``experiment`` in ``results_dir``, whole (every column of its schema), validated. ``kind``:
    the schema (a key of SCHEMAS), by default the experiment's own (`schema_name`).

    A file read before and unchanged since is not parsed again: the caller gets a shallow copy of the frame
    read then, which pandas' copy-on-write keeps apart, so that what one caller changes no other sees."""
    kind = schema_name(experiment) if kind is None else kind
    if kind not in SCHEMAS:
        raise ValueError(f"kind {kind!r} is unknown: choose from {list(SCHEMAS)}")
    path = csv_path(results_dir, experiment)
    key = file_key(path)
    if key is None:
        return read_csv(path, SCHEMAS[kind])  # raises MissingResults, naming the file
    key = (*key, kind)
    if key not in _LOADED:
        _LOADED[key] = read_csv(path, SCHEMAS[kind])
        while len(_LOADED) > _LOADED_FILES:
            _LOADED.popitem(last=False)
    _LOADED.move_to_end(key)
    return _LOADED[key].copy(deep=False)


def read_csv(path: Path, schema: dict[str, str], rows: int | None = None) -> pd.DataFrame:
    """Read and validate a results CSV; ``rows``, if given, is the row count it must have.

    Its text columns come back categorical: a few hundred distinct names in up to millions of rows, which the
    analysis compares with a name thousands of times (on an 870,000-row column, 0.15 ms on the codes against 33 ms
    on the strings). ``relation``'s categories are the three room relations, so that a row may be set to any."""
    path = Path(path)
    if not path.is_file():
        raise MissingResults(path)
    full, schema = schema, stored(schema)
    try:
        df = pd.read_csv(path, keep_default_na=False, dtype={c: str for c, k in schema.items() if k in "st"})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, OSError, EOFError) as error:
        raise ResultsError(f"{path}: not a readable CSV ({str(error).splitlines()[0]})") from None
    if list(df.columns) != list(schema):
        raise ResultsError(f"{path}: columns {list(df.columns)} do not match the stored schema {list(schema)}")
    if df.empty:
        raise ResultsError(f"{path}: no rows")
    if rows is not None and len(df) != rows:
        raise ResultsError(f"{path}: {len(df)} rows, expected {rows}")
    for column, kind in schema.items():
        values = df[column]
        if kind == "b":
            bad = ~values.astype(str).isin(["True", "False"])
        elif kind in "if":
            numeric = pd.to_numeric(values, errors="coerce")
            bad = numeric.isna() | ((numeric % 1 != 0) if kind == "i" else False)
        elif kind == "s":
            bad = values.eq("")
        else:
            continue
        if bad.any():
            row = int(bad.to_numpy().nonzero()[0][0]) + 2
            raise ResultsError(f"{path}: line {row}, column {column!r}: bad value {values[bad].iloc[0]!r}")
    if "start_x" in full and not df["task"].between(0, len(gw.TASKS) - 1).all():
        row = int((~df["task"].between(0, len(gw.TASKS) - 1)).to_numpy().nonzero()[0][0]) + 2
        raise ResultsError(f"{path}: line {row}, column 'task': not a task id (0..{len(gw.TASKS) - 1})")
    if full == SCHEMAS["sensitivity"]:
        _check_sums(df, path)
    try:
        goal_rewards(df["reading"])
    except ValueError as error:
        raise ResultsError(f"{path}: column 'reading': {error}") from None
    df = derive(df.assign(**{c: df[c].astype(str).eq("True") for c, k in schema.items() if k == "b"}), full)
    text = {c: RELATION if c == "relation" else "category" for c, k in full.items() if k in "st"}
    return df.astype(text)


def _check_sums(df: pd.DataFrame, path: Path) -> None:
    """What the types do not catch in rows that sum episodes (the sensitivity schema): a room relation that is
    none, a count of episodes below 1 or capped episodes more than the row's, a task that is no task id (-1 on a
    row of several episodes)."""
    episodes = df["episodes"].astype(np.int64)
    checks = [("relation", ~df["relation"].isin(gw.RELATIONS), f"not a room relation {gw.RELATIONS}"),
              ("episodes", episodes < 1, "fewer than 1 episode"),
              ("task", ~df["task"].astype(np.int64).between(-1, len(gw.TASKS) - 1),
               f"not a task id (0..{len(gw.TASKS) - 1}, or -1 on a row of several episodes)")]
    checks += [(c, ~df[c].astype(np.int64).between(0, episodes), "not a count of the row's episodes")
               for c in ("capped", "baseline_capped")]
    for column, bad, problem in checks:
        if bad.any():
            row = int(bad.to_numpy().nonzero()[0][0]) + 2
            raise ResultsError(f"{path}: line {row}, column {column!r}: {problem}")
