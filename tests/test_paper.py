"""paper.md cannot drift from results/: every generated block equals what the committed CSVs give, and each
block's provenance names the experiments it reads in run order."""

from __future__ import annotations

from pathlib import Path

import curgen.results
from curgen.report import blocks as report
from curgen.report import tables
from curgen.studies.experiments import EXPERIMENTS


def test_every_block_matches_the_committed_results(repo, monkeypatch):
    """Each block equals its render; rendering it reads the CSVs of the experiments it declares (those its
    provenance line lists)."""
    results = repo / "results"
    real_read, real_search = curgen.results.read_csv, tables._search_rows
    read: set[str] = set()

    def recording_read(path, *args, **kwargs):
        if Path(path).parent == results:  # the cross-CPU block also reads the earlier run's copies, in a subfolder
            read.add(Path(path).name.removesuffix(".csv.gz"))
        return real_read(path, *args, **kwargs)

    def recording_search(folder):
        read.add("search")  # cached after the first table asks: the search CSV is read once per process
        return real_search(folder)

    monkeypatch.setattr(curgen.results, "read_csv", recording_read)
    monkeypatch.setattr(tables, "_search_rows", recording_search)
    text = (repo / "paper.md").read_text()
    found = report.blocks(text)
    assert found, "paper.md has no generated blocks"
    for name, body in found.items():
        read.clear()
        assert body == report.render(name, results), (
            f"paper.md block {name!r} is stale: run `python -m curgen.report --write paper.md`")
        assert read == set(report.BLOCKS[name].reads), name


def test_every_block_is_in_paper(repo):
    assert set(report.blocks((repo / "paper.md").read_text())) == set(report.BLOCKS)


def test_every_block_reads_experiments_in_run_order():
    """A block's reads are experiments, each once, in the order they run; only the runs table, which reads the
    manifest, reads none."""
    order = list(EXPERIMENTS)
    for name, block in report.BLOCKS.items():
        assert report.BLOCK.fullmatch(f"<!-- report:{name} -->\nx<!-- /report -->"), name
        assert set(block.reads) <= set(order), (name, block.reads)
        assert list(block.reads) == sorted(set(block.reads), key=order.index), (name, block.reads)
        assert bool(block.reads) == (name != "runs"), name


def test_provenance_lists_the_reads_in_order(tmp_path):
    (tmp_path / "manifest.json").write_text(
        '{"experiments": {"natural": {"git_commit": "0123456789abcdef", "git_dirty": true, "code_version": "c1", '
        '"finished": "2026-01-02T03:04:05"}}}')
    assert report.provenance(tmp_path, ("natural", "interpolation")) == (
        "results/manifest.json (natural: commit 0123456789+dirty, code c1, 2026-01-02; interpolation: not in "
        "manifest.json)")
    assert report.provenance(tmp_path, ()) == "results/manifest.json"
    assert report.provenance(tmp_path / "elsewhere", ("natural",)) == "no manifest.json beside the CSVs"
    assert report.sources("natural") == ("natural",)
