"""The replication report: paper.md's generated blocks from the CSVs in results/, and `python -m curgen.report`."""
