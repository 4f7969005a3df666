# SPDX-License-Identifier: MIT
"""Command line of the comparison lab: ``python3 -m sidiff_lab <command>``.

    python3 -m sidiff_lab compare --out DIR [--quick] [--jobs N] [--executor process|dask] [--budget P G]
                                  [--per-dim N] [--protocols oracle,once] [--methods a,b] [--no-peers]
                                  [--peer-python PATH]
    python3 -m sidiff_lab compare --out DIR --report-only     # report again from DIR/results.json
    python3 -m sidiff_lab truth-free | generalise | invariances | designs | robust-tune | reproduce | tune ...

``compare`` writes DIR/report.md, results.csv, results.json, the figures and
their CSV, and prints the headline of the report; ``reproduce`` is the
paper's experiment on the simulated bench (``make demo``), ``tune`` the
bench's SSE tuning (``make tune``). Errors, Ctrl-C and SIGTERM are handled
as by ``python3 -m sidiff`` (:func:`sidiff.cli.run_cli`): status 2 and one line
on stderr, 130, 143.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable, List, Optional, Sequence, TypeVar

from sidiff import csvio
from sidiff.cli import Parser, UsageError, run_cli
from sidiff.config import preset
from sidiff.csvio import InputError

if TYPE_CHECKING:
    from .experiments.paper import Experiment

__all__ = ["add_compare", "build_parser", "main", "merge", "run_compare"]

_P = TypeVar("_P", bound=argparse.ArgumentParser)


def add_compare(sub: "argparse._SubParsersAction[_P]") -> None:
    """Add the ``compare`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of ``python3 -m sidiff_lab``.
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
    p.add_argument("--scenarios", default=None,
                   help="comma-separated scenario names of the grid (default: all of it)")
    p.add_argument("--no-peers", action="store_true", help="leave out the peer packages even if installed")
    p.add_argument("--max-samples", type=int, default=2000,
                   help="longest synthetic run in samples (duration min(200 s, N h)), default 2000")
    p.add_argument("--merge", metavar="DIR", default=None,
                   help="add the rows of DIR/results.json (an earlier run of the same grid) for the methods this "
                        "run leaves out, and report on all of them: new methods beside a full run")
    p.add_argument("--report-only", action="store_true",
                   help="write report.md, figures and CSV again from DIR/results.json (no run)")
    p.set_defaults(func=run_compare)


def run_compare(args: argparse.Namespace) -> int:
    """Run ``python3 -m sidiff_lab compare``.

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
    if args.scenarios:
        wanted = [x.strip() for x in args.scenarios.split(",") if x.strip()]
        specs = {s.name: s for s in settings.scenarios()}
        unknown = [x for x in wanted if x not in specs]
        if unknown:
            raise ValueError(f"--scenarios: not in the grid: {', '.join(unknown)}; the grid: {', '.join(specs)}")
        settings = replace(settings, scenario_list=tuple(specs[x] for x in wanted))
    command = "python3 -m sidiff_lab " + " ".join(getattr(args, "argv", sys.argv[1:]))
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


def _cmd_robust_tune(args: argparse.Namespace) -> int:
    from . import robust
    if not Path(args.oracle).exists():
        raise InputError(f"{args.oracle}: no such file (run make compare first, or give --oracle)")
    try:
        hs = tuple(float(v) for v in args.h.split(","))
    except ValueError:
        raise UsageError(f"argument --h: not a list of numbers: {args.h!r}") from None
    if not all(0 < h < float("inf") for h in hs):
        raise UsageError(f"argument --h: every h must be finite and > 0, got {args.h!r}")
    out = Path(args.out)
    csvio.check_files({"--oracle": args.oracle}, {"--out": out})
    csvio.check_writable(out, "--out")
    best = robust.oracle_best(Path(args.oracle))          # OracleError (a ValueError): one line, status 2
    robust.check_oracle(best, Path(args.oracle), hs)
    rows, reports = robust.tune_table(best, hs)
    csvio.write_atomic(out, csvio.json_text({"rows": rows, "reports": [asdict(r) for r in reports],
                                             "oracle": args.oracle}), "--out")
    print(robust.format_table(rows, reports))
    return 0

def _check_out_folder(out: Path, files: Sequence[str]) -> None:
    """Refuse, before any work, an output folder whose files cannot be written (sidiff.csvio.check_writable)."""
    for name in files:
        csvio.check_writable(out / name, "--out")

def _cmd_generalise(args: argparse.Namespace) -> int:
    from .generalise import REFERENCE_PER_DIM, SEARCHES, run
    per_dim = REFERENCE_PER_DIM if args.per_dim is None else args.per_dim
    searches = SEARCHES if args.searches is None else args.searches
    if per_dim < 1 or args.jobs < 1:
        raise UsageError("--per-dim and --jobs: must be >= 1")
    if searches < 1:
        raise UsageError(f"--searches {searches}: must be >= 1")
    _check_out_folder(Path(args.out), ("generalise.csv", "generalise.md"))
    run(Path(args.out), per_dim, args.jobs, args.quick, command="python3 -m sidiff_lab " + " ".join(args.argv),
        searches=searches)
    print((Path(args.out) / "generalise.md").read_text(encoding="utf-8").rstrip())
    return 0

def _cmd_invariances(args: argparse.Namespace) -> int:
    from .invariances import run
    _check_out_folder(Path(args.out), ("invariances.json", "invariances.md"))
    run(Path(args.out), args.quick, command="python3 -m sidiff_lab " + " ".join(args.argv))
    print((Path(args.out) / "invariances.md").read_text(encoding="utf-8").rstrip())
    return 0

def _cmd_designs(args: argparse.Namespace) -> int:
    from .designs import run
    ref = Path(args.reference)
    if not ref.is_file():
        raise UsageError(f"--reference {ref}: not a file (make generalise writes it)")
    _check_out_folder(Path(args.out), ("designs.md",))
    grid_csv = Path(args.grid) if args.grid else None
    if grid_csv is not None and not grid_csv.is_file():
        raise UsageError(f"--grid {grid_csv}: not a file (make compare writes it)")
    lab_h = [float(v) for v in args.lab_h.split(",") if v]
    for v in lab_h:
        if v not in (0.002, 0.02, 0.2):
            raise UsageError(f"--lab-h {v:g}: the lab's grid has h = 0.002, 0.02 and 0.2 s")
    if args.jobs < 1:
        raise UsageError("argument --jobs: must be >= 1")
    run(Path(args.out), ref, args.quick, command="python3 -m sidiff_lab " + " ".join(args.argv), grid_csv=grid_csv,
        lab_h=lab_h, jobs=args.jobs)
    print((Path(args.out) / "designs.md").read_text(encoding="utf-8").rstrip())
    return 0

def _truth_free_methods() -> List[str]:
    """The methods ``truth-free`` can check: the lab's (without the peer packages) that have parameters to tune."""
    from .methods import registry
    return [m.name for m in registry(peers=False).methods if m.params_space(0.02)]

def _cmd_truth_free(args: argparse.Namespace) -> int:
    from sidiff.tuning.recording import PER_DIM
    from .truthfree import TRUTH_PER_DIM, example_figure, run
    per_dim = PER_DIM if args.per_dim is None else args.per_dim
    truth_per_dim = TRUTH_PER_DIM if args.truth_per_dim is None else args.truth_per_dim
    if per_dim < 1 or args.jobs < 1 or truth_per_dim < 1:
        raise UsageError("--per-dim, --truth-per-dim and --jobs: must be >= 1")
    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    allowed = _truth_free_methods()
    unknown = [m for m in methods if m not in allowed]
    if not methods or unknown:
        what = "no method given" if not methods else ", ".join(unknown) + ": not a lab method with parameters to tune"
        raise UsageError(f"argument --methods: {what}; choose from {', '.join(allowed)}")
    _check_out_folder(Path(args.out), ("truth_free.csv", "truth_free.md", "tune_from_recording.png"))
    rows = run(Path(args.out), methods, per_dim, args.jobs, args.quick, truth_per_dim,
               command="python3 -m sidiff_lab " + " ".join(args.argv))
    print((Path(args.out) / "truth_free.md").read_text(encoding="utf-8").rstrip())
    scores = example_figure(Path(args.out) / "tune_from_recording.png", per_dim, truth_per_dim)
    print("example (docs/tuning.md): held-out J " + ", ".join(f"{k} {v:.3g}" for k, v in scores.items()))
    return 0

def _experiment_from_args(args: argparse.Namespace) -> Experiment:
    from .experiments.paper import Experiment
    from .plant import Scenario, SensorParams

    if args.seeds < 1:
        raise UsageError("--seeds: must be >= 1")
    if not args.duration > args.steady_from:
        raise UsageError("--duration: must exceed --steady-from")
    sensor = SensorParams(noise_std_m=args.noise, quantisation_m=args.quantisation)
    scenario = Scenario(duration_s=args.duration, disturbance=args.disturbance, friction=args.friction,
                        perturbation_cylinder=args.perturbation_cylinder,
                        temperature_drift_K=args.temperature_drift)
    return Experiment(sensor=sensor, scenario=scenario, steady_from_s=args.steady_from,
                      seeds=tuple(range(args.first_seed, args.first_seed + args.seeds)))

def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .experiments.paper import reproduce
    exp = _experiment_from_args(args)
    command = "python3 -m sidiff_lab " + " ".join(args.argv)
    summary = reproduce(exp, args.out, command=command, figures=not args.no_figures)
    print((Path(args.out) / "summary.md").read_text(encoding="utf-8"))
    return 0 if summary else 1

def _cmd_tune(args: argparse.Namespace) -> int:
    from .experiments.tune import Space, dask_executor, tune
    if args.data is not None:
        raise UsageError("argument --data: tuning from a recording is the sidiff library's command: "
                         "python3 -m sidiff tune --data REC.csv")
    if args.train_seeds < 1 or args.heldout_seeds < 1:
        raise UsageError("--train-seeds and --heldout-seeds: must be >= 1")
    if (args.maxiter is None) != (args.popsize is None):
        raise UsageError("--maxiter and --popsize: give both (a fixed budget) or neither (the lab's rule)")
    if args.maxiter is not None and (args.maxiter < 0 or args.popsize < 1):
        raise UsageError("--maxiter: must be >= 0; --popsize: must be >= 1")
    args.seeds, args.first_seed = 1, 0
    exp = _experiment_from_args(args)
    out = Path(args.out)
    report_path = out.with_name(out.stem + "_report.json")
    csvio.check_files({}, {"--out": out, "the report": report_path})
    csvio.check_writable(out, "--out")
    csvio.check_writable(report_path, "the report")
    train = tuple(range(args.train_seeds))
    held = tuple(range(1000, 1000 + args.heldout_seeds))
    client = executor = None
    if args.executor == "dask":
        client, executor = dask_executor(args.workers)
    try:
        adaptive = args.base == "paper-adaptive"
        space = Space(adaptation=adaptive, gains=args.tune_gains, alpha=args.tune_alpha, theta=not adaptive)
        res = tune(exp, train, held, space, against=args.against, maxiter=args.maxiter, popsize=args.popsize,
                   seed=args.seed, executor=executor, progress=True, base=preset(args.base))
    finally:
        if client is not None:
            client.close()
            client.cluster.close()
    report = res.to_dict()
    report.update({"command": "python3 -m sidiff_lab " + " ".join(args.argv), "train_seeds": list(train),
                   "heldout_seeds": list(held), "against": args.against})
    csvio.write_atomic(out, res.config.to_json() + "\n", "--out")
    csvio.write_atomic(report_path, csvio.json_text(report), "the report")
    print(f"score J (2 = as good as paper-constant; lower is better), against the {args.against}:")
    print(f"  tuned:          train {res.train_score:.4f}   held-out {res.heldout_score:.4f}")
    print(f"  paper-adaptive: train {res.paper_adaptive_train:.4f}   held-out {res.paper_adaptive_heldout:.4f}")
    for name, value in zip(res.names, res.values):
        print(f"  {name} = {value:.6g}")
    print(f"best training J after 25/50/100 % of the evaluations: {res.j25:.4f} / {res.j50:.4f} / {res.j100:.4f} "
          f"({'converged' if res.converged else 'NOT converged: less than 2 % improvement was not reached'})")
    print(f"{res.evaluations} evaluations in {res.seconds:.1f} s; configuration written to {out}, report to {report_path}")
    return 0

def _add_bench_options(p: argparse.ArgumentParser, seeds: bool = True) -> None:
    from .plant.params import DISTURBANCES, FRICTION_MODELS
    if seeds:
        p.add_argument("--seeds", type=int, default=1, help="number of noise seeds (Monte-Carlo), default 1")
        p.add_argument("--first-seed", type=int, default=0, help="first seed, default 0")
    p.add_argument("--noise", type=float, default=2e-6, help="sensor noise std [m], default 2e-6")
    p.add_argument("--quantisation", type=float, default=1e-5, help="sensor quantisation [m], default 1e-5")
    p.add_argument("--duration", type=float, default=200.0, help="run length [s], default 200")
    p.add_argument("--steady-from", type=float, default=20.0, help="start of the SSE window [s], default 20")
    p.add_argument("--disturbance", choices=DISTURBANCES, default="sine", help="perturbation force, default sine")
    p.add_argument("--friction", choices=FRICTION_MODELS, default="karnopp", help="friction model, default karnopp")
    p.add_argument("--perturbation-cylinder", action="store_true",
                   help="simulate the perturbation actuator as a second cylinder")
    p.add_argument("--temperature-drift", type=float, default=0.0, help="slow temperature drift [K], default 0")


def _add_command(sub: "argparse._SubParsersAction[_P]", name: str, about: str, out: str,
                 func: Callable[[argparse.Namespace], int]) -> argparse.ArgumentParser:
    """A subcommand that writes into a folder, run by ``func``: its parser, with --out."""
    p: argparse.ArgumentParser = sub.add_parser(name, help=about)
    p.add_argument("--out", default=out, help=f"output folder, default {out}")
    p.set_defaults(func=func)
    return p


def _add_study(sub: "argparse._SubParsersAction[_P]", name: str, about: str, out: str,
               func: Callable[[argparse.Namespace], int], tuned: str, quick: str) -> argparse.ArgumentParser:
    """A study's subcommand, run by ``func``, with the options every study has: --out, --per-dim, --jobs, --quick."""
    p = _add_command(sub, name, about, out, func)
    p.add_argument("--per-dim", type=int, default=None, help=f"evaluations per tuned parameter of {tuned}")
    p.add_argument("--jobs", type=int, default=2, help="worker processes, default 2")
    p.add_argument("--quick", action="store_true", help=quick)
    return p


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python3 -m sidiff_lab`` and its subcommands.

    Returns
    -------
    argparse.ArgumentParser
        Each subcommand sets ``func``, the function that runs it; errors
        raise :class:`sidiff.cli.UsageError` instead of exiting.
    """
    parser = Parser(prog="python3 -m sidiff_lab",
                    description="The comparison lab of sidiff: differentiators compared, the scaled preset checked, "
                                "the paper's experiment on the simulated bench.")
    sub = parser.add_subparsers(dest="command", parser_class=Parser)
    sub.required = True
    add_compare(sub)

    rb = sub.add_parser("robust-tune", help="tune the scaled preset's table (docs/tuning.md; needs a lab run)")
    rb.add_argument("--oracle", default="results/compare/results.csv",
                    help="results.csv of a make compare run (the best J per scenario), default "
                         "results/compare/results.csv")
    rb.add_argument("--out", default="results/robust/table.json", help="output, default results/robust/table.json")
    rb.add_argument("--h", default="0.002,0.02,0.2", help="the rows' sampling periods, comma-separated")
    rb.set_defaults(func=_cmd_robust_tune)

    ge = _add_study(sub, "generalise", "the scaled preset on signals and h it was not tuned on, against "
                                      "oracle-tuned references", "results/generalise", _cmd_generalise,
                    "the references (default: the lab's, 250)", "one scenario (a smoke run)")
    ge.add_argument("--searches", type=int, default=None,
                    help="independent searches of every tuning, the best on the training runs kept (default 3)")
    inv = _add_command(sub, "invariances", "the untuned configurations' invariances: scale, sine response, standstill",
                       "results/invariances", _cmd_invariances)
    inv.add_argument("--quick", action="store_true", help="h = 0.01 s only, two frequencies a decade")
    de = _add_command(sub, "designs", "candidate untuned designs (banks of Kalman lanes) on generalise's held-out "
                                      "runs, against its oracle-tuned references", "results/designs", _cmd_designs)
    de.add_argument("--reference", default="results/generalise/generalise.csv",
                    help="generalise.csv of a full make generalise run (each scenario's best oracle J)")
    de.add_argument("--grid", default="", help="results.csv of a full make compare: score the lab's grid too "
                                               "(kalman_bank, kalman-likelihood, tune-data, tune-data-kalman, scaled-preset)")
    de.add_argument("--jobs", type=int, default=2, help="worker processes for the lab's grid, default 2")
    de.add_argument("--quick", action="store_true", help="the first scenario; invariances at h = 0.01 s, one frequency a decade")
    de.add_argument("--lab-h", default="", help="comma-separated h of the lab's grid (0.002, 0.02, 0.2) at which "
                                                "kalman_bank and the gated designs are scored against the scaled preset")

    tf = _add_study(sub, "truth-free", "the lab's check of tune --data: truth-free against truth-tuned J",
                    "results/truth_free", _cmd_truth_free, "the truth-free tuning (default: tune --data's, 100)",
                    "only the white-noise scenarios at h = 0.02 s")
    tf.add_argument("--methods", default="sidiff-scaled,baseline-kalman", help="lab methods, comma-separated")
    tf.add_argument("--truth-per-dim", type=int, default=None,
                    help="evaluations per tuned parameter of the truth-tuned reference (default: the lab's, 250)")

    r = _add_command(sub, "reproduce", "the paper's experiment on the simulated bench (Figs. 4-12, SSE)",
                     "results/paper", _cmd_reproduce)
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    _add_bench_options(r)

    tu = sub.add_parser("tune", help="tune the adaptation on the simulated bench (SSE; make tune)")
    tu.add_argument("--data", default=None, help=argparse.SUPPRESS)   # the library's tune --data: refused, saying so
    tu.add_argument("--out", default="results/tune/best.json", help="best configuration (JSON for --config)")
    tu.add_argument("--train-seeds", type=int, default=3, help="training noise seeds, default 3")
    tu.add_argument("--heldout-seeds", type=int, default=3, help="held-out noise seeds, default 3")
    tu.add_argument("--maxiter", type=int, default=None,
                    help="with --popsize: a fixed budget of this many generations after the first (default: the "
                         "comparison lab's budget rule, run on to convergence)")
    tu.add_argument("--popsize", type=int, default=None,
                    help="with --maxiter: population = POPSIZE x the number of tuned parameters")
    tu.add_argument("--seed", type=int, default=0, help="optimiser seed, default 0")
    tu.add_argument("--against", choices=("reference", "truth"), default="reference",
                    help="SSE against the reference derivatives (the paper's way) or the true states")
    tu.add_argument("--base", choices=("paper-adaptive", "paper-constant"), default="paper-adaptive",
                    help="start from Case 2 and tune g, ε, τ (default), or from Case 1 and tune the constant θ")
    tu.add_argument("--tune-gains", action="store_true", help="also tune λ1, λ2 of both stages")
    tu.add_argument("--tune-alpha", action="store_true", help="also tune α of both stages")
    tu.add_argument("--executor", choices=("process", "dask"), default="process",
                    help="local process pool (default) or a dask.distributed local cluster")
    tu.add_argument("--workers", type=int, default=2, help="dask workers, default 2")
    _add_bench_options(tu, seeds=False)
    tu.set_defaults(func=_cmd_tune)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """``python3 -m sidiff_lab``: :func:`build_parser`'s command run by :func:`sidiff.cli.run_cli`.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``sys.argv[1:]`` when not given).

    Returns
    -------
    int
        0, or 1 when ``reproduce`` wrote no summary; 2, 130 and 143 as for
        ``python3 -m sidiff`` (an error, Ctrl-C, SIGTERM: one line on stderr,
        ``sidiff-lab: ...``, and no partial output file).
    """
    return run_cli(build_parser(), argv, prog="sidiff-lab")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
