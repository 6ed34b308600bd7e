"""The reward-machine view of a task DFA (the semantics of docs/semantics.md).

Reward 1 on the step that first enters an accepting state, 0 otherwise; accepting and
dead states are terminal (the task is over). Terminal states are absorbing in this view:
stepping from one stays there with reward 0. The initial state is the state *before* the
first letter: an episode's trace is non-empty (it starts with the start label), so the
initial state is terminal only when it is dead, never because the empty trace would
satisfy the task (as for ``G !c``): such a task is rewarded on its first letter.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import spot

from automata.compiler import compile_dfa
from automata.dfa import DFA
from automata.errors import OptionError
from automata.progression import trace_letters


@dataclass(frozen=True)
class RewardMachine:
    """Reward machine of one task.

    >>> rm = reward_machine("F(a & F b)")
    >>> q = rm.initial
    >>> q, r, done = rm.step(q, {"a"}); (r, done)
    (0.0, False)
    >>> q, r, done = rm.step(q, {"b"}); (r, done)
    (1.0, True)
    """

    dfa: DFA
    terminal: np.ndarray = field(init=False, repr=False)
    _ends: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        ends = self.dfa.accepting | self.dfa.dead  # entering one of these ends the task
        ends.setflags(write=False)
        terminal = ends.copy()
        terminal[self.dfa.initial] = self.dfa.dead[self.dfa.initial]
        terminal.setflags(write=False)
        object.__setattr__(self, "terminal", terminal)
        object.__setattr__(self, "_ends", ends)

    @property
    def initial(self) -> int:
        """The state before the first letter (the trace starts with the start label)."""
        return self.dfa.initial

    @property
    def num_states(self) -> int:
        """Number of DFA states."""
        return self.dfa.num_states

    def step(self, q: int, letter: Iterable[str] | str) -> tuple[int, float, bool]:
        """``(q', reward, done)`` after reading ``letter`` in state ``q``.

        >>> rm = reward_machine("G !c")
        >>> rm.step(rm.initial, set())
        (0, 1.0, True)
        """
        q = self.dfa._check_state(q)
        if self.terminal[q]:
            return q, 0.0, True
        nxt = self.dfa.step(q, letter)
        return nxt, float(self.dfa.accepting[nxt]), bool(self._ends[nxt])

    def tables(self, letters: Sequence[Iterable[str] | str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense ``(next_state int32, reward float64, done bool)`` tables of shape (U, len(letters)).

        >>> delta, reward, done = reward_machine("F a").tables([set(), {"a"}])
        >>> delta.tolist(), reward.tolist(), done.tolist()
        ([[0, 1], [1, 1]], [[0.0, 1.0], [0.0, 0.0]], [[False, True], [True, True]])
        """
        delta = self.dfa.table(letters)
        rows = np.arange(self.num_states)[:, None]
        delta = np.where(self.terminal[:, None], rows, delta).astype(np.int32)
        reward = np.where(self.terminal[:, None], 0.0, self.dfa.accepting[delta].astype(np.float64))
        done = np.broadcast_to(self.terminal[:, None], delta.shape) | self._ends[delta]
        return delta, reward, np.ascontiguousarray(done)

    def episode_reward(self, trace: Iterable[Iterable[str] | str]) -> float:
        """Total reward of a trace (1.0 iff some prefix satisfies the task before it died).

        >>> reward_machine("F a").episode_reward([set(), {"a"}, set()])
        1.0
        """
        return total_reward(self, trace)


def total_reward(machine: Any, trace: Iterable[Iterable[str] | str]) -> float:
    """The reward a machine with ``initial`` and ``step(q, letter) -> (q', r, done)`` pays along a trace.

    Rewards are summed until the machine says the episode is done. One loop serves
    :class:`RewardMachine` and the machines read from reward_machines' text format.

    >>> total_reward(reward_machine("F(a & F b)"), [{"a"}, {"b"}, {"b"}])
    1.0
    """
    q, total = machine.initial, 0.0
    for letter in trace_letters(trace):
        q, r, done = machine.step(q, letter)
        total += r
        if done:
            break
    return total


def reward_machine(f: spot.formula | str | DFA, **compile_options: Any) -> RewardMachine:
    """The reward machine of a formula (compiled with :func:`compile_dfa`) or of a DFA.

    ``compile_options`` go to :func:`compile_dfa`; with a DFA, which is already
    compiled, passing any is an :class:`OptionError`.

    >>> reward_machine("F a").num_states
    2
    >>> reward_machine(compile_dfa("F a"), max_states=5)
    Traceback (most recent call last):
    ...
    automata.errors.OptionError: expected no compile options with an already compiled DFA, got max_states
    """
    if isinstance(f, DFA):
        if compile_options:
            raise OptionError(
                f"expected no compile options with an already compiled DFA, got {', '.join(sorted(compile_options))}"
            )
        return RewardMachine(f)
    dfa = compile_dfa(f, **compile_options)
    return RewardMachine(dfa)


__all__ = ["RewardMachine", "reward_machine", "total_reward"]
