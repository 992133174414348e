"""CSV schemas, atomic writes and validated reads of results.

Every CSV under results/ is tidy long format with a fixed, ordered set of columns. A read checks the columns,
their types and that the file is not empty, and raises `ResultsError` with one line naming the file and the
problem: a damaged CSV is reported, never read as data.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pandas as pd

# Column -> dtype kind: "i" integer, "f" float, "b" bool, "s" string.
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
    # The curriculum search (curgen/search.py, which documents each column). It lives here, beside the others,
    # so that figures/search.py can read the CSV without importing the student.
    "search": {
        "reading": "s", "goal_reward": "f", "stage": "s", "kind": "s", "task": "i", "relation": "s", "pair": "s",
        "seed": "i", "runs": "i", "curriculum": "s", "n_sources": "i", "source_steps": "i", "target_steps": "i",
        "cost": "i", "baseline_cost": "i", "capped": "b",
    },
}
"""Schema of each kind of CSV. Every experiment's CSV has the schema of its kind (see `schema_of`)."""


_UMASK = os.umask(0)
os.umask(_UMASK)


class ResultsError(ValueError):
    """A results file is missing, damaged or does not match its schema."""


def schema_of(experiment: str) -> dict[str, str]:
    """Schema of the CSV of ``experiment``."""
    return SCHEMAS[experiment] if experiment in ("baseline", "search") else SCHEMAS["curriculum"]


def conform(df: pd.DataFrame, schema: dict[str, str]) -> pd.DataFrame:
    """``df`` with exactly the schema's columns, in order, cast to their types."""
    missing = [c for c in schema if c not in df.columns]
    if missing:
        raise ResultsError(f"missing columns {missing}")
    casts = {"i": "int64", "f": "float64", "b": "bool", "s": "str"}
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
    """Conform ``df`` to ``schema`` and write it atomically."""
    write_atomic(path, to_csv_bytes(conform(df, schema)))


def read_csv(path: Path, schema: dict[str, str], rows: int | None = None) -> pd.DataFrame:
    """Read and validate a results CSV; ``rows``, if given, is the row count it must have."""
    path = Path(path)
    if not path.is_file():
        raise ResultsError(f"{path}: file not found (run `python replicate.py` to create it)")
    try:
        df = pd.read_csv(path, keep_default_na=False, dtype={c: str for c, k in schema.items() if k == "s"})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise ResultsError(f"{path}: not a readable CSV ({str(error).splitlines()[0]})") from None
    if list(df.columns) != list(schema):
        raise ResultsError(f"{path}: columns {list(df.columns)} do not match the schema {list(schema)}")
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
        else:
            bad = values.eq("")
        if bad.any():
            row = int(bad.to_numpy().nonzero()[0][0]) + 2
            raise ResultsError(f"{path}: line {row}, column {column!r}: bad value {values[bad].iloc[0]!r}")
    return conform(df.assign(**{c: df[c].astype(str).eq("True") for c, k in schema.items() if k == "b"}),
                   schema)
