"""What a learner provides to the pipeline: a value function over (observation, automaton state) and its update.

The pipeline (:class:`~ltlaux.learning.trainer.Trainer`) is written once for both
learners: the merged automaton states with their rewards
(:mod:`ltlaux.learning.states`), the environment routes (:mod:`ltlaux.learning.sources`,
:mod:`ltlaux.learning.stepping`), the loop, the curves, the optima, the results and the
checkpoints. A learner differs only in how it values and updates: the tabular learner
(:class:`ltlaux.learning.tabular.learner.TabularLearner`) keeps a Q table per automaton
state and updates all of them in compiled code; the deep learner
(:class:`ltlaux.learning.deep.learner.DeepLearner`) keeps one task-conditioned network
and a replay buffer of counterfactual rows.

The step hooks follow one contract (the compiled tabular update,
:func:`ltlaux.learning.tabular.kernel.observe_packed`, defines it): the trainer's counter
vector ``trainer.state`` (:data:`~ltlaux.learning.tabular.kernel.S_CELL` ...) holds the
current observation row, the behaviour's automaton state and the step counters.

- ``choose(obs, row, u, r1, r2)``: the behaviour's action in ``row`` (observation
  ``obs``) for automaton state ``u``, from one row of uniforms (``r1`` decides
  exploration, ``r2`` picks the action or breaks a tie); it also remembers the action;
- ``observe(obs2, row2, letter, flags, r1, r2)`` (``observe(row2, letter, flags, r1, r2)``
  for a learner that reads no raw observation): the real transition from the current
  row with the remembered action into ``row2`` with letter column ``letter``; update
  every automaton state, move the behaviour's state along ``letter``, count the step;
  ``flags`` bit 0: the env terminated (nothing bootstraps), bit 1: choose the next
  action. Returns ``-1`` if the behaviour's task is over, else the next action (bit 1)
  or ``-2``.

>>> from ltlaux.learning.tabular.learner import TabularLearner
>>> from ltlaux.learning.deep.learner import DeepLearner
>>> issubclass(TabularLearner, Learner), issubclass(DeepLearner, Learner)
(True, True)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

__all__ = ["Learner", "StepHooks"]

#: ``(choose, observe, wants_observations)`` of the step loop (see the module docstring); a
#: learner that reads no raw observation (the tabular one) takes ``observe(row2, letter, flags, r1, r2)``.
StepHooks = tuple[Callable[..., int], Callable[..., int], bool]


class Learner:
    """Base of the two learners: the hooks the pipeline calls (see the module docstring).

    >>> Learner().stats()
    {}
    """

    #: ``"tabular"`` or ``"deep"``
    name: ClassVar[str] = ""

    def step_hooks(self, trainer: Any) -> StepHooks:
        """``(choose, observe, wants_observations)`` bound to ``trainer``'s tables and counters
        (called again after the state space or the observation rows grew)."""
        raise NotImplementedError

    def release(self, trainer: Any) -> None:
        """The step loop is done for now (a stretch ended): detach what :meth:`step_hooks` bound."""

    def greedy(self, observations: list[Any], rows: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Greedy actions (ties: the lowest) of many ``(observation, row, automaton state)``
        at once, for evaluation; a row never seen in training gives action 0."""
        raise NotImplementedError

    def grow_rows(self, rows: int) -> None:
        """Make room for ``rows`` observation rows (the step route indexes new observations)."""

    def grow_states(self, trainer: Any) -> None:
        """The automaton state space grew (``trainer.states``): make room for its new states."""

    def arrays(self) -> dict[str, np.ndarray]:
        """What a checkpoint keeps of the learner, as arrays (no pickles)."""
        raise NotImplementedError

    def meta(self) -> dict[str, Any]:
        """What a checkpoint keeps of the learner, as JSON."""
        return {}

    def load(self, arrays: dict[str, np.ndarray], meta: dict[str, Any], where: str) -> None:
        """Restore :meth:`arrays` and :meth:`meta` output."""
        raise NotImplementedError

    def model(self, observations: Any) -> Any:
        """The greedy value function for policies: ``model(obs, u) -> action`` (``observations``
        maps observations to rows)."""
        raise NotImplementedError

    def stats(self) -> dict[str, Any]:
        """Learner-specific numbers for the run's report (updates, rows stored, timings)."""
        return {}
