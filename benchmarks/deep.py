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

Part 4 (``doorkey``) -- learning from images: MiniGrid-DoorKey-5x5-v0 seen through its
7 x 7 x 3 egocentric image (``ImgObsWrapper``), a new layout every reset, labelled by
``ltlaux.envs.minigrid:minigrid_labeller``; the target ``F(key & F(door & F goal))`` and 20
auxiliary tasks generated from the propositions an exploration observed, each checked
satisfiable. The deep learner with its defaults (a CNN, then 128 x 128; double DQN off,
as SB3's) for ``--doorkey-seeds`` seeds, a held-out evaluation (greedy target success over
20 layouts from reset seed 10,000, which no training run uses) every ``--doorkey-every``
steps; the figure ``--doorkey-figure`` (default ``docs/deep_doorkey.png``).

Part 5 (``peers``) -- like for like on the same DoorKey images, network, batch, update
schedule, exploration, target copies and learning rate (``benchmarks/_deep_scale.py``):
ltlaux relabelling target + 20 tasks (part 4's seed 0 when both run) against
Stable-Baselines3's DQN on the target alone and pycrm's ``CounterfactualDQN`` on the same
tasks: env steps/s and the wall time to the target learned (held-out success >= 0.9).

Part 4b (``objects``) -- several objects and colours: ``ltlaux.envs.minigrid_rooms:ObjectsRoom-v0``
(a red ball, a blue key, a green box, a purple ball, a yellow key, placed anew every reset),
the target ``F(red_ball & F(blue_key & F green_box))`` and 20 generated auxiliary tasks,
which swap objects: ``--objects-seeds`` runs in ``--jobs`` processes, held-out target
success every ``--objects-every`` steps, every task's at the end (the run stops at the
first evaluation >= 0.9); ``--objects-categorical`` reads the image through
``ltlaux.envs.minigrid.CategoricalImage`` (one-hot codes, an MLP) instead of the CNN,
``--objects-fields`` sets DeepConfig fields; ``--objects-figure`` draws the curves.

Part 5b (``speed``) -- the same three learners' steps/s alone: ``--speed-steps`` learning
steps after 2,000 of warm-up, no evaluation, the three interleaved ``--speed-repeats``
times (so that the machine's load falls on all alike), medians.

Part 6 (``vector``) -- steps/s with ``num_envs`` 1, 2, 4, 8, sync and async, on the same
DoorKey setting: collecting only (no update) and learning (the default schedule).

Part 7 (``paper``) -- the paper's food task and its 20 TaskExplore tasks on the built-in
house (cell-index observations, one-hot features), epsilon-greedy on the target, for the
deep learner (defaults; each ``--paper-variant KEY=VALUE[,KEY=VALUE]`` adds rows of the
defaults with those DeepConfig fields, e.g. ``head=state`` or ``gamma=0.99,target_update=100``) and the tabular
learner (``experiment paper``'s defaults; ``--paper-learners`` picks which of the two run beside
the variants): the first evaluation with the target and >= 90% of the auxiliary tasks at the
BFS optimum, the most auxiliary tasks at the optimum at one evaluation, and the wall time,
``--paper-seeds`` seeds of ``--paper-steps`` steps, in ``--jobs`` processes; the figure
``--paper-figure`` (default ``docs/deep_paper.png``) draws every run's curve.

Usage::

    python benchmarks/deep.py                   # parts 1 to 3 (about 15 minutes on 2 cores)
    python benchmarks/deep.py --parts doorkey,peers,vector,paper    # parts 4 to 7 (about an hour here)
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

#: Part 1's network and schedule (the DeepConfig defaults of its measurement, kept when the
#: defaults moved to the DoorKey-measured ones: an update a step, batch 128, Adam at 1e-3)
KITCHEN_DEEP: dict[str, Any] = {"hidden": (128, 128), "batch_size": 128, "lr": 1e-3, "train_every": 1,
                                "buffer_size": 50_000, "epsilon_decay_steps": 10_000}
PAPER_TASK = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"


def _aux(target: str, env: Any, n: int) -> list[str]:
    import ltlaux

    return [str(a.formula) for a in ltlaux.generate_auxiliary_tasks(target, env.unwrapped.catalogue, n=n, seed=0)]


def _fmt(value: Any, digits: int = 0) -> str:
    """A number for the tables ("-" for none)."""
    if value is None:
        return "-"
    return f"{value:,.{digits}f}" if digits else f"{int(value):,}"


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
                     relabel=relabel, seed=seed, **{**({} if args.defaults else KITCHEN_DEEP),
                                                    **_fields(args.deep_fields or "")})
    run = ltlaux.train(env, args.target, aux, behaviour=args.behaviour, config=cfg)
    opt = np.array(run.optimal_steps)
    optimal = (run.curves.success >= 0.5) & (run.curves.lengths == opt[None, :])
    return _summary(f"deep ({relabel})", seed, run.curves.steps.tolist(), optimal, run.seconds,
                    {"relabelled": run.stats["relabelled"], "timing": run.stats["timing"],
                     "automaton_states": run.bank.num_states, "head": cfg.head})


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
    parser.add_argument("--defaults", action="store_true",
                        help="part 1 with DeepConfig's defaults instead of its measured settings (KITCHEN_DEEP)")
    parser.add_argument("--deep-fields", default=None, metavar="KEY=VALUE[,KEY=VALUE]",
                        help="part 1's deep runs with these DeepConfig fields over its settings, e.g. head=state")
    parser.add_argument("--doorkey-seeds", type=int, default=3)
    parser.add_argument("--doorkey-steps", type=int, default=100_000)
    parser.add_argument("--doorkey-every", type=int, default=10_000)
    parser.add_argument("--doorkey-figure", default="docs/deep_doorkey.png")
    parser.add_argument("--peer-steps", type=int, default=100_000, help="budget of the SB3 and pycrm rows")
    parser.add_argument("--vector-steps", type=int, default=4_000)
    parser.add_argument("--objects-steps", type=int, default=60_000)
    parser.add_argument("--objects-fields", default=None, metavar="KEY=VALUE[,KEY=VALUE]",
                        help="part 4b's DeepConfig fields over part 5's settings, e.g. double=true,head=state")
    parser.add_argument("--objects-seeds", type=int, default=1)
    parser.add_argument("--objects-aux", type=int, default=20, help="part 4b's generated auxiliary tasks")
    parser.add_argument("--objects-every", type=int, default=20_000)
    parser.add_argument("--objects-categorical", action="store_true",
                        help="part 4b reads the image one-hot (CategoricalImage, an MLP) instead of through the CNN")
    parser.add_argument("--objects-figure", default="", help="part 4b's figure path (default: none)")
    parser.add_argument("--speed-steps", type=int, default=10_000)
    parser.add_argument("--speed-repeats", type=int, default=2)
    parser.add_argument("--paper-seeds", type=int, default=3)
    parser.add_argument("--paper-steps", type=int, default=400_000)
    parser.add_argument("--paper-every", type=int, default=20_000)
    parser.add_argument("--paper-variant", action="append", default=[], metavar="KEY=VALUE[,KEY=VALUE]",
                        help="extra deep rows of part 7: the defaults with these DeepConfig fields (repeatable)")
    parser.add_argument("--paper-learners", default="deep,tabular",
                        help="part 7's rows beside the variants: deep (the defaults), tabular, or both (default)")
    parser.add_argument("--paper-figure", default="docs/deep_paper.png", help="part 7's figure path ('' for none)")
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
        args.doorkey_seeds, args.doorkey_steps, args.doorkey_every, args.peer_steps = 1, 2_000, 1_000, 2_000
        args.vector_steps, args.paper_seeds, args.paper_steps, args.paper_every = 800, 1, 4_000, 2_000
        args.objects_steps, args.objects_every, args.speed_steps, args.speed_repeats = 2_000, 1_000, 1_000, 1
    parts = set(args.parts.split(","))
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    result: dict[str, Any] = {"machine": platform.machine(), "python": platform.python_version(),
                              "target": args.target, "behaviour": args.behaviour, "steps": args.steps,
                              "gamma": args.gamma, "horizon": args.horizon,
                              "part1_settings": ("DeepConfig defaults" if args.defaults else
                                                 {k: list(v) if isinstance(v, tuple) else v for k, v in KITCHEN_DEEP.items()}),
                              "part1_fields": _fields(args.deep_fields or "")}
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
    if parts & {"doorkey", "peers", "vector", "objects", "speed"}:
        scale_parts(parts, args, result)
    if "paper" in parts:
        result["paper"] = paper_part(args)
    if args.json:
        json.dump(result, sys.stdout, indent=1, allow_nan=False)
        print()
        return 0
    _print(result, args)
    return 0


def _progress(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def scale_parts(parts: set[str], args: argparse.Namespace, result: dict[str, Any]) -> None:
    """Parts 4 to 6 (see the module docstring), in this order, in one process."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import _deep_scale as D

    import torch

    result["device"] = "cuda" if torch.cuda.is_available() else "cpu (no GPU here)"
    tasks = D.doorkey_tasks(20)
    result["doorkey_tasks"] = [tasks[0], *tasks[1]]
    result["settings"] = {k: list(v) if isinstance(v, tuple) else v for k, v in D.SETTINGS.items()}
    runs: list[dict[str, Any]] = []
    if "doorkey" in parts:
        for seed in range(args.doorkey_seeds):
            _progress(f"doorkey: ltlaux seed {seed}")
            runs.append(D.run_ltlaux(tasks, seed, args.doorkey_steps, args.doorkey_every) | {"seed": seed})
        result["doorkey"] = runs
        if args.doorkey_figure:
            doorkey_figure(runs, args.doorkey_figure)
            result["doorkey_figure"] = args.doorkey_figure
    if "peers" in parts:
        mine = runs[0] if runs else D.run_ltlaux(tasks, 0, args.peer_steps, args.doorkey_every) | {"seed": 0}
        _progress("peers: SB3 DQN")
        sb3 = D.run_sb3(tasks, 0, args.peer_steps, args.doorkey_every) | {"seed": 0}
        _progress("peers: pycrm CounterfactualDQN")
        try:
            pycrm = D.run_pycrm(tasks, 0, args.peer_steps, args.doorkey_every) | {"seed": 0}
        except ImportError as exc:
            pycrm = {"learner": "pycrm", "error": f"{type(exc).__name__}: {exc} (pip install pyrewardmachines==1.1.1)"}
        result["peers"] = [mine, sb3, pycrm]
    if "speed" in parts:
        _progress("speed: ltlaux, SB3 DQN, pycrm interleaved")
        result["speed"] = D.speed(tasks, args.speed_steps, 2_000, args.speed_repeats)
    if "objects" in parts:
        _progress("objects: ltlaux on ObjectsRoom")
        room_tasks = D.doorkey_tasks(args.objects_aux, env_id=D.OBJECTS_ROOM, target_text=D.OBJECTS_TARGET)
        result["objects_tasks"] = [room_tasks[0], *room_tasks[1]]
        from joblib import Parallel, delayed

        fields = _fields(args.objects_fields or "")
        runs = Parallel(n_jobs=args.jobs)(
            delayed(D.run_ltlaux)(room_tasks, seed, args.objects_steps, args.objects_every, env_id=D.OBJECTS_ROOM,
                                  horizon=100, every_task=True, fields=fields, categorical=args.objects_categorical,
                                  progress=f"objects seed {seed}")
            for seed in range(args.objects_seeds))
        result["objects"] = [r | {"seed": seed} for seed, r in enumerate(runs)]
        if args.objects_figure:
            objects_figure(result["objects"], args.objects_figure, room_tasks[0], len(room_tasks[1]))
            result["objects_figure"] = args.objects_figure
    if "vector" in parts:
        rows = []
        for learn in (False, True):
            for mode in ("sync", "async"):
                for n in (1, 2, 4, 8):
                    if mode == "async" and n == 1:
                        continue
                    _progress(f"vector: num_envs {n} {mode} {'learning' if learn else 'collecting'}")
                    rows.append(vector_row(D, tasks, n, mode, learn, args.vector_steps))
        result["vector"] = rows


def vector_row(D: Any, tasks: tuple[str, list[str]], n: int, mode: str, learn: bool, steps: int) -> dict[str, Any]:
    """Steps/s of ``steps`` steps with ``num_envs = n`` (``learn``: updates on the default schedule)."""
    import torch

    from ltlaux.envs.minigrid import minigrid_labeller
    from ltlaux.learning import DeepConfig, Trainer

    torch.set_num_threads(1)
    settings = dict(D.SETTINGS)
    if not learn:
        settings["learning_starts"] = 10**9
    steps = steps // (8 * n) * 8 * n
    cfg = DeepConfig(steps=steps, eval_interval=10**9, seed=0, double=False, num_envs=n, vector=mode,
                     chunk_steps=steps // 8, eval_episodes=1, **settings)
    trainer = Trainer.create(D.doorkey_env(), tasks[0], tasks[1], labeller=minigrid_labeller, config=cfg)
    trainer.advance(steps // 8)                       # warm-up: the vector env opens, the first stretch
    began = time.perf_counter()
    trainer.advance(steps)
    seconds = time.perf_counter() - began
    if hasattr(trainer.stepper, "close"):
        trainer.stepper.close()
    timed = steps - steps // 8
    return {"num_envs": n, "vector": mode if n > 1 else "-", "learning": learn, "steps": timed,
            "seconds": seconds, "steps_per_second": timed / seconds, "updates": int(trainer.learner.updates)}


def doorkey_figure(runs: list[dict[str, Any]], path: str) -> None:
    """Held-out greedy target success vs steps, one line per seed."""
    _success_figure(runs, path, "DoorKey-5x5 from images: F(key & F(door & F goal)) + 20 aux tasks")


def objects_figure(runs: list[dict[str, Any]], path: str, target: str, n_aux: int) -> None:
    """Part 4b: held-out greedy target success vs steps, one line per seed."""
    codes = "one-hot codes" if runs and runs[0].get("categorical") else "CNN"
    _success_figure(runs, path, f"ObjectsRoom-v0 ({codes}, new layout every reset)\n{target} + {n_aux} aux tasks")


def _success_figure(runs: list[dict[str, Any]], path: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.4))
    for r in runs:
        steps, rate = zip(*r["curve"])
        ax.plot(steps, rate, marker="o", label=f"seed {r['seed']}")
    ax.axhline(0.9, color="grey", ls=":", lw=1)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("greedy target success\n(20 held-out layouts)")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def paper_part(args: argparse.Namespace) -> dict[str, Any]:
    """Part 7: the paper's food task + 20 TaskExplore tasks on the built-in house, deep vs tabular
    (the runs in ``--jobs`` processes; every row keeps its curves)."""
    from joblib import Parallel, delayed

    chosen = set(args.paper_learners.split(","))
    variants = ([("deep", {})] if "deep" in chosen else []) + [(f"deep {v}", _fields(v)) for v in args.paper_variant] \
        + ([("tabular", {})] if "tabular" in chosen else [])
    jobs = [(learner, fields, seed) for learner, fields in variants for seed in range(args.paper_seeds)]
    import homegrid

    aux = _aux(PAPER_TASK, homegrid.make(), 20)            # once, for every run
    rows = Parallel(n_jobs=args.jobs)(delayed(_paper_run)(*job, aux, args.paper_steps, args.paper_every)
                                      for job in jobs)
    out = {"task": PAPER_TASK, "rows": rows, "steps": args.paper_steps, "every": args.paper_every}
    if args.paper_figure:
        paper_figure(rows, args.paper_figure)
        out["figure"] = args.paper_figure
    return out


def _paper_run(learner: str, fields: dict[str, Any], seed: int, aux: list[str], steps: int,
               every: int) -> dict[str, Any]:
    """One run of part 7: the deep learner's defaults with the paper's gamma and horizon (and
    a variant's fields), or the tabular learner with ``experiment paper``'s settings."""
    import torch

    import homegrid
    import ltlaux
    from ltlaux.experiments.config import PAPER_TRAIN
    from ltlaux.learning import DeepConfig

    torch.set_num_threads(1)
    _progress(f"paper: {learner} seed {seed}")
    if learner != "tabular":
        cfg: Any = DeepConfig(steps=steps, eval_interval=every, seed=seed,
                              **{"gamma": PAPER_TRAIN.gamma, "horizon": PAPER_TRAIN.horizon, **fields})
        fields = {k: getattr(cfg, k) for k in fields}        # as the learner reads them
    else:
        cfg = PAPER_TRAIN.replace(steps=steps, eval_interval=every, seed=seed)
    began = time.perf_counter()
    run = ltlaux.train(homegrid.make(), PAPER_TASK, aux, config=cfg)
    seconds = time.perf_counter() - began
    opt = np.array(run.optimal_steps)
    lengths = np.asarray(run.curves.lengths)
    success = np.asarray(run.curves.success) >= 0.5
    optimal = success & (lengths == opt[None, :])
    need = math.ceil(0.9 * (len(opt) - 1))
    ok = [bool(o[0]) and int(o[1:].sum()) >= need for o in optimal]
    return {"learner": learner, "fields": fields, "seed": seed, "seconds": seconds, "steps": run.steps,
            "episodes": run.episodes, "accepted_episodes": run.accepted_episodes,
            "head": getattr(cfg, "head", None),
            "target_success": float(run.final_success_rate[0]),
            "aux_success": int(sum(x >= 0.5 for x in run.final_success_rate[1:])),
            "target_optimal": bool(optimal[-1, 0]), "aux_optimal": int(optimal[-1, 1:].sum()),
            "aux": len(opt) - 1, "steps_to_90": _first(run.curves.steps.tolist(), ok),
            "target_first_optimal": _first(run.curves.steps.tolist(), optimal[:, 0].tolist()),
            "curve_steps": run.curves.steps.tolist(), "curve_target_optimal": optimal[:, 0].tolist(),
            "curve_aux_optimal": optimal[:, 1:].sum(axis=1).tolist()}


def paper_figure(rows: list[dict[str, Any]], path: str) -> None:
    """Part 7's curves: auxiliary tasks at the optimum vs steps, one line per run, a marker where
    the target is at its optimum."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    learners = list(dict.fromkeys(r["learner"] for r in rows))
    cmap = plt.get_cmap("tab10")
    for k, learner in enumerate(learners):
        for j, r in enumerate(x for x in rows if x["learner"] == learner):
            steps, aux, target = r["curve_steps"], r["curve_aux_optimal"], r["curve_target_optimal"]
            ax.plot(steps, aux, color=cmap(k), lw=1.2, alpha=0.85, label=learner if j == 0 else None,
                    ls="--" if learner == "tabular" else "-")
            hit = [i for i, t in enumerate(target) if t]
            ax.plot([steps[i] for i in hit], [aux[i] for i in hit], "o", color=cmap(k), ms=2.5)
    n_aux = rows[0]["aux"]
    ax.axhline(math.ceil(0.9 * n_aux), color="k", lw=0.6, ls=":")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"auxiliary tasks at the optimum (of {n_aux})")
    ax.set_ylim(-0.5, n_aux + 0.5)
    ax.set_title("built-in house, the paper's food task + 20 TaskExplore tasks; dots: target at its optimum",
                 fontsize=8)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fields(text: str) -> dict[str, Any]:
    """``"gamma=0.99,target_update=100"`` -> ``{"gamma": 0.99, "target_update": 100}``: each part
    parsed as ``--env-arg`` is (:func:`ltlaux.envs.loading.parse_env_arg`: numbers, booleans, strings).

    >>> _fields("gamma=0.99,target_update=100,relabel=all"), _fields("")
    ({'gamma': 0.99, 'target_update': 100, 'relabel': 'all'}, {})
    """
    from ltlaux.envs.loading import parse_env_arg
    from ltlaux.errors import ConfigError

    if not text:
        return {}
    try:
        return dict(parse_env_arg(part) for part in text.split(","))
    except ConfigError:
        raise SystemExit(f"expected --paper-variant KEY=VALUE[,KEY=VALUE], got {text!r}") from None


def _print(result: dict[str, Any], args: argparse.Namespace) -> None:
    if "runs" in result:
        print(f"Correctness and ablation: kitchen, {args.target} + {args.aux} TaskExplore tasks, behaviour "
              f"{args.behaviour}, {args.steps:,} steps, gamma {args.gamma}, horizon {args.horizon}; "
              f"deep settings {result.get('part1_settings', KITCHEN_DEEP)}"
              + (f" with {result['part1_fields']}" if result.get("part1_fields") else ""))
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
    if "doorkey" in result:
        print(f"\nDoorKey-5x5 from images ({result['device']}): {result['doorkey_tasks'][0]} + "
              f"{len(result['doorkey_tasks']) - 1} generated tasks, {result['doorkey'][0]['automaton_states']} automaton "
              f"states; held-out greedy target success over 20 layouts")
        print(f"{'seed':>4}  {'learned at':>10}  {'seconds':>8}  {'steps/s':>8}  curve")
        for r in result["doorkey"]:
            curve = " ".join(f"{rate:.2f}" for _, rate in r["curve"])
            print(f"{r['seed']:>4}  {_fmt(r['learned_at_step']):>10}  {_fmt(r['seconds_to_learned'], 1):>8}  "
                  f"{r['steps_per_second']:>8.0f}  {curve}")
    if "peers" in result:
        print("\nLike for like on DoorKey images (same network, batch, schedule, exploration, lr), seed 0:")
        print(f"{'learner':<10} {'tasks':>5} {'states':>6} {'steps/s':>8} {'learned at':>10} {'seconds to it':>13}")
        for r in result["peers"]:
            if "error" in r:
                print(f"{r['learner']:<10} {r['error']}")
                continue
            print(f"{r['learner']:<10} {r['tasks']:>5} {r['automaton_states']:>6} {r['steps_per_second']:>8.0f} "
                  f"{_fmt(r['learned_at_step']):>10} {_fmt(r['seconds_to_learned'], 1):>13}")
        ours, sb3 = result["peers"][0], result["peers"][1]
        print(f"ltlaux / SB3 steps/s: {ours['steps_per_second'] / sb3['steps_per_second']:.2f}x")
        if "steps_per_second" in result["peers"][2]:
            print(f"ltlaux / pycrm steps/s: {ours['steps_per_second'] / result['peers'][2]['steps_per_second']:.2f}x")
    if "speed" in result:
        print("\nSteps/s like for like (DoorKey images, same network, batch, schedule; learning throughout, no "
              "evaluation; the three interleaved, median over repeats):")
        med = {}
        for name in ("ltlaux", "sb3-dqn", "pycrm"):
            mine = [r["steps_per_second"] for r in result["speed"] if r["learner"] == name and "steps_per_second" in r]
            if mine:
                med[name] = statistics.median(mine)
                print(f"{name:<8} {med[name]:>7.0f} steps/s  ({', '.join(f'{v:.0f}' for v in mine)})")
        if "ltlaux" in med and "sb3-dqn" in med:
            print(f"ltlaux / SB3: {med['ltlaux'] / med['sb3-dqn']:.2f}x" +
                  (f"; ltlaux / pycrm: {med['ltlaux'] / med['pycrm']:.2f}x" if "pycrm" in med else ""))
    if "objects" in result:
        runs = result["objects"] if isinstance(result["objects"], list) else [result["objects"]]   # older files: one run
        print(f"\nObjectsRoom-v0 (5 objects, random places every reset), {result['objects_tasks'][0]} + "
              f"{len(result['objects_tasks']) - 1} generated tasks")
        for r in runs:
            per = r.get("held_out_per_task", [])
            print(f"seed {r.get('seed', 0)}{' (one-hot codes)' if r.get('categorical') else ''}: target held-out "
                  f"success {r['curve'][-1][1]:.2f} (learned at {_fmt(r['learned_at_step'])}, {r['seconds']:.0f} s); "
                  f"auxiliary tasks held-out success: median "
                  f"{statistics.median(per[1:]) if len(per) > 1 else float('nan'):.2f}, "
                  f">= 0.9 for {sum(p >= 0.9 for p in per[1:])} of {len(per) - 1}")
    if "vector" in result:
        print("\nnum_envs on this machine (DoorKey images, 21 tasks): env steps/s")
        print(f"{'num_envs':>8} {'vector':>6} {'collecting':>10} {'learning':>9}")
        by = {(r["num_envs"], r["vector"], r["learning"]): r["steps_per_second"] for r in result["vector"]}
        for n, mode in sorted({(r["num_envs"], r["vector"]) for r in result["vector"]}, key=lambda k: (k[1], k[0])):
            print(f"{n:>8} {mode:>6} {by.get((n, mode, False), float('nan')):>10.0f} {by.get((n, mode, True), float('nan')):>9.0f}")
    if "paper" in result:
        p = result["paper"]
        print(f"\nThe paper's task on the built-in house, {p['steps']:,} steps, evaluations every {p['every']:,}:")
        width = max([8] + [len(r["learner"]) for r in p["rows"]])
        print(f"{'learner':<{width}} {'seed':>4} {'target':>6} {'aux optimal':>11} {'most':>4} {'target optimal at':>17} "
              f"{'90% at':>8} {'seconds':>8} {'episodes satisfying the target':>30}")
        for r in p["rows"]:
            sat = f"{r['accepted_episodes']:,} of {r['episodes']:,}" if "episodes" in r else "-"
            most = max(r["curve_aux_optimal"]) if r.get("curve_aux_optimal") else "-"
            print(f"{r['learner']:<{width}} {r['seed']:>4} {str(r['target_optimal']):>6} {r['aux_optimal']:>5} / {r['aux']:<3} "
                  f"{most:>4} {_fmt(r['target_first_optimal']):>17} {_fmt(r['steps_to_90']):>8} {r['seconds']:>8.1f} "
                  f"{sat:>30}")
    if "relabel_costs" in result:
        c = result["relabel_costs"]
        print(f"store and relabel, {c['automaton_states']} states x {c['transitions']:,} transitions: tables "
              f"{c['vectorised_rows_per_s']:,.0f} rows/s; per-state Python loop (CRM style) "
              f"{c['python_loop_rows_per_s']:,.0f} rows/s; ratio {c['ratio']:.0f}x")


if __name__ == "__main__":
    sys.exit(main())
