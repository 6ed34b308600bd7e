"""The Office world's four tasks: ltlaux's learner beside reward_machines' CRM, in one run.

Both learn the four tasks of ``OfficeWorld-v0`` (``ltlaux.envs.office_tasks``) from one stream of
experience with reward_machines' hyper-parameters: round-robin over the tasks by
episode, epsilon-greedy (ε 0.1) on the current task, α 0.5, γ 0.9, q_init 2, 1,000-step
episodes, every automaton state of every task updated at every step (counterfactual
experience). Every ``--eval-every`` steps each task's greedy policy (ties: the lowest
action) is rolled out from the start; it is *optimal* when it is rewarded in exactly the
BFS optimum (15/29/29/30 steps). The table gives, per task, the median over seeds of the
first evaluation step from which the greedy policy stays optimal to the end of the run
("-" if it is not optimal at the end), and each learner's steps/s (evaluation time
excluded).

- ``ltlaux``: ``ltlaux.learning.Trainer`` (the compiled kernel) on the world's arrays,
  target t1 and auxiliary tasks t2..t4, ``behaviour="round-robin"``; the steps/s come
  from a second run of the same seed without evaluations.
- ``reward_machines CRM``: reward_machines' own code (``rl_agents/qlearning`` with
  ``use_crm``, ``RewardMachineWrapper``, ``OfficeRMEnv``, its RM files), run unmodified in
  a subprocess from a copy of its snapshot under a temporary directory. It was written for
  old ``gym`` and OpenAI ``baselines``; the subprocess gives it a minimal ``gym`` module
  (``Env``, a forwarding ``Wrapper``, Gymnasium's ``spaces``), a no-op ``baselines.logger``
  and gym's ``TimeLimit`` behaviour (1,000 steps), and seeds the stdlib generator its
  qlearning draws from. Its Q table is read for evaluation from ``learn``'s frame.
  Pass ``--rm-repo PATH`` (a git directory or a checkout of reward_machines); without it
  the CRM rows say why they were not run.

  Its code rewards falling off a machine with the reward of the state's transition into a
  terminal state (all terminal states and the fall-off share its state ``-1``), so in the
  last stage of each task a plant is rewarded like the goal (its open issue; optima
  11/23/23/25 instead of 15/29/29/30). Two rows: ``reward_machines CRM`` runs its code with
  its ``RewardMachine.step`` replaced at run time by one that gives 0 when no transition
  holds (the intended tasks, the same as ltlaux's, evaluated against 15/29/29/30);
  ``reward_machines CRM, as published`` runs its code unchanged, evaluated against the
  optima of the task it defines (BFS with ``automata.load_reward_machine(...,
  fall_off="reward_machines")`` over its RM files).

The runners, the driver of reward_machines' code and the table rows are
``benchmarks/_peer.py``, shared with ``benchmarks/craft.py``.

    python benchmarks/office.py [--steps N] [--seeds K] [--eval-every E] [--rm-repo PATH] [--json]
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
import homegrid  # noqa: E402,F401  (registers OfficeWorld-v0)
from _peer import DEFAULT_RM_REPO, bfs_steps, stays_optimal, summarise  # noqa: E402,F401
from ltlaux.envs.office_tasks import OFFICE_FORMULAS, OFFICE_OPTIMAL_STEPS  # noqa: E402

CRM_ZERO = "reward_machines CRM"
CRM_PUBLISHED = "reward_machines CRM, as published"
HYPER = {"alpha": 0.5, "gamma": 0.9, "epsilon": 0.1, "q_init": 2.0, "horizon": 1000}


def make_env() -> Any:
    import gymnasium as gym

    return gym.make("OfficeWorld-v0")


def run_ltlaux(steps: int, every: int, seed: int) -> dict[str, Any]:
    """One seed of ltlaux's learner: the curve of optimal greedy policies, and steps/s."""
    return _peer.run_ltlaux(make_env, OFFICE_FORMULAS, OFFICE_OPTIMAL_STEPS, HYPER, steps, every, seed, "Office")


def published_optima(root: Path) -> tuple[int, ...]:
    """BFS optima of the snapshot's own RM files under its code's fall-off rule (a plant in
    the last stage is rewarded), from ``automata.load_reward_machine(..., fall_off="reward_machines")``."""
    world = make_env().unwrapped.world
    out = []
    for k in range(1, 5):
        rm = automata.load_reward_machine(root / "envs" / "grids" / "reward_machines" / "office" / f"t{k}.txt",
                                          fall_off="reward_machines")
        out.append(bfs_steps(world, rm))
    return tuple(out)


def run_crm(root: Path, steps: int, every: int, seed: int, optima: tuple[int, ...], fall_off: str) -> dict[str, Any]:
    """One seed of reward_machines' CRM with its own code (``OfficeRMEnv``), in a subprocess."""
    return _peer.run_crm(root, "OfficeRMEnv", HYPER, steps, every, seed, optima, fall_off)


def table(results: dict[str, Any]) -> str:
    """The benchmark's text table."""
    head = (f"Office world, 4 tasks (optima {'/'.join(map(str, OFFICE_OPTIMAL_STEPS))}), "
            f"{results['steps']:,} steps x {results['seeds']} seeds, evaluated every {results['eval_every']:,}; "
            "median step from which the greedy policy stays optimal")
    lines = [head, *_peer.learner_rows(results["learners"], 4), *_peer.ratio_line(results["learners"], CRM_ZERO)]
    if results.get("published_optima"):
        lines.append(f"'{CRM_ZERO}': its code with falling off the machine rewarded 0 (the intended tasks, optima "
                     f"{'/'.join(map(str, OFFICE_OPTIMAL_STEPS))}); '{CRM_PUBLISHED}': its code unchanged, which "
                     "rewards a plant in the last stage (optima of that task: "
                     f"{'/'.join(map(str, results['published_optima']))}), evaluated against those optima")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the benchmark; print the table (or ``--json``) and return the results."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=60_000)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--eval-every", type=int, default=1_000)
    p.add_argument("--rm-repo", default=DEFAULT_RM_REPO, help="reward_machines' git directory or checkout")
    p.add_argument("--no-crm", action="store_true", help="only ltlaux")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    seeds = list(range(args.seeds))
    runs: dict[str, list[dict[str, Any]]] = {"ltlaux": [run_ltlaux(args.steps, args.eval_every, s) for s in seeds]}
    with tempfile.TemporaryDirectory() as tmp:
        root = None if args.no_crm else _peer.snapshot(args.rm_repo, Path(tmp))
        published = None
        if isinstance(root, Path):
            runs[CRM_ZERO] = [run_crm(root, args.steps, args.eval_every, s, OFFICE_OPTIMAL_STEPS, "zero")
                              for s in seeds]
            published = published_optima(root)
            runs[CRM_PUBLISHED] = [run_crm(root, args.steps, args.eval_every, s, published, "published")
                                   for s in seeds]
        elif root is not None:
            runs[CRM_ZERO] = [{"error": root}]
    results = {"steps": args.steps, "seeds": args.seeds, "eval_every": args.eval_every, "hyper_parameters": HYPER,
               "behaviour": "round-robin", "optima": list(OFFICE_OPTIMAL_STEPS), "tasks": list(OFFICE_FORMULAS),
               "published_optima": None if published is None else list(published),
               "learners": {name: summarise(rs) for name, rs in runs.items()},
               "runs": _peer.without_curves(runs)}
    print(_peer.dump_json(results) if args.json else table(results))
    return results


if __name__ == "__main__":
    main()
