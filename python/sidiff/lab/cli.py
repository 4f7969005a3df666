"""``python3 -m sidiff compare``: registered by sidiff.cli through add_parser().

    python3 -m sidiff compare --out DIR [--quick] [--jobs N] [--executor process|dask] [--budget P G]
                              [--per-dim N] [--protocols oracle,once] [--methods a,b] [--no-peers]
                              [--peer-python PATH]
    python3 -m sidiff compare --out DIR --report-only     # report again from DIR/results.json

Writes DIR/report.md, results.csv, results.json, the figures and their CSV,
and prints the headline of the report.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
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
    p.add_argument("--executor", choices=("process", "dask"), default="process",
                   help="process pool (default) or a dask.distributed local cluster of --jobs workers")
    p.add_argument("--budget", type=int, nargs=2, metavar=("POPULATION", "GENERATIONS"),
                   help="a FIXED budget of POPULATION x GENERATIONS for every method (default: scaled with the "
                        "number of parameters, run on to convergence)")
    p.add_argument("--per-dim", type=int, default=None,
                   help="planned evaluations per tuned parameter of the scaled budget (default 250, --quick 30)")
    p.add_argument("--protocols", default="oracle,once",
                   help="comma-separated protocols: oracle (tuned per scenario), once (tuned once per h on the "
                        "nominal scenario), default both")
    p.add_argument("--peer-python", default=None,
                   help="interpreter of the peers' virtual environment (default: $SIDIFF_PEER_PYTHON, else "
                        ".venv-peers/bin/python if present)")
    p.add_argument("--max-tune-seconds", type=float, default=None,
                   help="skip a method whose estimated tuning time exceeds this (default 30, --quick 5)")
    p.add_argument("--seed", type=int, default=0, help="optimiser seed, default 0")
    p.add_argument("--methods", default=None, help="comma-separated method names (default: all available)")
    p.add_argument("--no-peers", action="store_true", help="leave out the peer packages even if installed")
    p.add_argument("--max-samples", type=int, default=2000,
                   help="longest synthetic run in samples (duration min(200 s, N h)), default 2000")
    p.add_argument("--merge", metavar="DIR", default=None,
                   help="add the rows of DIR/results.json (an earlier run of the same grid) for the methods this "
                        "run leaves out, and report on all of them: new methods beside a full run")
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
        budget = replace(budget, population=pop, generations=gen)
    if args.per_dim is not None:
        if args.per_dim < 1:
            raise ValueError("--per-dim: must be >= 1")
        budget = replace(budget, per_dim=args.per_dim)
    budget = replace(budget, seed=args.seed,
                     max_seconds=args.max_tune_seconds if args.max_tune_seconds is not None else budget.max_seconds)
    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip()) if args.methods else None
    protocols = tuple(x.strip() for x in args.protocols.split(",") if x.strip())
    settings = replace(base, budget=budget, jobs=args.jobs, peers=not args.no_peers, methods=methods,
                       max_samples=args.max_samples, protocols=protocols, executor=args.executor,
                       peer_python=args.peer_python)
    command = "python3 -m sidiff " + " ".join(getattr(args, "argv", sys.argv[1:]))
    out = Path(args.out)
    result = compare(out, settings, command=command, progress=True)
    if args.merge is not None:
        merge(out, Path(args.merge))
    text = (out / "report.md").read_text(encoding="utf-8")
    head = text.split("## Methods", 1)[0]
    print(head.rstrip())
    print(f"\nreport: {out / 'report.md'}; results: {out / 'results.csv'} ({len(result['rows'])} rows)")
    return 0


def merge(out: Path, earlier: Path) -> None:
    """Add to ``out/results.json`` the rows of ``earlier/results.json`` whose method ``out`` did not run
    (same scenarios and protocols), record where they came from, and write the report again.

    Parameters
    ----------
    out : pathlib.Path
        This run's folder.
    earlier : pathlib.Path
        The earlier run's folder.
    """
    import json
    from .report import rewrite
    data = json.loads((out / "results.json").read_text(encoding="utf-8"))
    try:
        other = json.loads((earlier / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"--merge: cannot read {earlier / 'results.json'}: {exc}") from None
    mine = {r["method"] for r in data["rows"]}
    scenarios = {r["scenario"] for r in data["rows"]}
    added = [r for r in other["rows"] if r["method"] not in mine and r["scenario"] in scenarios]
    data["rows"] = added + data["rows"]
    data["meta"].setdefault("merged_from", []).append({"folder": str(earlier), "rows": len(added),
                                                       "command": other.get("meta", {}).get("command", "")})
    (out / "results.json").write_text(json.dumps(data, indent=1, default=str) + "\n", encoding="utf-8")
    rewrite(out)
