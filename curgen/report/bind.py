"""Sentences bound to findings: the check that paper.md's and README.md's conclusions follow their numbers.

A sentence states a finding (`curgen.analysis.findings`) by carrying, right after it, a marker

    ... is not shown cheaper than target-only on any seed set. <!-- finding paper-zero-shot-holds: 0 of 3 -->

which renders as nothing and says which finding the sentence rests on and what value it states. `check` computes
every finding a text names and lists each sentence whose stated value the results no longer give; `unbound` lists
the sentences of a *bound region* that carry no marker. The bound regions are where a reader takes the report's
conclusions from: the title, the summary's results, each body section's opening answer, every bold conclusion of
the body, the Discussion, and README's opening paragraph. `python -m curgen.report --write` refuses to write a
report that `check` faults, and tests/test_paper.py runs both on the committed files.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

from curgen.analysis import findings
from curgen.report import REPO

MARKER = re.compile(r"<!-- finding (?P<name>[\w-]+): (?P<value>[^>]*?) -->")
"""A finding's marker: its name and the value the sentence before it states."""
BLOCK = re.compile(r"<!-- report:[\w-]+ -->\n.*?<!-- /report -->", re.DOTALL)
SENTENCE_END = re.compile(r"(?<!\bal\.)(?<!\bEq\.)(?<!\be\.g\.)(?<!\bi\.e\.)(?<!\bvs\.)"
                          r"(?:(?<=[.!?])|(?<=[.!?]\*\*)|(?<=[.!?]\")|(?<=[.!?]\)))\s+(?=[^\s\d])")
"""A full stop, question or exclamation mark, perhaps closing bold, a quote or a bracket, before a word; not
the stop of an abbreviation the report uses ("et al.", "Eq.")."""
QUESTIONS = ("## Do the paper's claims replicate?", "## Why the paper's teacher fails",
             "## What is attainable", "## What carries a curriculum to unseen tasks?")
"""The body's sections that answer a reader's question: each opens with its answer, every sentence bound."""
DISCUSSION = "## Discussion"
README_OPENING = "curgen replicates"
"""README's opening paragraph, bound sentence by sentence, starts with these words."""
MARKER_LINE = re.compile(r"(?:\s*<!-- finding [^>]*-->)+\s*")
"""A line of markers alone: after the title, the markers the title's claim rests on."""
BOLD = re.compile(r"\*\*(?P<text>[^*]+?[.!?])\*\*")
"""A bold sentence: in the body, a conclusion a reader skims for (a label is a heading, not bold)."""


class Fault(NamedTuple):
    """A sentence that does not follow its numbers, or a conclusion left unbound."""

    where: str
    """File and line."""
    sentence: str
    message: str

    def __str__(self) -> str:
        shown = self.sentence if len(self.sentence) <= 100 else self.sentence[:97] + "..."
        return f"{self.where}: {shown!r}: {self.message}"


def sentences(text: str) -> list[str]:
    """The sentences of ``text``'s paragraphs and list items, their markers kept; tables, figures, headings and
    indented code are not prose."""
    paragraphs, current = [], []
    for line in text.splitlines() + [""]:
        stripped = line.strip()
        if not stripped or stripped.startswith(("|", "![", "<sub>", "#", "<!-- report", "<!-- /report")) \
                or line.startswith("    "):
            paragraphs.append(" ".join(current))
            current = []
            continue
        if stripped.startswith("- "):
            paragraphs.append(" ".join(current))
            current, stripped = [], stripped[2:]
        current.append(stripped)
    out = []
    for paragraph in paragraphs:
        for piece in SENTENCE_END.split(paragraph):
            # A marker after a sentence's stop belongs to that sentence, not to the next.
            while out and (m := re.match(r"\s*(<!-- finding [^>]*-->)\s*", piece)) and piece:
                out[-1] += " " + m.group(1)
                piece = piece[m.end():]
            if piece.strip():
                out.append(piece.strip())
    return out


def plain(sentence: str) -> str:
    """A sentence without its markers."""
    return MARKER.sub("", sentence).strip()


def _line_of(text: str, fragment: str) -> int:
    """The line of ``text`` on which ``fragment`` (a sentence whose line breaks were read as spaces) begins."""
    words = fragment.split()[:8]
    found = re.search(r"\s+".join(re.escape(w) for w in words), text) if words else None
    return text.count("\n", 0, found.start()) + 1 if found else 0


def check(text: str, results: Path, roster, where: str = "paper.md",
          computed: dict[str, findings.Finding] | None = None) -> list[Fault]:
    """The sentences of ``text`` whose markers state a value the results do not give, or name no finding."""
    named = {m.group("name") for m in MARKER.finditer(text)}
    unknown = sorted(named - set(findings.FINDINGS))
    found = computed if computed is not None else findings.compute(results, roster, sorted(named - set(unknown)))
    faults = []
    for sentence in sentences(BLOCK.sub("", text)):
        for m in MARKER.finditer(sentence):
            name, stated = m.group("name"), m.group("value")
            line = f"{where}:{_line_of(text, plain(sentence) or m.group(0))}"
            if name in unknown:
                faults.append(Fault(line, plain(sentence), f"finding {name!r} is unknown"))
            elif name not in found:
                faults.append(Fault(line, plain(sentence), f"finding {name!r} has no results to compute it from"))
            elif found[name].value != stated:
                faults.append(Fault(line, plain(sentence), f"states finding {name} = {stated!r}, but the results "
                                    f"give {found[name].value!r} ({found[name].evidence})"))
    return faults


def _section(text: str, heading: str) -> str:
    """The text of the section under ``heading`` (a '## ' line) to the next '## ' heading."""
    start = text.index(heading)
    end = text.find("\n## ", start + len(heading))
    return text[start + len(heading):end if end >= 0 else len(text)]


def _opening(section: str) -> str:
    """A section's first paragraph of prose (before its first table, figure, list or sub-heading)."""
    paragraph = []
    for line in section.strip("\n").splitlines():
        if not line.strip() or line.startswith(("|", "![", "#", "<!-- report", "- ")):
            if paragraph:
                break
            continue
        paragraph.append(line)
    return "\n".join(paragraph)


def regions(paper: str, readme: str) -> dict[str, str]:
    """Name -> text of every bound region: the title (with the marker line after it), the summary's results, each
    question section's opening, the body's bold conclusions, the Discussion and README's opening paragraph."""
    lines = paper.splitlines()
    markers = lines[1] if len(lines) > 1 and MARKER_LINE.fullmatch(lines[1]) else ""
    summary = _section(paper, "## Summary")
    results = summary[summary.index("**Results.**"):]
    out = {"title": f"{lines[0].removeprefix('# ').rstrip('.')}. {markers}".strip(),
           "summary's results": results[:results.index("\n\n")]}
    for heading in QUESTIONS:
        out[f"opening of {heading[3:]!r}"] = _opening(_section(paper, heading))
    # The threats are caveats, each under a bold name, not conclusions.
    body = paper[paper.index("## The paper in brief"):paper.index("## Threats to validity")]
    bold = []
    for sentence in sentences(BLOCK.sub("", body)):
        for m in BOLD.finditer(sentence):
            if len(m.group("text").split()) > 3:
                bold.append(sentence)
                break
    out["the body's bold conclusions"] = "\n\n".join(bold)
    out["Discussion"] = _section(paper, DISCUSSION)
    opening = readme[readme.index(README_OPENING):]
    out["README's opening paragraph"] = opening[:opening.index("\n\n")]
    return out


LABEL = re.compile(r"\*\*[^*]+\*\*")
"""A bold label alone, such as a summary field's name: a name, not a conclusion."""


def unbound(paper: str, readme: str) -> list[Fault]:
    """The sentences of a bound region (`regions`) that carry no finding's marker; a bold label alone is none."""
    faults = []
    for region, text in regions(paper, readme).items():
        for sentence in sentences(BLOCK.sub("", text)):
            if not MARKER.search(sentence) and not LABEL.fullmatch(sentence):
                faults.append(Fault(region, plain(sentence), "a conclusion bound to no finding"))
    return faults


def check_all(results: Path, roster, paper: str | None = None, readme: str | None = None) -> list[Fault]:
    """Every fault of paper.md and README.md (or the texts given): stated values the results do not give, and
    unbound conclusions."""
    paper = (REPO / "paper.md").read_text() if paper is None else paper
    readme = (REPO / "README.md").read_text() if readme is None else readme
    named = {m.group("name") for text in (paper, readme) for m in MARKER.finditer(text)} & set(findings.FINDINGS)
    computed = findings.compute(results, roster, sorted(named))
    return (check(paper, results, roster, "paper.md", computed) + check(readme, results, roster, "README.md", computed)
            + unbound(paper, readme))

