"""``ltlaux generate FORMULA``: auxiliary tasks for one task, by eq. (5) or a baseline.

Also holds the catalogue/encoder options shared with ``ltlaux clusters``.

>>> import argparse
>>> sub = argparse.ArgumentParser(prog="ltlaux").add_subparsers()
>>> register(sub)
>>> args = sub.choices["generate"].parse_args(["F fridge", "--n", "3", "--names-only"])
>>> args.n, args.names_only, args.encoder
(3, True, 'minilm')
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ltlaux._check import check_int
from ltlaux.commands._io import int_at_least, print_json
from ltlaux.errors import ConfigError

__all__ = ["add_catalogue_args", "load_catalogue", "make_context", "make_encoder", "register", "run"]

CONTEXT_NAMES = ("descriptions", "names", "masked", "experience", "hybrid")


def add_catalogue_args(p: argparse.ArgumentParser) -> None:
    """Options that choose the objects and the encoder.

    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_catalogue_args(p)
    >>> args = p.parse_args([])
    >>> args.objects, args.encoder, args.k, args.seed, args.no_cache, args.context
    (None, 'minilm', None, 0, False, None)
    """
    p.add_argument("--objects", metavar="PATH",
                   help="objects TOML in HomeGrid's format (default: the default house's catalogue)")
    p.add_argument("--map", metavar="PATH",
                   help="map file of the house (with --objects); the experience and hybrid contexts explore it")
    p.add_argument("--context", choices=list(CONTEXT_NAMES), default=None,
                   help="where object similarity comes from: descriptions (the paper's, default; hybrid with --map), names, masked, "
                        "experience (the agent's own exploration of the house) or hybrid (both); see docs/context.md")
    p.add_argument("--explore-steps", type=int, default=None, metavar="N",
                   help="exploration budget of the experience and hybrid contexts (default 10,000 steps)")
    p.add_argument("--encoder", choices=["minilm", "hashing"], default="minilm",
                   help="minilm: a sentence-transformers model (default all-MiniLM-L6-v2, offline); "
                        "hashing: a bag-of-words test encoder")
    p.add_argument("--model", metavar="PATH_OR_NAME", help="another sentence-transformers model")
    p.add_argument("--threads", type=int_at_least(1), default=None, help="torch threads for the model")
    p.add_argument("--cache-dir", metavar="DIR", help="embedding cache (default $LTLAUX_CACHE or ~/.cache/ltlaux)")
    p.add_argument("--no-cache", action="store_true", help="do not read or write the embedding cache")
    p.add_argument("--k", type=int_at_least(1), default=None, help="number of clusters (default: number of zones)")
    p.add_argument("--seed", type=int_at_least(0), default=0, help="seed of k-means and tie-breaking")
    p.add_argument("--no-progress", action="store_true",
                   help="no model-loading progress on stderr (--json implies it)")


def load_catalogue(path: str | None) -> Sequence[Any]:
    """The default house's catalogue, or the objects of a TOML file (HomeGrid's parser).

    >>> objects = load_catalogue(None)
    >>> len(objects), objects[0].name, objects[0].zone
    (44, 'kitchen_cabinet', 'kitchen')
    >>> load_catalogue("no/such/objects.toml")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a readable objects file, got 'no/such/objects.toml' (No such file or directory)
    """
    import homegrid

    if path is None:
        return homegrid.make().unwrapped.catalogue
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"expected a readable objects file, got {path!r} ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"expected a UTF-8 objects file, got undecodable bytes in {path!r}") from None
    entries, _zones = homegrid.parse_catalogue(text, source=str(path))
    return entries


def load_env(args: argparse.Namespace) -> Any:
    """The house the options name: ``--map`` with ``--objects``, or the built-in house.

    >>> import argparse
    >>> load_env(argparse.Namespace(map=None, objects=None)).unwrapped.world.num_cells
    609
    >>> load_env(argparse.Namespace(map="house.txt", objects=None))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --objects with --map (a map's letters are defined by its objects file), got --map alone
    """
    import homegrid

    if args.map is None and args.objects is None:
        return homegrid.make()
    if args.map is None or args.objects is None:
        given, missing = ("--map", "--objects") if args.map else ("--objects", "--map")
        raise ConfigError(f"expected {missing} with {given} (a map's letters are defined by its objects file), "
                          f"got {given} alone")
    described = getattr(args, "objects_text", None)
    if described is not None:      # generate --describe: the objects as described
        try:
            map_text = Path(args.map).read_text(encoding="utf-8")
        except OSError as exc:
            raise ConfigError(f"expected a readable map file, got {args.map!r} ({exc.strerror})") from None
        return homegrid.load_map(map_text, described, map_source=args.map, objects_source="the described objects")
    return homegrid.make(map_path=args.map, objects_path=args.objects)


def check_context_options(args: argparse.Namespace, source: str | None) -> None:
    """Reject option combinations that cannot work, before any file is read or model loaded.

    >>> import argparse
    >>> check_context_options(argparse.Namespace(context="names", map="m.txt", objects="o.toml"), None)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --map only with --context experience or hybrid (they explore the map; the other contexts read only --objects), got --context names
    """
    name = getattr(args, "context", None)
    if name is None and getattr(args, "map", None) is not None and source in (None, "descriptions"):
        name = args.context = "hybrid"     # as the API with env=: a house to explore means the hybrid context
    if name is not None and source not in (None, "descriptions") and source != name and name != "hybrid":
        raise ConfigError(f"expected either --context {name} or --source {source}, got both")
    if getattr(args, "map", None) is not None and name not in ("experience", "hybrid"):
        got = "no --context" if name is None else f"--context {name}"
        raise ConfigError(f"expected --map only with --context experience or hybrid (they explore the map; the "
                          f"other contexts read only --objects), got {got}")


def make_context(args: argparse.Namespace, source: str | None) -> tuple[Any, Any]:
    """``(context, env)`` for the options: a context name or object for ``generate_auxiliary_tasks``.

    ``--context`` and ``--source``/``--names-only`` both choose texts; the context wins when
    it is given (and must agree with an explicit source). Experience and hybrid need a
    house: the built-in one, or ``--map`` with ``--objects``; hybrid's semantic part
    follows ``--source``.

    >>> import argparse
    >>> ns = argparse.Namespace(context=None, map=None, objects=None, explore_steps=None, seed=0)
    >>> make_context(ns, "names")
    ('names', None)
    """
    from ltlaux.generation.context import resolve_context

    check_context_options(args, source)
    name = args.context
    if name is None:
        return (source or "descriptions"), None
    if name not in ("experience", "hybrid"):
        return name, None
    env = load_env(args)
    steps = args.explore_steps
    kwargs = {} if steps is None else {"explore_steps": steps}
    semantic = None if source in (None, "descriptions") else source
    return resolve_context(name, env=env, seed=args.seed, encoder=make_encoder(args), source=semantic, **kwargs), env


def make_encoder(args: argparse.Namespace) -> Any:
    """The encoder the options ask for.

    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_catalogue_args(p)
    >>> encoder = make_encoder(p.parse_args(["--encoder", "hashing", "--no-cache"]))
    >>> type(encoder).__name__, encoder.model_id, encoder.cache
    ('HashingEncoder', 'hashing-bow-v1-d64', None)
    """
    from ltlaux.commands._io import check_output_dir, progress_enabled, quiet_libraries
    from ltlaux.generation.embeddings import HashingEncoder, SentenceTransformerEncoder

    if args.threads is not None:
        check_int("--threads", args.threads, 1)
    if args.cache_dir is not None and not args.no_cache:
        check_output_dir(args.cache_dir, "--cache-dir")
    if not progress_enabled(args):
        quiet_libraries()
    cache: Any = False if args.no_cache else (args.cache_dir or True)
    if args.encoder == "hashing":
        return HashingEncoder(cache=None if args.no_cache or not args.cache_dir else args.cache_dir)
    return SentenceTransformerEncoder(model=args.model, threads=args.threads, cache=cache)


def register(subparsers: Any) -> None:
    """Add the ``generate`` sub-command.

    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="ltlaux").add_subparsers()
    >>> register(sub)
    >>> args = sub.choices["generate"].parse_args(["F fridge"])
    >>> args.formula, args.n, args.method, args.source, args.func is run
    ('F fridge', 20, 'ucb', 'descriptions', True)
    """
    from ltlaux.generation.ucb import DEFAULT_C

    p = subparsers.add_parser(
        "generate",
        help="generate auxiliary tasks from one LTL task",
        description="Generate N distinct auxiliary tasks for FORMULA by swapping its objects for "
                    "contextually similar ones (eq. 5 of the paper), or by a baseline.",
    )
    p.add_argument("formula", help="the target task, e.g. 'F(kitchen_cabinet & F fridge)'")
    p.add_argument("--n", type=int_at_least(0), default=20, help="number of tasks (default 20)")
    p.add_argument("--c", type=float, default=DEFAULT_C, help=f"exploration weight of eq. (5) (default {DEFAULT_C})")
    p.add_argument("--source", choices=["descriptions", "names", "masked"], default="descriptions",
                   help="texts to embed: the catalogue's descriptions (default), the names, or the descriptions "
                        "with every room word masked (the ablation of docs/generation.md)")
    p.add_argument("--names-only", action="store_true", help="same as --source names")
    p.add_argument("--include-own", action="store_true", help="let a proposition keep its own object")
    p.add_argument("--no-fallback", action="store_true",
                   help="fail instead of borrowing objects from outside a too-small cluster")
    p.add_argument("--method", choices=["ucb", "random-swap", "random-sequential"], default="ucb",
                   help="ucb: eq. (5) (default); random-swap: renamings ignoring embeddings; "
                        "random-sequential: the paper's Baseline 2")
    add_catalogue_args(p)
    from ltlaux.commands.describe import add_describer_args

    d = p.add_argument_group("descriptions written by a language model (--describe)")
    d.add_argument("--describe", action="store_true",
                   help="first let a language model write every object's description (as ltlaux describe; "
                        "--objects may then have none), for the descriptions and hybrid contexts")
    add_describer_args(d, model_flag="--llm")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def _same_zone(tasks: Sequence[Any], catalogue: Sequence[Any]) -> dict[str, Any]:
    """Over every slot of every task: is the object put there in the zone of the one it replaces?

    Every slot counts, also one that drew its own object again (``kept``; only the
    baselines can, UCB excludes the own object by default), so the totals of the methods
    are comparable: ``n`` tasks of ``k`` propositions give ``n * k`` slots each.
    """
    zone = {o.name: o.zone for o in catalogue}
    slots = [(a, b) for t in tasks for a, b in t.renaming]
    same = sum(zone[a] == zone[b] for a, b in slots)
    kept = sum(a == b for a, b in slots)
    return {"count": same, "total": len(slots), "kept": kept,
            "fraction": (same / len(slots)) if slots else None}


def _described(args: argparse.Namespace, source: str | None) -> tuple[Any, Any]:
    """``generate --describe``: the catalogue with the describer's descriptions, and its report.

    With ``--map``, the house the experience part explores is built from the described objects.

    >>> ns = argparse.Namespace(context="names", map=None)
    >>> _described(ns, "descriptions")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --describe with --context descriptions or hybrid (the others read no description), got --context names
    """
    from ltlaux.commands.describe import describe_file

    name = args.context or "descriptions"
    if name not in ("descriptions", "hybrid") or source not in (None, "descriptions"):
        got = f"--context {name}" if name not in ("descriptions", "hybrid") else f"--source {source}"
        raise ConfigError(f"expected --describe with --context descriptions or hybrid (the others read no "
                          f"description), got {got}")
    entries, text, report = describe_file(args)
    args.objects_text = text          # load_env builds --map's house from these objects
    return entries, report


def run(args: argparse.Namespace) -> int:
    """Generate and print the tasks; return the exit code.

    >>> from ltlaux.cli import main
    >>> main(["generate", "F(fridge & F stove)", "--n", "2", "--encoder", "hashing", "--no-cache"])
    target: F(fridge & F stove)
    2 auxiliary tasks (ucb, descriptions, c=0.25, seed=0):
    1. F(seasoning & F kitchen_cabinet)
       swaps: fridge->seasoning, stove->kitchen_cabinet
    2. F(chicken & F kitchen_towel)
       swaps: fridge->chicken, stove->kitchen_towel
    swapped-in objects in the zone of the object they replace: 4/4 (100.0%)
    0
    """
    import automata
    from ltlaux.generation.tasks import format_formula
    from ltlaux.generation.generate import generate_auxiliary_tasks
    from ltlaux.generation.baselines import random_sequential_tasks, random_swap_tasks

    if args.names_only and args.source not in ("descriptions", "names"):
        raise ConfigError(f"expected --names-only or --source, got both (--source {args.source})")
    source = "names" if args.names_only else args.source
    check_context_options(args, source)
    described = None
    if getattr(args, "describe", False):
        catalogue, described = _described(args, source)
    else:
        catalogue = load_catalogue(args.objects)
    target = automata.parse(args.formula, strict=True)
    context, env = make_context(args, source)
    if args.method == "ucb":
        tasks = generate_auxiliary_tasks(
            target, catalogue, n=args.n, c=args.c, seed=args.seed, encoder=make_encoder(args),
            context=context, k=args.k, include_own=args.include_own, fallback=not args.no_fallback,
            env=env,
        )
    elif args.method == "random-swap":
        tasks = random_swap_tasks(target, catalogue, args.n, args.seed)
    else:
        from ltlaux.generation.feasibility import graph_of

        tasks = random_sequential_tasks(catalogue, len(automata.propositions(target)), args.n, args.seed,
                                        exclude=[target], graph=None if env is None else graph_of(env))
    same = _same_zone(tasks, catalogue)
    config = {"formula": format_formula(target), "n": args.n, "c": args.c, "seed": args.seed,
              "method": args.method, "source": source, "context": getattr(context, "context_id", context),
              "explore_steps": getattr(context, "steps_used", 0), "k": args.k, "include_own": args.include_own,
              "fallback": not args.no_fallback, "objects": args.objects or "default house",
              "encoder": args.encoder, "model": args.model,
              "described": None if described is None else {"model": described.model_id, "prompt": described.prompt,
                                                            "generated": described.generated,
                                                            "cache_hits": described.cache_hits}}
    if args.json:
        print_json({"config": config, "tasks": [t.to_dict() for t in tasks], "same_zone": same}, indent=2)
        return 0
    if described is not None:
        print(f"descriptions by {described.model_id}: {described.generated} generated, "
              f"{described.cache_hits} from the cache")
    print(f"target: {format_formula(target)}")
    shown = getattr(context, "context_id", context)
    print(f"{len(tasks)} auxiliary tasks ({args.method}, {shown}, c={args.c}, seed={args.seed}):")
    width = len(str(len(tasks)))
    for i, t in enumerate(tasks, 1):
        print(f"{i:>{width}}. {format_formula(t.formula)}")
        if t.swaps:
            note = f"  [outside cluster: {', '.join(t.outside_cluster)}]" if t.outside_cluster else ""
            print(" " * (width + 2) + "swaps: " + ", ".join(f"{a}->{b}" for a, b in t.swaps) + note)
    if same["total"]:
        kept = f"; {same['kept']} slots drew their own object again" if same["kept"] else ""
        print(f"swapped-in objects in the zone of the object they replace: {same['count']}/{same['total']} "
              f"({same['fraction']:.1%}{kept})")
    return 0
