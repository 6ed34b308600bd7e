"""Why q_init decides which Office tasks are learned: optimism in the actions the behaviour never tried.

On reward_machines' Office world, the paper's experiment (target "coffee", 20 TaskExplore
aux tasks from the catalogue's descriptions, ε-greedy on the target, α 0.5, γ 0.9,
horizon 1,000) runs for every q_init and step budget below, 5 seeds each. Per setting:

- **target**: seeds whose greedy target policy succeeds at the end;
- **aux**: mean greedy success of the aux tasks at the end;
- **untried**: share of the (reachable cell, action) pairs the behaviour never took (every
  task's values there are still q_init: counterfactual updates reach a task's values only
  where the behaviour acted);
- **excess (target / aux)**: how far the learned state values stand above the true
  optimum, ``max_a Q(u, s, a) - V*(u, s)`` averaged over the reachable cells ``s`` and the
  automaton states ``u`` of the target, then of the aux tasks alone (``V*`` by value
  iteration over cells x automaton states, the bank's own transition and reward tables);
- **wrong (target / aux)**: share of those ``(u, s)`` whose greedy action is not optimal
  under ``Q*``.

Where the aux tasks' excess stays high while the target's falls, their values are still
the optimistic initial ones, decayed only along the paths the target's behaviour takes,
and their greedy policies follow that optimism instead of a path to their goal.

    python benchmarks/office_qinit.py [--q-init 0,0.01,0.05,0.2,1,2] [--steps 100k,1M] [--seeds 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from typing import Any

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

import numpy as np  # noqa: E402

import ltlaux  # noqa: E402
from ltlaux.envs.loading import make_env  # noqa: E402
from ltlaux.envs.office_tasks import OFFICE_FORMULAS  # noqa: E402
from ltlaux.experiments.config import PaperConfig  # noqa: E402
from ltlaux.experiments.paper import auxiliary_sets  # noqa: E402


def rollout(world: Any, bank: Any, task: int, q: np.ndarray, horizon: int) -> bool:
    """The greedy rollout of ``task`` on ``q`` (``(U, S, A)``, ties to the lowest action)."""
    u, s = int(bank.task_start[task]), int(world.start)
    for _ in range(horizon):
        if u >= bank.num_states:
            break
        s = int(world.next_cell[s, int(np.argmax(q[u, s]))])
        u = int(bank.delta[u, int(world.label_id[s])])
    return u == bank.accept_id


def optimum(world: Any, bank: Any, gamma: float, sweeps: int = 2_000) -> np.ndarray:
    """``Q*`` of every bank state, ``(U, S, A)``, by value iteration (accept and dead are worth 0)."""
    U, S, A = bank.q.shape
    nxt = np.asarray(world.next_cell)                      # (S, A)
    lab = np.asarray(world.label_id)[nxt]                  # (S, A) letter entered
    delta = np.asarray(bank.delta)[:, lab]                 # (U, S, A)
    reward = np.asarray(bank.reward)[:, lab]
    q = np.zeros((U, S, A))
    for _ in range(sweeps):
        v = np.concatenate([q.max(axis=2), np.zeros((2, S))])   # accept, dead: 0
        new = reward + gamma * np.where(delta < U, v[np.minimum(delta, U + 1), nxt[None, :, :]], 0.0)
        if np.max(np.abs(new - q)) < 1e-12:
            q = new
            break
        q = new
    return q


def one(q_init: float, steps: int, seed: int, aux: list[str]) -> dict[str, Any]:
    env = make_env("OfficeWorld-v0")
    world = env.unwrapped.world
    cfg = ltlaux.TrainConfig(alpha=0.5, gamma=0.9, epsilon=0.1, q_init=q_init, horizon=1_000, steps=steps,
                             eval_interval=steps)
    run = ltlaux.train(env, OFFICE_FORMULAS[0], aux, config=cfg, seed=seed)
    bank = run.bank
    q = bank.q
    reachable = world.distances(world.start) >= 0
    tried = np.any(q != q_init, axis=0) if q_init != 0 else np.any(q != 0, axis=0)
    star = optimum(world, bank, cfg.gamma)
    target_states = set(bank.task_states[0])
    aux_states = sorted({u for t in range(1, len(run.tasks)) for u in bank.task_states[t]} - target_states)
    cells = np.flatnonzero(reachable)

    def excess(states: list[int]) -> tuple[float, float]:
        if not states:
            return float("nan"), float("nan")
        qs, ss = q[np.ix_(states, cells)], star[np.ix_(states, cells)]
        gap = qs.max(axis=2) - ss.max(axis=2)
        picked = np.take_along_axis(ss, qs.argmax(axis=2)[..., None], axis=2)[..., 0]
        wrong = picked < ss.max(axis=2) - 1e-9
        return float(gap.mean()), float(wrong.mean())

    t_excess, t_wrong = excess(sorted(target_states))
    a_excess, a_wrong = excess(aux_states)
    plain = [rollout(world, bank, t, q, 1_000) for t in range(1, len(run.tasks))]
    return {
        "target": bool(run.final_success[0]),
        "aux": float(np.mean(run.final_success[1:])),
        "aux_rollout_check": float(np.mean(plain)),
        "untried": float(1 - tried[reachable].mean()),
        "excess_target": t_excess, "excess_aux": a_excess, "wrong_target": t_wrong, "wrong_aux": a_wrong,
    }


def main(argv: list[str] | None = None) -> dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--q-init", default="0,0.01,0.05,0.2,1,2")
    p.add_argument("--steps", default="100k,1M")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    from ltlaux.commands._experiment_args import parse_values

    q_inits = parse_values(args.q_init, float, "--q-init")
    budgets = parse_values(args.steps, int, "--steps")
    t0 = time.perf_counter()
    cfg = PaperConfig(seeds=args.seeds, env_id="OfficeWorld-v0", task=OFFICE_FORMULAS[0], context="descriptions",
                      conditions=("ours",))
    sets = auxiliary_sets(cfg)
    rows = []
    for steps in budgets:
        for q_init in q_inits:
            per = [one(q_init, steps, s, sets[s]["taskexplore"]) for s in cfg.seed_list]
            rows.append({"steps": steps, "q_init": q_init,
                         "target": sum(r["target"] for r in per),
                         **{k: float(np.mean([r[k] for r in per])) for k in (
                             "aux", "aux_rollout_check", "untried", "excess_target", "excess_aux", "wrong_target",
                             "wrong_aux")}})
    out = {"seeds": args.seeds, "rows": rows, "seconds": round(time.perf_counter() - t0, 1)}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"Office, target coffee + 20 TaskExplore aux tasks, {args.seeds} seeds; means over seeds")
        print(f"{'steps':>9} {'q_init':>6} {'target':>7} {'aux':>6} {'untried':>8} {'excess target/aux':>18} "
              f"{'wrong target/aux':>17}")
        for r in rows:
            untried = "-" if r["q_init"] == 0 else f"{r['untried']:.2f}"   # q_init 0: an update may leave 0
            print(f"{r['steps']:>9,} {r['q_init']:>6g} {r['target']:>4}/{args.seeds} {r['aux']:>6.2f} "
                  f"{untried:>8} {r['excess_target']:>8.3f} / {r['excess_aux']:<7.3f} "
                  f"{r['wrong_target']:>7.2f} / {r['wrong_aux']:<7.2f}")
        print(f"({out['seconds']} s)")
    return out


if __name__ == "__main__":
    main()
