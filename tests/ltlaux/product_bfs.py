"""A reference BFS over a world's cells x a reward machine's states, for the peers' worlds' tests.

Independent of the learner's compiled optima (``ltlaux.learning.optimum``): the tests
of ``ltlaux.envs.office_tasks`` and ``ltlaux.envs.craft_tasks`` compare the two.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np


def product_bfs(w: Any, rm: Any) -> int:
    """Fewest steps from the start to a rewarded transition, over cells x automaton states
    (the automaton reads the start cell's label first: the trace starts with it); -1 if none."""
    delta, reward, done = rm.tables(w.letters)
    label = np.asarray(w.label_id)
    q0 = int(delta[rm.initial, label[w.start]])
    assert not done[rm.initial, label[w.start]]
    seen = {(int(w.start), q0)}
    queue = deque([(int(w.start), q0, 0)])
    while queue:
        s, q, d = queue.popleft()
        for a in range(w.next_cell.shape[1]):
            t = int(w.next_cell[s, a])
            ell = int(label[t])
            if reward[q, ell] > 0:
                return d + 1
            if done[q, ell]:
                continue
            nxt = (t, int(delta[q, ell]))
            if nxt not in seen:
                seen.add(nxt)
                queue.append((*nxt, d + 1))
    return -1


def progression_reaches(starts: Any, successors: Any, formula: Any) -> bool:
    """Whether some path satisfies ``formula``, by LTLf progression instead of a DFA.

    ``starts``: ``(node, letter)`` pairs a reset can give; ``successors(node)``: ``(node',
    letter', ends)`` triples, ``ends`` when the transition ends the episode. A state of the
    search is ``(node, the formula progressed along the path so far)``; the path satisfies
    the formula when the progressed formula accepts the empty continuation. Independent of
    ``ltlaux.envs.graphs`` and ``ltlaux.generation.feasibility``: the tests compare the two.
    """
    import automata

    f0 = automata.parse(formula) if isinstance(formula, str) else formula
    seen: set = set()
    queue: deque = deque()
    for node, letter in starts:
        g = automata.progress(f0, letter)
        if automata.accepts_empty(g):
            return True
        if not g.is_ff() and (node, str(g)) not in seen:
            seen.add((node, str(g)))
            queue.append((node, g))
    while queue:
        node, g = queue.popleft()
        for nxt, letter, ends in successors(node):
            h = automata.progress(g, letter)
            if automata.accepts_empty(h):
                return True
            if ends or h.is_ff() or (nxt, str(h)) in seen:
                continue
            seen.add((nxt, str(h)))
            queue.append((nxt, h))
    return False


def toy_text_reaches(env: Any, labeller: Any, formula: Any) -> bool:
    """:func:`progression_reaches` over Gymnasium's toy-text table ``P`` and a labeller of
    ``(obs, info)`` or ``(obs, info, reward, terminated)``."""
    import inspect

    base = env.unwrapped
    four = len(inspect.signature(labeller).parameters) == 4

    def label(s: int, reward: float = 0.0, terminated: bool = False) -> frozenset:
        return frozenset(labeller(s, {}, reward, terminated) if four else labeller(s, {}))

    starts = [(int(s), label(int(s))) for s in np.flatnonzero(np.asarray(base.initial_state_distrib) > 0)]

    def successors(s: int) -> list:
        return [(int(t), label(int(t), float(r), bool(term)), bool(term))
                for outcomes in base.P[s].values() for p, t, r, term in outcomes if p > 0]

    return progression_reaches(starts, successors, formula)


def experience_reaches(exp: Any, formula: Any) -> bool:
    """:func:`progression_reaches` over what an exploration saw (its counts, ends and starts)."""
    out: dict = {}
    for (s, a), succ in exp.counts.items():
        for t in succ:
            out.setdefault(s, set()).add((t, exp.labels[t], (s, a, t) in exp.ends))
    starts = [(s, exp.labels[s]) for s in exp.starts]
    return progression_reaches(starts, lambda s: sorted(out.get(s, ()), key=lambda x: (x[0], x[2])), formula)


def world_reaches(w: Any, formula: Any) -> bool:
    """:func:`progression_reaches` over a world's exact arrays (``next_cell``, ``label_id``, ``letters``)."""
    label = np.asarray(w.label_id)

    def letter(c: int) -> frozenset:
        return frozenset(w.letters[int(label[c])])

    def successors(c: int) -> list:
        return [(int(t), letter(int(t)), False) for t in np.asarray(w.next_cell)[c]]

    return progression_reaches([(int(w.start), letter(int(w.start)))], successors, formula)
