"""Cluster object embeddings into emergent object classes and score them against the true zones.

k-means with k-means++ initialisation (scikit-learn), seeded, with ``k`` defaulting to
the number of distinct zones among the objects (the paper's heuristic). The scores are
the adjusted Rand index of the clusters against the zones, and silhouettes (cosine) of
both the clusters and the zones in embedding space. :func:`plot_clusters` draws the
paper's clustering figure: a PCA projection, coloured by cluster, labelled by object,
one panel per description source.

>>> from types import SimpleNamespace as O
>>> from ltlaux.generation.embeddings import HashingEncoder
>>> objs = [O(name=n, zone=z, description=d) for n, z, d in [
...     ("pot", "kitchen", "kitchen cooking pot"), ("pan", "kitchen", "kitchen cooking pan"),
...     ("towel", "bathroom", "bathroom bath towel"), ("soap", "bathroom", "bathroom bath soap")]]
>>> c = cluster_objects(objs, HashingEncoder(dim=64), seed=0)
>>> c.k, c.ari
(2, 1.0)
>>> c.members(c.cluster_of("pot"))
('pot', 'pan')
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ltlaux.generation.descriptions import DescriptionSource, ObjectLike
from ltlaux.generation.embeddings import Encoder, cosine_similarity
from ltlaux.errors import ConfigError

if TYPE_CHECKING:
    from ltlaux.generation.context import Context

__all__ = [
    "ObjectClusters",
    "adjusted_rand",
    "choose_k",
    "cluster_objects",
    "has_zones",
    "cosine_distance",
    "kmeans_labels",
    "plot_clusters",
    "silhouette",
]


def kmeans_labels(embeddings: np.ndarray, k: int, seed: int = 0, n_init: int = 10) -> np.ndarray:
    """Cluster the rows with k-means (k-means++ init); the labels are renumbered by first appearance.

    The scikit-learn ``random_state`` is drawn from ``np.random.default_rng(seed)``.

    >>> kmeans_labels(np.array([[0.0, 1.0], [0.1, 1.0], [1.0, 0.0], [1.0, 0.1]]), 2).tolist()
    [0, 0, 1, 1]
    """
    from sklearn.cluster import KMeans

    x = np.asarray(embeddings, dtype=np.float64)
    if not 1 <= k <= x.shape[0]:
        raise ConfigError(f"expected a number of clusters between 1 and {x.shape[0]}, got {k}")
    if n_init < 1:
        raise ConfigError(f"expected n_init >= 1, got {n_init}")
    state = int(np.random.default_rng(seed).integers(0, 2**31 - 1))
    raw = KMeans(n_clusters=k, init="k-means++", n_init=n_init, random_state=state).fit_predict(x)
    order: dict[int, int] = {}
    for lab in raw:
        order.setdefault(int(lab), len(order))
    return np.array([order[int(lab)] for lab in raw], dtype=np.int64)


def adjusted_rand(labels: Sequence[int] | np.ndarray, truth: Sequence[str] | Sequence[int]) -> float:
    """Adjusted Rand index of ``labels`` against ``truth`` (1 = same partition).

    >>> adjusted_rand([0, 0, 1, 1], ["k", "k", "b", "b"])
    1.0
    """
    from sklearn.metrics import adjusted_rand_score

    return float(adjusted_rand_score(list(truth), list(labels)))


def silhouette(embeddings: np.ndarray, labels: Sequence[int] | Sequence[str] | np.ndarray) -> float:
    """Mean cosine silhouette of a labelling (``nan`` if it has one group or only singletons).

    >>> round(silhouette(np.array([[0.0, 1.0], [0.1, 1.0], [1.0, 0.0], [1.0, 0.1]]), [0, 0, 1, 1]), 3)
    0.994
    """
    from sklearn.metrics import silhouette_score

    labels = list(labels)
    n_groups = len(set(labels))
    if not 2 <= n_groups <= len(labels) - 1:
        return float("nan")
    return float(silhouette_score(np.asarray(embeddings, dtype=np.float64), labels, metric="cosine"))


def cosine_distance(a: np.ndarray, b: np.ndarray) -> float:
    """``1 - cos(a, b)`` for two vectors.

    >>> cosine_distance(np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    1.0
    """
    return float(1.0 - cosine_similarity(a, b)[0, 0])


@dataclass(frozen=True, eq=False)
class ObjectClusters:
    """Objects, their embedded texts, embeddings and k-means clusters, with scores against the zones.

    >>> from types import SimpleNamespace as O
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> objs = [O(name="pot", zone="kitchen", description="kitchen cooking pot"),
    ...         O(name="pan", zone="kitchen", description="kitchen cooking pan"),
    ...         O(name="towel", zone="bathroom", description="bath towel")]
    >>> c = cluster_objects(objs, HashingEncoder(), seed=0)
    >>> c.names, c.labels.tolist(), c.k, c.ari
    (('pot', 'pan', 'towel'), [0, 0, 1], 2, 1.0)
    >>> c.summary()["clusters"][1]
    {'cluster': 1, 'members': ['towel'], 'zones': ['bathroom']}
    >>> c.index("sofa")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected an object of the catalogue, got 'sofa'
    """

    names: tuple[str, ...]
    zones: tuple[str, ...]
    texts: tuple[str, ...]
    embeddings: np.ndarray
    labels: np.ndarray
    k: int
    seed: int
    source_id: str
    model_id: str
    context_id: str = "descriptions"

    @property
    def has_zones(self) -> bool:
        """Whether every object has a zone (the zone scores need them)."""
        return has_zones(self.zones)

    @property
    def ari(self) -> float:
        """Adjusted Rand index of the clusters against the true zones (``nan`` without zones)."""
        if not self.has_zones:
            return float("nan")
        return adjusted_rand(self.labels, self.zones)

    @property
    def silhouette(self) -> float:
        """Cosine silhouette of the clusters in embedding space."""
        return silhouette(self.embeddings, self.labels)

    @property
    def zone_silhouette(self) -> float:
        """Cosine silhouette of the true zones in embedding space (``nan`` without zones)."""
        if not self.has_zones:
            return float("nan")
        return silhouette(self.embeddings, self.zones)

    def index(self, name: str) -> int:
        """Position of an object (``ConfigError`` if absent)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ConfigError(f"expected an object of the catalogue, got {name!r}") from None

    def cluster_of(self, name: str) -> int:
        """The cluster label of an object."""
        return int(self.labels[self.index(name)])

    def members(self, cluster: int) -> tuple[str, ...]:
        """The objects of one cluster, in catalogue order."""
        return tuple(n for n, lab in zip(self.names, self.labels) if int(lab) == cluster)

    def embedding(self, name: str) -> np.ndarray:
        """The unit embedding of one object."""
        return self.embeddings[self.index(name)]

    def distance(self, a: str, b: str) -> float:
        """Cosine distance between two objects' embeddings."""
        return cosine_distance(self.embedding(a), self.embedding(b))

    def similarity_matrix(self) -> np.ndarray:
        """Cosine similarities between all objects, ``(n, n)``."""
        return cosine_similarity(self.embeddings, self.embeddings)

    def summary(self) -> dict[str, object]:
        """A JSON-ready report: scores, clusters with members and their zones."""

        def num(x: float) -> float | None:
            return None if np.isnan(x) else round(x, 4)

        return {
            "context": self.context_id,
            "source": self.source_id,
            "model": self.model_id,
            "k": self.k,
            "seed": self.seed,
            "ari": num(self.ari),
            "silhouette": num(self.silhouette),
            "zone_silhouette": num(self.zone_silhouette),
            "clusters": [
                {"cluster": c, "members": list(self.members(c)),
                 "zones": [self.zones[self.index(n)] for n in self.members(c)]}
                for c in range(self.k)
            ],
        }


def has_zones(zones: Sequence[str | None]) -> bool:
    """Whether every object has a zone (an empty string or ``None`` is no zone).

    >>> has_zones(["kitchen", "bathroom"]), has_zones(["kitchen", None]), has_zones([])
    (True, False, False)
    """
    return bool(zones) and all(isinstance(z, str) and z for z in zones)


def choose_k(vectors: np.ndarray, *, seed: int = 0, k_max: int = 8, n_init: int = 10) -> int:
    """The number of clusters with the best cosine silhouette, over ``k = 2 .. k_max``.

    For catalogues without zones (the paper's heuristic, k = number of zones, needs them).
    Ties go to the smaller ``k``.

    >>> x = np.array([[1.0, 0.0], [0.99, 0.1], [0.0, 1.0], [0.1, 0.99], [-1.0, 0.0], [-0.99, -0.1]])
    >>> choose_k(x)
    3
    """
    x = np.asarray(vectors, dtype=np.float64)
    n = x.shape[0]
    if n < 3:
        return 1
    best_k, best = 2, -np.inf
    for k in range(2, min(k_max, n - 1) + 1):
        score = silhouette(x, kmeans_labels(x, k, seed=seed, n_init=n_init))
        if np.isfinite(score) and score > best + 1e-12:
            best_k, best = k, score
    return best_k


def cluster_objects(
    objects: Sequence[ObjectLike],
    encoder: Encoder | None = None,
    *,
    context: "str | Context | None" = None,
    env: Any = None,
    source: str | DescriptionSource | Callable[[str], str] | None = None,
    k: int | None = None,
    seed: int = 0,
    n_init: int = 10,
) -> ObjectClusters:
    """Give every object a vector from ``context`` and cluster the vectors with k-means.

    ``context`` is a name (``"descriptions"``, the default, ``"names"``, ``"masked"``,
    ``"experience"``, ``"hybrid"``; the last two need ``env``) or a context object (see
    :mod:`ltlaux.generation.context`); ``source`` and ``encoder`` choose the semantic part.
    ``k`` defaults to the number of distinct zones, or, when an object has no zone, to
    the ``k`` with the best silhouette (:func:`choose_k`).

    >>> from types import SimpleNamespace as O
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> objs = [O(name="a_b", zone="z", description="x"), O(name="c", zone="y", description="y")]
    >>> cluster_objects(objs, HashingEncoder(), source="names").texts
    ('a b', 'c')
    >>> objs = [O(name=n, zone=None, description=d) for n, d in [("pot", "cooking pot kitchen"),
    ...         ("pan", "cooking pan kitchen"), ("soap", "bath soap wash"), ("tub", "bath tub wash")]]
    >>> c = cluster_objects(objs, HashingEncoder(), seed=0)
    >>> c.k, c.members(c.cluster_of("pot")), c.has_zones, c.ari
    (2, ('pot', 'pan'), False, nan)
    """
    from ltlaux.generation.context import resolve_context

    objects = list(objects)
    if not objects:
        raise ConfigError("expected at least one object, got an empty catalogue")
    names = tuple(o.name for o in objects)
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise ConfigError(f"expected distinct object names, got {dup!r} twice")
    zones = tuple((getattr(o, "zone", None) or None) for o in objects)
    ctx = resolve_context(context, encoder=encoder, source=source, env=env, seed=seed)
    texts = ctx.texts(objects)
    emb = np.asarray(ctx.vectors(objects), dtype=np.float32)
    if k is None:
        k = len(dict.fromkeys(zones)) if has_zones(zones) else choose_k(emb, seed=seed, n_init=n_init)
    labels = kmeans_labels(emb, k, seed=seed, n_init=n_init)
    return ObjectClusters(
        names=names, zones=zones, texts=texts, embeddings=emb, labels=labels, k=int(k), seed=seed,
        source_id=getattr(ctx, "source_id", ctx.context_id), model_id=ctx.model_id, context_id=ctx.context_id,
    )


def _cluster_colours(cl: ObjectClusters, zone_names: Sequence[str]) -> dict[int, int]:
    """Colour index per cluster: clusters matched one-to-one to zones (most shared objects) take the zone's index."""
    from scipy.optimize import linear_sum_assignment

    overlap = np.zeros((cl.k, len(zone_names)))
    for lab, zone in zip(cl.labels, cl.zones):
        overlap[int(lab), zone_names.index(zone)] += 1
    rows, cols = linear_sum_assignment(-overlap)
    colour = {int(r): int(c) for r, c in zip(rows, cols)}
    spare = iter(range(len(zone_names), len(zone_names) + cl.k))
    return {c: colour[c] if c in colour else next(spare) for c in range(cl.k)}


def plot_clusters(
    panels: Sequence[tuple[str, ObjectClusters]],
    path: str | os.PathLike[str],
    *,
    highlight: Sequence[str] = (),
    dpi: int = 110,
) -> Path:
    """Save PCA projections of several clusterings side by side (the paper's clustering figure).

    Each panel is ``(title, clusters)``; points are coloured by cluster, shaped by true
    zone and labelled by object name; ``highlight`` names are drawn in bold. Cluster
    colours are matched to zones (one-to-one, by shared objects) so panels compare.

    >>> import tempfile, os
    >>> from types import SimpleNamespace as O
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> objs = [O(name=f"o{i}", zone="ab"[i % 2], description=f"w{i % 2} v{i}") for i in range(6)]
    >>> c = cluster_objects(objs, HashingEncoder(), seed=0)
    >>> p = plot_clusters([("a", c), ("b", c)], os.path.join(tempfile.mkdtemp(), "c.png"))
    >>> p.stat().st_size > 0
    True
    """
    import matplotlib
    from sklearn.decomposition import PCA

    from ltlaux.plotting import new_figure

    markers = ["o", "s", "^", "D", "v", "P", "X", "*"]
    fig, axes = new_figure((6.2 * len(panels), 5.6), 1, len(panels), squeeze=False)
    for ax, (title, cl) in zip(axes[0], panels):
        xy = PCA(n_components=2, random_state=0).fit_transform(np.asarray(cl.embeddings, dtype=np.float64))
        zone_names = list(dict.fromkeys(cl.zones))
        cmap = matplotlib.colormaps["tab10"]
        colour = _cluster_colours(cl, zone_names)
        for i, name in enumerate(cl.names):
            zi = zone_names.index(cl.zones[i])
            ax.scatter(xy[i, 0], xy[i, 1], color=cmap(colour[int(cl.labels[i])] % 10), marker=markers[zi % len(markers)],
                       s=46, edgecolors="black", linewidths=0.4)
            ax.annotate(name.replace("_", " "), xy[i], fontsize=6.5, xytext=(3, 3), textcoords="offset points",
                        fontweight="bold" if name in highlight else "normal")
        for zi, z in enumerate(zone_names):
            ax.scatter([], [], color="white", edgecolors="black", marker=markers[zi % len(markers)], label=z)
        ax.legend(title="true zone (marker)", fontsize=7, title_fontsize=7, loc="best")
        ax.set_title(f"{title}\nARI {cl.ari:.2f}, silhouette {cl.silhouette:.2f} (k={cl.k}; colour = k-means cluster)", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_xlabel("PC 1")
        ax.set_ylabel("PC 2")
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out
