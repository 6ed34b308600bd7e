"""Greedy rollouts of every task on exact arrays, compiled: the tabular learner's curves.

On the array route the greedy policy of every task is rolled out from the start in
compiled code (:func:`greedy_rollouts`): ties go to the lowest action and no random
number is drawn. With all-zero Q tables the greedy action is 0, which here stays put, so
the task is not satisfied within the horizon:

>>> from ltlaux.learning.optimum import distances, task_optimum
>>> delta_t = np.array([[0, 1, 2], [1, 1, 2]], dtype=np.int32)
>>> next_cell = np.array([[0, 1], [1, 2], [2, 2]], dtype=np.int32)
>>> label_id = np.array([0, 0, 1], dtype=np.int32); ts = np.array([0], dtype=np.int32)
>>> opt = task_optimum(distances(delta_t, next_cell, label_id), ts, 0, 0.5, 10)
>>> e = greedy_evaluation(np.zeros((3, 1, 2)), delta_t, next_cell, label_id, 0, ts, opt, 0.5, 10)
>>> e.success.tolist(), e.returns.tolist(), e.normalised.tolist(), e.lengths.tolist()
([False], [0.0], [0.0], [10])
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ltlaux.learning.evaluation import Evaluation, normalised
from ltlaux.learning.optimum import Optimum

__all__ = ["greedy_evaluation", "greedy_rollouts"]


def greedy_evaluation(
    q_cells: np.ndarray,
    delta_t: np.ndarray,
    next_cell: np.ndarray,
    label_id: np.ndarray,
    start: int,
    task_start: np.ndarray,
    optimum: Optimum,
    gamma: float,
    horizon: int,
    rew_t: np.ndarray | None = None,
) -> Evaluation:
    """Greedy rollout of every task from ``start`` (ties: lowest action), compiled.

    ``rew_t`` (``float64 (L, U)``) gives the rewards; by default a DFA's (1 on entering
    acceptance). The Gymnasium rollout of a policy on any env is
    :func:`ltlaux.learning.policies.evaluate`; the step route's is
    :meth:`ltlaux.learning.stepping.StepSource.greedy_rollouts`.

    >>> from ltlaux.learning.optimum import distances, task_optimum
    >>> q = np.zeros((3, 1, 2)); q[:2, 0, 1] = 1.0          # always go right
    >>> delta_t = np.array([[0, 1, 2], [1, 1, 2]], dtype=np.int32)
    >>> next_cell = np.array([[0, 1], [1, 2], [2, 2]], dtype=np.int32)
    >>> label_id = np.array([0, 0, 1], dtype=np.int32); ts = np.array([0], dtype=np.int32)
    >>> opt = task_optimum(distances(delta_t, next_cell, label_id), ts, 0, 0.5, 10)
    >>> e = greedy_evaluation(q, delta_t, next_cell, label_id, 0, ts, opt, 0.5, 10)
    >>> e.success.tolist(), e.normalised.tolist(), e.lengths.tolist()
    ([True], [1.0], [2])
    """
    num_tasks = len(task_start)
    success = np.zeros(num_tasks, dtype=np.bool_)
    returns = np.zeros(num_tasks, dtype=np.float64)
    lengths = np.zeros(num_tasks, dtype=np.int64)
    delta_t = np.ascontiguousarray(delta_t, dtype=np.int32)
    if rew_t is None:
        rew_t = (delta_t[:, :-2] == delta_t.shape[1] - 2).astype(np.float64)
    greedy_rollouts(q_cells, delta_t, np.ascontiguousarray(rew_t, dtype=np.float64), next_cell, label_id, int(start),
                           np.asarray(task_start, dtype=np.int32), int(horizon), float(gamma),
                           success, returns, lengths)
    return Evaluation(success=success, returns=returns, normalised=normalised(returns, optimum), lengths=lengths)


@njit(cache=True, nogil=True)
def greedy_rollouts(q, delta_t, rew_t, next_cell, label_id, start, task_start, horizon, gamma, success, returns,
                    lengths):  # pragma: no cover - compiled
    """Roll out the greedy policy of every task from ``start`` for at most ``horizon`` steps.

    Greedy ties go to the lowest action index (evaluation draws no random numbers).
    Writes ``success[t]`` (accepted within the horizon; a task accepted by the start
    cell's label counts as a success with 0 steps), ``returns[t]`` (the discounted sum of
    the rewards, ``gamma ** (k - 1)`` for a DFA accepted at step ``k``) and ``lengths[t]``
    (steps taken).
    """
    n = q.shape[1]
    num_actions = q.shape[2]
    for t in range(task_start.shape[0]):
        u = task_start[t]
        s = start
        success[t] = u == n
        returns[t] = 0.0
        lengths[t] = 0
        if u >= n:
            continue
        for k in range(1, horizon + 1):
            best = q[s, u, 0]
            a = 0
            for b in range(1, num_actions):
                if q[s, u, b] > best:
                    best = q[s, u, b]
                    a = b
            s = next_cell[s, a]
            l = label_id[s]
            r = rew_t[l, u]
            if r != 0.0:
                returns[t] += gamma ** (k - 1) * r
            u = delta_t[l, u]
            lengths[t] = k
            if u == n:
                success[t] = True
                break
            if u == n + 1:
                break
