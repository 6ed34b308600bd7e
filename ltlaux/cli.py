"""The ``ltlaux`` command line.

Sub-commands live one per module in :mod:`ltlaux.commands` and are discovered at
start-up. On the command line every user error (bad formulas, maps, configurations,
option values, output paths, file-system errors) ends in one line on stderr,
``ltlaux COMMAND: error: ...``, and exit code 2; never a traceback. Warnings are one
line too (``ltlaux COMMAND: warning: ...``, no source lines). ``check`` exits 1 when the
trace does not satisfy the task. Ctrl-C exits 130 (``train --checkpoint`` saves first).

A closed pipe (``ltlaux compile F --json | head -3``) ends the command quietly with exit
code 141, what the shell reports for coreutils and git killed by ``SIGPIPE``
(128 + 13): no traceback, no message, and nothing more is written.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import warnings
from collections.abc import Sequence
from typing import Any

import ltlaux.commands
from ltlaux.errors import USER_ERRORS

#: Exit code of a command whose standard output was closed early (128 + SIGPIPE).
EXIT_BROKEN_PIPE = 141


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``ltlaux train: error: ... (see ltlaux train --help)``."""

    def error(self, message: str) -> Any:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every discovered sub-command.

    >>> p = build_parser()
    >>> p.prog
    'ltlaux'
    """
    parser = _Parser(
        prog="ltlaux",
        description="Learn a temporally extended task and its generated auxiliary tasks from automata.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(ltlaux.commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"ltlaux.commands.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    return parser


def _innermost(parser: argparse.ArgumentParser, args: argparse.Namespace) -> argparse.ArgumentParser:
    """The (sub-)sub-command parser that ``args`` was parsed by."""
    while True:
        action = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
        chosen = getattr(args, action.dest, None) if action is not None else None
        if action is None or chosen not in action.choices:
            return parser
        parser = action.choices[chosen]


def _one_line(text: object) -> str:
    """The first line of a message, whitespace collapsed (Spot's excerpts are dropped)."""
    lines = [line for line in str(text).split("\n") if line.strip()]
    return " ".join(lines[0].split()) if lines else ""


def _silence_stdout() -> None:
    """Point the stdout file descriptor at /dev/null, so the exit-time flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):   # a captured stdout (tests) has no descriptor
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the process exit code.

    >>> main(["check", "F a", "--trace", "a", "--bogus"])
    2
    """
    name = "ltlaux"
    try:
        parser = build_parser()
        try:
            args, extras = parser.parse_known_args(argv)
            if extras:                           # reported by the sub-command that was given them
                _innermost(parser, args).error(f"unrecognized arguments: {' '.join(extras)}")
        except SystemExit as exc:               # --help, --version, argparse errors (printed already)
            sys.stdout.flush()
            return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
        if getattr(args, "func", None) is None:
            parser.print_help()
            return 2
        name = f"ltlaux {args.command}"
        with warnings.catch_warnings():
            warnings.showwarning = _warning_printer(name)
            try:
                code = int(args.func(args) or 0)
                sys.stdout.flush()
                return code
            except USER_ERRORS as exc:
                print(f"{name}: error: {_one_line(exc) or type(exc).__name__}", file=sys.stderr)
                return 2
            except BrokenPipeError:
                raise
            except OSError as exc:               # a file the user named cannot be read or written
                where = f" at {exc.filename}" if exc.filename else ""
                print(f"{name}: error: expected the file operation to succeed, got {type(exc).__name__}: "
                      f"{exc.strerror or _one_line(exc)}{where}", file=sys.stderr)
                return 2
            except KeyboardInterrupt:
                print(f"{name}: interrupted", file=sys.stderr)
                return 130
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE


def _warning_printer(name: str) -> Any:
    shown: set[str] = set()       # one line per distinct warning (the same one per seed says nothing new)

    def show(message: Any, category: Any, filename: str, lineno: int, file: Any = None, line: Any = None) -> None:
        text = f"{name}: warning: {' '.join(str(message).split())}"
        if text in shown:
            return
        shown.add(text)
        try:
            print(text, file=sys.stderr)
        except (OSError, ValueError):
            pass
    return show


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
