"""The entry points: :func:`train` a target and its auxiliary tasks at once, :func:`resume` a run.

Data first, options keyword-only: ``train(env, target, aux_tasks, *, labeller=None,
behaviour=..., config=..., seed=..., ...)``. The loop is :class:`~ltlaux.learning.Trainer`
(:mod:`ltlaux.learning.trainer`), results :mod:`ltlaux.learning.results`, files
:mod:`ltlaux.learning.persistence`.

>>> world = line_world(5)                        # cells 0..4 in a row, object "goal" at 4
>>> run = train(world, "F goal", config=TrainConfig(steps=2_000, eval_interval=1_000, gamma=0.5), seed=0)
>>> run.final_success, run.curves.steps.tolist()
((True,), [0, 1000, 2000])
>>> round(float(run.bank.task_value(0, world.start)), 6)     # 4 steps: 0.5 ** 3
0.125
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable
from typing import Any

from ltlaux.errors import ConfigError
from ltlaux.learning import persistence
from ltlaux.learning.behaviour import Behaviour
from ltlaux.learning.checkpoint import checkpoint_path as _as_checkpoint_path
from ltlaux.learning.config import TrainConfig, check_int
from ltlaux.learning.persistence import load_bank
from ltlaux.learning.product import PolicyBank
from ltlaux.learning.results import LearningCurves, TrainingRun
from ltlaux.learning.sources import dynamics_fingerprint, world_fingerprint, world_of
from ltlaux.learning.tasks import EarlyAcceptanceWarning, task_formula
from ltlaux.learning.trainer import Progress, Trainer

__all__ = [
    "EarlyAcceptanceWarning",
    "LearningCurves",
    "TrainingRun",
    "Trainer",
    "train",
    "resume",
    "load_bank",
    "world_of",
    "task_formula",
]

# former private names, kept for one release
_fingerprint = world_fingerprint
_dynamics_fingerprint = dynamics_fingerprint

_POSITIONAL = ("behaviour", "config", "seed")


def train(
    env: Any,
    target: Any,
    aux_tasks: Iterable[Any] = (),
    *args: Any,
    labeller: Any = None,
    behaviour: str | Behaviour = "epsilon-greedy",
    config: TrainConfig | None = None,
    seed: int | None = None,
    steps: int | None = None,
    route: str = "auto",
    warm_start: PolicyBank | str | os.PathLike[str] | None = None,
    progress: Progress | None = None,
    checkpoint_path: str | os.PathLike[str] | None = None,
    checkpoint_every: int | None = None,
) -> TrainingRun:
    """Learn ``target`` and every auxiliary task at once from one behaviour's experience.

    - ``env``: a Gymnasium env with ``Discrete`` actions and discrete or hashable
      observations, or a world of exact arrays (:class:`~ltlaux.learning.WorldLike`);
    - ``target``, ``aux_tasks``: formulas, strings, objects with ``.formula``, DFAs or
      reward machines (anything with ``tables(letters)``, rewards per transition);
    - ``labeller``: ``(obs, info) -> frozenset`` of propositions (default
      ``info["propositions"]``, see :mod:`ltlaux.envs.labelling`); giving one means the step route;
    - ``route``: ``"auto"`` (exact arrays when the env has them and no wrapper changes
      its dynamics, else its ``step``), ``"arrays"`` or ``"step"``;
    - ``behaviour``: ``"epsilon-greedy"`` (on the target), ``"random"``, ``"round-robin"``,
      or a :class:`~ltlaux.learning.Behaviour`;
    - ``config``: :class:`TrainConfig` (defaults if ``None``); ``seed`` and ``steps``
      override ``config.seed`` and ``config.steps``;
    - ``warm_start``: a :class:`PolicyBank` or checkpoint path; bank states with equal
      residual keys start from its Q tables;
    - ``progress``: called with the number of steps of each finished stretch;
    - ``checkpoint_path`` / ``checkpoint_every``: save the run atomically as it goes
      (continue it with :func:`resume`; a step-route run resumes at a new episode);
      ``checkpoint_every`` needs a ``checkpoint_path``.

    ``behaviour``, ``config`` and ``seed`` given by position still work for one release,
    with a ``DeprecationWarning``. A task whose acceptance can be left again (a weak ``X``,
    a ``G`` obligation) emits an :class:`EarlyAcceptanceWarning`.

    >>> run = train(line_world(4), "F goal", ["F goal", "!goal"], steps=500, seed=0)
    >>> run.tasks, run.final_success
    (('Fgoal', 'Fgoal', '!goal'), (True, True, True))
    >>> run.bank.sharing()                  # the two copies of F goal share one Q table
    {'per_task_total': 2, 'distinct': 1, 'shared': 1}
    >>> train(line_world(4), "G !goal", [], steps=10)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a target task that the start cell's label does not decide, got G!goal (satisfied at the start)
    """
    if args:
        if len(args) > len(_POSITIONAL):
            raise ConfigError(f"expected at most {3 + len(_POSITIONAL)} positional arguments, got {3 + len(args)}")
        warnings.warn(
            f"passing {', '.join(_POSITIONAL[:len(args)])} by position is deprecated; "
            "pass them as keywords (train(env, target, aux, behaviour=..., config=..., seed=...))",
            DeprecationWarning,
            stacklevel=2,
        )
        given = dict(zip(_POSITIONAL, args))
        behaviour = given.get("behaviour", behaviour)
        config = given.get("config", config)
        seed = given.get("seed", seed)
    if steps is not None:
        base = config if config is not None else TrainConfig()
        if not isinstance(base, TrainConfig):
            raise ConfigError(f"expected config a TrainConfig, got {type(base).__name__}")
        config = base.replace(steps=steps)
    persistence.check_every(checkpoint_every)
    if checkpoint_path is not None:
        _as_checkpoint_path(checkpoint_path)           # fail before training, not at the first save
    if checkpoint_every is not None and checkpoint_path is None:
        raise ConfigError(f"expected a checkpoint_path with checkpoint_every={checkpoint_every}, got none")
    trainer = Trainer.create(env, target, aux_tasks, behaviour, config, seed, warm_start, labeller=labeller, route=route)
    return trainer.run(progress=progress, checkpoint_path=checkpoint_path, checkpoint_every=checkpoint_every)


def resume(
    env: Any,
    checkpoint_path: str | os.PathLike[str],
    steps: int | None = None,
    *,
    labeller: Any = None,
    progress: Progress | None = None,
    checkpoint_every: int | None = None,
) -> TrainingRun:
    """Continue a saved run to ``steps`` total steps (default: its configured ``steps``).

    On the array route the continued run equals the uninterrupted one bit for bit. On the
    step route the env's own state is not in the checkpoint: the resumed run starts a new
    episode at a reset (see :meth:`Trainer.load`; ``labeller`` for a labeller that cannot
    be imported by name). It saves to the same checkpoint every ``checkpoint_every`` steps
    (if given) and at the end.

    >>> import tempfile, pathlib
    >>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "run.ckpt"
    >>> cfg = TrainConfig(steps=300, eval_interval=100)
    >>> _ = train(line_world(4), "F goal", config=cfg, checkpoint_path=path)
    >>> resumed = resume(line_world(4), path, steps=600)
    >>> whole = train(line_world(4), "F goal", config=cfg.replace(steps=600))
    >>> bool((resumed.bank.q == whole.bank.q).all()), resumed.curves.steps.tolist()
    (True, [0, 100, 200, 300, 400, 500, 600])
    >>> tmp.cleanup()
    """
    trainer = Trainer.load(env, checkpoint_path, labeller=labeller)
    if steps is not None:
        check_int("steps", steps, trainer.step, " (the checkpoint's step)")
    return trainer.run(steps, progress=progress, checkpoint_path=checkpoint_path, checkpoint_every=checkpoint_every)
