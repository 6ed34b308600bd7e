"""Abstract task templates: the syntax tree of a task whose propositions carry object embeddings.

:meth:`TaskTemplate.from_formula` parses the task into the networkx AST of
:func:`automata.to_graph` and annotates every proposition node with

- ``object``: the catalogue object it names,
- ``zone``: that object's zone,
- ``embedding``: the unit embedding of the object's text,
- ``cluster``: the object's k-means cluster (:func:`ltlaux.generation.clustering.cluster_objects`).

A *slot* is one distinct proposition of the task; a proposition that occurs at several
nodes is one slot, so that a substitution is always a renaming of propositions (the
same object everywhere), never a change of the formula's shape.
:meth:`TaskTemplate.instantiate` substitutes objects for slots on the graph and reads the
formula back with :func:`automata.from_graph`.

>>> from types import SimpleNamespace as O
>>> from ltlaux.generation.embeddings import HashingEncoder
>>> cat = [O(name="pot", zone="kitchen", description="kitchen pot"),
...        O(name="pan", zone="kitchen", description="kitchen pan"),
...        O(name="towel", zone="bathroom", description="bath towel")]
>>> t = TaskTemplate.from_formula("!towel U (pot & F pot)", cat, HashingEncoder())
>>> t.slots
('towel', 'pot')
>>> t.instantiate({"pot": "pan"}).to_str()
'!towel U (pan & Fpan)'
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import networkx as nx
import numpy as np
import spot

import automata
from ltlaux.generation.clustering import ObjectClusters, cluster_objects
from ltlaux.generation.descriptions import DescriptionSource, ObjectLike
from ltlaux.generation.embeddings import Encoder
from ltlaux.errors import GenerationError

if TYPE_CHECKING:
    from ltlaux.generation.context import Context

__all__ = ["TaskTemplate", "as_formula", "prop_nodes"]


def as_formula(f: str | spot.formula) -> spot.formula:
    """Parse a string with :func:`automata.parse`; pass a Spot formula through.

    >>> str(as_formula("F(a & F b)"))
    'F(a & Fb)'
    """
    if isinstance(f, str):
        return automata.parse(f)
    return f


def prop_nodes(graph: nx.DiGraph) -> tuple[int, ...]:
    """The proposition nodes of an AST graph in preorder (node ids are preorder).

    >>> prop_nodes(automata.to_graph(automata.parse("a U (b & F a)")))
    (1, 3, 5)
    """
    return tuple(sorted(n for n, d in graph.nodes(data=True) if d.get("kind") == "prop"))


@dataclass(frozen=True, eq=False)
class TaskTemplate:
    """A task's AST with object annotations on its proposition nodes (see the module docstring).

    >>> from types import SimpleNamespace as O
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> cat = [O(name="pot", zone="kitchen", description="kitchen cooking pot"),
    ...        O(name="pan", zone="kitchen", description="kitchen cooking pan"),
    ...        O(name="towel", zone="bathroom", description="bath towel")]
    >>> t = TaskTemplate.from_formula("F(pot & F towel)", cat, HashingEncoder())
    >>> t.slots, [(t.graph.nodes[n]["object"], t.graph.nodes[n]["zone"]) for n in t.nodes]
    (('pot', 'towel'), [('pot', 'kitchen'), ('towel', 'bathroom')])
    >>> t.cluster("pot") == t.clusters.cluster_of("pan") != t.cluster("towel")
    True
    """

    formula: spot.formula
    graph: nx.DiGraph
    clusters: ObjectClusters
    slots: tuple[str, ...]

    @classmethod
    def from_formula(
        cls,
        f: str | spot.formula,
        catalogue: Sequence[ObjectLike],
        encoder: Encoder | None = None,
        *,
        context: "str | Context | None" = None,
        env: Any = None,
        source: str | DescriptionSource | Callable[[str], str] | None = None,
        k: int | None = None,
        seed: int = 0,
        clusters: ObjectClusters | None = None,
    ) -> "TaskTemplate":
        """Build the template of ``f`` over ``catalogue`` (clustered here unless ``clusters`` is given).

        Every proposition of ``f`` must name a catalogue object. ``context`` (and
        ``env`` for ``"experience"``/``"hybrid"``) choose where the embeddings come
        from (:mod:`ltlaux.generation.context`); the default is the paper's descriptions.

        >>> from types import SimpleNamespace as O
        >>> from ltlaux.generation.embeddings import HashingEncoder
        >>> TaskTemplate.from_formula("F sofa", [O(name="bed", zone="bedroom", description="a bed")],
        ...                           HashingEncoder())
        Traceback (most recent call last):
        ...
        ltlaux.errors.GenerationError: expected propositions that name catalogue objects, got 'sofa' (catalogue: bed)
        """
        formula = as_formula(f)
        catalogue = list(catalogue)
        names = [o.name for o in catalogue]
        graph = automata.to_graph(formula)
        nodes = prop_nodes(graph)
        slots = tuple(dict.fromkeys(graph.nodes[n]["prop"] for n in nodes))
        if not slots:
            raise GenerationError(f"expected a task with at least one proposition, got {str(formula)!r}")
        unknown = [p for p in slots if p not in names]
        if unknown:
            shown = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
            raise GenerationError(
                f"expected propositions that name catalogue objects, got "
                f"{', '.join(repr(u) for u in unknown)} (catalogue: {shown})"
            )
        if clusters is None:
            clusters = cluster_objects(catalogue, encoder, context=context, env=env, source=source, k=k, seed=seed)
        elif tuple(clusters.names) != tuple(names):
            raise GenerationError("expected clusters computed for this catalogue, got clusters of other objects")
        for n in nodes:
            obj = graph.nodes[n]["prop"]
            graph.nodes[n]["object"] = obj
            graph.nodes[n]["zone"] = clusters.zones[clusters.index(obj)]
            graph.nodes[n]["embedding"] = clusters.embedding(obj)
            graph.nodes[n]["cluster"] = clusters.cluster_of(obj)
        return cls(formula=formula, graph=graph, clusters=clusters, slots=slots)

    @property
    def nodes(self) -> tuple[int, ...]:
        """The proposition nodes, in preorder."""
        return prop_nodes(self.graph)

    def nodes_of(self, slot: str) -> tuple[int, ...]:
        """The nodes at which one slot (proposition) occurs."""
        return tuple(n for n in self.nodes if self.graph.nodes[n]["prop"] == slot)

    def embedding(self, slot: str) -> np.ndarray:
        """The embedding carried by a slot's nodes."""
        return self.graph.nodes[self.nodes_of(slot)[0]]["embedding"]

    def cluster(self, slot: str) -> int:
        """The cluster carried by a slot's nodes."""
        return int(self.graph.nodes[self.nodes_of(slot)[0]]["cluster"])

    def instantiate(self, mapping: Mapping[str, str]) -> spot.formula:
        """The task obtained by substituting ``mapping[p]`` for every node of slot ``p``.

        Slots missing from ``mapping`` keep their object. The substitution is done on
        a copy of the AST graph, which is read back with :func:`automata.from_graph`.
        """
        g = nx.DiGraph()
        g.graph.update(self.graph.graph)
        for n, d in self.graph.nodes(data=True):
            if d.get("kind") == "prop":
                g.add_node(n, kind="prop", prop=mapping.get(d["prop"], d["prop"]))
            else:
                g.add_node(n, **{k: v for k, v in d.items() if k not in ("embedding",)})
        g.add_edges_from(self.graph.edges(data=True))
        return automata.from_graph(g)
