"""The paper's experiment on HomeGrid: the food task, three conditions and a reference.

Conditions (section 6 of the paper):

- ``ours``: 20 TaskExplore auxiliary tasks, behaviour ε-greedy on the target;
- ``baseline1``: the same auxiliary tasks, uniformly random behaviour;
- ``baseline2``: 20 random sequential tasks of length 6, ε-greedy on the target;
- ``single``: the target alone, for the claim that the auxiliary tasks do not harm it.

Auxiliary tasks are generated once per seed in the calling process (where the
language model is loaded once) and passed to the workers as formula strings, so
workers only compile automata and run the learning kernel. Each run is a pure
function of (condition, seed, configuration): the same seeds give the same results
on every backend.

The learner's hyper-parameters are one :class:`~ltlaux.learning.TrainConfig`
(``PaperConfig.train``, the paper's values in :data:`PAPER_TRAIN`), and any condition
may override some of them (``PaperConfig.overrides``, e.g. its own ``q_init``). Every
run returns a :class:`~ltlaux.experiments.records.RunRecord`. The configuration lives in
:mod:`ltlaux.experiments.config`, the records in :mod:`ltlaux.experiments.records`.

Record format 2 (``runs.json`` carries ``"format": 2``): the share of visits in the
target's zone is ``zone_share_first`` / ``zone_share_last`` / ``zone_share_all``
(format 1 called them ``kitchen_share_*``, after the food task's zone; :meth:`RunRecord.from_json`
reads both), each record carries the ``train`` configuration it ran with, and
non-finite numbers are written as ``null``.
"""


from __future__ import annotations

import os
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ltlaux._moved import getattr_for
from ltlaux.experiments.config import PaperConfig
from ltlaux.experiments.records import PaperResults, RunRecord

__all__ = ["auxiliary_sets", "context_steps", "discover_objects", "run_one", "run_paper",
           "target_zone"]

#: The configuration's and the records' names lived here too (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)


# ---- one run ---------------------------------------------------------------------------


def _zone_share(world: Any, counts: np.ndarray, zone: str) -> float:
    """Share of the visits in ``counts`` that fall in ``zone`` (0 when nothing was visited;
    ``nan`` without a world of cells, or when the target has no zone)."""
    if world is None or not zone:
        return float("nan")
    counts = np.asarray(counts, dtype=float)
    total = counts.sum()
    if total == 0 or zone not in world.zones:
        return 0.0
    zid = world.zones.index(zone)
    return float(counts[world.zone_id == zid].sum() / total)


def target_zone(catalogue: Any, task: str) -> str:
    """The zone most of the task's objects live in (the kitchen for the food task).

    >>> import homegrid
    >>> from ltlaux.experiments.config import FOOD_TASK
    >>> target_zone(homegrid.make().unwrapped.catalogue, FOOD_TASK)
    'kitchen'
    """
    import automata

    if catalogue is None:
        return ""
    zones = [catalogue[p].zone for p in automata.propositions(automata.parse(task)) if p in catalogue]
    zones = [z for z in zones if z]
    if not zones:
        return ""
    values, counts = np.unique(np.asarray(zones), return_counts=True)
    return str(values[int(np.argmax(counts))])


def _coverage(world: Any, counts: Any) -> float:
    """Share of the cells reachable from the start that ``counts`` visits at least once (``nan`` without a world)."""
    if world is None:
        return float("nan")
    reachable = world.distances(world.start) >= 0
    return float((np.asarray(counts)[reachable] > 0).sum() / reachable.sum())



def run_one(condition: str, seed: int, aux: Sequence[str], config: PaperConfig) -> RunRecord:
    """Train one condition with one seed, with either learner. Runs in a worker process.

    ``aux`` are the auxiliary formulas (empty for ``single``); the learner's settings are
    ``config.learner_for(condition, seed)`` (a ``TrainConfig``, or a ``DeepConfig`` with
    ``config.learner == "deep"``). On a world whose optima are known the curves are returns
    normalised by the optimum, elsewhere plain discounted returns (``return_kind``).

    >>> cfg = PaperConfig().with_changes(steps=2_000, eval_interval=1_000, task="F(fridge & F stove)")
    >>> r = run_one("ours", 0, ["F(microwave & F stove)"], cfg)
    >>> r.steps, len(r.target_online), r.optimal_steps, r.train["q_init"]
    ([0, 1000, 2000], 3, [28, 22], 0.001)
    """
    from ltlaux.learning import Trainer

    task = config.task
    lcfg = config.learner_for(condition, seed)
    env = config.make_env(horizon=lcfg.horizon)
    behaviour = "random" if condition == "baseline1" else "epsilon-greedy"
    if config.learner == "deep":
        import torch

        torch.set_num_threads(1)          # the workers run side by side; one thread each is faster here
    began = time.perf_counter()
    trainer = Trainer.create(env, task, list(aux), behaviour, lcfg, labeller=config.labeller_function())
    # Online performance: the share of the training episodes between two evaluations that
    # satisfied the target (the reward the agent actually collects while it learns).
    online = [float("nan")]
    episodes, accepted = 0, 0
    for stop in [*range(lcfg.eval_interval, lcfg.steps, lcfg.eval_interval), lcfg.steps]:
        trainer.advance(stop)
        e, a = trainer.episodes, trainer.accepted_episodes
        online.append((a - accepted) / (e - episodes) if e > episodes else float("nan"))
        episodes, accepted = e, a
    seconds = time.perf_counter() - began
    run = trainer.result(seconds)
    # Where optima are unknown the curves are the greedy rollouts' discounted returns.
    known = run.optimum_known
    # the settings the run used: eval_episodes and the horizon as the trainer resolved them
    train = trainer.config.to_dict() if config.learner == "tabular" else {**trainer.config.to_dict(), "learner": "deep"}
    return record_from_curves(
        condition, seed, task, aux, config, env, behaviour=behaviour, train=train, steps=run.curves.steps,
        success=run.curves.success, normalised=run.curves.normalised_return if known else run.curves.returns,
        return_kind="normalised" if known else "discounted", cells=trainer.rows_are_cells, online=online,
        final_success=run.final_success, optimal_steps=run.optimal_steps, states=run.bank.num_states,
        episodes=run.episodes, accepted=run.accepted_episodes, visits=run.visits,
        first=run.visits_first_episode, last=run.visits_last_episode, seconds=seconds,
    )


def record_from_curves(condition: str, seed: int, task: str, aux: Sequence[str], config: PaperConfig, env: Any, *,
                       behaviour: str, train: dict[str, Any], steps: Any, success: Any, normalised: Any,
                       online: list[float], final_success: Sequence[bool], optimal_steps: Sequence[int],
                       states: int, episodes: int, accepted: int, visits: Any, first: Any, last: Any,
                       seconds: float, return_kind: str = "normalised", cells: bool = True) -> RunRecord:
    """The :class:`RunRecord` of one finished run, from its curves and visit counts (any learner).

    ``success`` and ``normalised`` are ``[evaluation][task]`` (target first; ``return_kind``
    says whether the returns are normalised by the optimum or plain discounted returns); the
    zone shares, coverage, aux-task zones and ``context_steps`` are computed here, from
    ``env``'s world and catalogue, so every learner reports them the same way. ``cells``:
    the visit counts are per cell of ``env``'s world (else per observation: no zone shares
    and no coverage).
    """
    import warnings

    from ltlaux.envs.loading import env_catalogue

    world = getattr(env.unwrapped, "world", None) if cells else None
    catalogue = env_catalogue(env)
    success = np.asarray(success, dtype=float)
    normalised = np.asarray(normalised, dtype=float)
    n = len(steps)
    has_aux = success.shape[1] > 1
    with warnings.catch_warnings():  # an aux task without an optimum has a nan return
        warnings.simplefilter("ignore", RuntimeWarning)
        aux_return = np.nanmean(normalised[:, 1:], axis=1) if has_aux else np.full(n, np.nan)
    aux_success = success[:, 1:].mean(axis=1) if has_aux else np.full(n, np.nan)
    zone = target_zone(catalogue, task)
    return RunRecord(
        condition=condition,
        seed=seed,
        behaviour=behaviour,
        task=task,
        aux_tasks=list(aux),
        train=train,
        steps=np.asarray(steps).tolist(),
        target_return=normalised[:, 0].tolist(),
        target_success=success[:, 0].tolist(),
        target_online=online,
        aux_success=aux_success.tolist(),
        aux_return=aux_return.tolist(),
        aux_final_success=[bool(s) for s in final_success[1:]],
        optimal_steps=list(optimal_steps),
        bank_states=int(states),
        episodes=int(episodes),
        accepted_episodes=int(accepted),
        visits=np.asarray(visits).tolist(),
        visits_first=np.asarray(first).tolist(),
        visits_last=np.asarray(last).tolist(),
        zone=zone,
        zone_share_first=_zone_share(world, first, zone),
        zone_share_last=_zone_share(world, last, zone),
        zone_share_all=_zone_share(world, visits, zone),
        aux_task_success=success[:, 1:].tolist(),
        aux_task_return=normalised[:, 1:].tolist(),
        aux_zones=[target_zone(catalogue, a) for a in aux],
        coverage_all=_coverage(world, visits),
        coverage_last=_coverage(world, last),
        seconds=seconds,
        context_steps=context_steps(config, condition, discovered=catalogue is None),
        return_kind=return_kind,
    )


# ---- auxiliary tasks, per seed ------------------------------------------------------------


def auxiliary_sets(cfg: PaperConfig, encoder: Any = None) -> dict[int, dict[str, list[str]]]:
    """For every seed, the TaskExplore and the random sequential auxiliary tasks (as text).

    The language model is loaded once here, in the calling process.

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> sets = auxiliary_sets(PaperConfig(seeds=1, n_aux=2), encoder=HashingEncoder())
    >>> [len(v) for v in sets[0].values()]
    [2, 2]
    """
    import automata
    from ltlaux.envs.loading import env_catalogue
    from ltlaux.generation.generate import generate_auxiliary_tasks
    from ltlaux.generation.baselines import random_sequential_tasks
    from ltlaux.generation.feasibility import graph_of

    env = cfg.make_env()
    own = env_catalogue(env)
    _check_context(cfg, own)
    target = automata.parse(cfg.task, propositions=None if own is None else own.names)
    length = len(automata.propositions(target))
    out: dict[int, dict[str, list[str]]] = {}
    need_ours = any(c in cfg.conditions for c in ("ours", "baseline1"))
    for seed in cfg.seed_list:
        sets: dict[str, list[str]] = {"taskexplore": [], "random": []}
        catalogue, experience = own, None
        if own is None and (need_ours or "baseline2" in cfg.conditions):
            catalogue, experience = discover_objects(cfg, env, seed)
        graph = graph_of(env, cfg.labeller_function(), experience) if cfg.check_tasks else None
        if need_ours:
            kwargs: dict[str, Any] = dict(n=cfg.n_aux, seed=seed, encoder=encoder, graph=graph,
                                          **_generation_kwargs(cfg, env, seed, encoder, experience))
            sets["taskexplore"] = [str(t) for t in generate_auxiliary_tasks(target, catalogue, **kwargs)]
        if "baseline2" in cfg.conditions:
            sets["random"] = [str(t) for t in
                              random_sequential_tasks(catalogue, length, cfg.n_aux, seed=seed, exclude=[target],
                                                      graph=graph)]
        out[seed] = sets
    return out


def discover_objects(cfg: PaperConfig, env: Any, seed: int) -> tuple[Any, Any]:
    """The objects of an env without a catalogue: what an exploration of it saw, and the exploration.

    :func:`ltlaux.envs.loading.discover_catalogue` with ``cfg.explore_steps`` steps, ``seed``
    and ``cfg``'s labeller.

    >>> cfg = PaperConfig(env_id="FrozenLake-v1", env_args=(("is_slippery", False),), task="F goal",
    ...                   labeller="ltlaux.envs.labelling:frozen_lake_labeller", explore_steps=500)
    >>> catalogue, experience = discover_objects(cfg, cfg.make_env(), seed=0)
    >>> catalogue.names, experience.steps
    (('goal', 'hole'), 500)
    """
    from ltlaux.generation.discovery import discover_catalogue

    return discover_catalogue(env, cfg.task, cfg.explore_steps, seed=seed, labeller=cfg.labeller_function())


def _check_context(cfg: PaperConfig, catalogue: Any) -> None:
    """Descriptions need a catalogue that has them: refuse ``descriptions``/``masked`` on an env without one."""
    from ltlaux.errors import ConfigError

    if catalogue is None and (cfg.context in ("descriptions", "masked") and not cfg.names_only):
        raise ConfigError(
            f"expected --context names, experience or hybrid with --env {cfg.env_id} (it has no object "
            f"catalogue, so no descriptions), got {cfg.context}")


def _generation_kwargs(cfg: PaperConfig, env: Any = None, seed: int = 0, encoder: Any = None,
                       experience: Any = None) -> dict[str, Any]:
    """The generator's keywords that the configuration decides (``c``, the text source, the context).

    ``"descriptions"`` is the generator's default (nothing to pass); ``"experience"`` and
    ``"hybrid"`` get a context object that explores ``env`` with the run's seed (or uses
    ``experience``, an exploration already made; the hybrid's semantic part then embeds
    the names, the only text such objects have).

    >>> _generation_kwargs(PaperConfig(names_only=True, context="descriptions", ucb_c=0.5))
    {'c': 0.5, 'source': 'names'}
    >>> _generation_kwargs(PaperConfig(context="masked"))
    {'context': 'masked'}
    """
    kwargs: dict[str, Any] = {}
    if cfg.ucb_c is not None:
        kwargs["c"] = cfg.ucb_c
    if cfg.names_only:
        kwargs["source"] = "names"
    if cfg.context in ("names", "masked"):
        kwargs["context"] = cfg.context
    elif cfg.context in ("experience", "hybrid"):
        from ltlaux.generation.context import resolve_context

        kwargs["context"] = resolve_context(cfg.context, env=env if env is not None else cfg.make_env(),
                                            seed=seed, encoder=encoder, explore_steps=cfg.explore_steps,
                                            labeller=cfg.labeller_function(), experience=experience,
                                            source="names" if experience is not None else None)
    return kwargs


def context_steps(cfg: PaperConfig, condition: str, *, discovered: bool = False) -> int:
    """Environment steps a run's auxiliary tasks cost before learning (the experience exploration).

    ``discovered``: the objects themselves came from that exploration (an env without a
    catalogue), so the random sequential tasks of ``baseline2`` cost it too.

    >>> context_steps(PaperConfig(context="hybrid"), "ours"), context_steps(PaperConfig(context="hybrid"), "single")
    (10000, 0)
    >>> context_steps(PaperConfig(), "baseline2", discovered=True)
    10000
    """
    if condition == "single":
        return 0
    if discovered or (cfg.context in ("experience", "hybrid") and condition in ("ours", "baseline1")):
        return cfg.explore_steps
    return 0


def _aux_for(condition: str, sets: dict[str, list[str]]) -> list[str]:
    return {"ours": sets["taskexplore"], "baseline1": sets["taskexplore"],
            "baseline2": sets["random"], "single": []}[condition]


# ---- the sweep ---------------------------------------------------------------------------------


def run_paper(
    cfg: PaperConfig,
    *,
    backend: str = "joblib",
    n_jobs: int = 2,
    address: str | None = None,
    progress: bool = True,
    encoder: Any = None,
    aux_sets: dict[int, dict[str, list[str]]] | None = None,
    save_to: str | os.PathLike[str] | None = None,
    done: Sequence[RunRecord] = (),
) -> PaperResults:
    """Generate the auxiliary tasks, then run every (condition, seed) in parallel.

    ``backend`` is ``"serial"``, ``"joblib"`` (``n_jobs`` processes) or ``"dask"``
    (``address`` of a scheduler); the results are the same on every backend.
    ``aux_sets`` (from :func:`auxiliary_sets`) skips generation. With ``save_to`` the
    experiment so far is written there after every finished run
    (:mod:`ltlaux.experiments.partial`); ``done`` are runs already finished (read back
    from such a file), which are not run again.

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> cfg = PaperConfig(seeds=1, n_aux=2, conditions=("ours", "single")).with_changes(steps=2_000, eval_interval=1_000)
    >>> r = run_paper(cfg, backend="serial", progress=False, encoder=HashingEncoder())
    >>> [(run.condition, len(run.aux_tasks)) for run in r.runs]
    [('ours', 2), ('single', 0)]
    """
    from ltlaux.experiments.sweep import run_jobs

    t0 = time.perf_counter()
    if aux_sets is None:
        aux_sets = auxiliary_sets(cfg, encoder=encoder)
    t1 = time.perf_counter()
    finished = {(r.condition, r.seed): r for r in done}
    keys = [(c, s) for s in cfg.seed_list for c in cfg.conditions]
    todo = [k for k in keys if k not in finished]
    jobs = [dict(condition=c, seed=s, aux=_aux_for(c, aux_sets[s]), config=cfg) for c, s in todo]

    def save(i: int, record: RunRecord) -> None:
        finished[todo[i]] = record
        if save_to is not None:
            from ltlaux.experiments.partial import write_partial

            write_partial(save_to, cfg, aux_sets, [finished[k] for k in keys if k in finished])

    if save_to is not None and todo:        # the tasks are saved before the first run ends
        from ltlaux.experiments.partial import write_partial

        write_partial(save_to, cfg, aux_sets, [finished[k] for k in keys if k in finished])
    run_jobs(run_one, jobs, backend=backend, n_jobs=n_jobs, address=address,
             progress=progress, desc="paper runs", on_result=save)
    runs = [finished[k] for k in keys]
    t2 = time.perf_counter()
    seconds = {"generate": t1 - t0, "train": t2 - t1, "total": t2 - t0,
               "train_run_median": float(np.median([r.seconds for r in runs]))}
    return PaperResults(cfg, runs, aux_sets, seconds, backend)
