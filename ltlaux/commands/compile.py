"""``ltlaux compile FORMULA``: the complete minimal DFA of an LTLf task.

Prints a summary table by default, or ``--json`` / ``--hoa`` / ``--dot``. Residuals may
contain progression's end-of-trace markers ``!FX(0)`` ("the trace ends here") and
``FX(0)`` ("another letter follows"); the table then adds a legend line for each, and a
note on accepting states that can be left (see ``DFA.nonsink_accepting``).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import automata
from ltlaux.commands._io import print_json, progress_enabled, working

__all__ = ["register"]

_MARKER_MEANINGS = (
    ("!FX(0)", '"the trace ends here": true only if no further letter comes'),
    ("FX(0)", '"another letter follows": false if the trace ends here'),
)


def _legend(texts: list[str]) -> list[str]:
    """Legend lines for the end-of-trace markers that occur in ``texts`` (residual strings)."""
    joined = "\n".join(texts)
    found = {"!FX(0)": "!FX(0)" in joined, "FX(0)": "FX(0)" in joined.replace("!FX(0)", "")}
    return [f"{marker:<6} in a residual means {meaning}" for marker, meaning in _MARKER_MEANINGS if found[marker]]


def _leavable_note(states: tuple[int, ...]) -> list[str]:
    """The warning for accepting states that can be left (empty when there are none)."""
    if not states:
        return []
    listed = ", ".join(map(str, states))
    return [
        f"note: accepting state{'s' if len(states) > 1 else ''} {listed} can be left: the trace so far satisfies "
        "the task, a longer one may not, and a learner stops at the first acceptance (typical causes: a weak X, "
        "which holds at the last letter - write X[!] to require a next one - or a G obligation)"
    ]


def _summary(dfa: automata.DFA) -> str:
    lines = [
        f"formula       {automata.to_text(dfa.formula)}",
        f"propositions  {', '.join(dfa.propositions) or '(none)'}",
        f"states        {dfa.num_states} (initial {dfa.initial}; the rejecting sink, if any, is counted)",
        "",
        f"{'state':>5}  {'accepting':<9}  {'dead':<4}  residual",
    ]
    residuals = [automata.to_text(dfa.residual(q)) for q in range(dfa.num_states)]
    for q in range(dfa.num_states):
        lines.append(
            f"{q:>5}  {'yes' if dfa.is_accepting(q) else 'no':<9}  {'yes' if dfa.is_dead(q) else 'no':<4}  "
            f"{residuals[q]}"
        )
    extra = _legend(residuals) + _leavable_note(dfa.nonsink_accepting())
    return "\n".join(lines + ([""] + extra if extra else []))


def _residuals(dfa: automata.DFA, start: float, timeout: float, status: Any) -> None:
    """Compute (and cache) every state's residual within what is left of ``--timeout``."""
    for q in range(dfa.num_states):
        status.text = f"residual {q + 1}/{dfa.num_states}"
        if time.perf_counter() - start > timeout:
            raise automata.AutomatonLimitError(
                f"expected compile to finish within --timeout {timeout:g} s, got {time.perf_counter() - start:.3g} s "
                f"at the residual of state {q} of {dfa.num_states}"
            )
        dfa.residual(q)


def _run(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    formula = automata.parse(args.formula, strict=True)
    with working("ltlaux compile", progress_enabled(args)) as status:
        status.text = "translating"
        dfa = automata.compile_dfa(formula, max_states=args.max_states, timeout=args.timeout)
        if args.format in ("json", "table"):
            _residuals(dfa, start, args.timeout, status)
    if args.format == "json":
        data = dfa.to_dict()
        data["nonsink_accepting"] = list(dfa.nonsink_accepting())
        print_json(data, indent=2)
    elif args.format == "hoa":
        print(dfa.to_hoa(), end="")
    elif args.format == "dot":
        print(dfa.to_dot(), end="")
    else:
        print(_summary(dfa))
    return 0


def register(subparsers: Any) -> None:
    """Add the ``compile`` sub-command.

    >>> from ltlaux.cli import main
    >>> main(["compile", "F(a & F b)"])
    formula       F(a & F b)
    propositions  a, b
    states        3 (initial 0; the rejecting sink, if any, is counted)
    <BLANKLINE>
    state  accepting  dead  residual
        0  no         no    F(a & F b)
        1  no         no    F b
        2  yes        no    1
    0
    >>> main(["compile", "X a"])
    formula       X a
    propositions  a
    states        4 (initial 0; the rejecting sink, if any, is counted)
    <BLANKLINE>
    state  accepting  dead  residual
        0  yes        no    X a
        1  yes        no    a | !FX(0)
        2  no         yes   0
        3  yes        no    1
    <BLANKLINE>
    !FX(0) in a residual means "the trace ends here": true only if no further letter comes
    note: accepting state 1 can be left: the trace so far satisfies the task, a longer one may not, and a learner stops at the first acceptance (typical causes: a weak X, which holds at the last letter - write X[!] to require a next one - or a G obligation)
    0
    """
    parser = subparsers.add_parser("compile", help="compile an LTLf formula to its minimal DFA")
    parser.add_argument("formula", help='LTLf formula in Spot syntax, e.g. "F(kitchen_cabinet & F fridge)"')
    fmt = parser.add_mutually_exclusive_group()
    fmt.add_argument("--json", dest="format", action="store_const", const="json", help="print JSON")
    fmt.add_argument("--hoa", dest="format", action="store_const", const="hoa", help="print HOA")
    fmt.add_argument("--dot", dest="format", action="store_const", const="dot", help="print GraphViz dot")
    parser.add_argument("--max-states", type=int, default=automata.compiler.DEFAULT_MAX_STATES,
                        help="the largest DFA you accept, in states (the rejecting sink counted; default "
                             "%(default)s); intermediate automata may have up to max(N, %(default)s)")
    parser.add_argument("--timeout", type=float, default=automata.compiler.DEFAULT_TIMEOUT,
                        help="time limit of the whole command in seconds, residuals included (default %(default)s)")
    parser.add_argument("--no-progress", action="store_true", help="no status line on stderr for a long compile")
    parser.set_defaults(func=_run, format="table")
