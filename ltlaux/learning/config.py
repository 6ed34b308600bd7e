"""The learners' settings: what every run shares (:class:`RunConfig`) and the tabular learner's.

A run of either learner is described by one frozen dataclass: :class:`TrainConfig` for
the tabular policy bank, :class:`ltlaux.learning.deep.config.DeepConfig` for the
counterfactual DQN. Both are :class:`RunConfig`\\ s: the fields of the pipeline (the
discount, the behaviour's exploration, the episode horizon, the step budget, the
evaluation grid, the seed and the stretch length) are checked here, once, for both; each
learner adds and checks its own.

>>> cfg = TrainConfig(steps=1_000, eval_interval=500)
>>> cfg.alpha, cfg.gamma, cfg.steps, cfg.learner
(0.1, 0.99, 1000, 'tabular')
>>> TrainConfig(alpha=2.0)
Traceback (most recent call last):
...
ltlaux.errors.ConfigError: expected alpha in (0, 1], got 2.0
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

from ltlaux._check import check_int
from ltlaux.errors import ConfigError

__all__ = ["BEHAVIOURS", "STOCHASTIC_EVAL_EPISODES", "RunConfig", "TrainConfig", "check_real"]

#: Greedy rollouts per task and evaluation where the env may be stochastic (``eval_episodes=None``).
STOCHASTIC_EVAL_EPISODES = 10

#: The behaviour policies both learners know (:mod:`ltlaux.learning.behaviour`).
BEHAVIOURS: tuple[str, ...] = ("epsilon-greedy", "random", "round-robin")

_C = TypeVar("_C", bound="RunConfig")


def check_real(name: str, value: object, ok: Callable[[float], bool], what: str) -> None:
    """``ConfigError`` unless ``value`` is a real number (not a ``bool``) for which ``ok`` holds.

    >>> check_real("gamma", 0.5, lambda v: 0 < v <= 1, "in (0, 1]")
    >>> check_real("gamma", True, lambda v: 0 < v <= 1, "in (0, 1]")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected gamma in (0, 1], got True
    """
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not ok(float(value)):
        raise ConfigError(f"expected {name} {what}, got {value!r}")


class RunConfig:
    """What the two learners' configurations share: the pipeline's fields and their checks.

    Every subclass is a frozen dataclass with (at least) these fields:

    - ``gamma``: discount factor, in (0, 1]. The optimal value of a state ``d`` steps from
      acceptance is ``gamma ** (d - 1)`` (the reward arrives on the step that enters it);
    - ``epsilon``: probability, in [0, 1], that the epsilon-greedy and round-robin
      behaviours act at random (ties among greedy actions are broken at random);
    - ``horizon``: steps of one episode at most (>= 1); reaching it truncates the episode,
      which is *not* termination (the last update still bootstraps); evaluation rollouts
      count success within this many steps;
    - ``steps``: environment steps of the whole run (>= 0);
    - ``eval_interval``: the learning curves are sampled at step 0, every so many steps
      (>= 1) and at the final step;
    - ``seed``: seed of the run's ``numpy.random.Generator`` (>= 0);
    - ``chunk_steps``: steps between two returns to the loop (>= 1): progress, Ctrl-C and
      checkpoints happen at the ends of these stretches;
    - ``eval_episodes``: greedy rollouts per task at each evaluation (>= 1), the curves
      holding their mean; ``None`` (the default) is 1 where the env's dynamics are known to
      be deterministic (the array route, a toy-text ``P`` with one outcome per action) and
      :data:`STOCHASTIC_EVAL_EPISODES` elsewhere (a stochastic or unknown env on the step
      route, where one rollout is one sample of a success rate).

    >>> issubclass(TrainConfig, RunConfig), TrainConfig().replace(steps=10).steps
    (True, 10)
    """

    #: ``"tabular"`` or ``"deep"``: the learner this configuration is for.
    learner: ClassVar[str] = ""

    gamma: float
    epsilon: float
    horizon: int
    steps: int
    eval_interval: int
    seed: int
    chunk_steps: int
    eval_episodes: int | None

    def check_shared(self) -> None:
        """Check the fields every learner has (called by each subclass's ``__post_init__``).

        >>> TrainConfig(horizon=0)
        Traceback (most recent call last):
        ...
        ltlaux.errors.ConfigError: expected horizon an integer >= 1, got 0
        """
        check_real("gamma", self.gamma, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        check_real("epsilon", self.epsilon, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
        check_int("horizon", self.horizon, 1)
        check_int("steps", self.steps, 0)
        check_int("eval_interval", self.eval_interval, 1)
        check_int("seed", self.seed, 0)
        check_int("chunk_steps", self.chunk_steps, 1)
        if self.eval_episodes is not None:
            check_int("eval_episodes", self.eval_episodes, 1)

    def epsilon_at(self, step: int) -> float:
        """The behaviour's exploration rate at ``step`` (constant unless the learner schedules it).

        >>> TrainConfig(epsilon=0.2).epsilon_at(10_000)
        0.2
        """
        return float(self.epsilon)

    def replace(self: _C, **changes: Any) -> _C:
        """A copy with some fields changed (validated again).

        >>> TrainConfig().replace(steps=10).steps
        10
        """
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    def to_dict(self) -> dict[str, Any]:
        """The fields as a JSON-ready dictionary (tuples as lists).

        >>> TrainConfig().to_dict()["gamma"]
        0.99
        """
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in dataclasses.asdict(self).items()}  # type: ignore[call-overload]

    @classmethod
    def from_dict(cls: type[_C], data: dict[str, Any]) -> _C:
        """Build a configuration from :meth:`to_dict` output; unknown keys are errors.

        >>> TrainConfig.from_dict({"steps": 5}).steps
        5
        >>> TrainConfig.from_dict({"stepz": 5})
        Traceback (most recent call last):
        ...
        ltlaux.errors.ConfigError: expected a TrainConfig field (alpha, gamma, epsilon, q_init, horizon, steps, eval_interval, seed, chunk_steps, eval_episodes), got 'stepz'
        """
        names = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
        for key in data:
            if key not in names:
                raise ConfigError(f"expected a {cls.__name__} field ({', '.join(names)}), got {key!r}")
        return cls(**data)


@dataclass(frozen=True)
class TrainConfig(RunConfig):
    """Every hyperparameter of one run of the tabular learner (the policy bank).

    The shared fields are :class:`RunConfig`'s; the tabular learner adds:

    - ``alpha``: Q-learning step size, in (0, 1]. ``1.0`` is exact in one update for a
      deterministic environment such as HomeGrid;
    - ``q_init``: initial value of every Q entry (``> 0`` is optimistic initialisation).

    The exploration rate ``epsilon`` is constant over the run; ``chunk_steps`` is how many
    steps the compiled kernel runs between returns to Python (uniforms are pre-drawn per
    chunk), and it does not change the result.

    >>> TrainConfig(q_init=float("inf"))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected q_init a finite number, got inf
    """

    learner: ClassVar[str] = "tabular"

    alpha: float = 0.1
    gamma: float = 0.99
    epsilon: float = 0.1
    q_init: float = 0.0
    horizon: int = 1_000
    steps: int = 200_000
    eval_interval: int = 5_000
    seed: int = 0
    chunk_steps: int = 100_000
    eval_episodes: int | None = None

    def __post_init__(self) -> None:
        check_real("alpha", self.alpha, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        self.check_shared()
        check_real("q_init", self.q_init, math.isfinite, "a finite number")

#: ``check_int`` was listed here (``ltlaux/_moved.py``).
from ltlaux._moved import getattr_for  # noqa: E402
__getattr__ = getattr_for(__name__)
