"""Benchmark: MiniLM load time and the cost of generating the food task's 20 auxiliary tasks.

Measured in one run, in a fresh temporary embedding cache, every row with a ratio to
a comparison measured in the same run:

- import of sentence-transformers/torch and the model load (once per process, cold),
  each as a multiple of one warm generation of 20 tasks;
- encoding the 44 catalogue descriptions with the model (cache empty) vs reading them
  back from the checksummed cache (warm), medians over repeats, and their ratio;
- ``generate_auxiliary_tasks(food, house, n=20)`` with a warm model and cache: every
  repeat times one call split into its two parts, the template build (descriptions,
  embeddings from the cache, k-means) and the eq. (5) selection on that template, so
  that the parts add up to the call (their shares are medians of the per-repeat
  shares); the same call through the public one-line API is timed beside it, and the
  random-swap baseline as the comparison.

``--encoder hashing`` replaces MiniLM by the bag-of-words test encoder (no import or
load rows; for a quick smoke run). Prints a table; ``--json`` prints the numbers as
JSON instead.

    .venv/bin/python benchmarks/generate.py [--repeats 15] [--encoder minilm|hashing] [--json]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any
from ltlaux.jsonio import dumps as strict_dumps  # noqa: E402  (strict JSON: non-finite -> null)

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

FOOD = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"
N_TASKS = 20


def _median(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def _check_tasks(tasks: list[Any], what: str) -> None:
    if len(tasks) != N_TASKS or len({str(t) for t in tasks}) != N_TASKS:
        raise RuntimeError(f"expected {N_TASKS} distinct tasks from {what}, got {len({str(t) for t in tasks})}")


def measure(repeats: int, threads: int, encoder: str) -> dict[str, Any]:
    """Run every measurement once and return the report (seconds, ratios, shares)."""
    import automata
    import homegrid
    from ltlaux.generation.descriptions import describe
    from ltlaux.generation.embeddings import EmbeddingCache, HashingEncoder, SentenceTransformerEncoder
    from ltlaux.generation.generate import generate_auxiliary_tasks
    from ltlaux.generation.baselines import random_swap_tasks
    from ltlaux.generation.template import TaskTemplate

    house = homegrid.make().unwrapped.catalogue
    texts = list(describe(house))
    target = automata.parse(FOOD)
    seconds: dict[str, float] = {}

    with tempfile.TemporaryDirectory() as tmp:
        if encoder == "minilm":
            t0 = time.perf_counter()
            import sentence_transformers  # noqa: F401
            import torch

            torch.set_num_threads(threads)
            seconds["import"] = time.perf_counter() - t0
            enc: Any = SentenceTransformerEncoder(cache=tmp, threads=threads)
            t0 = time.perf_counter()
            enc.load()
            seconds["model_load"] = time.perf_counter() - t0
            nocache: Any = SentenceTransformerEncoder(cache=False)
            warm: Any = SentenceTransformerEncoder(cache=EmbeddingCache(tmp))
        else:
            enc = HashingEncoder(cache=tmp)
            nocache = HashingEncoder(cache=False)
            warm = HashingEncoder(cache=EmbeddingCache(tmp))

        seconds["encode_uncached"], _ = _median(lambda: nocache.encode(texts), repeats)
        enc.encode(texts)  # fill the cache
        seconds["encode_cached"], _ = _median(lambda: warm.encode(texts), repeats)

        _check_tasks(generate_auxiliary_tasks(target, house, n=N_TASKS, encoder=enc), "a warm-up call")
        totals, template_shares, api_times = [], [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            template = TaskTemplate.from_formula(target, house, enc)
            t1 = time.perf_counter()
            tasks = generate_auxiliary_tasks(target, house, n=N_TASKS, template=template)
            t2 = time.perf_counter()
            _check_tasks(tasks, "the split call")
            totals.append(t2 - t0)
            template_shares.append((t1 - t0) / (t2 - t0))
            t3 = time.perf_counter()
            api = generate_auxiliary_tasks(target, house, n=N_TASKS, encoder=enc)
            api_times.append(time.perf_counter() - t3)
            if [str(t) for t in api] != [str(t) for t in tasks]:
                raise RuntimeError("expected the one-line API and the split call to give the same tasks, got others")
        seconds["generate"] = statistics.median(totals)
        seconds["generate_api"] = statistics.median(api_times)
        template_share = statistics.median(template_shares)
        seconds["template"] = template_share * seconds["generate"]
        seconds["select"] = (1.0 - template_share) * seconds["generate"]
        seconds["random_swap"], swaps = _median(lambda: random_swap_tasks(target, house, N_TASKS, 0), repeats)
        _check_tasks(swaps, "the random-swap baseline")

    ratios = {
        "encode_uncached_over_cached": seconds["encode_uncached"] / seconds["encode_cached"],
        "api_over_split_generate": seconds["generate_api"] / seconds["generate"],
        "generate_over_random_swap": seconds["generate"] / seconds["random_swap"],
    }
    if encoder == "minilm":
        ratios["import_over_generate"] = seconds["import"] / seconds["generate"]
        ratios["model_load_over_generate"] = seconds["model_load"] / seconds["generate"]
        ratios["import_and_load_over_generate"] = (seconds["import"] + seconds["model_load"]) / seconds["generate"]
    return {
        "repeats": repeats,
        "threads": threads,
        "encoder": encoder,
        "n_objects": len(texts),
        "n_tasks": N_TASKS,
        "seconds": seconds,
        "shares_of_generate": {"template": template_share, "select": 1.0 - template_share},
        "ratios": ratios,
    }


def _table(r: dict[str, Any]) -> list[tuple[str, float, str]]:
    s, q, sh = r["seconds"], r["ratios"], r["shares_of_generate"]
    n = r["n_objects"]
    rows = []
    if "import" in s:
        rows += [
            ("import sentence-transformers + torch (cold, once)", s["import"],
             f"{q['import_over_generate']:.0f}x a warm generation"),
            ("load all-MiniLM-L6-v2 (cold, once)", s["model_load"],
             f"{q['model_load_over_generate']:.1f}x a warm generation"),
        ]
    rows += [
        (f"encode {n} descriptions, no cache (median)", s["encode_uncached"],
         f"{q['encode_uncached_over_cached']:.0f}x the cache read"),
        (f"read {n} embeddings from the cache (median)", s["encode_cached"],
         f"1/{q['encode_uncached_over_cached']:.0f} of encoding"),
        ("generate 20 tasks, warm model+cache (median)", s["generate"],
         f"{q['generate_over_random_swap']:.1f}x random swap"),
        ("  of which: template (cache + k-means)", s["template"], f"{sh['template']:.0%} of the call"),
        ("  of which: eq. (5) selection", s["select"], f"{sh['select']:.0%} of the call"),
        ("  same call, one-line API (median)", s["generate_api"],
         f"{q['api_over_split_generate']:.2f}x the split call"),
        ("random-swap baseline, 20 tasks (median)", s["random_swap"],
         f"1/{q['generate_over_random_swap']:.1f} of generation"),
    ]
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    ap.add_argument("--encoder", choices=["minilm", "hashing"], default="minilm")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error(f"expected --repeats >= 1, got {args.repeats}")
    r = measure(args.repeats, args.threads, args.encoder)
    if args.json:
        sys.stdout.write(strict_dumps(r, indent=2))
        print()
        return 0
    print(f"generation benchmark ({args.repeats} repeats, {args.threads} torch thread(s), {args.encoder}, "
          f"{r['n_objects']} objects, food task, n={N_TASKS})")
    print(f"{'measurement':<54}{'seconds':>10}  ratio (same run)")
    for label, secs, ratio in _table(r):
        print(f"{label:<54}{secs:>10.4f}  {ratio}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
