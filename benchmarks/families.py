"""Task families on envs without a catalogue: how many generated tasks the env can satisfy, and learns.

For each world (FrozenLake deterministic and slippery, CliffWalking, Taxi with position
propositions, Minigrid DoorKey, Office) and each seed, the paper experiment's generation
(``experiment paper``'s TaskExplore tasks, context ``experience`` on an env without a
catalogue) runs twice: **unchecked** (``check_tasks=False``, the generator as it was before
tasks were checked against the env) and **checked** (the default: every task satisfiable
in the env's transition graph, episode-ending objects only where a task can end). For
each family it counts

- **generated**: the tasks returned (fewer than asked when the env admits fewer; the
  generator says so in one warning);
- **satisfiable**: those some path of the env satisfies, by breadth-first search over the
  env's exact graph (toy-text ``P``, Office's arrays) or, for DoorKey, the graph its
  exploration saw (:mod:`ltlaux.generation.feasibility`; the tests check the same counts
  with an independent search by formula progression);
- **learned**: those whose greedy policy, after learning the target and the family at once
  under epsilon-greedy behaviour on the target (the paper's "ours"), satisfies the task in
  at least half of 100 evaluation episodes (``ltlaux.evaluate``).

The worlds' propositions (``ltlaux.envs.toy_text``, ``ltlaux.envs.minigrid``) and targets
were written before anything was measured on them.

    python benchmarks/families.py [--seeds 3] [--worlds frozenlake,taxi] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

from ltlaux.envs.office_tasks import OFFICE_FORMULAS  # noqa: E402
from ltlaux.experiments.config import PaperConfig  # noqa: E402


@dataclass(frozen=True)
class World:
    name: str
    env_id: str
    target: str
    steps: int
    env_args: dict[str, Any] = field(default_factory=dict)
    labeller: str | None = None
    wrappers: tuple[str, ...] = ()

    def config(self, seeds: int, n_aux: int, check: bool) -> PaperConfig:
        return PaperConfig().with_changes(
            seeds=seeds, n_aux=n_aux, task=self.target, env_id=self.env_id, env_args=self.env_args,
            labeller=self.labeller, wrappers=self.wrappers, context="experience", check_tasks=check,
            conditions=("ours",), steps=self.steps)


WORLDS = (
    World("FrozenLake", "FrozenLake-v1", "F(corner & F goal)", 30_000, {"is_slippery": False},
          "ltlaux.envs.toy_text:frozen_lake_places"),
    World("FrozenLake, avoid", "FrozenLake-v1", "!hole U goal", 30_000, {"is_slippery": False},
          "ltlaux.envs.toy_text:frozen_lake_places"),
    World("FrozenLake slippery", "FrozenLake-v1", "F(corner & F goal)", 200_000, {},
          "ltlaux.envs.toy_text:frozen_lake_places"),
    World("CliffWalking", "CliffWalking-v1", "F(waypoint & F goal)", 100_000, {},
          "ltlaux.envs.toy_text:cliff_walking_places"),
    World("Taxi", "Taxi-v4", "F(carrying & F delivered)", 300_000, {}, "ltlaux.envs.toy_text:taxi_places"),
    World("DoorKey-5x5", "minigrid:MiniGrid-DoorKey-5x5-v0", "F(key & F(door & F goal))", 100_000, {}, None,
          ("ltlaux.envs.minigrid:MinigridState",)),
    World("Office (coffee)", "OfficeWorld-v0", OFFICE_FORMULAS[0], 100_000),
)


def family(world: World, seeds: int, n_aux: int, check: bool) -> tuple[dict[int, list[str]], list[str]]:
    """The generated tasks per seed, and the generator's warnings."""
    from ltlaux.experiments.paper import auxiliary_sets

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sets = auxiliary_sets(world.config(seeds, n_aux, check))
    said = sorted({str(w.message) for w in caught if issubclass(w.category, UserWarning)
                   and "auxiliary tasks" in str(w.message)})
    return {seed: s["taskexplore"] for seed, s in sets.items()}, said


def graph(world: World, seed: int) -> Any:
    """The graph the tasks are counted against: exact, or the seed's exploration."""
    from ltlaux.experiments.paper import discover_objects
    from ltlaux.generation.feasibility import graph_of
    from ltlaux.envs.loading import env_catalogue

    cfg = world.config(1, 1, True)
    env = cfg.make_env()
    g = graph_of(env, cfg.labeller_function())
    if g is None and env_catalogue(env) is None:
        g = graph_of(env, cfg.labeller_function(), discover_objects(cfg, env, seed)[1])
    return g


def learned(world: World, tasks: list[str], seed: int, episodes: int = 100) -> list[float]:
    """Greedy success rate of every task after learning the target and ``tasks`` at once."""
    import ltlaux
    from ltlaux.learning.policies import evaluate

    cfg = world.config(1, 1, True)
    env = cfg.make_env()
    labeller = cfg.labeller_function()
    run = ltlaux.train(env, world.target, tasks, config=cfg.learner_for("ours", seed), labeller=labeller)
    rates = []
    for i in range(1, len(run.tasks)):
        result = evaluate(cfg.make_env(), run.policy(i), episodes=episodes, seed=10_000 + seed, labeller=labeller,
                          horizon=cfg.train.horizon)
        rates.append(result.success_rate)
    return rates


def measure(world: World, seeds: int, n_aux: int, learn: bool) -> dict[str, Any]:
    from ltlaux.generation.feasibility import satisfiable

    out: dict[str, Any] = {"world": world.name, "env_id": world.env_id, "target": world.target,
                           "steps": world.steps, "env_args": world.env_args, "labeller": world.labeller,
                           "wrappers": list(world.wrappers)}
    graphs = {seed: graph(world, seed) for seed in range(seeds)}
    out["graph"] = graphs[0].source if graphs[0] is not None else None
    for label, check in (("unchecked", False), ("checked", True)):
        t0 = time.perf_counter()
        sets, said = family(world, seeds, n_aux, check)
        rows = []
        for seed, tasks in sets.items():
            ok = [bool(satisfiable(t, graphs[seed])) for t in tasks]
            rates = learned(world, tasks, seed) if learn and tasks else []
            rows.append({"seed": seed, "tasks": tasks, "satisfiable": ok, "success_rate": rates})
        out[label] = {
            "generated": sum(len(r["tasks"]) for r in rows),
            "satisfiable": sum(sum(r["satisfiable"]) for r in rows),
            "learned": sum(sum(x >= 0.5 for x in r["success_rate"]) for r in rows) if learn else None,
            "warnings": said, "seeds": rows, "seconds": round(time.perf_counter() - t0, 1),
        }
        print(f"  {world.name}, {label}: {out[label]['generated']} generated, {out[label]['satisfiable']} "
              f"satisfiable, {out[label]['learned']} learned ({out[label]['seconds']} s)", file=sys.stderr)
    return out


def table(results: dict[str, Any]) -> str:
    asked = results["seeds"] * results["n_aux"]
    lines = [f"Generated task families, {results['n_aux']} asked per seed x {results['seeds']} seeds "
             f"({asked} per world); unchecked -> checked",
             f"{'world':<20} {'target':<28} {'graph':<12} {'generated':>11} {'satisfiable':>13} {'learned':>11}"]
    for r in results["worlds"]:
        u, c = r["unchecked"], r["checked"]

        def pair(key: str) -> str:
            return "-" if u[key] is None else f"{u[key]} -> {c[key]}"

        target = r["target"] if len(r["target"]) <= 28 else r["target"][:25] + "..."
        lines.append(f"{r['world']:<20} {target:<28} {str(r['graph']):<12} {pair('generated'):>11} "
                     f"{pair('satisfiable'):>13} {pair('learned'):>11}")
    lines.append("learned: greedy success in >= 50 of 100 episodes after learning the target and the family at once "
                 "(epsilon-greedy on the target); graph 'exploration': counted against what the seed's exploration saw")
    for r in results["worlds"]:
        for said in r["checked"]["warnings"]:
            lines.append(f"  {r['world']}: {said}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--n-aux", type=int, default=4)
    p.add_argument("--worlds", default=None, help="comma-separated names (prefixes) of WORLDS")
    p.add_argument("--no-learning", action="store_true", help="count generated and satisfiable tasks only")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    chosen = [w for w in WORLDS if args.worlds is None
              or any(w.name.lower().startswith(x.strip().lower()) for x in args.worlds.split(","))]
    t0 = time.perf_counter()
    results = {"seeds": args.seeds, "n_aux": args.n_aux,
               "worlds": [measure(w, args.seeds, args.n_aux, not args.no_learning) for w in chosen]}
    results["seconds"] = round(time.perf_counter() - t0, 1)
    print(json.dumps(results, indent=2) if args.json else table(results))
    return results


if __name__ == "__main__":
    main()
