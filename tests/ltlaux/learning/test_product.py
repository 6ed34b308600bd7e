"""The policy bank: sharing by residual key, terminal states, delta against dfa.step."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings

import automata
import homegrid
from ltlaux.errors import ConfigError
from ltlaux.learning import build_bank, early_acceptance
from ltlaux.learning.trainer import Trainer
from tests.ltlaux.learning.tasks import sequence
from tests.strategies import automata_cosafe_formulas, automata_formulas, learn_tasks

LETTERS = (frozenset(), frozenset({"a"}), frozenset({"b"}), frozenset({"c"}), frozenset({"d"}))


def _bank(formulas, letters=LETTERS, start_letter=0):
    dfas = [automata.compile_dfa(automata.parse(f)) for f in formulas]
    return build_bank(dfas, formulas, letters, start_letter=start_letter, num_cells=3, num_actions=4)


def test_common_suffixes_share_states():
    bank = _bank(["F(a & F(b & F c))", "F(d & F(b & F c))"])
    # each task has 3 non-terminal states; F(b & F c) and F c are common
    assert [len(s) for s in bank.task_states] == [3, 3]
    assert bank.sharing() == {"per_task_total": 6, "distinct": 4, "shared": 2}
    assert set(bank.task_states[0]) & set(bank.task_states[1]) == {
        bank.state_of(automata.compile_dfa(automata.parse("F(b & F c)")).residual_key(0)),
        bank.state_of(automata.compile_dfa(automata.parse("F c")).residual_key(0)),
    }


def test_suffix_task_adds_no_state_and_duplicates_merge():
    bank = _bank(["F(a & F(b & F c))", "F(b & F c)", "F c", "F(a & F(b & F c))"])
    assert bank.num_states == 3
    assert bank.sharing() == {"per_task_total": 9, "distinct": 3, "shared": 3}
    assert bank.task_start.tolist() == [0, 1, 2, 0]


def test_paper_task_and_twenty_swaps_share_suffixes():
    env = homegrid.make()
    names = [n for n in env.unwrapped.catalogue.names]
    paper = ["kitchen_cabinet", "cooking_pot", "seasoning", "fridge", "chicken", "stove"]
    others = [n for n in names if n not in paper][:20]
    # swap the first object: the 5-object suffix (5 states) is shared by all 21 tasks
    tasks = [sequence(paper)] + [sequence([o] + paper[1:]) for o in others]
    trainer = Trainer.create(env, tasks[0], tasks[1:])
    assert trainer.bank.sharing() == {"per_task_total": 21 * 6, "distinct": 21 + 5, "shared": 5}


def test_terminal_states_carry_no_table():
    bank = _bank(["F a", "!b U a", "a", "G !a"])   # accept / dead sinks are not bank states
    assert bank.num_states == 2          # F a and !b U a, both waiting for a
    assert bank.q.shape == (2, 3, 4)
    assert bank.accepting.tolist() == [False, False, True, False]
    assert bank.dead.tolist() == [False, False, False, True]
    # the start cell's label (empty) decides "a" (violated) and "G !a" (satisfied)
    assert bank.task_start.tolist() == [0, 1, bank.dead_id, bank.accept_id]
    assert bank.delta.tolist() == [[0, 2, 0, 0, 0], [1, 2, 3, 1, 1]]


def test_target_decided_at_start_is_an_error():
    env = homegrid.make()
    with pytest.raises(ConfigError, match=re.escape(
            "expected a target task that the start cell's label does not decide, got fridge (violated at the start)")):
        Trainer.create(env, "fridge", [])


@settings(max_examples=30)
@given(learn_tasks(["a", "b", "c", "d"]), learn_tasks(["a", "b", "c", "d"]))
def test_delta_agrees_with_every_dfa(f, g):
    formulas = [f, g]
    dfas = [automata.compile_dfa(automata.parse(x)) for x in formulas]
    bank = build_bank(dfas, formulas, LETTERS, start_letter=0, num_cells=1, num_actions=4)
    for t, dfa in enumerate(dfas):
        # walk every reachable DFA state and check the bank follows it letter by letter
        q0 = dfa.step(dfa.initial, LETTERS[0])
        stack, seen = [(q0, int(bank.task_start[t]))], set()
        while stack:
            q, u = stack.pop()
            if dfa.is_accepting(q):
                assert u == bank.accept_id
                continue
            if dfa.is_dead(q):
                assert u == bank.dead_id
                continue
            assert bank.keys[u] == dfa.residual_key(q)
            if (q, u) in seen:
                continue
            seen.add((q, u))
            for l, letter in enumerate(LETTERS):
                stack.append((dfa.step(q, letter), int(bank.delta[u, l])))
    assert np.all(bank.delta >= 0) and np.all(bank.delta < bank.num_states + 2)


def _all_letters(dfa):
    props = dfa.propositions
    return [frozenset(p for i, p in enumerate(props) if mask >> i & 1) for mask in range(2 ** len(props))]


@settings(max_examples=60, deadline=None)
@given(automata_formulas(max_leaves=5))
def test_early_acceptance_agrees_with_dfa_nonsink_accepting(f):
    """Two routes: the learner's first-acceptance states that can be left (over the full
    alphabet, from every start letter) exist iff the DFA has a non-sink accepting state
    reachable by a non-empty trace (automata's ``nonsink_accepting``)."""
    dfa = automata.compile_dfa(f)
    letters = _all_letters(dfa)
    ours = [early_acceptance(dfa, letters, l) for l in range(len(letters))]
    assert any(ours) == bool(dfa.nonsink_accepting())
    theirs = set(dfa.nonsink_accepting())
    assert all(set(states) <= theirs for states in ours)


@settings(max_examples=30, deadline=None)
@given(automata_cosafe_formulas(max_leaves=5))
def test_co_safe_tasks_are_never_ended_early(f):
    dfa = automata.compile_dfa(f)
    letters = _all_letters(dfa)
    assert not any(early_acceptance(dfa, letters, l) for l in range(len(letters)))
