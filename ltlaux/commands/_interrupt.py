"""Long work on the command line that Ctrl-C stops cleanly: the run is saved and the command says how far it got.

The run advances in stretches; Ctrl-C sets a flag that the progress callback reads at the
end of the current stretch, so the saved checkpoint is a state the run can continue from.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ltlaux.commands._io import progress_enabled

__all__ = ["advance_interruptibly", "progress_bar"]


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
    """Run to ``total`` steps; on Ctrl-C save a final checkpoint (if any) and say how many steps it holds.

    Ctrl-C only sets a flag; the run stops at the end of the current stretch (at most
    ``chunk_steps`` steps, after its evaluation), where the saved state resumes
    bit-identically. A second Ctrl-C interrupts at once. Returns the run's result, or
    ``None`` when it was interrupted.

    >>> import argparse
    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import TrainConfig, Trainer
    >>> args = argparse.Namespace(json=True, no_progress=True, checkpoint_every=None)
    >>> advance_interruptibly(args, Trainer.create(line_world(3), "F goal", config=TrainConfig(steps=10)), 10, None).steps
    10
    """
    import signal

    asked: list[int] = []

    def on_sigint(signum: int, frame: Any) -> None:
        if asked:
            raise KeyboardInterrupt
        asked.append(signum)

    try:
        previous = signal.signal(signal.SIGINT, on_sigint)
    except ValueError:          # not the main thread: Ctrl-C keeps its default meaning
        previous = None
    try:
        with progress_bar(args, total - trainer.step) as bar:
            def progress(n: int) -> None:
                bar.update(n)
                if asked:
                    raise _Interrupted
            return trainer.run(total, progress=progress, checkpoint_path=save_to,
                               checkpoint_every=args.checkpoint_every)
    except _Interrupted:
        if save_to is not None:
            trainer.save(save_to)
            print(f"ltlaux train: interrupted at step {trainer.step} of {total}; saved a checkpoint holding "
                  f"{trainer.step} steps to {save_to} (continue with: ltlaux train --resume {save_to})",
                  file=sys.stderr)
        else:
            print(f"ltlaux train: interrupted at step {trainer.step} of {total}; nothing saved (no --checkpoint)",
                  file=sys.stderr)
        return None
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
