"""Regenerate the paper's experiments and figures: `python replicate.py --help`.

Runs the seeded experiments into <out>/results/*.csv, then draws <out>/figures/*.png from those CSVs alone.
An interrupted run resumes: the same command skips the units already complete.
"""

from __future__ import annotations

import argparse
import os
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


def _names(parser: argparse.ArgumentParser, flag: str, text: str, allowed: tuple[str, ...]) -> list[str]:
    names = [n.strip() for n in text.split(",")]
    unknown = [n for n in names if n not in allowed]
    if unknown or not all(names):
        parser.error(f"{flag} {text!r}: unknown name {unknown or ['']!r}; choose from {', '.join(allowed)}")
    return [n for n in allowed if n in names]


def _check_out(parser: argparse.ArgumentParser, out: Path) -> None:
    if out.exists() and not out.is_dir():
        parser.error(f"--out {str(out)!r} is a file; it must be a folder (it is created if missing)")
    existing = out
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        parser.error(f"--out {str(out)!r} is not writable ({str(existing)!r} does not let this user write)")
    for sub in ("results", "figures"):
        if (out / sub).exists() and not (out / sub).is_dir():
            parser.error(f"--out {str(out)!r}: {str(out / sub)!r} is a file; it must be a folder")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    from curgen.config import EXPERIMENTS, READINGS, STUDIES

    parser = _Parser(
        description="Replicate Narvekar & Stone (2020): run the seeded experiments, write CSVs, draw figures. "
                    "Rerunning an interrupted command resumes it.")
    parser.add_argument("--only", metavar="NAME[,NAME...]", default=None,
                        help=f"experiments to run, comma-separated, from: {', '.join(EXPERIMENTS + STUDIES)} "
                             f"(default: {', '.join(EXPERIMENTS)})")
    parser.add_argument("--all", action="store_true",
                        help=f"run the studies beyond the paper too ({', '.join(STUDIES)})")
    parser.add_argument("--readings", metavar="NAME[,NAME...]", default=",".join(READINGS),
                        help=f"readings of the student's reward, from: {', '.join(READINGS)} (default: both; the "
                             "sensitivity study sweeps the goal reward instead)")
    parser.add_argument("--seeds", type=_positive_int, default=None, metavar="N",
                        help="run seeds 0..N-1 (default 10; 2 with --quick)")
    parser.add_argument("--interpolation-episodes", type=_positive_int, default=None, metavar="N",
                        help="CMDP episodes of interpolation (default 2000)")
    parser.add_argument("--train-episodes", type=_positive_int, default=None, metavar="N",
                        help="extrapolation episodes on the train set (default 200)")
    parser.add_argument("--test-episodes", type=_positive_int, default=None, metavar="N",
                        help="extrapolation episodes on the test set (default 800)")
    parser.add_argument("--out", type=Path, default=REPO, metavar="DIR",
                        help="write DIR/results/*.csv and DIR/figures/*.png (default: this repo)")
    parser.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                        help="local worker processes (default: all cores); results do not depend on it")
    parser.add_argument("--cluster", metavar="ADDRESS", default=None,
                        help="run the units on a Dask scheduler, e.g. tcp://127.0.0.1:8786 (needs the cluster "
                             "extra); results are byte-identical to a local run")
    parser.add_argument("--fresh", action="store_true", help="recompute every unit, ignoring completed ones")
    parser.add_argument("--quick", action="store_true", help="a tiny budget for a smoke run (under a minute)")
    parser.add_argument("--figures-only", action="store_true",
                        help="redraw the figures of the --only experiments from the CSVs already in DIR/results; "
                             "run nothing")
    args = parser.parse_args(argv)
    if args.all and args.only is not None:
        parser.error("--all and --only cannot be combined: --all runs everything")
    everything = EXPERIMENTS + STUDIES
    args.only = (list(everything) if args.all else list(EXPERIMENTS) if args.only is None
                 else _names(parser, "--only", args.only, everything))
    args.readings = _names(parser, "--readings", args.readings, tuple(READINGS))
    if args.cluster is not None and not args.cluster.strip():
        parser.error("--cluster '': give a scheduler address such as tcp://127.0.0.1:8786")
    if args.figures_only and (args.fresh or args.cluster):
        parser.error("--figures-only runs nothing; it cannot be combined with --fresh or --cluster")
    _check_out(parser, args.out)
    return args


def build_config(args: argparse.Namespace):
    """The RunConfig the flags describe."""
    from dataclasses import replace

    from curgen.config import QUICK, RunConfig

    config = QUICK if args.quick else RunConfig()
    overrides = {"seeds": args.seeds, "interpolation_episodes": args.interpolation_episodes,
                 "extrapolation_train_episodes": args.train_episodes,
                 "extrapolation_test_episodes": args.test_episodes}
    return replace(config, readings=tuple(args.readings), **{k: v for k, v in overrides.items() if v is not None})


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)

    from curgen.results import ResultsError
    from curgen.runner import assemble, default_workers, plan, print_line, run_units, write_manifest
    from figures import draw_all

    config = build_config(args)
    results_dir, figures_dir = args.out / "results", args.out / "figures"
    try:
        if not args.figures_only:
            units = plan(config, args.only)
            workers = args.workers or default_workers()
            where = f"Dask scheduler {args.cluster}" if args.cluster else f"{min(workers, len(units))} worker(s)"
            print_line(f"running {len(units)} units ({', '.join(args.only)}; readings {', '.join(config.readings)}; "
                       f"seeds 0..{config.seeds - 1}) on {where}")
            began = time.perf_counter()
            summary = run_units(units, config, results_dir, workers, fresh=args.fresh, cluster=args.cluster,
                                report=print_line)
            for path in assemble(units, config, results_dir).values():
                print_line(f"wrote {path}")
            manifest = write_manifest(results_dir, config, units, summary, argv, workers, args.cluster)
            print_line(f"wrote {manifest}")
            print_line(f"experiments took {time.perf_counter() - began:.1f} s "
                       f"({len(summary.computed)} units computed, {len(summary.reused)} reused)")
        for path in draw_all(results_dir, figures_dir, args.only):
            print_line(f"drew {path}")
    except ResultsError as error:
        print_line(f"replicate.py: error: {error}")
        return 2
    except KeyboardInterrupt:
        print_line(f"replicate.py: interrupted; finished units are kept in {results_dir / 'units'}; "
                   "run the same command again to resume")
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
