"""Regenerate the paper's experiments and figures: `python replicate.py --help`.

Runs the seeded experiments into <out>/results/*.csv, then draws <out>/figures/*.png from those CSVs alone.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        # One line and exit code 2, never a usage dump or a traceback.
        self.exit(2, f"replicate.py: error: {message}\n")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer; it must be a positive integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not allowed; it must be a positive integer")
    return value


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    from curgen.config import EXPERIMENTS

    parser = _Parser(
        description="Replicate Narvekar & Stone (2020): run the seeded experiments, write CSVs, draw figures.")
    parser.add_argument("--only", metavar="NAME[,NAME...]", default=",".join(EXPERIMENTS),
                        help=f"experiments to run, comma-separated, from: {', '.join(EXPERIMENTS)} (default: all)")
    parser.add_argument("--seeds", type=_positive_int, default=None, metavar="N",
                        help="run seeds 0..N-1 (default 10; 2 with --quick)")
    parser.add_argument("--out", type=Path, default=REPO, metavar="DIR",
                        help="write DIR/results/*.csv and DIR/figures/*.png (default: this repo)")
    parser.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                        help="worker processes (default: all cores); results do not depend on it")
    parser.add_argument("--quick", action="store_true", help="a tiny budget for a smoke run (under a minute)")
    parser.add_argument("--figures-only", action="store_true",
                        help="redraw every figure from the CSVs already in DIR/results; run nothing")
    args = parser.parse_args(argv)
    names = [n.strip() for n in args.only.split(",")]
    unknown = [n for n in names if n not in EXPERIMENTS]
    if unknown or not all(names):
        parser.error(f"--only {args.only!r}: unknown experiment {unknown or ['']!r}; choose from "
                     f"{', '.join(EXPERIMENTS)}")
    args.only = [n for n in EXPERIMENTS if n in names]
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {str(args.out)!r} is a file; it must be a folder (it is created if missing)")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)

    from dataclasses import replace

    from curgen.config import QUICK, RunConfig
    from curgen.results import ResultsError
    from curgen.runner import assemble, default_workers, plan, print_progress, run_units
    from figures import draw_all

    config = QUICK if args.quick else RunConfig()
    if args.seeds is not None:
        config = replace(config, seeds=args.seeds)
    results_dir, figures_dir = args.out / "results", args.out / "figures"
    try:
        if not args.figures_only:
            units = plan(config, args.only)
            workers = min(args.workers or default_workers(), len(units))
            print(f"running {len(units)} units ({', '.join(args.only)}; readings {', '.join(config.readings)}; "
                  f"seeds 0..{config.seeds - 1}) on {workers} worker(s)", file=sys.stderr, flush=True)
            began = time.perf_counter()
            run_units(units, config, results_dir, workers, report=print_progress)
            for path in assemble(units, results_dir).values():
                print(f"wrote {path}", file=sys.stderr)
            print(f"experiments took {time.perf_counter() - began:.1f} s", file=sys.stderr)
        for path in draw_all(results_dir, figures_dir, None if args.figures_only else args.only):
            print(f"drew {path}", file=sys.stderr)
    except ResultsError as error:
        print(f"replicate.py: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("replicate.py: interrupted; finished units are kept in "
              f"{results_dir / 'units'}; run the same command again to finish", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
