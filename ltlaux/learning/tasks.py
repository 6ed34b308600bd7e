"""Tasks in, automata out: formulas, strings, generated tasks or hand-written automata.

A task is a Spot formula, a string (parsed by :func:`automata.parse`), an object with a
``.formula`` attribute (such as a generated auxiliary task), or an automaton already:
a DFA (``table``, ``residual_key``, ``accepting``, ``dead``: :class:`DfaLike`) or a
reward machine (``tables(letters) -> (delta, reward, done)``: :class:`RewardMachineLike`).

>>> task_formula("F goal")
spot.formula("Fgoal")
>>> automaton_of(task_formula("F goal")).num_states
2
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from automata.construct import reaches_rejecting

__all__ = [
    "DfaLike",
    "EarlyAcceptanceWarning",
    "RewardMachineLike",
    "automaton_of",
    "early_acceptance",
    "is_reward_machine",
    "task_formula",
    "warn_early_acceptance",
]


class DfaLike(Protocol):
    """What the bank needs from an automaton (``automata.compile_dfa`` returns one).

    >>> from automata import compile_dfa
    >>> dfa = compile_dfa("F a")
    >>> dfa.initial, dfa.accepting.tolist(), dfa.dead.tolist()
    (0, [False, True], [False, False])
    >>> dfa.table([frozenset(), frozenset({"a"})]).tolist(), dfa.residual(dfa.initial)
    ([[0, 1], [1, 1]], spot.formula("Fa"))
    """

    initial: int

    @property
    def accepting(self) -> np.ndarray: ...

    @property
    def dead(self) -> np.ndarray: ...

    def table(self, letters: Sequence[Any]) -> np.ndarray: ...

    def residual_key(self, q: int) -> str: ...

    def residual(self, q: int) -> Any: ...


class RewardMachineLike(Protocol):
    """A reward machine: per-transition rewards and ends (``automata.RewardMachine`` is one).

    ``tables(letters)`` gives ``delta int (Q, L)``, ``reward float (Q, L)`` and
    ``done bool (Q, L)``; ``state_key(q)`` (optional) a hashable key under which states
    of different tasks share one Q table (without it, states are never shared).

    >>> import automata
    >>> is_reward_machine(automata.reward_machine("F a")), is_reward_machine(automata.compile_dfa("F a"))
    (True, False)
    """

    initial: int

    def tables(self, letters: Sequence[Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


def is_reward_machine(automaton: Any) -> bool:
    """Whether ``automaton`` gives reward tables (a reward machine) rather than a DFA table.

    >>> import automata
    >>> is_reward_machine(automata.reward_machine("F a"))
    True
    """
    return hasattr(automaton, "tables") and not hasattr(automaton, "table")


def task_formula(task: Any) -> Any:
    """A task as a formula (or automaton): a Spot formula, a string (parsed by
    :func:`automata.parse`), or an object with a ``.formula`` attribute.

    >>> task_formula("F goal & F key")
    spot.formula("Fgoal & Fkey")
    """
    if hasattr(task, "formula"):
        return task.formula
    if isinstance(task, str):
        import automata

        return automata.parse(task)
    return task


def automaton_of(formula: Any) -> Any:
    """The automaton of a task: ``formula`` itself if it is one already, else its DFA.

    >>> automaton_of("F a").accepting.tolist()
    [False, True]
    """
    if hasattr(formula, "table") and hasattr(formula, "residual_key"):
        return formula
    if is_reward_machine(formula):
        return formula
    import automata

    return automata.compile_dfa(formula)


def task_propositions(automaton: Any) -> tuple[str, ...] | None:
    """The propositions an automaton reads, if it says (``None`` if unknown).

    >>> task_propositions(automaton_of("F(a & F b)"))
    ('a', 'b')
    """
    for holder in (automaton, getattr(automaton, "dfa", None)):
        props = getattr(holder, "propositions", None)
        if props is not None and not callable(props):
            return tuple(sorted(str(p) for p in props))
    return None


class EarlyAcceptanceWarning(UserWarning):
    """A task's acceptance can be left, but the learner ends the task at its first acceptance.

    Emitted by :func:`ltlaux.learning.train` / :meth:`Trainer.create` once per such
    task (see :func:`early_acceptance`): with a weak next or a ``G`` obligation the trace
    satisfies the formula early and a later letter falsifies it again; the learner learns
    "reach the first acceptance", which is a different task. Use the strong next ``X[!]``
    to require the next step.

    >>> import warnings
    >>> from ltlaux.learning import train
    >>> from ltlaux.envs.examples import line_world
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = train(line_world(3), "F goal", ["F goal & G !sofa", "F(goal & X[!] goal)"], steps=10)
    >>> [str(w.message) for w in caught if w.category is EarlyAcceptanceWarning]  # doctest: +NORMALIZE_WHITESPACE
    []
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = train(line_world(3), "F goal", ["F(goal & X goal)"], steps=10)
    >>> print(caught[0].message)
    auxiliary task 1 F(goal & X goal) can be falsified after it is first satisfied (an accepting state that is not a sink: a weak X or a G obligation); the learner ends the task at its first acceptance, so it learns only to reach that point (use X[!] for a required next step)
    """


def warn_early_acceptance(dfas: list[Any], formulas: list[Any], letters: Any, start_letter: int,
                          stacklevel: int = 4) -> None:
    """Emit one :class:`EarlyAcceptanceWarning` per DFA whose first acceptance can be left.

    >>> import warnings, automata
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warn_early_acceptance([automata.compile_dfa("F a & G !b")], ["F a & G !b"],
    ...                           [frozenset(), frozenset({"a"}), frozenset({"b"})], 0)
    >>> [w.category.__name__ for w in caught]
    ['EarlyAcceptanceWarning']
    """
    for t, dfa in enumerate(dfas):
        if is_reward_machine(dfa):
            continue
        if early_acceptance(dfa, letters, start_letter):
            name = "target task" if t == 0 else f"auxiliary task {t}"
            import automata

            text = automata.to_text(formulas[t])       # F stove, as the docs write it (not Spot's Fstove)
            warnings.warn(
                f"{name} {text} can be falsified after it is first satisfied (an accepting state that is "
                "not a sink: a weak X or a G obligation); the learner ends the task at its first acceptance, so it "
                "learns only to reach that point (use X[!] for a required next step)",
                EarlyAcceptanceWarning,
                stacklevel=stacklevel,
            )


def early_acceptance(dfa: DfaLike, letters: Sequence[frozenset[str]], start_letter: int) -> tuple[int, ...]:
    """The accepting states where the learner ends the task although it can be left.

    The learner (and its evaluation) ends a task at its *first* accepting state. That
    is exact when every accepting state reached first is a sink of acceptance (every
    continuation stays accepting). It is not for formulas whose acceptance can be left,
    such as a weak next (``F(a & X b)`` accepts right after ``a``: the trace may end
    there) or a ``G`` obligation (``F a & G !b`` accepts after ``a`` and is falsified
    by a later ``b``): for the learner these tasks are over at the first acceptance.

    Returns the DFA states, reachable from the start state (after ``start_letter``)
    through non-terminal states only, that are accepting and from which a non-accepting
    state is reachable over ``letters`` (the environment's letters: a letter that never
    occurs cannot falsify anything). Empty means the learner's task is the formula.

    >>> from automata import compile_dfa
    >>> letters = (frozenset(), frozenset({"a"}), frozenset({"b"}))
    >>> early_acceptance(compile_dfa("F(a & F b)"), letters, 0)
    ()
    >>> len(early_acceptance(compile_dfa("F(a & X b)"), letters, 0)), len(early_acceptance(compile_dfa("F(a & X[!] b)"), letters, 0))
    (1, 0)
    >>> len(early_acceptance(compile_dfa("F a & G !b"), letters, 0))
    1
    """
    table = np.asarray(dfa.table(tuple(frozenset(l) for l in letters)), dtype=np.int64)
    accepting = np.asarray(dfa.accepting, dtype=bool)
    dead = np.asarray(dfa.dead, dtype=bool)
    q0 = int(table[int(dfa.initial), start_letter])
    seen, frontier, first = {q0}, [q0], []
    while frontier:
        q = frontier.pop()
        if accepting[q]:
            first.append(q)
            continue
        if dead[q]:
            continue
        for q2 in table[q].tolist():
            if q2 not in seen:
                seen.add(q2)
                frontier.append(q2)
    leaves = reaches_rejecting(table, accepting)  # the computation DFA.nonsink_accepting uses
    return tuple(q for q in sorted(first) if leaves[q])
