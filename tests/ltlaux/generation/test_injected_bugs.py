"""Closed-form pins on tiny hand-built examples for behaviour the other generation tests left
open: resolve_context's weight and seed, successor features, choose_k's ties, the eq. (5) fallback."""

from __future__ import annotations

import math
from types import SimpleNamespace as O

import numpy as np
import pytest

from ltlaux.envs.arrays import ArrayWorld
from ltlaux.generation import clustering
from ltlaux.generation.clustering import choose_k
from ltlaux.generation.context import resolve_context
from ltlaux.generation.embeddings import normalise_rows
from ltlaux.generation.experience import explore, successor_features
from ltlaux.generation.generate import generate_auxiliary_tasks


class FixedEncoder:
    """Given vectors for given texts (the objects' descriptions), so similarities are known exactly."""

    model_id = "fixed-for-injected-bugs"

    def __init__(self, vectors):
        self.vectors = vectors

    def encode(self, texts):
        return normalise_rows(np.array([self.vectors[t] for t in texts], dtype=np.float64))


def _fork():
    """Start 0 (empty); action 0 -> cell 1 (a), action 1 -> cell 2 (b); both then go to hub 3,
    whose action 1 leads back to the start. a and b lead to the same place."""
    next_cell = np.array([[1, 2], [3, 3], [3, 3], [3, 0]], dtype=np.int32)
    return ArrayWorld(next_cell, np.array([0, 1, 2, 0], dtype=np.int32),
                      (frozenset(), frozenset({"a"}), frozenset({"b"})), start=0)


AB = [O(name="a", zone=None, description="text a"), O(name="b", zone=None, description="text b")]


# ---- bug 9: resolve_context passes weight= and seed= on --------------------------------------


@pytest.mark.parametrize("weight", [0.2, 0.9])
def test_resolve_context_hybrid_uses_the_weight_given(weight):
    # a, b: orthogonal texts (semantic cosine 0), same successor rows (experience cosine 1): cosine 1 - w
    enc = FixedEncoder({"text a": [1.0, 0.0], "text b": [0.0, 1.0]})
    ctx = resolve_context("hybrid", env=_fork(), encoder=enc, explore_steps=200, weight=weight)
    v = ctx.vectors(AB)
    assert float(v[0] @ v[1]) == pytest.approx(1.0 - weight, abs=1e-6)   # float32 semantic vectors


def test_resolve_context_explores_with_the_seed_given():
    # one exploration step: the seed picks the first action, so which of a, b is seen
    w = _fork()
    seen = {s: explore(w, 1, seed=s).seen_propositions for s in range(6)}
    assert set(seen.values()) == {frozenset({"a"}), frozenset({"b"})}     # the seed matters here
    for s, props in seen.items():
        for name in ("experience", "hybrid"):
            ctx = resolve_context(name, env=w, encoder=FixedEncoder({"text a": [1.0, 0.0], "text b": [0.0, 1.0]}),
                                  explore_steps=1, seed=s)
            ctx.vectors(AB)
            exp = ctx.collect() if name == "experience" else ctx.experience.collect()
            assert exp.seen_propositions == props, (name, s)


# ---- bug 10: successor features are mean rows of M - I ----------------------------------------


def test_successor_features_are_the_mean_rows_of_m_minus_i_over_an_objects_states():
    # chain 0 (a) -> 1 (a) -> 2 (b) -> 2, gamma 0.5: M rows [1, .5, .5], [0, 1, 1], [0, 0, 2]
    w = ArrayWorld(np.array([[1], [2], [2]], dtype=np.int32), np.array([1, 1, 2], dtype=np.int32),
                   (frozenset(), frozenset({"a"}), frozenset({"b"})), start=0)
    exp = explore(w, 3, horizon=None)
    assert exp.counts == {(0, 0): {1: 1}, (1, 0): {2: 1}, (2, 0): {2: 1}}
    f = successor_features(exp, ["a", "b", "z"], gamma=0.5)
    a = np.array([0.0, 0.25, 0.75]) / math.sqrt(0.625)      # mean of (M - I) rows 0 and 1
    assert np.allclose(f[0], [*a, 0, 0, 0], atol=1e-12)
    assert np.allclose(f[1], [0, 0, 1, 0, 0, 0], atol=1e-12)  # (M - I) row 2
    assert f[2].tolist() == [0, 0, 0, 0, 0, 1]                # never seen: its own unit vector


# ---- bug 11: choose_k's ties go to the smaller k ----------------------------------------------


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
def test_choose_k_breaks_a_real_tie_towards_the_smaller_k():
    # two pairs of identical vectors: k = 2 and k = 3 (k-means finds 2 groups) both score 1
    x = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
    assert clustering.silhouette(x, clustering.kmeans_labels(x, 3)) == clustering.silhouette(x, [0, 0, 1, 1]) == 1.0
    assert choose_k(x) == 2


def test_choose_k_takes_the_first_best_score_over_k(monkeypatch):
    # silhouettes by k: 3, 4 and 5 tie at the best: 3; a strictly better later k would win
    scores = {2: 0.2, 3: 0.6, 4: 0.6, 5: 0.6, 6: 0.1}
    monkeypatch.setattr(clustering, "kmeans_labels", lambda x, k, seed=0, n_init=10: np.arange(len(x)) % k)
    monkeypatch.setattr(clustering, "silhouette", lambda x, labels: scores[len(set(labels.tolist()))])
    x = np.eye(8)
    assert choose_k(x, k_max=6) == 3
    scores[6] = 0.7
    assert choose_k(x, k_max=6) == 6


# ---- bug 12: the small-cluster fallback takes the nearest outside objects --------------------------


def test_small_cluster_fallback_takes_the_nearest_outside_objects_first():
    # {pot, pan} is one cluster; outside, by similarity to pot: towel 0.2 > soap 0 > tub -0.2
    vectors = {"pot": [1.0, 0.0], "pan": [0.98, 0.2], "towel": [0.2, 0.98], "soap": [0.0, 1.0], "tub": [-0.2, 0.98]}
    cat = [O(name=n, zone=None, description=n) for n in vectors]
    tasks = generate_auxiliary_tasks("F pot", cat, n=3, encoder=FixedEncoder(vectors), k=2)
    assert [t.mapping["pot"] for t in tasks] == ["pan", "towel", "soap"]
    assert [t.outside_cluster for t in tasks] == [(), ("pot",), ("pot",)]
