"""``ltlaux experiment paper``: reproduce the paper's experiment and figures.

>>> from ltlaux.cli import build_parser
>>> args = build_parser().parse_args(["experiment", "paper", "--fast", "--seeds", "2"])
>>> config_from_args(args).seeds, config_from_args(args).train.steps
(2, 300000)
"""

from __future__ import annotations

import argparse
from typing import Any

from ltlaux.commands._io import check_map_objects, check_output_dir, int_at_least, print_json, quiet_libraries

__all__ = ["add_env_arguments", "add_paper_arguments", "check_arguments", "config_from_args", "grid_from_args", "parse_values", "register",
           "run_and_report"]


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
    p.add_argument("--steps", type=int_at_least(0), default=None, help="environment steps per run")
    p.add_argument("--eval-interval", type=int_at_least(1), default=None, help="steps between greedy evaluations")
    p.add_argument("--n-aux", type=int, default=20, help="auxiliary tasks per condition (default 20)")
    p.add_argument("--task", default=None, help="target task (default: the paper's food task)")
    p.add_argument("--conditions", default=None,
                   help="comma-separated subset of ours,baseline1,baseline2,single")
    p.add_argument("--epsilon", type=float, default=None, help="ε of the ε-greedy behaviour (default 0.1)")
    p.add_argument("--alpha", type=float, default=None, help="Q-learning step size α (default 0.5)")
    p.add_argument("--gamma", type=float, default=None, help="discount γ (default 0.95)")
    p.add_argument("--horizon", type=int, default=None, help="steps per episode before a restart (default 1000)")
    p.add_argument("--q-init", type=float, default=None, help="initial value of every Q entry (default 0)")
    p.add_argument("--override", action="append", default=[], metavar="COND.FIELD=VALUE",
                   help="a setting for one condition only, e.g. baseline1.q_init=1 (fields: epsilon, alpha, "
                        "gamma, horizon, q_init; repeatable)")
    p.add_argument("--names-only", action="store_true", help="generate aux tasks from object names (ablation)")
    p.add_argument("--context", default=None,
                   choices=["descriptions", "names", "masked", "experience", "hybrid"],
                   help="where the similarity of eq. (5) comes from for the condition ours (default descriptions, "
                        "the paper's; experience/hybrid explore the house first, see docs/context.md)")
    p.add_argument("--explore-steps", type=int, default=None, metavar="N",
                   help="exploration budget of the experience and hybrid contexts (default 10,000 steps per seed)")
    p.add_argument("--map", default=None, help="a map file of your own (with --objects and --task)")
    p.add_argument("--objects", default=None, help="the objects (TOML) file of --map")
    p.add_argument("--scale", type=int, default=1,
                   help="blow every cell of the house up to a KxK block (costlier exploration; default 1)")
    p.add_argument("--out", default=out_default, help=f"output folder (default {out_default})")
    p.add_argument("--jobs", type=int, default=2, help="worker processes for joblib (>= 1, default 2)")
    p.add_argument("--dask", metavar="ADDRESS", default=None, help="run the seeds on this Dask scheduler")
    p.add_argument("--serial", action="store_true", help="run in this process (no workers)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the results as JSON")


def add_env_arguments(p: argparse.ArgumentParser) -> None:
    """``--env ENV_ID``, ``--env-arg KEY=VALUE`` and ``--labeller MODULE:FUNCTION`` (``experiment paper``).

    >>> p = argparse.ArgumentParser()
    >>> add_env_arguments(p)
    >>> a = p.parse_args(["--env", "FrozenLake-v1", "--env-arg", "is_slippery=false"])
    >>> a.env_id, a.env_arg, a.labeller
    ('FrozenLake-v1', ['is_slippery=false'], None)
    """
    p.add_argument("--env", dest="env_id", default=None, metavar="ENV_ID",
                   help="any registered Gymnasium environment instead of a house (gymnasium.make(ENV_ID); with "
                        "--task; default context experience; docs/learning.md)")
    p.add_argument("--env-arg", action="append", default=[], metavar="KEY=VALUE",
                   help="a keyword for gymnasium.make with --env, e.g. is_slippery=false (parsed; repeatable)")
    p.add_argument("--labeller", default=None, metavar="MODULE:FUNCTION",
                   help="labelling function (obs, info) -> frozenset of propositions (default info['propositions']; "
                        "imported in every worker)")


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
    for name in ("seeds", "steps", "eval_interval", "task", "epsilon", "alpha", "gamma", "horizon", "q_init",
                 "context", "explore_steps"):
        value = getattr(args, name, None)
        if value is not None:
            changes[name] = value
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
    if getattr(args, "learner", "tabular") == "deep":
        from ltlaux.experiments.config import DEEP_BUDGET

        changes["learner"] = "deep"
        for name, value in DEEP_BUDGET.items():
            changes.setdefault(name, value)
    return base.with_changes(**changes)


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
    from ltlaux.experiments.paper import run_paper
    from ltlaux.experiments.report import finite_json, format_summary, write_outputs

    check_arguments(args)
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
        results = run_paper(cfg, backend=backend, n_jobs=args.jobs, address=args.dask,
                            progress=not args.no_progress)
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


def check_arguments(args: argparse.Namespace) -> None:
    """What can be checked before any seed runs: ``--out``, ``--jobs``, ``--dask``, ``--map`` with ``--task``.

    Used by ``experiment paper``, ``demo`` and ``experiment sensitivity``.

    >>> p = argparse.ArgumentParser()
    >>> add_paper_arguments(p, out_default="o")
    >>> check_arguments(p.parse_args(["--jobs", "0"]))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --jobs an integer >= 1, got 0
    """
    from ltlaux._check import check_int
    from ltlaux.errors import ConfigError

    check_int("--jobs", args.jobs, 1)
    map_path = getattr(args, "map", None)
    check_map_objects(map_path, getattr(args, "objects", None))
    if map_path is not None and getattr(args, "task", None) is None:
        raise ConfigError("expected --task FORMULA with --map (the default task names the built-in house's "
                          f"objects), got none for --map {map_path!r}")
    env_id = getattr(args, "env_id", None)
    if env_id is not None:
        if map_path is not None or getattr(args, "objects", None) is not None or str(getattr(args, "scale", 1)).strip() != "1":
            raise ConfigError(f"expected either --env or a house (--map/--objects/--scale), got both (--env {env_id})")
        if getattr(args, "task", None) is None:
            raise ConfigError("expected --task FORMULA with --env (the default task names the built-in house's "
                              f"objects), got none for --env {env_id}")
    elif getattr(args, "env_arg", None):
        raise ConfigError(f"expected --env ENV_ID with --env-arg, got --env-arg {args.env_arg[0]} alone")
    if getattr(args, "labeller", None) is not None:
        from ltlaux.envs.loading import load_labeller

        load_labeller(args.labeller)                     # fails here, not in every worker
    if args.dask:
        _check_scheduler(args.dask)
    check_output_dir(args.out, "--out")


def _check_scheduler(address: str, timeout: float = 3.0) -> None:
    """A Dask scheduler address that accepts a TCP connection within ``timeout`` seconds.

    >>> _check_scheduler("tcp://127.0.0.1:1")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a reachable Dask scheduler at --dask tcp://127.0.0.1:1, got ...
    """
    import socket
    from urllib.parse import urlsplit

    from ltlaux.errors import ConfigError

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if parts.scheme not in ("tcp", "tls") or not host or port is None:
        raise ConfigError(f"expected --dask a scheduler address such as tcp://127.0.0.1:8786, got {address!r}")
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ConfigError(f"expected a reachable Dask scheduler at --dask {address}, got {reason}") from None


def _run(args: argparse.Namespace) -> int:
    return run_and_report(args)


def parse_values(text: str, kind: type, option: str) -> tuple[Any, ...]:
    """A comma-separated list of values for a sweep axis; integers may end in ``k`` or ``M``.

    >>> parse_values("50k, 100k,2M", int, "--steps")
    (50000, 100000, 2000000)
    >>> parse_values("0,0.05,1", float, "--q-init")
    (0.0, 0.05, 1.0)
    >>> parse_values("1,x", int, "--scale")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected comma-separated integers, got 'x' at --scale
    """
    from ltlaux.errors import ConfigError

    out: list[Any] = []
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        try:
            if kind is int:
                factor = {"k": 1_000, "M": 1_000_000}.get(item[-1], 1)
                number = float(item[:-1] if factor > 1 else item) * factor
                if not number.is_integer():
                    raise ValueError(item)
                out.append(int(number))
            elif kind is float:
                out.append(float(item))
            else:
                out.append(item)
        except ValueError:
            what = {int: "integers", float: "numbers"}.get(kind, "names")
            raise ConfigError(f"expected comma-separated {what}, got {item!r} at {option}") from None
    if not out:
        raise ConfigError(f"expected at least one value, got {text!r} at {option}")
    return tuple(out)


def grid_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~ltlaux.experiments.sensitivity.SensitivityGrid` of ``experiment sensitivity``.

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
    if args.context is None:
        args.context = "experience" if env_id is not None else "descriptions"
    base = PaperConfig(n_aux=args.n_aux, conditions=conditions).with_changes(**changes)
    return SensitivityGrid(
        scale=parse_values(args.scale, int, "--scale"), steps=parse_values(args.steps, int, "--steps"),
        horizon=parse_values(args.horizon, int, "--horizon"), epsilon=parse_values(args.epsilon, float, "--epsilon"),
        q_init=parse_values(args.q_init, float, "--q-init"), context=parse_values(args.context, str, "--context"),
        seeds=args.seeds, base_seed=args.base_seed, eval_points=args.eval_points, base=base)


def _run_sensitivity(args: argparse.Namespace) -> int:
    from ltlaux.experiments.report import finite_json
    from ltlaux.experiments.sensitivity import AXES, format_phase_table, run_sensitivity, write_sensitivity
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
    paper.add_argument("--best-vs-best", metavar="VALUES", default=None,
                       help="tune q_init per behaviour among these values (e.g. 0,0.05,1) on held-out seeds, "
                            "then compare each at its best on the experiment's seeds")
    paper.add_argument("--tune-seeds", type=int, default=3, help="held-out seeds for --best-vs-best (default 3)")
    paper.add_argument("--tune-base-seed", type=int, default=None,
                       help="first held-out seed (default: --base-seed + 1000)")
    paper.add_argument("--tune-metric", default="target_return", choices=("target_return", "aux_success"),
                       help="what --best-vs-best maximises, as AUC of the behaviour's own condition")
    paper.set_defaults(func=_run)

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
