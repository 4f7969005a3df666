# SPDX-License-Identifier: MIT
"""Command line: ``python3 -m sidiff differentiate|tune --data|demo`` (spec §9).

The comparison lab's commands (compare, truth-free, generalise, robust-tune,
reproduce, the bench's tune) are in the sidiff-lab package:
``python3 -m sidiff_lab <command>``; asked here, they are refused in one line
that says so.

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
from typing import TYPE_CHECKING, Callable, List, NoReturn, Optional, Sequence, TextIO, Union

import numpy as np

from .config import SCALED_H_RANGE, Config, ConfigError, PRESETS, preset
from . import csvio
from .csvio import InputError, atomic_output, iter_samples, read_samples
from .trace import COLUMNS, preset_columns, write_rows

if TYPE_CHECKING:
    from .baselines import BaselineConfig

__all__ = ["LAB_COMMANDS", "Parser", "Terminated", "UsageError", "build_parser", "main", "run_cli"]

#: The commands of the comparison lab, the sidiff-lab package (``python3 -m sidiff_lab <command>``); ``tune``
#: without ``--data`` (the bench's tuning) is one of its commands too.
LAB_COMMANDS = ("compare", "truth-free", "generalise", "robust-tune", "reproduce")


class UsageError(Exception):
    """Bad command-line arguments (exit status 2, one line on stderr)."""


class Terminated(BaseException):
    """SIGTERM, raised where the command is so that its files are cleaned up (exit status 143)."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise Terminated()


class Parser(argparse.ArgumentParser):
    """argparse that reports errors as one line (no usage block): it raises :class:`UsageError`.

    Parameters
    ----------
    prog, usage, description, epilog, parents, formatter_class, prefix_chars : object
        As for ``argparse.ArgumentParser``.
    fromfile_prefix_chars, argument_default, conflict_handler, add_help, allow_abbrev, exit_on_error : object
        As for ``argparse.ArgumentParser``.
    """

    def error(self, message: str) -> NoReturn:
        """Raise :class:`UsageError` with argparse's message, instead of printing the usage and exiting.

        Parameters
        ----------
        message : str
            What argparse found wrong.

        Returns
        -------
        NoReturn
            It always raises.
        """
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
    elif args.preset in ("scaled", "robust") and args.h is None:
        raise UsageError(f"argument --h: required with --preset {args.preset} (it is made for the sampling period)")
    else:
        source = preset(args.preset, h=args.h)
    csvio.check_files({"": args.input}, {"--output": args.output})
    diff = make(source, backend=args.backend)
    progress = _Progress(sys.stderr) if sys.stderr.isatty() else None
    # Block by block (csvio.BLOCK samples): memory stays bounded for any input, and the object carries
    # its state from one block to the next, so the file is the same, byte for byte, as one whole run.
    # A preset's run is written in spec §9's columns whatever method runs it (--preset robust: kalman_bank,
    # its one velocity in both velocity columns, as sidiff_stream --preset robust writes it).
    as_preset = args.preset is not None
    try:
        with atomic_output(args.output) as fh:
            fh.write(",".join(COLUMNS if as_preset else diff.COLUMNS) + "\n")
            for y in iter_samples(args.input, block=csvio.BLOCK, progress=None if progress is None else progress.update):
                trace = diff.process(y)
                write_rows(fh, preset_columns(trace) if as_preset else trace)
    except OSError as exc:
        raise InputError(f"cannot write output {args.output}: {exc.strerror}") from None
    finally:
        if progress is not None:
            progress.close()
    return 0


class _Progress:
    """A one-line progress report on a terminal, at most twice a second and only once a run has taken a
    second (short runs print nothing): the share of the input read (``update``), or the evaluations of a
    tuning done of planned, the best criterion so far and the time left (``tuning``)."""

    def __init__(self, stream: TextIO, command: str = "differentiate",
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.stream, self.command, self.clock = stream, command, clock
        self.start = clock()
        self.last = 0.0
        self.shown = False

    def _due(self) -> bool:
        now = self.clock()
        if now - self.start < 1.0 or now - self.last < 0.5:
            return False
        self.last = now
        self.shown = True
        return True

    def update(self, done: int, size: int) -> None:
        if not self._due():
            return
        share = 100.0 * done / size if size else 100.0
        self.stream.write(f"\r{self.command}: {done / 2**20:.1f} of {size / 2**20:.1f} MiB read ({share:.0f} %)")
        self.stream.flush()

    def tuning(self, done: int, planned: int, best: float) -> None:
        if not self._due() or done <= 0:
            return
        left = (self.clock() - self.start) / done * max(planned - done, 0)
        self.stream.write(f"\r{self.command}: {done} of {planned} evaluations, best J {best:.4g}, "
                          f"about {left:.0f} s left   ")
        self.stream.flush()

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo
    print(run_demo(duration_s=args.duration, seed=args.seed))
    return 0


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
    """The methods ``tune --data`` offers (:data:`sidiff.tuning.spaces.TUNE_DATA_METHODS`)."""
    from .tuning.spaces import TUNE_DATA_METHODS
    return list(TUNE_DATA_METHODS)


def _cmd_tune_data(args: argparse.Namespace) -> int:
    """``tune --data``: tune a method from a recording alone (sidiff.tuning.recording)."""
    import math
    from dataclasses import replace
    from .emit import emit
    from .tuning.recording import MAX_SAMPLES, MIN_SAMPLES, PER_DIM, RecordingError
    from .tuning.data import tune_data
    from .tuning.tuner import Budget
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
    h = args.h if args.h is not None else _h_from_t(args.data)
    lo_h, hi_h = SCALED_H_RANGE     # the scaled preset's: every method's defaults and the criterion are made for it
    if not lo_h <= h <= hi_h:
        raise ConfigError("h", f"out of range for tune --data, allowed [{lo_h:g}, {hi_h:g}] (seconds), got {h!r}")
    y = read_samples(args.data)
    progress = _Progress(sys.stderr, "tune") if sys.stderr.isatty() else None
    try:
        found = tune_data(y, h, args.method, budget, pieces=args.pieces, max_samples=max_samples,
                          progress=None if progress is None else progress.tuning)
    except RecordingError as exc:
        raise InputError(f"{args.data}: {exc}") from None
    finally:
        if progress is not None:
            progress.close()
    rec, r = found.recording, found.recording.result
    report = dict(found.report(), command="python3 -m sidiff " + " ".join(args.argv))
    csvio.write_atomic(out, found.text, "--out")
    if code is not None:
        assert isinstance(found.config, Config)
        csvio.write_atomic(code, emit(found.config, args.emit), "the code file (--emit)")
    csvio.write_atomic(report_path, csvio.json_text(report), "the report")
    spread = rec.piece_samples * rec.cut < y.shape[0]
    m = rec.model
    print(f"{args.method} tuned from {args.data}: {y.shape[0]} samples at h = {h:g} s, {rec.pieces} pieces of "
          f"{rec.piece_samples} samples" + (f", one from the middle of each of {rec.cut} equal parts (--max-samples "
                                            f"{max_samples})" if spread else "")
          + (f", {rec.cut - rec.pieces} left out (no targets)" if rec.cut > rec.pieces else ""))
    print(f"  model: order {m.order} Kalman model fitted by its innovation likelihood, noise {m.noise_std:.3g}, "
          f"innovations {m.innovation_std:.3g}, largest autocorrelation {m.whiteness.max_autocorrelation:.3f} "
          f"over {m.whiteness.lags} lags")
    print(f"  truth-free J: tuned {r.score_train:.4g}, defaults {rec.score_default:.4g}")
    print(f"  best J after 25/50/100 % of {r.evaluations} evaluations: {r.j25:.4g} / {r.j50:.4g} / {r.j100:.4g} "
          f"({'converged' if r.converged else 'NOT converged'}; {r.cpu_seconds:.1f} CPU s)")
    for note in r.notes:
        print(f"  note: {note}")
    for warning in found.warnings:
        print(f"  warning: {warning}")
    for key, value in sorted(r.params.items()):
        print(f"  {key} = {value:.6g}")
    print(f"configuration written to {out}" + ("" if code is None else f", code to {code}")
          + f", report to {report_path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python3 -m sidiff`` and its subcommands.

    Returns
    -------
    argparse.ArgumentParser
        Each subcommand sets ``func``, the function that runs it; errors
        raise :class:`UsageError` instead of exiting.
    """
    parser = Parser(prog="python3 -m sidiff",
                    description="θ-adaptive semi-implicit homogeneous differentiator (Michel et al.).",
                    epilog="The comparison lab's commands (" + ", ".join(LAB_COMMANDS) + ", the bench's tune) are "
                           "in the sidiff-lab package: python3 -m sidiff_lab <command>.")
    sub = parser.add_subparsers(dest="command", parser_class=Parser)
    sub.required = True

    from .baselines import METHODS as _BASELINES
    d = sub.add_parser("differentiate", help="run the cascade (or a baseline differentiator) over a CSV of samples")
    src = d.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", metavar="CFG.json",
                     help="configuration file (spec §9; a baseline's when it has a top-level \"method\")")
    src.add_argument("--preset", choices=sorted(PRESETS),
                     help="named preset: robust (kalman_bank, nothing to tune; needs --h), scaled (the scaled "
                          "law tuned once per h; needs --h), or the paper's, as printed (h 0.2 unless --h; "
                          "paper-adaptive has theta_max 1, which can stop a stage from correcting; for use, a "
                          "configuration with theta_max 0.9)")
    src.add_argument("--method", choices=_BASELINES,
                     help="a baseline differentiator with its default parameters (sidiff.baselines)")
    d.add_argument("--h", type=float, default=None, metavar="H",
                   help="sampling period [s] of --method (default 0.2) or --preset (required by robust, scaled)")
    d.add_argument("--input", required=True, metavar="IN.csv", help="header 'y' or 't,y'")
    d.add_argument("--output", required=True, metavar="OUT.csv",
                   help="spec §9 columns; for a baseline t,y,position,velocity,acceleration,valid")
    d.add_argument("--backend", choices=("cpp", "reference"), default="cpp",
                   help="C++ core (default) or the NumPy reference")
    d.set_defaults(func=_cmd_differentiate)

    tu = sub.add_parser("tune", help="tune a method from a recording (--data); the bench's tuning is the "
                                     "sidiff-lab package's (python3 -m sidiff_lab tune)")
    tu.add_argument("--data", metavar="REC.csv", required=True,
                    help="tune from this recording of positions alone (header y or t,y), by the truth-free "
                         "criterion of sidiff.tuning.recording")
    tu.add_argument("--h", type=float, default=None, metavar="H",
                    help="with --data: sampling period [s] (default: (t_last - t_first)/(n - 1) from the t column, "
                         "refused when t is not evenly spaced within 10 %% or has a gap)")
    tu.add_argument("--method", default="sidiff-scaled", choices=_tune_data_methods(), metavar="METHOD",
                    help="with --data: the method to tune, one whose configuration differentiate --config runs: "
                         "sidiff-scaled (default: the scaled law from the scaled preset), sidiff-case1, "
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
    tu.set_defaults(func=_cmd_tune_data)

    m = sub.add_parser("demo", help="both presets on a generated noisy paper signal")
    m.add_argument("--duration", type=float, default=200.0, help="seconds of signal (default 200)")
    m.add_argument("--seed", type=int, default=0, help="noise seed")
    m.set_defaults(func=_cmd_demo)
    return parser


def _lab_command(argv: Sequence[str]) -> None:
    """Refuse, in one line saying where it is, a command of the sidiff-lab package (:data:`LAB_COMMANDS`)."""
    if not argv:
        return
    if argv[0] in LAB_COMMANDS:
        raise UsageError(f"{argv[0]} is a command of the comparison lab, the sidiff-lab package: "
                         f"python3 -m sidiff_lab {argv[0]} (PYTHONPATH=python:lab in the repository)")
    if argv[0] == "tune" and not any(a == "--data" or a.startswith("--data=") or a in ("-h", "--help")
                                     for a in argv[1:]):
        raise UsageError("tune without --data (the tuning on the simulated bench) is a command of the comparison "
                         "lab, the sidiff-lab package: python3 -m sidiff_lab tune (PYTHONPATH=python:lab in the "
                         "repository); python3 -m sidiff tune --data REC.csv tunes from a recording")


def run_cli(parser: argparse.ArgumentParser, argv: Optional[Sequence[str]] = None, prog: str = "sidiff",
            check: Optional[Callable[[Sequence[str]], None]] = None) -> int:
    """Parse ``argv`` and run the chosen subcommand's ``func``, with this command line's error handling.

    A :class:`UsageError`, ``ConfigError``, ``InputError`` or other ``ValueError`` is one line on
    stderr, ``<prog>: error: <message>``, and status 2; Ctrl-C is status 130 and SIGTERM (raised
    as :class:`Terminated` where the command is, so that its files are cleaned up) 143, each with one
    line. The sidiff-lab package's command line runs through it too.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (a :class:`Parser`); each subcommand sets ``func``, which gets the parsed
        arguments, with ``argv`` the arguments as given, and returns the status.
    argv : sequence of str, optional
        The arguments (default ``sys.argv[1:]``).
    prog : str, optional
        The name the messages begin with.
    check : callable, optional
        Called with the arguments before they are parsed; may raise :class:`UsageError`.

    Returns
    -------
    int
        The exit status.
    """
    args_given = list(sys.argv[1:] if argv is None else argv)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if main_thread else None
    try:
        if check is not None:
            check(args_given)
        args = parser.parse_args(args_given)
        args.argv = args_given
        return int(args.func(args))
    except (UsageError, ConfigError, InputError, ValueError) as exc:
        msg = " ".join(str(exc).split())  # one line
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted (SIGINT); an output file not yet complete was not written", file=sys.stderr)
        return 130
    except Terminated:
        print(f"{prog}: terminated (SIGTERM); an output file not yet complete was not written", file=sys.stderr)
        return 143
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 on success, 2 on an error (one line on stderr; also for a command of the
        sidiff-lab package, :data:`LAB_COMMANDS`, saying how to run it), 130 on Ctrl-C and 143 on
        SIGTERM (one line on stderr, no partial output file).
    """
    return run_cli(build_parser(), argv, check=_lab_command)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
