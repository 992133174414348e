"""paper.md cannot drift from results/: every generated block equals what the committed CSVs give, reads the
experiments it declares in run order, and the runs block says where each of them comes from."""

from __future__ import annotations

from pathlib import Path

import pytest

import curgen.results
from curgen.report import blocks as report
from curgen.report import tables
from curgen.studies.experiments import EXPERIMENTS
from tests.helpers import rows


@pytest.mark.parametrize("name", list(report.BLOCKS))
def test_every_block_matches_the_committed_results(repo, monkeypatch, name):
    """Each block equals its render; rendering it reads the CSVs of the experiments it declares. One test a block,
    so that the workers share the rendering."""
    results = repo / "results"
    real_key = curgen.results.file_key
    read: set[str] = set()

    def recording_read(path):
        """Every `load` asks for its file's key, whether it parses the file or remembers it (`_LOADED`)."""
        if Path(path).parent == results:  # the cross-CPU block also reads the earlier run's copies, in a subfolder
            read.add(Path(path).name.removesuffix(".csv.gz"))
        return real_key(path)

    monkeypatch.setattr(curgen.results, "file_key", recording_read)
    found = report.blocks((repo / "paper.md").read_text())
    assert name in found, f"paper.md has no block {name!r}"
    assert found[name] == report.render(name, results), (
        f"paper.md block {name!r} is stale: run `python -m curgen.report --write paper.md`")
    assert read == set(report.BLOCKS[name].reads) | set(report.BLOCKS[name].derived), name


def test_every_block_is_in_paper(repo):
    assert set(report.blocks((repo / "paper.md").read_text())) == set(report.BLOCKS)


def test_every_block_reads_experiments_in_run_order():
    """A block's reads are experiments, each once, in the order they run; only the runs table, which reads the
    manifest, and a block of a script's CSV computed from committed results, read none."""
    order = list(EXPERIMENTS)
    for name, block in report.BLOCKS.items():
        assert report.BLOCK.fullmatch(f"<!-- report:{name} -->\nx<!-- /report -->"), name
        assert set(block.reads) <= set(order), (name, block.reads)
        assert list(block.reads) == sorted(set(block.reads), key=order.index), (name, block.reads)
        assert bool(block.reads or block.derived) == (name != "runs"), name
        assert not set(block.derived) & set(order), (name, block.derived)


def test_each_block_ends_with_its_command_and_the_runs_block_names_what_it_reads(repo):
    """A block's footnote is the command that prints it, no more: where its runs come from (command, code version,
    CPU, date) is the runs block's, which must name every experiment some block reads."""
    for name, body in report.blocks((repo / "paper.md").read_text()).items():
        assert body.endswith(f"\n\n<sub>`python -m curgen.report {name}`</sub>\n"), name
    named = {e for row in rows(tables.runs_table(repo / "results")) for e in row[0].split(", ")}
    read = {e for block in report.BLOCKS.values() for e in block.reads}
    assert read <= named, f"the runs block names no run of {sorted(read - named)}"
