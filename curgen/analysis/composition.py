"""What the teacher teaches: the tasks of each executed curriculum sorted by what they do for the episode's
target, by position in the curriculum and by stage of training, from the curriculum CSVs alone.

A curriculum (CSV column ``curriculum``) lists the executed tasks in order, e.g. ``S(TR>BR) D T``. Relative
to the episode's target (start cell start_x, start_y; goal cell goal_x, goal_y) each task is one of KINDS:

    on path    a static source S(a>b) whose move a -> b is a door of some shortest room path from the
               target's start room to its goal room (same room: no door; adjacent rooms: the one door;
               diagonal rooms: both two-door paths, so four moves count)
    off path   any other static source, so every static source of a target within one room
    dynamic    D, the dynamic source: the goal's room with every corridor out of it blocked
    target     T, the target itself

The natural curriculum (`curgen.teachers.fixed.natural_actions`) is on-path sources, then D, then T, by design.
Beside the kinds: the most frequent curricula (`shares`), how often a curriculum repeats its most frequent source
(`most_repeated`), and which episodes are a run's first with their target (`first_visit`).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd

from curgen import results
from curgen.analysis.selection import study_only
from curgen.analysis.stats import LAST
from curgen.config import CMDPConfig
from curgen.world import gridworld as gw

KINDS = ("on path", "off path", "dynamic", "target")
"""The kinds of task in a curriculum, relative to the episode's target; a kind's code is its index here."""
N_POSITIONS = CMDPConfig().max_sources + 1
"""Positions a curriculum can have: up to max_sources (5) sources, then the target."""

EARLY = 200
"""The early span: the first this many CMDP episodes of each run."""
LATE = LAST
"""The late span: the last this many CMDP episodes of each run, those the repo's cost ratios are taken
over."""
SPANS = ("early", "late")
"""The training spans, in table and figure order."""

RUN = ("experiment", "teacher", "reading", "seed")
"""Columns that identify one run: one teacher learning (or a fixed curriculum playing) from episode 0."""
SHARES = ("on_path", "off_path", "dynamic")
"""Summary columns: shares of the source actions, one per source kind (KINDS[:3])."""

# The tokens of a curriculum string; a token's id is its index. The static sources' names are those that
# gridworld.static_source gives its tasks, in STATIC_SOURCES order.
_TOKENS = gw.TASK_NAMES
_TOKEN_ID = {token: i for i, token in enumerate(_TOKENS)}
_N_STATIC = len(gw.STATIC_SOURCES)


def on_path_moves(start_room: int, goal_room: int) -> frozenset[tuple[int, int]]:
    """The static sources (room, adjacent room), as in gridworld.STATIC_SOURCES, whose move is a door of some
    shortest room path from start_room to goal_room: none, one, or four (both paths between diagonal rooms)."""
    total = gw.room_distance(start_room, goal_room)
    return frozenset((a, b) for a, b in gw.STATIC_SOURCES
                     if gw.room_distance(start_room, a) + 1 + gw.room_distance(b, goal_room) == total)


def static_on_path(on_path: float, off_path: float) -> float:
    """The share of a group's static sources that are on path, from its shares of all source actions on and off
    path: what `on_path_chance` is the chance level of (NaN where it played no static source)."""
    static = on_path + off_path
    return on_path / static if static > 0 else float("nan")


def on_path_chance(rel: str) -> float:
    """Share of the static sources that are on path for a target of room relation ``rel`` ('same',
    'adjacent', 'diagonal'): what a teacher blind to the target would score, picking sources uniformly."""
    if rel not in gw.RELATIONS:
        raise ValueError(f"unknown room relation {rel!r}: relations are {', '.join(gw.RELATIONS)}")
    # RELATIONS is ordered by doors apart (same 0, adjacent 1, diagonal 2), and every pair of rooms that far
    # apart has as many on-path moves, so any one pair gives the chance.
    doors = gw.RELATIONS.index(rel)
    start, goal = next((s, g) for s in range(4) for g in range(4) if gw.room_distance(s, g) == doors)
    return len(on_path_moves(start, goal)) / len(gw.STATIC_SOURCES)


def _kind_table() -> np.ndarray:
    """Kind code of every (start room, goal room, token id), int8 (4, 4, len(_TOKENS))."""
    table = np.empty((4, 4, len(_TOKENS)), dtype=np.int8)
    for s in range(4):
        for g in range(4):
            on = on_path_moves(s, g)
            table[s, g, :_N_STATIC] = [KINDS.index("on path" if move in on else "off path")
                                       for move in gw.STATIC_SOURCES]
    table[:, :, _TOKEN_ID["D"]] = KINDS.index("dynamic")
    table[:, :, _TOKEN_ID["T"]] = KINDS.index("target")
    return table


_KIND_TABLE = _kind_table()


def kind_of(token: str, start_room: int, goal_room: int) -> str:
    """The kind (one of KINDS) of one curriculum token, e.g. 'S(TL>TR)', for a target from start_room to
    goal_room (0 TL, 1 TR, 2 BL, 3 BR)."""
    return KINDS[_KIND_TABLE[start_room, goal_room, _token_id(token)]]


def _token_id(token: str) -> int:
    try:
        return _TOKEN_ID[token]
    except KeyError:
        raise ValueError(f"unknown curriculum task {token!r}: tasks are {', '.join(_TOKENS)}") from None


def _token_ids(curricula: pd.Series) -> np.ndarray:
    """Token ids of each curriculum string, int64 (n, N_POSITIONS), -1 past the curriculum's end. Parsed once
    per distinct string: a run repeats a few thousand curricula over its episodes."""
    codes, uniques = pd.factorize(curricula, sort=False)
    table = np.full((len(uniques), N_POSITIONS), -1, dtype=np.int64)
    for row, text in enumerate(uniques):
        tokens = text.split()
        if len(tokens) > N_POSITIONS:
            raise ValueError(f"curriculum {text!r} has {len(tokens)} tasks: at most {N_POSITIONS} "
                             f"({N_POSITIONS - 1} sources, then the target)")
        table[row, : len(tokens)] = [_token_id(token) for token in tokens]
    return table[codes]


def kind_codes(df: pd.DataFrame) -> np.ndarray:
    """Kind code (index into KINDS) of each task of each row's curriculum, int8 (len(df), N_POSITIONS), -1
    past the curriculum's end. ``df`` needs the columns curriculum, start_x, start_y, goal_x, goal_y."""
    tokens = _token_ids(df["curriculum"])
    start = gw.ROOM_OF[gw.cell_index(df["start_x"].to_numpy(), df["start_y"].to_numpy())]
    goal = gw.ROOM_OF[gw.cell_index(df["goal_x"].to_numpy(), df["goal_y"].to_numpy())]
    codes = _KIND_TABLE[start[:, None], goal[:, None], np.maximum(tokens, 0)]
    return np.where(tokens >= 0, codes, -1).astype(np.int8)


def _shares(codes: np.ndarray) -> np.ndarray:
    """position_shares of already computed kind codes (n, N_POSITIONS)."""
    if len(codes) == 0:
        return np.full((len(KINDS), N_POSITIONS), np.nan)
    return np.stack([(codes == k).mean(axis=0) for k in range(len(KINDS))]).astype(np.float64)


def position_shares(df: pd.DataFrame) -> np.ndarray:
    """Share of the rows (episodes) of ``df`` whose curriculum has kind KINDS[k] at position p (0-based),
    float64 (len(KINDS), N_POSITIONS). Column p sums to the share of curricula at least p + 1 tasks long, so
    column 0 sums to 1; NaN everywhere when ``df`` has no rows."""
    return _shares(kind_codes(df))


def teacher_order(df: pd.DataFrame) -> list[str]:
    """The teachers of ``df`` in table and figure order: the paper's first, the natural curriculum last, the
    others (the ablation's variants) in order of first appearance."""
    teachers = list(df["teacher"].unique())  # unique keeps the order of first appearance
    return ([t for t in teachers if t == "paper"] + [t for t in teachers if t not in ("paper", "natural")]
            + [t for t in teachers if t == "natural"])


def shares(curricula: pd.Series, top: int) -> pd.Series:
    """The ``top`` most frequent curricula of ``curricula`` -> their share of it, most frequent first (ties in
    order of first appearance, whether the column is text or categorical)."""
    return curricula.astype(str).value_counts(normalize=True).head(top)


def most_repeated(curricula: pd.Series) -> np.ndarray:
    """int64 (len(curricula),): how many times each curriculum's most frequent source appears (0 for the target
    alone); each distinct curriculum is counted once."""
    codes, uniques = pd.factorize(curricula)
    return np.array([max(Counter(t for t in c.split() if t != "T").values(), default=0) for c in uniques],
                    dtype=np.int64)[codes]


def first_visit(df: pd.DataFrame) -> pd.Series:
    """Whether each row is its run's first episode with that target, bool aligned with ``df``: a run is one
    (experiment, teacher, reading, seed) (RUN), its episodes taken in order."""
    ordered = df.sort_values("episode", kind="stable")
    return ~ordered.duplicated([*RUN, "task"]).reindex(df.index)


def span_mask(df: pd.DataFrame, span: str) -> np.ndarray:
    """Rows of ``df`` in a training span (one of SPANS) of their run (see RUN), bool (len(df),): 'early',
    the first EARLY episodes; 'late', the last LATE. In a run shorter than EARLY + LATE episodes the spans
    overlap."""
    episode = df["episode"]
    runs = df.groupby(list(RUN), sort=False)["episode"]
    if span == "early":
        return (episode < runs.transform("min") + EARLY).to_numpy()
    if span == "late":
        return (episode > runs.transform("max") - LATE).to_numpy()
    raise ValueError(f"unknown span {span!r}: spans are {', '.join(SPANS)}")


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (reading, teacher, span, relation) with episodes: readings in order of first appearance,
    teachers in `teacher_order`, spans in SPANS order, relations in gridworld.RELATIONS order. Columns:

        reading, teacher, span, relation   the group
        episodes       int, rows (CMDP episodes) in the group
        mean_sources   float, mean number of sources per curriculum (column n_sources)
        target_first   float, share of curricula that train the target first (no source at all)
        on_path, off_path, dynamic   float, shares of all the group's source actions (curriculum tasks
                       before T) that are of each kind; they sum to 1, NaN when the group has no source
    """
    codes = kind_codes(df)
    n_sources = df["n_sources"].to_numpy()
    # String comparisons over the whole frame are the slow part: each is done once, not once per group.
    spans = {span: span_mask(df, span) for span in SPANS}
    relations = {rel: (df["relation"] == rel).to_numpy() for rel in gw.RELATIONS}
    teachers = {teacher: (df["teacher"] == teacher).to_numpy() for teacher in teacher_order(df)}
    rows = []
    for reading in df["reading"].unique():
        in_reading = (df["reading"] == reading).to_numpy()
        for teacher, in_teacher in teachers.items():
            group = in_reading & in_teacher
            for span in SPANS:
                for rel in gw.RELATIONS:
                    mask = group & spans[span] & relations[rel]
                    if not mask.any():
                        continue
                    part = codes[mask]
                    counts = np.array([(part == k).sum() for k in range(len(SHARES))], dtype=np.float64)
                    total = counts.sum()
                    shares = counts / total if total else np.full(len(SHARES), np.nan)
                    rows.append({"reading": reading, "teacher": teacher, "span": span, "relation": rel,
                                 "episodes": int(mask.sum()),
                                 "mean_sources": float(n_sources[mask].mean()),
                                 "target_first": float((part[:, 0] == KINDS.index("target")).mean()),
                                 **dict(zip(SHARES, shares.tolist(), strict=True))})
    columns = ["reading", "teacher", "span", "relation", "episodes", "mean_sources", "target_first", *SHARES]
    return pd.DataFrame(rows, columns=columns)


def load(results_dir: Path) -> pd.DataFrame:
    """The interpolation rows (experiment 'interpolation') of results_dir's interpolation (the paper's
    teacher), ablation (its variants), teachers (those from the literature) and natural (the hand-designed
    curriculum) CSVs, concatenated in that order; teachers and natural are skipped when absent, as in a run
    without those studies. Raises curgen.results.ResultsError when interpolation or ablation is missing or
    damaged."""
    results_dir = Path(results_dir)
    names = ["interpolation", "ablation"] + [name for name in ("teachers", "natural")
                                             if results.csv_path(results_dir, name).exists()]
    # The teachers study's own runs of the paper's teacher and the natural curriculum are on other seeds than
    # the main runs': beside those, only its other teachers are taken.
    frames = [study_only(results.load(results_dir, name)) if name == "teachers" else results.load(results_dir, name)
              for name in names]
    return pd.concat([f[f["experiment"] == "interpolation"] for f in frames], ignore_index=True)
