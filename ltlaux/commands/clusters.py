"""``ltlaux clusters``: k-means clusters of the objects, names vs descriptions, scored against the zones.

``--masked`` adds the ablation in which every room word of the descriptions is masked
(:func:`ltlaux.generation.descriptions.mask_zones`); ``--seeds N`` also reports the adjusted Rand
index over the k-means seeds ``seed .. seed+N-1`` (median and minimum).

>>> import argparse
>>> sub = argparse.ArgumentParser(prog="ltlaux").add_subparsers()
>>> register(sub)
>>> args = sub.choices["clusters"].parse_args(["--plot", "c.png", "--pair", "sofa", "bed"])
>>> args.plot, args.pair
('c.png', ['sofa', 'bed'])
"""

from __future__ import annotations

import argparse
import math
import statistics
from typing import Any

from ltlaux.commands._io import check_output_file, print_json
from ltlaux.commands.generate import (
    add_catalogue_args,
    check_context_options,
    load_catalogue,
    load_env,
    make_encoder,
)
from ltlaux.errors import ConfigError

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add the ``clusters`` sub-command.

    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="ltlaux").add_subparsers()
    >>> register(sub)
    >>> args = sub.choices["clusters"].parse_args(["--encoder", "hashing", "--k", "3"])
    >>> args.encoder, args.k, args.seed, args.pair, args.masked, args.seeds, args.func is run
    ('hashing', 3, 0, None, False, 1, True)
    """
    p = subparsers.add_parser(
        "clusters",
        help="cluster object embeddings (names vs descriptions) and score them against the zones",
        description="Embed every object by its name and by its description, cluster with k-means "
                    "(k = number of zones by default), report the adjusted Rand index and silhouette "
                    "against the true zones, and optionally plot the projections side by side.",
    )
    add_catalogue_args(p)
    p.add_argument("--masked", action="store_true",
                   help="also cluster the descriptions with every room word (zone names and synonyms) "
                        "replaced by 'room': how much of the ARI comes from descriptions naming their room")
    p.add_argument("--seeds", type=int, default=1, metavar="N",
                   help="also report the ARI over the k-means seeds SEED..SEED+N-1 (median, min); default 1")
    p.add_argument("--plot", metavar="PNG",
                   help="write the PCA figure (names | descriptions [| masked]) here (.png, .pdf or .svg)")
    p.add_argument("--pair", nargs=2, metavar=("A", "B"), default=None,
                   help="report the cosine distance of two objects (default: kitchen_cabinet bathroom_cabinet "
                        "when both exist)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def _num(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:.3f}"


def run(args: argparse.Namespace) -> int:
    """Cluster, print the scores and clusters, optionally plot; return the exit code.

    >>> import contextlib, io, json
    >>> from ltlaux.cli import main
    >>> out = io.StringIO()
    >>> with contextlib.redirect_stdout(out):
    ...     code = main(["clusters", "--encoder", "hashing", "--no-cache", "--json"])
    >>> report = json.loads(out.getvalue())
    >>> code, report["descriptions"]["k"], report["distance"]["pair"], report["masked"]
    (0, 4, ['kitchen_cabinet', 'bathroom_cabinet'], None)
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err):
    ...     code = main(["clusters", "--encoder", "hashing", "--no-cache", "--pair", "sofa", "nope"])
    >>> code
    2
    >>> print(err.getvalue().strip())
    ltlaux clusters: error: expected --pair objects of the catalogue, got 'nope'
    """
    from ltlaux.generation.clustering import cluster_objects, plot_clusters

    if args.seeds < 1:
        raise ConfigError(f"expected --seeds >= 1, got {args.seeds}")
    if args.plot:
        check_output_file(args.plot, "--plot", suffixes=(".png", ".pdf", ".svg"))
    from ltlaux.generation.context import resolve_context

    context = getattr(args, "context", None)
    check_context_options(args, None)
    catalogue = load_catalogue(args.objects)
    encoder = make_encoder(args)
    env = load_env(args) if context in ("experience", "hybrid") else None
    steps = getattr(args, "explore_steps", None)

    def build(label: str, seed: int) -> Any:
        if label in ("experience", "hybrid"):
            kw = {} if steps is None else {"explore_steps": steps}
            ctx = resolve_context(label, env=env, seed=seed, encoder=encoder, **kw)
            return cluster_objects(catalogue, context=ctx, k=args.k, seed=seed)
        return cluster_objects(catalogue, encoder, source=label, k=args.k, seed=seed)

    names = build("names", args.seed)
    desc = build("descriptions", args.seed)
    masked = build("masked", args.seed) if args.masked or context == "masked" else None
    rows = [("names", names), ("descriptions", desc)] + ([("masked", masked)] if masked is not None else [])
    if context in ("experience", "hybrid"):
        rows.append((context, build(context, args.seed)))
    seeds = list(range(args.seed, args.seed + args.seeds))
    over_seeds = None
    if args.seeds > 1:
        over_seeds = {}
        for label, cl in rows:
            aris = [cl.ari if s == args.seed else build(label, s).ari for s in seeds]
            over_seeds[label] = {"seeds": seeds, "ari": [round(a, 4) for a in aris],
                                 "median": round(statistics.median(aris), 4), "min": round(min(aris), 4)}
    pair = args.pair
    if pair is None and {"kitchen_cabinet", "bathroom_cabinet"} <= set(desc.names):
        pair = ["kitchen_cabinet", "bathroom_cabinet"]
    distances = None
    if pair is not None:
        for p in pair:
            if p not in desc.names:
                raise ConfigError(f"expected --pair objects of the catalogue, got {p!r}")
        distances = {"pair": list(pair), **{label: cl.distance(*pair) for label, cl in rows}}
    if args.plot:
        titles = {"names": "names only", "descriptions": "descriptions", "masked": "descriptions, room words masked",
                  "experience": "experience (exploration)", "hybrid": "hybrid (descriptions + experience)"}
        plot_clusters([(titles[label], cl) for label, cl in rows], args.plot, highlight=pair or ())
    if args.json:
        out = {"config": {"objects": args.objects or "default house", "k": desc.k, "seed": args.seed,
                          "seeds": args.seeds, "encoder": args.encoder, "model": args.model},
               "names": names.summary(), "descriptions": desc.summary(),
               "masked": masked.summary() if masked is not None else None,
               **({context: rows[-1][1].summary()} if context in ("experience", "hybrid") else {}),
               "ari_over_seeds": over_seeds, "distance": distances, "plot": args.plot}
        print_json(out, indent=2)
        return 0
    print(f"{len(desc.names)} objects, {len(set(z for z in desc.zones if z))} zones, k={desc.k}, seed={args.seed}")
    seeds_head = f"{f'ARI seeds {seeds[0]}-{seeds[-1]}: median (min)':>34}" if over_seeds else ""
    print(f"{'source':<14}{'ARI':>8}{'silhouette':>12}{'zone silh.':>12}{seeds_head}")
    for label, cl in rows:
        line = f"{label:<14}{_num(cl.ari):>8}{_num(cl.silhouette):>12}{_num(cl.zone_silhouette):>12}"
        if over_seeds:
            spread = f"{over_seeds[label]['median']:.3f} ({over_seeds[label]['min']:.3f})"
            line += f"{spread:>34}"
        print(line)
    if distances is not None:
        a, b = distances["pair"]
        print(f"cosine distance {a} <-> {b}: "
              + ", ".join(f"{label} {distances[label]:.3f}" for label, _ in rows))
    for label, cl in rows[1:]:
        heading = {"descriptions": "description", "masked": "masked-description"}.get(label, label)
        print(f"{heading} clusters:")
        for c in range(cl.k):
            members = cl.members(c)
            zones = [cl.zones[cl.index(m)] or "no zone" for m in members]
            major = max(set(zones), key=zones.count)
            print(f"  {c} ({major}, {zones.count(major)}/{len(members)}): {', '.join(members)}")
    if args.plot:
        print(f"figure written to {args.plot}")
    return 0
