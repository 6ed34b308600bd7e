"""``ltlaux experiment worlds``: the paper's experiment on every world the project runs, one table.

The worlds and their settings are :mod:`ltlaux.experiments.worlds`'. Each world's result
is written as soon as it is done (``worlds.json``, ``worlds.md`` in ``--out``), so an
interrupted run keeps the worlds it finished.

>>> import argparse
>>> sub = argparse.ArgumentParser().add_subparsers()
>>> add_worlds_parser(sub)
>>> sub.choices["worlds"].parse_args(["--worlds", "house,taxi"]).worlds
'house,taxi'
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ltlaux.commands._io import check_output_dir, print_json, quiet_libraries

__all__ = ["add_worlds_parser"]


def _names(text: str | None) -> list[str]:
    """The worlds asked for, checked against :data:`~ltlaux.experiments.worlds.WORLDS`.

    >>> _names("house, taxi")
    ['house', 'taxi']
    >>> _names("moon")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected worlds among house, annex, flat, school, office, craft, frozenlake, frozenlake-slippery, cliffwalking, taxi, doorkey, got 'moon' at --worlds
    """
    from ltlaux.errors import ConfigError
    from ltlaux.experiments.worlds import WORLDS

    if text is None:
        return list(WORLDS)
    names = [t.strip() for t in text.split(",") if t.strip()]
    for n in names:
        if n not in WORLDS:
            raise ConfigError(f"expected worlds among {', '.join(WORLDS)}, got {n!r} at --worlds")
    return names


def _summary(r: Any) -> dict[str, Any]:
    from ltlaux.experiments.claims import check_claims
    from ltlaux.experiments.report import finite_json

    out: dict[str, Any] = {"world": r.name, "config": r.config.to_dict(), "skipped": r.skipped,
                           "seconds": round(r.seconds, 1), "warnings": r.warnings}
    if r.results is not None:
        by = r.results.by_condition()
        out["claims"] = [{"key": c.key, "verdict": c.verdict,
                          "tests": [{"metric": t.metric, "verdict": t.verdict, "ours": t.mean_a, "other": t.mean_b,
                                     "p": t.p} for t in c.tests]} for c in check_claims(by)]
        out["target_learned"] = [bool(x.target_success[-1] > 0) for x in by.get("ours", [])]
        out["never_satisfied"] = {c: sum(1 for x in runs if x.accepted_episodes == 0) for c, runs in by.items()}
        out["aux_tasks"] = {str(s): v for s, v in r.results.aux_sets.items()}
    return finite_json(out)


def _run_worlds(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ltlaux._atomic import atomic_write
    from ltlaux.experiments.worlds import run_worlds, worlds_markdown

    from ltlaux._check import check_int

    names = _names(args.worlds)
    check_int("--seeds", args.seeds, 1)
    check_int("--jobs", args.jobs, 1)
    out = check_output_dir(args.out, "--out")
    if args.craft_map is not None and not Path(args.craft_map).is_file():
        from ltlaux.errors import ConfigError

        raise ConfigError(f"expected --craft-map a reward_machines Craft map file, got {args.craft_map!r} (no such file)")
    if args.no_progress or args.json:
        quiet_libraries()
    done: list[Any] = []

    def report(r: Any) -> None:
        done.append(r)
        atomic_write(out / "worlds.json", json.dumps([_summary(x) for x in done], indent=1))
        atomic_write(out / "worlds.md", worlds_markdown(done) + "\n")
        if not args.json:
            what = f"skipped: {r.skipped}" if r.skipped else f"{r.seconds:.0f} s"
            print(f"  {r.name}: {what}", file=sys.stderr)

    results = run_worlds(names, seeds=args.seeds, craft_map=args.craft_map,
                         backend="serial" if args.serial else "joblib", n_jobs=args.jobs,
                         progress=not args.no_progress, report=report)
    if args.json:
        print_json([_summary(r) for r in results])
        return 0
    print(worlds_markdown(results))
    for r in results:
        for said in r.warnings:
            print(f"{r.name}: {said}")
    print(f"wrote {out / 'worlds.json'}\nwrote {out / 'worlds.md'}")
    return 0


def add_worlds_parser(sub: Any) -> None:
    """Add ``worlds`` under ``ltlaux experiment``.

    >>> sub = argparse.ArgumentParser().add_subparsers()
    >>> add_worlds_parser(sub); sub.choices["worlds"].parse_args([]).seeds
    5
    """
    p = sub.add_parser("worlds", help="the paper's experiment on every world the project runs (one table)")
    p.add_argument("--worlds", default=None, help="comma-separated worlds (default all: house, annex, flat, school, "
                                                    "office, craft, frozenlake, frozenlake-slippery, cliffwalking, "
                                                    "taxi, doorkey)")
    p.add_argument("--seeds", type=int, default=5, help="seeds per world (default 5)")
    p.add_argument("--craft-map", default=None, metavar="PATH",
                   help="reward_machines' Craft map (envs/grids/maps/map_1.txt); without it craft is skipped")
    p.add_argument("--out", default="out/worlds", help="output folder (default out/worlds)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--serial", action="store_true", help="run in this process (no workers)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=_run_worlds)
