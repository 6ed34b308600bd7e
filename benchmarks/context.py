"""Context benchmark: do auxiliary tasks stay in the target's zone, in houses nobody tuned?

For every house of the suite (the built-in house and ``homegrid/data/suite/*``) and every
context (names, descriptions, masked descriptions, descriptions with no zone word,
experience, hybrid), it measures

- **clusters**: adjusted Rand index and cosine silhouette of the context's k-means clusters
  against the zones (k = number of zones), seeds 0-9, median and min;
- **zone fidelity**: the share of swapped-in objects that lie in the zone of the object
  they replace, for one 5-step sequential task per zone and one 6-step task (20 tasks by
  eq. 5, seeds 0-9, median and min);
- **claim (c)**: TaskExplore's 20 tasks vs 20 random sequential tasks of the same length,
  both learned with the 6-step target under epsilon-greedy behaviour on it; final aux
  success, one-sided Welch test over 5 seeds. The exploration of an experience context is
  counted in the run's steps (the learner gets the budget minus the exploration).

The tasks are fixed by a rule written before anything was measured: a zone's task visits 5
of its objects drawn by ``numpy.random.default_rng([0, zone index])``; the 6-step task
visits 6 objects of the first zone drawn the same way (the built-in house uses the paper's
food task). Descriptions were written once, before any measurement (docs/context.md).

    python benchmarks/context.py [--fast] [--json | --markdown] [--plot docs/context.png] [--houses builtin,annex]
                                 [--contexts names,...] [--model PATH] [--from-json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

import numpy as np  # noqa: E402

import homegrid  # noqa: E402
import ltlaux  # noqa: E402
from ltlaux.generation.clustering import cluster_objects  # noqa: E402
from ltlaux.generation.context import ExperienceContext, HybridContext, SemanticContext, zone_fidelity  # noqa: E402
from ltlaux import jsonio  # noqa: E402
from ltlaux.experiments.stats import welch  # noqa: E402
from ltlaux.generation.baselines import sequence_formula  # noqa: E402

SUITE = Path(homegrid.__file__).parent / "data" / "suite"
FOOD = ("kitchen_cabinet", "cooking_pot", "seasoning", "fridge", "chicken", "stove")
CONTEXTS = ("names", "descriptions", "masked", "descriptions-nozone", "experience", "hybrid", "hybrid-nozone")


@dataclass
class House:
    name: str
    env: object
    natural: list  # catalogue objects with natural descriptions
    nozone: list  # the same objects, descriptions with no zone word (built-in: masked descriptions)
    nozone_kind: str

    @property
    def zones(self) -> list[str]:
        return list(dict.fromkeys(o.zone for o in self.natural))


def open_plan_map() -> str:
    """The built-in map with the wall between kitchen and living room removed (a stress test, not in the suite).

    Row 10 separates the kitchen (rows 1-9) from the living room (rows 11-19); its cells 1-11
    become floor of no zone, so the two zones share one open space with no door between them.
    """
    text = homegrid.default_map_path().read_text(encoding="utf-8")
    grid, zones = text.split("\n\n")
    g, z = grid.splitlines(), zones.splitlines()
    g[10] = g[10][0] + "." * 11 + g[10][12:]
    z[10] = z[10][0] + "." * 11 + z[10][12:]
    return "\n".join(g) + "\n\n" + "\n".join(z) + "\n"


def load_houses(names: list[str] | None) -> list[House]:
    houses = []
    if names is None or "builtin" in names:
        env = homegrid.make()
        cat = list(env.unwrapped.catalogue)
        houses.append(House("builtin", env, cat, cat, "masked"))
    if names is not None and "builtin_open" in names:  # opt-in stress test
        env = homegrid.load_map(open_plan_map(), homegrid.default_objects_path().read_text(encoding="utf-8"))
        cat = list(env.unwrapped.catalogue)
        houses.append(House("builtin_open", env, cat, cat, "masked"))
    for d in sorted(p for p in SUITE.iterdir() if p.is_dir()):
        if names is not None and d.name not in names:
            continue
        env = homegrid.make(map_path=str(d / "map.txt"), objects_path=str(d / "objects.toml"))
        nozone = homegrid.make(map_path=str(d / "map.txt"), objects_path=str(d / "objects_nozone.toml"))
        houses.append(House(d.name, env, list(env.unwrapped.catalogue), list(nozone.unwrapped.catalogue), "nozone"))
    return houses


def zone_tasks(house: House) -> dict[str, tuple[str, ...]]:
    """One 5-step task per zone and the 6-step task ("six"), by the fixed rule of the module docstring."""
    out = {}
    for i, z in enumerate(house.zones):
        members = [o.name for o in house.natural if o.zone == z]
        pick = np.random.default_rng([0, i]).choice(len(members), size=min(5, len(members)), replace=False)
        out[z] = tuple(members[j] for j in pick)
    if house.name.startswith("builtin"):
        out["six"] = FOOD
    else:
        z = house.zones[0]
        members = [o.name for o in house.natural if o.zone == z]
        pick = np.random.default_rng([0, 0]).choice(len(members), size=6, replace=False)
        out["six"] = tuple(members[j] for j in pick)
    return out


_ENCODERS: dict = {}


def encoder(model: str | None):
    """One encoder per model path for the whole run (None: the default MiniLM)."""
    from ltlaux.generation.embeddings import SentenceTransformerEncoder

    if model not in _ENCODERS:
        _ENCODERS[model] = SentenceTransformerEncoder(model=model, threads=1)
    return _ENCODERS[model]


def make_context(name: str, house: House, seed: int, explore_steps: int, model: str | None = None):
    """(context object, catalogue its semantic part reads)."""
    enc = encoder(model)
    nozone_src = "masked" if house.nozone_kind == "masked" else "descriptions"
    if name == "names":
        return SemanticContext("names", enc), house.natural
    if name == "descriptions":
        return SemanticContext("descriptions", enc), house.natural
    if name == "masked":
        return SemanticContext("masked", enc), house.natural
    if name == "descriptions-nozone":
        return SemanticContext(nozone_src, enc), house.nozone
    exp = ExperienceContext(house.env, explore_steps=explore_steps, seed=seed)
    if name == "experience":
        return exp, house.natural
    if name == "hybrid":
        return HybridContext(SemanticContext("descriptions", enc), exp), house.natural
    if name == "hybrid-nozone":
        return HybridContext(SemanticContext(nozone_src, enc), exp), house.nozone
    raise ValueError(name)


def med_min(xs: list[float]) -> tuple[float, float]:
    a = np.asarray([x for x in xs if not math.isnan(x)], dtype=float)
    if a.size == 0:
        return float("nan"), float("nan")
    return float(np.median(a)), float(a.min())


def welch_greater(a: list[float], b: list[float]) -> float:
    """One-sided Welch p-value, ``mean a > mean b`` (the project's test, :func:`ltlaux.experiments.stats.welch`)."""
    return welch(np.asarray(a, float), np.asarray(b, float), alternative="greater").p


def run(args) -> dict:
    houses = load_houses(args.houses.split(",") if args.houses else None)
    seeds = list(range(args.seeds))
    claim_seeds = list(range(args.claim_seeds))
    # 1,000-step episodes: the learner gets the unwrapped house (no 500-step TimeLimit, which the learner
    # honours); the exploration of the experience context goes through house.env's step, as measured
    cfg = dict(alpha=0.5, gamma=0.95, epsilon=0.1, horizon=1000)
    rows, t0 = [], time.perf_counter()
    for house in houses:
        tasks = zone_tasks(house)
        six = sequence_formula(tasks["six"])
        baseline = []
        for s in claim_seeds:
            aux = ltlaux.random_sequential_tasks(house.natural, length=len(tasks["six"]), n=args.n, seed=s)
            r = ltlaux.train(house.env.unwrapped, six, aux, behaviour="epsilon-greedy",
                             config=ltlaux.TrainConfig(steps=args.steps, eval_interval=args.steps, seed=s, **cfg))
            baseline.append(float(np.mean(r.final_success[1:])))
            target_baseline = r.final_success[0]
        for cname in args.contexts.split(","):
            ari, sil, fid = [], [], {z: [] for z in tasks}
            ours, target_ok, explore_used = [], [], 0
            for s in seeds:
                ctx, cat = make_context(cname, house, s, args.explore_steps, args.model)
                cl = cluster_objects(cat, context=ctx, seed=s)
                ari.append(cl.ari)
                sil.append(cl.silhouette)
                for z, names in tasks.items():
                    aux = ltlaux.generate_auxiliary_tasks(sequence_formula(names), cat, n=args.n, seed=s, clusters=cl)
                    fid[z].append(zone_fidelity(aux, cat))
                if s in claim_seeds:
                    aux = ltlaux.generate_auxiliary_tasks(six, cat, n=args.n, seed=s, clusters=cl)
                    used = getattr(ctx, "steps_used", 0)
                    explore_used = used
                    r = ltlaux.train(house.env.unwrapped, six, aux, behaviour="epsilon-greedy",
                                     config=ltlaux.TrainConfig(steps=args.steps - used, eval_interval=args.steps,
                                                               seed=s, **cfg))
                    ours.append(float(np.mean(r.final_success[1:])))
                    target_ok.append(bool(r.final_success[0]))
            p = welch_greater(ours, baseline)
            row = {
                "house": house.name, "context": cname, "zones": house.zones,
                "ari_median": med_min(ari)[0], "ari_min": med_min(ari)[1],
                "silhouette_median": med_min(sil)[0], "silhouette_min": med_min(sil)[1],
                "fidelity": {z: {"median": med_min(v)[0], "min": med_min(v)[1]} for z, v in fid.items()},
                "claim_c": {"ours": float(np.mean(ours)), "random_sequential": float(np.mean(baseline)),
                            "p": p, "holds": bool(p < 0.05), "ours_per_seed": ours,
                            "random_sequential_per_seed": baseline,
                            "target_learned": f"{sum(target_ok)}/{len(target_ok)}",
                            "target_learned_random_sequential_run": bool(target_baseline),
                            "explore_steps": explore_used},
            }
            rows.append(row)
            if not (args.json or args.markdown):
                print_row(row, tasks)
                sys.stdout.flush()
    return {"settings": {"seeds": seeds, "claim_seeds": claim_seeds, "steps": args.steps, "n": args.n,
                         "model": args.model or "all-MiniLM-L6-v2",
                         "explore_steps": args.explore_steps, "hybrid_weight": ltlaux.generation.context.HYBRID_WEIGHT, **cfg},
            "rows": rows, "seconds": time.perf_counter() - t0}


def fmt(x: float) -> str:
    return "  nan" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


def print_row(row: dict, tasks: dict) -> None:
    fid = " ".join(f"{z[:8]}={fmt(v['median'])}/{fmt(v['min'])}" for z, v in row["fidelity"].items())
    c = row["claim_c"]
    print(f"{row['house']:8s} {row['context']:20s} ARI {fmt(row['ari_median'])}/{fmt(row['ari_min'])} "
          f"sil {fmt(row['silhouette_median'])} | fidelity med/min {fid} | (c) {c['ours']:.2f} vs "
          f"{c['random_sequential']:.2f} p={c['p']:.2g} {'HOLDS' if c['holds'] else 'no'} target {c['target_learned']}")


def markdown(result: dict) -> str:
    """The benchmark as Markdown tables: clusters and claim (c), then zone fidelity per zone task."""
    lines = ["| house | context | ARI median (min) | silhouette median | zone fidelity: worst zone task, median "
             "(min) | 6-step task | claim (c): TaskExplore vs random sequential, p | holds |",
             "|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        zone = {k: v for k, v in r["fidelity"].items() if k != "six"}
        worst = min(zone, key=lambda k: (zone[k]["median"], zone[k]["min"]))
        c = r["claim_c"]
        lines.append(
            f"| {r['house']} | {r['context']} | {fmt(r['ari_median'])} ({fmt(r['ari_min'])}) | "
            f"{fmt(r['silhouette_median'])} | {fmt(zone[worst]['median'])} ({fmt(zone[worst]['min'])}, {worst}) | "
            f"{fmt(r['fidelity']['six']['median'])} ({fmt(r['fidelity']['six']['min'])}) | "
            f"{c['ours']:.2f} vs {c['random_sequential']:.2f}, p = {c['p']:.2g} | "
            f"{'**yes**' if c['holds'] else 'no'} |")
    lines += ["", "| house | context | " + "zone fidelity per zone task, median (min) |", "|---|---|---|"]
    for r in result["rows"]:
        per = ", ".join(f"{z} {fmt(v['median'])} ({fmt(v['min'])})" for z, v in r["fidelity"].items() if z != "six")
        lines.append(f"| {r['house']} | {r['context']} | {per} |")
    return "\n".join(lines)


def plot(result: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result["rows"]
    houses = list(dict.fromkeys(r["house"] for r in rows))
    contexts = list(dict.fromkeys(r["context"] for r in rows))
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.2))
    width = 0.8 / len(contexts)
    for j, c in enumerate(contexts):
        get = {r["house"]: r for r in rows if r["context"] == c}
        xs = np.arange(len(houses)) + j * width
        ari = [get[h]["ari_median"] if h in get else np.nan for h in houses]
        fid = [min(v["median"] for k, v in get[h]["fidelity"].items() if k != "six") if h in get else np.nan
               for h in houses]
        ours = [get[h]["claim_c"]["ours"] - get[h]["claim_c"]["random_sequential"] if h in get else np.nan
                for h in houses]
        for ax, ys in zip(axes, (ari, fid, ours)):
            ax.bar(xs, [0 if y is None else y for y in ys], width, label=c)
    titles = ("ARI vs zones (median, seeds 0-9)", "zone fidelity: worst zone task (median over seeds)",
              "claim (c): aux success, TaskExplore - random sequential")
    for ax, t in zip(axes, titles):
        ax.set_xticks(np.arange(len(houses)) + 0.4 - width / 2)
        ax.set_xticklabels(houses)
        ax.set_title(t, fontsize=10)
        ax.axhline(0, color="black", lw=0.5)
    axes[1].axhline(0.9, color="grey", ls="--", lw=0.8)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(contexts), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="2 seeds, 2 claim seeds, 60,000 steps, 2 houses")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--markdown", action="store_true", help="print Markdown tables (as in docs/context.md)")
    ap.add_argument("--from-json", metavar="FILE", help="render a saved --json result instead of running")
    ap.add_argument("--plot", default=None, help="write the figure (PNG)")
    ap.add_argument("--houses", default=None, help="comma-separated: builtin and suite folder names")
    ap.add_argument("--contexts", default=",".join(CONTEXTS))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--claim-seeds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=400_000)
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--explore-steps", type=int, default=ltlaux.generation.context.DEFAULT_EXPLORE_STEPS)
    ap.add_argument("--model", default=None, metavar="PATH",
                    help="a sentence-transformers model folder for the semantic contexts (default all-MiniLM-L6-v2)")
    args = ap.parse_args(argv)
    if args.fast:
        args.seeds, args.claim_seeds, args.steps = 2, 2, 60_000
        args.houses = args.houses or "builtin,annex"
    if args.from_json:
        result = json.loads(Path(args.from_json).read_text(encoding="utf-8"))
    else:
        import torch

        torch.set_num_threads(1)
        result = run(args)
    if args.plot:
        plot(result, args.plot)
    if args.json:
        print(jsonio.dumps(result, indent=1))
    elif args.markdown:
        print(markdown(result))
    else:
        print(f"total {result['seconds']:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
