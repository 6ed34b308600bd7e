"""The deep learner's optimism (OPIQ): visit counts, optimistic choices and targets, checkpoints, exploration."""

from __future__ import annotations

import collections

import numpy as np
import pytest
import torch

from ltlaux.envs.examples import line_world
from ltlaux.errors import ConfigError
from ltlaux.learning import Trainer
from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.deep.optimism import VisitCounts

from tests.ltlaux.learning.deep.rooms import TASKS, room

torch.set_num_threads(1)

SMALL = DeepConfig(steps=600, eval_interval=300, learning_starts=50, hidden=(16,), batch_size=16, horizon=20,
                   epsilon_decay_steps=200, buffer_size=1_000, target_update=50, train_every=4, chunk_steps=100,
                   optimism=0.5, optimism_power=1.0)


def deep(config=SMALL, tasks=TASKS, env=None, **kwargs) -> Trainer:
    return Trainer.create(env if env is not None else room(), tasks[0], tasks[1], config=config, **kwargs)


def table(counts: VisitCounts) -> dict:
    return {k: v.tolist() for k, v in counts.table.items()}


@pytest.mark.parametrize("num_envs", [1, 2])
def test_the_counts_are_the_behaviour_steps_in_the_buffer(num_envs) -> None:
    t = deep(config=SMALL.replace(num_envs=num_envs))
    t.advance(500)
    learner = t.learner
    buf = learner.buffer
    assert buf.added == buf.size == 500                 # nothing overwritten: the buffer is the whole history
    n = learner.states.num_states
    want: dict = collections.defaultdict(lambda: [0] * learner.num_actions)
    for obs, u, a in zip(buf.obs[:buf.size], buf.state[:buf.size].tolist(), buf.action[:buf.size].tolist()):
        if u < n:
            want[(u, np.ascontiguousarray(obs).tobytes())][a] += 1
    assert table(learner.counts) == dict(want) and len(want) > 3


def test_without_optimism_nothing_is_counted_and_the_run_is_unchanged() -> None:
    plain, zero = deep(config=SMALL.replace(optimism=0.0)), deep(config=SMALL.replace(optimism=0.0, optimism_power=3.0))
    plain.advance(300), zero.advance(300)
    assert plain.learner.counts is None
    assert all(torch.equal(a, b) for a, b in zip(plain.learner.online.state_dict().values(),
                                                 zero.learner.online.state_dict().values()))
    with_optimism = deep()
    with_optimism.advance(300)
    assert not np.array_equal(with_optimism.learner.buffer.action, plain.learner.buffer.action)


def test_the_greedy_choice_adds_the_optimistic_term() -> None:
    t = deep(config=SMALL.replace(optimism=100.0, optimism_power=1.0))
    learner = t.learner
    obs = learner.pack(0)
    for a in (0, 1, 3):                                   # every action but 2 tried once from (0, state 0)
        learner.counts.add(obs, 0, a)
    packed = np.stack([obs, obs])
    # state 0 prefers the untried action; state 1 has no visits, so the network alone decides there
    acts = learner.act_batch(packed, np.array([0, 1]), np.array([1.0, 1.0]), np.array([0.0, 0.0]), 10**6)
    q1 = learner.q_values(packed[1:], np.array([1]))[0]
    assert acts.tolist() == [2, int(torch.argmax(q1))]


def test_the_targets_bootstrap_optimistically_into_behaviour_states_only() -> None:
    t = deep(tasks=("F cup", ["F pot"]), config=SMALL.replace(gamma=0.5, optimism=2.0, optimism_power=1.0))
    learner = t.learner
    mask = learner.behaviour_states()
    mine, other = int(np.flatnonzero(mask)[0]), int(np.flatnonzero(~mask)[0])
    obs = learner.pack(3)
    learner.counts.add(obs, mine, 1)
    learner.counts.add(obs, mine, 1)
    learner.counts.add(obs, mine, 1)                     # N = 3 for action 1, 0 for the others
    batch = {"next_obs": np.stack([obs, obs, obs]), "next_state": np.array([mine, other, mine]),
             "reward": np.array([0.0, 0.0, 1.0]), "done": np.array([False, False, True])}
    y = learner.targets(batch).numpy()
    x2 = learner._x(batch["next_obs"])
    u2 = torch.tensor([mine, other, mine])
    bonus = torch.tensor([2.0, 2.0 / 4, 2.0, 2.0])       # C / (N + 1) ** M per action of `mine`
    with torch.no_grad():
        q_online, q_target = learner.online(x2, u2), learner.target(x2, u2)
    best = int(torch.argmax(q_online[0] + bonus))
    assert y[0] == pytest.approx(0.5 * float(q_target[0, best] + bonus[best]), abs=1e-5)
    plain = int(torch.argmax(q_online[1]))               # an auxiliary task's state: no bonus
    assert y[1] == pytest.approx(0.5 * float(q_target[1, plain]), abs=1e-5)
    assert y[2] == pytest.approx(1.0)                    # done: no bootstrap, no bonus


def test_a_checkpoint_keeps_the_counts_and_resumes_as_the_run_goes_on(tmp_path) -> None:
    saved = deep()
    saved.advance(237)
    path = tmp_path / "deep.ckpt"
    saved.save(path)
    loaded = Trainer.load(room(), path)
    assert table(loaded.learner.counts) == table(saved.learner.counts) and len(saved.learner.counts) > 0
    loaded.advance(337)                          # until step 337: 100 more
    assert sum(map(sum, table(loaded.learner.counts).values())) == sum(map(sum, table(saved.learner.counts).values())) + 100


def test_optimism_explores_further_than_a_greedy_network() -> None:
    """A 15-cell corridor, no epsilon at all: the greedy network alone stays near the start on
    these seeds; its optimistic counterpart walks further down the corridor on each of them."""
    def reached(optimism: float, seed: int) -> int:
        cfg = DeepConfig(steps=2_000, eval_interval=1_000, learning_starts=50, hidden=(16,), horizon=40, epsilon=0.0,
                         epsilon_start=0.0, batch_size=16, target_update=50, seed=seed, optimism=optimism,
                         optimism_power=0.5)
        t = Trainer.create(line_world(15), "F goal", config=cfg)
        t.advance(2_000)
        buf = t.learner.buffer
        return int(buf.next_obs[:buf.size].max())

    for seed in (2, 3):
        assert reached(1.0, seed) > reached(0.0, seed) + 3, seed


def test_the_settings_are_checked() -> None:
    with pytest.raises(ConfigError, match=r"expected optimism a finite number >= 0, got -1.0"):
        DeepConfig(optimism=-1.0)
    with pytest.raises(ConfigError, match=r"expected optimism_power a finite number > 0, got 0.0"):
        DeepConfig(optimism_power=0.0)
