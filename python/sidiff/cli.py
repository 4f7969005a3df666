"""Command line: ``python3 -m sidiff differentiate|demo`` (spec §9).

Bad configuration, unreadable input or bad arguments: exit status 2 and a
single line on stderr, no traceback. An output file is replaced only once
it is completely written; interrupted (Ctrl-C, SIGTERM), the command
leaves the target as it was, prints one line and exits with 130 or 143.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, List, NoReturn, Optional, Sequence, TextIO, Union

import numpy as np

from .config import ROBUST_H_RANGE, Config, ConfigError, PRESETS, preset
from . import csvio
from .csvio import InputError, atomic_output, check_distinct, iter_samples, read_samples
from .trace import write_rows

if TYPE_CHECKING:
    from .baselines import BaselineConfig
    from .experiments.paper import Experiment

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line arguments (exit status 2, one line on stderr)."""


class Terminated(BaseException):
    """SIGTERM, raised where the command is so that its files are cleaned up (exit status 143)."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise Terminated()


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as one line (no usage block)."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _cmd_differentiate(args: argparse.Namespace) -> int:
    # One loader for every method (sidiff.factory): --method picks a baseline at --h, a --config
    # JSON names its method (none: the cascade's schema), else the --preset cascade.
    from .baselines import default_config
    from .factory import load_config, make

    if args.method is not None:
        source: Union[Config, BaselineConfig] = default_config(args.method, 0.2 if args.h is None else args.h)
    elif args.config is not None:
        if args.h is not None:
            raise UsageError("argument --h: only with --method or --preset (a configuration file has its own h)")
        source = load_config(args.config)
    elif args.preset == "robust" and args.h is None:
        raise UsageError("argument --h: required with --preset robust (it is made for the sampling period)")
    else:
        source = preset(args.preset, h=args.h)
    check_distinct(args.input, args.output)
    diff = make(source, backend=args.backend)
    progress = _Progress(sys.stderr) if sys.stderr.isatty() else None
    # Block by block (csvio.BLOCK samples): memory stays bounded for any input, and the object carries
    # its state from one block to the next, so the file is the same, byte for byte, as one whole run.
    try:
        with atomic_output(args.output) as fh:
            fh.write(",".join(diff.TRACE.COLUMNS) + "\n")
            for y in iter_samples(args.input, block=csvio.BLOCK, progress=None if progress is None else progress.update):
                write_rows(fh, diff.process(y))
    except OSError as exc:
        raise InputError(f"cannot write output {args.output}: {exc.strerror}") from None
    finally:
        if progress is not None:
            progress.close()
    return 0


class _Progress:
    """A one-line progress report on a terminal: the share of the input read, at most twice a second,
    and only once a run has taken a second (short runs print nothing)."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.start = time.monotonic()
        self.last = 0.0
        self.shown = False

    def update(self, done: int, size: int) -> None:
        now = time.monotonic()
        if now - self.start < 1.0 or now - self.last < 0.5:
            return
        self.last = now
        self.shown = True
        share = 100.0 * done / size if size else 100.0
        self.stream.write(f"\rdifferentiate: {done / 2**20:.1f} of {size / 2**20:.1f} MiB read ({share:.0f} %)")
        self.stream.flush()

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


def _cmd_robust_tune(args: argparse.Namespace) -> int:
    from .lab import robust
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
    csvio.write_atomic(out, csvio.json_text({"rows": rows, "reports": reports, "oracle": args.oracle}), "--out")
    print(robust.format_table(rows, reports))
    return 0


def _check_out_folder(out: Path, files: Sequence[str]) -> None:
    """Refuse, before any work, an output folder whose files cannot be written (csvio.check_writable)."""
    for name in files:
        csvio.check_writable(out / name, "--out")


def _cmd_generalise(args: argparse.Namespace) -> int:
    from .lab.generalise import REFERENCE_PER_DIM, run
    per_dim = REFERENCE_PER_DIM if args.per_dim is None else args.per_dim
    if per_dim < 1 or args.jobs < 1:
        raise UsageError("--per-dim and --jobs: must be >= 1")
    _check_out_folder(Path(args.out), ("generalise.csv", "generalise.md"))
    run(Path(args.out), per_dim, args.jobs, args.quick)
    print((Path(args.out) / "generalise.md").read_text(encoding="utf-8").rstrip())
    return 0


def _truth_free_methods() -> List[str]:
    """The methods ``truth-free`` can check: the lab's (without the peer packages) that have parameters to tune."""
    from .lab.methods import registry
    return [m.name for m in registry(peers=False).methods if m.params_space(0.02)]


def _cmd_truth_free(args: argparse.Namespace) -> int:
    from .lab.recording import PER_DIM
    from .lab.truthfree import TRUTH_PER_DIM, example_figure, run, summary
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
    rows = run(Path(args.out), methods, per_dim, args.jobs, args.quick, truth_per_dim)
    print(summary(rows, per_dim, truth_per_dim))
    scores = example_figure(Path(args.out) / "tune_from_recording.png", per_dim, truth_per_dim)
    print("example (docs/tuning.md): held-out J " + ", ".join(f"{k} {v:.3g}" for k, v in scores.items()))
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo
    print(run_demo(duration_s=args.duration, seed=args.seed))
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
    command = "python3 -m sidiff " + " ".join(args.argv)
    summary = reproduce(exp, args.out, command=command, figures=not args.no_figures)
    print((Path(args.out) / "summary.md").read_text(encoding="utf-8"))
    return 0 if summary else 1


#: How far a step of the t column may be from the mean period, as a share of it (plus the float resolution
#: of t), for tune --data to take h from t: beyond it the samples are not evenly spaced (jitter, a gap).
H_JITTER = 0.1


def _h_from_t(path: str) -> float:
    """The sampling period of a recording with a ``t`` column: (t_last − t_first) / (n − 1).

    The mean period, exact to the rounding of t divided by n − 1 (the median of float64 steps of epoch
    timestamps erred by 1e-3), given as the shortest decimal number within that uncertainty (the
    logged period: 1e-4, not 9.9999999997e-05). Refused (InputError, "give --h") when t is not finite,
    does not increase, or has a step more than :data:`H_JITTER` from the mean period (jitter or a gap).
    """
    blocks = list(iter_samples(path, column="t"))
    t = np.concatenate(blocks) if blocks else np.empty(0)
    n = t.size
    if n < 2:
        raise InputError(f"{path}: t needs at least two samples to give the sampling period; give --h")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"{path}: t is not finite on line {bad[0] + 2}; give --h")
    steps = np.diff(t)
    back = np.flatnonzero(~(steps > 0))
    if back.size:
        raise InputError(f"{path}: t must increase, it does not on line {back[0] + 3}; give --h")
    h = float((t[-1] - t[0]) / (n - 1))
    if not (h > 0 and h < float("inf")):
        raise InputError(f"{path}: t gives no usable sampling period; give --h")
    resolution = 2.0 * float(np.spacing(max(abs(t[0]), abs(t[-1]))))    # of a step between two values of t
    dev = np.abs(steps - h)
    k = int(np.argmax(dev))
    if dev[k] > H_JITTER * h + resolution:
        where = f"between lines {k + 2} and {k + 3}"
        if steps[k] > 1.5 * h:
            raise InputError(f"{path}: t has a gap of {steps[k]:.6g} s {where} ({steps[k] / h:.3g} × the mean "
                             f"period {h:.6g} s): the samples are not evenly spaced; give --h")
        raise InputError(f"{path}: t is not evenly spaced: the step {where} is {steps[k]:.6g} s, "
                         f"{100 * dev[k] / h:.3g} % off the mean period {h:.6g} s (at most {100 * H_JITTER:g} %); "
                         "give --h")
    # The mean period is uncertain by the end points' deviations from a straight line over n − 1 steps.
    resid = float(np.max(np.abs((t - t[0]) - np.arange(n) * h)))
    u = 2.0 * (resid + resolution) / (n - 1)
    for digits in range(1, 18):
        short = float(f"{h:.{digits}g}")
        if abs(short - h) <= u:
            return short
    return h


def _tune_data_methods() -> List[str]:
    """The methods ``tune --data`` offers: those whose configuration ``differentiate --config`` runs (the
    cascade's, with parameters to tune, and the library's baselines); the lab's other methods do not."""
    from .baselines import METHODS as _BASELINES
    return ["sidiff-scaled", "sidiff-case1", "sidiff-case2"] + [f"baseline-{m}" for m in _BASELINES]


def _cmd_tune_data(args: argparse.Namespace) -> int:
    """``tune --data``: tune a method from a recording alone (sidiff.lab.recording)."""
    import math
    from dataclasses import replace
    from .emit import emit
    from .lab.methods import get_method
    from .lab.recording import MAX_SAMPLES, MIN_SAMPLES, PER_DIM, RecordingError, tune_recording
    from .lab.tuning import Budget
    if args.method not in _tune_data_methods():        # argparse's choices check a given --method already
        raise UsageError(f"argument --method: {args.method!r} is not tuned from data; choose from "
                         f"{', '.join(_tune_data_methods())}")
    if args.emit is not None and not args.method.startswith("sidiff-"):
        raise UsageError("argument --emit: only for the cascade's methods (sidiff-*)")
    if args.per_dim is not None and args.per_dim < 1:
        raise UsageError("argument --per-dim: must be >= 1")
    if args.pieces < 1:
        raise UsageError("argument --pieces: must be >= 1")
    budget = Budget.with_plan(PER_DIM if args.per_dim is None else args.per_dim)
    max_seconds = budget.max_seconds if args.max_seconds is None else args.max_seconds
    if not max_seconds > 0:
        raise UsageError(f"argument --max-seconds: must be > 0 (inf: no limit), got {max_seconds!r}")
    max_samples = MAX_SAMPLES if args.max_samples is None else args.max_samples
    if max_samples < MIN_SAMPLES:
        raise UsageError(f"argument --max-samples: must be >= {MIN_SAMPLES}")
    budget = replace(budget, max_seconds=max_seconds)
    # Every file written, checked against the input and each other, and for writing, before any work.
    out = Path(args.out)
    code = None if args.emit is None else out.with_suffix({"c": ".h", "cpp": ".hpp", "stream": ".args"}[args.emit])
    report_path = out.with_name(out.stem + "_report.json")
    outputs = {"--out": out, "the code file (--emit)": code, "the report": report_path}
    csvio.check_files({"--data": args.data}, outputs)
    for name, path in outputs.items():
        if path is not None:
            csvio.check_writable(path, name)
    try:
        method = get_method(args.method, peers=False)
    except KeyError as exc:
        raise UsageError(f"argument --method: {exc.args[0]}") from None
    h = args.h if args.h is not None else _h_from_t(args.data)
    lo_h, hi_h = ROBUST_H_RANGE     # the robust preset's: every method's defaults and the criterion are made for it
    if not lo_h <= h <= hi_h:
        raise ConfigError("h", f"out of range for tune --data, allowed [{lo_h:g}, {hi_h:g}] (seconds), got {h!r}")
    y = read_samples(args.data)
    try:
        rec = tune_recording(method, y, h, budget, segments=args.pieces, max_samples=max_samples)
    except RecordingError as exc:
        raise InputError(f"{args.data}: {exc}") from None
    r = rec.result
    if r.status == "skipped":
        raise InputError(f"{args.method} was not tuned: {r.reason} (--max-seconds S raises the limit, inf lifts it; "
                         "--max-samples or --per-dim lower the cost)")
    if r.status != "ok" or not math.isfinite(r.score_train):
        raise InputError(f"{args.method} was not tuned from {args.data}: {r.reason or 'no finite truth-free J'}")
    cfg = getattr(method.make(h, r.params), "config", None)   # a cascade's runner holds its Config
    if cfg is not None:
        text = cfg.to_json() + "\n"
    else:
        from .baselines import BaselineConfig
        name = args.method.split("-", 1)[1]
        ints = {p.name for p in method.params_space(h) if p.integer}
        params = {k: (int(round(v)) if k in ints else float(v))
                  for k, v in dict(method.defaults(h), **r.params).items()}
        text = BaselineConfig(name, h, params).to_json() + "\n"
    report = {"command": "python3 -m sidiff " + " ".join(args.argv), "method": args.method, "h": h,
              "samples": int(y.shape[0]), "noise": rec.noise, "window": rec.window, "pieces": rec.pieces,
              "piece_samples": rec.piece_samples, "score": r.score_train, "score_default": rec.score_default,
              "evaluations": r.evaluations, "planned": r.planned, "j25": r.j25, "j50": r.j50, "j100": r.j100,
              "converged": r.converged, "cpu_seconds": r.cpu_seconds, "notes": r.notes, "params": r.params}
    csvio.write_atomic(out, text, "--out")
    if code is not None:
        assert cfg is not None
        csvio.write_atomic(code, emit(cfg, args.emit), "the code file (--emit)")
    csvio.write_atomic(report_path, csvio.json_text(report), "the report")
    spread = rec.piece_samples * rec.cut < y.shape[0]
    print(f"{args.method} tuned from {args.data}: {y.shape[0]} samples at h = {h:g} s, noise level "
          f"{rec.noise:.3g} (third differences), future fit of {rec.window} samples, {rec.pieces} pieces of "
          f"{rec.piece_samples} samples" + (f", one from the middle of each of {rec.cut} equal parts (--max-samples "
                                            f"{max_samples})" if spread else "")
          + (f", {rec.cut - rec.pieces} left out (no future fits)" if rec.cut > rec.pieces else ""))
    print(f"  truth-free J: tuned {r.score_train:.4g}, defaults {rec.score_default:.4g}")
    print(f"  best J after 25/50/100 % of {r.evaluations} evaluations: {r.j25:.4g} / {r.j50:.4g} / {r.j100:.4g} "
          f"({'converged' if r.converged else 'NOT converged'}; {r.cpu_seconds:.1f} CPU s)")
    for note in r.notes:
        print(f"  note: {note}")
    for key, value in sorted(r.params.items()):
        print(f"  {key} = {value:.6g}")
    print(f"configuration written to {out}" + ("" if code is None else f", code to {code}")
          + f", report to {report_path}")
    return 0


def _cmd_tune(args: argparse.Namespace) -> int:
    from .experiments.tune import Space, dask_executor, tune
    if args.data is not None:
        return _cmd_tune_data(args)
    for flag in ("h", "emit", "per_dim", "max_seconds", "max_samples"):
        if getattr(args, flag) is not None:
            raise UsageError(f"argument --{flag.replace('_', '-')}: only with --data")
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
    report.update({"command": "python3 -m sidiff " + " ".join(args.argv), "train_seeds": list(train),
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


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python3 -m sidiff`` and its subcommands.

    Returns
    -------
    argparse.ArgumentParser
        Each subcommand sets ``func``, the function that runs it; errors
        raise :class:`UsageError` instead of exiting.
    """
    parser = _Parser(prog="python3 -m sidiff",
                     description="θ-adaptive semi-implicit homogeneous differentiator (Michel et al.).")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    sub.required = True

    from .baselines import METHODS as _BASELINES
    d = sub.add_parser("differentiate", help="run the cascade (or a baseline differentiator) over a CSV of samples")
    src = d.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", metavar="CFG.json",
                     help="configuration file (spec §9; a baseline's when it has a top-level \"method\")")
    src.add_argument("--preset", choices=sorted(PRESETS),
                     help="named preset: robust (the scaled law, for any h; needs --h), or the paper's, as "
                          "printed (h 0.2 unless --h; paper-adaptive has theta_max 1, which can stop a stage "
                          "from correcting; for use, a configuration with theta_max 0.9)")
    src.add_argument("--method", choices=_BASELINES,
                     help="a baseline differentiator with its default parameters (sidiff.baselines)")
    d.add_argument("--h", type=float, default=None, metavar="H",
                   help="sampling period [s] of --method (default 0.2) or --preset (required by robust)")
    d.add_argument("--input", required=True, metavar="IN.csv", help="header 'y' or 't,y'")
    d.add_argument("--output", required=True, metavar="OUT.csv",
                   help="spec §9 columns; for a baseline t,y,position,velocity,acceleration,valid")
    d.add_argument("--backend", choices=("cpp", "reference"), default="cpp",
                   help="C++ core (default) or the NumPy reference")
    d.set_defaults(func=_cmd_differentiate)

    r = sub.add_parser("reproduce", help="the paper's experiment on the simulated bench (Figs. 4-12, SSE)")
    r.add_argument("--out", default="results/paper", help="output folder, default results/paper")
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    _add_bench_options(r)
    r.set_defaults(func=_cmd_reproduce)

    tu = sub.add_parser("tune", help="tune from a recording (--data), or the adaptation on the simulated bench")
    tu.add_argument("--data", metavar="REC.csv", default=None,
                    help="tune from this recording of positions alone (header y or t,y), by the truth-free "
                         "criterion of sidiff.lab.recording; the options below up to --pieces apply to it")
    tu.add_argument("--h", type=float, default=None, metavar="H",
                    help="with --data: sampling period [s] (default: (t_last - t_first)/(n - 1) from the t column, "
                         "refused when t is not evenly spaced within 10 %% or has a gap)")
    tu.add_argument("--method", default="sidiff-scaled", choices=_tune_data_methods(), metavar="METHOD",
                    help="with --data: the method to tune, one whose configuration differentiate --config runs: "
                         "sidiff-scaled (default: the scaled law from the robust preset), sidiff-case1, "
                         "sidiff-case2, baseline-<name> (" + ", ".join(_BASELINES) + ")")
    tu.add_argument("--emit", choices=("c", "cpp", "stream"), default=None,
                    help="with --data: also write the configuration as a C initialiser (.h), a C++ function "
                         "(.hpp) or sidiff_stream arguments (.args) beside --out")
    tu.add_argument("--per-dim", type=int, default=None,
                    help="with --data: evaluations per tuned parameter, run on to convergence (default 100: a "
                         "longer search fits the criterion's noise, docs/tuning.md)")
    tu.add_argument("--pieces", type=int, default=4,
                    help="with --data: the recording is cut into this many runs (default 4; >= 1)")
    tu.add_argument("--max-samples", type=int, default=None,
                    help="with --data: tune on at most this many samples (default 20000): a longer recording is "
                         "tuned on --pieces pieces of max-samples/pieces samples, one from the middle of each of "
                         "as many equal parts of it (docs/tuning.md)")
    tu.add_argument("--max-seconds", type=float, default=None,
                    help="with --data: CPU seconds the planned search may take (default 30; the run to "
                         "convergence may take 6 times that in all); a tuning that would take longer stops with "
                         "status 2, not with an untuned result; inf: no limit")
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

    from .lab import cli as lab_cli  # the comparison lab registers `compare`
    lab_cli.add_parser(sub)

    rb = sub.add_parser("robust-tune", help="tune the robust preset's table (docs/tuning.md; needs a lab run)")
    rb.add_argument("--oracle", default="results/compare/results.csv",
                    help="results.csv of a make compare run (the best J per scenario), default "
                         "results/compare/results.csv")
    rb.add_argument("--out", default="results/robust/table.json", help="output, default results/robust/table.json")
    rb.add_argument("--h", default="0.002,0.02,0.2", help="the rows' sampling periods, comma-separated")
    rb.set_defaults(func=_cmd_robust_tune)

    ge = sub.add_parser("generalise", help="the robust preset on signals and h it was not tuned on, against "
                                           "oracle-tuned references")
    ge.add_argument("--out", default="results/generalise", help="output folder, default results/generalise")
    ge.add_argument("--per-dim", type=int, default=None,
                    help="evaluations per tuned parameter of the references (default: the lab's, 250)")
    ge.add_argument("--jobs", type=int, default=2, help="worker processes, default 2")
    ge.add_argument("--quick", action="store_true", help="one scenario (a smoke run)")
    ge.set_defaults(func=_cmd_generalise)

    tf = sub.add_parser("truth-free", help="the lab's check of tune --data: truth-free against truth-tuned J")
    tf.add_argument("--out", default="results/truth_free", help="output folder, default results/truth_free")
    tf.add_argument("--methods", default="sidiff-scaled,baseline-kalman", help="lab methods, comma-separated")
    tf.add_argument("--per-dim", type=int, default=None,
                    help="evaluations per tuned parameter of the truth-free tuning (default: tune --data's, 100)")
    tf.add_argument("--truth-per-dim", type=int, default=None,
                    help="evaluations per tuned parameter of the truth-tuned reference (default: the lab's, 250)")
    tf.add_argument("--jobs", type=int, default=2, help="worker processes, default 2")
    tf.add_argument("--quick", action="store_true", help="only the white-noise scenarios at h = 0.02 s")
    tf.set_defaults(func=_cmd_truth_free)

    m = sub.add_parser("demo", help="both presets on a generated noisy paper signal")
    m.add_argument("--duration", type=float, default=200.0, help="seconds of signal (default 200)")
    m.add_argument("--seed", type=int, default=0, help="noise seed")
    m.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 on success, 1 when ``reproduce`` wrote no
        summary, 2 on an error (one line on stderr), 130 on Ctrl-C and 143
        on SIGTERM (one line on stderr, no partial output file).
    """
    parser = build_parser()
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if main_thread else None
    try:
        args = parser.parse_args(argv)
        args.argv = list(sys.argv[1:] if argv is None else argv)
        return int(args.func(args))
    except (UsageError, ConfigError, InputError, ValueError) as exc:
        msg = " ".join(str(exc).split())  # one line
        print(f"sidiff: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("sidiff: interrupted (SIGINT); an output file not yet complete was not written", file=sys.stderr)
        return 130
    except Terminated:
        print("sidiff: terminated (SIGTERM); an output file not yet complete was not written", file=sys.stderr)
        return 143
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
