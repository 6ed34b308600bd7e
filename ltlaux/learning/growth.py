"""Growing the merged state space when the environment shows a letter or a start label it had not.

A column more for every existing state, and the states only the new letter (or start)
reaches appended with full rows; ids already given never change, so values learned for
them stay where they are (:class:`~ltlaux.learning.states.TaskStates`).

>>> from ltlaux.learning.states import build_states
>>> from automata import compile_dfa
>>> s = build_states([compile_dfa("F(a & F b)")], ["F(a & F b)"], [frozenset()], start_letter=0)
>>> s.num_states, s.column(frozenset({"a"})), s.num_states, s.delta.tolist()
(1, 1, 2, [[0, 1], [1, 1]])
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ltlaux.errors import ConfigError
from ltlaux.learning.transitions import num_automaton_states, residual_text, state_key_of

__all__ = ["grow", "reachable", "representatives"]

_ACCEPT, _DEAD = -1, -2


def grow(states: Any, new_states: list[tuple[int, int]], new_cols: list[int]) -> None:
    """Add the columns ``new_cols`` of ``states.letters`` to every existing state, and the
    automaton states ``new_states`` (``(task, state)`` pairs) with everything they reach,
    appended with full rows; in place.

    >>> from ltlaux.learning.states import TaskStates
    >>> s = TaskStates.from_tasks(["F a"]); s.letters = (frozenset({"a"}),); s._columns = {frozenset({"a"}): 0}
    >>> grow(s, [], [0]); s.delta.tolist(), s.reward.tolist()
    ([[1]], [[1.0]])
    """
    reps = states._reps()
    automata = states._automata()
    num_letters = len(states.letters)
    old_n, old_l = states.delta.shape
    every = list(range(num_letters))
    work: list[tuple[int, list[int]]] = [(u, list(new_cols)) for u in range(old_n)] if new_cols else []
    entries: dict[tuple[int, int], tuple[int, float]] = {}

    def add(t: int, q: int) -> int:
        key = state_key_of(automata[t], t, q)
        u = states._index.get(key)
        if u is None:
            u = len(states.keys)
            states.keys = (*states.keys, key)
            states.residuals = (*states.residuals, residual_text(automata[t], q, key))
            states._index[key] = u
            reps.append((t, q))
            work.append((u, every))
        return u

    for t, q in new_states:
        add(t, q)
    while work:
        u, cols = work.pop()
        t, q = reps[u]
        delta, reward, done = states._tables_for(t, [states.letters[c] for c in cols])
        for j, c in enumerate(cols):
            if bool(done[q, j]):
                code = _ACCEPT if reward[q, j] > 0 else _DEAD
            else:
                code = add(t, int(delta[q, j]))
            entries[(u, c)] = (code, float(reward[q, j]))
    n = len(states.keys)
    old = states.delta.astype(np.int64)
    old[old == old_n + 1] = n + 1                       # the terminal ids follow U
    old[old == old_n] = n
    delta = np.zeros((n, num_letters), dtype=np.int64)
    reward = np.zeros((n, num_letters), dtype=np.float64)
    delta[:old_n, :old_l] = old
    reward[:old_n, :old_l] = states.reward
    for (u, c), (code, r) in entries.items():
        delta[u, c] = n if code == _ACCEPT else n + 1 if code == _DEAD else code
        reward[u, c] = r
    states.delta = np.ascontiguousarray(delta.astype(np.int32))
    states.reward = np.ascontiguousarray(reward)
    start = states.task_start.astype(np.int64)
    start[start == old_n + 1] = n + 1
    start[start == old_n] = n
    states.task_start = start.astype(np.int32)
    states.task_states = tuple(reachable(states.delta, int(u)) if int(u) < n else () for u in states.task_start)
    states.version += 1


def reachable(delta: np.ndarray, start: int) -> tuple[int, ...]:
    """The states reachable from ``start`` over the successor table ``delta`` (``(U, L)``), in BFS order.

    >>> reachable(np.array([[1, 2], [1, 2]]), 0)     # U = 2: id 2 is terminal
    (0, 1)
    """
    n = delta.shape[0]
    seen, order, frontier = {start}, [start], [start]
    while frontier:
        nxt = []
        for u in frontier:
            for v in delta[u].tolist():
                if v < n and v not in seen:
                    seen.add(v)
                    order.append(v)
                    nxt.append(v)
        frontier = nxt
    return tuple(order)


def representatives(states: Any) -> list[tuple[int, int]]:
    """The ``(task, automaton state)`` standing for each id of ``states``: kept from the build,
    or found again from the keys (a state space restored from a checkpoint).

    >>> from ltlaux.learning.states import TaskStates
    >>> s = TaskStates.from_tasks(["F(a & F b)", "F b"]); s._representative = None
    >>> representatives(s)
    [(0, 0), (0, 1)]
    """
    if states._representative is None:
        reps: dict[int, tuple[int, int]] = {}
        for t, automaton in enumerate(states._automata()):
            for q in range(num_automaton_states(automaton)):
                u = states._index.get(state_key_of(automaton, t, q))
                if u is not None and u not in reps:
                    reps[u] = (t, q)
        missing = [states.keys[u] for u in range(states.num_states) if u not in reps]
        if missing:
            raise ConfigError(f"expected the tasks' automata to have the saved states, got none for {missing[0]}")
        states._representative = [reps[u] for u in range(states.num_states)]
    return states._representative
