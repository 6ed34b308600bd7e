"""Benchmark the automata layer: DFA compile time (cold and cached) and progression throughput.

    .venv/bin/python benchmarks/compile.py [--json] [--repeats 7] [--seed 0]

Measures, in one run, medians over ``--repeats`` repetitions:
- cold compile of the paper's 6-step food task, and of 21 such tasks (distinct
  renamings/permutations of catalogue-like object names), caches cleared before each repetition;
- cached lookup of a compiled task: by a text seen before (dict lookup, no parse), by a
  new spelling of it (parse + dict) and by formula;
- progression throughput (letters per second) on random traces, cold memo and warm memo,
  beside ``DFA.step`` and a dense ``table`` lookup of the same letters.
Targets (issue 2): 21 tasks <= 100 ms cold, cached lookup <= 1 ms.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

import automata
from automata.compiler import clear_cache
from automata.translate import translate as _translate
from automata.progression import clear_progression_cache
from ltlaux.jsonio import dumps as strict_dumps  # noqa: E402  (strict JSON: non-finite -> null)

NAMES = (
    "kitchen_cabinet", "cooking_pot", "seasoning", "fridge", "chicken", "stove", "sofa", "bed",
    "bathtub", "sink", "television", "plates", "bottle", "table", "chair", "lamp",
)
FOOD = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"


def sequential(names: list[str]) -> str:
    """``F(n1 & F(n2 & ... F nk))``."""
    text = f"F {names[-1]}"
    for name in reversed(names[:-1]):
        text = f"F({name} & {text})"
    return text


def tasks(count: int, rng: np.random.Generator) -> list[str]:
    """``count`` distinct 6-step tasks, the food task first."""
    out = [automata.parse(FOOD)]
    seen = {str(out[0])}
    while len(out) < count:
        picked = [NAMES[i] for i in rng.choice(len(NAMES), size=6, replace=False)]
        f = automata.parse(sequential(picked))
        if str(f) not in seen:
            seen.add(str(f))
            out.append(f)
    return [str(f) for f in out]


def median_time(fn, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def cold(fn):
    def run():
        clear_cache()
        clear_progression_cache()
        fn()

    return run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--letters", type=int, default=20_000, help="letters for the throughput runs")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    task_list = tasks(21, rng)

    # cold compiles (caches cleared inside the timed function, clearing is negligible)
    food_cold = median_time(cold(lambda: automata.compile_dfa(FOOD)), args.repeats)
    all_cold = median_time(cold(lambda: [automata.compile_dfa(t) for t in task_list]), args.repeats)
    states = [automata.compile_dfa(t).num_states for t in task_list]
    # Spot's share: from_ltlf + translate alone, for the same 21 tasks
    parsed = [automata.parse(t) for t in task_list]
    spot_only = median_time(lambda: [_translate(f, "alive") for f in parsed], args.repeats)
    # the reference route (spot.to_finite on a "high" translation), cold
    reference_cold = median_time(
        cold(lambda: [automata.compile_dfa(t, route="to_finite") for t in task_list]), args.repeats
    )

    # cached lookups
    for t in task_list:
        automata.compile_dfa(t)
    lookups = 2000
    cached_str = median_time(lambda: [automata.compile_dfa(FOOD) for _ in range(lookups)], args.repeats) / lookups
    food_formula = automata.parse(FOOD)
    cached_formula = median_time(
        lambda: [automata.compile_dfa(food_formula) for _ in range(lookups)], args.repeats
    ) / lookups
    all_cached = median_time(lambda: [automata.compile_dfa(t) for t in task_list], args.repeats)
    # a spelling not seen before: parsed, then found under its canonical text
    spellings = iter(FOOD + " " * (i + 1) for i in range(lookups * (args.repeats + 1)))
    cached_new_text = median_time(
        lambda: [automata.compile_dfa(next(spellings)) for _ in range(lookups)], args.repeats
    ) / lookups

    # progression throughput on random episodes: mostly empty letters, sometimes one object
    dfa = automata.compile_dfa(FOOD)
    objects = list(dfa.propositions) + ["sofa", "bed"]
    letters = [
        frozenset() if rng.random() < 0.7 else frozenset({objects[int(rng.integers(len(objects)))]})
        for _ in range(args.letters)
    ]
    episodes = [letters[i : i + 100] for i in range(0, len(letters), 100)]

    def progress_all():
        for episode in episodes:
            automata.progress_trace(food_formula, episode)

    def dfa_all():
        for episode in episodes:
            dfa.run(episode)

    columns = np.array([dfa.letter_index(x) for x in letters])

    def table_all():
        q = 0
        delta = dfa.delta
        for c in columns.tolist():
            q = delta[q, c]

    prog_cold = args.letters / median_time(cold(progress_all), args.repeats)
    progress_all()
    prog_warm = args.letters / median_time(progress_all, args.repeats)
    automata.compile_dfa(FOOD)
    dfa_rate = args.letters / median_time(dfa_all, args.repeats)
    table_rate = args.letters / median_time(table_all, args.repeats)

    result = {
        "repeats": args.repeats,
        "seed": args.seed,
        "food_task_states": dfa.num_states,
        "tasks": len(task_list),
        "task_states": sorted(set(states)),
        "food_cold_ms": food_cold * 1e3,
        "tasks21_cold_ms": all_cold * 1e3,
        "tasks21_cold_target_ms": 100.0,
        "tasks21_cold_met": all_cold * 1e3 <= 100.0,
        "tasks21_spot_translate_ms": spot_only * 1e3,
        "spot_share_of_cold": spot_only / all_cold,
        "tasks21_cold_to_finite_route_ms": reference_cold * 1e3,
        "to_finite_route_over_default_ratio": reference_cold / all_cold,
        "cached_lookup_string_us": cached_str * 1e6,
        "cached_lookup_formula_us": cached_formula * 1e6,
        "cached_lookup_new_spelling_us": cached_new_text * 1e6,
        "new_spelling_over_seen_text_ratio": cached_new_text / cached_str,
        "formula_over_seen_text_ratio": cached_formula / cached_str,
        "food_cold_over_cached_ratio": food_cold / cached_str,
        "tasks21_cold_over_21_food_cold_ratio": all_cold / (len(task_list) * food_cold),
        "tasks21_cached_ms": all_cached * 1e3,
        "cached_target_ms": 1.0,
        "cached_met": all_cached * 1e3 <= 1.0,
        "cold_over_cached_ratio": all_cold / all_cached,
        "progression_letters_per_s_cold_memo": prog_cold,
        "progression_letters_per_s_warm_memo": prog_warm,
        "dfa_step_letters_per_s": dfa_rate,
        "dense_table_letters_per_s": table_rate,
        "dfa_step_over_progression_warm_ratio": dfa_rate / prog_warm,
        "progression_warm_over_cold_memo_ratio": prog_warm / prog_cold,
        "progression_cold_memo_over_dfa_step_ratio": prog_cold / dfa_rate,
        "dense_table_over_dfa_step_ratio": table_rate / dfa_rate,
    }
    if args.json:
        print(strict_dumps(result, indent=2))
        return 0
    rows = [
        ("food task, cold compile", f"{result['food_cold_ms']:.2f} ms",
         f"{dfa.num_states} states; {result['food_cold_over_cached_ratio']:,.0f}x a cached lookup"),
        ("21 tasks, cold compile", f"{result['tasks21_cold_ms']:.1f} ms",
         f"target <= 100 ms: {'met' if result['tasks21_cold_met'] else 'MISSED'}; "
         f"{result['tasks21_cold_over_21_food_cold_ratio']:.2f}x 21 food-task compiles"),
        ("  of which Spot translate", f"{result['tasks21_spot_translate_ms']:.1f} ms",
         f"{100 * result['spot_share_of_cold']:.0f}% of the cold compile"),
        ("21 tasks, cold, to_finite route", f"{result['tasks21_cold_to_finite_route_ms']:.1f} ms",
         f"{result['to_finite_route_over_default_ratio']:.1f}x the default route"),
        ("21 tasks, cached", f"{result['tasks21_cached_ms']:.3f} ms",
         f"target <= 1 ms: {'met' if result['cached_met'] else 'MISSED'}; cold/cached = "
         f"{result['cold_over_cached_ratio']:.0f}x"),
        ("cached lookup, text seen before", f"{result['cached_lookup_string_us']:.1f} us",
         f"dict lookup, no parse: 1/{result['food_cold_over_cached_ratio']:,.0f} of a cold compile"),
        ("cached lookup, new spelling", f"{result['cached_lookup_new_spelling_us']:.1f} us",
         f"parse + dict: {result['new_spelling_over_seen_text_ratio']:.1f}x a text seen before"),
        ("cached lookup, spot.formula", f"{result['cached_lookup_formula_us']:.1f} us",
         f"str(formula) + dict: {result['formula_over_seen_text_ratio']:.1f}x a text seen before"),
        ("progression, cold memo", f"{prog_cold:,.0f} letters/s",
         f"{result['progression_cold_memo_over_dfa_step_ratio']:.2f}x DFA.step"),
        ("progression, warm memo", f"{prog_warm:,.0f} letters/s",
         f"{result['progression_warm_over_cold_memo_ratio']:.1f}x the cold memo"),
        ("DFA.step", f"{dfa_rate:,.0f} letters/s",
         f"{result['dfa_step_over_progression_warm_ratio']:.2f}x warm progression"),
        ("dense table lookup", f"{table_rate:,.0f} letters/s",
         f"{result['dense_table_over_dfa_step_ratio']:.1f}x DFA.step"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"automata benchmark (median of {args.repeats}, seed {args.seed})")
    for name, value, note in rows:
        print(f"  {name:<{width}}  {value:>22}  {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
