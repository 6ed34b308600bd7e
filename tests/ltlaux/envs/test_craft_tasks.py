"""The Craft world's ten tasks: LTL formulas vs reward_machines' RM files (every word over
the Craft letters), and the BFS optima on its maps (when its snapshot is on this machine)."""

from __future__ import annotations

import os
import re
import subprocess
from itertools import product
from pathlib import Path

import pytest

import automata
from automata import load_reward_machine, parse_reward_machine
from homegrid.craft import craft_house
from ltlaux.envs.craft_tasks import (
    CRAFT_FORMULAS,
    CRAFT_LETTERS,
    CRAFT_MAP,
    CRAFT_OPTIMAL_STEPS,
    CRAFT_TASKS,
    craft_reward_machine,
    craft_rm_path,
    first_disagreement,
)
from ltlaux.errors import ConfigError
from tests.ltlaux.product_bfs import product_bfs

RM_REPO = Path(os.environ.get("LTLAUX_RM_REPO", "/work/.mirror/RodrigoToroIcarte+reward_machines/repo"))


def snapshot_file(path: str) -> str | None:
    if not RM_REPO.exists():
        return None
    done = subprocess.run(["git", "-C", str(RM_REPO), "show", f"HEAD:{path}"], capture_output=True, text=True)
    return done.stdout if done.returncode == 0 else None


def craft_world(index: int):
    text = snapshot_file(f"reward_machines/envs/grids/maps/map_{index}.txt")
    if text is None:
        pytest.skip("reward_machines' snapshot is not on this machine (set LTLAUX_RM_REPO)")
    return craft_house(text, source=f"map_{index}.txt").world


@pytest.mark.parametrize("task", range(10))
def test_formula_and_rm_file_agree_on_every_craft_word(task: int) -> None:
    ltl = automata.reward_machine(CRAFT_FORMULAS[task])
    rm = craft_reward_machine(task + 1)
    assert first_disagreement(ltl, rm) is None
    assert set(rm.propositions) == set(automata.propositions(automata.parse(CRAFT_FORMULAS[task])))


@pytest.mark.parametrize("task", range(10))
def test_formula_and_rm_file_agree_on_all_words_up_to_length_5(task: int) -> None:
    """The same, by brute force: every word of at most 5 letters over a..h and nothing
    (the shortest rewarded words have 2 to 5 letters), step by step."""
    ltl = automata.reward_machine(CRAFT_FORMULAS[task])
    rm = craft_reward_machine(task + 1)
    rewarded = 0
    frontier = [(ltl.initial, rm.initial)]
    for _ in range(5):
        nxt = []
        for (q1, q2), letter in product(frontier, CRAFT_LETTERS):
            n1, r1, d1 = ltl.step(q1, letter)
            n2, r2, d2 = rm.step(q2, letter)
            assert (r1, d1) == (r2, d2)
            rewarded += r1 > 0
            if not d1:
                nxt.append((n1, n2))
        frontier = nxt
    assert rewarded > 0


def test_first_disagreement_finds_a_shortest_counterexample() -> None:
    rm = craft_reward_machine(5)
    wrong = automata.reward_machine("F (a & F e)")           # forgets the iron
    word = first_disagreement(wrong, rm)
    assert word == (frozenset("a"), frozenset("e"))
    assert first_disagreement(rm, rm) is None
    # two propositions in one step: the formula and the RM part (no Craft cell has two)
    both = first_disagreement(automata.reward_machine(CRAFT_FORMULAS[0]), craft_reward_machine(1),
                              [*CRAFT_LETTERS, frozenset("ab")])
    assert both == (frozenset("ab"),)


@pytest.mark.parametrize("task", range(10))
def test_rm_files_never_fall_off_on_craft_letters(task: int) -> None:
    """reward_machines' code rewards falling off a machine (see ltlaux.envs.office_tasks); on Craft's
    letters its RM files always have a transition (falling off would end with reward 0:
    here every end is rewarded), so its code and ours define one task."""
    zero = craft_reward_machine(task + 1)
    published = load_reward_machine(craft_rm_path(task + 1), fall_off="reward_machines")
    assert first_disagreement(zero, published) is None
    seen, todo = {zero.initial}, [zero.initial]
    while todo:
        q = todo.pop()
        for letter in CRAFT_LETTERS:
            n, reward, done = zero.step(q, letter)
            assert reward == (1.0 if done else 0.0)
            if not done and n not in seen:
                seen.add(n)
                todo.append(n)


@pytest.mark.parametrize("task", range(10))
def test_shipped_rm_files_are_reward_machines_files(task: int) -> None:
    text = snapshot_file(f"reward_machines/envs/grids/reward_machines/craft/t{task + 1}.txt")
    if text is None:
        pytest.skip("reward_machines' snapshot is not on this machine (set LTLAUX_RM_REPO)")
    ours = craft_rm_path(task + 1).read_text().splitlines()
    theirs = text.splitlines()
    assert ours[0].startswith("0 # initial state") and theirs[0] == "0 # initial state"
    assert ours[1:] == theirs[1:]
    assert parse_reward_machine(text).tables(list(CRAFT_LETTERS))[1].tolist() == \
        craft_reward_machine(task + 1).tables(list(CRAFT_LETTERS))[1].tolist()


@pytest.mark.parametrize("index", range(11))
def test_bfs_optima_of_formulas_and_rm_files_on_every_map(index: int) -> None:
    w = craft_world(index)
    assert set(map(frozenset, w.letters)) == set(CRAFT_LETTERS)
    from_ltl = tuple(product_bfs(w, automata.reward_machine(f)) for f in CRAFT_FORMULAS)
    from_rm = tuple(product_bfs(w, craft_reward_machine(k)) for k in range(1, 11))
    assert from_ltl == from_rm == CRAFT_OPTIMAL_STEPS[index]


def test_default_map_optima() -> None:
    assert CRAFT_MAP == 1
    assert CRAFT_OPTIMAL_STEPS[1] == (30, 11, 24, 22, 37, 53, 46, 33, 61, 55)
    assert [name for name, _ in CRAFT_TASKS] == ["plank", "stick", "cloth", "rope", "bridge", "bed", "axe",
                                                 "shears", "gold", "gem"]


def test_the_learner_reads_the_craft_world_and_its_optima(tmp_path) -> None:
    import gymnasium as gym

    import ltlaux

    text = snapshot_file(f"reward_machines/envs/grids/maps/map_{CRAFT_MAP}.txt")
    if text is None:
        pytest.skip("reward_machines' snapshot is not on this machine (set LTLAUX_RM_REPO)")
    path = tmp_path / "map_1.txt"
    path.write_text(text)
    env = gym.make("CraftWorld-v0", map_path=path)
    run = ltlaux.train(env, CRAFT_FORMULAS[0], list(CRAFT_FORMULAS[1:]), behaviour="round-robin",
                       config=ltlaux.TrainConfig(steps=2_000, eval_interval=2_000, horizon=1000), seed=0)
    assert tuple(run.optimal_steps) == CRAFT_OPTIMAL_STEPS[CRAFT_MAP]


@pytest.mark.parametrize("bad", [0, 11, "1", True])
def test_task_numbers_are_checked(bad) -> None:
    with pytest.raises(ConfigError, match=re.escape(f"expected a Craft task number 1..10, got {bad!r}")):
        craft_rm_path(bad)


def test_docs_table_shows_these_formulas_and_optima() -> None:
    doc = (Path(__file__).resolve().parents[3] / "docs" / "homegrid.md").read_text()
    rows = re.findall(r"^\| t(\d+) [^|`]*(?:`[^`]*`[^|`]*)*\| `(.+)` \| (\d+) \|$", doc, flags=re.M)
    craft = {int(k): (f.replace("\\|", "|"), int(n)) for k, f, n in rows if int(k) <= 10 and "F (" in f}
    assert craft == {k + 1: (CRAFT_FORMULAS[k], CRAFT_OPTIMAL_STEPS[CRAFT_MAP][k]) for k in range(10)}
