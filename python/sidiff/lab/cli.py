"""``python3 -m sidiff compare``: registered by sidiff.cli through add_parser()."""

from __future__ import annotations

import argparse


def add_parser(sub) -> None:
    p = sub.add_parser("compare", help="compare differentiators on the same data (report in --out)")
    p.add_argument("--out", default="results/compare")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    raise ValueError("compare: not available yet")
