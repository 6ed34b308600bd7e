"""One replay buffer of relabelled transitions.

A slot holds one real transition (raw observation, action, raw next observation) and
``K`` relabelled rows of it: ``(state, next_state, reward, done)``, one per automaton
state when every state is relabelled (``K = U``), or the behaviour task's only (``K =
1``, the ablation). Sampling is uniform over the stored rows, which is uniform over the
``size * K`` relabelled transitions, as if each were a separate entry (CRM stores them
so), while each observation is stored once. The oldest slot is overwritten when full.

>>> import numpy as np
>>> buf = ReplayBuffer(capacity=2, rows=2, obs_shape=(), obs_dtype=np.int64)
>>> buf.add(0, 1, 3, np.array([0, 1]), np.array([0, 2]), np.array([0.0, 1.0]), np.array([False, True]))
>>> buf.size, buf.num_rows
(1, 2)
>>> batch = buf.sample(np.random.default_rng(0), 4)
>>> sorted(set(batch["state"].tolist()))
[0, 1]
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["ReplayBuffer"]

_ARRAYS = ("obs", "action", "next_obs", "state", "next_state", "reward", "done")


class ReplayBuffer:
    """Ring buffer of ``capacity`` real transitions x ``rows`` relabelled rows each.

    >>> buf = ReplayBuffer(capacity=1, rows=1, obs_shape=(2,), obs_dtype=np.float32)
    >>> for k in range(3):
    ...     buf.add(np.full(2, k), 0, np.full(2, k + 1), np.array([0]), np.array([0]), np.array([0.0]), np.array([False]))
    >>> buf.size, buf.obs[0].tolist(), buf.added
    (1, [2.0, 2.0], 3)
    """

    def __init__(self, capacity: int, rows: int, obs_shape: tuple[int, ...], obs_dtype: Any) -> None:
        self.capacity = int(capacity)
        self.rows = int(rows)
        self.obs = np.zeros((self.capacity, *obs_shape), dtype=obs_dtype)
        self.next_obs = np.zeros((self.capacity, *obs_shape), dtype=obs_dtype)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.state = np.zeros((self.capacity, self.rows), dtype=np.int32)
        self.next_state = np.zeros((self.capacity, self.rows), dtype=np.int32)
        self.reward = np.zeros((self.capacity, self.rows), dtype=np.float32)
        self.done = np.zeros((self.capacity, self.rows), dtype=bool)
        self.pos = 0
        self.size = 0
        self.added = 0

    @property
    def num_rows(self) -> int:
        """Relabelled transitions stored now (``size * rows``)."""
        return self.size * self.rows

    def add(self, obs: Any, action: int, next_obs: Any, state: np.ndarray, next_state: np.ndarray,
            reward: np.ndarray, done: np.ndarray) -> None:
        """Store one real transition with its ``rows`` relabelled rows (arrays of length ``rows``)."""
        i = self.pos
        self.obs[i] = obs
        self.next_obs[i] = next_obs
        self.action[i] = action
        self.state[i] = state
        self.next_state[i] = next_state
        self.reward[i] = reward
        self.done[i] = done
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)
        self.added += 1

    def sample(self, rng: np.random.Generator, batch_size: int) -> dict[str, np.ndarray]:
        """``batch_size`` rows drawn uniformly with replacement (one ``rng.integers`` call)."""
        flat = rng.integers(0, self.size * self.rows, size=batch_size)
        slot, j = np.divmod(flat, self.rows)
        return {
            "obs": self.obs[slot],
            "action": self.action[slot],
            "next_obs": self.next_obs[slot],
            "state": self.state[slot, j],
            "next_state": self.next_state[slot, j],
            "reward": self.reward[slot, j],
            "done": self.done[slot, j],
        }

    def state_dict(self) -> dict[str, Any]:
        """Everything, for a checkpoint (arrays copied).

        >>> buf = ReplayBuffer(3, 1, (), np.int64); again = ReplayBuffer(3, 1, (), np.int64)
        >>> buf.add(5, 0, 6, np.array([0]), np.array([0]), np.array([0.0]), np.array([False]))
        >>> again.load_state_dict(buf.state_dict()); again.obs.tolist(), again.size
        ([5, 0, 0], 1)
        """
        d: dict[str, Any] = {k: getattr(self, k).copy() for k in _ARRAYS}
        d.update(pos=self.pos, size=self.size, added=self.added)
        return d

    def load_state_dict(self, d: dict[str, Any]) -> None:
        """Restore :meth:`state_dict` output (same capacity and row count)."""
        for k in _ARRAYS:
            arr = np.asarray(d[k])
            if arr.shape != getattr(self, k).shape:
                from ltlaux.errors import CheckpointError

                raise CheckpointError(f"expected replay array {k} of shape {getattr(self, k).shape}, got {arr.shape}")
            setattr(self, k, arr.astype(getattr(self, k).dtype, copy=True))
        self.pos, self.size, self.added = int(d["pos"]), int(d["size"]), int(d["added"])
