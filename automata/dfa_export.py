"""A DFA written out: as a Spot automaton, HOA text, GraphViz and JSON.

The :class:`~automata.dfa.DFA` methods ``to_twa``, ``to_hoa``, ``to_dot`` and ``to_dict``
are these functions.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import spot
from spot import buddy

from automata.syntax import to_text

#: The exporters read a :class:`~automata.dfa.DFA`'s attributes only (this module imports no DFA).
DFA = Any

__all__ = ["to_dict", "to_dot", "to_hoa", "to_twa"]


def _edges(dfa: DFA) -> list[tuple[int, int, list[int]]]:
    edges = []
    for q in range(dfa.num_states):
        row = dfa.delta[q]
        for dst in dict.fromkeys(row.tolist()):
            edges.append((q, int(dst), np.flatnonzero(row == dst).tolist()))
    return edges


def to_twa(dfa: DFA) -> spot.twa_graph:
    """The DFA as a Spot automaton (state-based acceptance marks the final states).

    >>> from automata import compile_dfa
    >>> to_twa(compile_dfa("F a")).num_states()
    2
    """
    aut = spot.make_twa_graph(spot.make_bdd_dict())
    variables = [aut.register_ap(p) for p in dfa.propositions]
    aut.set_buchi()
    aut.prop_state_acc(True)
    aut.new_states(dfa.num_states)
    aut.set_init_state(dfa.initial)
    minterms = []
    for index in range(dfa.num_letters):
        cube = buddy.bddtrue
        for bit, var in enumerate(variables):
            cube = cube & (buddy.bdd_ithvar(var) if index >> bit & 1 else buddy.bdd_nithvar(var))
        minterms.append(cube)
    for q, dst, columns in _edges(dfa):
        cond = buddy.bddfalse
        for column in columns:
            cond = cond | minterms[column]
        aut.new_edge(q, dst, cond, spot.mark_t([0]) if dfa.accepting[q] else spot.mark_t([]))
    return aut


def to_hoa(dfa: DFA) -> str:
    """HOA text of the DFA, labelled as an automaton over finite words, ending in a newline.

    HOA v1 describes acceptance of infinite words only, so the text says in its
    ``name`` and in a comment that this is a DFA over finite words: a finite trace is
    accepted iff its run ends in a state marked ``{0}``. The ``Acceptance: 1 Inf(0)``
    line is only the carrier of that mark (there is no ``acc-name: Buchi``), and Spot
    reads the text back (``spot.automaton``).

    >>> from automata import compile_dfa
    >>> lines = to_hoa(compile_dfa("F a")).splitlines()
    >>> lines[1], lines[2]
    ('name: "DFA over finite words: F a"', 'States: 2')
    >>> any("Buchi" in line for line in lines), compile_dfa("F a").to_hoa().endswith("\\n")
    (False, True)
    """
    text = to_twa(dfa).to_str("hoa")
    name = to_text(dfa.formula).replace("\\", "\\\\").replace('"', '\\"')
    out = []
    for line in text.splitlines():
        if line.startswith("acc-name:") or line.startswith("name:"):
            continue
        if line == "--BODY--":
            out.append("/* finite-word DFA: a finite trace is accepted iff its run ends in a state marked {0}; "
                       "the Acceptance line only carries that mark */")
        out.append(line)
        if line.startswith("HOA:"):
            out.append(f'name: "DFA over finite words: {name}"')
    return "\n".join(out) + "\n"


def to_dot(dfa: DFA) -> str:
    """GraphViz text of the DFA over finite words (accepting states drawn as double circles).

    >>> from automata import compile_dfa
    >>> text = to_dot(compile_dfa("F a"))
    >>> text.startswith("digraph"), "DFA over finite words: F a" in text, "doublecircle" in text
    (True, True, True)
    """
    def quote(x: str) -> str:
        return '"' + x.replace("\\", "\\\\").replace('"', '\\"') + '"'

    aut = to_twa(dfa)
    bdict = aut.get_dict()
    title = quote(f"DFA over finite words: {to_text(dfa.formula)}")[:-1] + (
        '\\na finite trace is accepted iff it ends in a double-circled state"')
    lines = [
        "digraph DFA {",
        "  rankdir=LR;",
        f"  label={title};",
        '  labelloc="t";',
        "  node [shape=circle];",
        '  start [label="", shape=none, width=0];',
        f"  start -> {dfa.initial};",
    ]
    for q in range(dfa.num_states):
        shape = ', shape=doublecircle' if dfa.accepting[q] else ""
        style = ', style=dashed' if dfa.dead[q] else ""
        lines.append(f'  {q} [label="{q}"{shape}{style}];')
    for e in aut.edges():
        lines.append(f"  {int(e.src)} -> {int(e.dst)} [label={quote(spot.bdd_format_formula(bdict, e.cond))}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_dict(dfa: DFA, residuals: bool = True) -> dict:
    """A JSON-ready description of the DFA.

    >>> from automata import compile_dfa
    >>> to_dict(compile_dfa("F a"))["num_states"]
    2
    """
    aut = to_twa(dfa)
    bdict = aut.get_dict()
    transitions = [
        {"from": int(e.src), "to": int(e.dst), "label": spot.bdd_format_formula(bdict, e.cond)}
        for e in aut.edges()
    ]
    out = {
        "formula": to_text(dfa.formula),
        "propositions": list(dfa.propositions),
        "initial": dfa.initial,
        "num_states": dfa.num_states,
        "accepting": [int(q) for q in np.flatnonzero(dfa.accepting)],
        "dead": [int(q) for q in np.flatnonzero(dfa.dead)],
        "transitions": transitions,
    }
    if residuals:
        out["residuals"] = [to_text(dfa.residual(q)) for q in range(dfa.num_states)]
    return out
