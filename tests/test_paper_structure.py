"""paper.md reads in one pass: its title and a short summary give the verdict before the headline table, the
body is short, its sentences too, and every term of it is defined before it is used; every committed figure is
shown; neither paper.md nor the README carries tracker numbers or working notes; and the prose quotes no
measured number of its own. tests/test_paper.py checks the generated blocks' bodies; this file checks the prose
around them."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import pytest

from curgen.report import bind
from curgen.report.bind import MARKER

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "paper.md"
BLOCK = re.compile(r"<!-- report:[\w-]+ -->\n.*?<!-- /report -->", re.DOTALL)

SUMMARY_MAX_LINES = 30
"""The summary's own lines, from its heading to the next section's."""
TITLE_MAX_WORDS = 25
SUMMARY_FIELDS = ("**Scope.**", "**What was done.**", "**Results.**", "**What was easy.**",
                  "**What was difficult.**", "**Choices the paper leaves open that change the answer.**")
"""The fields a replication report's summary gives, in this order."""
BODY_START, BODY_END = "## The paper in brief", "## Appendix A"
"""The main body runs from its first section to the first appendix."""
BODY_MAX_LINES = 500
"""At most 500 lines: long tables, the literal reading's detail and provenance belong in the appendices."""
SENTENCE_MAX_WORDS = 40
"""A sentence a reader takes in at once; longer ones are split, in the body and the appendices alike."""

GLOSSARY: tuple[tuple[str, str, str], ...] = (
    # (name, a regex for any use of the term, a regex for the prose that defines it)
    ("CMDP", r"\bCMDP\b", r"curriculum MDP \(CMDP\)"),
    ("room pair", r"\broom pairs?\b", r"A \*room pair\* `A>B`"),
    ("Eq. 2", r"\bEq\. 2\b", r"the paper's Eq\. 2, the student's convergence criterion"),
    ("static source", r"\bstatic sources?\b", r"The eight \*static sources\*"),
    ("dynamic source", r"\bdynamic sources?\b", r"The one \*dynamic source\*"),
    ("S(A>B)", r"S\([A-Z]{1,2}>[A-Z]{1,2}\)", r"`S\(A>B\)` is the static source"),
    ("D and T", r"`(?:D|T|D T)`", r"`D` the dynamic source and `T` the target"),
    ("natural curriculum", r"\bnatural curriculum\b", r"The \*natural curriculum\* is"),
    ("the cap", r"\bcap\b", r"This \*cap\* makes a curriculum at most 5 sources"),
    ("the forced step", r"\bforced step\b", r"calls it the \*forced step\*"),
    ("mask-forced", r"\bmask-forced\b", r"The `mask-forced` variant instead acts"),
    ("reading", r"\breadings?\b|`literal`|\bgoal-reward\b", r"two \*readings\* of the student's reward"),
    ("interpolation", r"\binterpolation\b", r"\*Interpolation\* \(Figure 1\(b\)\)"),
    ("extrapolation", r"\bextrapolation\b", r"\*Extrapolation\* \(Figure 1\(c\)\)"),
    ("test pair", r"\btest pair\b", r"the \*test pair\* `TL>BR`"),
    ("zero-shot", r"\bzero-shot\b", r"\*Zero-shot\*: the paper's introduction"),
    ("target-only", r"\btarget-only\b", r"\*Target-only\* is the paper's baseline"),
    ("ratio", r"\bratios?\b", r"The \*ratio\* of a curriculum is"),
    ("crossing", r"\bcrossings?\b", r"The \*crossing episode\* is"),
    ("verdict", r"\bverdicts?\b", r"\*The verdict\* follows the intervals"),
    ("goal-blind", r"\bgoal-blind\b", r"The \*goal-blind\* teacher is"),
    ("rooms-level limit", r"\brooms-level limit\b", r"The \*rooms-level limit at the cap\*"),
    ("share of attainable saving", r"\bshare of attainable saving\b", r"The \*share of attainable saving\*"),
    ("blind", r"(?<![\w-])blind\b", r"\*Blind\*, `\+symmetry`, `\+map`"),
    ("+symmetry", r"\+symmetry\b", r"\*Blind\*, `\+symmetry`, `\+map`"),
    ("per-task limit", r"\bper-task limit\b", r"\*per-task limit at the cap\*"),
    ("+map", r"(?<!symmetry)\+map\b", r"\*Blind\*, `\+symmetry`, `\+map`"),
    ("symmetries", r"(?<!\+)\bsymmetr(?:y|ies)\b", r"the square's 8 \*symmetries\*"),
    ("canonical frame", r"\bcanonical frame\b", r"the \*canonical frame\*"),
    ("limit", r"\blimits?\b", r"A \*limit\* is the cost"),
    ("stage 2", r"\bstage 2\b", r"its \*stage 2\*"),
    ("mark", r"\bmarks?\b", r"A \*mark\* is a threshold"),
    ("in-distribution", r"\bin-distribution\b", r"\*in-distribution\* share"),
)

WORKING_NOTES = ("this session", "the session's", "the other engineers", "other engineers'", "we then",
                 "until 2026", "today", "as of", "TODO", "FIXME", "XXX", "20% budget", "this project's machines",
                 "for now", "at the moment", "yesterday", "last week", "work in progress", "the brief")
"""Phrases of a working log, not of a report."""
TRACKER = re.compile(r"(?<![\w&/])#\d+\b|\b(?:issue|issues|PR|pull request|ticket|bug)\s*#?\d+\b", re.IGNORECASE)
SETUP_NUMBERS = frozenset({
    "0.1", "0.7",  # the student's epsilon, alpha and lambda
    "1.0", "0.02", "0.05",  # the DQN's exploration schedule: from 1.0 to 0.02 over a fraction 0.05
    "0.50", "0.55", "0.60", "80%",  # the thresholds the marks set, before the runs they judge
    "93%",  # the coverage a verdict's interval must reach (Appendix F)
    "0%", "100%",  # the share of attainable saving's anchors, in its definition
    "2.5%", "97.5%", "95%",  # the bootstrap's quantiles and its coverage
    "5%", "2%",  # the exploration fraction as a share, and the trace-horizon test's bound
})
"""The decimals and percentages prose may write: values that define the setup or a measure, never a result.
A measured ratio, share or interval lives in a generated block, so that it cannot drift from results/."""
NUMBER = re.compile(r"(?<![\w.`/=-])\d+(?:\.\d+)?%|(?<![\w.`/=-])\d+\.\d+(?!\.?\d)")
"""A decimal or a percentage; not a version (2.13.0), a path or an assignment in code."""
TIMING = re.compile(r"\b\d+(?:\.\d+)?\s*(?:ms|min|minutes?|seconds?|hours?|h)\b(?! ?[-=]\s*\w)")
"""A hand-written duration; durations live in the runs block and results/manifest.json."""


def paper() -> str:
    return PAPER.read_text()


def prose(text: str) -> str:
    """``text`` with every generated block's body and every finding's marker removed (test_paper.py checks the
    blocks, tests/test_findings.py the markers)."""
    return MARKER.sub("", BLOCK.sub("", text))


def body_lines() -> list[str]:
    """The main body as it stands in paper.md, generated blocks included: what a reader scrolls through."""
    text = paper()
    return text[text.index(BODY_START):text.index(BODY_END)].splitlines()


def body() -> str:
    """The main body's prose, headings blanked (a heading may name a term its section goes on to define), and
    its line breaks read as spaces, so that a definition wrapped across lines still matches."""
    text = prose(paper())
    start, end = text.index(BODY_START), text.index(BODY_END)
    return re.sub(r"\s+", " ", re.sub(r"(?m)^#+ .*$", "", text[start:end]))


def sentences(text: str) -> list[str]:
    """The sentences of ``text``'s paragraphs and list items (`curgen.report.bind.sentences`, the one splitter of
    the report's prose); tables, figures, headings and indented code are not prose."""
    return bind.sentences(text)


def test_title_carries_the_verdict():
    title = paper().splitlines()[0]
    assert title.startswith("# ") and "do not replicate" in title, title
    assert len(title[2:].split()) <= TITLE_MAX_WORDS, f"the title is {len(title[2:].split())} words"


def test_summary_is_short_and_complete():
    lines = paper().splitlines()
    start = lines.index("## Summary")
    end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("## "))
    assert end - start <= SUMMARY_MAX_LINES, f"the summary is {end - start} lines, at most {SUMMARY_MAX_LINES}"
    assert lines.index("<!-- report:labels -->") < lines.index("<!-- report:headline -->"), (
        "the labels table comes before the headline")
    summary = "\n".join(lines[start:end])
    places = [summary.find(field) for field in SUMMARY_FIELDS]
    assert -1 not in places, [f for f, p in zip(SUMMARY_FIELDS, places, strict=True) if p == -1]
    assert places == sorted(places), "the summary's fields are out of order"
    assert "after" in summary[places[-1]:] and "goal-reward" in summary[places[-1]:], (
        "the summary must say that the goal-reward reading was added after the literal reading's result was seen")


def test_headline_figure_follows_the_headline_block():
    text = paper()
    after = text[text.index("<!-- report:headline -->"):]
    after = after[after.index("<!-- /report -->") + len("<!-- /report -->"):]
    assert after.lstrip().startswith("![") and after.lstrip().split("\n")[0].endswith("](figures/headline.png)")


def test_body_is_at_most_500_lines():
    lines = body_lines()
    assert len(lines) <= BODY_MAX_LINES, f"the body is {len(lines)} lines, at most {BODY_MAX_LINES}"


def test_sentences_are_short():
    text = prose(paper())
    long = [s for s in sentences(text[text.index("## Summary"):]) if len(s.split()) > SENTENCE_MAX_WORDS]
    assert not long, f"{len(long)} sentences over {SENTENCE_MAX_WORDS} words, the first: {long[0]!r}"


def test_sentences_split_where_a_reader_stops():
    text = ('- **Bold.** Then a "quote." (A bracket.) Et al. 2017 and Eq. 2 do not end one.\n'
            "  Wrapped on.\n\n| a table. | row. |\n\n    indented code. here\n")
    assert sentences(text) == ["**Bold.**", 'Then a "quote."', "(A bracket.)",
                               "Et al. 2017 and Eq. 2 do not end one.", "Wrapped on."]


def test_body_comes_before_the_appendices():
    text = paper()
    assert text.index(BODY_START) < text.index(BODY_END)
    appendices = re.findall(r"(?m)^## Appendix ([A-Z]):", text)
    assert appendices == sorted(appendices) and appendices[0] == "A", appendices
    assert not re.search(r"(?m)^## (?!Appendix)", text[text.index(BODY_END):]), "a body section after an appendix"


@pytest.mark.parametrize(("name", "term", "definition"), GLOSSARY, ids=[g[0] for g in GLOSSARY])
def test_each_term_is_defined_before_its_first_use(name, term, definition):
    text = body()
    defined = re.search(definition, text)
    assert defined, f"{name}: no definition matching {definition!r} in the body"
    first = re.search(term, text)
    assert first.start() >= defined.start(), (
        f"{name} is used before it is defined: {text[max(0, first.start() - 80):first.end() + 40]!r}")


def committed_figures() -> list[str]:
    listed = subprocess.run(["git", "ls-files", "figures/*.png"], cwd=REPO, capture_output=True, text=True,
                            check=True).stdout.split()
    return [Path(name).name for name in listed]


def test_every_committed_figure_is_embedded():
    text = paper()
    figures = committed_figures()
    assert figures, "git lists no figures"
    missing = [name for name in figures if f"](figures/{name})" not in text]
    assert not missing, f"committed figures paper.md does not show: {missing}"


def working_notes(text: str) -> list[str]:
    """The tracker items and working-log phrases (`TRACKER`, `WORKING_NOTES`) that ``text`` holds."""
    found = [m.group(0) for m in TRACKER.finditer(text)]
    return found + [phrase for phrase in WORKING_NOTES
                    if re.search(rf"(?<!\w){re.escape(phrase)}(?!\w)", text, 0 if phrase.isupper() else re.IGNORECASE)]


DOCUMENTS = ("paper.md", "README.md", *sorted(str(p.relative_to(REPO)) for p in (REPO / "docs").glob("*.md")),
             "scripts/teachers-tuning.md")
"""Every document of the repository a reader opens."""


@pytest.mark.parametrize("document", DOCUMENTS)
def test_no_tracker_numbers_or_working_notes(document):
    notes = working_notes((REPO / document).read_text())
    assert not notes, f"{document} reads as a working log or names tracker items: {notes}"


def docstrings(path: Path) -> list[tuple[int, str]]:
    """(line, text) of every string statement of a Python file: module, class, function and attribute docstrings."""
    tree = ast.parse(path.read_text())
    return [(node.lineno, node.value.value) for node in ast.walk(tree)
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str)]


def test_no_docstring_reads_as_a_working_log():
    """The code speaks of itself: no docstring names a tracker item or reads as a log of its own making."""
    sources = [p for folder in ("curgen", "figures", "scripts", "tests") for p in sorted((REPO / folder).rglob("*.py"))]
    found = [f"{path.relative_to(REPO)}:{line}: {notes}" for path in [*sources, REPO / "replicate.py"]
             for line, text in docstrings(path) if (notes := working_notes(text))]
    assert not found, found


def test_the_working_notes_scan_sees_a_log_and_a_tracker_number():
    assert working_notes("Fixed in this session, see #12.") == ["#12", "this session"]
    assert working_notes("The student's Q-table carries from task to task.") == []


def test_prose_quotes_no_measured_number():
    found = sorted({m.group(0) for m in NUMBER.finditer(prose(paper()))} - SETUP_NUMBERS)
    assert not found, f"numbers in paper.md's prose that no generated block gives: {found}"


def test_a_hand_written_ratio_is_caught():
    assert {m.group(0) for m in NUMBER.finditer("it costs 0.556 of target-only, 89% of the saving")} == {
        "0.556", "89%"}
    assert not list(NUMBER.finditer("in `v1.2`, seeds 0..9, torch 2.13.0, x=0.5"))


def test_prose_writes_no_timings():
    found = [m.group(0) for m in TIMING.finditer(prose(paper()))]
    assert not found, f"hand-written durations in paper.md's prose: {found}"
