"""Import paths that moved, in one table: the old path keeps working and warns with the new one.

The package was reorganised so that its tree shows the method (``docs/layout.md``):
``ltlaux.generation`` (contexts, embeddings, clustering, templates, equation (5),
baselines), ``ltlaux.learning`` (one pipeline, with ``tabular/`` and ``deep/`` beneath
it), ``ltlaux.envs`` (labellers, wrappers, env loading, the peers' task suites, example
worlds). Every import path of the old layout still works for one release:

- :data:`MODULES`: an old module path and the module that now holds its contents.
  Importing the old path emits a :class:`DeprecationWarning` naming the new one and
  gives a stand-in module whose attributes are looked up in the new module;
- :data:`NAMES`: a name that left its module (or whose module was split), and where it
  is now (``"module:attribute"``). Old module paths look their names up here first, and
  a module that lost names answers for them through :func:`getattr_for` (PEP 562).

Nothing else in the package re-exports a name from another module.

>>> import sys, warnings
>>> _ = sys.modules.pop("ltlaux.generate", None)     # as in a fresh process
>>> with warnings.catch_warnings(record=True) as caught:
...     warnings.simplefilter("always")
...     from ltlaux.generate import random_swap_tasks
>>> for w in caught: print(w.category.__name__, w.message)
DeprecationWarning ltlaux.generate moved to ltlaux.generation.generate (the old path works for one release)
DeprecationWarning ltlaux.generate.random_swap_tasks moved to ltlaux.generation.baselines.random_swap_tasks
>>> random_swap_tasks.__module__
'ltlaux.generation.baselines'
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["MODULES", "NAMES", "getattr_for", "install", "resolve"]

#: Old module path -> the module that now holds what it held.
MODULES: dict[str, str] = {
    "ltlaux.labelling": "ltlaux.envs.labelling",
    "ltlaux.environments": "ltlaux.envs.loading",
    "ltlaux.wrappers": "ltlaux.envs.wrappers",
    "ltlaux.office": "ltlaux.envs.office_tasks",
    "ltlaux.craft": "ltlaux.envs.craft_tasks",
    "ltlaux.learning.examples": "ltlaux.envs.examples",
    "ltlaux.descriptions": "ltlaux.generation.descriptions",
    "ltlaux.embeddings": "ltlaux.generation.embeddings",
    "ltlaux.embedding_cache": "ltlaux.generation.embedding_cache",
    "ltlaux.experience": "ltlaux.generation.experience",
    "ltlaux.context": "ltlaux.generation.context",
    "ltlaux.clustering": "ltlaux.generation.clustering",
    "ltlaux.template": "ltlaux.generation.template",
    "ltlaux.generate": "ltlaux.generation.generate",
    "ltlaux.baselines": "ltlaux.generation.baselines",
    "ltlaux.experiments.testing": "ltlaux.experiments.examples",
    # one pipeline, two learners: the tabular learner's files under learning/tabular/
    "ltlaux.learning.product": "ltlaux.learning.tabular.bank",
    "ltlaux.learning.kernel": "ltlaux.learning.tabular.kernel",
    # the deep learner lives under learning/deep/ and learns through the one pipeline
    "ltlaux.deep": "ltlaux.learning.deep",
    "ltlaux.deep.config": "ltlaux.learning.deep.config",
    "ltlaux.deep.features": "ltlaux.learning.deep.features",
    "ltlaux.deep.network": "ltlaux.learning.deep.network",
    "ltlaux.deep.replay": "ltlaux.learning.deep.replay",
    "ltlaux.deep.sb3": "ltlaux.learning.deep.sb3",
    "ltlaux.deep.relabel": "ltlaux.learning.states",
    "ltlaux.deep.train": "ltlaux.learning.train",
    "ltlaux.deep.cli": "ltlaux.commands.train",
    "ltlaux.deep.paper": "ltlaux.experiments.paper",
    "ltlaux.deep.envs": "ltlaux.envs.examples",
}

#: ``(old module, name)`` -> ``"new.module:name"`` for names that left their module.
NAMES: dict[tuple[str, str], str] = {
    # the labellers' short path: every labeller beside its env, Minigrid's in ltlaux.envs.minigrid
    ("ltlaux.labelling", "minigrid_labeller"): "ltlaux.envs.minigrid:minigrid_labeller",
    # equation (5) and the baselines are two modules now; generate no longer re-exports them
    ("ltlaux.generate", "random_sequential_tasks"): "ltlaux.generation.baselines:random_sequential_tasks",
    ("ltlaux.generate", "random_swap_tasks"): "ltlaux.generation.baselines:random_swap_tasks",
    ("ltlaux.generate", "sequence_formula"): "ltlaux.generation.baselines:sequence_formula",
    ("ltlaux.generate", "AuxTask"): "ltlaux.generation.tasks:AuxTask",
    ("ltlaux.generate", "format_formula"): "ltlaux.generation.tasks:format_formula",
    ("ltlaux.generate", "count_distinct_tasks"): "ltlaux.generation.tasks:count_distinct_tasks",
    ("ltlaux.generate", "DEFAULT_C"): "ltlaux.generation.ucb:DEFAULT_C",
    ("ltlaux.generate", "ucb_choice"): "ltlaux.generation.ucb:ucb_choice",
    ("ltlaux.generate", "ucb_ranking"): "ltlaux.generation.ucb:ucb_ranking",
    ("ltlaux.generate", "ucb_scores"): "ltlaux.generation.ucb:ucb_scores",
    ("ltlaux.environments", "discover_catalogue"): "ltlaux.generation.discovery:discover_catalogue",
    # the paper experiment's configuration and records have modules of their own
    ("ltlaux.experiments.paper", "CONDITIONS"): "ltlaux.experiments.config:CONDITIONS",
    ("ltlaux.experiments.paper", "CONTEXTS"): "ltlaux.experiments.config:CONTEXTS",
    ("ltlaux.experiments.paper", "DEEP_BUDGET"): "ltlaux.experiments.config:DEEP_BUDGET",
    ("ltlaux.experiments.paper", "FAST"): "ltlaux.experiments.config:FAST",
    ("ltlaux.experiments.paper", "FOOD_TASK"): "ltlaux.experiments.config:FOOD_TASK",
    ("ltlaux.experiments.paper", "OVERRIDABLE"): "ltlaux.experiments.config:OVERRIDABLE",
    ("ltlaux.experiments.paper", "PAPER_TRAIN"): "ltlaux.experiments.config:PAPER_TRAIN",
    ("ltlaux.experiments.paper", "fast_config"): "ltlaux.experiments.config:fast_config",
    ("ltlaux.experiments.paper", "parse_override"): "ltlaux.experiments.config:parse_override",
    ("ltlaux.experiments.paper", "AUX_GROUPS"): "ltlaux.experiments.records:AUX_GROUPS",
    ("ltlaux.experiments.paper", "RECORD_FORMAT"): "ltlaux.experiments.records:RECORD_FORMAT",
    ("ltlaux.experiments.paper", "aux_breakdown"): "ltlaux.experiments.records:aux_breakdown",
    ("ltlaux.experiments.paper", "aux_task_rows"): "ltlaux.experiments.records:aux_task_rows",
    # ltlaux.deep's names, and those of its modules that are gone
    ("ltlaux.deep", "DeepConfig"): "ltlaux.learning.deep.config:DeepConfig",
    ("ltlaux.deep", "RELABEL_MODES"): "ltlaux.learning.deep.config:RELABEL_MODES",
    ("ltlaux.deep", "CallableFeatures"): "ltlaux.learning.deep.features:CallableFeatures",
    ("ltlaux.deep", "Features"): "ltlaux.learning.deep.features:Features",
    ("ltlaux.deep", "MultiOneHot"): "ltlaux.learning.deep.features:MultiOneHot",
    ("ltlaux.deep", "OneHot"): "ltlaux.learning.deep.features:OneHot",
    ("ltlaux.deep", "Scaled"): "ltlaux.learning.deep.features:Scaled",
    ("ltlaux.deep", "features_for"): "ltlaux.learning.deep.features:features_for",
    ("ltlaux.deep", "QNetwork"): "ltlaux.learning.deep.network:QNetwork",
    ("ltlaux.deep", "ReplayBuffer"): "ltlaux.learning.deep.replay:ReplayBuffer",
    ("ltlaux.deep", "StateSpace"): "ltlaux.learning.states:TaskStates",
    ("ltlaux.deep", "DeepTrainer"): "ltlaux.learning.trainer:Trainer",
    ("ltlaux.deep", "DeepRun"): "ltlaux.learning.results:TrainingRun",
    ("ltlaux.deep", "DeepCurves"): "ltlaux.learning.results:LearningCurves",
    ("ltlaux.deep", "train_deep"): "ltlaux._moved:train_deep",
    ("ltlaux.deep", "resume_deep"): "ltlaux._moved:resume_deep",
    ("ltlaux.deep", "relabel"): "ltlaux._moved:relabel",
    ("ltlaux.deep", "task_optimum_steps"): "ltlaux._moved:task_optimum_steps",
    ("ltlaux.deep.train", "DeepTrainer"): "ltlaux.learning.trainer:Trainer",
    ("ltlaux.deep.train", "DeepRun"): "ltlaux.learning.results:TrainingRun",
    ("ltlaux.deep.train", "DeepCurves"): "ltlaux.learning.results:LearningCurves",
    ("ltlaux.deep.train", "train_deep"): "ltlaux._moved:train_deep",
    ("ltlaux.deep.train", "resume_deep"): "ltlaux._moved:resume_deep",
    ("ltlaux.deep.train", "task_optimum_steps"): "ltlaux._moved:task_optimum_steps",
    ("ltlaux.deep.relabel", "StateSpace"): "ltlaux.learning.states:TaskStates",
    ("ltlaux.deep.relabel", "relabel"): "ltlaux._moved:relabel",
    ("ltlaux.deep.cli", "run_deep"): "ltlaux.commands.train:run",
    ("ltlaux.deep.cli", "format_deep_run"): "ltlaux.commands.train:format_run",
    ("ltlaux.deep", "relabel_reference"): "ltlaux._moved:relabel_reference",
    ("ltlaux.deep.relabel", "relabel_reference"): "ltlaux._moved:relabel_reference",
    ("ltlaux.deep.paper", "run_one_deep"): "ltlaux._moved:run_one_deep",
    ("ltlaux.deep.paper", "PAPER_DEEP"): "ltlaux.experiments.config:PAPER_DEEP",
    # the policy bank's module was split: the state space is shared by both learners
    ("ltlaux.learning.product", "DfaLike"): "ltlaux.learning.tasks:DfaLike",
    ("ltlaux.learning.product", "early_acceptance"): "ltlaux.learning.tasks:early_acceptance",
    ("ltlaux.learning.product", "state_key_of"): "ltlaux.learning.transitions:state_key_of",
    ("ltlaux.learning.product", "transition_tables"): "ltlaux.learning.transitions:transition_tables",
    ("ltlaux.learning.kernel", "S_CELL"): "ltlaux.learning.counters:S_CELL",
    ("ltlaux.learning.kernel", "S_UB"): "ltlaux.learning.counters:S_UB",
    ("ltlaux.learning.kernel", "S_EP_STEP"): "ltlaux.learning.counters:S_EP_STEP",
    ("ltlaux.learning.kernel", "S_EPISODE"): "ltlaux.learning.counters:S_EPISODE",
    ("ltlaux.learning.kernel", "S_ACCEPTED"): "ltlaux.learning.counters:S_ACCEPTED",
    ("ltlaux.learning.kernel", "S_STEPS"): "ltlaux.learning.counters:S_STEPS",
    ("ltlaux.learning.kernel", "new_state"): "ltlaux.learning.counters:new_state",
    # ltlaux.learning.evaluation keeps Evaluation; the optimum and the compiled rollouts moved
    ("ltlaux.learning.evaluation", "Optimum"): "ltlaux.learning.optimum:Optimum",
    ("ltlaux.learning.evaluation", "distances"): "ltlaux.learning.optimum:distances",
    ("ltlaux.learning.evaluation", "task_optimum"): "ltlaux.learning.optimum:task_optimum",
    ("ltlaux.learning.evaluation", "optimal_distances"): "ltlaux.learning.optimum:optimal_distances",
    ("ltlaux.learning.evaluation", "greedy_evaluation"): "ltlaux.learning.tabular.rollouts:greedy_evaluation",
    ("ltlaux.learning.evaluation", "greedy_rollouts"): "ltlaux.learning.tabular.rollouts:greedy_rollouts",
    ("ltlaux.learning.evaluation", "evaluate"): "ltlaux.learning.tabular.rollouts:greedy_evaluation",
    # the entry points' module listed names of other modules
    ("ltlaux.learning.train", "EarlyAcceptanceWarning"): "ltlaux.learning.tasks:EarlyAcceptanceWarning",
    ("ltlaux.learning.train", "LearningCurves"): "ltlaux.learning.results:LearningCurves",
    ("ltlaux.learning.train", "TrainingRun"): "ltlaux.learning.results:TrainingRun",
    ("ltlaux.learning.train", "Trainer"): "ltlaux.learning.trainer:Trainer",
    ("ltlaux.learning.train", "load_bank"): "ltlaux.learning.persistence:load_bank",
    ("ltlaux.learning.train", "world_of"): "ltlaux.learning.sources:world_of",
    ("ltlaux.learning.train", "task_formula"): "ltlaux.learning.tasks:task_formula",
    ("ltlaux.learning.config", "check_int"): "ltlaux._check:check_int",
    ("ltlaux.learning.trainer", "ROUTES"): "ltlaux.learning.start:ROUTES",
    ("ltlaux.experiments.sensitivity", "CLAIM_LABELS"): "ltlaux.experiments.sensitivity_report:CLAIM_LABELS",
    ("ltlaux.experiments.sensitivity", "CODES"): "ltlaux.experiments.sensitivity_report:CODES",
    ("ltlaux.experiments.sensitivity", "format_phase_table"): "ltlaux.experiments.sensitivity_report:format_phase_table",
    ("ltlaux.experiments.sensitivity", "phase_markdown"): "ltlaux.experiments.sensitivity_report:phase_markdown",
    ("ltlaux.experiments.sensitivity", "phase_rows"): "ltlaux.experiments.sensitivity_report:phase_rows",
    ("ltlaux.experiments.sensitivity", "verdict_figure"): "ltlaux.experiments.sensitivity_report:verdict_figure",
    ("ltlaux.experiments.sensitivity", "write_sensitivity"): "ltlaux.experiments.sensitivity_report:write_sensitivity",
    ("ltlaux.commands.experiment", "grid_from_args"): "ltlaux.commands.sensitivity:grid_from_args",
    ("ltlaux.learning.stepping", "ObservationIndex"): "ltlaux.learning.observations:ObservationIndex",
    ("ltlaux.learning.train", "_fingerprint"): "ltlaux.learning.sources:world_fingerprint",
    ("ltlaux.learning.train", "_dynamics_fingerprint"): "ltlaux.learning.sources:dynamics_fingerprint",
    ("ltlaux.learning", "ArrayWorld"): "ltlaux.envs.arrays:ArrayWorld",
    ("ltlaux.learning.sources", "ArrayWorld"): "ltlaux.envs.arrays:ArrayWorld",
    ("ltlaux.learning.examples", "ArrayWorld"): "ltlaux.envs.arrays:ArrayWorld",
}


def resolve(target: str) -> Any:
    """The object a ``"module:attribute"`` entry of :data:`NAMES` names.

    >>> resolve("ltlaux.envs.arrays:ArrayWorld").__name__
    'ArrayWorld'
    """
    module, _, attribute = target.partition(":")
    obj: Any = importlib.import_module(module)
    for part in attribute.split("."):
        obj = getattr(obj, part)
    return obj


def _moved_name(module: str, name: str) -> Any:
    target = NAMES[(module, name)]
    new_module, _, attribute = target.partition(":")
    warnings.warn(f"{module}.{name} moved to {new_module}.{attribute}", DeprecationWarning, stacklevel=3)
    return resolve(target)


def getattr_for(module: str) -> Callable[[str], Any]:
    """A module-level ``__getattr__`` (PEP 562) for ``module``: its moved names, warned.

    >>> import warnings, ltlaux.learning as L
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = L.ArrayWorld
    >>> str(caught[0].message)
    'ltlaux.learning.ArrayWorld moved to ltlaux.envs.arrays.ArrayWorld'
    """

    def __getattr__(name: str) -> Any:
        if (module, name) in NAMES:
            return _moved_name(module, name)
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__


class _MovedModule(types.ModuleType):
    """What an old module path imports as: its names come from :data:`NAMES`, else the new module."""

    def __init__(self, old: str, new: str) -> None:
        super().__init__(old, f"Moved to {new}; this path works for one release.")
        self.__path__: list[str] = []          # so that old sub-module paths can be imported below it
        self._ltlaux_new = new

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        old = self.__name__
        if (old, name) in NAMES:
            value = _moved_name(old, name)
        else:
            value = getattr(importlib.import_module(self._ltlaux_new), name)
        setattr(self, name, value)        # looked up (and warned) once
        return value

    def __dir__(self) -> list[str]:
        names = {n for (m, n) in NAMES if m == self.__name__}
        return sorted(names | set(dir(importlib.import_module(self._ltlaux_new))))


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the old module paths of :data:`MODULES`."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MODULES:
            return None
        return importlib.machinery.ModuleSpec(fullname, self, is_package=True)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        return _MovedModule(spec.name, MODULES[spec.name])

    def exec_module(self, module: types.ModuleType) -> None:
        new = MODULES[module.__name__]
        warnings.warn(f"{module.__name__} moved to {new} (the old path works for one release)",
                      DeprecationWarning, stacklevel=2)


_FINDER = _Finder()


def install() -> None:
    """Put the finder of the old paths on ``sys.meta_path`` (once; ``import ltlaux`` does it).

    >>> install(); sum(isinstance(f, _Finder) for f in sys.meta_path)
    1
    """
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_FINDER)


# ---- the deep learner's former entry points, on the one pipeline ---------------------------


def train_deep(env: Any, target: Any, aux_tasks: Any = (), behaviour: Any = "epsilon-greedy", config: Any = None,
               **kwargs: Any) -> Any:
    """``ltlaux.deep.train_deep``: now ``ltlaux.train(env, target, aux, learner="deep", ...)``."""
    return resolve("ltlaux.learning.train:train")(env, target, aux_tasks, learner="deep", behaviour=behaviour,
                                                  config=config, **kwargs)


def resume_deep(path: Any, steps: Any = None, **kwargs: Any) -> Any:
    """``ltlaux.deep.resume_deep(path)``: now ``ltlaux.resume(env, path)``; the env is no longer in the checkpoint."""
    raise resolve("ltlaux.errors:ConfigError")(
        "expected ltlaux.resume(env, path) (a checkpoint holds no pickled environment any more), got "
        f"resume_deep({str(path)!r})")


def relabel(space: Any, columns: Any) -> Any:
    """``ltlaux.deep.relabel.relabel(space, columns)``: now ``space.relabel(columns)`` (rewards as float32)."""
    nxt, reward, done = space.relabel(columns)
    return nxt, reward.astype("float32"), done


def relabel_reference(space: Any, letters: Any) -> Any:
    """``ltlaux.deep.relabel.relabel_reference``: every state's ``(u, u', reward, done)`` from each task's reward machine."""
    reward_machine = resolve("automata:reward_machine")
    state_key_of = resolve("ltlaux.learning.transitions:state_key_of")
    out = []
    machines = [reward_machine(d) for d in space.automata]
    for letter in letters:
        rows = []
        for t, rm in enumerate(machines):
            for q in range(rm.num_states):
                u = space.state_of(state_key_of(space.automata[t], t, q))
                if bool(rm.terminal[q]) or u is None:
                    continue
                q2, r, done = rm.step(q, letter)
                v = (space.accept_id if r > 0 else space.dead_id) if done else space.state_of(
                    state_key_of(space.automata[t], t, q2))
                rows.append((int(u), int(v), float(r), bool(done)))
        out.append(rows)
    return out


def task_optimum_steps(env: Any, space: Any, gamma: float, horizon: int) -> Any:
    """``ltlaux.deep.train.task_optimum_steps``: the BFS optimum of every task (``None`` without exact arrays)."""
    import numpy as np

    world = resolve("ltlaux.learning.sources:exact_world")(env)
    if world is None:
        return None
    build_bank = resolve("ltlaux.learning.tabular.bank:build_bank")
    distances = resolve("ltlaux.learning.optimum:distances")
    task_optimum = resolve("ltlaux.learning.optimum:task_optimum")
    extended = resolve("ltlaux.learning.tabular.kernel:extended_delta_t")
    label_id = np.asarray(world.label_id, dtype=np.int32)
    next_cell = np.asarray(world.next_cell, dtype=np.int32)
    bank = build_bank(list(space.automata), list(space.tasks), world.letters, start_letter=int(label_id[int(world.start)]),
                      num_cells=int(next_cell.shape[0]), num_actions=int(next_cell.shape[1]))
    opt = task_optimum(distances(extended(bank.delta), next_cell, label_id), bank.task_start, int(world.start),
                       gamma, horizon)
    return tuple(int(x) if int(x) <= horizon else -1 for x in opt.steps)


def run_one_deep(condition: str, seed: int, task: str, aux: Any, cfg: Any) -> Any:
    """``ltlaux.deep.paper.run_one_deep``: now ``ltlaux.experiments.paper.run_one`` with ``PaperConfig(learner="deep")``."""
    return resolve("ltlaux.experiments.paper:run_one")(condition, seed, list(aux), cfg.with_changes(task=task))
