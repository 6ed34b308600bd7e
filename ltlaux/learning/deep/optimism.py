"""Optimism for the deep learner: visit counts and OPIQ's optimistic term.

The tabular learner explores a large house because its table starts optimistic (``q_init >
0``): an action never tried from a (cell, automaton state) pair looks better than every tried
one. A network cannot start so (its outputs generalise and are trained towards zero long
before most pairs are visited), so the deep learner keeps the optimism outside the network,
as OPIQ does (Rashid, Peng, Böhmer and Whiteson, "Optimistic Exploration even with a
Pessimistic Initialisation", ICLR 2020): it counts ``N(obs, u, a)``, the behaviour's visits of
each (packed observation, automaton state, action), and adds ``C / (N + 1) ** M``

- to the behaviour's greedy choice (``argmax_a Q(obs, u, a) + C / (N(obs, u, a) + 1) ** M``),
  so untried actions are tried first, as with an optimistic table;
- to the bootstrap of the regression targets whose next automaton state the behaviour's
  task can reach (``max_a' Q(obs', u', a') + C / (N(obs', u', a') + 1) ** M``), so the
  optimism of unvisited places propagates back to the states that lead to them.

Rows of states only the auxiliary tasks reach get no bonus: the behaviour never acts on
them, and their values stay unbiased. Greedy evaluation reads the network alone. The counts
are keyed by the packed observation's bytes, so they suit observations with few distinct
values (cells, one-hot grids, small views); they grow with every distinct observation seen.

>>> counts = VisitCounts(num_actions=3, scale=1.0, power=2.0)
>>> obs = np.array([4])
>>> counts.add(obs, 0, 2); counts.add(obs, 0, 2)
>>> counts.bonus(np.stack([obs, obs]), np.array([0, 1])).round(3).tolist()
[[1.0, 1.0, 0.111], [1.0, 1.0, 1.0]]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ltlaux.errors import CheckpointError

__all__ = ["VisitCounts"]


class VisitCounts:
    """``N(obs, u, a)`` of the behaviour's steps and the optimistic term ``scale / (N + 1) ** power``.

    >>> counts = VisitCounts(num_actions=2, scale=0.5, power=1.0)
    >>> counts.add_batch(np.array([[1], [1], [2]]), np.array([0, 0, 0]), np.array([1, 1, 0]))
    >>> counts.bonus(np.array([[1], [2], [3]]), np.array([0, 0, 0])).tolist(), len(counts)
    ([[0.5, 0.16666666666666666], [0.25, 0.5], [0.5, 0.5]], 2)
    """

    def __init__(self, num_actions: int, scale: float, power: float) -> None:
        self.num_actions = int(num_actions)
        self.scale = float(scale)
        self.power = float(power)
        self.table: dict[tuple[int, bytes], np.ndarray] = {}

    def __len__(self) -> int:
        return len(self.table)

    def _row(self, packed: Any, u: int) -> np.ndarray:
        key = (int(u), np.ascontiguousarray(packed).tobytes())
        row = self.table.get(key)
        if row is None:
            row = self.table[key] = np.zeros(self.num_actions, dtype=np.int64)
        return row

    def add(self, packed: Any, u: int, action: int) -> None:
        """Count one step of the behaviour: action ``action`` from ``packed`` in state ``u``."""
        self._row(packed, u)[int(action)] += 1

    def add_batch(self, packed: np.ndarray, u: np.ndarray, actions: np.ndarray) -> None:
        """Count ``N`` steps (the same as ``N`` :meth:`add` calls)."""
        for p, s, a in zip(packed, np.asarray(u).tolist(), np.asarray(actions).tolist()):
            self.add(p, s, a)

    def bonus(self, packed: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``(N, A)``: ``scale / (N(obs_i, u_i, a) + 1) ** power`` of every row and action."""
        zeros = np.zeros(self.num_actions, dtype=np.int64)
        n = np.stack([self.table.get((int(s), np.ascontiguousarray(p).tobytes()), zeros)
                      for p, s in zip(packed, np.asarray(u).tolist())]) if len(packed) else \
            np.zeros((0, self.num_actions), dtype=np.int64)
        return self.scale / (n + 1.0) ** self.power

    def arrays(self, obs_shape: tuple[int, ...], obs_dtype: Any) -> dict[str, np.ndarray]:
        """The table as three arrays (observations, states, counts), for a checkpoint.

        >>> c = VisitCounts(2, 1.0, 2.0); c.add(np.array([7]), 3, 1)
        >>> again = VisitCounts(2, 1.0, 2.0); again.load(c.arrays((1,), np.int64), (1,), np.int64, "x")
        >>> again.table == {} , {k: v.tolist() for k, v in again.table.items()} == {k: v.tolist() for k, v in c.table.items()}
        (False, True)
        """
        keys = list(self.table)
        obs = np.stack([np.frombuffer(k[1], dtype=obs_dtype).reshape(obs_shape) for k in keys]) if keys else \
            np.zeros((0, *obs_shape), dtype=obs_dtype)
        return {"obs": obs, "state": np.array([k[0] for k in keys], dtype=np.int64),
                "count": np.stack([self.table[k] for k in keys]) if keys else np.zeros((0, self.num_actions), np.int64)}

    def load(self, arrays: dict[str, np.ndarray], obs_shape: tuple[int, ...], obs_dtype: Any, where: str) -> None:
        """Restore :meth:`arrays` output (the same observation shape and number of actions)."""
        obs, state, count = (np.asarray(arrays[k]) for k in ("obs", "state", "count"))
        if obs.shape[1:] != tuple(obs_shape) or count.shape != (len(obs), self.num_actions) or state.shape != (len(obs),):
            raise CheckpointError(f"expected visit counts of {len(obs)} rows of observation shape {tuple(obs_shape)} and "
                                  f"{self.num_actions} actions, got {obs.shape}, {state.shape}, {count.shape} in {where}")
        self.table = {(int(s), np.ascontiguousarray(o.astype(obs_dtype)).tobytes()): np.array(c, dtype=np.int64)
                      for o, s, c in zip(obs, state.tolist(), count)}
