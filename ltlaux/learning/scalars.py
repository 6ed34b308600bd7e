"""TensorBoard scalars of a run (``train(..., tensorboard=DIR)``, ``ltlaux train --tensorboard DIR``; extra ``tensorboard``).

What Stable-Baselines3 users look for, under the same kind of names, for either learner:

- ``rollout/epsilon``, ``rollout/episodes``, ``rollout/accepted_fraction`` (finished
  training episodes that satisfied the behaviour's task) after every stretch
  (``chunk_steps``);
- ``time/steps_per_second`` (environment steps of the stretch over its wall time);
- ``train/loss`` (the deep learner's mean Huber loss over the stretch's updates) and
  ``train/updates``;
- ``eval/success/NN`` (greedy success rate of task ``NN``, ``00`` the target; the tasks'
  formulas are the text summary ``tasks``), ``eval/target_success`` and
  ``eval/aux_success`` (the mean over the auxiliary tasks) at every evaluation.

The x-axis is the run's environment step. Files are TensorBoard's own event files
(``torch.utils.tensorboard``); read them with TensorBoard or its ``EventAccumulator``.

>>> import tempfile, pathlib
>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning import TrainConfig, train
>>> d = tempfile.TemporaryDirectory()
>>> _ = train(line_world(4), "F goal", ["F goal"], config=TrainConfig(steps=200, eval_interval=100), tensorboard=d.name)
>>> from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
>>> acc = EventAccumulator(d.name); _ = acc.Reload()
>>> [e.step for e in acc.Scalars("eval/target_success")], "time/steps_per_second" in acc.Tags()["scalars"]
([0, 100, 200], True)
>>> d.cleanup()
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError

__all__ = ["ScalarLog", "log_to", "logging_to"]


class ScalarLog:
    """A TensorBoard writer fed by the trainer: :meth:`stretch` after each stretch,
    :meth:`evaluation` after each evaluation, :meth:`close` at the end of a run.

    >>> ScalarLog.__name__
    'ScalarLog'
    """

    @staticmethod
    def check(directory: str | os.PathLike[str]) -> None:
        """Fail early: the package is missing, or ``directory`` is a file.

        >>> ScalarLog.check("/dev/null")
        Traceback (most recent call last):
        ...
        ltlaux.errors.ConfigError: expected --tensorboard a directory, got '/dev/null' (not a directory)
        """
        path = os.fspath(directory)
        if os.path.exists(path) and not os.path.isdir(path):
            raise ConfigError(f"expected --tensorboard a directory, got {path!r} (not a directory)")
        try:
            import tensorboard  # noqa: F401
        except ImportError as exc:
            raise ConfigError(f"expected the tensorboard package for tensorboard= / --tensorboard (pip install "
                              f"'ltlaux[tensorboard]'), got {type(exc).__name__}: {exc}") from None

    def __init__(self, directory: str | os.PathLike[str]) -> None:
        self.check(directory)
        from torch.utils.tensorboard import SummaryWriter

        path = os.fspath(directory)
        self.writer = SummaryWriter(log_dir=path)
        self.directory = path
        self._clock = time.perf_counter()
        self._tasks_written = False

    def stretch(self, trainer: Any, steps: int) -> None:
        """After a stretch of ``steps`` steps: exploration, episodes, throughput, the loss."""
        now = time.perf_counter()
        seconds, self._clock = now - self._clock, now
        w, step, cfg = self.writer, trainer.step, trainer.config
        eps = cfg.epsilon_at(step) if hasattr(cfg, "epsilon_at") else float(cfg.epsilon)
        w.add_scalar("rollout/epsilon", eps, step)
        w.add_scalar("rollout/episodes", trainer.episodes, step)
        if trainer.episodes:
            w.add_scalar("rollout/accepted_fraction", trainer.accepted_episodes / trainer.episodes, step)
        if seconds > 0:
            w.add_scalar("time/steps_per_second", steps / seconds, step)
        loss = getattr(trainer.learner, "take_loss", None)
        if loss is not None:
            mean = loss()
            if mean is not None:
                w.add_scalar("train/loss", mean, step)
            w.add_scalar("train/updates", trainer.learner.updates, step)

    def evaluation(self, trainer: Any, success: np.ndarray) -> None:
        """After an evaluation: each task's greedy success rate, the target's and the auxiliary mean."""
        w, step = self.writer, trainer.step
        if not self._tasks_written:
            w.add_text("tasks", "\n\n".join(f"{k:02d}: `{t}`" for k, t in enumerate(trainer.bank.tasks)), 0)
            self._tasks_written = True
        rates = np.asarray(success, dtype=np.float64)
        for k, rate in enumerate(rates.tolist()):
            w.add_scalar(f"eval/success/{k:02d}", rate, step)
        w.add_scalar("eval/target_success", float(rates[0]), step)
        if len(rates) > 1:
            w.add_scalar("eval/aux_success", float(rates[1:].mean()), step)
        w.flush()

    def close(self) -> None:
        """Write everything out and close the files."""
        self.writer.flush()
        self.writer.close()


def log_to(trainer: Any, directory: str | os.PathLike[str]) -> ScalarLog:
    """Attach a :class:`ScalarLog` writing to ``directory`` to ``trainer`` (the evaluation it
    already holds at its current step is written first); close it when the run ends.

    >>> import tempfile
    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import Trainer
    >>> with tempfile.TemporaryDirectory() as d:
    ...     log = log_to(Trainer.create(line_world(3), "F goal"), d); log.close(); type(log).__name__
    'ScalarLog'
    """
    log = ScalarLog(directory)
    trainer.scalars = log
    if trainer.curve_success and trainer.curve_steps[-1] == trainer.step:
        log.evaluation(trainer, trainer.curve_success[-1])
    return log


@contextmanager
def logging_to(trainer: Any, directory: str | os.PathLike[str] | None) -> Iterator[ScalarLog | None]:
    """:func:`log_to` for the ``with`` block, closed at its end however it ends; ``None``: no
    TensorBoard (the block runs as it is). A ``with`` adds no frame to the run's warnings.

    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import Trainer
    >>> with logging_to(Trainer.create(line_world(3), "F goal"), None) as log:
    ...     log is None
    True
    """
    log = None if directory is None else log_to(trainer, directory)
    try:
        yield log
    finally:
        if log is not None:
            log.close()
