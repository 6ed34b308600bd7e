"""The tabular learner: a Q table per automaton state, every one updated at every step, in compiled code.

At each real transition ``(s, a, s')`` with letter ``l'`` every state ``u`` of the
policy bank (:class:`~ltlaux.learning.tabular.bank.PolicyBank`) is updated,
synchronously (every target reads Q as it was before the step):

``Q[u, s, a] += alpha * (reward[u, l'] + gamma * (1 - done) * max_a' Q[delta[u, l'], s', a'] - Q[u, s, a])``

(:mod:`ltlaux.learning.tabular.kernel`). On the array route the whole loop runs in
compiled code (:meth:`TabularLearner.run_arrays`); on the step route one compiled call
per real transition does it (:meth:`TabularLearner.step_hooks`).

>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning import TrainConfig, Trainer
>>> trainer = Trainer.create(line_world(4), "F goal", config=TrainConfig(steps=500, alpha=1.0, gamma=0.5))
>>> run = trainer.run()
>>> type(trainer.learner).__name__, trainer.learner.greedy([0], np.array([0]), np.array([0])).tolist()
('TabularLearner', [1])
"""

from __future__ import annotations

import functools
from typing import Any, ClassVar

import numpy as np

from ltlaux.learning.counters import STATE_SIZE
from ltlaux.learning.learner import Learner, StepHooks
from ltlaux.learning.tabular import kernel
from ltlaux.learning.tabular.bank import PolicyBank
from ltlaux.learning.tabular.rollouts import greedy_evaluation

__all__ = ["TabularLearner", "TabularModel"]


class TabularLearner(Learner):
    """The policy bank's learner (see the module docstring); ``bank`` is the trainer's state space.

    >>> from ltlaux.learning.tabular.bank import PolicyBank
    >>> from ltlaux.learning.states import TaskStates
    >>> from ltlaux.learning import TrainConfig
    >>> bank = PolicyBank.from_states(TaskStates.from_tasks(["F a"], [(), ("a",)]), num_cells=2, num_actions=2)
    >>> TabularLearner(bank, TrainConfig()).arrays()["q_cells"].shape
    (2, 1, 2)
    """

    name: ClassVar[str] = "tabular"

    def __init__(self, bank: PolicyBank, config: Any) -> None:
        self.bank = bank
        self.config = config
        self._version = -1
        self._packed: tuple[Any, Any] | None = None
        self.tables()

    # -- the kernel's tables --------------------------------------------------------------

    def tables(self) -> tuple[np.ndarray, np.ndarray]:
        """``(delta_t int32 (L, U + 2), reward_t float64 (L, U))``, the layout the kernels read
        (recomputed when the state space grew)."""
        if self._version != self.bank.version:
            self.delta_t = kernel.extended_delta_t(self.bank.delta)
            self.rew_t = kernel.reward_t(self.bank.reward)
            self._version = self.bank.version
        return self.delta_t, self.rew_t

    # -- the array route: the whole loop compiled -------------------------------------------

    def run_arrays(self, tr: Any, uniforms: np.ndarray) -> None:
        """``len(uniforms)`` steps of the behaviour on exact arrays, every state updated, in place."""
        cfg = tr.config
        delta_t, rew_t = self.tables()
        kernel.run_steps(
            self.bank.q_cells, delta_t, rew_t, tr.next_cell, tr.label_id, tr.start,
            self.bank.task_start, tr.episode_tasks, tr.behaviour.random_actions,
            float(cfg.alpha), float(cfg.gamma), float(cfg.epsilon), int(cfg.horizon),
            uniforms, tr.state, tr.visits, tr.visits_first, tr.visits_current, tr.visits_last,
        )

    def greedy_rollouts(self, tr: Any) -> Any:
        """Greedy rollouts of every task from the start on exact arrays (compiled)."""
        delta_t, rew_t = self.tables()
        return greedy_evaluation(self.bank.q_cells, delta_t, tr.next_cell, tr.label_id, tr.start,
                                 self.bank.task_start, tr.optimum, tr.config.gamma, tr.config.horizon, rew_t)

    # -- the step route: one compiled call per real transition ------------------------------

    def step_hooks(self, tr: Any) -> StepHooks:
        """Pack the kernel's arguments into two blocks and bind ``(choose, observe)`` to them.

        The trainer's counters become a view of the packed block until :meth:`release`."""
        cfg = tr.config
        delta_t, rew_t = self.tables()
        rnd = bool(tr.behaviour.random_actions)
        epsilon = float(cfg.epsilon)
        ib, fb = kernel.pack(tr.state, delta_t, rew_t, float(cfg.alpha), float(cfg.gamma), epsilon, rnd)
        if self._packed is not None:                 # re-bound mid-stretch (the tables grew): keep the action
            ib[kernel.IB_ACTION] = self._packed[0][kernel.IB_ACTION]
        tr.state = ib[:STATE_SIZE]            # the trainer reads its counters through this view
        q = self.bank.q_cells
        choose_kernel = kernel.choose

        n = self.bank.num_states

        def choose(obs: Any, s: int, ub: int, r1: float, r2: float) -> int:
            # a task decided by the reset label has no table: one random step
            a = ib[kernel.IB_ACTION] = choose_kernel(q, s, ub, rnd or ub >= n, epsilon, r1, r2)
            return int(a)

        self._packed = (ib, fb)
        # observe(s2, l, flags, r1, r2): the compiled call itself, its blocks bound (no observation needed)
        return choose, functools.partial(kernel.observe_packed, q, ib, fb), False

    def release(self, tr: Any) -> None:
        """Detach the trainer's counters from the packed block."""
        if self._packed is not None:
            tr.state = np.array(tr.state, dtype=np.int64)
            self._packed = None

    def greedy(self, observations: list[Any], rows: np.ndarray, states: np.ndarray) -> np.ndarray:
        """``argmax_a Q[u, row, a]`` (the lowest on ties), 0 for an unseen row (``-1``) or a terminal state."""
        rows = np.asarray(rows, dtype=np.int64)
        states = np.asarray(states, dtype=np.int64)
        ok = (rows >= 0) & (rows < self.bank.num_cells) & (states < self.bank.num_states)
        out = np.zeros(len(rows), dtype=np.int64)
        if ok.any():
            out[ok] = np.argmax(self.bank.q_cells[rows[ok], states[ok]], axis=1)
        return out

    def grow_rows(self, rows: int) -> None:
        """More observation rows: new Q rows at ``q_init``."""
        self.bank.grow_cells(rows)

    # -- checkpoints and policies -----------------------------------------------------------

    def arrays(self) -> dict[str, np.ndarray]:
        """The Q tables (the checkpoint's ``q_cells``)."""
        return {"q_cells": self.bank.q_cells}

    def load(self, arrays: dict[str, np.ndarray], meta: dict[str, Any], where: str) -> None:
        """The Q tables were restored with the bank (:func:`ltlaux.learning.persistence.load_trainer_fields`)."""

    def model(self, observations: Any) -> TabularModel:
        """The greedy policy of every state, from the Q tables (:class:`TabularModel`)."""
        return TabularModel(self.bank, observations)


class TabularModel:
    """``model(obs, u) -> action``: greedy on ``Q[u, row(obs)]`` (ties: the lowest; unseen: 0).

    >>> from ltlaux.learning.states import TaskStates
    >>> bank = PolicyBank.from_states(TaskStates.from_tasks(["F a"], [(), ("a",)]), num_cells=2, num_actions=3)
    >>> bank.q_cells[1, 0, 2] = 1.0
    >>> m = TabularModel(bank, None); m(1, 0), m(0, 0), m(7, 0)
    (2, 0, 0)
    """

    def __init__(self, bank: PolicyBank, observations: Any) -> None:
        self.bank = bank
        self.observations = observations

    def __call__(self, obs: Any, u: int) -> int:
        s = int(obs) if self.observations is None else self.observations.get(obs)
        if s is None or not 0 <= s < self.bank.num_cells or not 0 <= u < self.bank.num_states:
            return 0
        return int(np.argmax(self.bank.q_cells[s, u]))
