"""Potential-based shaping on the automaton: distances, the shaped targets, unchanged optima."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from ltlaux.errors import ConfigError
from ltlaux.learning import Trainer, train
from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.deep.shaping import distances_to_acceptance, potentials
from ltlaux.learning.states import TaskStates

from tests.ltlaux.learning.deep.rooms import TASKS, room

torch.set_num_threads(1)


def test_the_distances_are_the_subgoals_left_and_a_hopeless_state_is_farthest() -> None:
    s = TaskStates.from_tasks(["F(a & F(b & F c))", "!x U a"], letters=[(), ("a",), ("b",), ("c",), ("x",)])
    d = dict(zip(s.residuals, distances_to_acceptance(s.delta).tolist()))
    assert d["F(a & F(b & Fc))"] == 3 and d["F(b & Fc)"] == 2 and d["Fc"] == 1
    assert d["!x U a"] == 1
    phi = potentials(s.delta, 0.25)
    assert phi.shape == (s.num_states + 2,) and phi[-2:].tolist() == [0.0, 0.0]
    assert phi[s.state_of(s.keys[s.residuals.index("Fc")])] == -0.25
    # a state with no way to acceptance over the letters seen: one more than the farthest
    assert distances_to_acceptance(np.array([[0, 0], [2, 1], [3, 2]])).tolist() == [3, 2, 1]


def test_the_shaped_targets_add_gamma_phi_next_minus_phi_and_nothing_where_the_episode_ends() -> None:
    t = Trainer.create(room(), "F(cup & F pot)", ["F pan"], config=DeepConfig(hidden=(8,), gamma=0.5, shaping=0.2,
                                                                           learning_starts=10, horizon=20))
    t.advance(50)
    learner = t.learner
    plain = copy.copy(learner)
    plain.config = learner.config.replace(shaping=0.0)
    batch = learner.buffer.sample(np.random.default_rng(3), 64, learner.states, "all")
    phi = learner.potentials()
    want = 0.5 * np.where(batch["done"], 0.0, phi[batch["next_state"]]) - phi[batch["state"]]
    got = (learner.targets(batch) - plain.targets(batch)).numpy()
    assert np.allclose(got, want, atol=1e-6) and np.abs(want).max() > 0.1
    assert batch["done"].any() and (~batch["done"]).any()


def test_shaping_leaves_every_optimum_reachable() -> None:
    cfg = DeepConfig(steps=3000, eval_interval=1500, learning_starts=200, hidden=(64,), batch_size=64, horizon=30,
                     epsilon_decay_steps=1000, target_update=100, gamma=0.9, lr=1e-3, train_every=1, shaping=0.3)
    run = train(room(), *TASKS, behaviour="random", config=cfg)
    assert run.optimal_steps == (7, 3, 7)
    assert run.optimal_success == (True, True, True), (run.final_steps, run.optimal_steps)


def test_the_scale_is_checked() -> None:
    with pytest.raises(ConfigError, match=r"expected shaping a finite number >= 0, got -0.5"):
        DeepConfig(shaping=-0.5)
