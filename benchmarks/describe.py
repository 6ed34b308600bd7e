"""Describer benchmark: do descriptions written by a language model cluster objects by zone?

For the built-in house and every suite house (``homegrid/data/suite/*``), four texts per
object are embedded (all-MiniLM-L6-v2) and clustered as in the paper (k-means, k = number
of zones):

- ``names``: the object names alone;
- ``descriptions``: the hand-written descriptions of the catalogue;
- ``generated``: descriptions written by the describer (default: the local
  SmolLM2-135M-Instruct, greedy) with :data:`ltlaux.generation.describe.DEFAULT_PROMPT`;
- ``generated-where``: the same with :data:`~ltlaux.generation.describe.WHERE_PROMPT`,
  which also asks where the object is found.

Both prompts were fixed (committed in ``ltlaux/generation/describe.py``) before anything was
measured, and were not changed after. Measured, as in ``benchmarks/context.py`` (whose
houses and zone tasks are reused): adjusted Rand index against the zones, seeds 0-9,
median and min; zone fidelity of the swaps of eq. (5) for one 5-step task per zone and the
6-step task (20 tasks, seeds 0-9); and the generation time (a fresh cache directory per run
unless ``--cache-dir`` is given, so the time is the model's).

    python benchmarks/describe.py [--fast] [--json | --markdown] [--houses builtin,annex]
                                  [--describer local|openai --endpoint URL --model NAME] [--cache-dir DIR]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

sys.path.insert(0, str(Path(__file__).resolve().parent))

import context as ctxbench  # noqa: E402  (benchmarks/context.py: the houses and the zone tasks)

import ltlaux  # noqa: E402
from ltlaux import jsonio  # noqa: E402
from ltlaux.generation.baselines import sequence_formula  # noqa: E402
from ltlaux.generation.clustering import cluster_objects  # noqa: E402
from ltlaux.generation.context import SemanticContext, zone_fidelity  # noqa: E402
from ltlaux.generation.describe import (  # noqa: E402
    DEFAULT_PROMPT,
    WHERE_PROMPT,
    describe_objects,
    replace_descriptions,
    resolve_describer,
)

SOURCES = ("names", "descriptions", "generated", "generated-where")
PROMPT_OF = {"generated": DEFAULT_PROMPT, "generated-where": WHERE_PROMPT}


def measure(cat: list, source: str, house, seeds: list[int], n: int) -> dict:
    """ARI and zone fidelity of one text source over the seeds."""
    enc = ctxbench.encoder(None)
    ctx = SemanticContext("names" if source == "names" else "descriptions", enc)
    tasks = ctxbench.zone_tasks(house)
    ari, fid = [], {z: [] for z in tasks}
    for s in seeds:
        cl = cluster_objects(cat, context=ctx, seed=s)
        ari.append(cl.ari)
        for z, names in tasks.items():
            aux = ltlaux.generate_auxiliary_tasks(sequence_formula(names), cat, n=n, seed=s, clusters=cl)
            fid[z].append(zone_fidelity(aux, cat))
    med, low = ctxbench.med_min(ari)
    return {"ari_median": med, "ari_min": low,
            "fidelity": {z: dict(zip(("median", "min"), ctxbench.med_min(v))) for z, v in fid.items()}}


def run(args) -> dict:
    houses = ctxbench.load_houses(args.houses.split(",") if args.houses else None)
    seeds = list(range(args.seeds))
    describer = resolve_describer(args.describer, endpoint=args.endpoint, model=args.model,
                                  **({"threads": 1} if args.describer == "local" else {}))
    cache_dir = args.cache_dir or tempfile.mkdtemp(prefix="ltlaux-describe-bench-")
    rows, t0 = [], time.perf_counter()
    for house in houses:
        for source in args.sources.split(","):
            cat, seconds, texts, hits = house.natural, None, None, None
            if source in PROMPT_OF:
                # one cache folder per house: objects of the same name in two houses (bed, sink) are
                # generated in each, so that each house's time is its own
                report = describe_objects(house.natural, describer=describer, prompt=PROMPT_OF[source],
                                          cache=os.path.join(cache_dir, house.name))
                cat = replace_descriptions(list(house.natural), report.descriptions)
                seconds, texts = report.seconds, dict(zip((o.name for o in cat), report.descriptions))
                hits = report.cache_hits
            row = {"house": house.name, "source": source, "objects": len(cat), "generation_seconds": seconds,
                   "cache_hits": hits,
                   **measure(cat, source, house, seeds, args.n), "descriptions": texts}
            rows.append(row)
            if not (args.json or args.markdown):
                print_row(row)
                sys.stdout.flush()
    return {"settings": {"seeds": seeds, "n": args.n, "describer": describer.model_id,
                         "prompts": {"generated": DEFAULT_PROMPT, "generated-where": WHERE_PROMPT},
                         "encoder": "all-MiniLM-L6-v2"},
            "rows": rows, "seconds": time.perf_counter() - t0}


def worst_zone(row: dict) -> tuple[str, dict]:
    zone = {k: v for k, v in row["fidelity"].items() if k != "six"}
    name = min(zone, key=lambda k: (zone[k]["median"], zone[k]["min"]))
    return name, zone[name]


def print_row(row: dict) -> None:
    f = ctxbench.fmt
    name, w = worst_zone(row)
    six = row["fidelity"]["six"]
    gen = "" if row["generation_seconds"] is None else f" | generated in {row['generation_seconds']:.1f} s"
    print(f"{row['house']:8s} {row['source']:16s} ARI {f(row['ari_median'])} ({f(row['ari_min'])}) | worst zone "
          f"task {f(w['median'])} ({f(w['min'])}, {name}) | 6-step {f(six['median'])} ({f(six['min'])}){gen}")


def markdown(result: dict) -> str:
    f = ctxbench.fmt
    lines = ["| house | text | ARI median (min) | zone fidelity: worst zone task, median (min) | 6-step task | "
             "generation |", "|---|---|---|---|---|---|"]
    for r in result["rows"]:
        name, w = worst_zone(r)
        six = r["fidelity"]["six"]
        gen = "" if r["generation_seconds"] is None else f"{r['generation_seconds']:.0f} s ({r['objects']} objects)"
        if r.get("cache_hits"):
            gen += f", {r['cache_hits']} from the cache"
        lines.append(f"| {r['house']} | {r['source']} | {f(r['ari_median'])} ({f(r['ari_min'])}) | "
                     f"{f(w['median'])} ({f(w['min'])}, {name}) | {f(six['median'])} ({f(six['min'])}) | {gen} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="the built-in house, 2 seeds")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--markdown", action="store_true", help="print the Markdown table (as in docs/context.md)")
    ap.add_argument("--houses", default=None, help="comma-separated: builtin and suite folder names")
    ap.add_argument("--sources", default=",".join(SOURCES))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--describer", choices=["local", "openai"], default="local")
    ap.add_argument("--endpoint", default=None, help="the OpenAI-compatible server (with --describer openai)")
    ap.add_argument("--model", default=None, help="a .gguf file (local) or the server's model name (openai)")
    ap.add_argument("--cache-dir", default=None, help="description cache (default: a fresh temporary directory)")
    args = ap.parse_args(argv)
    if args.fast:
        args.seeds = 2
        args.houses = args.houses or "builtin"
    import torch

    torch.set_num_threads(1)
    result = run(args)
    if args.json:
        print(jsonio.dumps(result, indent=1))
    elif args.markdown:
        print(markdown(result))
    else:
        print(f"total {result['seconds']:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
