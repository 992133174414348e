"""paper.md's and README.md's conclusions follow their numbers: every sentence bound to a finding states the value the
committed CSVs give it, every conclusion a reader takes the report's answer from is bound, and a sentence whose
numbers change fails the check, and stops ``python -m curgen.report --write``, naming the sentence and the finding."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from curgen.analysis import findings
from curgen.report import bind, cli
from curgen.report.tables import ROSTER
from curgen.results import SCHEMAS, csv_path, load, write_csv

REPO = Path(__file__).resolve().parents[1]
SENTENCE = ("Frozen after its train phase, the teacher is not shown cheaper than target-only. "
            "<!-- finding paper-zero-shot-holds: 0 of 3 -->")


def test_every_bound_sentence_follows_its_finding():
    faults = bind.check_all(REPO / "results", ROSTER)
    assert not faults, "\n".join(str(f) for f in faults)


def test_every_conclusion_a_reader_takes_the_answer_from_is_bound():
    faults = bind.unbound((REPO / "paper.md").read_text(), (REPO / "README.md").read_text())
    assert not faults, "\n".join(str(f) for f in faults)


def test_every_question_section_and_bound_region_is_where_the_check_looks():
    found = bind.regions((REPO / "paper.md").read_text(), (REPO / "README.md").read_text())
    assert all(text.strip() for text in found.values()), [name for name, text in found.items() if not text.strip()]
    assert bind.MARKER.search(found["title"]), "the title's claim rests on no finding"


@pytest.fixture(scope="module")
def flipped(tmp_path_factory) -> Path:
    """A copy of the CSVs the paper's frozen teacher is read from, its goal-reward zero-shot costs on seeds 0..9
    its stages' steps halved: there the teacher now holds, so '0 of 3' seed sets becomes '1 of 3'."""
    folder = tmp_path_factory.mktemp("flipped")
    for name in ("zero-shot", "representation"):
        shutil.copy(csv_path(REPO / "results", name), csv_path(folder, name))
    df = load(folder, "zero-shot")
    mask = (df["teacher"] == "paper") & (df["reading"] == "goal-reward") & (df["phase"] == "zero-shot")
    for column in ("source_steps", "target_steps", "cost"):  # a stored cost is its stages' steps
        df.loc[mask, column] = df.loc[mask, column] // 2
    write_csv(df, csv_path(folder, "zero-shot"), SCHEMAS["curriculum"])
    return folder


def test_a_sentence_whose_numbers_flip_fails_naming_the_sentence_and_the_finding(flipped):
    assert findings.compute(REPO / "results", ROSTER, ["paper-zero-shot-holds"])["paper-zero-shot-holds"].value == (
        "0 of 3")
    assert bind.check(SENTENCE, REPO / "results", ROSTER) == []
    faults = bind.check(SENTENCE, flipped, ROSTER, "copy.md")
    assert len(faults) == 1
    message = str(faults[0])
    assert message.startswith("copy.md:1: 'Frozen after its train phase, the teacher is not shown cheaper")
    assert "paper-zero-shot-holds = '0 of 3'" in message and "'1 of 3'" in message


def test_the_report_refuses_to_write_a_sentence_its_numbers_no_longer_support(flipped, tmp_path, capsys):
    markdown = tmp_path / "report.md"
    markdown.write_text(SENTENCE + "\n")
    assert cli.main(["--write", str(markdown), "--results", str(flipped)]) == 1
    assert markdown.read_text() == SENTENCE + "\n"
    err = capsys.readouterr().err
    assert "paper-zero-shot-holds" in err and "not written" in err
    assert cli.main(["--write", str(markdown)]) == 0


def test_a_marker_naming_no_finding_and_an_unbound_conclusion_are_faults():
    assert "unknown" in str(bind.check("It holds. <!-- finding no-such-finding: yes -->", REPO / "results", ROSTER)[0])
    paper = (REPO / "paper.md").read_text()
    readme = "curgen replicates the paper. Its claims hold.\n\nMore.\n"
    faults = [f for f in bind.unbound(paper, readme) if f.where == "README's opening paragraph"]
    assert [f.sentence for f in faults] == ["curgen replicates the paper.", "Its claims hold."]


def test_sentences_keep_their_markers_and_split_where_a_reader_stops():
    text = ("- **Bold.** <!-- finding a: 1 --> Then a \"quote.\" (A bracket.) Et al. 2017 and Eq. 2 do not end one.\n"
            "  Wrapped on. <!-- finding b: 2 --> <!-- finding c: 3 -->\n\n| a table. | row. |\n\n    code. here\n")
    assert bind.sentences(text) == ["**Bold.** <!-- finding a: 1 -->", 'Then a "quote."', "(A bracket.)",
                                    "Et al. 2017 and Eq. 2 do not end one.",
                                    "Wrapped on. <!-- finding b: 2 --> <!-- finding c: 3 -->"]


def test_the_report_prints_each_finding_with_its_question_and_numbers(capsys, monkeypatch):
    """One finding stands for all (every one is computed by test_every_bound_sentence_follows_its_finding)."""
    monkeypatch.setattr(findings, "FINDINGS", {"claims-hold": findings.FINDINGS["claims-hold"]})
    assert cli.main(["--findings"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "claims-hold: 0 of 4" and out[1].strip() == findings.FINDINGS["claims-hold"][0]
    assert "interpolation, literal" in out[2]
