"""Transition graphs of envs (``ltlaux.envs.graphs``): exact from toy-text ``P`` and world arrays."""

from __future__ import annotations

import numpy as np
import pytest

from ltlaux.envs.examples import line_world
from ltlaux.envs.graphs import TransitionGraph, exact_graph
from ltlaux.envs.labelling import frozen_lake_labeller
from ltlaux.envs.loading import make_env
from ltlaux.envs.toy_text import cliff_walking_places, frozen_lake_places, taxi_places


def edges(g: TransitionGraph) -> set[tuple[int, int, bool]]:
    return {(s, t, e) for s in range(g.num_states) for t, e in g.successors(s)}


def state_edges(g: TransitionGraph) -> set[tuple[int, int, bool]]:
    """The edges between env states (``P``'s), not node numbers."""
    return {(g.states[s], g.states[t], e) for s, t, e in edges(g)}


def test_frozen_lake_graph_is_the_table_p():
    env = make_env("FrozenLake-v1", {"is_slippery": False})
    g = exact_graph(env, frozen_lake_places)
    table = env.unwrapped.P
    # one node per state: this labeller reads the state only
    assert g.num_states == 16 and g.source == "P" and g.exact and g.states[g.starts[0]] == 0
    assert sorted(g.states) == list(range(16))
    expected = {(s, t, bool(term)) for s in range(16) for outs in table[s].values() for p, t, _, term in outs if p > 0}
    assert state_edges(g) == expected
    node = {s: i for i, s in enumerate(g.states)}
    assert g.letters[node[3]] == {"corner"} and g.letters[node[10]] == {"mid"} and g.letters[node[15]] == {"goal"}
    assert g.terminal_propositions == {"hole", "goal"}


def test_slippery_lake_has_the_graph_of_the_deterministic_one():
    """Some action reaches every cell a slip reaches: the edges say what some path can do."""
    g = exact_graph(make_env("FrozenLake-v1"), frozen_lake_labeller)
    det = exact_graph(make_env("FrozenLake-v1", {"is_slippery": False}), frozen_lake_labeller)
    assert state_edges(det) == state_edges(g)
    assert (0, 4, False) in state_edges(g) and (0, 1, False) in state_edges(g) and (0, 5, False) not in state_edges(g)


def test_a_fall_gives_a_state_a_second_node():
    """CliffWalking's fall: back to the start with reward -100, the start entered with ``fall``."""
    g = exact_graph(make_env("CliffWalking-v1"), cliff_walking_places)
    assert len(g.starts) == 1 and g.letters[g.starts[0]] == frozenset() and g.states[g.starts[0]] == 36
    fallen = [i for i, l in enumerate(g.letters) if l == {"fall"}]
    assert [g.states[i] for i in fallen] == [36]   # the start, entered by a fall
    assert g.num_states == 38 + 1                  # 48 cells but the 10 of the cliff, and the start once more
    assert "fall" not in g.terminal_propositions and g.terminal_propositions == {"goal"}


def test_taxi_starts_vary():
    g = exact_graph(make_env("Taxi-v4"), taxi_places)
    env = make_env("Taxi-v4")
    assert len(g.starts) == int(np.count_nonzero(env.unwrapped.initial_state_distrib)) == 300
    assert {"at_red", "at_green", "at_yellow", "at_blue"} <= set().union(*(g.letters[s] for s in g.starts))
    assert g.terminal_propositions == {"delivered"}


def test_world_arrays_graph():
    w = line_world(4)
    g = exact_graph(w)
    assert g.source == "arrays" and g.starts == (w.start,) and g.states == tuple(range(4))
    assert edges(g) == {(s, int(t), False) for s in range(4) for t in w.next_cell[s]}
    assert exact_graph(w, frozen_lake_labeller) is None        # a labeller is not the world's labels


def test_envs_without_dynamics_have_no_exact_graph():
    from ltlaux.envs.examples import Opaque, kitchen

    assert exact_graph(Opaque(kitchen())) is None
    assert exact_graph(make_env("CartPole-v1")) is None


def test_from_edges_merges_duplicates_and_keeps_both_endings():
    g = TransitionGraph.from_edges([frozenset(), frozenset({"a"})], [(0, 1, True), (0, 1, False), (0, 1, True)], [0])
    assert g.successors(0) == [(1, False), (1, True)] and g.successors(1) == []
    # 'a' is also entered without the episode ending: not terminal
    assert g.terminal_propositions == frozenset()


def test_terminal_propositions_exclude_what_a_start_shows():
    g = TransitionGraph.from_edges([frozenset({"a"}), frozenset({"a"})], [(0, 1, True)], [0])
    assert g.terminal_propositions == frozenset()


@pytest.mark.parametrize("env_id", ["FrozenLake-v1", "Taxi-v4", "CliffWalking-v1"])
def test_every_node_is_reachable_from_a_start(env_id):
    labeller = {"FrozenLake-v1": frozen_lake_places, "Taxi-v4": taxi_places,
                "CliffWalking-v1": cliff_walking_places}[env_id]
    g = exact_graph(make_env(env_id), labeller)
    seen, stack = set(g.starts), list(g.starts)
    while stack:
        for t, _ in g.successors(stack.pop()):
            if t not in seen:
                seen.add(t)
                stack.append(t)
    assert seen == set(range(g.num_states))
