"""The merged automaton states of both learners: relabelled rows against each task's own automaton, growth."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from automata import compile_dfa, reward_machine
from ltlaux.errors import ConfigError
from ltlaux.learning.states import TaskStates, build_states
from ltlaux.learning.transitions import state_key_of
from tests.strategies import automata_formulas, automata_letters


def reference_rows(space: TaskStates, letters: list[frozenset[str]]) -> list[list[tuple[int, int, float, bool]]]:
    """For every letter, ``(u, u', reward, done)`` of every non-terminal state of every task,
    from each task's :class:`automata.RewardMachine` ``step`` (no tables): the reference."""
    out = []
    machines = [reward_machine(d) for d in space.automata]
    for letter in letters:
        rows = []
        for t, rm in enumerate(machines):
            for q in range(rm.num_states):
                u = space.state_of(state_key_of(space.automata[t], t, q))
                if bool(rm.terminal[q]) or u is None:
                    continue
                q2, r, done = rm.step(q, letter)
                v = space.accept_id if done and r > 0 else space.dead_id if done else space.state_of(
                    state_key_of(space.automata[t], t, q2))
                rows.append((u, int(v), float(r), bool(done)))
        out.append(rows)
    return out


def _check(space: TaskStates, letters: list[frozenset[str]]) -> int:
    cols = np.array([space.column(l) for l in letters])   # columns built lazily, in any order
    next_u, reward, done = space.relabel(cols)
    compared = 0
    for i, rows in enumerate(reference_rows(space, letters)):
        for u, u2, r, d in rows:
            assert (int(next_u[u, i]), float(reward[u, i]), bool(done[u, i])) == (u2, r, d)
            compared += 1
        assert {u for u, *_ in rows} == set(range(space.num_states))   # every state is some task's state
    return compared


@settings(max_examples=60)
@given(st.lists(automata_formulas(max_leaves=5), min_size=1, max_size=4),
       st.lists(automata_letters(), min_size=1, max_size=8))
def test_relabelling_matches_the_reward_machines(formulas, letters) -> None:
    _check(TaskStates.from_tasks(formulas), letters)


def test_relabelling_matches_on_seeded_random_transitions_of_many_tasks() -> None:
    rng = np.random.default_rng(0)
    props = ("a", "b", "c", "d")
    tasks = []
    for _ in range(12):
        objs = [str(p) for p in rng.choice(props, 3, replace=False)]
        tasks.append(f"F({objs[0]} & F({objs[1]} & F {objs[2]}))")
    tasks += ["G !a & F b", "!c U d", "F(a & X[!] b)"]
    space = TaskStates.from_tasks(tasks)
    letters = [frozenset(p for p in props if rng.random() < 0.3) for _ in range(200)]
    per_letter = sum(int(not (bool(d.accepting[q]) or bool(d.dead[q]))) for d in space.automata
                     for q in range(d.num_states))
    assert _check(space, letters) == 200 * per_letter


def test_equal_residuals_of_different_tasks_are_one_state() -> None:
    space = TaskStates.from_tasks(["F(a & F b)", "F b", "F(c & F b)"])
    assert space.residuals == ("F(a & Fb)", "Fb", "F(c & Fb)") and space.num_states == 3


def test_a_new_letter_adds_one_column_and_keeps_the_old_ones() -> None:
    space = TaskStates.from_tasks(["F(a & F b)"])
    c0 = space.column(frozenset({"a"}))
    before = space.delta.copy()
    c1 = space.column(frozenset({"a", "b"}))
    assert (c0, c1) == (0, 1) and space.delta.shape == (2, 2)
    assert np.array_equal(space.delta[:, :1], before)
    assert space.delta[:, 1].tolist() == [2, 2]    # {a, b} satisfies F(a & F b) at once (F includes now)


@settings(max_examples=40)
@given(st.lists(automata_formulas(max_leaves=5), min_size=1, max_size=3),
       st.lists(automata_letters(), min_size=2, max_size=8, unique=True))
def test_growing_letter_by_letter_equals_building_at_once(formulas, letters) -> None:
    """The reachable closure grown one letter at a time keeps every id it gave and ends up
    with the same states, transitions and rewards (by key) as one built over all letters."""
    automata = [compile_dfa(f) for f in formulas]
    texts = [str(f) for f in formulas]
    letters = [frozenset(l) for l in letters]
    whole = build_states(automata, texts, letters, start_letter=0)
    grown = build_states(automata, texts, letters[:1], start_letter=0)
    for letter in letters[1:]:
        keys = grown.keys
        old = grown.delta.copy()
        grown.column(letter)
        assert grown.keys[:len(keys)] == keys                                 # ids never change
        moved = np.where(old >= len(keys), old - len(keys) + grown.num_states, old)
        assert np.array_equal(grown.delta[:len(keys), :old.shape[1]], moved)
    assert set(grown.keys) == set(whole.keys)
    for key in whole.keys:
        u, v = whole.state_of(key), grown.state_of(key)
        for letter in letters:
            a = whole.delta[u, whole.column(letter)]
            b = grown.delta[v, grown.column(letter)]
            name = lambda s, x: s.keys[x] if x < s.num_states else ("accept", "dead")[x - s.num_states]  # noqa: E731
            assert name(whole, a) == name(grown, b)
            assert whole.reward[u, whole.column(letter)] == grown.reward[v, grown.column(letter)]
    assert [whole.keys[u] if u < whole.num_states else u - whole.num_states for u in whole.task_start] == \
        [grown.keys[u] if u < grown.num_states else u - grown.num_states for u in grown.task_start]


def test_a_start_label_never_seen_adds_the_states_it_leads_to() -> None:
    tasks = ["F(a & F b)", "!a U b"]
    s = build_states([compile_dfa(t) for t in tasks], tasks, [frozenset()], start_letter=0)
    assert s.keys[0] == compile_dfa("F(a & F b)").residual_key(0) and s.num_states == 2
    starts = s.start_states(frozenset({"a"}))         # after a: F b for the first task; !a U b dies
    assert s.keys[starts[0]] == compile_dfa("F b").residual_key(0) and starts[1] == s.dead_id
    assert s.num_states == 3


def test_no_task_is_an_error_and_a_restored_space_cannot_grow_without_automata() -> None:
    with pytest.raises(ConfigError, match="expected at least one task, got none"):
        TaskStates.from_tasks([])
    s = TaskStates.from_tasks(["F a"], letters=[()])
    bare = TaskStates(keys=s.keys, residuals=s.residuals, letters=s.letters, delta=s.delta, tasks=s.tasks,
                      task_start=s.task_start, task_states=s.task_states)
    assert bare.column(frozenset()) == 0
    with pytest.raises(ConfigError, match="expected the tasks' automata to add a letter or a start state"):
        bare.column(frozenset({"a"}))
