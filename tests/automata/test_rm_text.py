"""reward_machines' RM text format: parsed (never evaluated), its semantics, pinned errors."""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import automata
from automata import RewardMachineError, load_reward_machine, parse_reward_machine
from tests.strategies import RM_PROPS, rm_structure_text, rm_structures

LETTERS = [frozenset(c) for n in range(len(RM_PROPS) + 1) for c in itertools.combinations(RM_PROPS, n)]


def reference_step(structure, u, letter, fall_off="zero"):
    """reward_machines' RewardMachine semantics, written out from its description:
    terminal states are one sink (-1); transitions out of terminal states are dropped; for
    each u1 the targets are tried in the order they first appear (a repeated pair keeps its
    place and takes the last condition and reward); no match -> the sink with reward 0."""
    initial, terminal, transitions = structure
    table: dict = {}
    for u1, u2, clauses, reward in transitions:
        if u1 in terminal:
            continue
        target = -1 if u2 in terminal else u2
        table.setdefault(u1, {})[target] = (clauses, reward)

    def holds(clauses):
        def lit(p, neg):
            value = True if p == "True" else False if p == "False" else p in letter
            return value != neg
        return any(all(lit(p, neg) for p, neg in clause) for clause in clauses)

    for target, (clauses, reward) in table.get(u, {}).items():
        if holds(clauses):
            return target, float(reward), target == -1
    # falling off: reward_machines' code looks up the reward of (u, -1), which is the
    # transition into a terminal state when there is one
    if fall_off == "reward_machines" and -1 in table.get(u, {}):
        return -1, float(table[u][-1][1]), True
    return -1, 0.0, True


SMALL_LETTERS = [frozenset()] + [frozenset({p}) for p in RM_PROPS]

_KINDS = {"expected transitions out of the initial": "initial", "expected a transition into the terminal": "terminal",
          "expected transitions out of state": "no way out", "expected at most one transition": "ambiguous"}


def reference_problems(structure) -> set[str]:
    """What makes a machine meaningless, checked independently of the parser: no transition
    out of the initial state, a listed terminal state no transition enters, a state entered
    but never left, two transitions of a state both holding on a letter of at most one
    proposition (tried by brute force over those letters)."""
    initial, terminal, transitions = structure
    kept = [(u1, u2, c) for u1, u2, c, _ in transitions if u1 not in terminal]
    outs = {u1 for u1, _, _ in kept}
    problems = set()
    if initial not in terminal and initial not in outs:
        problems.add("initial")
    entered = {u2 for _, u2, _ in kept if u2 in terminal}
    if any(t not in entered and t != initial for t in terminal):
        problems.add("terminal")
    if any(u2 not in terminal and u2 not in outs for _, u2, _ in kept):
        problems.add("no way out")
    table: dict = {}
    for u1, u2, c in kept:
        table.setdefault(u1, {})[-1 if u2 in terminal else u2] = c

    def holds(clauses, letter):
        return any(all((True if p == "True" else False if p == "False" else p in letter) != neg for p, neg in clause)
                   for clause in clauses)

    for row in table.values():
        for (_, c1), (_, c2) in itertools.combinations(row.items(), 2):
            if any(holds(c1, letter) and holds(c2, letter) for letter in SMALL_LETTERS):
                problems.add("ambiguous")
    return problems


def parse_or_refuse(structure, **kwargs):
    """The parsed machine, or ``None`` after checking that its refusal is one the reference finds."""
    problems = reference_problems(structure)
    if not problems:
        return parse_reward_machine(rm_structure_text(structure, **kwargs))
    with pytest.raises(RewardMachineError) as err:
        parse_reward_machine(rm_structure_text(structure, **kwargs))
    kind = next(k for prefix, k in _KINDS.items() if str(err.value).startswith(prefix))
    assert kind in problems, (str(err.value), problems)
    return None


@settings(max_examples=300, deadline=None)
@given(rm_structures())
def test_ill_formed_machines_are_refused_and_only_they(structure) -> None:
    parse_or_refuse(structure)


@settings(max_examples=150, deadline=None)
@given(rm_structures(), st.sampled_from(["zero", "reward_machines"]))
def test_parsed_machine_follows_reward_machines_semantics(structure, fall_off) -> None:
    if parse_or_refuse(structure) is None:
        return
    rm = parse_reward_machine(rm_structure_text(structure), fall_off=fall_off)
    initial, terminal, _ = structure
    for q in range(rm.num_states - 1):
        for letter in LETTERS:
            q2, r, done = rm.step(q, letter)
            t2, tr, tdone = reference_step(structure, rm.names[q], letter, fall_off)
            assert (rm.names[q2] if q2 != rm.sink else -1, r, done) == (t2, tr, tdone)
    assert rm.names[rm.initial] == (initial if initial not in terminal else "terminal")


@settings(max_examples=150, deadline=None)
@given(rm_structures(), rm_structures())
def test_written_out_and_parsed_back_gives_the_same_tables(structure, other) -> None:
    rm = parse_or_refuse(structure, spaced=True)
    if rm is None:
        return
    again = parse_reward_machine(rm.to_text())
    for a, b in zip(rm.tables(LETTERS), again.tables(LETTERS)):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert again.initial == rm.initial and again.propositions == rm.propositions
    # the state keys identify machines with the same transitions
    third = parse_or_refuse(other)
    if third is None:
        return
    same = all(np.array_equal(a, b) for a, b in zip(rm.tables(LETTERS), third.tables(LETTERS)))
    if not same:
        assert rm.state_key(0) != third.state_key(0)


def test_tables_follow_reward_machine_conventions() -> None:
    rm = parse_reward_machine(automata.rm_text.EXAMPLE)
    delta, reward, done = rm.tables([set(), {"f"}, {"g"}, {"n"}, {"f", "n"}])
    assert delta.dtype == np.int32 and reward.dtype == np.float64 and done.dtype == bool
    assert delta.shape == reward.shape == done.shape == (3, 5)
    assert delta[2].tolist() == [2] * 5 and reward[2].tolist() == [0.0] * 5 and done[2].all()   # sink absorbing
    assert delta[0].tolist() == [0, 1, 0, 2, 2] and done[0].tolist() == [False, False, False, True, True]
    assert reward[1].tolist() == [0.0, 0.0, 1.0, 0.0, 0.0]
    assert rm.terminal.tolist() == [False, False, True]


def test_first_matching_transition_wins_in_file_order() -> None:
    rm = parse_reward_machine("0\n[]\n(0,1,'a',0)\n(0,2,'a&b',5)\n(1,1,'True',0)\n(2,2,'True',0)\n")
    assert rm.step(0, {"a", "b"}) == (1, 0.0, False)
    rm = parse_reward_machine("0\n[]\n(0,2,'a&b',5)\n(0,1,'a',0)\n(1,1,'True',0)\n(2,2,'True',0)\n")
    assert rm.step(0, {"a", "b"}) == (2, 5.0, False)


def test_several_terminal_states_and_non_constant_rewards() -> None:
    text = "3 # start\n[1, 2]\n(3,1,'a',ConstantRewardFunction(2.5))\n(3,2,'b',-1)\n(1,3,'True',7)\n"
    rm = parse_reward_machine(text)
    assert rm.names == (3, "terminal")
    # both terminal states are the one sink, so (3, 2) overrides (3, 1), as in reward_machines
    assert rm.step(0, {"b"}) == (1, -1.0, True) and rm.step(0, {"a"}) == (1, 0.0, True)
    rm = parse_reward_machine(text.replace("(3,2,'b',-1)\n", "").replace("[1, 2]", "[1]"))
    assert rm.step(0, {"a"}) == (1, 2.5, True) and rm.step(0, set()) == (1, 0.0, True)
    with pytest.raises(RewardMachineError, match=r"^expected a transition into the terminal state 2, got none at "
                                                 r"<reward machine>:2:5$"):
        parse_reward_machine(text.replace("(3,2,'b',-1)\n", ""))


def test_the_file_is_parsed_never_evaluated(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    text = f"0\n[1]\n(0,1,'a',__import__('os').system('touch {marker}'))\n"
    with pytest.raises(RewardMachineError, match="^expected a number, a quoted condition, a name"):
        parse_reward_machine(text)
    with pytest.raises(RewardMachineError):
        parse_reward_machine(f"__import__('os').system('touch {marker}')\n[1]\n")
    assert not marker.exists()


EXPECTED = [
    ("", "expected the initial state, got the end of the file at t.txt:1:1"),
    ("0 # only\n", "expected the list of terminal states, got the end of the file at t.txt:2:1"),
    ("zero\n[1]\n", "expected a state (an integer), got 'zero' at t.txt:1:1"),
    ("0 1\n[1]\n", "expected the end of the line, got '1' at t.txt:1:3"),
    ("0\n1\n", "expected '[' (the list of terminal states), got '1' at t.txt:2:1"),
    ("0\n[1 2]\n", "expected ',' or ']', got '2' at t.txt:2:4"),
    ("0\n[1]\n0,1,'a',0\n", "expected '(' (a transition (u1, u2, 'dnf', reward)), got '0' at t.txt:3:1"),
    ("0\n[1]\n(0,1.5,'a',0)\n", "expected a state (an integer), got '1.5' at t.txt:3:4"),
    ("0\n[1]\n(0,1,a,0)\n", "expected a quoted condition such as 'a&!b', got 'a' at t.txt:3:6"),
    ("0\n[1]\n(0,1,'a|b&(c)',0)\n", "expected a literal (a proposition, !proposition, True or False), got '(c)' at t.txt:3:11"),
    ("0\n[1]\n(0,1,'a',ConstantRewardFunction(x))\n", "expected a number, got 'x' at t.txt:3:33"),
    ("0\n[1]\n(0,1,'a',0\n", "expected ')', got the end of the line at t.txt:3:11"),
    ("0\n[1]\n(0,1,'a',0) extra\n", "expected the end of the line, got 'extra' at t.txt:3:13"),
    ("0\n[1]\n(0,1,'a',0);\n", "expected a number, a quoted condition, a name or ( ) [ ] ,, got ';' at t.txt:3:12"),
]


@pytest.mark.parametrize(("text", "message"), EXPECTED)
def test_malformed_files_give_pinned_messages(text: str, message: str) -> None:
    with pytest.raises(RewardMachineError, match=f"^{re.escape(message)}$"):
        parse_reward_machine(text, source="t.txt")


def test_error_is_in_the_hierarchy_and_load_names_the_path(tmp_path: Path) -> None:
    assert issubclass(RewardMachineError, automata.AutomataError) and issubclass(RewardMachineError, ValueError)
    p = tmp_path / "t1.txt"
    p.write_text("\ufeff0\r\n[1]\r\n(0,1,'a',ConstantRewardFunction(1))\r\n", encoding="utf-8")
    assert load_reward_machine(p).step(0, {"a"}) == (1, 1.0, True)
    p.write_text("0\n[1]\n(0,1,'a',)\n")
    with pytest.raises(RewardMachineError, match=re.escape(f"got ')' at {p}:3:10")):
        load_reward_machine(p)

