"""Command line: ``python3 -m sidiff differentiate|demo`` (spec §9).

Bad configuration, unreadable input or bad arguments: exit status 2 and a
single line on stderr, no traceback.
"""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional

import numpy as np

from .config import Config, ConfigError, PRESETS, preset
from .csvio import InputError, read_samples

__all__ = ["main"]


class UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as one line (no usage block)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


def _load_config(args: argparse.Namespace) -> Config:
    if args.config is not None:
        return Config.load(args.config)
    return preset(args.preset)


def _cmd_differentiate(args: argparse.Namespace) -> int:
    config = _load_config(args)
    y = read_samples(args.input)
    if args.backend == "reference":
        from .reference import ReferenceCascade
        cascade = ReferenceCascade(config)
    else:
        from .cascade import Cascade
        cascade = Cascade(config)
    trace = cascade.process(y)
    try:
        trace.to_csv(args.output)
    except OSError as exc:
        raise InputError(f"cannot write output {args.output}: {exc.strerror}") from None
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo
    print(run_demo(duration_s=args.duration, seed=args.seed))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python3 -m sidiff",
                     description="θ-adaptive semi-implicit homogeneous differentiator (Michel et al.).")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    sub.required = True

    d = sub.add_parser("differentiate", help="run the cascade over a CSV of samples")
    src = d.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", metavar="CFG.json", help="configuration file (spec §9)")
    src.add_argument("--preset", choices=sorted(PRESETS), help="named preset")
    d.add_argument("--input", required=True, metavar="IN.csv", help="header 'y' or 't,y'")
    d.add_argument("--output", required=True, metavar="OUT.csv", help="spec §9 columns")
    d.add_argument("--backend", choices=("cpp", "reference"), default="cpp",
                   help="C++ core (default) or the NumPy reference")
    d.set_defaults(func=_cmd_differentiate)

    m = sub.add_parser("demo", help="both presets on a generated noisy paper signal")
    m.add_argument("--duration", type=float, default=200.0, help="seconds of signal (default 200)")
    m.add_argument("--seed", type=int, default=0, help="noise seed")
    m.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return int(args.func(args))
    except (UsageError, ConfigError, InputError, ValueError) as exc:
        msg = " ".join(str(exc).split())  # one line
        print(f"sidiff: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
