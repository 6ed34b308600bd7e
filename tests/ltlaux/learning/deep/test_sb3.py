"""Counterfactual transitions in Stable-Baselines3's DQN."""

from __future__ import annotations

import numpy as np
import pytest
import torch

pytest.importorskip("stable_baselines3")

from ltlaux.learning.deep.sb3 import CounterfactualEnv, counterfactual_dqn, evaluate_sb3  # noqa: E402
from tests.ltlaux.learning.deep.test_learner import TASKS, room  # noqa: E402

torch.set_num_threads(1)


def test_every_step_is_stored_for_every_automaton_state_with_the_right_labels() -> None:
    model, wrapped = counterfactual_dqn(room(), *TASKS, horizon=20, learning_starts=10**6, seed=0, train_freq=1,
                                        policy_kwargs={"net_arch": [8]})
    model.learn(50)
    U, F = wrapped.space.num_states, wrapped.features.dim
    buf = model.replay_buffer
    assert buf.size() == 50 * U
    obs, nxt = buf.observations[: 50 * U, 0], buf.next_observations[: 50 * U, 0]
    u = obs[:, F:].argmax(axis=1)
    assert u.tolist() == list(range(U)) * 50                       # every state, in order, each step
    # next state one-hot agrees with the automaton, reward and done with acceptance
    terminal = nxt[:, F:].sum(axis=1) == 0
    assert np.array_equal(buf.dones[: 50 * U, 0] == 1.0, terminal)
    assert np.all(buf.rewards[: 50 * U, 0][~terminal] == 0.0)
    assert set(np.unique(buf.rewards[: 50 * U, 0])) <= {0.0, 1.0}


@pytest.mark.slow
def test_sb3_dqn_with_counterfactual_rows_learns_every_task_of_a_tiny_room() -> None:
    model, wrapped = counterfactual_dqn(room(), *TASKS, horizon=30, learning_starts=200, seed=0, learning_rate=1e-3,
                                        batch_size=64, target_update_interval=200, exploration_fraction=0.5,
                                        train_freq=1, gamma=0.9, policy_kwargs={"net_arch": [64]})
    model.learn(3000)
    success, steps = evaluate_sb3(model, wrapped, horizon=30)
    assert success.tolist() == [True, True, True]
    assert steps.tolist() == [7, 3, 7]                              # the BFS optima


def test_a_target_decided_at_the_start_is_refused() -> None:
    from ltlaux.errors import ConfigError

    with pytest.raises(ConfigError, match="expected a task that the start label does not decide, got G!cup"):
        CounterfactualEnv(room(), ["G !cup"]).reset(seed=0)
