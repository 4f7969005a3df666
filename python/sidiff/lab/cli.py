"""``python3 -m sidiff compare``: registered by sidiff.cli through add_parser().

    python3 -m sidiff compare --out DIR [--quick] [--jobs N] [--budget P G] [--methods a,b] [--no-peers]
    python3 -m sidiff compare --out DIR --report-only     # report again from DIR/results.json

Writes DIR/report.md, results.csv, results.json, the figures and their CSV,
and prints the headline of the report.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TypeVar

__all__ = ["add_parser", "run"]

_P = TypeVar("_P", bound=argparse.ArgumentParser)


def add_parser(sub: "argparse._SubParsersAction[_P]") -> None:
    """Add the ``compare`` subcommand to sidiff's command line.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of ``python3 -m sidiff``.
    """
    p = sub.add_parser("compare", help="compare differentiators on the same data (report in --out)")
    p.add_argument("--out", default="results/compare", help="output folder, default results/compare")
    p.add_argument("--quick", action="store_true",
                   help="reduced grid (2 scenarios x 2 noise levels, h = 0.2 s) and a small tuning budget")
    p.add_argument("--jobs", type=int, default=2, help="worker processes for tuning, default 2")
    p.add_argument("--budget", type=int, nargs=2, metavar=("POPULATION", "GENERATIONS"),
                   help="tuning budget per method and scenario (default 10 10, --quick 6 4)")
    p.add_argument("--max-tune-seconds", type=float, default=None,
                   help="skip a method whose estimated tuning time exceeds this (default 15, --quick 5)")
    p.add_argument("--seed", type=int, default=0, help="optimiser seed, default 0")
    p.add_argument("--methods", default=None, help="comma-separated method names (default: all available)")
    p.add_argument("--no-peers", action="store_true", help="leave out the peer packages even if installed")
    p.add_argument("--max-samples", type=int, default=2000,
                   help="longest synthetic run in samples (duration min(200 s, N h)), default 2000")
    p.add_argument("--report-only", action="store_true",
                   help="write report.md, figures and CSV again from DIR/results.json (no run)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``python3 -m sidiff compare``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status (0).
    """
    from .compare import Settings, compare
    from .tuning import Budget

    if args.report_only:
        from .report import rewrite
        rewrite(Path(args.out))
        print(f"report: {Path(args.out) / 'report.md'}")
        return 0
    if args.jobs < 1:
        raise ValueError("--jobs: must be >= 1")
    if args.max_samples < 200:
        raise ValueError("--max-samples: must be >= 200")
    base = Settings.quick_mode() if args.quick else Settings.full()
    budget = base.budget
    if args.budget is not None:
        pop, gen = args.budget
        if pop < 5 or gen < 1:
            raise ValueError("--budget: POPULATION must be >= 5 and GENERATIONS >= 1")
        budget = Budget(population=pop, generations=gen, seed=budget.seed, max_seconds=budget.max_seconds)
    budget = Budget(population=budget.population, generations=budget.generations, seed=args.seed,
                    max_seconds=args.max_tune_seconds if args.max_tune_seconds is not None else budget.max_seconds)
    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip()) if args.methods else None
    settings = Settings(quick=base.quick, budget=budget, train_seeds=base.train_seeds,
                        heldout_seeds=base.heldout_seeds, jobs=args.jobs, peers=not args.no_peers,
                        methods=methods, max_samples=args.max_samples, timing_repeats=base.timing_repeats)
    command = "python3 -m sidiff " + " ".join(getattr(args, "argv", sys.argv[1:]))
    out = Path(args.out)
    result = compare(out, settings, command=command, progress=True)
    text = (out / "report.md").read_text(encoding="utf-8")
    head = text.split("## Methods", 1)[0]
    print(head.rstrip())
    print(f"\nreport: {out / 'report.md'}; results: {out / 'results.csv'} ({len(result['rows'])} rows)")
    return 0
