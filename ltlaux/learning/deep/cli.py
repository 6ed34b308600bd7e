"""``ltlaux train --learner deep ...``: the counterfactual DQN from the command line.

The options are those of ``ltlaux train`` (``--steps``, ``--seed``, ``--gamma``,
``--epsilon``, ``--horizon``, ``--eval-interval``, ``--behaviour``, ``--aux``,
``--aux-from-generate``, ``--aux-random``, ``--map``, ``--objects``, ``--checkpoint``,
``--checkpoint-every``, ``--resume``, ``--json``, ``--no-progress``); the defaults are
:class:`~ltlaux.learning.deep.DeepConfig`'s (a smaller budget than the tabular learner's).
``--alpha``, ``--q-init`` and ``--warm-start`` belong to the tabular learner.

>>> import contextlib, io, json
>>> from ltlaux.cli import main
>>> out = io.StringIO()
>>> with contextlib.redirect_stdout(out):
...     code = main(["train", "F fridge", "--learner", "deep", "--steps", "300", "--eval-interval", "300",
...                  "--horizon", "30", "--no-progress", "--json"])
>>> report = json.loads(out.getvalue())
>>> code, report["steps"], report["tasks"][0]["optimal_steps"], report["automaton_states"]
(0, 300, 23, 1)
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

__all__ = ["run_deep", "format_deep_run"]


def _config(args: argparse.Namespace) -> Any:
    from ltlaux.learning.deep import DeepConfig

    changes = {}
    for name in ("steps", "seed", "gamma", "epsilon", "horizon", "eval_interval"):
        value = getattr(args, name, None)
        if value is not None:
            changes[name] = value
    return DeepConfig(**changes)


def run_deep(args: argparse.Namespace) -> int:
    """Run ``ltlaux train --learner deep``; print a table (or JSON); return the exit code.

    >>> import contextlib, io
    >>> from ltlaux.cli import main
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err):
    ...     code = main(["train", "F fridge", "--learner", "deep", "--alpha", "0.5"])
    >>> code, err.getvalue().strip()
    (2, 'ltlaux train: error: expected no --alpha with --learner deep (a tabular option), got 0.5')
    """
    import homegrid

    from ltlaux.commands.train import _bar, _tasks
    from ltlaux.learning.deep import DeepTrainer
    from ltlaux.errors import ConfigError

    for name in ("alpha", "q_init", "warm_start"):
        if getattr(args, name, None) is not None:
            raise ConfigError(f"expected no --{name.replace('_', '-')} with --learner deep (a tabular option), "
                              f"got {getattr(args, name)}")
    # the FORMULA/--resume/--checkpoint checks are ltlaux.commands.train.run's, made before it calls this
    if args.resume is not None:
        trainer = DeepTrainer.load(args.resume)
        total = args.steps if args.steps is not None else trainer.config.steps
        if not isinstance(total, int) or total < trainer.step:
            raise ConfigError(f"expected --steps >= {trainer.step} (the checkpoint's step), got {total}")
        path = args.resume
    else:
        env = homegrid.make(map_path=args.map_path, objects_path=args.objects_path, max_episode_steps=None)
        cfg = _config(args)
        target, aux = _tasks(args, env)
        trainer = DeepTrainer.create(env, target, aux, args.behaviour or "epsilon-greedy", cfg)
        total, path = cfg.steps, args.checkpoint
    with _bar(args, total - trainer.step) as bar:
        result = trainer.run(total, progress=bar.update, checkpoint_path=path, checkpoint_every=args.checkpoint_every)
    if args.json:
        json.dump(result.to_dict(), sys.stdout, indent=1, allow_nan=False)
        print()
        return 0
    print(format_deep_run(result))
    return 0


def format_deep_run(run: Any) -> str:
    """A plain-text table of a :class:`~ltlaux.learning.deep.DeepRun`.

    >>> from ltlaux.learning.deep import DeepConfig, DeepCurves, DeepRun
    >>> import numpy as np
    >>> run = DeepRun(("Fa", "Fb"), "random", DeepConfig(), DeepCurves(np.array([0]), np.array([[True, False]]),
    ...               np.array([[3, 9]])), (True, False), (3, 9), (3, 4), 100, 5, 2, 300, 2.0, {}, 3)
    >>> print(format_deep_run(run))    # doctest: +NORMALIZE_WHITESPACE
    task    optimal steps  success  greedy steps  optimal
    target  3              yes      3             yes
    aux 1   4              no       9             no
    auxiliary tasks solved greedily: 0/1 (0 at the optimum)
    steps 100, episodes 5 (2 satisfied the behaviour's task), behaviour random, seed 0
    network over 3 automaton states; 300 relabelled transitions stored; 50 steps/s
    tasks:
      target: F a
      aux 1: F b
    """
    opt = run.optimal_steps or (None,) * len(run.tasks)
    at_opt = run.optimal_success or (False,) * len(run.tasks)
    rows = [("task", "optimal steps", "success", "greedy steps", "optimal")]
    for i, (ok, n, d, k) in enumerate(zip(run.final_success, run.final_steps, opt, at_opt)):
        name = "target" if i == 0 else f"aux {i}"
        d_text = "-" if d is None else (str(d) if d >= 0 else "unreachable")
        rows.append((name, d_text, "yes" if ok else "no", str(n), "yes" if k else "no"))
    widths = [max(len(r[c]) for r in rows) for c in range(5)]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    if len(run.tasks) > 1:
        lines.append(f"auxiliary tasks solved greedily: {sum(run.final_success[1:])}/{len(run.tasks) - 1} "
                     f"({sum(at_opt[1:])} at the optimum)")
    rate = run.steps / run.seconds if run.seconds > 0 else float("nan")
    lines.append(f"steps {run.steps}, episodes {run.episodes} ({run.accepted_episodes} satisfied the behaviour's task), "
                 f"behaviour {run.behaviour}, seed {run.config.seed}")
    lines.append(f"network over {run.automaton_states} automaton states; {run.relabelled} relabelled transitions "
                 f"stored; {rate:,.0f} steps/s")
    lines.append("tasks:")
    from ltlaux.generation.tasks import format_formula

    lines += [f"  {'target' if i == 0 else f'aux {i}'}: {format_formula(f)}" for i, f in enumerate(run.tasks)]
    return "\n".join(lines)
