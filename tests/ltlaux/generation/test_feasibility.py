"""Which generated tasks an env can satisfy (``ltlaux.generation.feasibility``) and the task
families generation gives on envs without a catalogue.

Satisfiability is checked differentially: the DFA search of ``feasibility.satisfiable``
over ``ltlaux.envs.graphs`` against a search by LTLf progression over the env's own table
``P``, world arrays or exploration (``tests/ltlaux/product_bfs.py``).
"""

from __future__ import annotations

import warnings

import pytest
from hypothesis import given, settings

import automata
from ltlaux.envs.graphs import TransitionGraph, exact_graph
from ltlaux.envs.loading import make_env
from ltlaux.envs.office_tasks import OFFICE_FORMULAS
from ltlaux.envs.toy_text import cliff_walking_places, frozen_lake_places, taxi_places
from ltlaux.errors import GenerationError
from ltlaux.generation.baselines import random_sequential_tasks
from ltlaux.generation.experience import explore
from ltlaux.generation.feasibility import allowed, explored_graph, graph_of, satisfiable, slot_roles
from ltlaux.generation.embeddings import HashingEncoder
from ltlaux.generation.generate import generate_auxiliary_tasks
from tests.ltlaux.product_bfs import experience_reaches, progression_reaches, toy_text_reaches, world_reaches
from tests.strategies import automata_formulas, feasibility_graphs

LAKE = ("FrozenLake-v1", {"is_slippery": False}, frozen_lake_places)


# --- satisfiable: two routes -------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(graph=feasibility_graphs(), formula=automata_formulas(max_leaves=6))
def test_dfa_search_agrees_with_progression(graph, formula):
    letters, edges, starts = graph
    g = TransitionGraph.from_edges(letters, edges, starts)
    out = {}
    for s, t, e in set(edges):
        out.setdefault(s, []).append((t, frozenset(letters[t]), e))
    expected = progression_reaches([(s, frozenset(letters[s])) for s in set(starts)], lambda s: out.get(s, []), formula)
    assert satisfiable(formula, g) == expected


TASKS = ("F goal", "F(corner & F goal)", "F(goal & F corner)", "F(hole & F goal)", "F(mid & F hole)",
         "!hole U goal", "!hole U (corner & F goal)", "F(corner & F(mid & F goal))", "G !hole", "F corner & G !mid",
         "X[!] X[!] X[!] X[!] X[!] X[!] goal",
         "X[!] X[!] X[!] X[!] X[!] goal", "!goal U hole", "F(waypoint & F goal)", "F(fall & F goal)",
         "F(goal & F fall)", "F(top & F(fall & F waypoint))", "F(carrying & F delivered)",
         "F(delivered & F carrying)", "at_red & F(carrying & F at_blue)", "F(at_green & F(at_blue & F at_red))")


@pytest.mark.parametrize("env_id, args, labeller", [
    LAKE, ("FrozenLake-v1", {}, frozen_lake_places), ("CliffWalking-v1", {}, cliff_walking_places),
    ("Taxi-v4", {}, taxi_places)])
def test_exact_graph_agrees_with_progression_over_p(env_id, args, labeller):
    env = make_env(env_id, args)
    g = exact_graph(env, labeller)
    names = set().union(*g.letters)
    checked = 0
    for task in TASKS:
        if set(automata.propositions(automata.parse(task))) <= names:
            assert satisfiable(task, g) == toy_text_reaches(env, labeller, task), task
            checked += 1
    assert checked >= 4


def test_known_answers_on_the_lake():
    g = exact_graph(make_env(*LAKE[:2]), LAKE[2])
    assert [satisfiable(t, g) for t in TASKS[:13]] == [True, True, False, False, True, True, True, True, True, True,
                                                         True, False, True]


def test_arrays_and_exploration_agree_with_progression():
    from ltlaux.envs.loading import make_env as make

    office = make("OfficeWorld-v0")
    world = office.unwrapped.world
    g = graph_of(office)
    tasks = [*OFFICE_FORMULAS, "!g U (g & !g)", "F(n & F(n & X n))", "G !n", "F(a & F(b & F(c & F d)))",
             "!a U (f & (!a U (a & !a)))"]
    assert [satisfiable(t, g) for t in tasks] == [world_reaches(world, t) for t in tasks]
    assert not satisfiable("!g U (g & !g)", g)
    exp = explore(make_env(*LAKE[:2]), 3_000, seed=1, labeller=LAKE[2])
    lake = explored_graph(exp)
    for task in TASKS[:12]:
        assert satisfiable(task, lake) == experience_reaches(exp, task), task


def test_a_start_letter_counts():
    g = TransitionGraph.from_edges([frozenset({"a"}), frozenset()], [(0, 1, False)], [0])
    assert satisfiable("a", g) and not satisfiable("X[!] a", g) and satisfiable("F a", g)
    assert satisfiable("X a", g)                                         # weak next: the trace may end
    assert not satisfiable("a", TransitionGraph.from_edges([frozenset(), frozenset({"a"})], [(0, 1, True)], [0])) \
        and satisfiable("X a", TransitionGraph.from_edges([frozenset(), frozenset({"a"})], [(0, 1, True)], [0]))


def test_an_ending_transition_ends_the_path():
    g = TransitionGraph.from_edges([frozenset(), frozenset({"a"}), frozenset({"b"})],
                                   [(0, 1, True), (1, 2, False), (0, 2, False)], [0])
    assert satisfiable("F a", g) and satisfiable("F b", g)
    assert not satisfiable("F(a & F b)", g)
    assert satisfiable("F(a & F b)", TransitionGraph.from_edges(g.letters, [(0, 1, False), (1, 2, False)], [0]))


# --- roles ---------------------------------------------------------------------------------


def test_slot_roles():
    assert slot_roles("F(a & F b)") == {"a": "middle", "b": "final"}
    assert slot_roles("!hole U goal") == {"goal": "final", "hole": "avoid"}
    assert slot_roles("F a & F b") == {"a": "final", "b": "final"}        # either may come last
    assert slot_roles("F(a & X[!] b)") == {"a": "middle", "b": "final"}
    assert slot_roles("F(a & X b)") == {"a": "final", "b": "final"}      # weak next: a trace may end on a
    assert slot_roles("F(a & b)") == {"a": "middle", "b": "middle"}       # only together: neither alone ends it
    assert slot_roles(OFFICE_FORMULAS[0]) == {"f": "middle", "g": "final", "n": "avoid"}
    assert slot_roles("F(door & F(goal & F key))")["goal"] == "middle"


def test_allowed_is_the_documented_table():
    table = {(r, o, c): allowed(r, o, c) for r in ("avoid", "final", "middle") for o in (False, True)
             for c in (False, True)}
    assert [k for k, v in table.items() if v] == [
        ("avoid", False, False), ("avoid", True, True), ("final", False, False), ("final", False, True),
        ("final", True, False), ("final", True, True), ("middle", False, False), ("middle", True, False)]


# --- families on envs ------------------------------------------------------------------------


def lake_catalogue():
    from ltlaux.envs.loading import observed_catalogue

    return observed_catalogue(["corner", "goal", "hole", "mid"])


def test_lake_family_is_satisfiable_and_keeps_endings_last():
    env = make_env(*LAKE[:2])
    g = exact_graph(env, LAKE[2])
    with pytest.warns(UserWarning, match=r"^generated 2 of 4 auxiliary tasks: the template admits only 2 tasks this "
                                         r"env can satisfy \(4 objects; goal, hole end episodes, so they only take "
                                         r"final or avoided slots\)$"):
        tasks = generate_auxiliary_tasks("F(corner & F goal)", lake_catalogue(), n=4, graph=g, source="names",
                                         seed=0, encoder=HashingEncoder())
    texts = [str(t) for t in tasks]
    assert len(texts) == 2 and all(toy_text_reaches(env, LAKE[2], t) for t in texts)
    for t in tasks:
        f = automata.parse(str(t))
        middle = {p for p, r in slot_roles(f).items() if r == "middle"}
        assert not ({"hole", "goal"} & middle), str(t)
    # unchecked, the same request gives tasks the lake cannot satisfy
    unchecked = generate_auxiliary_tasks("F(corner & F goal)", lake_catalogue(), n=4, source="names", seed=0,
                                         encoder=HashingEncoder())
    assert sum(toy_text_reaches(env, LAKE[2], str(t)) for t in unchecked) < len(unchecked)


def test_avoid_slot_takes_an_object_of_its_kind():
    g = exact_graph(make_env(*LAKE[:2]), LAKE[2])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        tasks = generate_auxiliary_tasks("!hole U goal", lake_catalogue(), n=4, graph=g, source="names", seed=0,
                                         encoder=HashingEncoder())
    for t in tasks:
        avoided = [p for p, r in slot_roles(str(t)).items() if r == "avoid"]
        assert avoided and set(avoided) <= {"hole", "goal"}, str(t)


def test_env_gives_the_graph_by_default():
    from ltlaux.envs.examples import line_world

    w = line_world(4, start_label="key")
    cat = __import__("ltlaux.envs.loading", fromlist=["x"]).observed_catalogue(["goal", "key", "lamp"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        tasks = generate_auxiliary_tasks("F(key & F goal)", cat, n=3, env=w, source="names", seed=0,
                                         encoder=HashingEncoder())
    assert all(world_reaches(w, str(t)) for t in tasks) and not any("lamp" in str(t) for t in tasks)


def test_no_satisfiable_task_at_all():
    g = TransitionGraph.from_edges([frozenset(), frozenset({"a"})], [(0, 1, True)], [0])
    from ltlaux.envs.loading import observed_catalogue

    with pytest.warns(UserWarning, match="generated 0 of 2 auxiliary tasks"):
        assert generate_auxiliary_tasks("F(a & F b)", observed_catalogue(["a", "b"]), n=2, graph=g,
                                        source="names",
                                        encoder=HashingEncoder()) == []


def test_random_sequences_are_satisfiable_with_a_graph():
    env = make_env("CliffWalking-v1")
    g = exact_graph(env, cliff_walking_places)
    names = ["fall", "goal", "top", "waypoint"]
    with pytest.warns(UserWarning, match=r"^drew 9 of 12 random sequential tasks: only 9 sequences of 2 objects are "
                                         r"satisfiable in this env$"):
        tasks = random_sequential_tasks(names, 2, 12, seed=0, graph=g)
    assert len(tasks) == 9 and all(toy_text_reaches(env, cliff_walking_places, str(t)) for t in tasks)
    assert not any(str(t).startswith("F(goal") for t in tasks)
    with pytest.raises(GenerationError):
        random_sequential_tasks(names, 2, 13, seed=0)                  # without a graph: too many asked, as before


# --- the exploration sees what lies past the episode ends -----------------------------------


def test_exploration_does_not_aim_at_episode_ends():
    """States entered only by ending transitions have no action to try: the exploration
    must not keep steering into them (it did: 2-step episodes, half the lake unseen)."""
    exp = explore(make_env(*LAKE[:2]), 2_000, seed=1, labeller=LAKE[2])
    assert sorted(exp.observations) == list(range(16))
    assert exp.episodes < 400
    assert {frozenset({"mid"}), frozenset({"corner"}), frozenset({"goal"})} <= set(exp.labels)
