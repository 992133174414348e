"""The replication report: paper.md's generated blocks from the CSVs in results/, and `python -m curgen.report`.

    format.py    how numbers, intervals, crossings and curricula are written
    tables.py    the tables of paper.md
    claims.py    the blocks behind its prose claims
    compare.py   whether two runs agree on the claims (`--compare`, and the cross-CPU block)
    blocks.py    paper.md's block registry: name -> table and the experiments it reads; the rewriter
    cli.py       `python -m curgen.report`; ``teachers --add DIR`` sets a teacher of one's own beside the study
"""

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
"""The checkout: paper.md and the committed results/ beside the curgen package."""
