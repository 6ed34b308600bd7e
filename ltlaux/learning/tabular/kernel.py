"""Compiled (numba) kernels: training stretches, greedy rollouts, exact optima.

Everything here works on plain arrays; :class:`~ltlaux.learning.tabular.learner.TabularLearner`
prepares them. Greedy rollouts are in :mod:`ltlaux.learning.tabular.rollouts`, exact
optima in :mod:`ltlaux.learning.optimum`, the counter vector in :mod:`ltlaux.learning.counters`.

Conventions shared by the kernels:

- ``q`` is ``float64 (S, U, A)`` (cell-major); ``delta_t`` is ``int32 (L, U + 2)``, the
  transposed successor table extended with two rows of terminal ids, so
  ``delta_t[l, u]`` is the successor of bank state ``u`` on letter ``l``; id ``U`` is
  accepting and ``U + 1`` dead (both map to themselves); ``reward_t`` is ``float64 (L, U)``,
  the reward of the same transitions (:attr:`ltlaux.learning.PolicyBank.reward`).
- ``next_cell`` is ``int32 (S, A)`` and ``label_id`` ``int32 (S,)`` (the environment's
  dynamics and labelling, as exported by :class:`homegrid.World`).
- Randomness never happens inside a kernel: the caller passes ``uniforms``, a
  ``float64 (n, 2)`` block drawn from the run's ``numpy.random.Generator`` (one row per
  step: column 0 decides exploration, column 1 picks the action or breaks a tie).

The update of one environment step ``(s, a, s')`` is synchronous: every bank state's
target reads the Q table as it was before the step (this only matters when ``s' == s``,
a bump into a wall), then ``Q[u, s, a] += alpha * (target - Q[u, s, a])`` for every
``u``, where ``u' = delta[u, label(s')]``, ``target = reward[u, label(s')]`` if ``u'`` is
terminal (accepting or dead) and ``reward[u, label(s')] + gamma * max_a' Q[u', s', a']``
otherwise. For a DFA the reward is 1 on entering acceptance and 0 otherwise, so the target
is 1, 0 or ``gamma * max_a' Q[u', s', a']``.

>>> import numpy as np
>>> q = np.zeros((2, 1, 2)); delta_t = np.array([[0, 1, 2], [1, 1, 2]], dtype=np.int32)
>>> next_cell = np.array([[0, 1], [1, 1]], dtype=np.int32); label_id = np.array([0, 1], dtype=np.int32)
>>> from ltlaux.learning.counters import S_EPISODE, new_state
>>> reward_t = np.array([[0.0], [1.0]]); state = new_state(0, 0)
>>> counts = np.zeros((3, 2), dtype=np.int64)
>>> run_steps(q, delta_t, reward_t, next_cell, label_id, 0, np.array([0], dtype=np.int32),
...           np.array([0], dtype=np.int32), False, 1.0, 0.9, 0.0, 10,
...           np.array([[0.5, 0.9]]), state, counts[0], counts[1], counts[2], np.zeros(2, dtype=np.int64))
>>> q[0, 0].tolist(), int(state[S_EPISODE])   # action 1 entered the accepting cell
([0.0, 1.0], 1)
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ltlaux.learning.counters import S_ACCEPTED, S_CELL, S_EP_STEP, S_EPISODE, S_STEPS, S_UB, STATE_SIZE

__all__ = [
    "run_steps",
    "observe_packed",
    "pack",
    "choose",
    "extended_delta_t",
    "reward_t",
]

def extended_delta_t(delta: np.ndarray) -> np.ndarray:
    """``delta (U, L)`` -> ``delta_t (L, U + 2)`` with the two terminal ids as fixed points.

    >>> extended_delta_t(np.array([[0, 1]], dtype=np.int32)).tolist()
    [[0, 1, 2], [1, 1, 2]]
    """
    n, num_letters = delta.shape
    out = np.empty((num_letters, n + 2), dtype=np.int32)
    out[:, :n] = delta.T
    out[:, n] = n
    out[:, n + 1] = n + 1
    return out


def reward_t(reward: np.ndarray) -> np.ndarray:
    """``reward (U, L)`` -> ``reward_t (L, U)``, contiguous (the layout the kernels read).

    >>> reward_t(np.array([[0.0, 1.0]])).tolist()
    [[0.0], [1.0]]
    """
    return np.ascontiguousarray(np.asarray(reward, dtype=np.float64).T)


@njit(cache=True, nogil=True)
def _update_all(q, row, rrow, s, a, s2, alpha, gamma, tmp):  # pragma: no cover - compiled
    n = q.shape[1]
    num_actions = q.shape[2]
    if s2 != s:
        for u in range(n):
            nu = row[u]
            if nu < n:
                m = q[s2, nu, 0]
                for b in range(1, num_actions):
                    v = q[s2, nu, b]
                    if v > m:
                        m = v
                target = rrow[u] + gamma * m
            else:
                target = rrow[u]
            old = q[s, u, a]
            q[s, u, a] = old + alpha * (target - old)
    else:
        for u in range(n):
            nu = row[u]
            if nu < n:
                m = q[s2, nu, 0]
                for b in range(1, num_actions):
                    v = q[s2, nu, b]
                    if v > m:
                        m = v
                tmp[u] = rrow[u] + gamma * m
            else:
                tmp[u] = rrow[u]
        for u in range(n):
            old = q[s, u, a]
            q[s, u, a] = old + alpha * (tmp[u] - old)


@njit(cache=True, nogil=True)
def _choose(q, s, ub, random_actions, epsilon, r1, r2):  # pragma: no cover - compiled
    num_actions = q.shape[2]
    if random_actions or r1 < epsilon:
        a = int(r2 * num_actions)
        return a if a < num_actions else num_actions - 1
    best = q[s, ub, 0]
    count = 1
    for b in range(1, num_actions):
        v = q[s, ub, b]
        if v > best:
            best = v
            count = 1
        elif v == best:
            count += 1
    k = int(r2 * count)
    if k >= count:
        k = count - 1
    for b in range(num_actions):
        if q[s, ub, b] == best:
            if k == 0:
                return b
            k -= 1
    return num_actions - 1


@njit(cache=True, nogil=True)
def run_steps(
    q,
    delta_t,
    rew_t,
    next_cell,
    label_id,
    start,
    task_start,
    episode_tasks,
    random_actions,
    alpha,
    gamma,
    epsilon,
    horizon,
    uniforms,
    state,
    visits,
    visits_first,
    visits_current,
    visits_last,
):  # pragma: no cover - compiled
    """Run ``len(uniforms)`` environment steps with updates of every bank state, in place.

    The behaviour acts on the bank state ``state[S_UB]`` of the current episode's task,
    ``episode_tasks[episode % len(episode_tasks)]``: greedy with probability
    ``1 - epsilon`` (ties broken by ``uniforms[i, 1]``), else uniformly random; always
    random if ``random_actions``. An episode ends when its task's DFA enters a terminal
    state or after ``horizon`` steps (truncation), then the agent is reset to ``start``.
    Visit counts: ``visits`` over the whole run, ``visits_first`` during episode 0,
    ``visits_current`` during the current episode and ``visits_last`` during the last
    finished one; the cell occupied after every reset and every step is counted.
    """
    n = q.shape[1]
    num_cells = q.shape[0]
    tmp = np.empty(n, dtype=np.float64)
    s = state[S_CELL]
    ub = state[S_UB]
    ep_step = state[S_EP_STEP]
    episode = state[S_EPISODE]
    accepted = state[S_ACCEPTED]
    steps = state[S_STEPS]
    num_ep_tasks = episode_tasks.shape[0]
    for i in range(uniforms.shape[0]):
        a = _choose(q, s, ub, random_actions, epsilon, uniforms[i, 0], uniforms[i, 1])
        s2 = next_cell[s, a]
        l = label_id[s2]
        row = delta_t[l]
        _update_all(q, row, rew_t[l], s, a, s2, alpha, gamma, tmp)
        steps += 1
        ep_step += 1
        ub = row[ub]
        s = s2
        visits[s] += 1
        visits_current[s] += 1
        if episode == 0:
            visits_first[s] += 1
        if ub >= n or ep_step >= horizon:
            if ub == n:
                accepted += 1
            for c in range(num_cells):
                visits_last[c] = visits_current[c]
                visits_current[c] = 0
            episode += 1
            ep_step = 0
            s = start
            ub = task_start[episode_tasks[episode % num_ep_tasks]]
            visits[s] += 1
            visits_current[s] += 1
    state[S_CELL] = s
    state[S_UB] = ub
    state[S_EP_STEP] = ep_step
    state[S_EPISODE] = episode
    state[S_ACCEPTED] = accepted
    state[S_STEPS] = steps


@njit(cache=True, nogil=True)
def choose(q, s, ub, random_actions, epsilon, r1, r2):  # pragma: no cover - compiled
    """The behaviour's action in cell ``s`` for bank state ``ub`` (one row of uniforms).

    Greedy with probability ``1 - epsilon`` (ties broken by ``r2``), else uniformly
    random; always random if ``random_actions`` (the same rule as :func:`run_steps`).
    """
    return _choose(q, s, ub, random_actions, epsilon, r1, r2)


#: Layout of the packed step-route arguments of :func:`observe_packed` (see :func:`pack`).
IB_ACTION, IB_U, IB_L, IB_RANDOM, IB_DELTA = 6, 7, 8, 9, 16
FB_ALPHA, FB_GAMMA, FB_EPSILON, FB_TMP = 0, 1, 2, 8


def pack(state: np.ndarray, delta_t: np.ndarray, rew_t: np.ndarray, alpha: float, gamma: float, epsilon: float,
         random_actions: bool) -> tuple[np.ndarray, np.ndarray]:
    """Pack the step route's per-run arrays into one ``int64`` and one ``float64`` block.

    Two blocks instead of a dozen arguments: a compiled call's cost grows with its
    argument count, and the step route makes one call per environment step.
    ``ib[:6]`` is the kernel state (the caller keeps a view of it).

    >>> from ltlaux.learning.counters import new_state
    >>> ib, fb = pack(new_state(3, 0), extended_delta_t(np.array([[0, 1]], dtype=np.int32)),
    ...               np.array([[0.0], [1.0]]), 0.5, 0.9, 0.1, False)
    >>> ib[:6].tolist(), int(ib[IB_U]), int(ib[IB_L]), fb[:3].tolist()
    ([3, 0, 0, 0, 0, 0], 1, 2, [0.5, 0.9, 0.1])
    """
    num_letters, width = delta_t.shape
    n = width - 2
    ib = np.zeros(IB_DELTA + delta_t.size, dtype=np.int64)
    ib[:STATE_SIZE] = state
    ib[IB_U], ib[IB_L], ib[IB_RANDOM] = n, num_letters, int(bool(random_actions))
    ib[IB_DELTA:] = delta_t.ravel()
    fb = np.zeros(FB_TMP + n + rew_t.size, dtype=np.float64)
    fb[FB_ALPHA], fb[FB_GAMMA], fb[FB_EPSILON] = alpha, gamma, epsilon
    fb[FB_TMP + n:] = np.asarray(rew_t, dtype=np.float64).ravel()
    return ib, fb


@njit(cache=True, nogil=True)
def observe_packed(q, ib, fb, s2, l, flags, r1, r2):  # pragma: no cover - compiled
    """One real transition ``(s, a, s')`` with letter ``l`` of the step route, in place,
    on the blocks of :func:`pack`: ``s`` and ``a`` are ``ib[S_CELL]`` and ``ib[IB_ACTION]``.

    Updates every bank state (the update of :func:`run_steps`; ``flags`` bit 0 means the
    env terminated, so nothing bootstraps), moves the behaviour's bank state along ``l``
    and counts the step. Returns ``-1`` if the behaviour's task is over (accepting or
    dead), else, if ``flags`` bit 1 is set, the next action chosen in ``s'`` with
    ``(r1, r2)`` (also stored in ``ib[IB_ACTION]``), else ``-2``.
    """
    n = ib[IB_U]
    width = n + 2
    row = ib[IB_DELTA + l * width: IB_DELTA + (l + 1) * width]
    rrow = fb[FB_TMP + n + l * n: FB_TMP + n + (l + 1) * n]
    gamma = 0.0 if flags & 1 else fb[FB_GAMMA]
    s = ib[S_CELL]
    _update_all(q, row, rrow, s, ib[IB_ACTION], s2, fb[FB_ALPHA], gamma, fb[FB_TMP: FB_TMP + n])
    ub = row[ib[S_UB]]
    ib[S_UB] = ub
    ib[S_STEPS] += 1
    ib[S_EP_STEP] += 1
    ib[S_CELL] = s2
    if ub >= n:
        return -1
    if not flags & 2:
        return -2
    a = _choose(q, s2, ub, ib[IB_RANDOM] != 0, fb[FB_EPSILON], r1, r2)
    ib[IB_ACTION] = a
    return a
