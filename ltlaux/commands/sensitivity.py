"""``ltlaux experiment sensitivity``: the claims over a grid of settings (phase table, heat map).

>>> import argparse
>>> sub = argparse.ArgumentParser().add_subparsers()
>>> add_sensitivity_parser(sub)
>>> sub.choices["sensitivity"].parse_args(["--q-init", "0,1"]).q_init
'0,1'
"""

from __future__ import annotations

import argparse
from typing import Any

from ltlaux.commands._experiment_args import add_env_arguments, check_arguments, parse_values
from ltlaux.commands._io import print_json, quiet_libraries

__all__ = ["add_sensitivity_parser", "grid_from_args"]


def grid_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~ltlaux.experiments.sensitivity.SensitivityGrid` of ``experiment sensitivity``.

    >>> from ltlaux.commands.experiment import register
    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> g = grid_from_args(p.parse_args(["experiment", "sensitivity", "--steps", "50k,2M", "--q-init", "0,1"]))
    >>> g.steps, g.q_init, g.seeds, len(g.settings())
    ((50000, 2000000), (0.0, 1.0), 5, 4)
    """
    from ltlaux.experiments.config import PaperConfig
    from ltlaux.experiments.sensitivity import SensitivityGrid

    conditions = tuple(c.strip() for c in args.conditions.split(",") if c.strip())
    env_id = getattr(args, "env_id", None)
    changes: dict[str, Any] = {"alpha": args.alpha, "gamma": args.gamma}
    if getattr(args, "task", None) is not None:
        changes["task"] = args.task
    if env_id is not None:
        changes.update(env_id=env_id, env_args=list(args.env_arg))
    if getattr(args, "labeller", None) is not None:
        changes["labeller"] = args.labeller
    if getattr(args, "wrappers", None):
        changes["wrappers"] = list(args.wrappers)
    if getattr(args, "check_tasks", True) is False:
        changes["check_tasks"] = False
    if args.context is None:
        args.context = "experience" if env_id is not None else "descriptions"
    base = PaperConfig(n_aux=args.n_aux, conditions=conditions, learner=args.learner).with_changes(**changes)
    return SensitivityGrid(
        scale=parse_values(args.scale, int, "--scale"), steps=parse_values(args.steps, int, "--steps"),
        horizon=parse_values(args.horizon, int, "--horizon"), epsilon=parse_values(args.epsilon, float, "--epsilon"),
        q_init=parse_values(args.q_init, float, "--q-init"), context=parse_values(args.context, str, "--context"),
        seeds=args.seeds, base_seed=args.base_seed, eval_points=args.eval_points, base=base)


def _run_sensitivity(args: argparse.Namespace) -> int:
    from ltlaux.experiments.report import finite_json
    from ltlaux.experiments.sensitivity import AXES, run_sensitivity
    from ltlaux.experiments.sensitivity_report import format_phase_table, write_sensitivity
    from ltlaux.errors import ConfigError

    check_arguments(args)
    if args.no_progress or args.json:
        quiet_libraries()
    grid = grid_from_args(args)
    x, _, y = args.axes.partition(",")
    x, y = x.strip(), y.strip()
    if x not in AXES or y not in AXES or x == y:
        raise ConfigError(f"expected two different axes among {AXES} as X,Y, got {args.axes!r} at --axes")
    backend = "dask" if args.dask else ("serial" if args.serial else "joblib")
    results = run_sensitivity(grid, backend=backend, n_jobs=args.jobs, address=args.dask,
                              progress=not args.no_progress)
    files = write_sensitivity(results, args.out, x=x, y=y)
    if args.json:
        payload = finite_json(results.to_dict())
        payload["files"] = files
        print_json(payload)
        return 0
    s = results.seconds
    print(format_phase_table(results))
    print()
    print("H holds, R reversed, ns not significant, NL not learned (both conditions at zero); the number is the "
          "effect (ours minus the other condition) on AUC; 'X / Y' gives AUC / final where they disagree.")
    print(f"{len(results.settings)} settings x {grid.seeds} seeds x {len(grid.base.conditions)} conditions = "
          f"{s['runs']:.0f} runs, backend {backend}: generation {s['generate']:.1f} s, training {s['train']:.1f} s, "
          f"total {s['total']:.1f} s")
    for key, path in files.items():
        print(f"wrote {key:<7} {path}")
    return 0


def add_sensitivity_parser(sub: Any) -> None:
    """Add ``sensitivity`` under ``ltlaux experiment`` (``sub``: the experiment's sub-parsers).

    >>> sub = argparse.ArgumentParser().add_subparsers()
    >>> add_sensitivity_parser(sub); sub.choices["sensitivity"].parse_args(["--learner", "deep"]).learner
    'deep'
    """
    sens = sub.add_parser("sensitivity", help="sweep the settings that decide the claims; phase table and heat map")
    sens.add_argument("--scale", default="1", help="house scales, comma-separated (default 1)")
    sens.add_argument("--steps", default="400k", help="step budgets, e.g. 50k,100k,400k,2M (default 400k)")
    sens.add_argument("--horizon", default="1000", help="episode horizons (default 1000)")
    sens.add_argument("--epsilon", default="0.1", help="ε values (default 0.1)")
    sens.add_argument("--q-init", default="0", help="initial Q values, e.g. 0,0.05,1 (default 0)")
    sens.add_argument("--context", default=None,
                      help="generation contexts, comma-separated: descriptions, names, masked, experience, hybrid "
                           "(default descriptions; experience with --env)")
    sens.add_argument("--task", default=None, help="target task (default: the paper's food task; needed with --env)")
    add_env_arguments(sens)
    sens.add_argument("--learner", choices=["tabular", "deep"], default="tabular",
                      help="tabular policy bank (default) or the counterfactual DQN, for every run of the grid")
    sens.add_argument("--alpha", type=float, default=0.5, help="α of every run (default 0.5)")
    sens.add_argument("--gamma", type=float, default=0.95, help="γ of every run (default 0.95)")
    sens.add_argument("--seeds", type=int, default=5, help="seeds per setting (default 5)")
    sens.add_argument("--base-seed", type=int, default=0, help="first seed (default 0)")
    sens.add_argument("--n-aux", type=int, default=20, help="auxiliary tasks per condition (default 20)")
    sens.add_argument("--eval-points", type=int, default=40, help="evaluations per run (default 40)")
    sens.add_argument("--conditions", default="ours,baseline1,baseline2,single",
                      help="comma-separated conditions (default all four)")
    sens.add_argument("--axes", default="steps,q_init", help="X,Y axes of the heat map (default steps,q_init)")
    sens.add_argument("--out", default="out/sensitivity", help="output folder (default out/sensitivity)")
    sens.add_argument("--jobs", type=int, default=2, help="worker processes for joblib (default 2)")
    sens.add_argument("--dask", metavar="ADDRESS", default=None, help="run on this Dask scheduler")
    sens.add_argument("--serial", action="store_true", help="run in this process (no workers)")
    sens.add_argument("--no-progress", action="store_true", help="no progress bar")
    sens.add_argument("--json", action="store_true", help="print the results as JSON")
    sens.set_defaults(func=_run_sensitivity)
