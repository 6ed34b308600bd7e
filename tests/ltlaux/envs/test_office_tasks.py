"""The Office world's four tasks: BFS optima 15/29/29/30, and LTL formulas vs reward_machines' RMs."""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest

import automata
import homegrid  # noqa: F401  (registers OfficeWorld-v0)

from automata import RewardMachineError, load_reward_machine, parse_reward_machine
from tests.ltlaux.product_bfs import product_bfs
from ltlaux.envs.office_tasks import OFFICE_FORMULAS, OFFICE_OPTIMAL_STEPS, office_reward_machine, office_rm_path


def world():
    return gym.make("OfficeWorld-v0").unwrapped.world


@pytest.mark.parametrize("task", range(4))
def test_bfs_optima_of_the_ltl_tasks(task: int) -> None:
    w = world()
    rm = automata.reward_machine(OFFICE_FORMULAS[task])
    assert product_bfs(w, rm) == OFFICE_OPTIMAL_STEPS[task] == (15, 29, 29, 30)[task]


@pytest.mark.parametrize("task", range(4))
def test_bfs_optima_of_reward_machines_rm_files(task: int) -> None:
    w = world()
    rm = office_reward_machine(task + 1)
    assert product_bfs(w, rm) == OFFICE_OPTIMAL_STEPS[task]


@pytest.mark.parametrize("task", range(4))
def test_ltl_and_rm_agree_on_every_office_letter_sequence(task: int) -> None:
    """Differential: random walks over the Office world's letters (and random letter
    sequences), step by step the same reward and the same end."""
    w = world()
    ltl = automata.reward_machine(OFFICE_FORMULAS[task])
    rm = office_reward_machine(task + 1)
    rng = np.random.default_rng(task)
    rewarded = 0
    for episode in range(400):
        q1, q2 = ltl.initial, rm.initial
        s = int(w.start)
        for t in range(300):
            if episode % 2:      # a walk in the world (its letters in world order)
                s = int(w.next_cell[s, int(rng.integers(4))]) if t else s
                letter = w.label(s)
            else:                # any sequence of the world's letters
                letter = w.letters[int(rng.integers(len(w.letters)))]
            q1, r1, d1 = ltl.step(q1, letter)
            q2, r2, d2 = rm.step(q2, letter)
            assert (r1, d1) == (r2, d2), (episode, t)
            rewarded += r1 > 0
            if d1:
                break
    assert rewarded > 0   # the comparison saw rewards, not only plants


def test_the_learner_reads_the_office_world_and_its_optima() -> None:
    import ltlaux

    env = gym.make("OfficeWorld-v0")
    run = ltlaux.train(env, OFFICE_FORMULAS[0], list(OFFICE_FORMULAS[1:]), behaviour="round-robin",
                       config=ltlaux.TrainConfig(steps=5_000, eval_interval=5_000, horizon=1000), seed=0)
    assert tuple(run.optimal_steps) == OFFICE_OPTIMAL_STEPS


def test_office_rm_files_reward_a_plant_in_the_last_stage_only_under_reward_machines_fall_off() -> None:
    published = load_reward_machine(office_rm_path(1), fall_off="reward_machines")
    intended = load_reward_machine(office_rm_path(1))
    after_coffee = published.step(published.initial, {"f"})[0]
    assert published.step(after_coffee, {"n"}) == (published.sink, 1.0, True)   # the open issue
    assert intended.step(after_coffee, {"n"}) == (intended.sink, 0.0, True)
    assert published.step(published.initial, {"n"}) == intended.step(intended.initial, {"n"}) == (2, 0.0, True)
    assert published.state_key(0) != intended.state_key(0)
    with pytest.raises(RewardMachineError, match=re.escape("expected fall_off 'zero' or 'reward_machines', got 'one'")):
        parse_reward_machine(automata.rm_text.EXAMPLE, fall_off="one")


def test_under_reward_machines_fall_off_the_optima_are_11_23_23_25() -> None:
    w = world()
    got = []
    for k in range(1, 5):
        rm = load_reward_machine(office_rm_path(k), fall_off="reward_machines")
        got.append(product_bfs(w, rm))
    assert got == [11, 23, 23, 25]
