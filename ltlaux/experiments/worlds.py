"""The paper's experiment on every world the project runs: ``ltlaux experiment worlds``.

One :class:`~ltlaux.experiments.config.PaperConfig` per world (:func:`world_configs`), the
four conditions each, the six claims judged on AUC and final values
(:func:`~ltlaux.experiments.claims.check_claims`), one row per world
(:func:`worlds_markdown`). The worlds and their settings, all in the open:

- the built-in house and the three suite houses (``homegrid/data/suite``), with the
  experiment's defaults (q_init 0.001, the hybrid context, the budget of the house's size,
  :meth:`~ltlaux.experiments.config.PaperConfig.with_house_budget`); a suite house's target visits six objects of its first zone,
  drawn by the context benchmark's fixed rule (``benchmarks/context.py``) before anything
  was measured;
- reward_machines' Office world (task "coffee", ``ltlaux.envs.office_tasks``) and Craft
  world (map 1, task "bed", ``ltlaux.envs.craft_tasks``; its map comes from
  reward_machines, ``craft_map``), with their own catalogues;
- FrozenLake (deterministic and slippery), CliffWalking and Taxi through the labellers of
  :mod:`ltlaux.envs.toy_text`, and Minigrid's DoorKey-5x5 through
  :class:`ltlaux.envs.minigrid.MinigridState`: no catalogue, so the objects are what an
  exploration saw and the aux tasks come from the experience context, checked against the
  env's graph (:mod:`ltlaux.generation.feasibility`; fewer than 20 where the template
  admits fewer).

>>> sorted(world_configs())[:4]
['annex', 'cliffwalking', 'doorkey', 'flat']
>>> world_configs()["frozenlake"].env_args, world_configs()["frozenlake"].train.steps
((('is_slippery', False),), 50000)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ltlaux.experiments.config import PaperConfig

__all__ = ["SUITE_TASKS", "WORLDS", "WorldResult", "run_worlds", "world_configs", "worlds_markdown"]

#: The suite houses' targets (six objects of the house's first zone, the context
#: benchmark's rule ``numpy.random.default_rng([0, 0])``; fixed before any measurement).
SUITE_TASKS = {
    "annex": "F(workbench & F(bike_rack & F(car_jack & F(storage_bin & F(garage_shelf & F toolbox)))))",
    "flat": "F(medicine_cabinet & F(vanity_mirror & F(shower & F(bath_towel & F(bathroom_sink & F towel_rack)))))",
    "school": "F(teacher_desk & F(supply_shelf & F(projector & F(student_desk & F(whiteboard & F student_chair)))))",
}

#: The worlds, in the table's order.
WORLDS = ("house", "annex", "flat", "school", "office", "craft", "frozenlake", "frozenlake-slippery",
          "cliffwalking", "taxi", "doorkey")

_TOY = "ltlaux.envs.toy_text:"

#: Greedy rollouts per evaluation on the worlds whose episodes vary (slippery FrozenLake, Taxi's
#: random starts, DoorKey's random layouts); the learner's default there is 10, halved to keep
#: the whole table under 15 minutes here.
STOCHASTIC_ROLLOUTS = 5


def world_configs(craft_map: str | None = None, seeds: int = 5) -> dict[str, PaperConfig]:
    """The experiment of every world (``craft`` only with ``craft_map``, reward_machines'
    ``envs/grids/maps/map_1.txt``).

    >>> cfgs = world_configs("map_1.txt", seeds=3)
    >>> cfgs["craft"].env_id, cfgs["craft"].seeds, cfgs["annex"].map_path.endswith("suite/annex/map.txt")
    ('CraftWorld-v0', 3, True)
    """
    from ltlaux.envs.craft_tasks import CRAFT_FORMULAS
    from ltlaux.envs.office_tasks import OFFICE_FORMULAS

    import homegrid

    suite = Path(homegrid.__file__).parent / "data" / "suite"
    base = PaperConfig(seeds=seeds)
    out = {"house": base}
    for name, task in SUITE_TASKS.items():
        out[name] = base.with_changes(map_path=str(suite / name / "map.txt"),
                                      objects_path=str(suite / name / "objects.toml"), task=task).with_house_budget()
    env = dict(context="experience")
    out["office"] = base.with_changes(env_id="OfficeWorld-v0", task=OFFICE_FORMULAS[0], steps=200_000,
                                      eval_interval=5_000, context="descriptions")
    if craft_map is not None:
        out["craft"] = base.with_changes(env_id="CraftWorld-v0", env_args={"map_path": str(craft_map)},
                                         task=CRAFT_FORMULAS[5], steps=400_000, eval_interval=10_000,
                                         context="descriptions")
    out["frozenlake"] = base.with_changes(env_id="FrozenLake-v1", env_args={"is_slippery": False},
                                          task="F(corner & F goal)", labeller=_TOY + "frozen_lake_places",
                                          steps=50_000, eval_interval=1_250, **env)
    # the stochastic worlds: 5 greedy rollouts per evaluation (one rollout is one sample of a rate), 20
    # evaluations (DoorKey 10: a failed greedy rollout runs Minigrid's 250 steps in Python)
    noisy = dict(eval_episodes=STOCHASTIC_ROLLOUTS)
    out["frozenlake-slippery"] = base.with_changes(env_id="FrozenLake-v1", task="F(corner & F goal)",
                                                   labeller=_TOY + "frozen_lake_places", steps=200_000,
                                                   eval_interval=10_000, **env, **noisy)
    out["cliffwalking"] = base.with_changes(env_id="CliffWalking-v1", task="F(waypoint & F goal)",
                                            labeller=_TOY + "cliff_walking_places", steps=100_000,
                                            eval_interval=2_500, **env)
    out["taxi"] = base.with_changes(env_id="Taxi-v4", task="F(carrying & F delivered)",
                                    labeller=_TOY + "taxi_places", steps=300_000, eval_interval=15_000, **env,
                                    **noisy)
    out["doorkey"] = base.with_changes(env_id="minigrid:MiniGrid-DoorKey-5x5-v0",
                                       wrappers=("ltlaux.envs.minigrid:MinigridState",),
                                       task="F(key & F(door & F goal))", steps=100_000, eval_interval=10_000, **env,
                                       **noisy)
    return out


@dataclass
class WorldResult:
    """One world's experiment: its results (:class:`~ltlaux.experiments.records.PaperResults`),
    or why it was skipped; the generator's warnings ("generated 2 of 20 ...").

    >>> WorldResult("craft", PaperConfig(seeds=1), skipped="needs a map").results is None
    True
    """

    name: str
    config: PaperConfig
    results: Any = None
    skipped: str | None = None
    seconds: float = 0.0
    warnings: list[str] = field(default_factory=list)


def _unavailable(cfg: PaperConfig) -> str | None:
    if cfg.env_id is not None and cfg.env_id.startswith("minigrid:"):
        import importlib.util

        if importlib.util.find_spec("minigrid") is None:
            return "needs the minigrid package (pip install 'ltlaux[minigrid]')"
    return None


def run_worlds(names: Sequence[str] = WORLDS, *, seeds: int = 5, craft_map: str | None = None,
               backend: str = "joblib", n_jobs: int = 2, progress: bool = True, encoder: Any = None,
               report: Callable[[WorldResult], None] | None = None) -> list[WorldResult]:
    """Run the experiment of every world of ``names`` in turn; ``report`` is called after each.

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> [r] = run_worlds(["craft"], seeds=1, progress=False, backend="serial")
    >>> r.skipped
    "needs reward_machines' Craft map: --craft-map PATH (envs/grids/maps/map_1.txt; homegrid ships none)"
    """
    import warnings

    from ltlaux.experiments.paper import run_paper

    configs = world_configs(craft_map, seeds)
    out = []
    for name in names:
        if name == "craft" and "craft" not in configs:
            result = WorldResult(name, PaperConfig(seeds=seeds), skipped="needs reward_machines' Craft map: "
                                 "--craft-map PATH (envs/grids/maps/map_1.txt; homegrid ships none)")
        else:
            cfg = configs[name]
            why = _unavailable(cfg)
            result = WorldResult(name, cfg, skipped=why)
            if why is None:
                began = time.perf_counter()
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    result.results = run_paper(cfg, backend=backend, n_jobs=n_jobs, progress=progress,
                                               encoder=encoder)
                result.warnings = sorted({str(w.message) for w in caught if issubclass(w.category, UserWarning)
                                          and "auxiliary tasks" in str(w.message)})
                result.seconds = time.perf_counter() - began
        out.append(result)
        if report is not None:
            report(result)
    return out


_SHORT = {"holds": "holds", "reversed": "**reversed**", "not significant": "ns", "not learned": "not learned",
          "not tested": "—"}


def _verdict(claim: Any) -> str:
    if not claim.tests:
        return "—"
    verdicts = [t.verdict for t in claim.tests]
    if len(set(verdicts)) == 1:
        return _SHORT.get(verdicts[0], verdicts[0])
    return " / ".join(_SHORT.get(v, v) for v in verdicts)


def settings_of(cfg: PaperConfig) -> str:
    """The settings of a world's row, in a few words.

    >>> settings_of(world_configs()["taxi"])
    'Taxi-v4, 300k steps, q_init 0.001, context experience, 5 rollouts per point'
    """
    where = cfg.env_id.split(":")[-1] if cfg.env_id else (f"scale {cfg.scale}" if cfg.scale != 1 else "house")
    steps = cfg.train.steps
    budget = f"{steps / 1e6:g}M" if steps >= 1_000_000 else f"{steps // 1000}k"
    rollouts = f", {cfg.train.eval_episodes} rollouts per point" if (cfg.train.eval_episodes or 1) > 1 else ""
    return f"{where}, {budget} steps, q_init {cfg.train.q_init:g}, context {cfg.context}{rollouts}"


def worlds_markdown(results: Sequence[WorldResult]) -> str:
    """One row per world: settings, target learned, aux tasks, the six claims' verdicts
    (AUC / final where they differ).

    >>> print(worlds_markdown([WorldResult("craft", PaperConfig(seeds=5), skipped="needs a map")]).splitlines()[2])
    | craft | — | — | — | skipped: needs a map |  |  |  |  |  |
    """
    from ltlaux.experiments.claims import check_claims

    head = ("| world | settings | target learned (ours) | aux tasks | not harmed | random: target (greedy) | "
            "random: target (online) | aux: ε-greedy > random | aux: TaskExplore > random tasks | "
            "zone concentration |")
    lines = [head, "|" + "---|" * 10]
    for r in results:
        if r.skipped is not None:
            lines.append(f"| {r.name} | — | — | — | skipped: {r.skipped} |  |  |  |  |  |")
            continue
        res = r.results
        by = res.by_condition()
        ours = by.get("ours", [])
        learned = sum(1 for x in ours if x.target_success and x.target_success[-1] > 0)
        n_aux = sorted({len(x.aux_tasks) for x in ours})
        claims = check_claims(by)
        lines.append(f"| {r.name} | {settings_of(r.config)} | {learned}/{len(ours)} | "
                     f"{'/'.join(map(str, n_aux))} | " + " | ".join(_verdict(c) for c in claims) + " |")
    return "\n".join(lines)
