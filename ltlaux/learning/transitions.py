"""Reading one automaton: its transitions, rewards and ends over letters, and the keys of its states.

A task's automaton is a DFA (``table``, ``accepting``, ``dead``, ``residual_key``) or a
reward machine (``tables(letters)``, rewards per transition; ``state_key`` for sharing):
:mod:`ltlaux.learning.tasks`. These functions read either the same way, for the merged
state space (:mod:`ltlaux.learning.states`).

>>> from automata import compile_dfa
>>> delta, reward, done = transition_tables(compile_dfa("F a"), [frozenset(), frozenset({"a"})])
>>> reward.tolist()
[[0.0, 1.0], [1.0, 1.0]]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ltlaux.learning.tasks import is_reward_machine

__all__ = ["accepting_state", "num_automaton_states", "residual_text", "state_key_of", "terminal_states",
           "transition_tables"]


def transition_tables(automaton: Any, letters: Sequence[frozenset[str]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(delta int64, reward float64, done bool)``, each ``(Q, L)``, of a DFA or a reward machine.

    A DFA's reward is 1 on entering an accepting state, and a transition is done when it
    enters an accepting or a dead state (``docs/semantics.md``); a reward machine's
    ``tables`` are used as they are.

    >>> from automata import compile_dfa
    >>> delta, reward, done = transition_tables(compile_dfa("F a"), (frozenset(), frozenset({"a"})))
    >>> delta.tolist(), reward.tolist(), done.tolist()
    ([[0, 1], [1, 1]], [[0.0, 1.0], [1.0, 1.0]], [[False, True], [True, True]])
    """
    if is_reward_machine(automaton):
        delta, reward, done = automaton.tables(letters)
        return (np.asarray(delta, dtype=np.int64), np.asarray(reward, dtype=np.float64), np.asarray(done, dtype=bool))
    delta = np.asarray(automaton.table(letters), dtype=np.int64)
    accepting = np.asarray(automaton.accepting, dtype=bool)
    ends = accepting | np.asarray(automaton.dead, dtype=bool)
    return delta, accepting[delta].astype(np.float64), ends[delta]


def state_key_of(automaton: Any, task: int, q: int) -> str:
    """The key of state ``q`` of task ``task``'s automaton: a DFA's residual key, a
    reward machine's ``"rm:" + str(state_key(q))`` (never shared without ``state_key``).

    >>> from automata import compile_dfa
    >>> state_key_of(compile_dfa("F a"), 0, 0) == compile_dfa("F a").residual_key(0)
    True
    """
    if hasattr(automaton, "residual_key"):
        return str(automaton.residual_key(q))
    if hasattr(automaton, "state_key"):
        return f"rm:{automaton.state_key(q)}"
    return f"rm:task{task}:q{q}"


def residual_text(automaton: Any, q: int, key: str) -> str:
    """The residual formula of state ``q`` as text (a reward machine's: its key).

    >>> from automata import compile_dfa
    >>> residual_text(compile_dfa("F(a & F b)"), 0, "k")
    'F(a & Fb)'
    """
    if hasattr(automaton, "residual"):
        return str(automaton.residual(q))
    return key


def num_automaton_states(automaton: Any) -> int:
    """How many states an automaton has (a DFA's sink included).

    >>> from automata import compile_dfa, reward_machine
    >>> num_automaton_states(compile_dfa("F a")), num_automaton_states(reward_machine("F a"))
    (2, 2)
    """
    if hasattr(automaton, "num_states"):
        return int(automaton.num_states)
    if hasattr(automaton, "accepting"):
        return len(np.asarray(automaton.accepting))
    return int(np.asarray(automaton.tables([frozenset()])[0]).shape[0])


def accepting_state(automaton: Any, q: int) -> bool:
    """Whether state ``q`` of a DFA accepts (``False`` for automata that do not say).

    >>> from automata import compile_dfa
    >>> accepting_state(compile_dfa("F a"), 1), accepting_state(compile_dfa("F a"), 0)
    (True, False)
    """
    accepting = getattr(automaton, "accepting", None)
    return bool(np.asarray(accepting)[q]) if accepting is not None else False


def terminal_states(automaton: Any, tables: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    """States that are accepting or dead (DFA), or terminal (a reward machine's ``terminal``).

    >>> from automata import compile_dfa
    >>> dfa = compile_dfa("!a U b")
    >>> terminal_states(dfa, transition_tables(dfa, [frozenset()])).tolist()
    [False, True, True]
    """
    if hasattr(automaton, "accepting") and hasattr(automaton, "dead"):
        return np.asarray(automaton.accepting, dtype=bool) | np.asarray(automaton.dead, dtype=bool)
    terminal = getattr(automaton, "terminal", None)
    if terminal is not None:
        return np.asarray(terminal, dtype=bool)
    return np.zeros(num_automaton_states(automaton), dtype=bool)
