"""Auxiliary-task generation (eq. 5), its open choices, the baselines, and the CLI.

Property tests check that every generated task is the template under an injective
renaming: the same AST shape, the same formula by two routes (AST substitution vs
``automata.rename``), and a DFA isomorphic to the target's once letters are renamed.
"""

from __future__ import annotations

import json
import math
import re
from itertools import combinations
from types import SimpleNamespace as O

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings

import automata
from ltlaux.cli import main
from ltlaux.generation.embeddings import HashingEncoder, normalise_rows
from ltlaux.errors import ConfigError, GenerationError
from ltlaux.generation.tasks import AuxTask, count_distinct_tasks, format_formula
from ltlaux.generation.generate import generate_auxiliary_tasks
from ltlaux.generation.baselines import random_sequential_tasks, random_swap_tasks, sequence_formula
from ltlaux.generation.ucb import ucb_choice, ucb_ranking, ucb_scores
from ltlaux.generation.template import TaskTemplate
from tests.strictjson import strict_loads
from tests.strategies import (
    gen_catalogue_and_formula,
    gen_catalogue_formula_and_pools,
    gen_formulas,
    gen_generation_requests,
    gen_seeds,
    gen_sequence_requests,
)

FOOD = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"
CAT = [O(name=n, zone=z, description=f"{z} {n}") for n, z in [
    ("pot", "kitchen"), ("pan", "kitchen"), ("stove", "kitchen"),
    ("towel", "bath"), ("soap", "bath"), ("tub", "bath")]]


class FixedEncoder:
    """Returns given vectors for given texts (to hand-compute the selection)."""

    model_id = "fixed"

    def __init__(self, vectors):
        self.vectors = vectors

    def encode(self, texts):
        return normalise_rows(np.array([self.vectors[t] for t in texts]))


# -- eq. (5) by hand ---------------------------------------------------------------------


def test_ucb_scores_match_hand_computed_values():
    # sim + c * sqrt(ln N / n):  0.9 + 0.5*sqrt(ln 4 / 3) = 1.239889, 0.5 + 0.5*sqrt(ln 4) = 1.088705
    scores = ucb_scores(np.array([0.9, 0.5, 0.2]), np.array([3, 1, 0]), 4, 0.5)
    assert scores[0] == pytest.approx(1.239889, abs=1e-6)
    assert scores[1] == pytest.approx(1.088705, abs=1e-6)
    assert scores[2] == math.inf
    # N = 1: log 1 = 0, no bonus at all
    assert ucb_scores(np.array([0.3]), np.array([1]), 1, 10.0).tolist() == [0.3]


def test_ucb_choice_prefers_unseen_then_the_upper_bound():
    rng = np.random.default_rng(0)
    sims = np.array([0.9, 0.5, 0.2])
    assert ucb_choice(sims, np.array([3, 1, 0]), 4, 0.5, rng) == 2  # unseen first
    assert ucb_choice(sims, np.array([0, 1, 0]), 4, 0.5, rng) == 0  # most similar unseen
    # all seen: 0.9 + 0.1*sqrt(ln 10 / 8) = 0.9536 beats 0.5 + 0.1*sqrt(ln 10 / 1) = 0.6517
    assert ucb_choice(sims, np.array([8, 1, 1]), 10, 0.1, rng) == 0
    # a large c lets the bonus win: 0.9 + 2*0.5365 = 1.973 < 0.5 + 2*1.517 = 3.535
    assert ucb_choice(sims, np.array([8, 1, 1]), 10, 2.0, rng) == 1
    assert ucb_choice(sims, np.array([8, 1, 1]), 10, 2.0, rng, allowed=np.array([True, False, True])) == 2
    assert ucb_choice(sims, np.array([8, 1, 1]), 10, 2.0, rng, allowed=np.zeros(3, bool)) is None


def test_ties_are_broken_by_the_seeded_generator():
    sims, counts = np.array([0.4, 0.4, 0.4]), np.array([1, 1, 1])
    firsts = {int(ucb_ranking(sims, counts, 3, 0.5, np.random.default_rng(s))[0]) for s in range(30)}
    assert firsts == {0, 1, 2}
    again = [ucb_ranking(sims, counts, 3, 0.5, np.random.default_rng(5)).tolist() for _ in range(2)]
    assert again[0] == again[1]


def _hand_catalogue():
    # Gram matrix sim(a,b)=0.9, sim(a,c)=0.5, sim(b,c)=0.6 (positive definite)
    gram = np.array([[1.0, 0.9, 0.5], [0.9, 1.0, 0.6], [0.5, 0.6, 1.0]])
    vecs = np.linalg.cholesky(gram)
    cat = [O(name=n, zone="z", description=n) for n in "abc"]
    return cat, FixedEncoder(dict(zip("abc", vecs)))


def test_generation_follows_the_rule_step_by_step():
    """Hand trace of F(a & F b) over {a, b, c} (one cluster, c=0.25).

    trial 1: slot a ranks unseen b (0.9) > c (0.5); slot b ranks unseen a (0.9) > c (0.6): F(b & F a)
    trial 2: slot a: unseen c first; slot b: unseen c first, but c is taken, so a: F(c & F a)
    trial 3: slot a: both seen once, N=2, equal bonus, b wins on similarity; slot b: unseen c: F(b & F c)
    """
    cat, enc = _hand_catalogue()
    tasks = generate_auxiliary_tasks("F(a & F b)", cat, n=3, c=0.25, seed=0, encoder=enc)
    assert [format_formula(t.formula) for t in tasks] == ["F(b & F a)", "F(c & F a)", "F(b & F c)"]
    assert [t.trial for t in tasks] == [1, 2, 3]
    assert tasks[0].similarities == (("a", pytest.approx(0.9)), ("b", pytest.approx(0.9)))
    assert tasks[1].similarities == (("a", pytest.approx(0.5)), ("b", pytest.approx(0.9)))
    # only 3 injective renamings avoid each slot's own object: a 4th cannot exist
    with pytest.raises(GenerationError, match=re.escape(
            "expected 4 distinct auxiliary tasks, got a template that admits only 3 "
            "even with the whole catalogue of 3 objects as candidates")):
        generate_auxiliary_tasks("F(a & F b)", cat, n=4, c=0.25, encoder=enc)


def test_duplicates_move_the_last_slots_first():
    """Two slots that cycle in lockstep would repeat two tasks; the search reaches all four."""
    tasks = generate_auxiliary_tasks("F(pot & F towel)", CAT, n=4, seed=0, encoder=HashingEncoder())
    got = {(t.mapping["pot"], t.mapping["towel"]) for t in tasks}
    assert got == {("pan", "soap"), ("pan", "tub"), ("stove", "soap"), ("stove", "tub")}


def test_include_own_keeps_some_target_objects_but_never_the_target():
    cat = [O(name=f"k{i}", zone="kitchen", description=f"kitchen thing {i}") for i in range(5)]
    tasks = generate_auxiliary_tasks("F(k0 & F k1)", cat, n=12, include_own=True, encoder=HashingEncoder())
    assert any(t.mapping["k0"] == "k0" or t.mapping["k1"] == "k1" for t in tasks)
    assert all(t.formula != automata.parse("F(k0 & F k1)") for t in tasks)
    without = generate_auxiliary_tasks("F(k0 & F k1)", cat, n=12, encoder=HashingEncoder())
    assert all(t.mapping["k0"] != "k0" and t.mapping["k1"] != "k1" for t in without)


# -- properties: every task is the template under an injective renaming ----------------


def _letters(props):
    return [frozenset(c) for r in range(len(props) + 1) for c in combinations(props, r)]


def assert_dfa_is_renamed(target, aux, mapping):
    """compile_dfa(aux) is compile_dfa(target) with letters renamed: an isomorphism from the initial states."""
    dt, da = automata.compile_dfa(target), automata.compile_dfa(aux)
    assert set(da.propositions) == {mapping[p] for p in dt.propositions}
    letters = _letters(dt.propositions)
    tt = dt.table(letters)
    ta = da.table([frozenset(mapping[p] for p in letter) for letter in letters])
    pair = {dt.initial: da.initial}
    todo = [dt.initial]
    while todo:
        q = todo.pop()
        r = pair[q]
        assert dt.is_accepting(q) == da.is_accepting(r)
        for j in range(len(letters)):
            q2, r2 = int(tt[q, j]), int(ta[r, j])
            if q2 in pair:
                assert pair[q2] == r2
            else:
                pair[q2] = r2
                todo.append(q2)
    assert len(set(pair.values())) == len(pair) == dt.num_states == da.num_states


def _shape(graph, mapping=None):
    g = nx.DiGraph()
    for n, d in graph.nodes(data=True):
        label = ("prop", (mapping or {}).get(d["prop"], d["prop"])) if d["kind"] == "prop" else ("op", d["op"])
        g.add_node(n, label=label)
    for u, v, d in graph.edges(data=True):
        ordered = graph.nodes[u]["op"] not in ("&", "|", "<->", "xor")
        g.add_edge(u, v, index=d["index"] if ordered else None)
    return g


def assert_same_shape(target, aux, mapping):
    assert nx.is_isomorphic(
        _shape(automata.to_graph(target), mapping), _shape(automata.to_graph(aux)),
        node_match=lambda a, b: a["label"] == b["label"], edge_match=lambda a, b: a["index"] == b["index"])


@settings(max_examples=60)
@given(gen_generation_requests(max_seed=3))
def test_generated_tasks_are_injective_renamings_of_the_template(request_):
    cat, text, seed, include_own = request_
    target = automata.parse(text)
    names = {o.name for o in cat}
    tasks = generate_auxiliary_tasks(target, cat, n=2, seed=seed, encoder=HashingEncoder(dim=32),
                                     include_own=include_own)
    assert len({t.formula for t in tasks}) == 2
    for t in tasks:
        mapping = t.mapping
        assert set(mapping) == set(automata.propositions(target))
        assert len(set(mapping.values())) == len(mapping)  # injective
        assert set(automata.propositions(t.formula)) <= names
        assert t.formula != target
        assert include_own or all(a != b for a, b in mapping.items())
        assert dict(t.swaps) == {a: b for a, b in mapping.items() if a != b}
        assert t.formula == automata.rename(target, mapping)  # AST route == rename route
        assert_same_shape(target, t.formula, mapping)
        assert_dfa_is_renamed(target, t.formula, mapping)


@settings(max_examples=30)
@given(gen_catalogue_and_formula(), gen_seeds(5))
def test_same_seed_same_tasks(case, seed):
    cat, text = case
    a = generate_auxiliary_tasks(text, cat, n=2, seed=seed, encoder=HashingEncoder(dim=32))
    b = generate_auxiliary_tasks(text, cat, n=2, seed=seed, encoder=HashingEncoder(dim=32))
    assert [t.to_dict() for t in a] == [t.to_dict() for t in b]


@pytest.mark.parametrize("text", [
    "!pot U towel",                         # avoidance
    "F pot | F(towel & X soap)",            # disjunction
    "(!pot U (towel & (!soap U pan)))",     # nested until
    "G(pot -> F towel) & F stove",
])
def test_any_formula_shape(text):
    target = automata.parse(text)
    tasks = generate_auxiliary_tasks(target, CAT, n=3, seed=1, encoder=HashingEncoder())
    clusters = TaskTemplate.from_formula(target, CAT, HashingEncoder(), seed=1).clusters
    for t in tasks:
        assert_same_shape(target, t.formula, t.mapping)
        assert_dfa_is_renamed(target, t.formula, t.mapping)
        for p, obj in t.renaming:  # in-cluster choices, recorded honestly
            assert (clusters.cluster_of(obj) != clusters.cluster_of(p)) == (p in t.outside_cluster)
        assert dict(t.clusters) == {p: clusters.cluster_of(p) for p in t.mapping}
        for p, s in t.similarities:
            assert s == pytest.approx(float(clusters.embedding(p) @ clusters.embedding(t.mapping[p])), abs=1e-5)


# -- small clusters and impossible requests -----------------------------------------------


@settings(max_examples=40)
@given(gen_catalogue_formula_and_pools(max_props=3))
def test_count_distinct_tasks_matches_brute_force(case):
    from itertools import product

    cat, text, pools = case
    target = automata.parse(text)
    slots = list(automata.propositions(target))
    assert len(pools) == len(slots)
    brute = {automata.rename(target, dict(zip(slots, objs))) for objs in product(*pools)
             if len(set(objs)) == len(objs)} - {target}
    build = lambda m: automata.rename(target, m)  # noqa: E731
    assert count_distinct_tasks(build, slots, pools, target, limit=10_000) == len(brute)
    assert count_distinct_tasks(build, slots, pools, target, limit=1) == min(1, len(brute))



def _small_cluster_catalogue():
    return [O(name="pot", zone="kitchen", description="kitchen cooking pot"),
            O(name="pan", zone="kitchen", description="kitchen cooking pan"),
            O(name="towel", zone="bath", description="bath towel washing"),
            O(name="soap", zone="bath", description="bath soap washing"),
            O(name="tub", zone="bath", description="bath tub washing"),
            O(name="sink", zone="bath", description="bath sink washing")]


def test_small_cluster_falls_back_to_the_nearest_outside_objects():
    cat = _small_cluster_catalogue()
    enc = HashingEncoder(dim=64)
    tasks = generate_auxiliary_tasks("F pot", cat, n=3, encoder=enc)
    cl = TaskTemplate.from_formula("F pot", cat, enc).clusters
    assert cl.members(cl.cluster_of("pot")) == ("pot", "pan")
    assert tasks[0].mapping == {"pot": "pan"} and tasks[0].outside_cluster == ()
    outside = [n for n in cl.names if cl.cluster_of(n) != cl.cluster_of("pot")]
    nearest = sorted(outside, key=lambda n: (-float(cl.embedding("pot") @ cl.embedding(n)), cl.names.index(n)))[:2]
    assert sorted(t.mapping["pot"] for t in tasks[1:]) == sorted(nearest)
    assert all(t.outside_cluster == ("pot",) for t in tasks[1:])


def test_fallback_disabled_raises():
    cat = _small_cluster_catalogue()
    with pytest.raises(GenerationError, match=re.escape(
            "expected clusters with at least 2 candidates, got smaller clusters for pot (fallback disabled)")):
        generate_auxiliary_tasks("F pot", cat, n=1, encoder=HashingEncoder(dim=64), fallback=False)
    with pytest.raises(GenerationError, match=re.escape(
            "expected 9 distinct auxiliary tasks, got a template whose clusters admit only 3 (fallback disabled)")):
        generate_auxiliary_tasks("F towel", cat, n=9, encoder=HashingEncoder(dim=64), fallback=False)


def test_commutative_renamings_are_not_counted_twice():
    cat = [O(name=n, zone="z", description=n) for n in "abc"]
    # F a & F b: {a,b}->{b,a} is the target again; with own objects excluded only 2 tasks exist
    with pytest.raises(GenerationError, match=re.escape(
            "expected 3 distinct auxiliary tasks, got a template that admits only 2 ")):
        generate_auxiliary_tasks("F a & F b", cat, n=3, encoder=HashingEncoder())
    assert len(generate_auxiliary_tasks("F a & F b", cat, n=2, encoder=HashingEncoder())) == 2


def test_argument_errors():
    with pytest.raises(ConfigError, match=re.escape("expected a number of tasks n >= 0, got -1")):
        generate_auxiliary_tasks("F pot", CAT, n=-1, encoder=HashingEncoder())
    with pytest.raises(ConfigError, match=re.escape("expected an exploration weight c >= 0, got -0.5")):
        generate_auxiliary_tasks("F pot", CAT, c=-0.5, encoder=HashingEncoder())
    with pytest.raises(ConfigError, match=re.escape("expected min_candidates >= 1, got 0")):
        generate_auxiliary_tasks("F pot", CAT, min_candidates=0, encoder=HashingEncoder())
    assert generate_auxiliary_tasks("F pot", CAT, n=0, encoder=HashingEncoder()) == []


def test_c_zero_still_gives_distinct_tasks():
    tasks = generate_auxiliary_tasks("F(pot & F towel)", CAT, n=4, c=0.0, encoder=HashingEncoder())
    assert len({t.formula for t in tasks}) == 4


@given(gen_formulas(["kitchen_cabinet", "a", "b_c"], max_leaves=6))
def test_format_formula_parses_back(text):
    f = automata.parse(text)
    assert automata.parse(format_formula(f)) == f
    assert not re.search(r"[FGX][a-z]", format_formula(f).replace("X[!]", "X"))


def test_auxtask_to_dict_is_json():
    t = AuxTask(formula=automata.parse("F b"), renaming=(("a", "b"), ("c", "c")), similarities=(("a", 0.5),),
                clusters=(("a", 1),))
    d = json.loads(json.dumps(t.to_dict()))
    assert d["swaps"] == [["a", "b"]] and d["formula"] == "F b" and d["clusters"] == {"a": 1}


# -- baselines ---------------------------------------------------------------------------


@given(gen_sequence_requests(max_length=4, max_n=5, max_seed=100))
def test_random_sequential_tasks(request_):
    length, n, seed = request_
    names = [f"o{i}" for i in range(5)]
    tasks = random_sequential_tasks(names, length, n, seed)
    assert len({t.formula for t in tasks}) == n
    for t in tasks:
        seq = [p for p in _sequence(t.formula)]
        assert len(seq) == length == len(set(seq)) and set(seq) <= set(names)
        assert t.formula == sequence_formula(seq) and t.method == "random-sequential"
    assert [t.formula for t in tasks] == [t.formula for t in random_sequential_tasks(names, length, n, seed)]


def _sequence(f):
    """Read F(p1 & F(p2 & ... F pk)) back into [p1, ..., pk] from the AST (independent of sequence_formula)."""
    g = automata.to_graph(f)
    node, out = g.graph["root"], []
    while True:
        assert g.nodes[node] == {"kind": "op", "op": "F"}
        (body,) = g.successors(node)
        if g.nodes[body]["kind"] == "prop":
            return out + [g.nodes[body]["prop"]]
        assert g.nodes[body]["op"] == "&"
        kids = list(g.successors(body))
        props = [k for k in kids if g.nodes[k]["kind"] == "prop"]
        (rest,) = [k for k in kids if g.nodes[k]["kind"] != "prop"]
        (p,) = props
        out.append(g.nodes[p]["prop"])
        node = rest


def test_random_sequential_exclude_and_errors():
    names = ["a", "b"]
    tasks = random_sequential_tasks(names, 2, 1, seed=0, exclude=["F(a & F b)"])
    assert tasks[0].formula == automata.parse("F(b & F a)")
    with pytest.raises(GenerationError, match=re.escape(
            "expected 2 distinct sequences of 2 of 2 objects, got only 1 possible")):
        random_sequential_tasks(names, 2, 2, seed=0, exclude=["F(a & F b)"])
    with pytest.raises(ConfigError, match=re.escape("expected a sequence length between 1 and 2, got 3")):
        random_sequential_tasks(names, 3, 1)


@given(gen_catalogue_and_formula(), gen_seeds(50))
def test_random_swap_tasks_are_renamings(case, seed):
    cat, text = case
    target = automata.parse(text)
    tasks = random_swap_tasks(target, cat, 2, seed)
    assert len({t.formula for t in tasks}) == 2
    for t in tasks:
        assert t.formula != target and len(set(t.mapping.values())) == len(t.mapping)
        assert t.formula == automata.rename(target, t.mapping) and t.method == "random-swap"
    assert [t.formula for t in tasks] == [t.formula for t in random_swap_tasks(target, cat, 2, seed)]


def test_random_swap_errors():
    with pytest.raises(GenerationError, match=re.escape(
            "expected 3 distinct auxiliary tasks, got a template that admits only 2 with the catalogue of 3 objects")):
        random_swap_tasks("F a", ["a", "b", "c"], 3)
    with pytest.raises(GenerationError, match=re.escape(
            "expected propositions that name catalogue objects, got 'z'")):
        random_swap_tasks("F z", ["a", "b"], 1)


# -- the food task on the default house (real MiniLM) ------------------------------------


# the minilm and house fixtures are in tests/ltlaux/conftest.py


def _same_zone(tasks, house):
    zone = {o.name: o.zone for o in house}
    swaps = [(a, b) for t in tasks for a, b in t.swaps]
    return sum(zone[a] == zone[b] for a, b in swaps), len(swaps)


@pytest.mark.slow
def test_food_task_swaps_stay_in_the_zone(minilm, house, record_property):
    tasks = generate_auxiliary_tasks(FOOD, house, n=20, seed=0, encoder=minilm)
    same, total = _same_zone(tasks, house)
    names_same, names_total = _same_zone(
        generate_auxiliary_tasks(FOOD, house, n=20, seed=0, encoder=minilm, source="names"), house)
    record_property("same_zone_descriptions", same / total)
    print(f"\nfood task, 20 tasks: {same}/{total} swapped-in objects in the replaced object's zone "
          f"with descriptions ({same / total:.1%}); names only {names_same}/{names_total} "
          f"({names_same / names_total:.1%})")
    assert len({t.formula for t in tasks}) == 20
    assert all(t.formula != automata.parse(FOOD) for t in tasks)
    assert same / total >= 0.9
    for t in tasks:
        assert_dfa_is_renamed(automata.parse(FOOD), t.formula, t.mapping)


@pytest.mark.slow
def test_cli_generate_prints_the_food_tasks(minilm, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("LTLAUX_CACHE", str(minilm.cache.directory))
    assert main(["generate", FOOD, "--n", "20", "--json"]) == 0
    out = strict_loads(capsys.readouterr().out)
    assert len(out["tasks"]) == 20 and out["config"]["n"] == 20
    assert out["same_zone"]["fraction"] >= 0.9
    assert main(["generate", FOOD, "--n", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"target: {format_formula(automata.parse(FOOD))}"
    assert [ln.split(". ")[0] for ln in lines[2:] if ln[:1].isdigit()] == ["1", "2", "3"]
    assert lines[-1].startswith("swapped-in objects in the zone of the object they replace: 18/18")


def test_cli_generate_source_choice(capsys):
    def tasks(*extra):
        assert main(["generate", "F(fridge & F stove)", "--n", "3", "--encoder", "hashing", "--no-cache", "--json",
                     *extra]) == 0
        out = strict_loads(capsys.readouterr().out)
        return out["config"]["source"], [t["formula"] for t in out["tasks"]]

    import homegrid

    house = homegrid.make().unwrapped.catalogue
    for source in ("descriptions", "names", "masked"):
        expected = [str(t) for t in generate_auxiliary_tasks("F(fridge & F stove)", house, n=3, source=source,
                                                             encoder=HashingEncoder())]
        assert tasks("--source", source) == (source, expected)
    assert tasks("--names-only") == tasks("--source", "names")
    assert main(["generate", "F fridge", "--encoder", "hashing", "--names-only", "--source", "masked"]) == 2
    assert "expected --names-only or --source, got both (--source masked)" in capsys.readouterr().err


def test_cli_generate_user_errors(capsys, tmp_path):
    objects = tmp_path / "o.toml"
    objects.write_text('[[object]]\nname = "cup"\nletter = "C"\nzone = "kitchen"\ndescription = "A cup."\n'
                       '[[object]]\nname = "pan"\nletter = "P"\nzone = "kitchen"\ndescription = "A pan."\n')
    assert main(["generate", "F(cup & F sofa)", "--objects", str(objects), "--encoder", "hashing"]) == 2
    assert "expected propositions that name catalogue objects, got 'sofa'" in capsys.readouterr().err
    assert main(["generate", "F cup", "--objects", str(objects), "--encoder", "hashing", "--n", "1",
                 "--json"]) == 0
    out = strict_loads(capsys.readouterr().out)
    assert [t["formula"] for t in out["tasks"]] == ["F pan"]
    assert main(["generate", "F(cup", "--objects", str(objects), "--encoder", "hashing"]) == 2
    assert "error:" in capsys.readouterr().err


# -- benchmarks/generate.py runs and reports every number -----------------------------------


def _generate_benchmark():
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[3] / "benchmarks" / "generate.py"
    spec = importlib.util.spec_from_file_location("generate_benchmark", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _check_benchmark_report(report, encoder):
    seconds = {"encode_uncached", "encode_cached", "generate", "generate_api", "template", "select", "random_swap"}
    ratios = {"encode_uncached_over_cached", "api_over_split_generate", "generate_over_random_swap"}
    if encoder == "minilm":
        seconds |= {"import", "model_load"}
        ratios |= {"import_over_generate", "model_load_over_generate", "import_and_load_over_generate"}
    assert (report["repeats"], report["encoder"], report["n_objects"], report["n_tasks"]) == (1, encoder, 44, 20)
    assert set(report["seconds"]) == seconds and set(report["ratios"]) == ratios
    assert all(v > 0 and math.isfinite(v) for v in [*report["seconds"].values(), *report["ratios"].values()])
    s, shares = report["seconds"], report["shares_of_generate"]
    assert s["template"] + s["select"] == pytest.approx(s["generate"])  # the parts add up to the call
    assert shares["template"] + shares["select"] == pytest.approx(1.0) and 0 < shares["template"] < 1
    assert report["ratios"]["generate_over_random_swap"] == pytest.approx(s["generate"] / s["random_swap"])


def test_generate_benchmark_smoke_with_the_hashing_encoder(capsys):
    bench = _generate_benchmark()
    assert bench.main(["--encoder", "hashing", "--repeats", "1", "--json"]) == 0
    _check_benchmark_report(strict_loads(capsys.readouterr().out), "hashing")
    assert bench.main(["--encoder", "hashing", "--repeats", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 + 7
    assert all(re.search(r"\d\.\d{4}  \S.*(x|of)", ln) for ln in lines[2:]), lines  # every row has a ratio


@pytest.mark.slow
def test_generate_benchmark_smoke_with_minilm(capsys):
    bench = _generate_benchmark()
    assert bench.main(["--repeats", "1", "--json"]) == 0
    _check_benchmark_report(strict_loads(capsys.readouterr().out), "minilm")
