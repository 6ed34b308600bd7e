"""Starting a run: which learner and which route, the tasks' state space, the first reset.

:func:`create` is :meth:`ltlaux.learning.Trainer.create`: it checks the arguments, picks
the route (exact arrays for the tabular learner when the env has them and no wrapper
changes its dynamics, else the env's own ``step``), compiles the tasks, builds the merged
automaton states (the tabular learner's reachable closure with its Q tables, the deep
learner's every state), the learner, the counters at the first reset, and records the
first point of the learning curves.

>>> resolve_learner(None, None)[0], resolve_learner("deep", None)[1].learner
('tabular', 'deep')
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError
from ltlaux.learning import persistence
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour
from ltlaux.learning.config import RunConfig, TrainConfig
from ltlaux.learning.counters import new_state
from ltlaux.learning.sources import dynamics_fingerprint, exact_world, time_limit
from ltlaux.learning.states import TaskStates, build_states
from ltlaux.learning.tasks import automaton_of, task_formula, warn_early_acceptance

__all__ = ["LEARNERS", "ROUTES", "check_indexable", "create", "resolve_learner"]

#: The environment routes: ``"auto"`` picks the array route when it can.
ROUTES = ("auto", "arrays", "step")
#: The learners of the pipeline.
LEARNERS = ("tabular", "deep")


def resolve_learner(learner: str | None, config: RunConfig | None) -> tuple[str, RunConfig]:
    """The learner's name and its configuration: ``learner`` if given, else the config's type.

    >>> resolve_learner(None, None)
    ('tabular', TrainConfig(alpha=0.1, gamma=0.99, epsilon=0.1, q_init=0.0, horizon=1000, steps=200000, eval_interval=5000, seed=0, chunk_steps=100000, eval_episodes=None))
    >>> resolve_learner("deep", None)[1].batch_size
    64
    >>> resolve_learner("deep", TrainConfig())
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a DeepConfig for learner='deep', got TrainConfig
    """
    if learner is not None and learner not in LEARNERS:
        raise ConfigError(f"expected learner one of {', '.join(map(repr, LEARNERS))}, got {learner!r}")
    if config is not None and not isinstance(config, RunConfig):
        raise ConfigError(f"expected config a TrainConfig or a DeepConfig, got {type(config).__name__}")
    name = learner or (config.learner if config is not None else "tabular")
    if config is None:
        if name == "deep":
            from ltlaux.learning.deep.config import DeepConfig

            return name, DeepConfig()
        return name, TrainConfig()
    if config.learner != name:
        want = "DeepConfig" if name == "deep" else "TrainConfig"
        raise ConfigError(f"expected a {want} for learner={name!r}, got {type(config).__name__}")
    return name, config


def check_indexable(space: Any) -> None:
    """The tabular learner keeps one table row per observation: refuse spaces it cannot index.

    A ``Box`` (continuous values, images) gives almost every visit a row of its own, so the
    tables would learn nothing; so does a ``Dict`` or ``Tuple`` holding one.

    >>> import gymnasium as gym
    >>> check_indexable(gym.spaces.Discrete(3)); check_indexable(gym.spaces.MultiDiscrete([2, 2]))
    >>> check_indexable(gym.spaces.Box(0.0, 1.0, (2,)))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected discrete or hashable observations for the tabular learner (one table row per observation), got Box(0.0, 1.0, (2,), float32): continuous values give almost every visit a row of its own; use learner='deep' (--learner deep)
    """
    from gymnasium import spaces

    def boxes(s: Any) -> bool:
        if isinstance(s, spaces.Box):
            return True
        if isinstance(s, spaces.Dict):
            return any(boxes(v) for v in s.spaces.values())
        if isinstance(s, spaces.Tuple):
            return any(boxes(v) for v in s.spaces)
        return False

    if space is not None and boxes(space):
        raise ConfigError(f"expected discrete or hashable observations for the tabular learner (one table row per "
                          f"observation), got {space}: continuous values give almost every visit a row of its own; "
                          "use learner='deep' (--learner deep)")


def create(
    cls: Any,
    env: Any,
    target: Any,
    aux_tasks: Iterable[Any] = (),
    behaviour: str | Behaviour = "epsilon-greedy",
    config: RunConfig | None = None,
    seed: int | None = None,
    warm_start: Any = None,
    *,
    labeller: Any = None,
    route: str = "auto",
    learner: str | None = None,
    features: Any = None,
) -> Any:
    """A fresh run of ``cls`` (a :class:`~ltlaux.learning.Trainer`); see :func:`ltlaux.learning.train`.

    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import Trainer
    >>> trainer = create(Trainer, line_world(3), "F goal")
    >>> trainer.route, trainer.learner.name, trainer.curve_steps
    ('arrays', 'tabular', [0])
    """
    name, config = resolve_learner(learner, config)
    if seed is not None:
        config = config.replace(seed=seed)
    behaviour = resolve_behaviour(behaviour)
    if route not in ROUTES:
        raise ConfigError(f"expected route one of {', '.join(map(repr, ROUTES))}, got {route!r}")
    if name == "deep" and route == "arrays":
        raise ConfigError("expected route 'auto' or 'step' with learner='deep' (a network learns through the "
                          "env's step), got 'arrays'")
    if name == "deep" and warm_start is not None:
        raise ConfigError("expected no warm_start with learner='deep' (a warm start reuses Q tables), got one")
    if features is not None and name != "deep":
        raise ConfigError("expected features= only with learner='deep', got it with the tabular learner")
    if name == "deep" and not hasattr(env, "action_space") and exact_world(env) is not None:
        from ltlaux.envs.arrays import ArrayEnv

        env = ArrayEnv(exact_world(env))         # a world of arrays, seen through step like any env
    world = exact_world(env) if route != "step" and labeller is None and name == "tabular" else None
    if route == "arrays" and world is None:
        why = "a labeller was given" if labeller is not None else "the env has no exact arrays or a dynamics-changing wrapper"
        raise ConfigError(f"expected an environment usable through exact arrays for route='arrays', got one where {why}")
    if isinstance(aux_tasks, (str, bytes)) or not isinstance(aux_tasks, Iterable):
        raise ConfigError(f"expected aux_tasks a list of tasks, got {aux_tasks!r}")
    if warm_start is not None and not isinstance(warm_start, (TaskStates, str, os.PathLike)):
        raise ConfigError(f"expected warm_start a PolicyBank or a checkpoint path, got {type(warm_start).__name__}")
    limit = time_limit(env)
    if limit is not None and limit < config.horizon:   # the env's TimeLimit is honoured on both routes
        config = config.replace(horizon=limit)
    if config.eval_episodes is None:                   # one rollout is exact only where episodes cannot differ
        from ltlaux.envs.graphs import known_deterministic
        from ltlaux.learning.config import STOCHASTIC_EVAL_EPISODES

        exact = world is not None or known_deterministic(env)
        config = config.replace(eval_episodes=1 if exact else STOCHASTIC_EVAL_EPISODES)
    formulas = [task_formula(target)] + [task_formula(t) for t in aux_tasks]
    dfas = [automaton_of(f) for f in formulas]
    stepper = None
    if world is not None:
        letters, start_letter = world.letters, int(np.asarray(world.label_id)[int(world.start)])
        start = int(world.start)
        num_cells, num_actions = (int(x) for x in np.asarray(world.next_cell).shape)
    else:
        from ltlaux.learning.stepping import StepSource

        stepper = StepSource.open(env, dfas, labeller, seed=config.seed)    # checks the actions first
        from ltlaux.learning.vector import vectorised

        stepper = vectorised(stepper, config)         # num_envs > 1 (the deep learner): gymnasium.vector
        if name == "tabular":
            check_indexable(getattr(env, "observation_space", None))
        letters, start_letter, start = stepper.letters, stepper.start_letter, stepper.start
        num_cells, num_actions = stepper.num_cells, stepper.num_actions
    texts = [str(f) for f in formulas]
    if name == "tabular":
        from ltlaux.learning.tabular.bank import build_bank

        bank: TaskStates = build_bank(dfas, texts, letters, start_letter=start_letter, num_cells=num_cells,
                                      num_actions=num_actions, q_init=config.q_init)   # type: ignore[attr-defined]
    else:
        bank = build_states(dfas, texts, letters, start_letter=start_letter, every_state=True)
    if int(bank.task_start[0]) >= bank.num_states:
        verdict = "satisfied" if int(bank.task_start[0]) == bank.accept_id else "violated"
        raise ConfigError(
            f"expected a target task that the start cell's label does not decide, got {formulas[0]} ({verdict} at the start)"
        )
    warn_early_acceptance(dfas, formulas, bank.letters, start_letter, stacklevel=4)
    if world is not None:
        bank.fingerprint = dynamics_fingerprint(world)   # type: ignore[attr-defined]
    warm = 0
    if warm_start is not None:
        warm = persistence.warm_start(bank, warm_start)
    hoa = tuple(d.to_hoa() if hasattr(d, "to_hoa") else "" for d in dfas)
    behaviour_tasks = behaviour.episode_tasks(bank.task_start, bank.num_states)
    the_learner = None
    if name == "deep":
        from ltlaux.learning.deep.learner import DeepLearner

        the_learner = DeepLearner(bank, config, env.observation_space, num_actions, features)  # type: ignore[arg-type]
    trainer = cls(
        world=world,
        bank=bank,
        config=config,
        behaviour=behaviour,
        seed=config.seed,
        rng=np.random.default_rng(config.seed),
        state=new_state(start, int(bank.task_start[behaviour_tasks[0]])),
        visits=np.zeros(num_cells, dtype=np.int64),
        visits_first=np.zeros(num_cells, dtype=np.int64),
        visits_current=np.zeros(num_cells, dtype=np.int64),
        visits_last=np.zeros(num_cells, dtype=np.int64),
        hoa=hoa,
        warm_started=warm,
        stepper=stepper,
        time_limit=limit,
        automata=tuple(dfas),
        learner=the_learner,
    )
    for counts in (trainer.visits, trainer.visits_first, trainer.visits_current):
        counts[start] += 1
    trainer._record()
    return trainer
