"""One replay buffer of real transitions, relabelled for every automaton state when sampled.

A slot holds one real transition: the raw observation, the action, the raw next
observation, the next observation's letter (its column in the state space's tables), the
environment's termination, and the behaviour's automaton state before the step. A sampled
row is a pair (slot, automaton state ``u``): its next state, reward and end are read from
the tables of the merged automaton states (:meth:`ltlaux.learning.states.TaskStates.relabel`),
so each slot stands for ``U`` counterfactual rows, one per state, as if each were its own
entry (CRM stores them so), while the observation is stored once and rewards come from the
tasks' reward machines exactly as the tabular learner's do.

- ``relabel="all"`` (the counterfactual learner): rows are uniform over ``size x U``;
- ``relabel="behaviour"`` (the ablation): only the behaviour's own state of each slot.

>>> from ltlaux.learning.states import TaskStates
>>> states = TaskStates.from_tasks(["F(a & F b)"], letters=[(), ("a",), ("b",)])
>>> buf = ReplayBuffer(capacity=4, obs_shape=(), obs_dtype=np.int64)
>>> buf.add(0, 1, 3, column=2, terminated=False, state=0)
>>> batch = buf.sample(np.random.default_rng(0), 6, states, "all")
>>> sorted(zip(batch["state"].tolist(), batch["next_state"].tolist(), batch["reward"].tolist()))
[(0, 0, 0.0), (0, 0, 0.0), (0, 0, 0.0), (1, 2, 1.0), (1, 2, 1.0), (1, 2, 1.0)]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ltlaux.errors import CheckpointError

__all__ = ["ReplayBuffer"]

_ARRAYS = ("obs", "action", "next_obs", "column", "terminated", "state")


class ReplayBuffer:
    """Ring buffer of ``capacity`` real transitions (the oldest overwritten when full).

    >>> buf = ReplayBuffer(capacity=1, obs_shape=(2,), obs_dtype=np.float32)
    >>> for k in range(3):
    ...     buf.add(np.full(2, k), 0, np.full(2, k + 1), column=0, terminated=False, state=0)
    >>> buf.size, buf.obs[0].tolist(), buf.added
    (1, [2.0, 2.0], 3)
    """

    def __init__(self, capacity: int, obs_shape: tuple[int, ...], obs_dtype: Any) -> None:
        self.capacity = int(capacity)
        self.obs = np.zeros((self.capacity, *obs_shape), dtype=obs_dtype)
        self.next_obs = np.zeros((self.capacity, *obs_shape), dtype=obs_dtype)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.column = np.zeros(self.capacity, dtype=np.int64)
        self.terminated = np.zeros(self.capacity, dtype=bool)
        self.state = np.zeros(self.capacity, dtype=np.int64)
        self.pos = 0
        self.size = 0
        self.added = 0

    def add(self, obs: Any, action: int, next_obs: Any, *, column: int, terminated: bool, state: int) -> None:
        """Store one real transition (``state``: the behaviour's automaton state before it)."""
        i = self.pos
        self.obs[i] = obs
        self.next_obs[i] = next_obs
        self.action[i] = action
        self.column[i] = column
        self.terminated[i] = terminated
        self.state[i] = state
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)
        self.added += 1

    def add_batch(self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray, column: np.ndarray,
                  terminated: np.ndarray, state: np.ndarray) -> None:
        """Store ``N`` transitions at once (the same as ``N`` :meth:`add` calls in order).

        >>> one, many = ReplayBuffer(3, (), np.int64), ReplayBuffer(3, (), np.int64)
        >>> for k in range(4):
        ...     one.add(k, k, k + 1, column=k, terminated=False, state=0)
        >>> many.add_batch(np.arange(4), np.arange(4), np.arange(1, 5), np.arange(4), np.zeros(4, bool), np.zeros(4, int))
        >>> many.obs.tolist() == one.obs.tolist(), many.pos == one.pos, many.added
        (True, True, 4)
        """
        n = len(action)
        idx = (self.pos + np.arange(n)) % self.capacity
        if n > self.capacity:                 # only the last capacity ones survive, as with add
            idx, sl = idx[-self.capacity:], slice(n - self.capacity, n)
        else:
            sl = slice(0, n)
        self.obs[idx] = np.asarray(obs)[sl]
        self.next_obs[idx] = np.asarray(next_obs)[sl]
        self.action[idx] = np.asarray(action)[sl]
        self.column[idx] = np.asarray(column)[sl]
        self.terminated[idx] = np.asarray(terminated)[sl]
        self.state[idx] = np.asarray(state)[sl]
        self.pos = int((self.pos + n) % self.capacity)
        self.size = min(self.size + n, self.capacity)
        self.added += n

    def sample(self, rng: np.random.Generator, batch_size: int, states: Any, relabel: str) -> dict[str, np.ndarray]:
        """``batch_size`` rows drawn uniformly with replacement (one ``rng.integers`` call),
        relabelled from ``states``' tables: ``done`` is the automaton's end or the env's termination.

        >>> from ltlaux.learning.states import TaskStates
        >>> s = TaskStates.from_tasks(["F a"], letters=[(), ("a",)])
        >>> buf = ReplayBuffer(2, (), np.int64); buf.add(0, 1, 1, column=0, terminated=True, state=0)
        >>> b = buf.sample(np.random.default_rng(0), 2, s, "behaviour"); b["done"].tolist(), b["reward"].tolist()
        ([True, True], [0.0, 0.0])
        """
        if relabel == "all":
            flat = rng.integers(0, self.size * states.num_states, size=batch_size)
            slot, u = np.divmod(flat, states.num_states)
        else:
            slot = rng.integers(0, self.size, size=batch_size)
            u = self.state[slot]
        column = self.column[slot]
        nxt, reward, end = states.relabel(column, u)
        return {"obs": self.obs[slot], "action": self.action[slot], "next_obs": self.next_obs[slot],
                "state": u.astype(np.int64), "next_state": nxt.astype(np.int64),
                "reward": reward.astype(np.float32), "done": end | self.terminated[slot]}

    def sample_every_state(self, rng: np.random.Generator, batch_size: int, states: Any) -> dict[str, np.ndarray]:
        """``batch_size`` slots drawn uniformly with replacement (one ``rng.integers`` call),
        each relabelled for every automaton state: ``obs``, ``action``, ``next_obs`` per slot,
        ``next_state``, ``reward``, ``done`` of shape ``(batch_size, U)`` (``done``: the
        automaton's end or the env's termination), for the per-state heads.

        >>> from ltlaux.learning.states import TaskStates
        >>> s = TaskStates.from_tasks(["F(a & F b)"], letters=[(), ("a",), ("b",)])
        >>> buf = ReplayBuffer(2, (), np.int64); buf.add(0, 1, 3, column=2, terminated=False, state=0)
        >>> b = buf.sample_every_state(np.random.default_rng(0), 1, s)
        >>> b["next_state"].tolist(), b["reward"].tolist(), b["done"].tolist()
        ([[0, 2]], [[0.0, 1.0]], [[False, True]])
        """
        slot = rng.integers(0, self.size, size=batch_size)
        nxt, reward, end = states.relabel(self.column[slot])            # (U, B) each
        return {"obs": self.obs[slot], "action": self.action[slot], "next_obs": self.next_obs[slot],
                "next_state": nxt.T.astype(np.int64), "reward": reward.T.astype(np.float32),
                "done": end.T | self.terminated[slot][:, None]}

    def arrays(self) -> dict[str, np.ndarray]:
        """The stored transitions, for a checkpoint (the filled part only)."""
        return {k: getattr(self, k)[:self.size] for k in _ARRAYS}

    def meta(self) -> dict[str, int]:
        """Position, size and count, for a checkpoint."""
        return {"pos": self.pos, "size": self.size, "added": self.added}

    def load(self, arrays: dict[str, np.ndarray], meta: dict[str, Any], where: str) -> None:
        """Restore :meth:`arrays` and :meth:`meta` output (same capacity and observation shape).

        >>> buf = ReplayBuffer(3, (), np.int64); again = ReplayBuffer(3, (), np.int64)
        >>> buf.add(5, 0, 6, column=1, terminated=False, state=0)
        >>> again.load(buf.arrays(), buf.meta(), "x"); again.obs.tolist(), again.size, int(again.column[0])
        ([5, 0, 0], 1, 1)
        """
        size = int(meta["size"])
        for k in _ARRAYS:
            arr = np.asarray(arrays[k])
            want = (size, *getattr(self, k).shape[1:])
            if arr.shape != want or size > self.capacity:
                raise CheckpointError(f"expected replay array {k} of shape {want}, got {arr.shape} in {where}")
            getattr(self, k)[:size] = arr
        self.pos, self.size, self.added = int(meta["pos"]), size, int(meta["added"])
