"""Hyperparameters of the counterfactual DQN, in one validated dataclass.

>>> cfg = DeepConfig(steps=1_000)
>>> cfg.gamma, cfg.batch_size, cfg.relabel
(0.9, 256, 'all')
>>> DeepConfig(lr=0.0)
Traceback (most recent call last):
...
ltlaux.errors.ConfigError: expected lr in (0, 1], got 0.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ltlaux._check import check_int
from ltlaux.errors import ConfigError
from ltlaux.learning.config import RunConfig, check_real

__all__ = ["DeepConfig", "RELABEL_MODES"]

#: ``"all"``: every real transition is stored for every automaton state of every task
#: (the counterfactual learner); ``"behaviour"``: only for the behaviour task's current
#: state (the ablation: what a plain task-conditioned DQN would store).
RELABEL_MODES: tuple[str, ...] = ("all", "behaviour")


@dataclass(frozen=True)
class DeepConfig(RunConfig):
    """Every hyperparameter of one run of the deep learner.

    The shared fields (``gamma``, ``epsilon``, ``horizon``, ``steps``, ``eval_interval``,
    ``seed``, ``chunk_steps``) are :class:`~ltlaux.learning.config.RunConfig`'s; here
    ``epsilon`` is the exploration rate at the end of a schedule that starts at
    ``epsilon_start`` and falls linearly over ``epsilon_decay_steps`` (0: constant
    ``epsilon``). The seed drives the behaviour's uniforms and, through a generator of its
    own derived from it, the network's initialisation and the minibatches. The deep
    learner adds:
    - ``hidden``: widths of the hidden layers; ``lr``: Adam step size; ``batch_size``:
      relabelled transitions per update; ``buffer_size``: real transitions kept (each
      stored for every automaton state with ``relabel="all"``); ``learning_starts``:
      steps before the first update; ``train_every``: steps between updates;
      ``gradient_steps``: updates each time; ``chunk_steps``: steps between two returns to
      the loop (progress, Ctrl-C, checkpoints).
    - ``target_update``: hard copy to the target network every so many updates
      (``tau`` = 1), or Polyak averaging with rate ``tau`` < 1 at every update.
    - ``huber_delta``: the Huber loss's threshold; ``max_grad_norm``: gradient clipping.
    - ``relabel``: ``"all"`` (counterfactual) or ``"behaviour"`` (ablation), see
      :data:`RELABEL_MODES`.
    - ``double``: Double DQN targets (the online network picks the action, the target
      network values it); ``False`` for the plain max.

    >>> DeepConfig(relabel="none")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected relabel one of 'all', 'behaviour', got 'none'
    """

    learner: ClassVar[str] = "deep"

    gamma: float = 0.9
    epsilon: float = 0.1
    epsilon_start: float = 1.0
    epsilon_decay_steps: int = 10_000
    horizon: int = 200
    steps: int = 50_000
    eval_interval: int = 5_000
    seed: int = 0
    hidden: tuple[int, ...] = (256, 256)
    lr: float = 1e-3
    batch_size: int = 256
    buffer_size: int = 50_000
    learning_starts: int = 1_000
    train_every: int = 1
    gradient_steps: int = 1
    target_update: int = 500
    tau: float = 1.0
    huber_delta: float = 1.0
    max_grad_norm: float = 10.0
    relabel: str = "all"
    double: bool = True
    chunk_steps: int = 1_000
    eval_episodes: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "hidden", tuple(self.hidden))
        self.check_shared()
        check_real("epsilon_start", self.epsilon_start, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
        check_real("lr", self.lr, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        check_real("tau", self.tau, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        check_real("huber_delta", self.huber_delta, lambda v: v > 0 and math.isfinite(v), "a finite number > 0")
        check_real("max_grad_norm", self.max_grad_norm, lambda v: v > 0, "> 0")
        for name, low in (("epsilon_decay_steps", 0), ("batch_size", 1), ("buffer_size", 1), ("learning_starts", 0),
                          ("train_every", 1), ("gradient_steps", 1), ("target_update", 1)):
            check_int(name, getattr(self, name), low)
        if not self.hidden or not all(isinstance(h, int) and not isinstance(h, bool) and h >= 1 for h in self.hidden):
            raise ConfigError(f"expected hidden a non-empty tuple of integers >= 1, got {self.hidden!r}")
        if self.relabel not in RELABEL_MODES:
            raise ConfigError(f"expected relabel one of {', '.join(repr(m) for m in RELABEL_MODES)}, got {self.relabel!r}")
        if not isinstance(self.double, bool):
            raise ConfigError(f"expected double a bool, got {self.double!r}")

    def epsilon_at(self, step: int) -> float:
        """The exploration rate at ``step`` (linear from ``epsilon_start`` to ``epsilon``).

        >>> cfg = DeepConfig(epsilon_start=1.0, epsilon=0.1, epsilon_decay_steps=100)
        >>> cfg.epsilon_at(0), cfg.epsilon_at(50), cfg.epsilon_at(500)
        (1.0, 0.55, 0.1)
        """
        if self.epsilon_decay_steps == 0 or step >= self.epsilon_decay_steps:
            return float(self.epsilon)
        frac = step / self.epsilon_decay_steps
        return float(self.epsilon_start + frac * (self.epsilon - self.epsilon_start))
