"""Task templates: AST annotations and substitution on the graph."""

from __future__ import annotations

import re
from types import SimpleNamespace as O

import numpy as np
import pytest
from hypothesis import given

import automata
from ltlaux.generation.clustering import cluster_objects
from ltlaux.generation.embeddings import HashingEncoder
from ltlaux.errors import GenerationError
from ltlaux.generation.template import TaskTemplate, prop_nodes
from tests.strategies import gen_catalogue_and_formula, gen_catalogue_formula_and_mapping

CAT = [O(name=n, zone=z, description=f"{z} {n}") for n, z in [
    ("pot", "kitchen"), ("pan", "kitchen"), ("stove", "kitchen"),
    ("towel", "bath"), ("soap", "bath"), ("tub", "bath")]]


@given(gen_catalogue_and_formula())
def test_every_prop_node_carries_object_embedding_cluster(case):
    cat, text = case
    t = TaskTemplate.from_formula(text, cat, HashingEncoder(dim=32))
    nodes = prop_nodes(t.graph)
    assert {t.graph.nodes[n]["prop"] for n in nodes} == set(t.slots) == set(automata.propositions(t.formula))
    for n in nodes:
        d = t.graph.nodes[n]
        assert d["object"] == d["prop"]
        assert np.array_equal(d["embedding"], t.clusters.embedding(d["object"]))
        assert abs(np.linalg.norm(d["embedding"]) - 1.0) < 1e-5
        assert d["cluster"] == t.clusters.cluster_of(d["object"])
        assert d["zone"] == next(o.zone for o in cat if o.name == d["object"])


@given(gen_catalogue_formula_and_mapping())
def test_instantiate_on_the_graph_equals_rename(case):
    """Two routes to a substituted task: relabelled AST + from_graph vs automata.rename."""
    cat, text, mapping = case
    t = TaskTemplate.from_formula(text, cat, HashingEncoder(dim=32))
    assert set(mapping) == set(t.slots)
    assert t.instantiate(mapping) == automata.rename(t.formula, mapping)
    assert t.instantiate({}) == t.formula


def test_repeated_proposition_is_one_slot():
    t = TaskTemplate.from_formula("!towel U (pot & F (pot | towel))", CAT, HashingEncoder())
    assert t.slots == ("towel", "pot")
    assert len(t.nodes_of("pot")) == 2 and len(t.nodes_of("towel")) == 2
    assert t.instantiate({"pot": "pan"}) == automata.parse("!towel U (pan & F (pan | towel))")


def test_slot_accessors_match_the_clusters():
    t = TaskTemplate.from_formula("F(pot & F towel)", CAT, HashingEncoder())
    assert t.cluster("pot") == t.clusters.cluster_of("pot")
    assert np.array_equal(t.embedding("towel"), t.clusters.embedding("towel"))
    assert t.cluster("pot") != t.cluster("towel")


def test_unknown_proposition_and_constant_formula():
    with pytest.raises(GenerationError, match=re.escape(
            "expected propositions that name catalogue objects, got 'sofa' "
            "(catalogue: pot, pan, stove, towel, soap, tub)")):
        TaskTemplate.from_formula("F(pot & F sofa)", CAT, HashingEncoder())
    with pytest.raises(GenerationError, match=re.escape(
            "expected a task with at least one proposition, got '1'")):
        TaskTemplate.from_formula("true", CAT, HashingEncoder())


def test_given_clusters_are_reused_and_checked():
    cl = cluster_objects(CAT, HashingEncoder(), seed=0)
    t = TaskTemplate.from_formula("F pot", CAT, clusters=cl)
    assert t.clusters is cl
    with pytest.raises(GenerationError, match=re.escape(
            "expected clusters computed for this catalogue, got clusters of other objects")):
        TaskTemplate.from_formula("F pot", CAT[:3], clusters=cl)
