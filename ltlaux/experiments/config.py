"""The paper experiment's configuration: the food task, the conditions and :class:`PaperConfig`.

Re-exported by :mod:`ltlaux.experiments.paper`, which runs it.

>>> PaperConfig().train.alpha, FOOD_TASK.startswith("F(kitchen_cabinet")
(0.5, True)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ltlaux._check import check_int
from ltlaux.errors import ConfigError
from ltlaux.learning import TrainConfig

__all__ = ["BUILTIN_CELLS", "CONDITIONS", "CONTEXTS", "DEEP_BUDGET", "FAST", "PAPER_DEEP", "FOOD_TASK", "OVERRIDABLE", "PAPER_TRAIN", "PaperConfig", "fast_config",
           "house_budget", "parse_override"]

#: The paper's food-preparation task (equation 7), with the HomeGrid proposition names.
FOOD_TASK = (
    "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"
)

CONDITIONS = ("ours", "baseline1", "baseline2", "single")

#: The learner's settings of the paper experiment (``seed`` is replaced by each run's seed).
#: ``q_init`` 0.001 rather than the paper's 0: chosen by the defaults sweep (``benchmarks/defaults.py``,
#: docs/claims.md), the smallest optimism that learns the target on houses up to 4,122 reachable
#: cells; with 0 the target is never satisfied on the built-in house at scale 3.
PAPER_TRAIN = TrainConfig(alpha=0.5, gamma=0.95, epsilon=0.1, q_init=0.001, horizon=1_000,
                          steps=400_000, eval_interval=10_000)

#: The cells the agent can reach in the built-in house, whose budget :data:`PAPER_TRAIN` is.
BUILTIN_CELLS = 458

#: The TrainConfig fields a condition may set for itself (``--override COND.FIELD=VALUE``).
OVERRIDABLE = ("epsilon", "alpha", "gamma", "horizon", "q_init")

#: The auxiliary-task contexts the experiment can generate from (:mod:`ltlaux.generation.context`).
CONTEXTS = ("descriptions", "names", "masked", "experience", "hybrid")

_TRAIN_FIELDS = tuple(f.name for f in dataclasses.fields(TrainConfig))


def house_budget(steps: int, cells: int) -> int:
    """``steps`` (a budget for the built-in house) scaled to a house of ``cells`` reachable cells,
    to the nearest 100,000 steps and at least 100,000: the same steps per cell (873 for the
    paper's 400,000), the rule the defaults sweep measured.

    >>> house_budget(400_000, BUILTIN_CELLS), house_budget(400_000, 1_832), house_budget(300_000, 4_122)
    (400000, 1600000, 2700000)
    >>> house_budget(400_000, 20)
    100000
    """
    check_int("steps", steps, 1)
    check_int("cells", cells, 1)
    return max(100_000, int(round(steps * cells / BUILTIN_CELLS / 100_000)) * 100_000)


def parse_override(text: str) -> tuple[str, str, float | int]:
    """Read one per-condition override ``CONDITION.FIELD=VALUE`` (parsed, never evaluated).

    >>> parse_override("baseline1.q_init=1")
    ('baseline1', 'q_init', 1.0)
    >>> parse_override("ours.horizon=200")
    ('ours', 'horizon', 200)
    >>> parse_override("ours.steps=5")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected FIELD among ('epsilon', 'alpha', 'gamma', 'horizon', 'q_init'), got 'steps' at --override ours.steps=5
    """
    where = f"at --override {text}"
    head, sep, value = text.partition("=")
    condition, dot, name = head.strip().partition(".")
    if not sep or not dot:
        raise ConfigError(f"expected CONDITION.FIELD=VALUE (e.g. baseline1.q_init=1), got {text!r} {where}")
    condition, name, value = condition.strip(), name.strip(), value.strip()
    if condition not in CONDITIONS:
        raise ConfigError(f"expected CONDITION among {CONDITIONS}, got {condition!r} {where}")
    if name not in OVERRIDABLE:
        raise ConfigError(f"expected FIELD among {OVERRIDABLE}, got {name!r} {where}")
    try:
        number: float | int = int(value) if name == "horizon" else float(value)
    except ValueError:
        kind = "an integer" if name == "horizon" else "a number"
        raise ConfigError(f"expected VALUE {kind}, got {value!r} {where}") from None
    if isinstance(number, float) and not math.isfinite(number):
        raise ConfigError(f"expected VALUE a finite number, got {value!r} {where}")
    return condition, name, number


@dataclass(frozen=True)
class PaperConfig:
    """What the paper experiment runs; every field is recorded beside the results.

    Attributes:
        seeds: number of seeds (the paper uses 7); seed ``i`` is ``base_seed + i``.
        base_seed: first seed.
        n_aux: auxiliary tasks per condition (the paper uses 20).
        task: the target task.
        conditions: which conditions to run.
        train: the learner's settings (α, γ, ε, q_init, horizon, steps, eval_interval; see
            :class:`~ltlaux.learning.TrainConfig`); its ``seed`` is replaced by each run's seed.
        overrides: per-condition changes of ``train``, as ``(condition, field, value)``
            triples (fields in :data:`OVERRIDABLE`); :meth:`train_for` applies them.
        ucb_c: the exploration constant c of equation (5) (None: the generator's default).
        names_only: generate the aux tasks from object names instead of descriptions (ablation).
        context: where equation (5)'s similarities come from (:mod:`ltlaux.generation.context`):
            ``"hybrid"`` (the default: descriptions and the experience of an exploration),
            ``"descriptions"`` (the paper's own), ``"names"``, ``"masked"``, or
            ``"experience"``; hybrid and experience explore the house for
            ``explore_steps`` steps per seed before learning, recorded with every run that
            uses those tasks as ``context_steps``.
        explore_steps: the exploration budget of the experience and hybrid contexts.
        map_path, objects_path: a house of your own (default: the built-in house).
        scale: blow every cell of the house up to a ``scale x scale`` block
            (:func:`homegrid.scale.scale_grid`): the same rooms and objects, every
            distance about ``scale`` times longer, exploration costlier.
        learner: ``"tabular"`` (the policy bank) or ``"deep"`` (the counterfactual DQN of
            :mod:`ltlaux.learning.deep`; its settings are :meth:`learner_for`'s, ``alpha`` and
            ``q_init`` unused); either learner runs on a house or on any ``env_id``.
        env_id, env_args: any registered Gymnasium environment instead of a house,
            ``gymnasium.make(env_id, **dict(env_args))`` (:func:`ltlaux.envs.loading.make_env`;
            its own ``TimeLimit`` stays). Without an object catalogue of its own, the objects
            are the propositions an exploration of ``explore_steps`` steps saw, per seed
            (:func:`ltlaux.envs.loading.observed_catalogue`; docs/learning.md).
        labeller: ``"module:function"``, the labelling function of the runs
            (:mod:`ltlaux.envs.labelling`; default ``info["propositions"]``); a labeller means the
            step route. Kept as text, so that every worker imports it itself.
        wrappers: ``"module:callable"`` names of wrappers applied to the ``env_id``'s env in
            order, ``wrapper(env) -> env`` (:func:`ltlaux.envs.loading.make_env`), e.g.
            ``"ltlaux.envs.minigrid:MinigridState"`` for the tabular learner on Minigrid.
        deep: the deep learner's own settings over :data:`PAPER_DEEP` (``DeepConfig`` fields
            such as ``num_envs``, ``features``, ``device``, ``batch_size``), as pairs.
        check_tasks: generate only auxiliary tasks the env can satisfy, with its
            episode-ending objects where they can still be satisfied
            (:mod:`ltlaux.generation.feasibility`; both generated conditions and the random
            sequential baseline); ``False`` is the unchecked family (an ablation).

    Build one with keywords of both levels through :meth:`with_changes`:

    >>> cfg = PaperConfig().with_changes(seeds=2, base_seed=5, q_init=1.0, overrides=["baseline1.q_init=0"])
    >>> cfg.seed_list, cfg.train.q_init, cfg.train_for("baseline1").q_init, cfg.train_for("ours").alpha
    ([5, 6], 1.0, 0.0, 0.5)
    >>> PaperConfig().with_changes(steps=0)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected steps an integer >= 1, got 0
    """

    seeds: int = 7
    base_seed: int = 0
    n_aux: int = 20
    task: str = FOOD_TASK
    conditions: tuple[str, ...] = CONDITIONS
    train: TrainConfig = PAPER_TRAIN
    overrides: tuple[tuple[str, str, float | int], ...] = ()
    ucb_c: float | None = None
    names_only: bool = False
    context: str = "hybrid"
    explore_steps: int = 10_000
    map_path: str | None = None
    objects_path: str | None = None
    scale: int = 1
    learner: str = "tabular"
    env_id: str | None = None
    env_args: tuple[tuple[str, Any], ...] = ()
    labeller: str | None = None
    wrappers: tuple[str, ...] = ()
    check_tasks: bool = True
    deep: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if self.learner not in ("tabular", "deep"):
            raise ConfigError(f"expected learner 'tabular' or 'deep', got {self.learner!r}")
        object.__setattr__(self, "deep", tuple(sorted((str(k), tuple(v) if isinstance(v, list) else v)
                                                      for k, v in dict(self.deep).items())))
        if self.deep and self.learner != "deep":
            raise ConfigError(f"expected learner 'deep' with deep settings, got {dict(self.deep)!r} with the tabular "
                              "learner")
        if self.env_id is not None:
            if not isinstance(self.env_id, str) or not self.env_id:
                raise ConfigError(f"expected env_id a Gymnasium environment id, got {self.env_id!r}")
            if self.map_path is not None or self.objects_path is not None or self.scale != 1:
                raise ConfigError("expected either env_id or a house (map_path, objects_path, scale), got both")
        elif self.env_args:
            raise ConfigError(f"expected env_id with env_args, got env_args {dict(self.env_args)!r} alone")
        elif self.wrappers:
            raise ConfigError(f"expected env_id with wrappers, got wrappers {list(self.wrappers)!r} alone")
        if not isinstance(self.wrappers, tuple) or not all(isinstance(w, str) for w in self.wrappers):
            raise ConfigError(f"expected wrappers a tuple of 'module:callable' names, got {self.wrappers!r}")
        if not isinstance(self.check_tasks, bool):
            raise ConfigError(f"expected check_tasks a bool, got {self.check_tasks!r}")
        check_int("seeds", self.seeds, 1)
        check_int("scale", self.scale, 1)
        if not isinstance(self.train, TrainConfig):
            raise ConfigError(f"expected train a TrainConfig, got {type(self.train).__name__}")
        check_int("steps", self.train.steps, 1)
        bad = [c for c in self.conditions if c not in CONDITIONS]
        if bad:
            raise ConfigError(f"expected conditions among {CONDITIONS}, got {bad!r}")
        if self.context not in CONTEXTS:
            raise ConfigError(f"expected context among {CONTEXTS} in the paper experiment, got {self.context!r}")
        if self.names_only and self.context not in ("descriptions", "names"):
            raise ConfigError(f"expected names_only with context 'descriptions' or 'names' (the default context is "
                              f"'hybrid'), got context={self.context!r}")
        check_int("explore_steps", self.explore_steps, 1)
        seen: set[tuple[str, str]] = set()
        for item in self.overrides:
            if not (isinstance(item, tuple) and len(item) == 3):
                raise ConfigError(f"expected overrides as (condition, field, value) triples, got {item!r}")
            condition, name, _ = item
            if condition not in CONDITIONS or name not in OVERRIDABLE:
                raise ConfigError(f"expected an override of {OVERRIDABLE} for a condition of {CONDITIONS}, "
                                  f"got {condition}.{name}")
            if (condition, name) in seen:
                raise ConfigError(f"expected one override per condition and field, got {condition}.{name} twice")
            seen.add((condition, name))
        for condition in {c for c, _, _ in self.overrides}:
            self.train_for(condition)  # validates the overridden values

    @property
    def seed_list(self) -> list[int]:
        return [self.base_seed + i for i in range(self.seeds)]

    def train_for(self, condition: str, seed: int | None = None) -> TrainConfig:
        """The learner's settings of one condition (``train`` with its overrides), for ``seed``.

        >>> PaperConfig(overrides=(("ours", "epsilon", 0.2),)).train_for("ours", seed=3).to_dict()["epsilon"]
        0.2
        """
        changes: dict[str, Any] = {name: value for c, name, value in self.overrides if c == condition}
        if seed is not None:
            changes["seed"] = seed
        return self.train.replace(**changes) if changes else self.train

    def learner_for(self, condition: str, seed: int | None = None) -> Any:
        """The configuration the run's learner takes: :meth:`train_for` for the tabular learner;
        for the deep one a :class:`~ltlaux.learning.deep.config.DeepConfig` with its ``gamma``,
        ``epsilon``, ``horizon``, ``steps``, ``eval_interval`` and ``seed`` and the network
        settings of :data:`PAPER_DEEP` (``alpha`` and ``q_init`` do not apply).

        >>> cfg = PaperConfig(learner="deep").with_changes(steps=100, eval_interval=50)
        >>> d = cfg.learner_for("ours", seed=2); type(d).__name__, d.steps, d.seed, d.hidden, d.head
        ('DeepConfig', 100, 2, (128, 128), 'state')
        >>> PaperConfig(learner="deep", deep={"num_envs": 2, "features": "flat"}).with_changes(
        ...     steps=100, eval_interval=50).learner_for("ours", 0).num_envs
        2
        """
        tcfg = self.train_for(condition, seed)
        if self.learner != "deep":
            return tcfg
        from ltlaux.learning.deep.config import DeepConfig

        return DeepConfig(gamma=tcfg.gamma, epsilon=tcfg.epsilon, horizon=tcfg.horizon, steps=tcfg.steps,
                          eval_interval=tcfg.eval_interval, eval_episodes=tcfg.eval_episodes, seed=tcfg.seed,
                          **(PAPER_DEEP | dict(self.deep)))

    def with_changes(self, **changes: Any) -> PaperConfig:
        """A copy with some fields changed; TrainConfig fields (``steps``, ``q_init``...) go to ``train``.

        ``overrides`` may be given as ``CONDITION.FIELD=VALUE`` strings (:func:`parse_override`).

        >>> PaperConfig().with_changes(steps=1_000, eval_interval=500, seeds=1).train.steps
        1000
        """
        train = {k: changes.pop(k) for k in list(changes) if k in _TRAIN_FIELDS}
        if "overrides" in changes:
            changes["overrides"] = tuple(parse_override(o) if isinstance(o, str) else tuple(o)
                                         for o in changes["overrides"])
        if "conditions" in changes:
            changes["conditions"] = tuple(changes["conditions"])
        if "env_args" in changes:
            changes["env_args"] = _env_args(changes["env_args"])
        if "wrappers" in changes:
            changes["wrappers"] = tuple(changes["wrappers"])
        base = self.train.replace(**train) if train else self.train
        return replace(self, train=base, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields; ``overrides`` as ``{condition: {field: value}}``.

        >>> d = PaperConfig(overrides=(("baseline1", "q_init", 1.0),)).to_dict()
        >>> d["train"]["q_init"], d["overrides"]
        (0.001, {'baseline1': {'q_init': 1.0}})
        """
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["conditions"] = list(self.conditions)
        d["train"] = self.train.to_dict()
        overrides: dict[str, dict[str, Any]] = {}
        for condition, name, value in self.overrides:
            overrides.setdefault(condition, {})[name] = value
        d["overrides"] = overrides
        d["env_args"] = dict(self.env_args)
        d["wrappers"] = list(self.wrappers)
        d["deep"] = {k: list(v) if isinstance(v, tuple) else v for k, v in self.deep}
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> PaperConfig:
        """The inverse of :meth:`to_dict`; also reads format 1 (TrainConfig fields at the top level).

        >>> cfg = PaperConfig(seeds=2, overrides=(("ours", "q_init", 0.5),))
        >>> PaperConfig.from_dict(cfg.to_dict()) == cfg
        True
        >>> PaperConfig.from_dict({"seeds": 3, "steps": 300000, "epsilon": 0.1}).train.steps
        300000
        """
        data = dict(data)
        train = dict(data.pop("train", {}) or {})
        for name in _TRAIN_FIELDS:
            if name in data:
                train[name] = data.pop(name)
        overrides = data.pop("overrides", {}) or {}
        triples = tuple((c, name, value) for c, fields in overrides.items() for name, value in fields.items())
        if "conditions" in data:
            data["conditions"] = tuple(data["conditions"])
        if "env_args" in data:
            data["env_args"] = _env_args(data["env_args"] or {})
        if "wrappers" in data:
            data["wrappers"] = tuple(data["wrappers"] or ())
        if "deep" in data:
            data["deep"] = tuple((data["deep"] or {}).items())
        known = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in known}, train=PAPER_TRAIN.replace(**train),
                   overrides=triples)

    def make_env(self, horizon: int | None = None) -> Any:
        """The environment of this experiment (the built-in house unless files are given).

        A house's ``TimeLimit`` is ``horizon`` (default ``train.horizon``; a condition with
        its own horizon passes it); an ``env_id``'s env keeps its own limit.

        >>> PaperConfig(scale=2).make_env().unwrapped.world.width
        58
        """
        if self.env_id is not None:
            from ltlaux.envs.loading import make_env

            return make_env(self.env_id, self.env_args, wrappers=self.wrappers)
        import homegrid

        horizon = self.train.horizon if horizon is None else horizon
        if self.scale == 1:
            return homegrid.make(self.map_path, self.objects_path, max_episode_steps=horizon)

        from homegrid.scale import scale_map_text
        from homegrid.house import default_map_path, default_objects_path

        map_path = Path(self.map_path) if self.map_path else default_map_path()
        objects_path = Path(self.objects_path) if self.objects_path else default_objects_path()
        text = scale_map_text(map_path.read_text(encoding="utf-8-sig"), self.scale, str(map_path))
        return homegrid.load_map(text, objects_path.read_text(encoding="utf-8-sig"),
                                 map_source=f"{map_path} (scaled x{self.scale})", objects_source=str(objects_path),
                                 max_episode_steps=horizon)

    def reachable_cells(self) -> int:
        """The cells the agent can reach from the start in this experiment's house.

        >>> PaperConfig().reachable_cells(), PaperConfig(scale=2).reachable_cells()
        (458, 1832)
        """
        if self.env_id is not None:
            raise ConfigError(f"expected a house (map_path, objects_path, scale), got env_id {self.env_id!r}")
        # scaling blows every cell up to a scale x scale block, walls included: the reachable
        # cells are scale ** 2 times the house's own (counted without building the big house)
        world = replace(self, scale=1).make_env().unwrapped.world
        return int((world.distances(world.start) >= 0).sum()) * self.scale ** 2

    def with_house_budget(self) -> PaperConfig:
        """A copy whose ``steps`` are scaled from the built-in house to this house by its reachable
        cells (:func:`house_budget`); unchanged for an ``env_id``.

        ``experiment paper`` applies it when ``--steps`` is not given: the defaults sweep found
        the paper's 873 steps per cell (with q_init 0.001) enough to learn the target on every
        house tried up to 4,122 cells, and a fixed 400,000 not enough on the larger ones.

        >>> PaperConfig(scale=2).with_house_budget().train.steps, PaperConfig().with_house_budget().train.steps
        (1600000, 400000)
        """
        if self.env_id is not None:
            return self
        return self.with_changes(steps=house_budget(self.train.steps, self.reachable_cells()))

    def labeller_function(self) -> Any:
        """The labeller :attr:`labeller` names, imported (``None`` without one).

        >>> PaperConfig(labeller="ltlaux.envs.labelling:info_labeller").labeller_function().__name__
        'info_labeller'
        """
        if self.labeller is None:
            return None
        from ltlaux.envs.loading import load_labeller

        return load_labeller(self.labeller)


def _env_args(value: Any) -> tuple[tuple[str, Any], ...]:
    """``env_args`` as sorted ``(key, value)`` pairs, from a mapping, pairs or ``KEY=VALUE`` strings.

    >>> _env_args({"b": 1, "a": True}), _env_args(["is_slippery=false"])
    ((('a', True), ('b', 1)), (('is_slippery', False),))
    """
    from ltlaux.envs.loading import parse_env_arg

    items = value.items() if isinstance(value, Mapping) else [parse_env_arg(v) if isinstance(v, str) else tuple(v)
                                                               for v in value]
    pairs = dict(items)
    return tuple(sorted(pairs.items()))


FAST = dict(seeds=3, steps=300_000, eval_interval=10_000)

#: The smaller default budget of ``experiment paper --learner deep`` (a network update per step).
DEEP_BUDGET = dict(steps=30_000, eval_interval=5_000)

#: The network settings of the deep paper runs (the rest of ``DeepConfig`` at its defaults);
#: one output head per automaton state, which learned the paper's task on the built-in house
#: where the state embedding did not (``benchmarks/deep.py --parts paper``, docs/deep.md).
PAPER_DEEP: dict[str, Any] = {"hidden": (128, 128), "batch_size": 128, "epsilon_decay_steps": 10_000, "head": "state"}


def fast_config(**changes: Any) -> PaperConfig:
    """The reduced experiment of ``--fast`` and ``make demo`` (fewer seeds and steps).

    >>> fast_config().seeds, fast_config(steps=1_000).train.steps
    (3, 1000)
    """
    return PaperConfig().with_changes(**{**FAST, **changes})
