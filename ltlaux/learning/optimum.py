"""The exact optimum of every task: breadth-first search over grid x automaton.

Where the environment's dynamics are exact arrays (``next_cell``, ``label_id``: HomeGrid,
Office, Craft, :class:`~ltlaux.envs.arrays.ArrayWorld`), the optimum of each task is
known for either learner: a backwards breadth-first search over the deterministic
product of the grid and the merged automaton states (:func:`optimal_distances`,
compiled). A task ``d`` steps from acceptance has optimal discounted return
``gamma ** (d - 1)``, because its reward 1 arrives on the step that enters acceptance.
A task that cannot be satisfied within the horizon from the start (or is already decided
by the start cell's label) has no optimum, and its normalised return is ``nan``.

>>> import numpy as np
>>> delta_t = np.array([[0, 1, 2], [1, 1, 2]], dtype=np.int32)     # u0 -> accept on letter 1
>>> next_cell = np.array([[0, 1], [1, 2], [2, 2]], dtype=np.int32)  # a line 0 - 1 - 2
>>> label_id = np.array([0, 0, 1], dtype=np.int32)
>>> distances(delta_t, next_cell, label_id).tolist()
[[2, 1, 1]]
>>> opt = task_optimum(distances(delta_t, next_cell, label_id), np.array([0], dtype=np.int32), 0, 0.5, 10)
>>> opt.steps.tolist(), opt.value.tolist()
([2], [0.5])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["Optimum", "distances", "optimal_distances", "task_optimum"]


def distances(delta_t: np.ndarray, next_cell: np.ndarray, label_id: np.ndarray) -> np.ndarray:
    """Shortest number of steps to acceptance of every product state, ``int64 (U, S)``.

    ``-1`` where acceptance is unreachable. Rows are bank states, columns cells; the
    tables are as in the module docstring (``delta_t[letter, u]``, terminal ids last).

    >>> delta_t = np.array([[0, 1, 2], [1, 1, 2]], dtype=np.int32)     # u0 -> accept on letter 1
    >>> walls = np.array([[0, 0], [1, 1], [2, 2]], dtype=np.int32)     # every move stays put
    >>> distances(delta_t, walls, np.array([0, 0, 1], dtype=np.int32)).tolist()
    [[-1, -1, 1]]
    """
    return optimal_distances(
        np.ascontiguousarray(delta_t, dtype=np.int32),
        np.ascontiguousarray(next_cell, dtype=np.int32),
        np.ascontiguousarray(label_id, dtype=np.int32),
    )


@dataclass(frozen=True)
class Optimum:
    """Per task: ``steps`` to acceptance from the start (``0`` if decided by the start
    cell, ``-1`` if unreachable) and the optimal return ``value`` within the horizon.

    >>> dist = np.array([[3, 2, -1]])             # one bank state, three cells
    >>> opt = task_optimum(dist, np.array([0, 0], dtype=np.int32), start=2, gamma=0.9, horizon=10)
    >>> opt.steps.tolist(), opt.value.tolist()   # from cell 2 acceptance is unreachable
    ([-1, -1], [0.0, 0.0])
    """

    steps: np.ndarray
    value: np.ndarray


def task_optimum(dist: np.ndarray, task_start: np.ndarray, start: int, gamma: float, horizon: int) -> Optimum:
    """The optimum of every task from the start cell (see the module docstring).

    A task in a terminal bank state at the start (id ``>= U``) takes 0 steps and has no
    optimum; one that needs more steps than the horizon has value 0.

    >>> dist = np.array([[3, 2, 1]])             # U = 1 bank state; id 1 is accept
    >>> ts = np.array([0, 1], dtype=np.int32)    # task 1 is satisfied at the start
    >>> task_optimum(dist, ts, start=0, gamma=0.5, horizon=10).value.tolist()
    [0.25, 0.0]
    >>> task_optimum(dist, ts, start=0, gamma=0.5, horizon=2).steps.tolist()
    [3, 0]
    >>> task_optimum(dist, ts, start=0, gamma=0.5, horizon=2).value.tolist()
    [0.0, 0.0]
    """
    n = dist.shape[0]
    steps = np.empty(len(task_start), dtype=np.int64)
    value = np.zeros(len(task_start), dtype=np.float64)
    for t, u in enumerate(np.asarray(task_start)):
        if u >= n:
            steps[t] = 0
        else:
            d = int(dist[u, start])
            steps[t] = d
            if 1 <= d <= horizon:
                value[t] = gamma ** (d - 1)
    return Optimum(steps=steps, value=value)


@njit(cache=True, nogil=True)
def optimal_distances(delta_t, next_cell, label_id):  # pragma: no cover - compiled
    """Exact shortest number of steps to acceptance from every product state ``(u, s)``.

    Multi-source breadth-first search backwards over the deterministic product of the
    grid and the bank's automaton states: ``d[u, s] = 1`` if some action enters an
    accepting state, else ``1 + min_a d[u', s']``; ``-1`` if acceptance is unreachable.
    Returns ``int64 (U, S)``. The optimal discounted return of ``(u, s)`` is
    ``gamma ** (d - 1)``.
    """
    num_letters = delta_t.shape[0]
    n = delta_t.shape[1] - 2
    num_cells, num_actions = next_cell.shape
    # reverse grid: predecessors of each cell (with multiplicity, CSR)
    rg_count = np.zeros(num_cells + 1, dtype=np.int64)
    for s in range(num_cells):
        for a in range(num_actions):
            rg_count[next_cell[s, a] + 1] += 1
    for c in range(num_cells):
        rg_count[c + 1] += rg_count[c]
    rg_src = np.empty(num_cells * num_actions, dtype=np.int64)
    fill = rg_count[:-1].copy()
    for s in range(num_cells):
        for a in range(num_actions):
            s2 = next_cell[s, a]
            rg_src[fill[s2]] = s
            fill[s2] += 1
    # reverse automaton per letter: u with delta[u, l] = u2 (CSR over l * n + u2)
    rd_count = np.zeros(num_letters * n + 1, dtype=np.int64)
    for l in range(num_letters):
        for u in range(n):
            u2 = delta_t[l, u]
            if u2 < n:
                rd_count[l * n + u2 + 1] += 1
    for i in range(num_letters * n):
        rd_count[i + 1] += rd_count[i]
    rd_src = np.empty(max(rd_count[-1], 1), dtype=np.int64)
    rfill = rd_count[:-1].copy()
    for l in range(num_letters):
        for u in range(n):
            u2 = delta_t[l, u]
            if u2 < n:
                rd_src[rfill[l * n + u2]] = u
                rfill[l * n + u2] += 1
    dist = np.full(n * num_cells, -1, dtype=np.int64)
    queue = np.empty(n * num_cells, dtype=np.int64)
    tail = 0
    for u in range(n):
        for s in range(num_cells):
            for a in range(num_actions):
                if delta_t[label_id[next_cell[s, a]], u] == n:
                    dist[u * num_cells + s] = 1
                    queue[tail] = u * num_cells + s
                    tail += 1
                    break
    head = 0
    while head < tail:
        node = queue[head]
        head += 1
        u2 = node // num_cells
        s2 = node % num_cells
        l = label_id[s2]
        base = l * n + u2
        for i in range(rg_count[s2], rg_count[s2 + 1]):
            s = rg_src[i]
            for j in range(rd_count[base], rd_count[base + 1]):
                u = rd_src[j]
                other = u * num_cells + s
                if dist[other] == -1:
                    dist[other] = dist[node] + 1
                    queue[tail] = other
                    tail += 1
    return dist.reshape(n, num_cells)
