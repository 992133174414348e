"""A teacher of one's own beside the committed teachers study, on the same seeds, without rerunning the study: the
rows of a run of that teacher alone on the study's seeds, targets and paired student seeds
(``python replicate.py --teacher FILE.py:FACTORY --only teachers --out RUN``, RUN/results/teachers.csv.gz), checked
to pair with the study's natural curriculum (`pairing_error`) and joined to the study's rows (`joined`); and what
each teacher of a results folder is handed, as its run recorded it (`priors`).

Pairing is what every comparison of the study rests on: a ratio to target-only divides by the paired target-only
cost of each episode, and a ratio against the natural curriculum pairs seeds. So the added rows must hold the
natural curriculum's experiments, readings, seeds and episodes, and on each (experiment, reading, seed, episode)
its target task, phase and paired target-only cost; anything else is refused in one line naming what differs.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import NamedTuple

import pandas as pd

from curgen import catalog
from curgen.analysis.labels import seeds_text
from curgen.results import csv_path, load

STUDY = "teachers"
"""The experiment whose rows a teacher of one's own is added to."""
REFERENCE = "natural"
"""The curriculum of the study the added rows must pair with: it runs every test of the study on every seed."""
KEY = ("experiment", "reading", "seed", "episode")
"""The columns naming one episode of one run."""
PAIRED = ("task", "phase", "baseline_cost")
"""What the added rows must share with the reference's on each episode of `KEY`: the target, the phase it is
measured in and the paired target-only cost (steps)."""

Priors = tuple[str, ...] | None
"""What a teacher is handed beyond the protocol, in the words of `curgen.catalog.PRIORS`: () for a blind teacher,
None where its author did not say."""


def priors(results: Path, experiment: str, names: Iterable[str]) -> dict[str, Priors]:
    """Each teacher of ``names`` -> what it is handed, as results/manifest.json records it for ``experiment`` (its
    ``handed`` map, written by the run, `curgen.run.provenance`); where the manifest has no word for it, a
    built-in teacher's from `curgen.catalog`, and None (not stated) for any other. Raises ValueError, one line,
    for a recorded word outside `curgen.catalog.PRIORS`."""
    path = Path(results) / "manifest.json"
    recorded: dict = {}
    if path.exists():
        try:
            entry = json.loads(path.read_text()).get("experiments", {}).get(experiment, {})
        except (json.JSONDecodeError, UnicodeDecodeError, AttributeError) as error:
            raise ValueError(f"{path}: cannot read it as a manifest ({error})") from None
        recorded = (entry.get("handed") or {}) if isinstance(entry, dict) else {}
    found: dict[str, Priors] = {}
    for name in dict.fromkeys(names):
        if name in recorded:
            words = recorded[name]
            if words is not None and (not isinstance(words, list) or any(w not in catalog.PRIORS for w in words)):
                raise ValueError(f"{path}: {experiment}'s teacher {name!r} is handed {words!r}, not a list of the "
                                 f"priors {list(catalog.PRIORS)}")
            found[name] = None if words is None else tuple(words)
        elif name in catalog.BY_NAME:
            found[name] = catalog.BY_NAME[name].handed
        else:
            found[name] = None
    return found


def _span(values) -> str:
    """A set of seeds or episodes as text ('10..19'); 'none' for an empty one."""
    return seeds_text(values) or "none"


def _cell(value) -> str:
    """A value of a results column as text: a string quoted, a number as it is written in the CSV."""
    return repr(str(value)) if isinstance(value, str) else str(int(value))


def pairing_error(reference: pd.DataFrame, added: pd.DataFrame) -> str | None:
    """What keeps one teacher's rows ``added`` from pairing with the reference curriculum's ``reference`` (both in
    the curriculum schema): the first of their experiments, readings, seeds per (experiment, reading), episodes per
    (experiment, reading, seed), repeated episodes, and then per `PAIRED` column the episodes on which it differs,
    as one line; None where they pair."""
    def ordered(column: str, rows: pd.DataFrame) -> list:
        return list(dict.fromkeys(rows[column]))

    mine, theirs = ordered("experiment", added), ordered("experiment", reference)
    if set(mine) != set(theirs):
        return f"experiments {mine} against {theirs}"
    mine, theirs = ordered("reading", added), ordered("reading", reference)
    if set(mine) != set(theirs):
        return f"readings {mine} against {theirs}"
    seeds = {key: set(part["seed"]) for key, part in reference.groupby(["experiment", "reading"], sort=False)}
    for (experiment, reading), part in added.groupby(["experiment", "reading"], sort=False):
        if set(part["seed"]) != seeds.get((experiment, reading), set()):
            return (f"seeds {_span(part['seed'])} against {_span(seeds.get((experiment, reading), ()))} "
                    f"({experiment}, {reading})")
    key = list(KEY)
    repeated = added[added.duplicated(key)]
    if not repeated.empty:
        first = repeated.iloc[0]
        return (f"episode {first['episode']} appears {int(added.duplicated(key, keep=False).sum())} times over "
                f"({first['experiment']}, {first['reading']}, seed {first['seed']})")
    both = added[[*key, *PAIRED]].merge(reference[[*key, *PAIRED]], on=key, how="outer", suffixes=("", "_ref"),
                                        indicator=True)
    unmatched = both[both["_merge"] != "both"]
    if not unmatched.empty:
        experiment, reading, seed = unmatched.iloc[0][["experiment", "reading", "seed"]]
        at = (added["experiment"] == experiment) & (added["reading"] == reading) & (added["seed"] == seed)
        at_ref = ((reference["experiment"] == experiment) & (reference["reading"] == reading)
                  & (reference["seed"] == seed))
        return (f"episodes {_span(added.loc[at, 'episode'])} against {_span(reference.loc[at_ref, 'episode'])} "
                f"({experiment}, {reading}, seed {seed})")
    for column in PAIRED:
        differs = both[both[column] != both[f"{column}_ref"]]
        if not differs.empty:
            first = differs.sort_values(key).iloc[0]
            return (f"{column} differs on {len(differs)} of {len(both)} episodes, first ({first['experiment']}, "
                    f"{first['reading']}, seed {first['seed']}, episode {first['episode']}): "
                    f"{_cell(first[column])} against {_cell(first[f'{column}_ref'])}")
    return None


class Joined(NamedTuple):
    """The teachers study's rows with the rows of teachers of one's own added (`joined`)."""

    rows: pd.DataFrame
    """The study's rows, then the added ones (the curriculum schema)."""
    added: tuple[str, ...]
    """The added teachers' labels, in order of first appearance."""
    handed: dict[str, Priors]
    """Every teacher of ``rows`` -> what it is handed (`priors`: the study's from its manifest, the added ones'
    from the added folder's)."""


def joined(results: Path, added: Path | None = None) -> Joined:
    """The teachers study of ``results`` (results/teachers.csv.gz) and, from the results folder ``added``, the
    rows of teachers run alone on its seeds (added/teachers.csv.gz), each checked to pair with the study's natural
    curriculum (`pairing_error`). Raises ValueError, one line, for an added label that is a built-in teacher's or
    one of the study's, or rows that do not pair; `curgen.results.ResultsError` for a file missing or damaged."""
    study = load(results, STUDY)
    handed = priors(results, STUDY, study["teacher"])
    if added is None:
        return Joined(study, (), handed)
    rows = load(added, STUDY)
    where = csv_path(added, STUDY)
    labels = tuple(dict.fromkeys(rows["teacher"]))
    for label in labels:
        if label in catalog.BY_NAME or label in handed:
            raise ValueError(f"{where}: teacher {label!r} is a built-in teacher's label (or one of the study's): "
                            "run your teacher under a name of its own")
    reference = study[study["teacher"] == REFERENCE]
    if reference.empty:
        raise ValueError(f"{csv_path(results, STUDY)} holds no {REFERENCE} curriculum to pair {where} with")
    for label in labels:
        error = pairing_error(reference, rows[rows["teacher"] == label])
        if error is not None:
            raise ValueError(f"{where}: teacher {label!r} does not pair with the teachers study's {REFERENCE} "
                            f"curriculum in {csv_path(results, STUDY)}: {error}")
    return Joined(pd.concat([study, rows], ignore_index=True), labels, {**handed, **priors(added, STUDY, labels)})

