"""Vectorised relabelling against a plain-Python reward-machine reference."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlaux.learning.deep import StateSpace, relabel, relabel_reference
from ltlaux.errors import ConfigError
from tests.strategies import automata_formulas, automata_letters


def _check(space: StateSpace, letters: list[frozenset[str]]) -> int:
    """Compare every state of every task on every letter; return the rows compared."""
    cols = np.array([space.column(l) for l in letters])   # columns built lazily, in any order
    next_u, reward, done = relabel(space, cols)
    reference = relabel_reference(space, letters)
    compared = 0
    for i, rows in enumerate(reference):
        for u, u2, r, d in rows:
            assert int(next_u[u, i]) == u2
            assert float(reward[u, i]) == r
            assert bool(done[u, i]) == d
            compared += 1
        # every merged state is some task's state, so the reference covers every row
        assert {u for u, *_ in rows} == set(range(space.num_states))
    return compared


@settings(max_examples=60)
@given(st.lists(automata_formulas(max_leaves=5), min_size=1, max_size=4),
       st.lists(automata_letters(), min_size=1, max_size=8))
def test_relabelling_matches_the_reward_machines(formulas, letters) -> None:
    space = StateSpace.from_tasks(formulas)
    _check(space, letters)


def test_relabelling_matches_on_seeded_random_transitions_of_many_tasks() -> None:
    rng = np.random.default_rng(0)
    props = ("a", "b", "c", "d")
    tasks = []
    for _ in range(12):
        objs = [str(p) for p in rng.choice(props, 3, replace=False)]
        tasks.append(f"F({objs[0]} & F({objs[1]} & F {objs[2]}))")
    tasks += ["G !a & F b", "!c U d", "F(a & X[!] b)"]
    space = StateSpace.from_tasks(tasks)
    letters = [frozenset(p for p in props if rng.random() < 0.3) for _ in range(200)]
    assert _check(space, letters) == 200 * sum(
        int((space.task_states[t][q] < space.num_states))
        for t, d in enumerate(space.dfas) for q in range(len(space.task_states[t]))
        if not (bool(d.accepting[q]) or bool(d.dead[q]))
    )


def test_equal_residuals_of_different_tasks_are_one_state() -> None:
    space = StateSpace.from_tasks(["F(a & F b)", "F b", "F(c & F b)"])
    assert space.residuals == ("F(a & Fb)", "Fb", "F(c & Fb)")
    assert space.num_states == 3


def test_a_new_letter_adds_one_column_and_keeps_the_old_ones() -> None:
    space = StateSpace.from_tasks(["F(a & F b)"])
    c0 = space.column(frozenset({"a"}))
    before = space.delta.copy()
    c1 = space.column(frozenset({"a", "b"}))
    assert (c0, c1) == (0, 1) and space.delta.shape == (2, 2)
    assert np.array_equal(space.delta[:, :1], before)
    assert space.delta[:, 1].tolist() == [2, 2]    # {a, b} satisfies F(a & F b) at once (F includes now)


def test_no_task_is_an_error() -> None:
    with pytest.raises(ConfigError, match="expected at least one task, got none"):
        StateSpace.from_tasks([])
