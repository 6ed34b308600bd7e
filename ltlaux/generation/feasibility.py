"""Which generated tasks an environment can satisfy, and where its episode-ending objects may go.

A swap can make a task the environment cannot satisfy: in FrozenLake the holes and the
goal end the episode, so ``F(hole & F mid)`` is impossible, and ``!hole U goal`` with its
avoided hole swapped for ``mid`` asks for something else altogether. Generation on an env
therefore checks every candidate (:func:`generate_auxiliary_tasks`, ``env=`` or ``graph=``):

- **satisfiable**: some path of the env's transition graph, from a start, satisfies the
  task (:func:`satisfiable`, breadth-first search over graph x DFA; a transition that
  ends the episode ends the path). The graph is exact where the env exposes its dynamics
  (:func:`ltlaux.envs.graphs.exact_graph`) and otherwise what an exploration saw
  (:func:`explored_graph`): a task no explored path satisfies is dropped;
- **roles** (:func:`slot_roles`): an object that only occurs where episodes end
  (:attr:`~ltlaux.envs.graphs.TransitionGraph.terminal_propositions`) may fill only a
  slot the task can end on (a *final* slot) or an *avoided* one; an avoided slot (the
  ``hole`` of ``!hole U goal``) is filled only by an object of the same kind (ending or
  not), and keeps its own object when there is none.

>>> from ltlaux.envs.graphs import exact_graph
>>> from ltlaux.envs.labelling import frozen_lake_labeller
>>> from ltlaux.envs.loading import make_env
>>> lake = exact_graph(make_env("FrozenLake-v1"), frozen_lake_labeller)
>>> satisfiable("F goal", lake), satisfiable("F(hole & F goal)", lake), satisfiable("!hole U goal", lake)
(True, False, True)
>>> slot_roles("!hole U (corner & F goal)")
{'corner': 'middle', 'goal': 'final', 'hole': 'avoid'}
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np
import spot

import automata
from ltlaux.envs.graphs import TransitionGraph

__all__ = ["ROLES", "allowed", "explored_graph", "graph_of", "satisfiable", "slot_roles"]

#: The role of a proposition in a task: avoided (occurs only negated), final (the task can
#: end on it alone) or middle (something must follow it).
ROLES = ("avoid", "final", "middle")


def explored_graph(experience: Any) -> TransitionGraph:
    """The transition graph an exploration (:func:`ltlaux.generation.experience.explore`) saw.

    >>> from ltlaux.generation.experience import explore
    >>> from ltlaux.envs.labelling import frozen_lake_labeller
    >>> from ltlaux.envs.loading import make_env
    >>> g = explored_graph(explore(make_env("FrozenLake-v1"), 2_000, labeller=frozen_lake_labeller))
    >>> g.source, g.exact, g.starts, sorted(g.terminal_propositions)
    ('exploration', False, (0,), ['goal', 'hole'])
    """
    edges = [(s, s2, (s, a, s2) in experience.ends) for (s, a), succ in experience.counts.items() for s2 in succ]
    return TransitionGraph.from_edges(experience.labels, edges, experience.starts or (0,), exact=False,
                                      source="exploration", states=experience.observations)


def graph_of(env: Any, labeller: Any = None, experience: Any = None) -> TransitionGraph | None:
    """The graph generation checks tasks against: the env's exact one where it exposes its
    dynamics (:func:`ltlaux.envs.graphs.exact_graph`), else what ``experience`` (an
    exploration of it) saw, else ``None`` (no check).

    >>> from ltlaux.envs.examples import line_world
    >>> graph_of(line_world(3)).source, graph_of(object()) is None
    ('arrays', True)
    """
    from ltlaux.envs.graphs import exact_graph

    graph = exact_graph(env, labeller)
    if graph is None and experience is not None:
        graph = explored_graph(experience)
    return graph


def _dfa(task: Any) -> Any:
    if hasattr(task, "table") and hasattr(task, "accepting"):
        return task
    formula = getattr(task, "formula", task)
    return automata.compile_dfa(automata.parse(formula) if isinstance(formula, str) else formula)


def satisfiable(task: Any, graph: TransitionGraph) -> bool:
    """Whether some path of ``graph`` from a start satisfies ``task`` (a formula, an
    ``AuxTask`` or a DFA): the trace starts with the start state's letter, and a
    transition that ends the episode ends the path (``docs/semantics.md``).

    >>> g = TransitionGraph.from_edges([frozenset(), frozenset({"a"}), frozenset({"b"})],
    ...                                [(0, 1, False), (1, 2, True), (2, 0, False)], [0])
    >>> satisfiable("F(a & F b)", g), satisfiable("F(b & F a)", g)    # b ends the episode
    (True, False)
    """
    dfa = _dfa(task)
    letters = sorted(set(graph.letters), key=lambda l: sorted(l))
    column = {l: i for i, l in enumerate(letters)}
    table = np.asarray(dfa.table(letters))
    accepting = np.asarray(dfa.accepting, dtype=bool)
    dead = np.asarray(dfa.dead, dtype=bool)
    col = np.array([column[l] for l in graph.letters], dtype=np.int64)
    num_q = table.shape[0]
    ptr, succ, ends = np.asarray(graph.ptr), np.asarray(graph.succ), np.asarray(graph.ends, dtype=bool)
    seen = np.zeros((graph.num_states, num_q), dtype=bool)
    fs = np.array(graph.starts, dtype=np.int64)
    fq = table[int(dfa.initial), col[fs]].astype(np.int64)
    if accepting[fq].any():
        return True
    keep = ~dead[fq]
    fs, fq = fs[keep], fq[keep]
    seen[fs, fq] = True
    while fs.size:                      # breadth-first over (state, automaton state), a frontier at a time
        first, counts = ptr[fs], ptr[fs + 1] - ptr[fs]
        total = int(counts.sum())
        if total == 0:
            break
        edge = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts) + np.repeat(first, counts)
        t = succ[edge]
        q2 = table[np.repeat(fq, counts), col[t]]
        if accepting[q2].any():
            return True
        keep = ~ends[edge] & ~dead[q2] & ~seen[t, q2]
        pairs = np.unique(t[keep] * num_q + q2[keep])
        fs, fq = pairs // num_q, pairs % num_q
        seen[fs, fq] = True
    return False


def _negative_only(formula: spot.formula) -> set[str]:
    """The propositions that occur only negated in the negation normal form of ``formula``."""
    pos: set[str] = set()
    neg: set[str] = set()

    def walk(f: spot.formula) -> None:
        if f.kind() == spot.op_ap:
            pos.add(f.ap_name())
        elif f.kind() == spot.op_Not and f[0].kind() == spot.op_ap:
            neg.add(f[0].ap_name())
        else:
            for child in f:
                walk(child)

    walk(spot.negative_normal_form(formula))
    return neg - pos


def slot_roles(task: Any) -> dict[str, str]:
    """The role (:data:`ROLES`) of each proposition of ``task``, sorted by name.

    *final*: some finite trace satisfies the task whose last letter is that proposition
    alone and which has it nowhere before (the task can end on it: an object that ends
    episodes can go there); *avoid*: it occurs only negated; *middle*: otherwise.

    >>> slot_roles("F(a & F(b & F c))"), slot_roles("F(door & F(goal & F key))")["goal"]
    ({'a': 'middle', 'b': 'middle', 'c': 'final'}, 'middle')
    """
    formula = getattr(task, "formula", task)
    formula = automata.parse(formula) if isinstance(formula, str) else formula
    props = sorted(automata.propositions(formula))
    avoid = _negative_only(formula)
    dfa = automata.compile_dfa(formula)
    table_cache: dict[str, Any] = {}
    roles = {}
    for p in props:
        if p in avoid:
            roles[p] = "avoid"
            continue
        others = [x for x in props if x != p]
        before = [frozenset(c) for r in range(len(others) + 1) for c in combinations(others, r)]
        key = p
        table_cache[key] = np.asarray(dfa.table(before + [frozenset({p})]))
        table = table_cache[key]
        last = len(before)
        accepting = np.asarray(dfa.accepting, dtype=bool)
        reach, frontier = {int(dfa.initial)}, [int(dfa.initial)]
        final = False
        while frontier and not final:
            q = frontier.pop()
            if accepting[int(table[q, last])]:
                final = True
                break
            for l in range(last):
                q2 = int(table[q, l])
                if q2 not in reach:
                    reach.add(q2)
                    frontier.append(q2)
        roles[p] = "final" if final else "middle"
    return roles


def allowed(role: str, own_ends: bool, candidate_ends: bool) -> bool:
    """Whether an object may fill a slot of ``role`` whose own object does (``own_ends``) or
    does not end episodes, given whether the candidate does (``candidate_ends``).

    >>> allowed("middle", False, True), allowed("final", False, True), allowed("avoid", True, False)
    (False, True, False)
    """
    if role == "avoid":
        return own_ends == candidate_ends
    if role == "middle":
        return not candidate_ends
    return True
