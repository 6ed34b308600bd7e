"""The policy bank: the merged automaton states of every task, with one Q table each.

A :class:`PolicyBank` is the :class:`~ltlaux.learning.states.TaskStates` of the tasks
(built once for both learners, :mod:`ltlaux.learning.states`) plus the tabular
learner's values: ``Q[u, s, a]`` for every non-terminal state ``u``, observation row
(cell) ``s`` and action ``a``. Terminal ids (accept ``U``, dead ``U + 1``) carry no table.

Layout: the Q values are stored cell-major as ``(S, U, A)`` (:attr:`PolicyBank.q_cells`)
so that the per-step update over every ``u`` walks contiguous memory;
:attr:`PolicyBank.q` is the ``(U, S, A)`` view.

>>> import numpy as np
>>> class TwoStep:   # a hand-written DFA for F(a & F b): 0 -a-> 1 -b-> 2 (accepting)
...     initial = 0
...     accepting = np.array([False, False, True]); dead = np.array([False] * 3)
...     def table(self, letters):
...         return np.array([[1 if "a" in l else 0 for l in letters],
...                          [2 if "b" in l else 1 for l in letters], [2] * len(letters)], dtype=np.int32)
...     def residual_key(self, q): return ["F(a & F b)", "F b", "1"][q]
...     def residual(self, q): return self.residual_key(q)
>>> letters = (frozenset(), frozenset({"a"}), frozenset({"b"}))
>>> bank = build_bank([TwoStep()], ["F(a & F b)"], letters, start_letter=0, num_cells=3, num_actions=4)
>>> bank.keys, bank.num_states, bank.task_start.tolist(), bank.q.shape
(('F(a & F b)', 'F b'), 2, [0], (2, 3, 4))
>>> bank.delta.tolist()   # 2 = accept_id
[[0, 1, 0], [1, 1, 2]]
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux.learning.states import TaskStates, build_states

__all__ = ["PolicyBank", "build_bank"]


@dataclass(eq=False)
class PolicyBank(TaskStates):
    """The tasks' automaton states (:class:`~ltlaux.learning.states.TaskStates`) with a Q table each.

    Beyond the state space's attributes:

    - ``q_cells``: the Q values, ``float64 (S, U, A)`` (see :attr:`q`);
    - ``q_init``: the value new tables start at (the run's ``q_init``);
    - ``fingerprint``: a digest of the dynamics and labels the Q values were learned on
      (set by :func:`ltlaux.learning.train`; ``None`` for a bank built directly). A warm
      start refuses a bank from other dynamics.

    The state "F b" left by ``F(a & F b)`` after ``a`` is the start state of ``F b``: the
    two tasks share it.

    >>> from automata import compile_dfa
    >>> tasks = ["F(a & F b)", "F b"]
    >>> letters = (frozenset(), frozenset({"a"}), frozenset({"b"}))
    >>> bank = build_bank([compile_dfa(t) for t in tasks], tasks, letters, start_letter=0,
    ...                   num_cells=3, num_actions=4)
    >>> bank.residuals, bank.task_start.tolist(), bank.task_states
    (('F(a & Fb)', 'Fb'), [0, 1], ((0, 1), (1,)))
    >>> bank.sharing(), bank.accept_id, bank.dead_id, bank.q.shape
    ({'per_task_total': 3, 'distinct': 2, 'shared': 1}, 2, 3, (2, 3, 4))
    """

    q_cells: np.ndarray | None = None
    fingerprint: str | None = None
    q_init: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.q_cells is None:
            raise ValueError("expected q_cells, the (S, U, A) Q values, got none")

    @classmethod
    def from_states(cls, states: TaskStates, *, num_cells: int, num_actions: int, q_init: float = 0.0) -> PolicyBank:
        """A bank over ``states`` with every Q value at ``q_init``.

        >>> from ltlaux.learning.states import TaskStates
        >>> PolicyBank.from_states(TaskStates.from_tasks(["F a"]), num_cells=2, num_actions=3).q.shape
        (1, 2, 3)
        """
        fields = {f.name: getattr(states, f.name) for f in dataclasses.fields(TaskStates)}
        q = np.full((int(num_cells), states.num_states, int(num_actions)), float(q_init), dtype=np.float64)
        return cls(**fields, q_cells=q, q_init=float(q_init))

    @property
    def q(self) -> np.ndarray:
        """The Q values as a ``(U, S, A)`` view of :attr:`q_cells` (writes go through)."""
        return self.q_cells.transpose(1, 0, 2)

    @property
    def num_cells(self) -> int:
        """``S``, the number of grid cells (observation rows)."""
        return int(self.q_cells.shape[0])

    @property
    def num_actions(self) -> int:
        """``A``, the number of actions."""
        return int(self.q_cells.shape[2])

    def q_for_key(self, key: str) -> np.ndarray:
        """The ``(S, A)`` Q table of the state with this residual key (a view)."""
        return self.q_cells[:, self._index[key], :]

    def values(self) -> np.ndarray:
        """Greedy values ``max_a Q[u, s, a]`` as ``float64 (U, S)``."""
        return self.q.max(axis=2)

    def task_value(self, task: int, cell: int) -> float:
        """The greedy value of a task at a cell before any step (0 if decided at reset)."""
        u = int(self.task_start[task])
        if u >= self.num_states:
            return 0.0
        return float(self.q_cells[cell, u].max())

    def grow_cells(self, size: int) -> None:
        """Make room for ``size`` observation rows; new rows start at :attr:`q_init`.

        >>> from ltlaux.learning.states import TaskStates
        >>> bank = PolicyBank.from_states(TaskStates.from_tasks(["F a"]), num_cells=1, num_actions=2, q_init=0.5)
        >>> bank.grow_cells(3); bank.q_cells[:, 0].tolist()
        [[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]]
        """
        extra = int(size) - self.num_cells
        if extra > 0:
            pad = np.full((extra, self.num_states, self.num_actions), self.q_init, dtype=np.float64)
            self.q_cells = np.ascontiguousarray(np.concatenate([self.q_cells, pad]))

    def _grow(self, new_states: list[tuple[int, int]], new_cols: list[int]) -> None:
        """The state space grows (a new letter or start label); new states' tables start at :attr:`q_init`."""
        before = self.num_states
        super()._grow(new_states, new_cols)
        extra = self.num_states - before
        if extra > 0:
            pad = np.full((self.num_cells, extra, self.num_actions), self.q_init, dtype=np.float64)
            self.q_cells = np.ascontiguousarray(np.concatenate([self.q_cells, pad], axis=1))


def build_bank(
    dfas: Sequence[Any],
    tasks: Sequence[str],
    letters: Sequence[frozenset[str]],
    *,
    start_letter: int,
    num_cells: int,
    num_actions: int,
    q_init: float = 0.0,
) -> PolicyBank:
    """The bank of the states reachable from each task's start (:func:`~ltlaux.learning.states.build_states`).

    ``dfas[i]`` is the automaton of ``tasks[i]`` (target first); ``start_letter`` is the
    index in ``letters`` of the start cell's label. The Q tables start at ``q_init``.
    Here the start cell's label already satisfies ``F b``, so that task starts in
    :attr:`~ltlaux.learning.states.TaskStates.accept_id`:

    >>> from automata import compile_dfa
    >>> tasks = ["F(a & F b)", "F b"]
    >>> letters = (frozenset(), frozenset({"a"}), frozenset({"b"}))
    >>> bank = build_bank([compile_dfa(t) for t in tasks], tasks, letters, start_letter=2,
    ...                   num_cells=3, num_actions=4, q_init=1.0)
    >>> bank.residuals, bank.task_start.tolist(), bank.accept_id, float(bank.q_cells.min())
    (('F(a & Fb)', 'Fb'), [0, 2], 2, 1.0)
    """
    states = build_states(dfas, tasks, letters, start_letter=start_letter)
    return PolicyBank.from_states(states, num_cells=num_cells, num_actions=num_actions, q_init=q_init)
