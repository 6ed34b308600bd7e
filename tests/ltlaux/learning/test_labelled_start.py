"""A start cell with a label: every trace starts with it (HomeGrid maps never have one)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings

import automata
from ltlaux.errors import ConfigError
from ltlaux.learning import TrainConfig, train
from tests.ltlaux.learning.worlds import line_world
from ltlaux.learning.trainer import Trainer
from tests.ltlaux.learning.reference import ArrayEnv, ReferenceLearner, bfs_optimum
from tests.strategies import learn_behaviours, learn_seeds

WORLD = line_world(5, start_label="key")          # key at the start (cell 0), goal at cell 4
TASKS = [
    "F(goal & F key)",      # there and back: 8 steps
    "F(key & F goal)",      # the start label already did "key": starts in the state of F goal
    "F goal",
    "key",                  # satisfied by the start label alone: 0 steps
    "!key U goal",          # violated by the start label alone
    "F(key & X[!] key)",    # stay on the start cell one step
]


def test_task_states_begin_after_the_start_label():
    trainer = Trainer.create(WORLD, TASKS[0], TASKS[1:])
    bank = trainer.bank
    assert bank.task_start[1] == bank.task_start[2]          # F(key & F goal) after key = F goal
    assert bank.task_start[3] == bank.accept_id and bank.task_start[4] == bank.dead_id
    assert trainer.optimum.steps.tolist() == [8, 4, 4, 0, 0, 1]
    env = ArrayEnv(WORLD)
    for t, task in enumerate(TASKS):                           # forward BFS with env.step agrees
        assert bfs_optimum(env, automata.compile_dfa(automata.parse(task))) == trainer.optimum.steps[t], task


@settings(max_examples=8, deadline=None)
@given(behaviour=learn_behaviours(), seed=learn_seeds())
def test_kernel_equals_reference_with_a_labelled_start(behaviour, seed):
    cfg = TrainConfig(alpha=0.5, gamma=0.9, epsilon=0.3, q_init=0.2, horizon=12, seed=seed)
    trainer = Trainer.create(WORLD, TASKS[0], TASKS[1:], behaviour=behaviour, config=cfg)
    steps = 3_000
    trainer.advance(steps)
    dfas = [automata.compile_dfa(automata.parse(t)) for t in TASKS]
    ref = ReferenceLearner(ArrayEnv(WORLD), dfas, alpha=cfg.alpha, gamma=cfg.gamma, epsilon=cfg.epsilon,
                           q_init=cfg.q_init, horizon=cfg.horizon, behaviour=behaviour)
    ref.run(np.random.default_rng(seed).random((steps, 2)))
    assert set(ref.Q) == set(trainer.bank.keys)
    worst = max(float(np.abs(ref.Q[k] - trainer.bank.q_for_key(k)).max()) for k in ref.Q)
    assert worst <= 1e-12, worst
    assert ref.episode == trainer.result().episodes >= 50
    assert ref.s == int(trainer.state[0])
    if behaviour == "round-robin":                             # tasks decided at the start are skipped
        assert trainer.episode_tasks.tolist() == [0, 1, 2, 5]


def test_aux_tasks_decided_by_the_start_label_take_zero_steps():
    run = train(WORLD, TASKS[0], TASKS[1:], config=TrainConfig(alpha=1.0, gamma=0.9, epsilon=0.5, horizon=20,
                                                               steps=20_000, eval_interval=10_000), seed=0)
    assert run.optimal_steps == (8, 4, 4, 0, 0, 1)
    assert run.final_success == (True, True, True, True, False, True)
    assert np.isnan(run.final_normalised_return[3]) and np.isnan(run.final_normalised_return[4])
    assert run.final_normalised_return[0] == pytest.approx(1.0)
    assert run.bank.task_value(3, WORLD.start) == 0.0


@pytest.mark.parametrize(("task", "verdict"), [("key", "satisfied"), ("!key U goal", "violated")])
def test_target_decided_by_the_start_label_is_an_error(task, verdict):
    text = str(automata.parse(task))
    with pytest.raises(ConfigError, match=re.escape(
            f"expected a target task that the start cell's label does not decide, got {text} ({verdict} at the start)")
            + "$"):
        train(WORLD, task, ["F goal"], steps=10)
