"""The counterfactual deep learner (``ltlaux.learning.deep``): correctness, the relabelling ablation, throughput.

Part 1 -- correctness where tabular optima are known. The kitchen of the built-in house
as its own HomeGrid map (``ltlaux.envs.examples.kitchen``: 14 objects, 99 floor cells,
start in the middle; cell-index observations, one-hot features), a short target
(``F(microwave & F toaster)``, 7 steps) and 20 TaskExplore auxiliary tasks
(``ltlaux.generate_auxiliary_tasks(target, catalogue, n=20, seed=0)``). For every seed:
the deep learner, and the tabular learner (``ltlaux.train``, alpha 1) with the same
behaviour, gamma, horizon and step budget. A task counts as *optimal* when its greedy
rollout from the start succeeds in exactly the BFS optimum's number of steps (grid x
automaton, as ``ltlaux.learning`` computes it). "steps to 90%" is the first evaluation
at which the target and at least 90% of the auxiliary tasks are optimal.

Part 2 -- the counterfactual ablation: the same deep runs with
``DeepConfig(relabel="behaviour")``, which stores each real transition only for the
behaviour task's current automaton state; everything else equal. The figure
(``--figure``, default ``docs/deep_ablation.png``) shows optimal auxiliary tasks vs
steps, per seed and mean.

Part 3 -- throughput at 21 tasks, on the built-in house with the paper's food task and
20 TaskExplore tasks: environment steps/s and counterfactual rows/s while collecting
only (no network update), the pipeline's cost per step beyond the env's own ``step``
against one network update (batch 128, as in part 1), measured in the same run (medians
of ``--repeats``). Each real transition is stored once; its rows for every automaton
state are read from the state space's tables when a minibatch is drawn.

Usage::

    python benchmarks/deep.py                   # all three parts (about 15 minutes on 2 cores)
    python benchmarks/deep.py --quick           # one seed, fewer steps (smoke test)
    python benchmarks/deep.py --json            # machine-readable
    python benchmarks/deep.py --parts throughput
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from typing import Any

import numpy as np

TARGET = "F(microwave & F toaster)"
PAPER_TASK = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"


def _aux(target: str, env: Any, n: int) -> list[str]:
    import ltlaux

    return [str(a.formula) for a in ltlaux.generate_auxiliary_tasks(target, env.unwrapped.catalogue, n=n, seed=0)]


def _first(steps: list[int], ok: list[bool]) -> int | None:
    for s, k in zip(steps, ok):
        if k:
            return int(s)
    return None


def deep_run(seed: int, relabel: str, args: argparse.Namespace) -> dict[str, Any]:
    """One deep run in the kitchen; curves of optimal tasks."""
    import torch

    import ltlaux
    from ltlaux.envs.examples import kitchen
    from ltlaux.learning import DeepConfig

    torch.set_num_threads(1)
    env = kitchen()
    aux = _aux(args.target, env, args.aux)
    cfg = DeepConfig(steps=args.steps, eval_interval=args.eval_interval, gamma=args.gamma, horizon=args.horizon,
                     hidden=(128, 128), batch_size=128, relabel=relabel, seed=seed)
    run = ltlaux.train(env, args.target, aux, behaviour=args.behaviour, config=cfg)
    opt = np.array(run.optimal_steps)
    optimal = run.curves.success & (run.curves.lengths == opt[None, :])
    return _summary(f"deep ({relabel})", seed, run.curves.steps.tolist(), optimal, run.seconds,
                    {"relabelled": run.stats["relabelled"], "timing": run.stats["timing"],
                     "automaton_states": run.bank.num_states})


def tabular_run(seed: int, args: argparse.Namespace) -> dict[str, Any]:
    """The tabular learner with the same budget and behaviour."""
    import warnings

    import ltlaux
    from ltlaux.envs.examples import kitchen

    env = kitchen()
    aux = _aux(args.target, env, args.aux)
    cfg = ltlaux.TrainConfig(steps=args.steps, eval_interval=args.eval_interval, gamma=args.gamma, horizon=args.horizon,
                             alpha=1.0, epsilon=0.1, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = ltlaux.train(env, args.target, aux, behaviour=args.behaviour, config=cfg)
    optimal = np.isclose(np.nan_to_num(run.curves.normalised_return, nan=0.0), 1.0)
    return _summary("tabular", seed, run.curves.steps.tolist(), optimal, run.seconds, {})


def _summary(learner: str, seed: int, steps: list[int], optimal: np.ndarray, seconds: float,
             extra: dict[str, Any]) -> dict[str, Any]:
    n_aux = optimal.shape[1] - 1
    aux_counts = optimal[:, 1:].sum(axis=1)
    ok90 = [bool(optimal[i, 0]) and aux_counts[i] >= math.ceil(0.9 * n_aux) for i in range(len(steps))]
    return {
        "learner": learner, "seed": seed, "steps": steps,
        "target_optimal": optimal[:, 0].astype(bool).tolist(), "aux_optimal": aux_counts.astype(int).tolist(),
        "final_target_optimal": bool(optimal[-1, 0]), "final_aux_optimal": int(aux_counts[-1]), "aux": n_aux,
        "steps_to_90": _first(steps, ok90), "seconds": float(seconds), **extra,
    }


def throughput(args: argparse.Namespace) -> dict[str, Any]:
    """Collection-only and update costs of the deep learner at 21 tasks on the built-in house."""
    import torch

    import homegrid
    from ltlaux.learning import DeepConfig, Trainer

    torch.set_num_threads(1)
    env = homegrid.make()
    aux = _aux(PAPER_TASK, env, 20)
    steps = args.throughput_steps
    collect, rows, store_us, update_ms, env_us = [], [], [], [], []
    states = 0
    for r in range(args.repeats):
        bare = homegrid.make()
        bare.reset(seed=r)
        rng = np.random.default_rng(r)
        actions = rng.integers(0, 4, steps).tolist()
        began = time.perf_counter()
        for a in actions:                                   # the env alone, random actions
            _, _, _, truncated, _ = bare.step(a)
            if truncated:
                bare.reset()
        env_us.append((time.perf_counter() - began) / steps * 1e6)
        cfg = DeepConfig(steps=steps, eval_interval=10**9, learning_starts=10**9, hidden=(128, 128), batch_size=128,
                         seed=r, buffer_size=steps)
        t = Trainer.create(env, PAPER_TASK, aux, "random", cfg)
        states = t.bank.num_states
        began = time.perf_counter()
        t.advance(steps)
        wall = time.perf_counter() - began
        collect.append(steps / wall)
        rows.append(t.learner.stats()["relabelled"] / wall)
        store_us.append(max(wall / steps * 1e6 - env_us[-1], 0.0))
        n_updates = args.updates
        began = time.perf_counter()
        for _ in range(n_updates):
            t.learner._update()
        update_ms.append((time.perf_counter() - began) / n_updates * 1e3)
    med = statistics.median
    return {
        "tasks": 21, "automaton_states": states, "steps": steps, "repeats": args.repeats,
        "env_steps_per_s": med(collect), "relabelled_per_s": med(rows),
        "env_step_us": med(env_us), "relabel_store_us": med(store_us), "update_ms": med(update_ms),
        "update_over_relabel": med(update_ms) * 1e3 / max(med(store_us), 1e-9),
    }


def relabel_costs(args: argparse.Namespace) -> dict[str, Any]:
    """Counterfactual rows/s of the pipeline's route (store each transition once, read every
    state's row from the tables, vectorised) against a per-state Python loop in the style of
    CRM implementations (reward_machines' ``_get_crm_experience``, pycrm's
    ``generate_counterfactual_experience``: for each automaton state, step its machine, build
    the observation with the state's one-hot, append one experience tuple), on the same
    recorded transitions, in this run."""
    import homegrid
    from ltlaux.learning.deep.features import features_for
    from ltlaux.learning.deep.replay import ReplayBuffer
    from ltlaux.learning.states import TaskStates

    env = homegrid.make(max_episode_steps=None)
    space = TaskStates.from_tasks([PAPER_TASK, *_aux(PAPER_TASK, env, 20)])
    feats = features_for(env.observation_space)
    rng = np.random.default_rng(0)
    n = args.throughput_steps
    obs, info = env.reset(seed=0)
    record = []
    for _ in range(n):
        nxt, _, _, _, info = env.step(int(rng.integers(4)))
        record.append((obs, nxt, space.column(frozenset(info["propositions"]))))
        obs = nxt
    U = space.num_states
    times_vec, times_loop = [], []
    for _ in range(args.repeats):
        buf = ReplayBuffer(n, (), np.int64)
        began = time.perf_counter()
        for o, o2, col in record:
            buf.add(o, 0, o2, column=col, terminated=False, state=0)
        nxt, reward, done = space.relabel(buf.column[:n])         # every state's row of every transition
        times_vec.append(time.perf_counter() - began)
        assert nxt.shape == (U, n)
        table = [{c: int(space.delta[u, c]) for c in range(space.delta.shape[1])} for u in range(U)]
        eye = np.eye(U, dtype=np.float32)
        zeros = np.zeros(U, dtype=np.float32)
        experiences: list[Any] = []
        began = time.perf_counter()
        for o, o2, col in record:
            f, f2 = feats(o), feats(o2)
            for u in range(U):
                u2 = table[u][col]
                experiences.append((np.concatenate([f, eye[u]]), 0, 1.0 if u2 == U else 0.0,
                                    np.concatenate([f2, eye[u2] if u2 < U else zeros]), u2 >= U))
        times_loop.append(time.perf_counter() - began)
        experiences.clear()
    med = statistics.median
    return {"automaton_states": U, "transitions": n, "vectorised_rows_per_s": n * U / med(times_vec),
            "python_loop_rows_per_s": n * U / med(times_loop), "ratio": med(times_loop) / med(times_vec)}


def figure(runs: list[dict[str, Any]], path: str, n_aux: int, title: str = "") -> None:
    """Optimal auxiliary tasks vs steps: per seed (thin) and mean (thick), per learner."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    colours = {"deep (all)": "tab:blue", "deep (behaviour)": "tab:red", "tabular": "tab:gray"}
    labels = {"deep (all)": "deep, every automaton state relabelled", "deep (behaviour)":
              "deep, behaviour's state only (ablation)", "tabular": "tabular (ltlaux.train)"}
    for learner, colour in colours.items():
        mine = [r for r in runs if r["learner"] == learner]
        if not mine:
            continue
        for r in mine:
            ax.plot(r["steps"], r["aux_optimal"], color=colour, alpha=0.3, lw=0.8)
        mean = np.mean([r["aux_optimal"] for r in mine], axis=0)
        ax.plot(mine[0]["steps"], mean, color=colour, lw=2.2, label=f"{labels[learner]} (mean of {len(mine)})",
                ls="--" if learner == "tabular" else "-")
    ax.axhline(math.ceil(0.9 * n_aux), color="k", lw=0.6, ls=":")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"auxiliary tasks at the optimum (of {n_aux})")
    ax.set_ylim(-0.5, n_aux + 0.5)
    ax.legend(fontsize=7, loc="center right")
    ax.set_title(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _table(runs: list[dict[str, Any]]) -> str:
    lines = [f"{'learner':<17} {'seed':>4} {'target':>7} {'aux optimal':>12} {'steps to 90%':>13} {'seconds':>8}",
             "-" * 66]
    for r in runs:
        s90 = "-" if r["steps_to_90"] is None else f"{r['steps_to_90']:,}"
        lines.append(f"{r['learner']:<17} {r['seed']:>4} {str(r['final_target_optimal']):>7} "
                     f"{r['final_aux_optimal']:>6} / {r['aux']:<3} {s90:>13} {r['seconds']:>8.2f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of tables")
    parser.add_argument("--quick", action="store_true", help="one seed, 5,000 steps, short throughput")
    parser.add_argument("--parts", default="correctness,throughput",
                        help="comma-separated: correctness (with the ablation), throughput")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--eval-interval", type=int, default=1_000)
    parser.add_argument("--behaviour", default="random", choices=["random", "epsilon-greedy", "round-robin"])
    parser.add_argument("--target", default=TARGET)
    parser.add_argument("--aux", type=int, default=20)
    parser.add_argument("--gamma", type=float, default=0.95)
    parser.add_argument("--horizon", type=int, default=100)
    parser.add_argument("--no-ablation", action="store_true", help="skip the relabel='behaviour' runs")
    parser.add_argument("--figure", default="docs/deep_ablation.png", help="ablation figure path ('' for none)")
    parser.add_argument("--jobs", type=int, default=1, help="runs in parallel processes (joblib)")
    parser.add_argument("--repeats", type=int, default=3, help="throughput timings (median)")
    parser.add_argument("--throughput-steps", type=int, default=5_000)
    parser.add_argument("--updates", type=int, default=200, help="network updates timed per repeat")
    parser.add_argument("--from-json", default=None, metavar="PATH", help="print the tables of a saved --json output")
    args = parser.parse_args(argv)
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as fh:
            saved = json.load(fh)
        for k in ("target", "behaviour", "steps", "gamma", "horizon"):
            setattr(args, k, saved[k])
        if saved.get("runs"):
            args.aux = saved["runs"][0]["aux"]
            args.seeds = sum(r["learner"] == "deep (all)" for r in saved["runs"])
            if args.figure and any(r["learner"] == "deep (behaviour)" for r in saved["runs"]):
                figure(saved["runs"], args.figure, args.aux, f"kitchen, {args.target} + {args.aux} TaskExplore tasks, "
                       f"{args.behaviour} behaviour, {args.seeds} seeds")
                saved["figure"] = args.figure
        _print(saved, args)
        return 0
    if args.quick:
        args.seeds, args.steps, args.eval_interval = 1, 5_000, 1_000
        args.throughput_steps, args.updates, args.repeats = 1_000, 50, 1
    parts = set(args.parts.split(","))
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    result: dict[str, Any] = {"machine": platform.machine(), "python": platform.python_version(),
                              "target": args.target, "behaviour": args.behaviour, "steps": args.steps,
                              "gamma": args.gamma, "horizon": args.horizon}
    if "correctness" in parts:
        from joblib import Parallel, delayed

        jobs = [("deep", s, "all") for s in range(args.seeds)]
        if not args.no_ablation:
            jobs += [("deep", s, "behaviour") for s in range(args.seeds)]
        jobs += [("tabular", s, "") for s in range(args.seeds)]

        def one(kind: str, seed: int, relabel: str) -> dict[str, Any]:
            return deep_run(seed, relabel, args) if kind == "deep" else tabular_run(seed, args)

        runs = Parallel(n_jobs=args.jobs)(delayed(one)(*j) for j in jobs)
        result["runs"] = runs
        if args.figure and not args.no_ablation:
            figure(runs, args.figure, args.aux,
                   f"kitchen, {args.target} + {args.aux} TaskExplore tasks, {args.behaviour} behaviour, {args.seeds} seeds")
            result["figure"] = args.figure
    if "throughput" in parts:
        result["throughput"] = throughput(args)
        result["relabel_costs"] = relabel_costs(args)
    if args.json:
        json.dump(result, sys.stdout, indent=1, allow_nan=False)
        print()
        return 0
    _print(result, args)
    return 0


def _print(result: dict[str, Any], args: argparse.Namespace) -> None:
    if "runs" in result:
        print(f"Correctness and ablation: kitchen, {args.target} + {args.aux} TaskExplore tasks, behaviour "
              f"{args.behaviour}, {args.steps:,} steps, gamma {args.gamma}, horizon {args.horizon}")
        print(_table(result["runs"]))
        for learner in ("deep (all)", "deep (behaviour)", "tabular"):
            mine = [r for r in result["runs"] if r["learner"] == learner]
            if mine:
                frac = [r["final_aux_optimal"] / r["aux"] for r in mine]
                print(f"{learner:<17} target optimal {sum(r['final_target_optimal'] for r in mine)}/{len(mine)} seeds; "
                      f"aux optimal median {statistics.median(frac):.0%} (min {min(frac):.0%})")
        if "figure" in result:
            print(f"wrote {result['figure']}")
    if "throughput" in result:
        t = result["throughput"]
        print(f"\nThroughput: built-in house, paper task + 20 TaskExplore tasks = {t['tasks']} tasks, "
              f"{t['automaton_states']} automaton states; median of {t['repeats']}")
        print(f"collecting only (random behaviour, no update): {t['env_steps_per_s']:,.0f} env steps/s, "
              f"{t['relabelled_per_s']:,.0f} relabelled transitions/s")
        print(f"per step: env.step {t['env_step_us']:.1f} us, the pipeline beyond it (label, store, act) "
              f"{t['relabel_store_us']:.1f} us; one network update (batch 128) {t['update_ms']:.2f} ms = "
              f"{t['update_over_relabel']:,.0f}x the pipeline's step")
    if "relabel_costs" in result:
        c = result["relabel_costs"]
        print(f"store and relabel, {c['automaton_states']} states x {c['transitions']:,} transitions: tables "
              f"{c['vectorised_rows_per_s']:,.0f} rows/s; per-state Python loop (CRM style) "
              f"{c['python_loop_rows_per_s']:,.0f} rows/s; ratio {c['ratio']:.0f}x")


if __name__ == "__main__":
    sys.exit(main())
