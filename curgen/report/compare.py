"""Does a rerun agree with the committed results? Per claim, the statistics of two runs side by side.

    python -m curgen.report --compare DIR          # DIR from `python replicate.py --out DIR`, against results/
    python -m curgen.report --compare replication  # a run without --out (replicate.py prints this itself)
    python -m curgen.report.compare DIR --reference REF   # against another run

A rerun on the same CPU type and build gives byte-identical CSVs; on another CPU the teacher's runs leave
the reference ones after some episodes (paper.md, "What is reproducible where"), so what can be checked
there is whether the two runs tell the same story: the claims of `curgen.report.tables.claims_table`
(interpolation and extrapolation, per reading), each by its crossing episode and its last-500 ratio, taken on the
rows `curgen.analysis.selection` gives them.

Rule: two runs agree on a measure when their 95% intervals overlap. For the ratio the interval is
`selection.paired_ratio`'s bootstrap over seeds. For the crossing episode the plausible outcomes of a run are the
interval of its crossing resamples, together with "never" when at least 2.5% of resamples never cross (so a
run that never crosses in any resample has only "never"); the runs agree when those sets meet. Overlap
rather than "each estimate inside the other's interval" because two runs of the same process carry the
seeds' sampling error twice: for independent runs with equal standard errors, an estimate falls outside the
other's 95% interval about 17% of the time, while the intervals fail to overlap only about 0.6% of the time.
The price is power: overlap detects only differences larger than about 2.8 standard errors. The exit code
is 0 when every measure agrees, 1 when one does not, 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.selection import crossing, last_episodes, measured, paired_ratio
from curgen.analysis.stats import Crossing, Interval
from curgen.report import REPO
from curgen.report.format import ci, crossing_cell
from curgen.results import ResultsError, csv_path, load

CLAIMS = ("interpolation", "extrapolation")
CROSSING_MEASURE = {"interpolation": "crossing episode",
                    "extrapolation": "crossing episode of the test phase (0 its first)"}
"""Claim -> the name of its crossing's row: extrapolation's counts from its test phase's first episode."""
NEVER_SHARE = 0.025
"""A run counts "never crosses" as plausible when at least this share of its resamples never cross."""
EARLIER_CPU = "epyc"
"""Subfolder of results/ holding the main runs of the earlier canonical run on another CPU type (an AMD EPYC),
kept so that what is reproducible across CPU types is a number of this report, not a claim."""


def results_folder(path: Path) -> Path:
    """The folder of a run's CSVs: ``path/results`` if it holds them (an ``--out`` folder), else ``path``."""
    path = Path(path)
    if not path.is_dir():
        raise ResultsError(f"{path}: not a folder (give a results folder or a replicate.py --out folder)")
    nested = path / "results"
    return nested if csv_path(nested, CLAIMS[0]).is_file() else path


def ratios_agree(a: Interval, b: Interval) -> bool:
    """Whether two (estimate, low, high) intervals overlap; a NaN bound (one seed) never agrees."""
    _, a_low, a_high = a
    _, b_low, b_high = b
    if np.isnan([a_low, a_high, b_low, b_high]).any():
        return False
    return a_low <= b_high and b_low <= a_high


def crossings_agree(a: Crossing, b: Crossing) -> bool:
    """Whether two `selection.crossing` results (episode or None, low, high, share never) share a plausible
    outcome: both allow "never", or their crossing resamples' intervals overlap."""
    _, a_low, a_high, a_never = a
    _, b_low, b_high, b_never = b
    if a_never >= NEVER_SHARE and b_never >= NEVER_SHARE:
        return True
    if np.isnan([a_low, a_high, b_low, b_high]).any():
        return False
    return a_low <= b_high and b_low <= a_high


def _claim_parts(results: Path, experiment: str) -> dict[str, pd.DataFrame]:
    df = load(results, experiment)
    return {reading: df[df["reading"] == reading] for reading in df["reading"].unique()}


def _measures(part: pd.DataFrame, experiment: str) -> tuple[Crossing, str, Interval]:
    """(crossing, its cell, ratio) of one claim and reading, as `curgen.report.tables.claims_table` computes and
    writes them."""
    on = measured(part, experiment)
    c = crossing(on)
    return c, crossing_cell(c, on), paired_ratio(last_episodes(part, experiment))


def _shape(part: pd.DataFrame) -> str:
    return f"{part['seed'].nunique()} seeds x {part['episode'].nunique()} episodes"


def check(reference_results: Path, other_results: Path,
          labels: tuple[str, str] = ("reference", "other")) -> tuple[str, bool]:
    """`compare`'s table and whether every measure agrees (replicate.py prints both at the end of a run)."""
    lines = [f"| claim | reading | measure | {labels[0]} [95% CI] | {labels[1]} [95% CI] | agree |",
             "|---|---|---|---|---|---|"]
    agreed = total = 0
    for experiment in CLAIMS:
        reference, other = _claim_parts(reference_results, experiment), _claim_parts(other_results, experiment)
        for reading in dict.fromkeys([*reference, *other]):
            if reading not in reference or reading not in other:
                where = "reference" if reading not in reference else "other"
                lines.append(f"| {experiment} | {reading} | both | missing from the {where} run | | no |")
                total += 1
                continue
            ref, oth = reference[reading], other[reading]
            if ref["episode"].nunique() != oth["episode"].nunique():
                raise ValueError(f"{experiment} ({reading}) has {_shape(ref)} in the reference run and "
                                 f"{_shape(oth)} in the other: compare runs of the same length")
            (ref_cross, ref_text, ref_ratio) = _measures(ref, experiment)
            (oth_cross, oth_text, oth_ratio) = _measures(oth, experiment)
            for measure, a, b, same in (
                (CROSSING_MEASURE[experiment], ref_text, oth_text, crossings_agree(ref_cross, oth_cross)),
                ("teacher / target-only, last 500", ci(ref_ratio, digits=3), ci(oth_ratio, digits=3),
                 ratios_agree(ref_ratio, oth_ratio)),
            ):
                lines.append(f"| {experiment} | {reading} | {measure} | {a} | {b} | {'yes' if same else 'no'} |")
                agreed += same
                total += 1
    lines.append("")
    lines.append(f"{agreed} of {total} measures agree (95% intervals overlap).")
    return "\n".join(lines), agreed == total


def compare(reference_results: Path, other_results: Path, labels: tuple[str, str] = ("reference", "other")) -> str:
    """A markdown table: per claim and reading, each measure of both runs with its 95% CI and whether they
    agree (the module docstring's rule), then one line counting the agreements.

    Both folders hold the CSVs of `curgen.results` (``interpolation.csv.gz``, ``extrapolation.csv.gz``). A reading
    run in only one of them is a row that does not agree. Raises ValueError when a claim and reading has a
    different number of episodes in the two runs (a ratio over other episodes is another quantity); the
    numbers of seeds may differ, the intervals account for them.
    """
    return check(reference_results, other_results, labels)[0]


def cross_cpu_table(results: Path) -> str:
    """`compare` of the main runs against the same runs made on another CPU type (results/epyc): per claim and
    reading, both runs' crossing and ratio with their intervals, and whether they agree."""
    def cpu(folder: Path) -> str:
        entry = json.loads((Path(folder) / "manifest.json").read_text())["experiments"]["interpolation"]
        return str(entry.get("machine", {}).get("cpu_model") or "AMD EPYC (model not recorded then)")

    return compare(Path(results), Path(results) / EARLIER_CPU, (cpu(results), cpu(Path(results) / EARLIER_CPU)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m curgen.report.compare",
                                     description="Check a run's claims against a reference run's.")
    parser.add_argument("other", type=Path, metavar="DIR", help="the run to check: its results folder or --out folder")
    parser.add_argument("--reference", type=Path, default=REPO / "results",
                        help="the reference run's results folder (default: the committed results/)")
    args = parser.parse_args(argv)
    try:
        table, all_agree = check(results_folder(args.reference), results_folder(args.other))
    except (ResultsError, ValueError) as error:
        print(f"curgen.report.compare: error: {error}", file=sys.stderr)
        return 2
    print(table)
    return 0 if all_agree else 1


if __name__ == "__main__":
    sys.exit(main())
