"""Regenerate the paper's experiments and figures: `python replicate.py --help`.

Runs the seeded experiments into <out>/results/*.csv, then draws <out>/figures/*.png from those CSVs alone; <out>
is replication/ unless --out says otherwise (`--out .` regenerates the committed results/ and figures/). A run
into any other folder ends with its claims beside the committed run's (curgen.report.compare).
An interrupted run resumes: the same command skips the units already complete.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent
DEFAULT_OUT = REPO / "replication"
"""Where a run without --out writes: a folder of its own, which git ignores, so that the committed canonical
results/ and figures/ change only when asked to (`--out .` from the repo's root). On a CPU type other than the
one that made them, the teacher's CSVs come out with other bits, and the tests of paper.md against results/ and
of the golden costs would fail after a default run that replaced them."""

# Upper bounds of the counts the flags take: far beyond any sensible run, small enough that a typo cannot plan
# for hours or exhaust memory before doing anything.
MAX_SEEDS = 1000
MAX_EPISODES = 100_000
MAX_WORKERS = 256


def _count(maximum: int):
    """An argparse type: an integer in 1..maximum."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer; it must be a positive integer "
                                             f"up to {maximum:,}") from None
        if not 1 <= value <= maximum:
            raise argparse.ArgumentTypeError(f"{value} is not allowed; it must be a positive integer up to "
                                             f"{maximum:,}")
        return value

    return parse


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
    try:  # the one sure test that the folders can be made: make them (nothing is written into them yet)
        for sub in ("results", "figures"):
            (out / sub).mkdir(parents=True, exist_ok=True)
    except OSError as error:
        parser.error(f"--out {str(out)!r} cannot be created ({error.strerror or error})")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    from curgen.checks import OneLineParser
    from curgen.config import READINGS, RunConfig
    from curgen.studies.experiments import EXPERIMENTS, PAPER
    from curgen.teachers import REGISTRY

    defaults = RunConfig()
    studies = tuple(name for name, e in EXPERIMENTS.items() if name not in PAPER and e.in_all)
    apart = tuple(name for name, e in EXPERIMENTS.items() if not e.in_all)
    takers = tuple(name for name, e in EXPERIMENTS.items() if e.takes_teacher)
    policy = tuple(name for name in takers if "policy" in EXPERIMENTS[name].fields)
    alone = tuple(name for name in takers if "only_teacher" in EXPERIMENTS[name].fields)
    refusing = tuple(name for name, e in EXPERIMENTS.items() if e.refuses_teacher(defaults))
    parser = OneLineParser(
        label="replicate.py",
        description="Replicate Narvekar & Stone (2020): run the seeded experiments, write CSVs, draw figures. "
                    "Rerunning an interrupted command resumes it.")
    parser.add_argument("--only", metavar="NAME[,NAME...]", default=None,
                        help=f"experiments to run, comma-separated, from: {', '.join(EXPERIMENTS)} "
                             f"(default: {', '.join(PAPER)})")
    parser.add_argument("--all", action="store_true",
                        help=f"run the studies beyond the paper too ({', '.join(studies)}); not "
                             f"{', '.join(apart)}, each run with --only alone (docs/running.md); with --figures-only, "
                             "also the figures of those whose CSVs are in --out")
    parser.add_argument("--readings", metavar="NAME[,NAME...]", default=",".join(defaults.readings),
                        help=f"readings of the student's reward, from: {', '.join(READINGS)} (default: "
                             f"{', '.join(defaults.readings)}; the sensitivity study sweeps the goal reward instead)")
    parser.add_argument("--seeds", type=_count(MAX_SEEDS), default=None, metavar="N",
                        help=f"run seeds 0..N-1 (default {defaults.seeds}; fewer with --quick)")
    parser.add_argument("--interpolation-episodes", type=_count(MAX_EPISODES), default=None, metavar="N",
                        help=f"CMDP episodes of interpolation (default {defaults.interpolation_episodes})")
    parser.add_argument("--train-episodes", type=_count(MAX_EPISODES), default=None, metavar="N",
                        help="extrapolation episodes on the train set "
                             f"(default {defaults.extrapolation_train_episodes})")
    parser.add_argument("--test-episodes", type=_count(MAX_EPISODES), default=None, metavar="N",
                        help="extrapolation episodes on the test set "
                             f"(default {defaults.extrapolation_test_episodes})")
    parser.add_argument("--teachers-seeds", type=_count(MAX_SEEDS), default=None, metavar="N",
                        help=f"seeds of the teachers study (default {defaults.teachers_seeds}; at most --seeds)")
    parser.add_argument("--teacher", metavar="NAME|FILE.py:FACTORY", default=None,
                        help=f"a teacher, one of {', '.join(REGISTRY)}, or a factory in a file of your own "
                             "(README, 'Add your own teacher'), for the experiments that take one: "
                             f"{', '.join(takers)}. It is the teacher of {' and '.join(policy)} (default "
                             f"{defaults.policy}); {', '.join(alone)} run it alone, on their own targets and paired "
                             f"seeds, in the place of their teachers. {', '.join(refusing)} run DQN variants of "
                             "their own and refuse it; the others run no learned teacher and run as they are")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                        help="write DIR/results/*.csv and DIR/figures/*.png (default: replication/ in this repo, "
                             "which git ignores); `--out .` from the repo's root regenerates the committed "
                             "results/ and figures/. With --figures-only, DIR/results are the CSVs drawn")
    parser.add_argument("--workers", type=_count(MAX_WORKERS), default=None, metavar="N",
                        help="local worker processes (default and most: the usable cores, and no more than the "
                             "units to compute); results do not depend on it")
    parser.add_argument("--cluster", metavar="ADDRESS", default=None,
                        help="run the units on a Dask scheduler, e.g. tcp://127.0.0.1:8786 (needs the cluster "
                             "extra); results are byte-identical to a local run")
    parser.add_argument("--fresh", action="store_true", help="recompute every unit, ignoring completed ones")
    parser.add_argument("--quick", action="store_true", help="a tiny budget for a smoke run (under a minute)")
    parser.add_argument("--figures-only", action="store_true",
                        help="redraw the figures of the --only experiments from the CSVs already in DIR/results; "
                             "run nothing")
    parser.add_argument("--no-figures", action="store_true",
                        help="compute and write the CSVs only, drawing nothing (a cluster node, say; draw them "
                             "later with --figures-only)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="settings",
                        help="set any field of the run's config (curgen/config.py) by its dotted path, after the "
                             "other flags, e.g. --set bandit.pessimism=2 --set student.alpha=0.2; repeatable; "
                             "tuples are comma-separated, booleans true or false")
    args = parser.parse_args(argv)
    if args.all and args.only is not None:
        parser.error("--all and --only cannot be combined: --all runs everything")
    args.only = ([n for n, e in EXPERIMENTS.items() if e.in_all] if args.all else list(PAPER) if args.only is None
                 else _names(parser, "--only", args.only, tuple(EXPERIMENTS)))
    args.readings = _names(parser, "--readings", args.readings, tuple(READINGS))
    if args.cluster is not None and not args.cluster.strip():
        parser.error("--cluster '': give a scheduler address such as tcp://127.0.0.1:8786")
    if args.figures_only and (args.fresh or args.cluster or args.teacher or args.settings):
        parser.error("--figures-only runs nothing; it cannot be combined with --fresh, --cluster, --teacher or --set")
    if args.figures_only and args.no_figures:
        parser.error("--figures-only and --no-figures cannot be combined: one draws only, the other never draws")
    if args.teacher is not None:
        from curgen.teachers import resolve

        if ":" in args.teacher:  # workers and unit keys need the file wherever they run from
            path, _, factory = args.teacher.rpartition(":")
            args.teacher = f"{Path(path).resolve()}:{factory}"
        try:
            resolve(args.teacher)
        except ValueError as error:
            parser.error(f"--teacher: {error}")
    for item in args.settings:
        key, sep, _ = item.partition("=")
        if not sep or not key:
            parser.error(f"--set {item!r}: give KEY=VALUE, e.g. --set bandit.pessimism=2")
        if key in ("policy", "only_teacher"):  # --teacher resolves a file's path for the workers, checks the factory
            parser.error(f"--set {item!r}: set the teacher with --teacher NAME|FILE.py:FACTORY")
    try:  # every --set is judged here, before anything in --out is touched
        config = build_config(args)
    except ValueError as error:
        parser.error(str(error))
    refused = [name for name in args.only if EXPERIMENTS[name].refuses_teacher(config)]
    if args.teacher is not None and refused:
        one = len(refused) == 1 and not args.all
        which = (f"--all runs {', '.join(refused)}, which run" if args.all
                 else f"{', '.join(refused)} {'runs' if one else 'run'}")
        parser.error(f"--teacher: {which} learned teachers of {'its' if one else 'their'} own (DQN variants) and "
                     f"{'takes' if one else 'take'} no other; the experiments that take --teacher are "
                     f"{', '.join(takers)} (name them with --only)")
    _check_out(parser, args.out)
    if args.figures_only and args.all:
        # Drawing takes seconds: redraw the figures of the studies run by --only alone too, where their CSVs are.
        from curgen.results import csv_path

        args.only += [name for name, e in EXPERIMENTS.items()
                      if not e.in_all and csv_path(args.out / "results", name).exists()]
    return args


def build_config(args: argparse.Namespace):
    """The RunConfig the flags describe: --quick's or the default budget, the other flags, then each --set in
    order. Raises ValueError, one line, for a --set not allowed."""
    from dataclasses import replace

    from curgen.config import QUICK, RunConfig, override

    config = QUICK if args.quick else RunConfig()
    overrides = {"seeds": args.seeds, "interpolation_episodes": args.interpolation_episodes,
                 "extrapolation_train_episodes": args.train_episodes,
                 "extrapolation_test_episodes": args.test_episodes, "policy": args.teacher,
                 "only_teacher": args.teacher, "teachers_seeds": args.teachers_seeds}
    config = replace(config, readings=tuple(args.readings), **{k: v for k, v in overrides.items() if v is not None})
    for item in args.settings:
        key, _, text = item.partition("=")
        try:
            config = override(config, key, text)
        except ValueError as error:
            raise ValueError(f"--set {item!r}: {error}") from None
    return config


class Terminated(BaseException):
    """SIGTERM arrived (timeout, docker stop, a job scheduler): stop as Ctrl-C does."""


def _terminate(signum, frame):
    raise Terminated


def _import_figures(names: list[str]) -> None:
    import importlib

    try:
        for name in dict.fromkeys(names):
            importlib.import_module(f"figures.{name}")
    except Exception:  # noqa: S110 - drawing imports them again and reports a failure in one line
        pass


def _beside_the_committed(args: argparse.Namespace, results_dir: Path) -> None:
    """Where the run went and, for a rerun of the committed one, its claims beside the committed run's
    (curgen.report.compare), table on stdout. Informative only: the exit code stays the run's own."""
    from curgen.report.compare import CLAIMS, check
    from curgen.results import ResultsError
    from curgen.run.runner import print_line

    if args.out.resolve() == REPO:
        print_line("replicate.py: wrote the committed results/ and figures/ (`git diff --stat` shows what changed)")
        return
    print_line(f"replicate.py: this run is in {args.out} (results/, figures/); the committed results/ and figures/ "
               "are as they were (`--out .` regenerates them)")
    if not set(CLAIMS) <= set(args.only):
        return
    differs = ("--quick's budget is too small to compare" if args.quick else
               "--teacher runs another teacher" if args.teacher else "--set changes the config" if args.settings
               else None)
    if differs:
        print_line(f"replicate.py: its claims are not set beside the committed run's: {differs}")
        return
    try:
        table, agree = check(REPO / "results", results_dir, ("committed results/", "this run"))
    except (ResultsError, ValueError) as error:
        print_line(f"replicate.py: its claims are not set beside the committed run's: {error}")
        return
    print(table, flush=True)
    print_line(f"replicate.py: the claims of this run {'agree' if agree else 'do not all agree'} with the committed "
               f"run's (`python -m curgen.report --compare {args.out}` prints the table again; across CPU types "
               "the teacher's rows differ, its claims should not: docs/reproducibility.md)")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)

    from curgen.analysis.labels import seeds_text
    from curgen.results import MissingResults, ResultsError
    from curgen.run.backends import usable_cores
    from curgen.run.provenance import write_manifest
    from curgen.run.runner import assemble, print_line, run_units
    from curgen.run.units import plan
    from figures import draw, for_experiments

    config = build_config(args)
    results_dir, figures_dir = args.out / "results", args.out / "figures"
    names = for_experiments(args.only)
    # matplotlib and the figure modules take about a second to import: do it while the units compute (the
    # student's kernel releases the GIL, and with worker processes this one only waits).
    if not args.no_figures:
        threading.Thread(target=_import_figures, args=(names,), daemon=True).start()
    signal.signal(signal.SIGTERM, _terminate)
    try:
        if not args.figures_only:
            units = plan(config, args.only)
            if args.cluster:
                workers, where = 0, f"Dask scheduler {args.cluster}"
            else:
                workers = min(args.workers or usable_cores(), usable_cores(), len(units))
                if args.workers and args.workers > workers:
                    print_line(f"replicate.py: --workers {args.workers} capped at {workers}: this machine has "
                               f"{usable_cores()} usable cores and the run {len(units)} units, and more processes "
                               "than either would only compete for them")
                where = f"{workers} worker(s)"
            seeds = sorted({unit.seed for unit in units})
            readings = dict.fromkeys(unit.reading for unit in units)  # a study may run readings of its own
            print_line(f"running {len(units)} units ({', '.join(args.only)}; readings {', '.join(readings)}; "
                       f"seeds {seeds_text(seeds)}) on {where}")
            began = time.perf_counter()
            summary = run_units(units, config, results_dir, workers, fresh=args.fresh, cluster=args.cluster,
                                report=print_line)
            for path in assemble(units, config, results_dir).values():
                print_line(f"wrote {path}")
            backend = f"dask {args.cluster}" if args.cluster else f"local, {workers} worker(s)"
            manifest = write_manifest(results_dir, config, units, summary, argv, backend)
            print_line(f"wrote {manifest}")
            print_line(f"experiments took {time.perf_counter() - began:.1f} s "
                       f"({len(summary.computed)} units computed, {len(summary.reused)} reused)")
        def skipped(name: str, missing: MissingResults) -> None:
            # The experiments asked for ran and were written; a figure that also reads another experiment's
            # CSV is skipped, not failed, when that CSV is not in this --out.
            needed = missing.path.name.removesuffix(".csv.gz")  # curgen.results.csv_path's naming
            print_line(f"replicate.py: did not draw figures/{name}.py's figures: they also read {missing.path}, "
                       f"which `python replicate.py --only {needed} --out {args.out}` writes; then "
                       f"`python replicate.py --figures-only --only {','.join(args.only)} --out {args.out}` "
                       "draws them")

        for path in [] if args.no_figures else draw(names, results_dir, figures_dir,
                                                     on_missing=None if args.figures_only else skipped):
            print_line(f"drew {path}")
        if not args.figures_only:
            _beside_the_committed(args, results_dir)
    except ResultsError as error:
        print_line(f"replicate.py: error: {error}")
        return 2
    except (KeyboardInterrupt, Terminated) as stop:
        print_line(f"replicate.py: {'terminated' if isinstance(stop, Terminated) else 'interrupted'}; finished "
                   f"units are kept in {results_dir / 'units'}; run the same command again to resume")
        return 143 if isinstance(stop, Terminated) else 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
