"""paper.md's labels table: what each label says a teacher's inputs encode beyond the information protocol, and the
teachers of the committed studies that carry it, read from what each run's manifest records them handed."""

from __future__ import annotations

from pathlib import Path

from curgen.analysis.added import priors
from curgen.report.tables import handed_text, in_registry_order
from curgen.results import load

ENCODES = {"nothing": "the protocol alone: the CMDP's observation (the student's Q-table, the target's "
                       "coordinates), each cell's room, each source task's cells",
           "symmetry": "the square's 8 symmetries: the canonical frame, or features invariant under them",
           "map": "how the rooms connect: doors, adjacency, room paths",
           "model": "the world's transition model, or an evaluation of the student that costs no student step",
           "design": "a curriculum designed by hand from the map"}
"""What each word of a label (`curgen.catalog.PRIORS`, and 'nothing' for a blind teacher) says a teacher's inputs
encode beyond the protocol."""
LABELLED = ("zero-shot", "teachers", "representation")
"""The experiments whose teachers the labels table lists: every study that freezes a teacher on the unseen pair."""


def labels_table(results: Path) -> str:
    """What each label says a teacher's inputs encode (`ENCODES`), and the teachers of the committed studies that
    carry it (`LABELLED`, each in registry order, with the study that ran it), grouped by what they are handed."""
    found: dict[str, dict[str, list[str]]] = {}
    for experiment in LABELLED:
        teachers = in_registry_order(load(results, experiment)["teacher"])
        handed = priors(results, experiment, teachers)
        for teacher in teachers:
            found.setdefault(handed_text(teacher, handed), {}).setdefault(teacher, []).append(experiment)
    lines = ["| handed | what the inputs encode beyond the protocol | teachers that carry the label (the studies that "
             "ran them) |", "|---|---|---|"]
    for label in sorted(found, key=lambda k: (k != "nothing", k == "design", k)):
        encodes = "; ".join(ENCODES.get(word, "not stated") for word in label.split(" + "))
        listed = ", ".join(f"`{t}` ({', '.join(studies)})" for t, studies in found[label].items())
        lines.append(f"| {label} | {encodes} | {listed} |")
    return "\n".join(lines)
