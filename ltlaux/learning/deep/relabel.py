"""Counterfactual relabelling: one real transition, every automaton state of every task.

The tasks' non-terminal automaton states are merged into one index space ``0..U-1``
(:class:`StateSpace`): states of different tasks whose residual formulas are equal
(``dfa.residual_key``) are one state, as in the tabular policy bank, so the task a
state belongs to is implied by the state. Two more ids stand for the end of a task:
``U`` (accepting) and ``U + 1`` (dead).

The letters (sets of propositions) an environment produces are not known in advance:
a column of the tables is built the first time a letter is seen
(:meth:`StateSpace.column`). For a real transition whose new state has letter ``l``,
the relabelled transitions of every state ``u`` are, vectorised over ``u``:

``u' = delta[u, l]``, ``reward = 1 if u' == U else 0``, ``done = u' >= U``

which is :meth:`automata.RewardMachine.tables` (first entry into acceptance gives 1,
accepting and dead states end the task), in the merged index space.

>>> space = StateSpace.from_tasks(["F(a & F b)", "F b"])
>>> space.residuals, space.num_states
(('F(a & Fb)', 'Fb'), 2)
>>> col = space.column(frozenset({"b"}))
>>> next_u, reward, done = relabel(space, np.array([col]))
>>> next_u[:, 0].tolist(), reward[:, 0].tolist(), done[:, 0].tolist()
([0, 2], [0.0, 1.0], [False, True])
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError

__all__ = ["StateSpace", "relabel", "relabel_reference"]


def _formula(task: Any) -> Any:
    if hasattr(task, "table") and hasattr(task, "residual_key"):
        return task
    if hasattr(task, "formula"):
        task = task.formula
    if isinstance(task, str):
        import automata

        task = automata.parse(task)
    return task


def _compile(formula: Any) -> Any:
    if hasattr(formula, "table") and hasattr(formula, "residual_key"):
        return formula
    import automata

    return automata.compile_dfa(formula)


@dataclass
class StateSpace:
    """The union of every task's non-terminal automaton states, with lazily built letter columns.

    - ``tasks``: the task formulas as text (target first);
    - ``dfas``: their automata;
    - ``keys`` / ``residuals``: residual key and residual formula of each merged state;
    - ``task_states``: for each task, ``int32 (Q_t,)``, the merged id of each of its DFA
      states (``U`` accepting, ``U + 1`` dead);
    - ``letters``: the letters seen so far, in column order;
    - ``delta``: ``int32 (U, L)`` over those letters (grown as letters appear).

    >>> space = StateSpace.from_tasks(["F a", "F(b & F a)"])
    >>> space.num_states, space.accept_id, space.dead_id, space.residuals
    (2, 2, 3, ('Fa', 'F(b & Fa)'))
    >>> space.task_states[1].tolist()        # F(b & F a): its second state is F a, shared
    [1, 0, 2]
    >>> space.start_states(frozenset({"a"})).tolist()   # a start label that satisfies F a
    [2, 1]
    """

    tasks: tuple[str, ...]
    dfas: tuple[Any, ...]
    keys: tuple[str, ...]
    residuals: tuple[str, ...]
    task_states: tuple[np.ndarray, ...]
    representative: tuple[tuple[int, int], ...]
    letters: list[frozenset[str]] = field(default_factory=list)
    delta: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int32))
    _columns: dict[frozenset[str], int] = field(default_factory=dict, repr=False)

    @classmethod
    def from_tasks(cls, tasks: Sequence[Any], letters: Iterable[Iterable[str]] = ()) -> StateSpace:
        """Merge the non-terminal states of every task's DFA by residual key.

        ``tasks``: formulas (Spot formulas, strings, objects with ``.formula``) or
        compiled DFAs, target first. ``letters`` pre-builds columns (optional).

        >>> StateSpace.from_tasks(["F a"], letters=[(), ("a",)]).delta.tolist()
        [[0, 1]]
        >>> StateSpace.from_tasks([])
        Traceback (most recent call last):
        ...
        ltlaux.errors.ConfigError: expected at least one task, got none
        """
        tasks = list(tasks)
        if not tasks:
            raise ConfigError("expected at least one task, got none")
        formulas = [_formula(t) for t in tasks]
        dfas = tuple(_compile(f) for f in formulas)
        names = tuple(str(f) for f in formulas)
        keys: list[str] = []
        residuals: list[str] = []
        rep: list[tuple[int, int]] = []
        index: dict[str, int] = {}
        raw: list[list[int]] = []
        for t, d in enumerate(dfas):
            accepting = np.asarray(d.accepting, dtype=bool)
            dead = np.asarray(d.dead, dtype=bool)
            ids = []
            for q in range(len(accepting)):
                if accepting[q]:
                    ids.append(-1)
                elif dead[q]:
                    ids.append(-2)
                else:
                    key = str(d.residual_key(q))
                    if key not in index:
                        index[key] = len(keys)
                        keys.append(key)
                        residuals.append(str(d.residual(q)))
                        rep.append((t, q))
                    ids.append(index[key])
            raw.append(ids)
        n = len(keys)
        task_states = tuple(
            np.array([n if i == -1 else n + 1 if i == -2 else i for i in ids], dtype=np.int32) for ids in raw
        )
        space = cls(tasks=names, dfas=dfas, keys=tuple(keys), residuals=tuple(residuals),
                    task_states=task_states, representative=tuple(rep),
                    delta=np.zeros((n, 0), dtype=np.int32))
        for letter in letters:
            space.column(frozenset(letter))
        return space

    @property
    def num_states(self) -> int:
        """``U``, the number of merged non-terminal states."""
        return len(self.keys)

    @property
    def num_tasks(self) -> int:
        """Number of tasks (target first)."""
        return len(self.tasks)

    @property
    def accept_id(self) -> int:
        """The id of every accepting state (``U``)."""
        return len(self.keys)

    @property
    def dead_id(self) -> int:
        """The id of every dead state (``U + 1``)."""
        return len(self.keys) + 1

    def column(self, letter: frozenset[str]) -> int:
        """The column of ``letter`` in :attr:`delta`, built on first sight.

        >>> space = StateSpace.from_tasks(["F a"])
        >>> space.column(frozenset({"a"})), space.column(frozenset()), space.column(frozenset({"a"}))
        (0, 1, 0)
        """
        col = self._columns.get(letter)
        if col is not None:
            return col
        n = self.num_states
        new = np.empty((n, 1), dtype=np.int32)
        for u, (t, q) in enumerate(self.representative):
            q2 = int(self.dfas[t].table([letter])[q, 0])
            new[u, 0] = self.task_states[t][q2]
        self.delta = np.ascontiguousarray(np.concatenate([self.delta, new], axis=1))
        col = len(self.letters)
        self.letters.append(letter)
        self._columns[letter] = col
        return col

    def start_states(self, letter: frozenset[str]) -> np.ndarray:
        """Each task's merged state after reading the first letter of a trace (``int32 (T,)``).

        >>> StateSpace.from_tasks(["F a", "G !a"]).start_states(frozenset()).tolist()
        [0, 1]
        """
        out = np.empty(self.num_tasks, dtype=np.int32)
        for t, d in enumerate(self.dfas):
            q = int(d.table([letter])[int(d.initial), 0])
            out[t] = self.task_states[t][q]
        return out


def relabel(space: StateSpace, columns: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Relabel transitions with letter columns ``columns`` (``(N,)``) for every state.

    Returns ``(next_state int32 (U, N), reward float32 (U, N), done bool (U, N))``: row
    ``u`` is the transition as the task in state ``u`` sees it.

    >>> space = StateSpace.from_tasks(["F(a & F b)"], letters=[(), ("a",), ("b",)])
    >>> next_u, reward, done = relabel(space, np.array([0, 1, 2]))
    >>> next_u.tolist(), reward.tolist()
    ([[0, 1, 0], [1, 1, 2]], [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    """
    next_u = space.delta[:, np.asarray(columns, dtype=np.int64)]
    reward = (next_u == space.accept_id).astype(np.float32)
    done = next_u >= space.accept_id
    return next_u, reward, done


def relabel_reference(space: StateSpace, letters: Sequence[frozenset[str]]) -> list[list[tuple[int, int, float, bool]]]:
    """The relabelled transitions in plain Python, from each task's reward machine.

    For every letter, one ``(u, u', reward, done)`` tuple for every non-terminal DFA
    state ``q`` of every task ``t`` (``u`` its merged id, ``u'`` the merged id of the
    next state), computed with :meth:`automata.RewardMachine.step` (no tables): the
    reference :func:`relabel` is tested against.

    >>> space = StateSpace.from_tasks(["F a"])
    >>> relabel_reference(space, [frozenset({"a"})])
    [[(0, 1, 1.0, True)]]
    """
    from automata import reward_machine

    out: list[list[tuple[int, int, float, bool]]] = []
    rms = [reward_machine(d) for d in space.dfas]
    for letter in letters:
        rows = []
        for t, rm in enumerate(rms):
            for q in range(rm.num_states):
                if bool(rm.terminal[q]) or int(space.task_states[t][q]) >= space.num_states:
                    continue
                q2, r, done = rm.step(q, letter)
                rows.append((int(space.task_states[t][q]), int(space.task_states[t][q2]), float(r), bool(done)))
        out.append(rows)
    return out
