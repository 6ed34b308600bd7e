"""The Craft world's ten tasks: ltlaux's learner beside reward_machines' CRM, in one run.

Both learn the ten tasks of ``CraftWorld-v0`` (``ltlaux.envs.craft_tasks``) on one of reward_machines'
maps (``--map``, default 1: ``Craft-M1-v0``, the first map of its ``scripts/run_craft.sh``)
from one stream of experience with reward_machines' Craft hyper-parameters (``run_craft.sh``
passes ``--gamma=0.9``; ``rl_agents/qlearning/defaults.py``'s ``grid_environment`` gives
``lr=0.5, epsilon=0.1, q_init=2.0``; its ``Craft-M*-v0`` registrations truncate episodes at
1,000 steps): round-robin over the tasks by episode, ε-greedy 0.1 on the current task,
α 0.5, γ 0.9, q_init 2, every automaton state of every task updated at every step
(counterfactual experience). Every ``--eval-every`` steps each task's greedy policy (ties:
the lowest action) is rolled out from the start; it is *optimal* when it is rewarded in
exactly the BFS optimum (``ltlaux.envs.craft_tasks.CRAFT_OPTIMAL_STEPS``; map 1: 30/11/24/22/37/53/46/
33/61/55). The table gives, per task, the median over seeds of the first evaluation step
from which the greedy policy stays optimal to the end of the run ("-" if it is not optimal
at the end), and each learner's steps/s (evaluation time excluded). What runs each learner
is ``benchmarks/_peer.py``, shared with ``benchmarks/office.py``:

- ``ltlaux``: ``ltlaux.learning.Trainer`` (the compiled kernel) on the world's arrays,
  target t1 and auxiliary tasks t2..t10, ``behaviour="round-robin"``; the map is read from
  reward_machines' snapshot (``envs/grids/maps/map_N.txt``; homegrid ships no Craft map).
- ``reward_machines CRM``: reward_machines' own code (``rl_agents/qlearning`` with
  ``use_crm``, ``RewardMachineWrapper``, ``CraftRMEnvM<N>``, its RM files and map), run
  unmodified in a subprocess from a copy of its snapshot, as in ``benchmarks/office.py``.
  Its code unchanged: Office's fall-off quirk (falling off a machine is rewarded like the
  state's terminal transition) cannot happen here, since every Craft cell holds at most
  one object and on such letters each of its Craft RM states has a transition
  (``tests/ltlaux/envs/test_craft_tasks.py``); the benchmark checks that the BFS optima of its RM files
  under its fall-off rule are the intended ones.

Budget: reward_machines runs 2,000,000 steps per map. Its CRM runs at about 1,200 steps/s
on this 2-core machine with ten tasks (40 machine states updated per step), about 14
minutes per 1,000,000 steps, so the default is 1,000,000 steps (ltlaux's every task stays
optimal from at most 840,000 steps in 5 seeds at reward_machines' 2,000,000), 5 seeds for
ltlaux and 3 for reward_machines' CRM (``--crm-seeds``, ``--crm-steps``), 42 minutes here.
``--fast`` is a smoke run (200,000 steps x 1 seed for ltlaux, 10,000 x 1 for CRM).

    python benchmarks/craft.py [--map N] [--steps N] [--seeds K] [--crm-steps N] [--crm-seeds K]
                               [--eval-every E] [--rm-repo PATH] [--no-crm] [--fast] [--json]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _peer  # noqa: E402  (benchmarks/_peer.py: what office.py and craft.py share)
import automata  # noqa: E402
import homegrid  # noqa: E402,F401  (registers CraftWorld-v0)
from _peer import DEFAULT_RM_REPO, bfs_steps, summarise  # noqa: E402
from ltlaux.envs.craft_tasks import CRAFT_FORMULAS, CRAFT_MAP, CRAFT_OPTIMAL_STEPS, CRAFT_TASKS  # noqa: E402

CRM = "reward_machines CRM"
HYPER = {"alpha": 0.5, "gamma": 0.9, "epsilon": 0.1, "q_init": 2.0, "horizon": 1000}
DEFAULTS = {"steps": 1_000_000, "seeds": 5, "crm_steps": None, "crm_seeds": 3, "eval_every": 10_000}
FAST = {"steps": 200_000, "seeds": 1, "crm_steps": 10_000, "crm_seeds": 1, "eval_every": 10_000}


def make_env(map_path: Path) -> Any:
    import gymnasium as gym

    return gym.make("CraftWorld-v0", map_path=map_path)


def rm_files_optima(root: Path, map_path: Path) -> tuple[int, ...]:
    """BFS optima of the snapshot's own Craft RM files under its code's fall-off rule."""
    world = make_env(map_path).unwrapped.world
    return tuple(bfs_steps(world, automata.load_reward_machine(
        root / "envs" / "grids" / "reward_machines" / "craft" / f"t{k}.txt", fall_off="reward_machines"))
        for k in range(1, 11))


def table(results: dict[str, Any]) -> str:
    """The benchmark's text table."""
    optima = results["optima"]
    runs = [f"ltlaux {results['steps']:,} steps x {results['seeds']} seeds"]
    if CRM in results["learners"] and "error" not in results["learners"][CRM]:
        runs.append(f"reward_machines CRM {results['crm_steps']:,} steps x {results['crm_seeds']} seeds")
    lines = [f"Craft world, map {results['map']} (Craft-M{results['map']}-v0), 10 tasks "
             f"(optima {'/'.join(map(str, optima))}); {', '.join(runs)}; evaluated every "
             f"{results['eval_every']:,}; median step from which the greedy policy stays optimal",
             *_peer.learner_rows(results["learners"], len(optima), seeds_width=23),
             *_peer.ratio_line(results["learners"], CRM),
             "tasks: " + ", ".join(f"t{k} {name}" for k, (name, _) in enumerate(CRAFT_TASKS, 1))]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the benchmark; print the table (or ``--json``) and return the results."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--map", type=int, default=CRAFT_MAP, choices=sorted(CRAFT_OPTIMAL_STEPS),
                   help="reward_machines' map index (Craft-M<N>-v0)")
    p.add_argument("--steps", type=int, help=f"ltlaux's steps per seed (default {DEFAULTS['steps']:,})")
    p.add_argument("--seeds", type=int, help=f"ltlaux's seeds (default {DEFAULTS['seeds']})")
    p.add_argument("--crm-steps", type=int, help="reward_machines CRM's steps per seed (default: --steps)")
    p.add_argument("--crm-seeds", type=int, help=f"reward_machines CRM's seeds (default {DEFAULTS['crm_seeds']})")
    p.add_argument("--eval-every", type=int, help=f"default {DEFAULTS['eval_every']:,}")
    p.add_argument("--rm-repo", default=DEFAULT_RM_REPO, help="reward_machines' git directory or checkout")
    p.add_argument("--no-crm", action="store_true", help="only ltlaux")
    p.add_argument("--fast", action="store_true", help="a smoke run: " + ", ".join(f"{k} {v:,}" for k, v in FAST.items()))
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    base = FAST if args.fast else DEFAULTS
    opts = {k: base[k] if getattr(args, k) is None else getattr(args, k) for k in DEFAULTS}
    opts["crm_steps"] = opts["crm_steps"] or opts["steps"]
    optima = CRAFT_OPTIMAL_STEPS[args.map]
    runs: dict[str, list[dict[str, Any]]] = {}
    published = None
    with tempfile.TemporaryDirectory() as tmp:
        root = _peer.snapshot(args.rm_repo, Path(tmp))
        if isinstance(root, str):
            runs["ltlaux"] = [{"error": f"its map needs reward_machines' snapshot: {root}"}]
            if not args.no_crm:
                runs[CRM] = [{"error": root}]
        else:
            map_path = root / "envs" / "grids" / "maps" / f"map_{args.map}.txt"
            runs["ltlaux"] = [_peer.run_ltlaux(lambda: make_env(map_path), CRAFT_FORMULAS, optima, HYPER,
                                               opts["steps"], opts["eval_every"], s, f"Craft map {args.map}")
                              for s in range(opts["seeds"])]
            if not args.no_crm:
                published = rm_files_optima(root, map_path)
                if published != optima:
                    raise SystemExit(f"expected its RM files' optima under its fall-off rule to be {optima}, "
                                     f"got {published} at map_{args.map}.txt")
                runs[CRM] = [_peer.run_crm(root, f"CraftRMEnvM{args.map}", HYPER, opts["crm_steps"],
                                           opts["eval_every"], s, optima, "published")
                             for s in range(opts["crm_seeds"])]
    results = {"map": args.map, **opts, "hyper_parameters": HYPER, "behaviour": "round-robin",
               "optima": list(optima), "tasks": list(CRAFT_FORMULAS),
               "published_optima": None if published is None else list(published),
               "learners": {name: summarise(rs) for name, rs in runs.items()},
               "runs": _peer.without_curves(runs)}
    print(_peer.dump_json(results) if args.json else table(results))
    return results


if __name__ == "__main__":
    main()
