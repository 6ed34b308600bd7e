"""Contexts: resolution, the experience context reads no zones, hybrid is a weighted cosine, catalogues without zones."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace as O

import numpy as np
import pytest

import homegrid
import ltlaux
from ltlaux.generation.clustering import cluster_objects
from ltlaux.generation.context import (
    ExperienceContext,
    HybridContext,
    SemanticContext,
    resolve_context,
    zone_fidelity,
)
from ltlaux.generation.embeddings import HashingEncoder
from ltlaux.errors import ConfigError
from ltlaux.generation.experience import explore, successor_features, transition_matrix

ROOT = Path(__file__).resolve().parents[3]
SUITE = ROOT / "homegrid" / "data" / "suite"
FOOD = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"


@pytest.fixture(scope="module")
def env():
    return homegrid.make()


def shuffled_zones(catalogue, seed):
    """The catalogue with every object's zone label permuted (same zone count, wrong zones)."""
    objs = list(catalogue)
    zones = [o.zone for o in objs]
    perm = np.random.default_rng(seed).permutation(len(zones))
    return [dataclasses.replace(o, zone=zones[j]) for o, j in zip(objs, perm)]


@pytest.mark.parametrize("context", ["experience", "hybrid"])
def test_shuffling_zone_labels_leaves_experience_and_hybrid_tasks_unchanged(env, context, minilm):
    cat = list(env.unwrapped.catalogue)
    for seed in (0, 1):
        wrong = shuffled_zones(cat, seed)
        assert sum(a.zone != b.zone for a, b in zip(cat, wrong)) > 20
        kw = dict(n=20, seed=seed, context=context, env=env, encoder=minilm)
        a = ltlaux.generate_auxiliary_tasks(FOOD, cat, **kw)
        b = ltlaux.generate_auxiliary_tasks(FOOD, wrong, **kw)
        assert [str(t) for t in a] == [str(t) for t in b]
        assert [t.similarities for t in a] == [t.similarities for t in b]


def test_experience_context_also_ignores_descriptions_and_the_zone_grid(env):
    cat = list(env.unwrapped.catalogue)
    blank = [dataclasses.replace(o, description="x", zone="nowhere" if i % 2 else "elsewhere")
             for i, o in enumerate(cat)]
    a = cluster_objects(cat, context=ExperienceContext(env, explore_steps=4000, seed=3), seed=3, k=4)
    b = cluster_objects(blank, context=ExperienceContext(env, explore_steps=4000, seed=3), seed=3, k=4)
    assert np.array_equal(a.embeddings, b.embeddings) and np.array_equal(a.labels, b.labels)
    assert a.ari == 1.0  # the built-in house's rooms, found from exploration alone


def test_the_builtin_house_descriptions_give_the_same_twenty_tasks_for_seed_0(house, minilm):
    # pinned before contexts existed (commit c19ba3c): the paper's method is unchanged
    tasks = ltlaux.generate_auxiliary_tasks(FOOD, house, n=20, seed=0, encoder=minilm)
    again = ltlaux.generate_auxiliary_tasks(FOOD, house, n=20, seed=0, encoder=minilm, context="descriptions")
    assert [str(t) for t in tasks] == [str(t) for t in again]
    assert str(tasks[0]) == "F(fridge & F(stove & F(cooking_pot & F(kitchen_cabinet & F(microwave & F dining_table)))))"
    assert str(tasks[1]) == ("F(dining_table & F(kitchen_cabinet & F(dishwasher & F(microwave & F(fridge & "
                             "F cooking_pot)))))")
    assert zone_fidelity(tasks, house) == 1.0


def test_hybrid_cosine_is_the_weighted_sum_and_weight_bounds(env):
    cat = list(env.unwrapped.catalogue)
    sem = SemanticContext(encoder=HashingEncoder())
    exp = ExperienceContext(env, explore_steps=2000, seed=0)
    for w in (0.0, 0.25, 1.0):
        h = HybridContext(sem, exp, weight=w).vectors(cat)
        s, e = sem.vectors(cat).astype(float), exp.vectors(cat)
        s /= np.linalg.norm(s, axis=1, keepdims=True)
        assert np.allclose(h @ h.T, w * (s @ s.T) + (1 - w) * (e @ e.T), atol=1e-6)
    with pytest.raises(ConfigError, match=re.escape("expected a hybrid weight between 0 and 1, got 1.5")):
        HybridContext(sem, exp, weight=1.5)


def test_resolve_context_names_errors_and_default(env):
    assert resolve_context(None).context_id == "descriptions"
    assert resolve_context(None, env=env).context_id == "hybrid"  # the suite's best, when a house is given
    assert resolve_context("experience", env=env).context_id == "experience"
    ctx = ExperienceContext(env, explore_steps=100)
    assert resolve_context(ctx) is ctx
    with pytest.raises(ConfigError, match=re.escape("expected an environment (env=...) for context 'hybrid', got none")):
        resolve_context("hybrid")
    with pytest.raises(ConfigError, match=re.escape("expected either context='names' or source=, got both")):
        resolve_context("names", source="masked")
    with pytest.raises(ConfigError, match=re.escape(
            "expected a context 'descriptions', 'names', 'masked', 'experience', 'hybrid' or a context object, "
            "got int")):
        resolve_context(3)


def test_exploration_is_seeded_and_counts_its_steps(env):
    a, b = explore(env, 3000, seed=5), explore(env, 3000, seed=5)
    assert a.counts == b.counts and a.observations == b.observations
    c = explore(env, 3000, seed=6)
    assert c.counts != a.counts
    assert sum(sum(v.values()) for v in a.counts.values()) == 3000
    # systematic exploration covers the 4 actions of every reached cell before wandering
    assert a.tried() >= 0.95 * 4 * a.num_states
    P = transition_matrix(a)
    assert np.allclose(np.asarray(P.sum(axis=1)).ravel(), 1.0)
    with pytest.raises(ConfigError, match=re.escape("expected an exploration horizon >= 1 or None, got 0")):
        explore(env, 10, horizon=0)
    with pytest.raises(ConfigError, match=re.escape(
            "expected a successor-representation discount 0 < gamma < 1, got 1.0")):
        successor_features(a, ["fridge"], gamma=1.0)


def test_experience_through_any_gymnasium_env_with_a_labeller():
    import gymnasium

    lake = gymnasium.make("FrozenLake-v1", is_slippery=True)
    desc = lake.unwrapped.desc.astype(str)

    def labeller(obs, info):
        ch = desc.flat[int(obs)]
        return frozenset({"hole"} if ch == "H" else {"goal"} if ch == "G" else ())

    exp = explore(lake, 3000, seed=0, labeller=labeller, horizon=100)
    assert exp.seen_propositions == {"hole", "goal"} and exp.episodes > 10
    f = successor_features(exp, ["hole", "goal"])
    assert f.shape[0] == 2 and np.allclose(np.linalg.norm(f, axis=1), 1.0)
    with pytest.raises(ConfigError, match="expected a Gymnasium environment or a homegrid World to explore, got int"):
        explore(3, 10)


def test_catalogues_without_zones_still_generate(env):
    cat = [dataclasses.replace(o, zone="") for o in env.unwrapped.catalogue]
    cl = cluster_objects(cat, context="experience", env=env, seed=0)
    assert not cl.has_zones and np.isnan(cl.ari) and np.isnan(cl.zone_silhouette)
    assert 2 <= cl.k <= 8  # chosen by silhouette
    tasks = ltlaux.generate_auxiliary_tasks("F(fridge & F stove)", cat, n=5, seed=0, clusters=cl)
    assert len(tasks) == 5 and np.isnan(zone_fidelity(tasks, cat))
    given = cluster_objects(cat, context="experience", env=env, seed=0, k=4)
    assert given.k == 4
    semantic = [O(name=o.name, zone=None, description=o.description) for o in env.unwrapped.catalogue]
    assert len(ltlaux.generate_auxiliary_tasks("F fridge", semantic, n=3, encoder=HashingEncoder())) == 3


@pytest.mark.parametrize("house", ["annex", "flat", "school"])
def test_suite_houses_load_and_their_two_catalogues_agree(house):
    natural = homegrid.make(map_path=str(SUITE / house / "map.txt"), objects_path=str(SUITE / house / "objects.toml"))
    nozone = homegrid.make(map_path=str(SUITE / house / "map.txt"),
                           objects_path=str(SUITE / house / "objects_nozone.toml"))
    a, b = list(natural.unwrapped.catalogue), list(nozone.unwrapped.catalogue)
    assert 35 <= len(a) <= 60 and len(set(o.zone for o in a)) >= 4
    assert [(o.name, o.letter, o.zone, o.cells) for o in a] == [(o.name, o.letter, o.zone, o.cells) for o in b]
    from ltlaux.generation.descriptions import zone_words

    words = zone_words({o.zone for o in a}) + ("room",)
    pattern = re.compile(r"\b(" + "|".join(re.escape(w) for w in words) + r")s?\b", re.IGNORECASE)
    for o in b:
        own = o.name.replace("_", " ")
        assert not pattern.search(o.description.lower().replace(own, " ")), (o.name, o.description)


def test_context_benchmark_fast_setting_runs_and_writes_strict_json(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "context.py"), "--fast", "--json", "--houses", "builtin,annex",
         "--contexts", "descriptions,experience,hybrid", "--plot", str(tmp_path / "c.png")],
        capture_output=True, text=True, cwd=ROOT, timeout=600,
    )
    assert out.returncode == 0, out.stderr[-2000:]

    def no_constant(x):
        raise ValueError(f"non-strict JSON constant {x}")

    data = json.loads(out.stdout, parse_constant=no_constant)
    rows = {(r["house"], r["context"]): r for r in data["rows"]}
    assert set(rows) == {(h, c) for h in ("builtin", "annex") for c in ("descriptions", "experience", "hybrid")}
    for (h, c), r in rows.items():
        assert set(r["fidelity"]) == set(r["zones"]) | {"six"}
        if c in ("experience", "hybrid"):  # rooms found from exploration: every zone task stays in its zone
            assert all(v["median"] == 1.0 for v in r["fidelity"].values()), r["fidelity"]
            assert r["claim_c"]["explore_steps"] == data["settings"]["explore_steps"]
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_cli_generate_and_clusters_take_a_context(capsys):
    from ltlaux.cli import main

    annex = SUITE / "annex"
    code = main(["generate", "F(garden_hose & F compost_bin)", "--n", "3", "--context", "experience",
                 "--map", str(annex / "map.txt"), "--objects", str(annex / "objects_nozone.toml"),
                 "--explore-steps", "5000", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["config"]["context"] == "experience" and out["config"]["explore_steps"] == 5000
    assert out["same_zone"]["fraction"] == 1.0
    code = main(["clusters", "--encoder", "hashing", "--no-cache", "--context", "experience", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["experience"]["ari"] == 1.0 and out["experience"]["context"] == "experience"


@pytest.mark.parametrize("argv, message", [
    (["generate", "F fridge", "--context", "experience", "--map", "m.txt"],
     "expected --objects with --map (a map's letters are defined by its objects file), got --map alone"),
    (["generate", "F fridge", "--context", "names", "--map", "m.txt", "--objects", "o.toml"],
     "expected --map only with --context experience or hybrid (they explore the map; the other contexts read only "
     "--objects), got --context names"),
    (["generate", "F fridge", "--context", "names", "--source", "masked"],
     "expected either --context names or --source masked, got both"),
    (["generate", "F fridge", "--context", "experience", "--explore-steps", "0", "--encoder", "hashing"],
     "expected an exploration budget of steps >= 1, got 0"),
])
def test_cli_context_errors_are_one_line(argv, message, capsys):
    from ltlaux.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(message) and "\n" not in err, err


def test_generate_with_a_map_and_no_context_explores_it(capsys):
    # as the API with env=: a house to explore means the hybrid context (the issue: "got --context None")
    from ltlaux.cli import main

    code = main(["generate", "F(fridge & F stove)", "--map", "homegrid/data/house.txt", "--objects",
                 "homegrid/data/house_objects.toml", "--encoder", "hashing", "--n", "2", "--explore-steps", "2000",
                 "--no-progress", "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    assert json.loads(out.out)["config"]["context"] == "hybrid"
