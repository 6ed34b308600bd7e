"""Hyperparameters of the counterfactual DQN, in one validated dataclass.

>>> cfg = DeepConfig(steps=1_000)
>>> cfg.gamma, cfg.batch_size, cfg.train_every, cfg.relabel, cfg.epsilon_at(200), cfg.epsilon_at(400)
(0.95, 64, 4, 'all', 0.55, 0.1)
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

__all__ = ["DeepConfig", "HEAD_MODES", "RELABEL_MODES", "VECTOR_MODES"]

#: ``num_envs > 1`` collects through ``gymnasium.vector.SyncVectorEnv`` (``"sync"``: the
#: sub-envs step one after the other in this process) or ``AsyncVectorEnv`` (``"async"``:
#: one process each).
VECTOR_MODES: tuple[str, ...] = ("sync", "async")

#: ``"all"``: every real transition is stored for every automaton state of every task
#: (the counterfactual learner); ``"behaviour"``: only for the behaviour task's current
#: state (the ablation: what a plain task-conditioned DQN would store).
RELABEL_MODES: tuple[str, ...] = ("all", "behaviour")

#: How the automaton state enters the network: ``"embedding"`` (a learned embedding added
#: to the first layer; one row of a minibatch is one (transition, state) pair) or
#: ``"state"`` (one output head of ``|A|`` values per automaton state over a torso that
#: reads the observation alone; with ``relabel="all"`` every sampled transition trains
#: every state's head at once, the CRM update of all states in one forward pass).
HEAD_MODES: tuple[str, ...] = ("embedding", "state")


@dataclass(frozen=True)
class DeepConfig(RunConfig):
    """Every hyperparameter of one run of the deep learner.

    The shared fields (``gamma``, ``epsilon``, ``horizon``, ``steps``, ``eval_interval``,
    ``seed``, ``chunk_steps``) are :class:`~ltlaux.learning.config.RunConfig`'s; here
    ``epsilon`` is the exploration rate at the end of a schedule that starts at
    ``epsilon_start`` and falls linearly over ``epsilon_decay_steps`` (0: constant
    ``epsilon``; ``None``, the default: ``exploration_fraction`` of ``steps``, as
    Stable-Baselines3's DQN). The defaults (a 128 x 128 network, batch 64, an update every
    4 steps, Adam at 5e-4, a buffer of 100,000, epsilon 1 -> 0.1 over 40% of the run, gamma
    0.95) are the settings measured on MiniGrid-DoorKey-5x5 from images (docs/deep.md). The seed drives the behaviour's uniforms and, through a generator of its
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
    - ``optimism``: OPIQ's scale ``C`` (0, the default: none): the behaviour's greedy choice
      and the bootstrap of the behaviour task's states add ``C / (N(obs, u, a) + 1) **
      optimism_power``, ``N`` the behaviour's visit count (the deep learner's counterpart of
      the tabular ``q_init``, see :mod:`ltlaux.learning.deep.optimism`).
    - ``shaping``: the scale of potential-based shaping on the automaton (0, the default:
      none): every row's reward adds ``gamma * phi(u') - phi(u)`` with ``phi(u) = -shaping *
      (transitions from u to acceptance)``, which changes no optimal policy
      (:mod:`ltlaux.learning.deep.shaping`).
    - ``head``: ``"embedding"`` (the default) or ``"state"`` (one output head per automaton
      state; ``batch_size`` then counts real transitions, each trained for every state), see
      :data:`HEAD_MODES`.
    - ``double``: Double DQN targets (the online network picks the action, the target
      network values it); ``False`` for the plain max.
    - ``advantage``: advantage learning's ``alpha`` (Baird 1999; Bellemare et al. 2016,
      "Increasing the action gap"; 0, the default: none): every target subtracts ``alpha *
      (max_a Q_target(s, u, a) - Q_target(s, u, a_taken))``, which keeps the greedy
      policy optimal and widens the gap between the best action and the others (where a
      step's cost is only ``1 - gamma`` of the value, an action that changes nothing is
      otherwise hard to tell from one that makes progress); in [0, 1).
    - ``device``: ``"auto"`` (CUDA where torch sees a GPU, else the CPU), ``"cpu"``,
      ``"cuda"``; the replay buffer stays in host memory, minibatches move to the device.
    - ``features``: how observations are read when no ``features=`` object is given to
      :func:`~ltlaux.learning.train`: ``"auto"`` (by the space: a CNN for images),
      ``"cnn"`` (insist on a CNN), ``"flat"`` (an MLP over every value), see
      :func:`~ltlaux.learning.deep.features.features_for`.
    - ``num_envs``: sub-environments collected at once (``gymnasium.vector``, ``vector``
      ``"sync"`` or ``"async"``); ``steps``, ``train_every`` and ``learning_starts`` count
      transitions of all of them, so a run does as many updates per transition whatever
      ``num_envs``.

    >>> DeepConfig(relabel="none")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected relabel one of 'all', 'behaviour', got 'none'
    """

    learner: ClassVar[str] = "deep"

    gamma: float = 0.95
    epsilon: float = 0.1
    epsilon_start: float = 1.0
    epsilon_decay_steps: int | None = None
    exploration_fraction: float = 0.4
    horizon: int = 200
    steps: int = 50_000
    eval_interval: int = 5_000
    seed: int = 0
    hidden: tuple[int, ...] = (128, 128)
    lr: float = 5e-4
    batch_size: int = 64
    buffer_size: int = 100_000
    learning_starts: int = 1_000
    train_every: int = 4
    gradient_steps: int = 1
    target_update: int = 500
    tau: float = 1.0
    huber_delta: float = 1.0
    max_grad_norm: float = 10.0
    relabel: str = "all"
    head: str = "embedding"
    double: bool = True
    advantage: float = 0.0
    optimism: float = 0.0
    optimism_power: float = 2.0
    shaping: float = 0.0
    chunk_steps: int = 1_000
    eval_episodes: int | None = None
    device: str = "auto"
    num_envs: int = 1
    vector: str = "sync"
    features: str = "auto"

    def __post_init__(self) -> None:
        object.__setattr__(self, "hidden", tuple(self.hidden))
        self.check_shared()
        check_real("epsilon_start", self.epsilon_start, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
        check_real("lr", self.lr, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        check_real("tau", self.tau, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        check_real("huber_delta", self.huber_delta, lambda v: v > 0 and math.isfinite(v), "a finite number > 0")
        check_real("max_grad_norm", self.max_grad_norm, lambda v: v > 0, "> 0")
        check_real("optimism", self.optimism, lambda v: v >= 0 and math.isfinite(v), "a finite number >= 0")
        check_real("optimism_power", self.optimism_power, lambda v: v > 0 and math.isfinite(v), "a finite number > 0")
        check_real("advantage", self.advantage, lambda v: 0.0 <= v < 1.0, "in [0, 1)")
        check_real("shaping", self.shaping, lambda v: v >= 0 and math.isfinite(v), "a finite number >= 0")
        check_real("exploration_fraction", self.exploration_fraction, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
        if self.epsilon_decay_steps is not None:
            check_int("epsilon_decay_steps", self.epsilon_decay_steps, 0)
        for name, low in (("batch_size", 1), ("buffer_size", 1), ("learning_starts", 0),
                          ("train_every", 1), ("gradient_steps", 1), ("target_update", 1)):
            check_int(name, getattr(self, name), low)
        if not self.hidden or not all(isinstance(h, int) and not isinstance(h, bool) and h >= 1 for h in self.hidden):
            raise ConfigError(f"expected hidden a non-empty tuple of integers >= 1, got {self.hidden!r}")
        if self.relabel not in RELABEL_MODES:
            raise ConfigError(f"expected relabel one of {', '.join(repr(m) for m in RELABEL_MODES)}, got {self.relabel!r}")
        if self.head not in HEAD_MODES:
            raise ConfigError(f"expected head one of {', '.join(repr(m) for m in HEAD_MODES)}, got {self.head!r}")
        if not isinstance(self.double, bool):
            raise ConfigError(f"expected double a bool, got {self.double!r}")
        check_int("num_envs", self.num_envs, 1)
        from ltlaux.learning.deep.features import FEATURE_KINDS

        if self.features not in FEATURE_KINDS:
            raise ConfigError(f"expected features one of {', '.join(FEATURE_KINDS)}, got {self.features!r}")
        for name in ("steps", "eval_interval", "chunk_steps"):
            if self.num_envs > 1 and getattr(self, name) % self.num_envs:
                raise ConfigError(f"expected {name} a multiple of num_envs={self.num_envs} (a vector step is "
                                  f"num_envs transitions), got {getattr(self, name)}")
        if self.vector not in VECTOR_MODES:
            raise ConfigError(f"expected vector one of {', '.join(repr(m) for m in VECTOR_MODES)}, got {self.vector!r}")
        if not isinstance(self.device, str) or not (self.device in ("auto", "cpu", "cuda", "mps")
                                                     or self.device.startswith("cuda:")):
            raise ConfigError(f"expected device 'auto', 'cpu', 'cuda' or 'cuda:N', got {self.device!r}")

    @property
    def decay_steps(self) -> int:
        """``epsilon_decay_steps``, or ``exploration_fraction`` of ``steps`` when it is ``None``.

        >>> DeepConfig(steps=10_000).decay_steps, DeepConfig(steps=10_000, epsilon_decay_steps=500).decay_steps
        (4000, 500)
        """
        if self.epsilon_decay_steps is not None:
            return int(self.epsilon_decay_steps)
        return int(self.exploration_fraction * self.steps)

    def epsilon_at(self, step: int) -> float:
        """The exploration rate at ``step`` (linear from ``epsilon_start`` to ``epsilon`` over :attr:`decay_steps`).

        >>> cfg = DeepConfig(epsilon_start=1.0, epsilon=0.1, epsilon_decay_steps=100)
        >>> cfg.epsilon_at(0), cfg.epsilon_at(50), cfg.epsilon_at(500)
        (1.0, 0.55, 0.1)
        """
        decay = self.decay_steps
        if decay == 0 or step >= decay:
            return float(self.epsilon)
        frac = step / decay
        return float(self.epsilon_start + frac * (self.epsilon - self.epsilon_start))
