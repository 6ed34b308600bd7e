"""Policies out: a learned task as a callable, and rollouts through the Gymnasium API.

``run.policy(task)`` (a task index or formula) returns a :class:`Policy`, a callable
``(obs, automaton_state) -> action``: greedy on the Q table of the bank state that the
task's automaton state ``automaton_state`` maps to (ties go to the lowest action). The
automaton is ``policy.automaton`` (the task's DFA or reward machine); ``policy.start``
and ``policy.advance`` step it. :func:`evaluate` rolls any policy of that shape out on
any env with a labeller.

>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning import train
>>> world = line_world(4)
>>> run = train(world, "F goal", steps=2_000, seed=0)
>>> act = run.policy(0)
>>> q = act.start(frozenset())                      # the trace starts with the start label
>>> act(0, q), act(2, q)                            # 1 moves right, towards the goal
(1, 1)
>>> run.act(0, q), run.policy("F goal")(1, q)
(1, 1)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux._check import check_int
from ltlaux.envs.labelling import label_step, resolve_labeller
from ltlaux.errors import ConfigError
from ltlaux.learning.states import TaskStates
from ltlaux.learning.transitions import state_key_of
from ltlaux.learning.tasks import automaton_of, is_reward_machine, task_formula

__all__ = ["Policy", "PolicyEvaluation", "evaluate", "advance_automaton"]


def advance_automaton(automaton: Any, q: int, letter: frozenset[str]) -> tuple[int, float, bool, bool]:
    """``(q', reward, done, accepted)`` after ``letter``: the reward of ``docs/semantics.md`` for a DFA
    (1 on entering acceptance, done on accepting or dead), the machine's own for a reward
    machine (accepted = done with a positive reward).

    >>> import automata
    >>> advance_automaton(automata.compile_dfa("F a"), 0, frozenset({"a"}))
    (1, 1.0, True, True)
    """
    if is_reward_machine(automaton):
        q2, reward, done = automaton.step(q, letter)
        return int(q2), float(reward), bool(done), bool(done) and float(reward) > 0
    q2 = int(automaton.table([letter])[q, 0])
    accepted = bool(np.asarray(automaton.accepting)[q2])
    done = accepted or bool(np.asarray(automaton.dead)[q2])
    return q2, float(accepted), done, accepted


class Policy:
    """The greedy policy of one task of a run: ``policy(obs, automaton_state) -> action``.

    The task's automaton state is mapped to its merged state (:meth:`bank_state`) and the
    run's value function (``model``: the Q tables, or the network) picks the action. For
    the tabular learner ``obs`` is mapped to a row of the Q tables (a cell index for
    exact-array worlds and ``Discrete`` observations; first-seen indices otherwise); an
    observation never seen in training, or a terminal automaton state, gives action 0.

    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import train
    >>> act = train(line_world(3), "F goal", steps=500).policy(0)
    >>> act, act.bank_state(act.start(frozenset())), act(1, 0)
    (Policy(task=0, formula='Fgoal'), 0, 1)
    """

    def __init__(self, bank: TaskStates, task: int, automaton: Any, observations: Any = None, model: Any = None) -> None:
        self.bank = bank
        self.task = task
        self.formula = bank.tasks[task]
        self.automaton = automaton
        self.observations = observations
        if model is None:
            from ltlaux.learning.tabular.learner import TabularModel

            model = TabularModel(bank, observations)   # type: ignore[arg-type]
        self.model = model
        self._ids: dict[int, int | None] = {}

    def bank_state(self, automaton_state: int) -> int | None:
        """The bank state (Q table) of an automaton state, ``None`` if it has none."""
        q = int(automaton_state)
        if q not in self._ids:
            self._ids[q] = self.bank.state_of(state_key_of(self.automaton, self.task, q))
        return self._ids[q]

    def start(self, letter: frozenset[str]) -> int:
        """The automaton state after the start letter (the trace starts with it)."""
        return advance_automaton(self.automaton, int(self.automaton.initial), frozenset(letter))[0]

    def advance(self, automaton_state: int, letter: frozenset[str]) -> tuple[int, float, bool, bool]:
        """:func:`advance_automaton` on this policy's automaton."""
        return advance_automaton(self.automaton, automaton_state, frozenset(letter))

    def __call__(self, obs: Any, automaton_state: int) -> int:
        u = self.bank_state(automaton_state)
        if u is None:
            return 0
        return int(self.model(obs, u))

    def __repr__(self) -> str:
        return f"Policy(task={self.task}, formula={self.formula!r})"


def policy_of(run: Any, task: int | Any) -> Policy:
    """The :class:`Policy` of ``task`` (an index, or a formula among ``run.tasks``)."""
    if isinstance(task, (int, np.integer)) and not isinstance(task, bool):
        index = int(task)
        if not 0 <= index < len(run.tasks):
            raise ConfigError(f"expected a task index in [0, {len(run.tasks)}), got {index}")
    else:
        text = str(task_formula(task))
        if text not in run.tasks:
            raise ConfigError(f"expected one of the run's tasks ({', '.join(run.tasks)}), got {text}")
        index = run.tasks.index(text)
    automata = getattr(run, "automata", None)
    automaton = automata[index] if automata else automaton_of(run.tasks[index])
    return Policy(run.bank, index, automaton, run.observations, getattr(run, "model", None))


@dataclass(frozen=True)
class PolicyEvaluation:
    """Rollouts of a policy: per episode ``success`` (bool), ``returns`` (discounted),
    ``lengths``; ``success_rate`` and ``mean_return`` summarise them.

    >>> PolicyEvaluation(np.array([True, False]), np.array([1.0, 0.0]), np.array([3, 9])).success_rate
    0.5
    """

    success: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray

    @property
    def success_rate(self) -> float:
        """Share of the episodes that satisfied the task."""
        return float(self.success.mean()) if len(self.success) else float("nan")

    @property
    def mean_return(self) -> float:
        """Mean discounted return."""
        return float(self.returns.mean()) if len(self.returns) else float("nan")


def evaluate(
    env: Any,
    policy: Callable[[Any, int], int],
    task: Any = None,
    *,
    episodes: int = 100,
    seed: int = 0,
    labeller: Any = None,
    horizon: int | None = None,
    gamma: float = 1.0,
) -> PolicyEvaluation:
    """Roll ``policy`` out for ``episodes`` episodes through ``env.reset`` / ``env.step``.

    ``task`` (a formula, DFA or reward machine) gives the automaton the policy is fed;
    by default ``policy.automaton`` (a :class:`Policy`). The first reset uses ``seed``,
    later ones continue the env's own generator. An episode ends when the task is over
    (accepted or dead), when the env terminates or truncates, or after ``horizon`` steps.

    >>> import gymnasium
    >>> env = gymnasium.make("FrozenLake-v1", is_slippery=False)
    >>> label = lambda obs, info: frozenset({"goal"} if obs == 15 else ())
    >>> path = {0: 2, 1: 2, 2: 1, 6: 1, 10: 1, 14: 2}          # right, right, down x 3, right
    >>> result = evaluate(env, lambda obs, q: path.get(obs, 0), "F goal", episodes=3, labeller=label)
    >>> result.success_rate, result.lengths.tolist()
    (1.0, [6, 6, 6])
    """
    check_int("episodes", episodes, 1)
    if task is None:
        automaton = getattr(policy, "automaton", None)
        if automaton is None:
            raise ConfigError("expected a task (formula or automaton) for a policy without .automaton, got none")
    else:
        automaton = automaton_of(task_formula(task))
    label = resolve_labeller(labeller)
    limit = horizon if horizon is not None else 10**9
    success = np.zeros(episodes, dtype=bool)
    returns = np.zeros(episodes, dtype=np.float64)
    lengths = np.zeros(episodes, dtype=np.int64)
    for e in range(episodes):
        obs, info = env.reset(seed=seed) if e == 0 else env.reset()
        q, _, done, accepted = advance_automaton(automaton, int(automaton.initial), label_step(label, obs, info))
        k, total = 0, 0.0
        while not done and k < limit:
            obs, env_reward, terminated, truncated, info = env.step(policy(obs, q))
            letter = label_step(label, obs, info, env_reward, terminated)
            q, reward, done, accepted = advance_automaton(automaton, q, letter)
            total += gamma ** k * reward
            k += 1
            if terminated or truncated:
                break
        success[e], returns[e], lengths[e] = accepted, total, k
    return PolicyEvaluation(success=success, returns=returns, lengths=lengths)
