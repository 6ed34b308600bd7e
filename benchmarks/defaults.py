"""Defaults that scale: which q_init and which step budget learn the target on houses of every size.

The paper experiment's settings were tuned on one house of 458 reachable cells. This
sweep runs the experiment (conditions ``ours`` and ``baseline2``, the paper's claim that
TaskExplore's tasks benefit more from the target's experience than random sequential
tasks do, "claim (c)") on

- the built-in house at scales 1, 2 and 3 (every cell a 2 x 2 or 3 x 3 block:
  458, 1,832 and 4,122 reachable cells), and optionally 4;
- the three suite houses (``homegrid/data/suite``: annex, flat, school) at scale 1 and 2,
  each with its 6-step task drawn by the context benchmark's fixed rule
  (``benchmarks/context.py``, written before any measurement);

over q_init in {0, 0.001, 0.01, 0.05, 0.2} and a step budget *per reachable cell* (the paper's
400,000 steps for 458 cells is ~873 per cell; the sweep tries 1, 2 and 4 times that,
rounded to 100,000 steps), 5 seeds each, ε 0.1, α 0.5, γ 0.95, horizon 1,000, 20 aux
tasks from the hybrid context (``--context``; the context's exploration of 10,000 steps
per seed comes on top of the budget). For every setting it reports in how many seeds the target was
learned (greedy success at the end), in how many no training episode ever satisfied it,
and claim (c)'s verdict on AUC and final aux success.

    python benchmarks/defaults.py [--houses builtin,annex] [--scales 1,2,3] [--q-init 0,0.001,0.01,0.05,0.2]
                                  [--budgets 1,2,4] [--context hybrid] [--seeds 5] [--jobs 2] [--out defaults.json]
                                  [--json]

Results are written to ``--out`` after every house (a crash keeps the houses done).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

sys.path.insert(0, str(Path(__file__).parent))

import numpy as np  # noqa: E402

import homegrid  # noqa: E402
from ltlaux.experiments.claims import check_claims  # noqa: E402
from ltlaux.experiments.config import BUILTIN_CELLS, FOOD_TASK, PAPER_TRAIN, PaperConfig, house_budget  # noqa: E402
from ltlaux.experiments.sensitivity import SensitivityGrid, sweep_runs  # noqa: E402
from ltlaux.generation.baselines import sequence_formula  # noqa: E402

SUITE = Path(homegrid.__file__).parent / "data" / "suite"
#: The paper's budget, 400,000 steps, over the built-in house's 458 reachable cells.
PAPER_STEPS_PER_CELL = PAPER_TRAIN.steps / BUILTIN_CELLS


def house_task(name: str) -> str:
    """The target of a house: the food task on the built-in house, else the context
    benchmark's 6-step task (6 objects of the first zone, ``default_rng([0, 0])``)."""
    if name == "builtin":
        return FOOD_TASK
    from context import load_houses, zone_tasks

    house = load_houses([name])[0]
    return str(sequence_formula(zone_tasks(house)["six"]))


def base_config(name: str, scale: int, context: str) -> PaperConfig:
    paths = {} if name == "builtin" else {"map_path": str(SUITE / name / "map.txt"),
                                          "objects_path": str(SUITE / name / "objects.toml")}
    return PaperConfig(task=house_task(name), conditions=("ours", "baseline2"), scale=scale, context=context,
                       **paths)


def budget(cells: int, multiple: float) -> int:
    """``multiple`` times the paper's steps per cell, to the nearest 100,000 (at least 100,000):
    the rule of ``experiment paper``'s default budget (:func:`~ltlaux.experiments.config.house_budget`)."""
    return house_budget(int(round(multiple * PAPER_TRAIN.steps)), cells)


def measure_house(name: str, scale: int, q_inits: list[float], multiples: list[float], seeds: int,
                  jobs: int, context: str) -> dict[str, Any]:
    base = base_config(name, scale, context)
    cells = base.reachable_cells()
    steps = sorted({budget(cells, m) for m in multiples})
    grid = SensitivityGrid(steps=tuple(steps), q_init=tuple(q_inits), seeds=seeds, base=base, scale=(scale,),
                           context=(context,))
    t0 = time.perf_counter()
    grouped, seconds = sweep_runs(grid, n_jobs=jobs, backend="joblib" if jobs > 1 else "serial", progress=True)
    rows = []
    for setting, runs in zip(grid.settings(), grouped):
        by: dict[str, list[Any]] = {}
        for r in runs:
            by.setdefault(r.condition, []).append(r)
        claim = {c.key: c for c in check_claims(by)}["taskexplore_beats_random_tasks"]
        ours = by["ours"]
        rows.append({
            "steps": setting["steps"], "q_init": setting["q_init"],
            "target_learned": sum(1 for r in ours if r.target_success[-1] > 0),
            "never_satisfied": sum(1 for r in ours if r.accepted_episodes == 0),
            "claim_c": {t.metric: {"verdict": t.verdict, "ours": t.mean_a, "random_tasks": t.mean_b, "p": t.p}
                        for t in claim.tests},
            "claim_c_verdict": claim.verdict,
            "aux_final_ours": float(np.mean([r.aux_success[-1] for r in ours])),
            "aux_final_random_tasks": float(np.mean([r.aux_success[-1] for r in by["baseline2"]])),
        })
    return {"house": name, "scale": scale, "cells": cells, "task": base.task, "seeds": seeds, "rows": rows,
            "seconds": round(time.perf_counter() - t0, 1), "runs": seconds["runs"]}


def short(verdict: str) -> str:
    return {"holds": "H", "reversed": "R", "not significant": "ns", "not learned": "NL"}.get(verdict, verdict)


def table(results: dict[str, Any]) -> str:
    lines = [f"Defaults sweep: target learned (seeds of {results['seeds']}) and claim (c) (TaskExplore > random "
             "sequential tasks, aux success AUC / final), per house, step budget and q_init",
             f"{'house':<10} {'scale':>5} {'cells':>6} {'steps':>7} " + " ".join(f"{'q_init ' + str(q):>16}"
                                                                           for q in results["q_init"])]
    for h in results["houses"]:
        for steps in sorted({r["steps"] for r in h["rows"]}):
            cells = []
            for q in results["q_init"]:
                r = next(x for x in h["rows"] if x["steps"] == steps and x["q_init"] == q)
                c = r["claim_c"]
                cells.append(f"{r['target_learned']}/{h['seeds']} {short(c['auc']['verdict'])}/"
                             f"{short(c['final']['verdict'])}")
            lines.append(f"{h['house']:<10} {h['scale']:>5} {h['cells']:>6} {steps / 1e6:>6.1f}M "
                         + " ".join(f"{c:>16}" for c in cells))
    lines.append("cell: seeds whose greedy policy satisfies the target at the end, then claim (c) on AUC/final "
                 "(H holds, R reversed, ns not significant, NL not learned)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--houses", default="builtin,annex,flat,school")
    p.add_argument("--scales", default="1,2,3", help="scales of the built-in house (the suite: --suite-scales)")
    p.add_argument("--suite-scales", default="1,2")
    p.add_argument("--q-init", default="0,0.001,0.01,0.05,0.2")
    p.add_argument("--budgets", default="1,2,4", help="multiples of the paper's steps per reachable cell")
    p.add_argument("--context", default="hybrid", help="generation context of every run (default hybrid)")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--out", default=None, help="write the JSON here after every house")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    q_inits = [float(x) for x in args.q_init.split(",")]
    multiples = [float(x) for x in args.budgets.split(",")]
    results: dict[str, Any] = {"q_init": q_inits, "budgets": multiples, "seeds": args.seeds, "context": args.context,
                               "steps_per_cell": PAPER_STEPS_PER_CELL, "houses": []}
    t0 = time.perf_counter()
    for name in args.houses.split(","):
        scales = args.scales if name == "builtin" else args.suite_scales
        for scale in (int(s) for s in scales.split(",")):
            h = measure_house(name, scale, q_inits, multiples, args.seeds, args.jobs, args.context)
            results["houses"].append(h)
            print(f"  {name} x{scale}: {h['cells']} cells, {h['runs']:.0f} runs in {h['seconds']} s", file=sys.stderr)
            results["seconds"] = round(time.perf_counter() - t0, 1)
            if args.out:
                Path(args.out).write_text(json.dumps(results, indent=2, default=float))
    print(json.dumps(results, indent=2, default=float) if args.json else table(results))
    return results


if __name__ == "__main__":
    main()
