"""``ltlaux demo``: the main job on the built-in house, reduced to run in about a minute."""

from __future__ import annotations

import argparse
from typing import Any

from ltlaux.commands.experiment import add_paper_arguments, run_and_report

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    args.fast = True
    return run_and_report(args)


def register(subparsers: Any) -> None:
    """Add ``demo`` to the command line: ``experiment paper --fast`` writing to ``out/demo``.

    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> p.parse_args(["demo"]).out
    'out/demo'
    """
    parser = subparsers.add_parser(
        "demo", help="a reduced paper experiment on the built-in house (all conditions, fewer seeds and steps)"
    )
    add_paper_arguments(parser, out_default="out/demo", fast=False)
    parser.set_defaults(func=_run)
