"""``ltlaux train FORMULA``: learn a task and its auxiliary tasks at once (HomeGrid, or any env).

The target must be satisfiable in the house (some accepting state of its DFA reachable
over the house's letters); otherwise the command refuses before training. Ctrl-C with
``--checkpoint`` saves the run and says how many steps the checkpoint holds. A resumed
run refuses any flag that would change it (``--alpha``, ``--seed``, ``--behaviour`` ...)
and writes to ``--checkpoint`` when given (else over the file it resumes from).

Examples::

    ltlaux train "F(fridge & F stove)" --steps 200000
    ltlaux train "F(kitchen_cabinet & F(cooking_pot & F stove))" --aux-from-generate 20 --json
    ltlaux train "F(fridge & F stove)" --aux-from-generate 5 --encoder hashing
    ltlaux train "F fridge" --aux "F stove" --aux "F(sink & F stove)" --behaviour round-robin
    ltlaux train "F fridge" --checkpoint run.ckpt --checkpoint-every 100000
    ltlaux train --resume run.ckpt --steps 400000
    ltlaux train "!hole U goal" --env FrozenLake-v1 --labeller mypackage.labels:frozen_lake --behaviour random

``--env ENV_ID`` makes the environment with ``gymnasium.make(ENV_ID)``; ``--labeller
module:function`` imports ``function`` from ``module`` (``importlib``; nothing is
evaluated) as the labeller ``(obs, info) -> frozenset`` (default ``info["propositions"]``).
"""

from __future__ import annotations

import argparse
from typing import Any

from ltlaux._check import check_int
from ltlaux.commands._interrupt import advance_interruptibly
from ltlaux.commands._io import (
    check_map_objects,
    check_output_file,
    int_at_least,
    print_json,
    progress_enabled,
    working,
)
from ltlaux.learning.config import BEHAVIOURS, TrainConfig

__all__ = ["format_run", "load_labeller", "register", "run"]

_DEFAULTS = TrainConfig()

#: ``train --help``'s text: the module docstring without its reST markup.
_DESCRIPTION = __doc__.replace("``", "").replace("Examples::", "Examples:")


def register(subparsers: Any) -> None:
    """Add the ``train`` sub-command.

    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="ltlaux").add_subparsers()
    >>> register(sub)
    >>> args = sub.choices["train"].parse_args(["F fridge", "--aux", "F stove", "--aux", "F sofa", "--steps", "10"])
    >>> args.formula, args.aux, args.steps, args.behaviour, args.encoder, args.func is run
    ('F fridge', ['F stove', 'F sofa'], 10, None, 'minilm', True)
    """
    p = subparsers.add_parser("train", help="learn a task and its auxiliary tasks from one behaviour's experience",
                              description=_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("formula", nargs="?", help="the target task (LTLf, Spot syntax, over the house's object names)")
    p.add_argument("--aux", action="append", default=[], metavar="FORMULA", help="an auxiliary task (repeatable)")
    p.add_argument("--aux-from-generate", type=int_at_least(0), default=0, metavar="N",
                   help="add N auxiliary tasks generated from the target (TaskExplore)")
    p.add_argument("--encoder", choices=["minilm", "hashing"], default="minilm",
                   help="embedding model of --aux-from-generate: minilm (the paper's all-MiniLM-L6-v2, default) "
                        "or hashing (a bag-of-words test encoder, no model to load)")
    p.add_argument("--explore-steps", type=int_at_least(1), default=None, metavar="N",
                   help="on an env without an object catalogue, --aux-from-generate/--aux-random take the objects "
                        "an exploration of N steps saw (default 10,000), and the experience context")
    p.add_argument("--aux-random", type=int_at_least(0), default=0, metavar="N",
                   help="add N random sequential tasks as long as the target (the paper's Baseline 2)")
    p.add_argument("--behaviour", choices=BEHAVIOURS, default=None, help="behaviour policy (default epsilon-greedy)")
    p.add_argument("--steps", type=int_at_least(0), default=None, help=f"environment steps (default {_DEFAULTS.steps})")
    p.add_argument("--seed", type=int_at_least(0), default=None, help=f"seed of the run (default {_DEFAULTS.seed})")
    for name in ("alpha", "gamma", "epsilon", "q_init"):
        p.add_argument("--" + name.replace("_", "-"), type=float, default=None,
                       help=f"{name} (default {getattr(_DEFAULTS, name)})")
    p.add_argument("--horizon", type=int_at_least(1), default=None, help=f"episode length limit (default {_DEFAULTS.horizon})")
    p.add_argument("--eval-interval", type=int_at_least(1), default=None,
                   help=f"steps between greedy evaluations (default {_DEFAULTS.eval_interval})")
    p.add_argument("--eval-episodes", type=int_at_least(1), default=None, metavar="N",
                   help="greedy rollouts per task at each evaluation, the curves holding their mean (default 1 "
                        "where the env is known deterministic, else 10)")
    p.add_argument("--env", dest="env_id", default=None, metavar="ENV_ID",
                   help="a registered Gymnasium environment (gymnasium.make(ENV_ID)) instead of the house")
    p.add_argument("--env-arg", action="append", default=[], metavar="KEY=VALUE",
                   help="a keyword for gymnasium.make with --env, e.g. is_slippery=false (parsed; repeatable)")
    p.add_argument("--labeller", default=None, metavar="MODULE:FUNCTION",
                   help="labelling function (obs, info) or (obs, info, reward, terminated) -> frozenset of "
                        "propositions (default info['propositions'])")
    p.add_argument("--wrapper", dest="wrappers", action="append", default=[], metavar="MODULE:CALLABLE",
                   help="wrap the --env env, env -> env, in order (repeatable; e.g. ltlaux.envs.minigrid:MinigridState)")
    p.add_argument("--no-task-check", dest="check_tasks", action="store_false",
                   help="generated (--aux-from-generate, --aux-random) tasks unchecked against the env (an ablation)")
    p.add_argument("--map", dest="map_path", default=None, help="map file (default: the paper's house)")
    p.add_argument("--objects", dest="objects_path", default=None, help="objects TOML file")
    p.add_argument("--checkpoint", default=None, metavar="PATH",
                   help="save the run here (atomically; checked before training; with --resume: save the "
                        "continued run here instead of over the resumed file); Ctrl-C saves it too")
    p.add_argument("--checkpoint-every", type=int_at_least(1), default=None, metavar="STEPS", help="save every STEPS steps")
    p.add_argument("--resume", default=None, metavar="PATH",
                   help="continue the run saved in PATH (flags that would change it are refused; --steps may grow)")
    p.add_argument("--warm-start", default=None, metavar="PATH", help="initialise shared subtasks from a saved bank")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr (--json implies it)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (formulas as in the docs: F stove)")
    p.add_argument("--learner", choices=["tabular", "deep"], default=None,
                   help="tabular policy bank (default) or the counterfactual DQN of ltlaux.learning.deep (docs/deep.md); "
                        "both learn through the same pipeline, on the house or any --env")
    p.add_argument("--tensorboard", default=None, metavar="DIR",
                   help="write TensorBoard scalars to DIR (success per task, loss, epsilon, steps/s; extra tensorboard)")
    add_deep_arguments(p)
    p.set_defaults(func=run)


def add_deep_arguments(p: argparse.ArgumentParser) -> None:
    """The deep learner's own flags (``train`` and ``experiment paper``); each is refused
    with the tabular learner (:func:`deep_options`)."""
    from ltlaux.learning.deep.config import HEAD_MODES, VECTOR_MODES
    from ltlaux.learning.deep.features import FEATURE_KINDS

    g = p.add_argument_group("deep learner (--learner deep; docs/deep.md)")
    g.add_argument("--features", choices=FEATURE_KINDS, default=None,
                   help="how observations are read: auto (by the space: a CNN for images; default), cnn, flat (an MLP)")
    g.add_argument("--num-envs", type=int_at_least(1), default=None, metavar="N",
                   help="sub-environments collected at once through gymnasium.vector (default 1)")
    g.add_argument("--vector", choices=VECTOR_MODES, default=None,
                   help="gymnasium.vector.SyncVectorEnv (sync, default) or AsyncVectorEnv (async: a process each)")
    g.add_argument("--device", default=None, metavar="DEVICE", help="auto (default: CUDA if torch sees a GPU), cpu, cuda")
    g.add_argument("--batch-size", type=int_at_least(1), default=None, metavar="N", help="rows per update")
    g.add_argument("--train-every", type=int_at_least(1), default=None, metavar="N", help="steps between updates")
    g.add_argument("--gradient-steps", type=int_at_least(1), default=None, metavar="N", help="updates each time")
    g.add_argument("--hidden", type=_widths, default=None, metavar="W[,W...]", help="hidden layer widths, e.g. 128,128")
    g.add_argument("--lr", type=float, default=None, help="Adam's step size")
    g.add_argument("--buffer-size", type=int_at_least(1), default=None, metavar="N", help="real transitions kept")
    g.add_argument("--learning-starts", type=int_at_least(0), default=None, metavar="N", help="steps before the first update")
    g.add_argument("--epsilon-decay-steps", type=int_at_least(0), default=None, metavar="N",
                   help="steps over which epsilon falls from 1 to --epsilon")
    g.add_argument("--optimism", type=float, default=None, metavar="C",
                   help="OPIQ's optimistic term C / (N + 1) ** M on the behaviour's visit counts (default 0: none)")
    g.add_argument("--optimism-power", type=float, default=None, metavar="M", help="the optimistic term's power (default 2)")
    g.add_argument("--shaping", type=float, default=None, metavar="S",
                   help="potential-based shaping on the automaton, -S per transition left to acceptance (default 0)")
    g.add_argument("--advantage", type=float, default=None, metavar="ALPHA",
                   help="advantage learning: every target subtracts ALPHA times the taken action's gap under the "
                        "target network, widening the action gap (default 0: none; in [0, 1))")
    g.add_argument("--double", action=argparse.BooleanOptionalAction, default=None,
                   help="Double DQN targets (default on); --no-double: the target network's max")
    g.add_argument("--head", choices=HEAD_MODES, default=None,
                   help="how the automaton state enters the network: embedding (default) or state (one output head "
                        "per automaton state; every sampled transition trains every state)")


#: The deep learner's flags, as DeepConfig fields.
DEEP_ONLY = ("features", "num_envs", "vector", "device", "batch_size", "train_every", "gradient_steps", "hidden", "lr",
             "buffer_size", "learning_starts", "epsilon_decay_steps", "optimism", "optimism_power",
             "shaping", "head", "advantage", "double")


def _widths(text: str) -> tuple[int, ...]:
    """``"128,128"`` -> ``(128, 128)``.

    >>> _widths("64,32")
    (64, 32)
    >>> _widths("64,x")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected widths such as 128,128 (integers >= 1), got '64,x'
    """
    try:
        widths = tuple(int(w) for w in text.split(","))
    except ValueError:
        widths = ()
    if not widths or min(widths) < 1:
        raise argparse.ArgumentTypeError(f"expected widths such as 128,128 (integers >= 1), got {text!r}")
    return widths


def deep_options(args: argparse.Namespace) -> dict[str, Any]:
    """The deep flags given, as DeepConfig fields; with the tabular learner each is refused.

    >>> import argparse
    >>> deep_options(argparse.Namespace(learner="deep", num_envs=4, hidden=(64,)))
    {'num_envs': 4, 'hidden': (64,)}
    >>> deep_options(argparse.Namespace(learner=None, num_envs=4))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --learner deep with --num-envs (a deep learner option), got the tabular learner
    >>> deep_options(argparse.Namespace(learner=None, double=False))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --learner deep with --no-double (a deep learner option), got the tabular learner
    """
    from ltlaux.errors import ConfigError

    given = {n: getattr(args, n) for n in DEEP_ONLY if getattr(args, n, None) is not None}
    if given and getattr(args, "learner", None) != "deep":
        name, value = next(iter(given.items()))
        first = ("no-" if value is False else "") + name.replace("_", "-")      # a BooleanOptionalAction's off form
        raise ConfigError(f"expected --learner deep with --{first} (a deep learner option), got the tabular learner")
    if "device" in given:                     # before any exploration or generation: a missing GPU fails now
        from ltlaux.learning.deep.config import DeepConfig
        from ltlaux.learning.deep.network import resolve_device

        resolve_device(DeepConfig(device=given["device"]).device)
    return given


#: The flags only the tabular learner has.
_TABULAR_ONLY = ("alpha", "q_init", "warm_start")


def _config(args: argparse.Namespace) -> Any:
    """The learner's configuration from the flags: a ``TrainConfig``, or with ``--learner deep`` a ``DeepConfig``.

    >>> import argparse
    >>> ns = argparse.Namespace(learner="deep", steps=10, seed=None, alpha=None, gamma=None, epsilon=None, q_init=None,
    ...                         horizon=None, eval_interval=None, warm_start=None)
    >>> type(_config(ns)).__name__, _config(ns).steps
    ('DeepConfig', 10)
    >>> _config(argparse.Namespace(**{**vars(ns), "alpha": 0.5}))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected no --alpha with --learner deep (a tabular option), got 0.5
    """
    from ltlaux.errors import ConfigError

    names = ["steps", "seed", "gamma", "epsilon", "horizon", "eval_interval", "eval_episodes"]
    if getattr(args, "learner", None) == "deep":
        for name in _TABULAR_ONLY:
            if getattr(args, name, None) is not None:
                raise ConfigError(f"expected no --{name.replace('_', '-')} with --learner deep (a tabular option), "
                                  f"got {getattr(args, name)}")
        from ltlaux.learning.deep.config import DeepConfig

        return DeepConfig(**{n: getattr(args, n) for n in names if getattr(args, n, None) is not None},
                          **deep_options(args))
    deep_options(args)
    names += ["alpha", "q_init"]
    return TrainConfig(**{n: getattr(args, n) for n in names if getattr(args, n, None) is not None})


def load_labeller(spec: str) -> Any:
    """The function named by ``module:function`` (:func:`ltlaux.envs.loading.load_labeller`).

    >>> load_labeller("ltlaux.envs.labelling:info_labeller").__name__
    'info_labeller'
    """
    from ltlaux.envs.loading import load_labeller as load

    return load(spec)


def _env(args: argparse.Namespace) -> Any:
    import homegrid  # registers HomeGrid-v0
    from ltlaux.errors import ConfigError

    if args.env_id is None:
        if getattr(args, "env_arg", None):
            raise ConfigError(f"expected --env ENV_ID with --env-arg, got --env-arg {args.env_arg[0]} alone")
        if getattr(args, "wrappers", None):
            raise ConfigError(f"expected --env ENV_ID with --wrapper, got --wrapper {args.wrappers[0]} alone")
        if getattr(args, "labeller", None):
            raise ConfigError(f"expected --env ENV_ID with --labeller (the house labels its own steps), got "
                              f"--labeller {args.labeller} alone")
        # the house's episodes are --horizon long (the learner's horizon rules, not make's default 500)
        return homegrid.make(map_path=args.map_path, objects_path=args.objects_path, max_episode_steps=None)
    if args.map_path is not None or args.objects_path is not None:
        raise ConfigError("expected either --env or --map/--objects, got both")
    from ltlaux.envs.loading import make_env, parse_env_arg

    return make_env(args.env_id, [parse_env_arg(a) for a in getattr(args, "env_arg", None) or []],
                    wrappers=getattr(args, "wrappers", None) or [])


def _tasks(args: argparse.Namespace, env: Any, labeller: Any = None) -> tuple[Any, list[Any]]:
    """The target and aux tasks; an env without a catalogue gets its objects (and the
    experience context) from an exploration of ``--explore-steps`` steps."""
    import automata
    from ltlaux.envs.loading import env_catalogue
    from ltlaux.generation.discovery import discover_catalogue

    catalogue = env_catalogue(env)
    names = None if catalogue is None else tuple(catalogue.names)
    target = automata.parse(args.formula, propositions=names, strict=True)
    aux: list[Any] = [automata.parse(a, propositions=names, strict=True) for a in args.aux]
    context: Any = None
    experience: Any = None
    if catalogue is None and (args.aux_from_generate or args.aux_random):
        from ltlaux.generation.context import ExperienceContext
        from ltlaux.generation.experience import DEFAULT_EXPLORE_STEPS

        steps = getattr(args, "explore_steps", None) or DEFAULT_EXPLORE_STEPS
        catalogue, experience = discover_catalogue(env, target, steps, seed=args.seed or 0, labeller=labeller)
        context = ExperienceContext(experience=experience, labeller=labeller)
    graph = None
    if (args.aux_from_generate or args.aux_random) and getattr(args, "check_tasks", True):
        from ltlaux.generation.feasibility import graph_of

        graph = graph_of(env, labeller, experience)   # only tasks the env can satisfy
    if args.aux_from_generate:
        from ltlaux.generation.embeddings import HashingEncoder
        from ltlaux.generation.generate import generate_auxiliary_tasks

        encoder = HashingEncoder() if args.encoder == "hashing" else None    # None: MiniLM
        aux += [t.formula for t in generate_auxiliary_tasks(target, catalogue, n=args.aux_from_generate,
                                                            seed=args.seed or 0, encoder=encoder, context=context,
                                                            graph=graph)]
    if args.aux_random:
        from ltlaux.generation.baselines import random_sequential_tasks

        length = len(automata.propositions(target))
        aux += [t.formula for t in random_sequential_tasks(catalogue, length, args.aux_random,
                                                           seed=args.seed or 0, exclude=[target], graph=graph)]
    return target, aux


def run(args: argparse.Namespace) -> int:
    """Run ``ltlaux train``; print a table (or JSON); return the exit code.

    >>> import contextlib, io, json
    >>> from ltlaux.cli import main
    >>> out = io.StringIO()
    >>> with contextlib.redirect_stdout(out):
    ...     code = main(["train", "F fridge", "--steps", "2000", "--no-progress", "--json"])
    >>> report = json.loads(out.getvalue())
    >>> code, report["steps"], report["tasks"][0]["formula"], report["tasks"][0]["optimal_steps"]
    (0, 2000, 'F fridge', 23)
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err):
    ...     code = main(["train", "--no-progress"])
    >>> code, err.getvalue().strip()
    (2, 'ltlaux train: error: expected a FORMULA or --resume PATH, got neither')
    """
    from ltlaux.errors import ConfigError
    from ltlaux.learning.trainer import Trainer

    if args.resume is None and not args.formula:
        raise ConfigError("expected a FORMULA or --resume PATH, got neither")
    if args.resume is not None and (args.formula or args.aux or args.aux_from_generate or args.aux_random):
        raise ConfigError("expected either a FORMULA or --resume PATH, got both")
    if args.checkpoint_every is not None and args.resume is None and args.checkpoint is None:
        raise ConfigError("expected --checkpoint PATH with --checkpoint-every, got none")
    if args.checkpoint_every is not None:
        check_int("--checkpoint-every", args.checkpoint_every, 1)
    for flag, value in (("--aux-from-generate", args.aux_from_generate), ("--aux-random", args.aux_random)):
        check_int(flag, value, 0)
    if args.env_id is None:
        check_map_objects(args.map_path, args.objects_path)
    # where the run is saved: --checkpoint, else the file it resumes from; checked before any work
    save_to = args.checkpoint if args.checkpoint is not None else args.resume
    if save_to is not None:
        check_output_file(save_to, "--checkpoint" if args.checkpoint is not None else "--resume")
    cfg = _config(args) if args.resume is None else None      # bad numbers fail before the map is loaded
    if getattr(args, "tensorboard", None) is not None:
        from ltlaux.learning.scalars import ScalarLog

        ScalarLog.check(args.tensorboard)
    labeller = None if args.labeller is None else load_labeller(args.labeller)
    with working("ltlaux train: loading the map", progress_enabled(args) and args.map_path is not None):
        env = _env(args)
    if args.resume is not None:
        trainer = Trainer.load(env, args.resume, labeller=labeller)    # the checkpoint is read once
        _refuse_changes(args, trainer)
        total = args.steps if args.steps is not None else trainer.config.steps
        if not isinstance(total, int) or total < trainer.step:
            raise ConfigError(f"expected --steps >= {trainer.step} (the checkpoint's step), got {total}")
    else:
        target, aux = _tasks(args, env, labeller)
        if getattr(args, "learner", None) == "deep":
            import torch

            torch.set_num_threads(1)          # faster than two on this kind of machine (docs/deep.md)
        trainer = Trainer.create(env, target, aux, behaviour=args.behaviour or "epsilon-greedy", config=cfg,
                                 warm_start=args.warm_start, labeller=labeller)
        if trainer.stepper is None and int(trainer.optimum.steps[0]) < 0:    # exact arrays: reachability is known
            import automata

            raise ConfigError(
                f"expected a target task that some walk through the house satisfies, got "
                f"{automata.to_text(target)} (no accepting state of its DFA is reachable over the house's "
                f"letters: check that the objects it needs together share a cell)"
            )
        total = cfg.steps
    from ltlaux.learning.scalars import logging_to

    with logging_to(trainer, getattr(args, "tensorboard", None)):
        result = advance_interruptibly(args, trainer, total, save_to)
    if result is None:
        return 130
    if args.json:
        data = result.to_dict()
        for entry, text in zip(data["tasks"], _texts(result.tasks)):
            entry["formula"] = text
        print_json(data)
        return 0
    print(format_run(result))
    return 0


#: Flags that a resumed run cannot change: the checkpoint fixes them (``--steps`` can grow).
_FIXED_ON_RESUME = ("seed", "alpha", "gamma", "epsilon", "q_init", "horizon", "eval_interval") + DEEP_ONLY


def _refuse_changes(args: argparse.Namespace, trainer: Any) -> None:
    """A resumed run continues the saved one bit-identically: a flag that would change it is refused.

    A flag given with the saved value is accepted; ``--steps``, ``--checkpoint``,
    ``--checkpoint-every``, ``--json`` and ``--no-progress`` apply to the resumed run.
    """
    from ltlaux.errors import ConfigError

    changed = []
    saved = trainer.config.to_dict() | {"seed": trainer.seed}
    for name in _FIXED_ON_RESUME:
        value = getattr(args, name, None)
        if isinstance(value, tuple):
            value = list(value)                 # as the saved config holds it
        if value is not None and name in saved and value != saved[name]:
            changed.append(f"--{name.replace('_', '-')} {value} (saved {saved[name]})")
    if getattr(args, "learner", None) is not None and args.learner != trainer.learner.name:
        changed.append(f"--learner {args.learner} (saved {trainer.learner.name})")
    if trainer.learner.name == "tabular":
        for name in DEEP_ONLY:
            if getattr(args, name, None) is not None:
                changed.append(f"--{name.replace('_', '-')} (a deep learner option; the saved run is tabular)")
    if trainer.learner.name == "deep":
        for name in _TABULAR_ONLY:
            if getattr(args, name, None) is not None:
                changed.append(f"--{name.replace('_', '-')} {getattr(args, name)} (a tabular option; the saved run is deep)")
    if args.behaviour is not None and args.behaviour != trainer.behaviour.name:
        changed.append(f"--behaviour {args.behaviour} (saved {trainer.behaviour.name})")
    if args.warm_start is not None and trainer.learner.name == "tabular":
        changed.append(f"--warm-start {args.warm_start} (the saved run's bank is already initialised)")
    if args.labeller is not None and trainer.stepper is not None:
        saved_labeller = getattr(trainer.stepper, "saved_labeller", None)
        if saved_labeller is not None and args.labeller != saved_labeller:
            changed.append(f"--labeller {args.labeller} (saved {saved_labeller})")
    if changed:
        raise ConfigError(
            f"expected --resume to continue the saved run unchanged, got {', '.join(changed)} "
            "(start a new run to change them)"
        )


def _texts(formulas: Any) -> list[str]:
    """The tasks as the docs write them (``F stove``, not Spot's ``Fstove``)."""
    import automata

    return [automata.to_text(automata.parse(f)) for f in formulas]


def format_run(run: Any) -> str:
    """A plain-text table of a :class:`~ltlaux.learning.TrainingRun` of either learner.

    The tabular learner's table shows each task's normalised return; the deep learner's
    the steps of its greedy rollout and whether they are the optimum's.

    >>> from ltlaux.learning import train, TrainConfig
    >>> from ltlaux.envs.examples import line_world
    >>> print(format_run(train(line_world(3), "F goal", config=TrainConfig(steps=500, eval_interval=500))))
    ... # doctest: +ELLIPSIS
    task    optimal steps  success  normalised return
    target  2              yes      1.000
    ...
    """
    deep = getattr(run, "learner", "tabular") == "deep"
    known = getattr(run, "optimum_known", getattr(run, "route", "arrays") != "step")
    head = ("greedy steps", "optimal") if deep else ("normalised return",)
    rows = [("task", "optimal steps", "success", *head)]
    final_steps = run.final_steps or (0,) * len(run.tasks)
    for i, (ok, ret, d, n, k) in enumerate(zip(run.final_success, run.final_normalised_return, run.optimal_steps,
                                               final_steps, run.optimal_success or (False,) * len(run.tasks))):
        name = "target" if i == 0 else f"aux {i}"
        steps = "-" if not known else str(d) if d >= 0 else "unreachable"
        tail = (str(n), "yes" if k else "no" if known else "-") if deep else ("-" if ret != ret else f"{ret:.3f}",)
        rows.append((name, steps, "yes" if ok else "no", *tail))
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    if len(run.tasks) > 1:
        solved = sum(run.final_success[1:])
        at_opt = f" ({sum((run.optimal_success or ())[1:])} at the optimum)" if deep and known else ""
        lines.append(f"auxiliary tasks solved greedily: {solved}/{len(run.tasks) - 1}{at_opt}")
    share = run.bank.sharing()
    rate = run.steps / run.seconds if run.seconds > 0 else float("nan")
    lines.append(f"steps {run.steps}, episodes {run.episodes} ({run.accepted_episodes} satisfied the behaviour's task), "
                 f"behaviour {run.behaviour}, seed {run.seed}, route {getattr(run, 'route', 'arrays')}")
    if deep:
        stats = run.stats
        lines.append(f"network over {share['distinct']} automaton states; {stats.get('transitions', 0):,} transitions "
                     f"stored ({stats.get('relabelled', 0):,} counterfactual rows), {stats.get('updates', 0):,} updates; "
                     f"{rate:,.0f} steps/s")
    else:
        lines.append(f"policy bank: {share['distinct']} automaton states ({share['per_task_total']} over the tasks, "
                     f"{share['shared']} shared); {rate:,.0f} steps/s")
    lines.append("tasks:")
    lines += [f"  {'target' if i == 0 else f'aux {i}'}: {f}" for i, f in enumerate(_texts(run.tasks))]
    return "\n".join(lines)
