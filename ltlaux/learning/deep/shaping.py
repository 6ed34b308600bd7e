"""Potential-based shaping on the automaton: each subgoal of a task gets a reward of its own.

A task's one reward at the end of a long sequence leaves the network action values whose
gaps far from the end are smaller than its error (docs/deep.md: on the paper's six-object
task the greedy policy loops between two cells where its four values differ by 0.003). The
deep learner can add, to every relabelled row's reward, the shaping term of Ng, Harada and
Russell (1999), ``F(u, u') = gamma * phi(u') - phi(u)``, with the potential

    phi(u) = -scale * d(u)

where ``d(u)`` is the number of automaton transitions from ``u`` to acceptance (over the
letters seen so far), and ``phi = 0`` at the terminal states and where the episode ends.
Such a term changes no optimal policy (the shaped values are ``Q*(s, u, a) - phi(u)``, the
same order over actions), so the greedy policies, their optimum check and the
reward-machine returns stay those of the unshaped tasks; it only moves reward to each step
of automaton progress (Camacho et al. 2019 shape reward machines so). States that cannot
reach acceptance get ``d`` one more than the largest finite distance.

>>> import numpy as np
>>> delta = np.array([[0, 1], [1, 2]])      # F(a & F b) over letters (none, a|b): 0 -a-> 1 -b-> accept (2)
>>> distances_to_acceptance(delta).tolist(), potentials(delta, 0.5).tolist()
([2, 1], [-1.0, -0.5, 0.0, 0.0])
"""

from __future__ import annotations

import numpy as np

__all__ = ["distances_to_acceptance", "potentials"]


def distances_to_acceptance(delta: np.ndarray) -> np.ndarray:
    """``int (U,)``: the fewest transitions from each state to acceptance (``delta``'s ``U``,
    ``U + 1`` is the dead state); a state that cannot reach it gets the largest finite
    distance plus one.

    >>> distances_to_acceptance(np.array([[0, 3], [2, 1]])).tolist()   # state 0 reaches only itself and dead (3)
    [2, 1]
    >>> distances_to_acceptance(np.zeros((2, 0), dtype=int)).tolist()  # no letter seen yet
    [1, 1]
    """
    delta = np.asarray(delta)
    n = delta.shape[0]
    dist = np.full(n, -1, dtype=np.int64)
    frontier = {n}                                   # the accepting id
    reach = 0
    while frontier:
        reach += 1
        hit = np.flatnonzero((dist < 0) & np.isin(delta, list(frontier)).any(axis=1)) if delta.size else np.zeros(0, int)
        dist[hit] = reach
        frontier = set(hit.tolist())
    far = int(dist.max()) + 1 if (dist > 0).any() else 1
    dist[dist < 0] = far
    return dist


def potentials(delta: np.ndarray, scale: float) -> np.ndarray:
    """``float (U + 2,)``: ``-scale * d(u)`` of every state, then 0 for accept and dead.

    >>> potentials(np.array([[1]]), 2.0).tolist()
    [-2.0, 0.0, 0.0]
    """
    d = distances_to_acceptance(delta).astype(np.float64)
    return np.concatenate([-float(scale) * d, np.zeros(2)])
