"""k-means clustering of object embeddings, scores against zones, the clustering figure.

The measured targets of the default house use the real MiniLM model (loaded once per
process; embeddings cached in a per-session temporary directory).
"""

from __future__ import annotations

import json
import re
from itertools import combinations
from math import comb
from types import SimpleNamespace as O

import numpy as np
import pytest
from hypothesis import given

from ltlaux.cli import main
from ltlaux.generation.clustering import (
    adjusted_rand,
    cluster_objects,
    cosine_distance,
    kmeans_labels,
    plot_clusters,
    silhouette,
)
from ltlaux.generation.embeddings import HashingEncoder
from ltlaux.errors import ConfigError
from tests.strategies import gen_catalogues, gen_label_pairs


def _pair_counting_ari(a, b):
    """Adjusted Rand index from its definition (Hubert & Arabie), independent of scikit-learn."""
    n = len(a)
    table: dict[tuple, int] = {}
    for x, y in zip(a, b):
        table[(x, y)] = table.get((x, y), 0) + 1
    rows: dict = {}
    cols: dict = {}
    for (x, y), v in table.items():
        rows[x] = rows.get(x, 0) + v
        cols[y] = cols.get(y, 0) + v
    index = sum(comb(v, 2) for v in table.values())
    sr, sc = sum(comb(v, 2) for v in rows.values()), sum(comb(v, 2) for v in cols.values())
    expected = sr * sc / comb(n, 2)
    top = (sr + sc) / 2
    if top == expected:
        return 1.0
    return (index - expected) / (top - expected)


@given(gen_label_pairs())
def test_adjusted_rand_matches_its_definition(labellings):
    a, b = labellings
    assert adjusted_rand(a, b) == pytest.approx(_pair_counting_ari(a, b), abs=1e-9)


def _blobs(rng, k=3, per=5, d=8):
    centres = np.eye(d)[:k] * 10
    x = np.concatenate([c + rng.normal(scale=0.1, size=(per, d)) for c in centres])
    return x, np.repeat(np.arange(k), per)


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_kmeans_recovers_separated_blobs_and_numbers_by_first_appearance(seed):
    x, truth = _blobs(np.random.default_rng(seed))
    labels = kmeans_labels(x, 3, seed=seed)
    assert adjusted_rand(labels, truth) == 1.0
    firsts = [int(np.flatnonzero(labels == c)[0]) for c in range(3)]
    assert firsts == sorted(firsts) and labels[0] == 0
    assert np.array_equal(labels, kmeans_labels(x, 3, seed=seed))


def test_kmeans_rejects_bad_k():
    x = np.eye(3)
    with pytest.raises(ConfigError, match=re.escape("expected a number of clusters between 1 and 3, got 4")):
        kmeans_labels(x, 4)
    with pytest.raises(ConfigError, match=re.escape("expected n_init >= 1, got 0")):
        kmeans_labels(x, 2, n_init=0)


@given(gen_catalogues())
def test_k_defaults_to_number_of_zones_and_same_seed_same_clusters(cat):
    a = cluster_objects(cat, HashingEncoder(dim=32), seed=3)
    b = cluster_objects(cat, HashingEncoder(dim=32), seed=3)
    assert a.k == len({o.zone for o in cat})
    assert np.array_equal(a.labels, b.labels)
    assert sorted(n for c in range(a.k) for n in a.members(c)) == sorted(o.name for o in cat)
    assert all(a.cluster_of(n) == int(a.labels[i]) for i, n in enumerate(a.names))


def test_catalogue_errors():
    with pytest.raises(ConfigError, match=re.escape("expected at least one object, got an empty catalogue")):
        cluster_objects([], HashingEncoder())
    dup = [O(name="a", zone="z", description="x"), O(name="a", zone="z", description="y")]
    with pytest.raises(ConfigError, match=re.escape("expected distinct object names, got 'a' twice")):
        cluster_objects(dup, HashingEncoder())
    c = cluster_objects([O(name="a", zone="z", description="x")], HashingEncoder())
    with pytest.raises(ConfigError, match=re.escape("expected an object of the catalogue, got 'b'")):
        c.cluster_of("b")


def test_silhouette_is_nan_without_two_groups():
    x = np.eye(3)
    assert np.isnan(silhouette(x, [0, 0, 0]))
    assert np.isnan(silhouette(x, [0, 1, 2]))
    assert silhouette(x[[0, 0, 1, 1]] + 0.01 * np.eye(3)[[1, 2, 0, 2]], [0, 0, 1, 1]) > 0.9


def test_cosine_distance_and_summary_are_consistent():
    cat = [O(name=f"o{i}", zone="ab"[i % 2], description=f"w{i % 2} v{i}") for i in range(6)]
    c = cluster_objects(cat, HashingEncoder(dim=32), seed=0)
    assert c.distance("o0", "o1") == pytest.approx(cosine_distance(c.embedding("o0"), c.embedding("o1")))
    assert c.distance("o0", "o0") == pytest.approx(0.0, abs=1e-6)
    summary = json.loads(json.dumps(c.summary()))
    assert summary["k"] == 2 and sum(len(cl["members"]) for cl in summary["clusters"]) == 6


def test_plot_writes_a_png(tmp_path):
    cat = [O(name=f"o{i}", zone="abc"[i % 3], description=f"w{i % 3} v{i}") for i in range(9)]
    enc = HashingEncoder(dim=32)
    panels = [("names", cluster_objects(cat, enc, source="names")), ("descriptions", cluster_objects(cat, enc))]
    out = plot_clusters(panels, tmp_path / "sub" / "c.png", highlight=["o0"])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- measured targets on the default house (real MiniLM) -------------------------------


# the minilm and house fixtures are in tests/ltlaux/conftest.py


@pytest.mark.slow
def test_house_description_clusters_match_zones_better_than_names(minilm, house, record_property):
    desc = cluster_objects(house, minilm, seed=0)
    names = cluster_objects(house, minilm, source="names", seed=0)
    assert desc.k == 4
    record_property("ari_descriptions", desc.ari)
    record_property("ari_names", names.ari)
    print(f"\nARI descriptions {desc.ari:.3f} (silhouette {desc.silhouette:.3f}), "
          f"names {names.ari:.3f} (silhouette {names.silhouette:.3f})")
    assert desc.ari >= 0.8
    assert names.ari < desc.ari


@pytest.mark.slow
def test_house_cabinets_are_farther_apart_with_descriptions(minilm, house, record_property):
    desc = cluster_objects(house, minilm, seed=0)
    names = cluster_objects(house, minilm, source="names", seed=0)
    d_desc = desc.distance("kitchen_cabinet", "bathroom_cabinet")
    d_names = names.distance("kitchen_cabinet", "bathroom_cabinet")
    print(f"\ncosine distance kitchen_cabinet<->bathroom_cabinet: descriptions {d_desc:.3f}, names {d_names:.3f}")
    assert d_desc > d_names
    assert desc.cluster_of("kitchen_cabinet") != desc.cluster_of("bathroom_cabinet")


def test_pairwise_distances_are_symmetric():
    cat = [O(name=f"o{i}", zone="z", description=f"word{i} shared") for i in range(4)]
    c = cluster_objects(cat, HashingEncoder(dim=16), k=2)
    for a, b in combinations(c.names, 2):
        assert c.distance(a, b) == pytest.approx(c.distance(b, a))


def test_cli_clusters_on_an_objects_file(tmp_path, capsys):
    objects = tmp_path / "o.toml"
    objects.write_text("".join(
        f'[[object]]\nname = "{n}"\nletter = "{l}"\nzone = "{z}"\ndescription = "{z} {n} {z}"\n'
        for n, l, z in [("pot", "P", "kitchen"), ("pan", "N", "kitchen"), ("towel", "T", "bathroom"),
                        ("soap", "S", "bathroom")]))
    png = tmp_path / "c.png"
    assert main(["clusters", "--objects", str(objects), "--encoder", "hashing", "--plot", str(png),
                 "--pair", "pot", "towel", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["config"]["k"] == 2 and png.exists()
    assert out["distance"]["pair"] == ["pot", "towel"]
    assert main(["clusters", "--objects", str(objects), "--encoder", "hashing", "--pair", "pot", "sofa"]) == 2
    assert "expected --pair objects of the catalogue, got 'sofa'" in capsys.readouterr().err
    assert main(["clusters", "--objects", str(tmp_path / "missing.toml"), "--encoder", "hashing"]) == 2
    assert "expected a readable objects file, got" in capsys.readouterr().err


def test_cli_clusters_masked_ablation_and_seeds(tmp_path, capsys):
    objects = tmp_path / "o.toml"
    rows = [(n, "PNCTSM"[i], z, f"In the {z}, by the {z}: a {w} {n} of the {z}.")
            for i, (n, z, w) in enumerate([("pot", "kitchen", "metal"), ("pan", "kitchen", "metal"), ("cup", "kitchen", "soft"),
                            ("towel", "bathroom", "soft"), ("soap", "bathroom", "soft"), ("mat", "bathroom", "metal")])]
    objects.write_text("".join(f'[[object]]\nname = "{n}"\nletter = "{l}"\nzone = "{z}"\ndescription = "{d}"\n'
                               for n, l, z, d in rows))
    assert main(["clusters", "--objects", str(objects), "--encoder", "hashing", "--masked", "--seeds", "3",
                 "--pair", "pot", "towel", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    cat = [O(name=n, zone=z, description=d) for n, _, z, d in rows]
    assert out["masked"]["source"] == "masked"
    assert [sorted(c["members"]) for c in out["masked"]["clusters"]] == [
        sorted(c.members(i)) for c in [cluster_objects(cat, HashingEncoder(), source="masked", seed=0)]
        for i in range(c.k)]
    assert set(out["ari_over_seeds"]) == {"names", "descriptions", "masked"}
    for source, row in out["ari_over_seeds"].items():
        expected = [cluster_objects(cat, HashingEncoder(), source=source, seed=s).ari for s in (0, 1, 2)]
        assert row["seeds"] == [0, 1, 2] and row["ari"] == pytest.approx(expected, abs=1e-4)
        assert row["median"] == pytest.approx(sorted(expected)[1], abs=1e-4)
        assert row["min"] == pytest.approx(min(expected), abs=1e-4)
    assert out["descriptions"]["ari"] == 1.0 > out["masked"]["ari"]  # here only the zone words separate them
    assert set(out["distance"]) == {"pair", "names", "descriptions", "masked"}
    assert main(["clusters", "--objects", str(objects), "--encoder", "hashing", "--masked", "--seeds", "2"]) == 0
    text = capsys.readouterr().out
    assert "ARI seeds 0-1: median (min)" in text and "masked-description clusters:" in text
    assert [ln.split()[0] for ln in text.splitlines()[2:5]] == ["names", "descriptions", "masked"]
    assert main(["clusters", "--objects", str(objects), "--encoder", "hashing", "--seeds", "0"]) == 2
    assert "expected --seeds >= 1, got 0" in capsys.readouterr().err


@pytest.mark.slow
def test_house_masked_descriptions_cluster_worse(minilm, house, record_property):
    """The ablation: masking the room words costs ARI (reported in docs/generation.md)."""
    desc = cluster_objects(house, minilm, seed=0)
    masked = cluster_objects(house, minilm, source="masked", seed=0)
    record_property("ari_masked", masked.ari)
    print(f"\nARI descriptions {desc.ari:.3f}, masked descriptions {masked.ari:.3f}")
    for name, t in zip(masked.names, masked.texts):  # only an object's own name keeps its room word
        rest = t.lower().replace(name.replace("_", " "), " ")
        assert "kitchen" not in rest and "bedroom" not in rest, (name, t)
    assert masked.ari < desc.ari


@pytest.mark.slow
def test_cli_clusters_reports_the_house(minilm, capsys, monkeypatch):
    monkeypatch.setenv("LTLAUX_CACHE", str(minilm.cache.directory))
    assert main(["clusters", "--masked", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["descriptions"]["ari"] >= 0.8 > out["names"]["ari"]
    assert out["names"]["ari"] < out["masked"]["ari"] < out["descriptions"]["ari"]
    assert out["distance"]["descriptions"] > out["distance"]["names"]
