"""paper.md cannot drift from results/: every generated block equals what the committed CSVs give."""

from __future__ import annotations

from curgen.report import tables as report


def test_every_block_matches_the_committed_results(repo):
    text = (repo / "paper.md").read_text()
    found = report.blocks(text)
    assert found, "paper.md has no generated blocks"
    for name, body in found.items():
        assert body == report.render(name, repo / "results"), (
            f"paper.md block {name!r} is stale: run `python -m curgen.report --write paper.md`")


def test_every_block_is_in_paper(repo):
    assert set(report.blocks((repo / "paper.md").read_text())) == set(report.BLOCKS)
