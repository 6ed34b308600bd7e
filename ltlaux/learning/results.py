"""What a training run returns: :class:`TrainingRun` and its :class:`LearningCurves`.

>>> run = train(line_world(3), "F goal", steps=100)
>>> type(run).__name__, type(run.curves).__name__, run.route
('TrainingRun', 'LearningCurves', 'arrays')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux.learning.config import TrainConfig
from ltlaux.learning.product import PolicyBank

__all__ = ["LearningCurves", "TrainingRun"]


@dataclass(frozen=True)
class LearningCurves:
    """Greedy evaluations during a run: at ``steps[i]`` (``int64 (E,)``), per task
    ``success[i, t]`` (``bool (E, T)``), ``normalised_return[i, t]`` (``float64``, ``nan``
    for a task without optimum) and ``returns[i, t]`` (discounted).

    >>> curves = train(line_world(3), "F goal", config=TrainConfig(steps=200, eval_interval=100)).curves
    >>> curves.steps.tolist(), curves.success[:, 0].tolist(), curves.normalised_return[:, 0].tolist()
    ([0, 100, 200], [False, True, True], [0.0, 1.0, 1.0])
    """

    steps: np.ndarray
    success: np.ndarray
    normalised_return: np.ndarray
    returns: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready lists (``nan`` becomes ``None``).

        >>> d = train(line_world(3), "F goal", config=TrainConfig(steps=200, eval_interval=100, gamma=0.5)).curves.to_dict()
        >>> sorted(d), d["returns"]
        (['normalised_return', 'returns', 'steps', 'success'], [[0.0], [0.5], [0.5]])
        """
        return {
            "steps": self.steps.tolist(),
            "success": self.success.astype(bool).tolist(),
            "normalised_return": [[None if np.isnan(v) else float(v) for v in row] for row in self.normalised_return],
            "returns": [[float(v) for v in row] for row in self.returns],
        }


@dataclass
class TrainingRun:
    """The outcome of :func:`train`.

    - ``tasks``: task formulas as text, target first; ``behaviour``, ``config``, ``seed``;
    - ``curves``: :class:`LearningCurves`;
    - ``final_success``: greedy success of each task at the end (tuple of bool, task order);
    - ``final_normalised_return``: the same for the normalised return;
    - ``optimal_steps`` / ``optimal_return``: the BFS optimum of each task from the start;
    - ``bank``: the :class:`PolicyBank` (Q tables);
    - ``visits``: ``int64 (S,)`` cell visit counts over the whole run;
      ``visits_first_episode`` / ``visits_last_episode``: during the first and the last
      finished episode (the current one if none finished);
    - ``episodes`` (finished), ``accepted_episodes`` (ended by satisfying the behaviour's
      task), ``steps``, ``warm_started`` (bank states initialised from a saved bank),
      ``seconds`` (wall time of the training loop of this call);
    - ``route``: ``"arrays"`` (exact arrays, compiled loop) or ``"step"`` (the env's own
      ``step``); ``time_limit``: the env's ``TimeLimit`` (``None`` without), which both
      routes honour (``config.horizon`` is the shorter of the two).

    ``F goal`` is 2 steps away (optimal return ``gamma ** 1`` with the default gamma
    0.99); an auxiliary task that the start cell already decides (here ``!goal``,
    satisfied by the empty start label for good) takes 0 steps and has no optimum. ``visits``
    counts the start cell at every reset and the cell entered at every step:

    >>> run = train(line_world(3), "F goal", ["!goal"], config=TrainConfig(steps=200, eval_interval=100))
    >>> run.tasks, run.steps, run.optimal_steps, run.optimal_return
    (('Fgoal', '!goal'), 200, (2, 0), (0.99, 0.0))
    >>> run.final_success[0], run.bank.num_states, int(run.visits.sum()) == run.steps + run.episodes + 1
    (True, 1, True)
    """

    tasks: tuple[str, ...]
    behaviour: str
    config: TrainConfig
    seed: int
    curves: LearningCurves
    final_success: tuple[bool, ...]
    final_normalised_return: tuple[float, ...]
    optimal_steps: tuple[int, ...]
    optimal_return: tuple[float, ...]
    bank: PolicyBank
    visits: np.ndarray
    visits_first_episode: np.ndarray
    visits_last_episode: np.ndarray
    episodes: int
    accepted_episodes: int
    steps: int
    warm_started: int = 0
    seconds: float = 0.0
    route: str = "arrays"
    time_limit: int | None = None
    observations: Any = None
    automata: tuple[Any, ...] | None = None

    def policy(self, task: Any = 0) -> Any:
        """The greedy policy of ``task`` (an index, or a formula among :attr:`tasks`): a
        :class:`~ltlaux.learning.Policy`, callable ``(obs, automaton_state) -> action``.

        >>> run = train(line_world(3), "F goal", steps=500)
        >>> act = run.policy(0); act(0, act.start(frozenset()))
        1
        """
        from ltlaux.learning.policies import policy_of

        return policy_of(self, task)

    def act(self, obs: Any, automaton_state: int, task: Any = 0) -> int:
        """The greedy action of ``task`` at ``obs`` in ``automaton_state`` (see :meth:`policy`)."""
        return int(self.policy(task)(obs, automaton_state))

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (no Q tables).

        >>> run = train(line_world(3), "F goal", config=TrainConfig(steps=100, eval_interval=50))
        >>> sorted(run.to_dict())[:4]
        ['accepted_episodes', 'bank', 'behaviour', 'config']
        """
        return {
            "tasks": [
                {
                    "formula": f,
                    "final_success": bool(s),
                    "final_normalised_return": None if np.isnan(r) else float(r),
                    "optimal_steps": int(d),
                    "optimal_return": float(v),
                }
                for f, s, r, d, v in zip(
                    self.tasks, self.final_success, self.final_normalised_return, self.optimal_steps, self.optimal_return
                )
            ],
            "behaviour": self.behaviour,
            "config": self.config.to_dict(),
            "seed": self.seed,
            "steps": self.steps,
            "episodes": self.episodes,
            "accepted_episodes": self.accepted_episodes,
            "warm_started": self.warm_started,
            "seconds": self.seconds,
            "route": self.route,
            "time_limit": self.time_limit,
            "bank": {"states": self.bank.num_states, **self.bank.sharing()},
            "curves": self.curves.to_dict(),
        }
