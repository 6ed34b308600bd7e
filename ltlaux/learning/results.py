"""What a training run returns, whichever the learner: :class:`TrainingRun` and its :class:`LearningCurves`.

>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning import train
>>> run = train(line_world(3), "F goal", steps=100)
>>> type(run).__name__, type(run.curves).__name__, run.route, run.learner
('TrainingRun', 'LearningCurves', 'arrays', 'tabular')
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux.learning.config import RunConfig
from ltlaux.learning.states import TaskStates

__all__ = ["LearningCurves", "Run", "TrainingRun"]


@dataclass(frozen=True)
class LearningCurves:
    """Greedy evaluations during a run: at ``steps[i]`` (``int64 (E,)``), per task
    ``success[i, t]`` (``float64 (E, T)``: the share of the ``config.eval_episodes`` greedy
    rollouts that succeeded, 0 or 1 with one), ``normalised_return[i, t]`` (``float64``,
    ``nan`` for a task without optimum), ``returns[i, t]`` (discounted) and ``lengths[i, t]``
    (steps of the greedy rollout, their rounded mean with several; the horizon when it
    failed, 0 when decided at the start); with several rollouts, returns are their means.

    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import TrainConfig, train
    >>> curves = train(line_world(3), "F goal", config=TrainConfig(steps=200, eval_interval=100)).curves
    >>> curves.steps.tolist(), curves.success[:, 0].tolist(), curves.normalised_return[:, 0].tolist()
    ([0, 100, 200], [0.0, 1.0, 1.0], [0.0, 1.0, 1.0])
    """

    steps: np.ndarray
    success: np.ndarray
    normalised_return: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready lists (``nan`` becomes ``None``).

        >>> from ltlaux.envs.examples import line_world
        >>> from ltlaux.learning import TrainConfig, train
        >>> d = train(line_world(3), "F goal", config=TrainConfig(steps=200, eval_interval=100, gamma=0.5)).curves.to_dict()
        >>> sorted(d), d["returns"], d["lengths"]
        (['lengths', 'normalised_return', 'returns', 'steps', 'success'], [[0.0], [0.5], [0.5]], [[1000], [2], [2]])
        """
        out = {
            "steps": self.steps.tolist(),
            "success": np.asarray(self.success, dtype=np.float64).tolist(),
            "normalised_return": [[None if np.isnan(v) else float(v) for v in row] for row in self.normalised_return],
            "returns": [[None if np.isnan(v) else float(v) for v in row] for row in self.returns],
        }
        if self.lengths is not None:
            out["lengths"] = np.asarray(self.lengths).tolist()
        return out


@dataclass
class TrainingRun:
    """The outcome of :func:`~ltlaux.learning.train`, for either learner (also called :data:`Run`).

    - ``tasks``: task formulas as text, target first; ``behaviour``, ``config``, ``seed``;
    - ``curves``: :class:`LearningCurves`;
    - ``final_success``: greedy success of each task at the end (tuple of bool, task order;
      with ``config.eval_episodes`` > 1 rollouts, success in at least half of them), and
      ``final_success_rate`` the share of the rollouts that succeeded;
    - ``final_normalised_return``: the same for the normalised return;
    - ``optimal_steps`` / ``optimal_return``: the BFS optimum of each task from the start;
    - ``bank``: the tasks' merged automaton states: the
      :class:`~ltlaux.learning.tabular.bank.PolicyBank` (with the Q tables) of the tabular
      learner, the :class:`~ltlaux.learning.states.TaskStates` of the deep one;
    - ``visits``: ``int64 (S,)`` cell visit counts over the whole run;
      ``visits_first_episode`` / ``visits_last_episode``: during the first and the last
      finished episode (the current one if none finished);
    - ``episodes`` (finished), ``accepted_episodes`` (ended by satisfying the behaviour's
      task), ``steps``, ``warm_started`` (bank states initialised from a saved bank),
      ``seconds`` (wall time of the training loop of this call);
    - ``route``: ``"arrays"`` (exact arrays, compiled loop) or ``"step"`` (the env's own
      ``step``); ``time_limit``: the env's ``TimeLimit`` (``None`` without), which both
      routes honour (``config.horizon`` is the shorter of the two);
    - ``optimum_known``: whether the optima are exact (the env's dynamics are exact arrays
      and its own labels are read); where they are not, ``optimal_steps`` is ``-1`` and
      normalised returns are ``nan`` (``null`` in JSON);
    - ``learner``: ``"tabular"`` or ``"deep"``; ``final_steps``: the steps of each task's
      final greedy rollout; ``stats``: the learner's own numbers (for the deep learner its
      updates, transitions stored, counterfactual rows and timings); ``model``: the greedy
      value function, ``model(obs, automaton_state) -> action`` (policies use it).

    ``F goal`` is 2 steps away (optimal return ``gamma ** 1`` with the default gamma
    0.99); an auxiliary task that the start cell already decides (here ``!goal``,
    satisfied by the empty start label for good) takes 0 steps and has no optimum. ``visits``
    counts the start cell at every reset and the cell entered at every step:

    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import TrainConfig, train
    >>> run = train(line_world(3), "F goal", ["!goal"], config=TrainConfig(steps=200, eval_interval=100))
    >>> run.tasks, run.steps, run.optimal_steps, run.optimal_return
    (('Fgoal', '!goal'), 200, (2, 0), (0.99, 0.0))
    >>> run.final_success[0], run.bank.num_states, int(run.visits.sum()) == run.steps + run.episodes + 1
    (True, 1, True)
    """

    tasks: tuple[str, ...]
    behaviour: str
    config: RunConfig
    seed: int
    curves: LearningCurves
    final_success: tuple[bool, ...]
    final_normalised_return: tuple[float, ...]
    optimal_steps: tuple[int, ...]
    optimal_return: tuple[float, ...]
    bank: TaskStates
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
    learner: str = "tabular"
    optimum_known: bool = True
    final_steps: tuple[int, ...] = ()
    stats: dict[str, Any] = field(default_factory=dict)
    model: Any = None
    final_success_rate: tuple[float, ...] = ()

    @property
    def optimal_success(self) -> tuple[bool, ...]:
        """Per task: the final greedy rollout succeeded in exactly the BFS optimum's steps
        (``False`` where the optimum is unknown).

        >>> from ltlaux.envs.examples import line_world
        >>> from ltlaux.learning import train
        >>> train(line_world(3), "F goal", steps=500).optimal_success
        (True,)
        """
        return tuple(bool(s) and int(d) > 0 and int(n) == int(d)
                     for s, n, d in zip(self.final_success, self.final_steps, self.optimal_steps))

    def policy(self, task: Any = 0) -> Any:
        """The greedy policy of ``task`` (an index, or a formula among :attr:`tasks`): a
        :class:`~ltlaux.learning.Policy`, callable ``(obs, automaton_state) -> action``.

        >>> from ltlaux.envs.examples import line_world
        >>> from ltlaux.learning import train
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

        >>> from ltlaux.envs.examples import line_world
        >>> from ltlaux.learning import TrainConfig, train
        >>> run = train(line_world(3), "F goal", config=TrainConfig(steps=100, eval_interval=50))
        >>> sorted(run.to_dict())[:4]
        ['accepted_episodes', 'bank', 'behaviour', 'config']
        """
        steps = self.final_steps or (None,) * len(self.tasks)
        return {
            "tasks": [
                {
                    "formula": f,
                    "final_success": bool(s),
                    "final_success_rate": float(rate),
                    "final_normalised_return": None if np.isnan(r) else float(r),
                    "final_steps": None if n is None else int(n),
                    "optimal_steps": int(d) if self.optimum_known and d >= 0 else None,
                    "optimal_return": float(v) if self.optimum_known else None,
                    "satisfiable": bool(d >= 0) if self.optimum_known else None,
                    "optimal": bool(k) if self.optimum_known and d > 0 else None,
                }
                for f, s, rate, r, n, d, v, k in zip(
                    self.tasks, self.final_success, self.final_success_rate or tuple(map(float, self.final_success)),
                    self.final_normalised_return, steps, self.optimal_steps,
                    self.optimal_return, self.optimal_success or (False,) * len(self.tasks)
                )
            ],
            "learner": self.learner,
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
            "stats": _jsonable(self.stats),
            "curves": self.curves.to_dict(),
        }


#: The result of a run of either learner (the name the docs use).
Run = TrainingRun


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (np.integer, np.floating)):
        return value.item()
    return value
