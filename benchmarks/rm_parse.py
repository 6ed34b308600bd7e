"""Reward-machine files: parse time against the number of states (``automata.parse_reward_machine``).

A chain machine of ``N`` states (state ``i`` waits on ``!a`` and moves on ``a``; ``N`` is
terminal), two transitions per state, is written out and parsed; the table is the median
of ``--repeats`` parses. Parsing is linear in the file: the time per state stays flat.

    python benchmarks/rm_parse.py [--states 2000,20000,200000] [--repeats 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from automata import parse_reward_machine


def chain(n: int) -> str:
    lines = ["0 # initial state", f"[{n}] # terminal state"]
    for i in range(n):
        lines.append(f"({i},{i},'!a',ConstantRewardFunction(0))")
        lines.append(f"({i},{i + 1},'a',ConstantRewardFunction({1 if i == n - 1 else 0}))")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--states", default="2000,20000,200000")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    rows = []
    for n in (int(x) for x in args.states.split(",")):
        text = chain(n)
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            rm = parse_reward_machine(text, source=f"chain{n}.txt")
            times.append(time.perf_counter() - t0)
        assert rm.num_states == n + 1
        median = statistics.median(times)
        rows.append({"states": n, "lines": 2 * n + 2, "seconds": median, "us_per_state": 1e6 * median / n})
    out = {"repeats": args.repeats, "rows": rows}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{'states':>8} {'lines':>8} {'seconds (median)':>17} {'us per state':>13}")
        for r in rows:
            print(f"{r['states']:>8,} {r['lines']:>8,} {r['seconds']:>17.3f} {r['us_per_state']:>13.1f}")
    return out


if __name__ == "__main__":
    main()
