"""``ltlaux experiment paper``: reproduce the paper's experiment and figures.

>>> from ltlaux.cli import build_parser
>>> args = build_parser().parse_args(["experiment", "paper", "--fast", "--seeds", "2"])
>>> config_from_args(args).seeds, config_from_args(args).train.steps
(2, 300000)
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ltlaux._moved import getattr_for
from ltlaux.commands._experiment_args import add_env_arguments, check_arguments, parse_values
from ltlaux.commands.worlds import add_worlds_parser
from ltlaux.commands._io import int_at_least, print_json, quiet_libraries
from ltlaux.commands.sensitivity import add_sensitivity_parser

__all__ = ["add_paper_arguments", "config_from_args", "register", "run_and_report"]


def add_paper_arguments(p: argparse.ArgumentParser, *, out_default: str, fast: bool = True) -> None:
    """The options shared by ``experiment paper`` and ``demo``.

    >>> p = argparse.ArgumentParser()
    >>> add_paper_arguments(p, out_default="out/x")
    >>> p.parse_args([]).out, p.parse_args(["--dask", "tcp://127.0.0.1:8786"]).dask
    ('out/x', 'tcp://127.0.0.1:8786')
    """
    p.add_argument("--seeds", type=int, default=None,
                   help="number of seeds (default 7; 3 with --fast)" if fast else "number of seeds (default 3)")
    p.add_argument("--base-seed", type=int_at_least(0), default=0, help="first seed (default 0)")
    p.add_argument("--steps", type=int_at_least(0), default=None,
                   help="environment steps per run (default on a house: the built-in house's budget per reachable "
                        "cell, to the nearest 100,000: " + ("400,000 there, 300,000 with --fast)" if fast else
                                                             "300,000 there)"))
    p.add_argument("--eval-interval", type=int_at_least(1), default=None, help="steps between greedy evaluations")
    p.add_argument("--eval-episodes", type=int_at_least(1), default=None, metavar="N",
                   help="greedy rollouts per task at each evaluation, curves and claims from their mean (default 1 "
                        "where the env is known deterministic, else 10)")
    p.add_argument("--n-aux", type=int, default=20, help="auxiliary tasks per condition (default 20)")
    p.add_argument("--task", default=None, help="target task (default: the paper's food task)")
    p.add_argument("--conditions", default=None,
                   help="comma-separated subset of ours,baseline1,baseline2,single")
    p.add_argument("--epsilon", type=float, default=None, help="ε of the ε-greedy behaviour (default 0.1)")
    p.add_argument("--alpha", type=float, default=None, help="Q-learning step size α (default 0.5)")
    p.add_argument("--gamma", type=float, default=None, help="discount γ (default 0.95)")
    p.add_argument("--horizon", type=int, default=None, help="steps per episode before a restart (default 1000)")
    p.add_argument("--q-init", type=float, default=None, help="initial value of every Q entry (default 0.001; the paper's is 0)")
    p.add_argument("--override", action="append", default=[], metavar="COND.FIELD=VALUE",
                   help="a setting for one condition only, e.g. baseline1.q_init=1 (fields: epsilon, alpha, "
                        "gamma, horizon, q_init; repeatable)")
    p.add_argument("--names-only", action="store_true", help="generate aux tasks from object names (ablation)")
    p.add_argument("--context", default=None,
                   choices=["descriptions", "names", "masked", "experience", "hybrid"],
                   help="where the similarity of eq. (5) comes from for the condition ours (default hybrid; "
                        "descriptions is the paper's; experience/hybrid explore the house first, see docs/context.md)")
    p.add_argument("--explore-steps", type=int, default=None, metavar="N",
                   help="exploration budget of the experience and hybrid contexts (default 10,000 steps per seed)")
    p.add_argument("--map", default=None, help="a map file of your own (with --objects and --task)")
    p.add_argument("--objects", default=None, help="the objects (TOML) file of --map")
    p.add_argument("--scale", type=int, default=1,
                   help="blow every cell of the house up to a KxK block (costlier exploration; default 1)")
    p.add_argument("--out", default=out_default, help=f"output folder (default {out_default})")
    p.add_argument("--resume", metavar="DIR", default=None,
                   help="continue the experiment saved in DIR/partial.json (every finished run is saved there as "
                        "it ends; Ctrl-C says so), writing the outputs into DIR")
    p.add_argument("--jobs", type=int, default=2, help="worker processes for joblib (>= 1, default 2)")
    p.add_argument("--dask", metavar="ADDRESS", default=None, help="run the seeds on this Dask scheduler")
    p.add_argument("--serial", action="store_true", help="run in this process (no workers)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the results as JSON")


def config_from_args(args: argparse.Namespace) -> Any:
    """The :class:`PaperConfig` the parsed options ask for (``--fast`` starts from the reduced one).

    >>> p = argparse.ArgumentParser()
    >>> add_paper_arguments(p, out_default="o")
    >>> config_from_args(p.parse_args(["--conditions", "ours, single", "--steps", "1000"])).conditions
    ('ours', 'single')
    >>> cfg = config_from_args(p.parse_args(["--q-init", "1", "--override", "baseline1.q_init=0.05"]))
    >>> cfg.train.q_init, cfg.train_for("baseline1").q_init
    (1.0, 0.05)
    """
    from ltlaux.experiments.config import PaperConfig, fast_config

    base = fast_config() if getattr(args, "fast", False) else PaperConfig()
    changes: dict[str, Any] = {"base_seed": args.base_seed, "n_aux": args.n_aux, "names_only": args.names_only,
                               "map_path": args.map, "objects_path": args.objects, "scale": args.scale,
                               "overrides": list(args.override)}
    for name in ("seeds", "steps", "eval_interval", "eval_episodes", "task", "epsilon", "alpha", "gamma", "horizon", "q_init",
                 "context", "explore_steps"):
        value = getattr(args, name, None)
        if value is not None:
            changes[name] = value
    if args.names_only and "context" not in changes:
        changes["context"] = "descriptions"    # the paper's ablation: its context, names for texts
    if args.conditions:
        changes["conditions"] = tuple(c.strip() for c in args.conditions.split(",") if c.strip())
    env_id = getattr(args, "env_id", None)
    if env_id is not None:
        changes["env_id"] = env_id
        changes.setdefault("context", "experience")      # an arbitrary env has no descriptions to embed
    if getattr(args, "env_arg", None):
        changes["env_args"] = list(args.env_arg)
    if getattr(args, "labeller", None) is not None:
        changes["labeller"] = args.labeller
    if getattr(args, "wrappers", None):
        changes["wrappers"] = list(args.wrappers)
    if getattr(args, "check_tasks", True) is False:
        changes["check_tasks"] = False
    from ltlaux.commands.train import deep_options

    deep = deep_options(args)                 # refused with the tabular learner
    if getattr(args, "learner", "tabular") == "deep":
        from ltlaux.experiments.config import DEEP_BUDGET

        changes["learner"] = "deep"
        for name, value in DEEP_BUDGET.items():
            changes.setdefault(name, value)
        if deep:
            changes["deep"] = tuple(deep.items())
    cfg = base.with_changes(**changes)
    if getattr(args, "steps", None) is None and cfg.env_id is None and cfg.learner == "tabular":
        cfg = cfg.with_house_budget()     # the same steps per reachable cell as the built-in house's budget
    return cfg


#: The flags that define an experiment, with their defaults: ``--resume`` takes them from the saved file.
_CONFIG_FLAGS: dict[str, Any] = {
    "seeds": None, "base_seed": 0, "steps": None, "eval_interval": None, "eval_episodes": None, "n_aux": 20,
    "task": None, "conditions": None, "epsilon": None, "alpha": None, "gamma": None, "horizon": None,
    "q_init": None, "override": [], "names_only": False, "context": None, "explore_steps": None, "map": None,
    "objects": None, "scale": 1, "fast": False, "learner": "tabular", "env_id": None, "env_arg": [],
    "labeller": None, "wrappers": [], "check_tasks": True, "best_vs_best": None,
    "features": None, "num_envs": None, "vector": None, "device": None, "batch_size": None, "train_every": None,
    "gradient_steps": None, "hidden": None, "lr": None, "buffer_size": None, "learning_starts": None,
    "epsilon_decay_steps": None, "optimism": None, "optimism_power": None, "shaping": None,
    "head": None, "advantage": None, "double": None,
}


def _resumed(args: argparse.Namespace) -> tuple[Any, Any, Any]:
    """The configuration, auxiliary tasks and finished runs of ``--resume DIR``; a flag that
    would change the experiment is refused by name."""
    from ltlaux.errors import ConfigError
    from ltlaux.experiments.partial import read_partial

    for name, default in _CONFIG_FLAGS.items():
        value = getattr(args, name, default)
        if value != default and not (name == "fast" and getattr(args, "command", "") == "demo"):
            flag = "--" + {"env_id": "env", "wrappers": "wrapper"}.get(name, name).replace("_", "-")
            raise ConfigError(f"expected no {flag} with --resume (the saved experiment's settings are used), "
                              f"got {value!r}")
    return read_partial(args.resume)


def _run_saving(args: argparse.Namespace, cfg: Any, backend: str, resumed: tuple[Any, Any, Any] | None = None) -> Any:
    """``run_paper`` writing every finished run to ``OUT/partial.json``; on Ctrl-C or SIGTERM
    say how many runs are saved and how to continue, and return ``None``."""
    import signal
    from pathlib import Path

    from ltlaux.experiments.paper import run_paper
    from ltlaux.experiments.partial import PARTIAL_NAME

    out = Path(args.out)
    aux_sets, done = None, ()
    if getattr(args, "resume", None) is not None:
        _, aux_sets, done = resumed if resumed is not None else _resumed(args)
    out.mkdir(parents=True, exist_ok=True)
    partial = out / PARTIAL_NAME
    total = cfg.seeds * len(cfg.conditions)

    def on_term(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_term)
    previous_int = signal.signal(signal.SIGINT, on_term)     # as train's: even where SIGINT came in ignored
    try:
        results = run_paper(cfg, backend=backend, n_jobs=args.jobs, address=args.dask,
                            progress=not args.no_progress, aux_sets=aux_sets, save_to=partial, done=done)
    except KeyboardInterrupt:
        from ltlaux.experiments.partial import read_partial

        try:
            saved = len(read_partial(out)[2])
        except Exception:  # noqa: BLE001 - interrupted before the first save: nothing to resume
            print("ltlaux experiment: interrupted before any run finished, nothing saved", file=sys.stderr)
            return None
        print(f"ltlaux experiment: interrupted: {saved} of {total} runs saved in {partial}; continue with: "
              f"ltlaux experiment paper --resume {out}", file=sys.stderr)
        return None
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)
    partial.unlink(missing_ok=True)        # every run is in runs.json now
    return results


def run_and_report(args: argparse.Namespace, cfg: Any = None) -> int:
    """Check the flags, run the sweep, write its outputs and print the summary (or JSON); return the exit code.

    ``cfg`` defaults to :func:`config_from_args` of ``args``, built after the flags' own
    checks (so their messages come first).

    >>> import tempfile, contextlib, io
    >>> from ltlaux.experiments.config import PaperConfig
    >>> p = argparse.ArgumentParser()
    >>> add_paper_arguments(p, out_default="o")
    >>> with tempfile.TemporaryDirectory() as d, contextlib.redirect_stdout(io.StringIO()) as out:
    ...     args = p.parse_args(["--out", d, "--serial", "--no-progress"])
    ...     cfg = PaperConfig(seeds=1, conditions=("single",)).with_changes(steps=2_000, eval_interval=1_000)
    ...     code = run_and_report(args, cfg)
    >>> code, "Claims of the paper" in out.getvalue()
    (0, True)
    """
    from ltlaux.experiments.report import finite_json, format_summary, write_outputs

    check_arguments(args)
    resumed = None
    if getattr(args, "resume", None) is not None:
        args.out = args.resume              # the outputs go beside the saved runs
        resumed = _resumed(args)            # read once: the settings, the auxiliary tasks, the finished runs
        if cfg is None:
            cfg = resumed[0]
    if cfg is None:
        cfg = config_from_args(args)
    if args.no_progress or args.json:
        quiet_libraries()
    backend = "dask" if args.dask else ("serial" if args.serial else "joblib")
    tuning = None
    if getattr(args, "best_vs_best", None):
        from ltlaux.experiments.best import best_vs_best

        tuning = best_vs_best(cfg, parse_values(args.best_vs_best, float, "--best-vs-best"),
                              tune_seeds=args.tune_seeds, tune_base_seed=args.tune_base_seed,
                              metric=args.tune_metric, backend=backend, n_jobs=args.jobs, address=args.dask,
                              progress=not args.no_progress)
        results = tuning.results
    else:
        results = _run_saving(args, cfg, backend, resumed)
        if results is None:
            return 130
    files = write_outputs(results, args.out)
    if args.json:
        payload = finite_json(results.to_dict())
        payload["files"] = files
        print_json(payload)
    else:
        if tuning is not None:
            from ltlaux.experiments.best import format_tuning

            print(format_tuning(tuning))
            print()
        print(format_summary(results))
        print()
        for key, path in files.items():
            print(f"wrote {key:<13} {path}")
    return 0


def _run(args: argparse.Namespace) -> int:
    return run_and_report(args)


def register(subparsers: Any) -> None:
    """Add ``experiment paper`` and ``experiment sensitivity`` to the command line.

    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> p.parse_args(["experiment", "paper", "--fast"]).fast
    True
    """
    parser = subparsers.add_parser("experiment", help="run an experiment of the paper")
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    paper = sub.add_parser("paper", help="the paper's HomeGrid experiment: 3 conditions + the target alone")
    paper.add_argument("--fast", action="store_true", help="reduced run: 3 seeds, fewer steps")
    paper.add_argument("--learner", choices=["tabular", "deep"], default="tabular",
                       help="tabular policy bank (default) or the counterfactual DQN (30,000 steps unless --steps)")
    add_paper_arguments(paper, out_default="out/paper")
    add_env_arguments(paper)
    from ltlaux.commands.train import add_deep_arguments

    add_deep_arguments(paper)
    paper.add_argument("--best-vs-best", metavar="VALUES", default=None,
                       help="tune q_init per behaviour among these values (e.g. 0,0.05,1) on held-out seeds, "
                            "then compare each at its best on the experiment's seeds")
    paper.add_argument("--tune-seeds", type=int, default=3, help="held-out seeds for --best-vs-best (default 3)")
    paper.add_argument("--tune-base-seed", type=int, default=None,
                       help="first held-out seed (default: --base-seed + 1000)")
    paper.add_argument("--tune-metric", default="target_return", choices=("target_return", "aux_success"),
                       help="what --best-vs-best maximises, as AUC of the behaviour's own condition")
    paper.set_defaults(func=_run)

    add_sensitivity_parser(sub)
    add_worlds_parser(sub)


#: The shared checks and the sensitivity sub-command have modules of their own (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)
