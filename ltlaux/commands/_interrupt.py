"""Long work on the command line that Ctrl-C stops cleanly: the run is saved and the command says how far it got.

The run advances in stretches; Ctrl-C sets a flag that the progress callback reads at the
end of the current stretch, so the saved checkpoint is a state the run can continue from.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ltlaux.commands._io import progress_enabled

__all__ = ["advance_interruptibly", "progress_bar", "resume_command"]


def progress_bar(args: argparse.Namespace, total: int, desc: str = "train") -> Any:
    """A tqdm bar on stderr of ``total`` steps, silent with ``--json`` or ``--no-progress``.

    >>> import argparse
    >>> progress_bar(argparse.Namespace(json=True, no_progress=False), 5).disable
    True
    """
    from tqdm import tqdm

    return tqdm(total=total, unit="step", unit_scale=True, file=sys.stderr, disable=not progress_enabled(args),
                desc=desc, dynamic_ncols=True)


class _Interrupted(Exception):
    """Raised from the progress callback after Ctrl-C: the run is between two stretches."""


def advance_interruptibly(args: argparse.Namespace, trainer: Any, total: int, save_to: str | None) -> Any:
    """Run to ``total`` steps; on Ctrl-C or SIGTERM save a final checkpoint (if any) and say how many steps it holds.

    Ctrl-C (or SIGTERM) only sets a flag; the run stops at the end of the current stretch
    (at most ``chunk_steps`` steps, after its evaluation), where the saved state resumes
    bit-identically. A second signal interrupts at once. When the env or the labeller fails
    (:class:`~ltlaux.errors.EnvError`), the run so far is saved first and the error says
    where. Returns the run's result, or ``None`` when it was interrupted.

    >>> import argparse
    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import TrainConfig, Trainer
    >>> args = argparse.Namespace(json=True, no_progress=True, checkpoint_every=None)
    >>> advance_interruptibly(args, Trainer.create(line_world(3), "F goal", config=TrainConfig(steps=10)), 10, None).steps
    10
    """
    import signal

    from ltlaux.errors import EnvError

    asked: list[int] = []

    def on_signal(signum: int, frame: Any) -> None:
        if asked:
            raise KeyboardInterrupt
        asked.append(signum)

    previous: dict[int, Any] = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            previous[sig] = signal.signal(sig, on_signal)
        except ValueError:      # not the main thread: the signals keep their default meaning
            pass
    try:
        with progress_bar(args, total - trainer.step) as bar:
            def progress(n: int) -> None:
                bar.update(n)
                if asked:
                    raise _Interrupted
            return trainer.run(total, progress=progress, checkpoint_path=save_to,
                               checkpoint_every=args.checkpoint_every)
    except _Interrupted:
        how = "terminated (SIGTERM)" if asked and asked[0] == signal.SIGTERM else "interrupted"
        if save_to is not None:
            trainer.save(save_to)
            print(f"ltlaux train: {how} at step {trainer.step} of {total}; saved a checkpoint holding "
                  f"{trainer.step} steps to {save_to} (continue with: {resume_command(args, save_to)})",
                  file=sys.stderr)
        else:
            print(f"ltlaux train: {how} at step {trainer.step} of {total}; nothing saved (no --checkpoint)",
                  file=sys.stderr)
        return None
    except EnvError as exc:
        if save_to is None:
            raise EnvError(f"{exc}; stopped at step {trainer.step} of {total}, nothing saved (no --checkpoint)") \
                from None
        trainer.save(save_to)
        raise EnvError(f"{exc}; saved a checkpoint holding {trainer.step} steps to {save_to}") from None
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def resume_command(args: argparse.Namespace, path: str) -> str:
    """The command that continues a saved run: ``--resume`` with the env's own flags, which
    a resume needs again (the env is made, not saved).

    >>> import argparse
    >>> resume_command(argparse.Namespace(env_id=None), "run.ckpt")
    'ltlaux train --resume run.ckpt'
    >>> ns = argparse.Namespace(env_id="FrozenLake-v1", env_arg=["is_slippery=false"], labeller="m:f", wrappers=[])
    >>> resume_command(ns, "run.ckpt")
    'ltlaux train --resume run.ckpt --env FrozenLake-v1 --env-arg is_slippery=false --labeller m:f'
    """
    import shlex

    words = ["ltlaux", "train", "--resume", path]
    if getattr(args, "env_id", None):
        words += ["--env", args.env_id]
        for a in getattr(args, "env_arg", None) or []:
            words += ["--env-arg", a]
        if getattr(args, "labeller", None):
            words += ["--labeller", args.labeller]
        for w in getattr(args, "wrappers", None) or []:
            words += ["--wrapper", w]
    if getattr(args, "map_path", None):
        words += ["--map", args.map_path]
    if getattr(args, "objects_path", None):
        words += ["--objects", args.objects_path]
    return " ".join(shlex.quote(w) for w in words)
