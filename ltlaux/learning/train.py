"""The entry points: :func:`train` a target and its auxiliary tasks at once, :func:`resume` a run.

Data first, options keyword-only: ``train(env, target, aux_tasks, *, learner=None,
labeller=None, behaviour=..., config=..., seed=..., ...)``, for both learners: the
tabular policy bank (``TrainConfig``) and the counterfactual DQN (``DeepConfig``); the
config's type decides, or ``learner="tabular" | "deep"``. The loop is
:class:`~ltlaux.learning.Trainer`, results :mod:`ltlaux.learning.results`, files
:mod:`ltlaux.learning.persistence`.

>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning import TrainConfig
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

from ltlaux._check import check_int
from ltlaux._moved import getattr_for
from ltlaux.errors import ConfigError
from ltlaux.learning import persistence
from ltlaux.learning.behaviour import Behaviour
from ltlaux.learning.checkpoint import checkpoint_path as _as_checkpoint_path
from ltlaux.learning.config import RunConfig
from ltlaux.learning.results import TrainingRun
from ltlaux.learning.scalars import ScalarLog, logging_to
from ltlaux.learning.start import resolve_learner
from ltlaux.learning.trainer import Progress, Trainer

__all__ = ["resume", "train"]

_POSITIONAL = ("behaviour", "config", "seed")


def train(
    env: Any,
    target: Any,
    aux_tasks: Iterable[Any] = (),
    *args: Any,
    learner: str | None = None,
    labeller: Any = None,
    behaviour: str | Behaviour = "epsilon-greedy",
    config: RunConfig | None = None,
    seed: int | None = None,
    steps: int | None = None,
    route: str = "auto",
    warm_start: Any = None,
    features: Any = None,
    progress: Progress | None = None,
    checkpoint_path: str | os.PathLike[str] | None = None,
    checkpoint_every: int | None = None,
    tensorboard: str | os.PathLike[str] | None = None,
) -> TrainingRun:
    """Learn ``target`` and every auxiliary task at once from one behaviour's experience.

    - ``env``: a Gymnasium env with ``Discrete`` actions, or a world of exact arrays
      (:class:`~ltlaux.learning.WorldLike`, tabular learner);
    - ``target``, ``aux_tasks``: formulas, strings, objects with ``.formula``, DFAs or
      reward machines (anything with ``tables(letters)``, rewards per transition);
    - ``learner``: ``"tabular"`` (a Q table per automaton state; discrete or hashable
      observations) or ``"deep"`` (one network; any observation space the features read,
      :mod:`ltlaux.learning.deep.features`); by default the config's type decides
      (``TrainConfig`` or ``DeepConfig``), else tabular;
    - ``labeller``: ``(obs, info) -> frozenset`` of propositions (default
      ``info["propositions"]``, see :mod:`ltlaux.envs.labelling`); giving one means the step route;
    - ``route``: ``"auto"`` (exact arrays when the env has them, no wrapper changes its
      dynamics and the learner is tabular, else its ``step``), ``"arrays"`` or ``"step"``;
    - ``behaviour``: ``"epsilon-greedy"`` (on the target), ``"random"``, ``"round-robin"``,
      or a :class:`~ltlaux.learning.Behaviour`;
    - ``config``: :class:`~ltlaux.learning.TrainConfig` or
      :class:`~ltlaux.learning.deep.config.DeepConfig` (defaults if ``None``); ``seed`` and
      ``steps`` override its ``seed`` and ``steps``;
    - ``warm_start`` (tabular): a :class:`~ltlaux.learning.PolicyBank` or checkpoint path;
      states with equal residual keys start from its Q tables;
    - ``features`` (deep): a :class:`~ltlaux.learning.deep.features.Features` or a callable
      ``obs -> vector`` (default: from the observation space);
    - ``progress``: called with the number of steps of each finished stretch;
    - ``checkpoint_path`` / ``checkpoint_every``: save the run atomically as it goes
      (continue it with :func:`resume`; a step-route run resumes at a new episode);
      ``checkpoint_every`` needs a ``checkpoint_path``;
    - ``tensorboard``: a directory for TensorBoard scalars (success per task, loss, epsilon,
      steps/s: :mod:`ltlaux.learning.scalars`; extra ``tensorboard``).

    ``behaviour``, ``config`` and ``seed`` given by position still work for one release,
    with a ``DeprecationWarning``. A task whose acceptance can be left again (a weak ``X``,
    a ``G`` obligation) emits an :class:`~ltlaux.learning.EarlyAcceptanceWarning`.

    >>> from ltlaux.envs.examples import line_world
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
    learner, config = resolve_learner(learner, config)
    if steps is not None:
        config = config.replace(steps=steps)
    persistence.check_every(checkpoint_every)
    if checkpoint_path is not None:
        _as_checkpoint_path(checkpoint_path)           # fail before training, not at the first save
    if checkpoint_every is not None and checkpoint_path is None:
        raise ConfigError(f"expected a checkpoint_path with checkpoint_every={checkpoint_every}, got none")
    if tensorboard is not None:
        ScalarLog.check(tensorboard)                    # fail before training, not at the first write
    trainer = Trainer.create(env, target, aux_tasks, behaviour, config, seed, warm_start, labeller=labeller,
                             route=route, learner=learner, features=features)
    with logging_to(trainer, tensorboard):
        return trainer.run(progress=progress, checkpoint_path=checkpoint_path, checkpoint_every=checkpoint_every)


def resume(
    env: Any,
    checkpoint_path: str | os.PathLike[str],
    steps: int | None = None,
    *,
    labeller: Any = None,
    features: Any = None,
    progress: Progress | None = None,
    checkpoint_every: int | None = None,
    tensorboard: str | os.PathLike[str] | None = None,
) -> TrainingRun:
    """Continue a saved run of either learner to ``steps`` total steps (default: its configured ``steps``).

    On the array route the continued run equals the uninterrupted one bit for bit. On the
    step route the env's own state is not in the checkpoint: the resumed run starts a new
    episode at a reset (see :meth:`Trainer.load`; ``labeller`` for a labeller that cannot
    be imported by name, ``features`` for a deep run's own features). It saves to the same
    checkpoint every ``checkpoint_every`` steps (if given) and at the end.

    >>> import tempfile, pathlib
    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import TrainConfig
    >>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "run.ckpt"
    >>> cfg = TrainConfig(steps=300, eval_interval=100)
    >>> _ = train(line_world(4), "F goal", config=cfg, checkpoint_path=path)
    >>> resumed = resume(line_world(4), path, steps=600)
    >>> whole = train(line_world(4), "F goal", config=cfg.replace(steps=600))
    >>> bool((resumed.bank.q == whole.bank.q).all()), resumed.curves.steps.tolist()
    (True, [0, 100, 200, 300, 400, 500, 600])
    >>> tmp.cleanup()
    """
    if tensorboard is not None:
        ScalarLog.check(tensorboard)
    trainer = Trainer.load(env, checkpoint_path, labeller=labeller, features=features)
    if steps is not None:
        check_int("steps", steps, trainer.step, " (the checkpoint's step)")
    with logging_to(trainer, tensorboard):
        return trainer.run(steps, progress=progress, checkpoint_path=checkpoint_path, checkpoint_every=checkpoint_every)


#: Names this module used to re-export (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)
