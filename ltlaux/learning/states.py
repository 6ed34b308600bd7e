"""The merged automaton state space of every task, with each transition's reward and end.

Both learners learn one value per *automaton state* (a Q table per state for the tabular
learner, an embedding per state for the deep one), and this module builds that index
space once for both. The non-terminal states of every task's automaton (a DFA, or a
reward machine) are merged by key: two states, of one task or of different tasks, whose
residual formulas are equivalent (equal ``dfa.residual_key``) are *one* state, LPOPL's
sharing of subtask policies. Terminal states carry no value: every accepting state is
the single id ``U`` (:attr:`TaskStates.accept_id`) and every dead state ``U + 1``
(:attr:`TaskStates.dead_id`), where ``U`` is the number of non-terminal states.

Over the environment's letters (sets of propositions), ``delta[u, l]`` is the successor
of state ``u`` on letter ``l`` and ``reward[u, l]`` the reward of that transition: for a
DFA 1 on entering acceptance and 0 otherwise, for a reward machine its own
(``docs/semantics.md``). A transition is done when it enters an accepting or dead id.

Two closures: **reachable** (the tabular learner's), the states reachable from each
task's start (the automaton state after the start label) over the letters given; and
**every state** (``every_state=True``; the deep learner's, Stable-Baselines3's), so that
the space never grows. Letters shown later are added by :meth:`TaskStates.column`, a
start label that varies by :meth:`TaskStates.start_states` (:mod:`ltlaux.learning.growth`);
existing ids never change.

>>> from automata import compile_dfa
>>> tasks = ["F(a & F b)", "F b"]
>>> letters = (frozenset(), frozenset({"a"}), frozenset({"b"}))
>>> s = build_states([compile_dfa(t) for t in tasks], tasks, letters, start_letter=0)
>>> s.residuals, s.task_start.tolist(), s.task_states
(('F(a & Fb)', 'Fb'), [0, 1], ((0, 1), (1,)))
>>> s.delta.tolist(), s.reward.tolist()       # 2 = accept_id
([[0, 1, 0], [1, 1, 2]], [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
>>> s.sharing(), s.accept_id, s.dead_id
({'per_task_total': 3, 'distinct': 2, 'shared': 1}, 2, 3)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError
from ltlaux.learning.growth import grow, representatives
from ltlaux.learning.tasks import automaton_of, task_formula
from ltlaux.learning.transitions import (
    accepting_state,
    num_automaton_states,
    residual_text,
    state_key_of,
    terminal_states,
    transition_tables,
)

__all__ = ["TaskStates", "build_states"]

_ACCEPT, _DEAD = -1, -2


@dataclass(eq=False)
class TaskStates:
    """The shared automaton-state space of all tasks (see the module docstring).

    Attributes:

    - ``keys``: key of each non-terminal state (length ``U``; residual keys for DFAs);
    - ``residuals``: the residual formula of each state, as text (what is left to do);
    - ``letters``: the letters seen so far, the columns of ``delta`` and ``reward``;
    - ``delta``: ``int32 (U, L)`` successors (``U`` = accept, ``U + 1`` = dead);
    - ``reward``: ``float64 (U, L)`` the reward of each transition;
    - ``tasks``: the task formulas as text, target first;
    - ``task_start``: ``int32 (T,)`` each task's state after the first start label;
    - ``task_states``: the states reachable by each task (for the sharing statistics).

    >>> from automata import compile_dfa
    >>> s = TaskStates.from_tasks(["F a", "F(b & F a)"])      # every state, no letter yet
    >>> s.num_states, s.residuals, s.delta.shape
    (2, ('Fa', 'F(b & Fa)'), (2, 0))
    >>> s.column(frozenset({"b"})), s.delta.tolist(), s.start_states(frozenset({"a"})).tolist()
    (0, [[0], [0]], [2, 1])
    """

    keys: tuple[str, ...]
    residuals: tuple[str, ...]
    letters: tuple[frozenset[str], ...]
    delta: np.ndarray
    tasks: tuple[str, ...]
    task_start: np.ndarray
    task_states: tuple[tuple[int, ...], ...]
    reward: np.ndarray | None = None
    #: the automata (target first), to add letters and states; ``None`` when rebuilt from a
    #: file without them (no letter can then be added)
    automata: tuple[Any, ...] | None = field(default=None, repr=False, compare=False)
    every_state: bool = field(default=False, repr=False)
    #: increases whenever a column or a state is added (learners re-read the tables then)
    version: int = field(default=0, repr=False, compare=False)
    _index: dict[str, int] = field(default_factory=dict, repr=False, compare=False)
    _columns: dict[frozenset[str], int] = field(default_factory=dict, repr=False, compare=False)
    _representative: list[tuple[int, int]] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.keys = tuple(self.keys)
        self.residuals = tuple(self.residuals)
        self.letters = tuple(frozenset(letter) for letter in self.letters)
        self.delta = np.ascontiguousarray(self.delta, dtype=np.int32).reshape(len(self.keys), len(self.letters))
        self._index = {k: i for i, k in enumerate(self.keys)}
        self._columns = {letter: i for i, letter in enumerate(self.letters)}
        if self.reward is None:
            self.reward = (self.delta == len(self.keys)).astype(np.float64)
        self.reward = np.ascontiguousarray(self.reward, dtype=np.float64).reshape(self.delta.shape)
        self.task_start = np.asarray(self.task_start, dtype=np.int32)

    @classmethod
    def from_tasks(cls, tasks: Sequence[Any], letters: Sequence[Any] = ()) -> TaskStates:
        """Every non-terminal state of every task's automaton, over ``letters`` (columns added later).

        ``tasks``: formulas, strings, objects with ``.formula``, DFAs or reward machines,
        target first. ``task_start`` is each task's state after the first letter, or its
        initial state when there is no letter yet (:meth:`start_states` reads a start label).

        >>> TaskStates.from_tasks(["F a"], letters=[(), ("a",)]).delta.tolist()
        [[0, 1]]
        >>> TaskStates.from_tasks([])
        Traceback (most recent call last):
        ...
        ltlaux.errors.ConfigError: expected at least one task, got none
        """
        tasks = list(tasks)
        if not tasks:
            raise ConfigError("expected at least one task, got none")
        formulas = [task_formula(t) for t in tasks]
        automata = [automaton_of(f) for f in formulas]
        letters = list(dict.fromkeys(frozenset(letter) for letter in letters))
        return build_states(automata, [str(f) for f in formulas], letters, start_letter=0 if letters else None,
                            every_state=True)

    # -- sizes and ids --------------------------------------------------------------------

    @property
    def num_states(self) -> int:
        """``U``, the number of non-terminal states."""
        return len(self.keys)

    @property
    def num_tasks(self) -> int:
        """``T``, the number of tasks (target first)."""
        return len(self.tasks)

    @property
    def accept_id(self) -> int:
        """The id every accepting state maps to (``U``)."""
        return len(self.keys)

    @property
    def dead_id(self) -> int:
        """The id every dead state maps to (``U + 1``)."""
        return len(self.keys) + 1

    @property
    def accepting(self) -> np.ndarray:
        """``bool (U + 2,)``: which ids are accepting (only :attr:`accept_id`)."""
        flags = np.zeros(self.num_states + 2, dtype=bool)
        flags[self.accept_id] = True
        return flags

    @property
    def dead(self) -> np.ndarray:
        """``bool (U + 2,)``: which ids are dead (only :attr:`dead_id`)."""
        flags = np.zeros(self.num_states + 2, dtype=bool)
        flags[self.dead_id] = True
        return flags

    @property
    def zero_one_rewards(self) -> bool:
        """Whether every reward is 1 on entering acceptance and 0 otherwise (``docs/semantics.md``)."""
        return bool(np.array_equal(self.reward, (np.asarray(self.delta) == self.accept_id).astype(np.float64)))

    def state_of(self, key: str) -> int | None:
        """The id of a state key, or ``None`` if no task reaches it."""
        return self._index.get(key)

    def sharing(self) -> dict[str, int]:
        """Counts: states summed over tasks, distinct states, and states reached by two or more tasks."""
        per_task = sum(len(s) for s in self.task_states)
        users = np.zeros(self.num_states, dtype=np.int64)
        for states in self.task_states:
            users[list(states)] += 1
        return {"per_task_total": per_task, "distinct": self.num_states, "shared": int((users >= 2).sum())}

    def relabel(self, columns: np.ndarray, states: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every state's view of transitions into letters ``columns`` (``(N,)``): the
        counterfactual rows ``(next_state int32, reward float64, done bool)``, each
        ``(U, N)`` (or ``(N,)`` for the given ``states``, one per transition).

        >>> from automata import compile_dfa
        >>> s = build_states([compile_dfa("F(a & F b)")], ["F(a & F b)"], [frozenset(), frozenset({"a"}), frozenset({"b"})],
        ...                  start_letter=0)
        >>> nxt, reward, done = s.relabel(np.array([0, 1, 2]))
        >>> nxt.tolist(), reward.tolist(), done.tolist()
        ([[0, 1, 0], [1, 1, 2]], [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]], [[False, False, False], [False, False, True]])
        """
        columns = np.asarray(columns, dtype=np.int64)
        if states is None:
            nxt, reward = self.delta[:, columns], self.reward[:, columns]
        else:
            states = np.asarray(states, dtype=np.int64)
            nxt, reward = self.delta[states, columns], self.reward[states, columns]
        return nxt, reward, nxt >= self.num_states

    # -- growth ---------------------------------------------------------------------------

    def column(self, letter: frozenset[str]) -> int:
        """The column of ``letter``, added on first sight (with, for the reachable
        closure, the states only it reaches, appended).

        >>> s = TaskStates.from_tasks(["F a"])
        >>> s.column(frozenset({"a"})), s.column(frozenset()), s.column(frozenset({"a"}))
        (0, 1, 0)
        """
        col = self._columns.get(letter)
        if col is None:
            col = self._add_letters([frozenset(letter)])[0]
        return col

    def start_states(self, letter: frozenset[str]) -> np.ndarray:
        """Each task's id after reading ``letter`` as the first letter of a trace (``int32 (T,)``).

        A start label never seen before adds its column, and the states it leads to.

        >>> s = TaskStates.from_tasks(["F a", "G !a"])        # one state, F a; accept 1, dead 2
        >>> s.start_states(frozenset()).tolist(), s.start_states(frozenset({"a"})).tolist()
        ([0, 1], [1, 2])
        """
        col = self.column(frozenset(letter))
        out = np.empty(self.num_tasks, dtype=np.int32)
        for t, automaton in enumerate(self._automata()):
            code = self._classify(t, int(automaton.initial), col)
            out[t] = self.accept_id if code == _ACCEPT else self.dead_id if code == _DEAD else self._ensure(t, code)
        return out

    def _automata(self) -> tuple[Any, ...]:
        if self.automata is None:
            raise ConfigError("expected the tasks' automata to add a letter or a start state, got a state space "
                              "restored without them")
        return self.automata

    def _tables_for(self, t: int, letters: Sequence[frozenset[str]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return transition_tables(self._automata()[t], letters)

    def _classify(self, t: int, q: int, col: int) -> int:
        delta, reward, done = self._tables_for(t, [self.letters[col]])
        if bool(done[q, 0]):
            return _ACCEPT if reward[q, 0] > 0 else _DEAD
        return int(delta[q, 0])

    def _reps(self) -> list[tuple[int, int]]:
        """The (task, automaton state) standing for each id (:func:`ltlaux.learning.growth.representatives`)."""
        return representatives(self)

    def _ensure(self, t: int, q: int) -> int:
        """The id of automaton state ``q`` of task ``t``, adding it (and what it reaches) if new."""
        key = state_key_of(self._automata()[t], t, q)
        u = self._index.get(key)
        if u is None:
            self._grow([(t, q)], [])
            u = self._index[key]
        return u

    def _add_letters(self, letters: list[frozenset[str]]) -> list[int]:
        cols = []
        for letter in letters:
            if letter not in self._columns:
                self._columns[letter] = len(self.letters)
                self.letters = (*self.letters, letter)
            cols.append(self._columns[letter])
        self._grow([], cols)
        return cols

    def _grow(self, new_states: list[tuple[int, int]], new_cols: list[int]) -> None:
        """Add the columns ``new_cols`` to the existing states, and the states ``new_states``
        with everything they reach, appended (:func:`ltlaux.learning.growth.grow`)."""
        grow(self, new_states, new_cols)


def build_states(
    automata: Sequence[Any],
    tasks: Sequence[str],
    letters: Sequence[frozenset[str]],
    *,
    start_letter: int | None,
    every_state: bool = False,
) -> TaskStates:
    """Merge the non-terminal states of every automaton by key (see the module docstring).

    ``automata[i]`` is the automaton of ``tasks[i]`` (target first); ``start_letter`` is
    the index in ``letters`` of the start label (``None``: the trace has not started, the
    tasks are in their initial states). With ``every_state`` every non-terminal
    state of every automaton is a state, reachable or not. Here the start label
    already satisfies ``F b``, so that task starts in :attr:`TaskStates.accept_id`:

    >>> from automata import compile_dfa
    >>> tasks = ["F(a & F b)", "F b"]
    >>> letters = (frozenset(), frozenset({"a"}), frozenset({"b"}))
    >>> s = build_states([compile_dfa(t) for t in tasks], tasks, letters, start_letter=2)
    >>> s.residuals, s.task_start.tolist(), s.accept_id
    (('F(a & Fb)', 'Fb'), [0, 2], 2)
    """
    letters = tuple(frozenset(letter) for letter in letters)
    num_letters = len(letters)
    keys: list[str] = []
    residuals: list[str] = []
    index: dict[str, int] = {}
    representative: list[tuple[int, int]] = []   # (task, automaton state) of each id
    task_start: list[int] = []
    task_states: list[tuple[int, ...]] = []
    tables = [transition_tables(a, letters) for a in automata]
    key_cache: dict[tuple[int, int], str] = {}

    def key_of(t: int, qd: int) -> str:
        if (t, qd) not in key_cache:
            key_cache[(t, qd)] = state_key_of(automata[t], t, qd)
        return key_cache[(t, qd)]

    def classify(t: int, qd: int, l: int) -> int:
        """The automaton state after (qd, l), or _ACCEPT / _DEAD if the transition ends the task."""
        delta_t, reward_t, done_t = tables[t]
        if bool(done_t[qd, l]):
            return _ACCEPT if reward_t[qd, l] > 0 else _DEAD
        return int(delta_t[qd, l])

    def visit(t: int, roots: list[int], mine: list[int]) -> None:
        seen = set(roots)
        frontier = list(roots)
        while frontier:
            nxt: list[int] = []
            for qd in frontier:
                key = key_of(t, qd)
                if key not in index:
                    index[key] = len(keys)
                    keys.append(key)
                    residuals.append(residual_text(automata[t], qd, key))
                    representative.append((t, qd))
                mine.append(index[key])
                for l in range(num_letters):
                    q2 = classify(t, qd, l)
                    if q2 >= 0 and q2 not in seen:
                        seen.add(q2)
                        nxt.append(q2)
            frontier = nxt

    for t, automaton in enumerate(automata):
        if start_letter is None:                  # no letter read yet: the initial state itself
            start_code = int(automaton.initial)
            if terminal_states(automaton, tables[t])[start_code]:
                start_code = _ACCEPT if accepting_state(automaton, start_code) else _DEAD
        else:
            start_code = classify(t, int(automaton.initial), start_letter)
        mine: list[int] = []
        if start_code >= 0:
            visit(t, [start_code], mine)
        if every_state:
            terminal = terminal_states(automaton, tables[t])
            visit(t, [q for q in range(num_automaton_states(automaton)) if not terminal[q]], [])
        if start_code == _ACCEPT:
            task_start.append(-1)
        elif start_code == _DEAD:
            task_start.append(-2)
        else:
            task_start.append(index[key_of(t, start_code)])
        task_states.append(tuple(dict.fromkeys(mine)))

    n = len(keys)
    delta = np.empty((n, num_letters), dtype=np.int32)
    reward = np.empty((n, num_letters), dtype=np.float64)
    for u, (t, qd) in enumerate(representative):
        for l in range(num_letters):
            code = classify(t, qd, l)
            reward[u, l] = float(tables[t][1][qd, l])
            if code == _ACCEPT:
                delta[u, l] = n
            elif code == _DEAD:
                delta[u, l] = n + 1
            else:
                delta[u, l] = index[key_of(t, code)]
    starts = np.array([n if s == -1 else n + 1 if s == -2 else s for s in task_start], dtype=np.int32)
    return TaskStates(
        keys=tuple(keys), residuals=tuple(residuals), letters=letters, delta=delta, tasks=tuple(str(t) for t in tasks),
        task_start=starts, task_states=tuple(task_states), reward=reward, automata=tuple(automata),
        every_state=every_state, _representative=representative,
    )
