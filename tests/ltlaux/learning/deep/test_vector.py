"""Vectorised collection (``num_envs``, ``gymnasium.vector``): per-sub-env episodes, relabelled rows, sync = async, checkpoints."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
import torch

from ltlaux.envs.labelling import frozen_lake_labeller
from ltlaux.errors import ConfigError
from ltlaux.learning import Trainer, resume, train
from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.vector import VectorStepSource

from tests.ltlaux.learning.deep.rooms import TASKS, room

torch.set_num_threads(1)

CFG = DeepConfig(steps=1_200, eval_interval=600, learning_starts=100, hidden=(16,), batch_size=16, horizon=15,
                 epsilon_decay_steps=400, buffer_size=5_000, target_update=50, train_every=4, chunk_steps=120,
                 num_envs=4)


def trainer(config=CFG, env=None, **kwargs) -> Trainer:
    return Trainer.create(env if env is not None else room(), TASKS[0], TASKS[1], config=config, **kwargs)


def test_each_sub_env_is_its_own_consistent_trajectory() -> None:
    """Slot ``k * N + i`` of the buffer is sub-env ``i``'s ``k``-th transition: within an
    episode each starts where the last ended and its behaviour state follows the automaton;
    a new episode starts at the start cell with the rotation's task start."""
    tr = trainer(behaviour="random")
    tr.advance(1_200)
    buf, n, states = tr.learner.buffer, CFG.num_envs, tr.bank
    world = room().unwrapped.world
    start_cell = int(world.start)
    assert buf.size == 1_200 and tr.step == 1_200
    continued = restarted = 0
    for i in range(n):
        slots = np.arange(i, buf.size, n)
        length = 0
        for a, b in zip(slots[:-1], slots[1:]):
            assert int(buf.next_obs[a]) == int(world.next_cell[int(buf.obs[a]), int(buf.action[a])])
            length += 1
            u_next = int(states.delta[int(buf.state[a]), int(buf.column[a])])
            if u_next >= states.num_states or length == CFG.horizon:       # the episode ended here
                assert (int(buf.obs[b]), int(buf.state[b])) == (start_cell, int(states.task_start[0]))
                restarted += 1
                length = 0
            else:
                assert (int(buf.obs[b]), int(buf.state[b])) == (int(buf.next_obs[a]), u_next)
                continued += 1
    assert continued > 5 * restarted > 0
    assert tr.episodes >= restarted                # every restart is a finished episode


def test_sub_env_episodes_end_at_the_horizon_and_at_acceptance() -> None:
    tr = trainer(behaviour="random")
    tr.advance(1_200)
    stepper = tr.stepper
    assert isinstance(stepper, VectorStepSource)
    assert (stepper.v_ep_step < CFG.horizon).all()
    # with random actions in a 5 x 3 room, some episodes satisfy the target, none lasts past the horizon
    assert 0 < tr.accepted_episodes <= tr.episodes
    assert tr.episodes >= 1_200 // CFG.horizon - CFG.num_envs


def test_an_episode_the_env_ends_is_labelled_from_its_final_observation() -> None:
    """FrozenLake ends on the goal: the vector env resets that sub-env in the same step, and
    the goal's label must come from ``final_obs`` (the reset observation is the start)."""
    cfg = DeepConfig(steps=2_000, eval_interval=1_000, learning_starts=200, hidden=(16,), batch_size=16,
                     num_envs=4, chunk_steps=200)
    tr = Trainer.create(gymnasium.make("FrozenLake-v1", is_slippery=False), "F goal", labeller=frozen_lake_labeller,
                        config=cfg, behaviour="random")
    tr.advance(2_000)
    buf = tr.learner.buffer
    goal_rows = np.flatnonzero(buf.next_obs[:buf.size] == 15)
    assert goal_rows.size > 0
    goal_column = tr.stepper.column(frozenset({"goal"}))
    assert (buf.column[goal_rows] == goal_column).all() and buf.terminated[goal_rows].all()
    assert tr.accepted_episodes == goal_rows.size


def test_sync_and_async_collect_the_same_run() -> None:
    runs = []
    for mode in ("sync", "async"):
        tr = trainer(config=CFG.replace(vector=mode, steps=480, eval_interval=240, chunk_steps=240))
        tr.advance(480)
        tr.stepper.close()
        runs.append(tr)
    a, b = runs
    assert np.array_equal(a.learner.buffer.obs, b.learner.buffer.obs)
    assert np.array_equal(a.learner.buffer.action, b.learner.buffer.action)
    assert all(torch.equal(x, y) for x, y in zip(a.learner.online.state_dict().values(),
                                                 b.learner.online.state_dict().values()))
    assert a.episodes == b.episodes and np.array_equal(a.visits, b.visits)


def test_equal_seeds_equal_runs_whatever_the_stretches() -> None:
    a = trainer(config=CFG.replace(chunk_steps=40))
    b = trainer(config=CFG.replace(chunk_steps=600))
    a.advance(1_200), b.advance(1_200)
    assert np.array_equal(a.learner.buffer.obs, b.learner.buffer.obs)
    assert a.learner.updates == b.learner.updates == (1_200 - 100) // 4 + 1


def test_updates_per_transition_do_not_depend_on_num_envs() -> None:
    counts = []
    for n in (1, 2, 4):
        tr = trainer(config=CFG.replace(num_envs=n))
        tr.advance(1_200)
        counts.append((tr.learner.updates, tr.learner.buffer.added))
    assert counts == [((1_200 - 100) // 4 + 1, 1_200)] * 3


def test_steps_must_be_a_multiple_of_num_envs() -> None:
    with pytest.raises(ConfigError, match=r"^expected steps a multiple of num_envs=3 \(a vector step is num_envs "
                                          r"transitions\), got 1000$"):
        DeepConfig(steps=1_000, num_envs=3, eval_interval=999, chunk_steps=999)
    with pytest.raises(ConfigError, match="^expected vector one of 'sync', 'async', got 'threads'$"):
        DeepConfig(vector="threads")


def test_a_checkpoint_resumes_every_sub_env(tmp_path) -> None:
    path = tmp_path / "vec.ckpt"
    first = train(room(), TASKS[0], TASKS[1], config=CFG.replace(steps=600), checkpoint_path=path, behaviour="random")
    assert first.steps == 600
    again = [resume(room(), path, steps=1_200) for _ in range(2)]
    assert again[0].steps == 1_200 == again[1].steps
    assert np.array_equal(again[0].curves.success, again[1].curves.success)       # repeatable
    assert again[0].episodes > first.episodes
    assert again[0].stats["transitions"] == 1_200


def test_the_learner_learns_every_task_at_the_optimum_with_vectors() -> None:
    """test_learner's tiny-env check (one env, 3,000 steps) with four sub-envs."""
    cfg = DeepConfig(steps=3000, eval_interval=1500, learning_starts=200, hidden=(64,), batch_size=64, horizon=30,
                     epsilon_decay_steps=1000, target_update=100, gamma=0.9, num_envs=4, lr=1e-3, train_every=1)
    run = train(room(), *TASKS, behaviour="random", config=cfg)
    assert run.optimal_success == (True, True, True), (run.final_steps, run.optimal_steps)
