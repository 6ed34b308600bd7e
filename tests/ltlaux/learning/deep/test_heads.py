"""One output head per automaton state (``DeepConfig(head="state")``): the network, the
every-state targets against the row route, the update, checkpoints, learning."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from ltlaux.errors import ConfigError
from ltlaux.learning import Trainer, resume, train
from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.deep.network import QNetwork

from tests.ltlaux.learning.deep.rooms import TASKS, room

torch.set_num_threads(1)

SMALL = DeepConfig(steps=600, eval_interval=300, learning_starts=50, hidden=(16,), batch_size=16, horizon=20,
                   epsilon_decay_steps=200, buffer_size=400, target_update=50, train_every=4, chunk_steps=100,
                   head="state")


def heads(config: DeepConfig = SMALL, tasks=TASKS, **kwargs) -> Trainer:
    return Trainer.create(room(), tasks[0], tasks[1], config=config, **kwargs)


def test_every_state_has_its_own_block_of_outputs_and_no_embedding() -> None:
    net = QNetwork(4, 3, 2, hidden=(8, 8), seed=0, heads=True)
    assert net.state_in is None and net.body[-1].out_features == 6
    x = torch.randn(5, 4)
    every = net.all_states(x)
    u = torch.tensor([0, 2, 1, 2, 0])
    assert torch.equal(net(x, u), every[torch.arange(5), u])
    with torch.no_grad():
        net.body[-1].weight[2:4] += 1.0            # state 1's head only
    moved = net.all_states(x)
    assert torch.equal(moved[:, [0, 2]], every[:, [0, 2]]) and not torch.equal(moved[:, 1], every[:, 1])
    with pytest.raises(ConfigError, match=r"expected a network with one head per automaton state \(heads=True\), got heads=False"):
        QNetwork(4, 3, 2, hidden=(8,)).all_states(x)


@pytest.mark.parametrize("fields", [{}, {"double": False}, {"shaping": 0.2}, {"optimism": 0.5}, {"advantage": 0.6}])
def test_the_every_state_targets_are_the_row_targets_of_every_slot_and_state(fields) -> None:
    t = heads(SMALL.replace(gamma=0.5, **fields), behaviour="round-robin")
    t.advance(120)
    learner = t.learner
    with torch.no_grad():
        for p in learner.target.parameters():
            p.add_(0.05 * torch.randn(p.shape, generator=torch.Generator().manual_seed(1)))   # target differs
    b = learner.buffer.sample_every_state(np.random.default_rng(0), 32, learner.states)
    size, width = b["next_state"].shape
    assert width == learner.states.num_states and size == 32
    rows = {"obs": np.repeat(b["obs"], width, axis=0), "next_obs": np.repeat(b["next_obs"], width, axis=0),
            "action": np.repeat(b["action"], width),
            "state": np.tile(np.arange(width), size), "next_state": b["next_state"].reshape(-1),
            "reward": b["reward"].reshape(-1), "done": b["done"].reshape(-1)}
    got = learner.targets_every_state(b).numpy()
    want = learner.targets(rows).numpy().reshape(size, width)
    assert np.allclose(got, want, atol=1e-6)
    assert np.allclose(learner.targets_every_state(b, learner._x(b["obs"])).numpy(), want, atol=1e-6)
    assert b["done"].any() and (~b["done"]).any() and set(np.unique(b["reward"]).tolist()) == {0.0, 1.0}


def test_the_every_state_rows_are_the_state_space_tables() -> None:
    t = heads()
    t.advance(200)
    buf, s = t.learner.buffer, t.learner.states
    b = buf.sample_every_state(np.random.default_rng(4), 50, s)
    slots = [int(np.flatnonzero((buf.obs[: buf.size] == o) & (buf.action[: buf.size] == a)
                                & (buf.next_obs[: buf.size] == o2))[0]) for o, a, o2 in
             zip(b["obs"], b["action"], b["next_obs"])]
    for row, slot in enumerate(slots):
        col = buf.column[slot]
        assert b["next_state"][row].tolist() == s.delta[:, col].tolist()
        assert b["reward"][row].tolist() == s.reward[:, col].tolist()
        assert b["done"][row].tolist() == ((s.delta[:, col] >= s.num_states) | buf.terminated[slot]).tolist()


def test_an_update_trains_every_state_of_each_sampled_transition() -> None:
    t = heads(SMALL.replace(learning_starts=10**6), behaviour="round-robin")
    t.advance(100)
    learner = t.learner
    before = copy.deepcopy(learner.online)
    learner._update()
    # every state's head moved (all take part in the loss), and the loss is the every-state one
    w0, w1 = before.body[-1].weight.view(learner.states.num_states, -1, 16), learner.online.body[-1].weight.view(
        learner.states.num_states, -1, 16)
    assert all(not torch.equal(w0[u], w1[u]) for u in range(learner.states.num_states))
    again = copy.deepcopy(learner)
    again.online.load_state_dict(before.state_dict())
    again.rng = np.random.default_rng(9)
    b = again.buffer.sample_every_state(np.random.default_rng(9), again.config.batch_size, again.states)
    y = again.targets_every_state(b)
    q = again.online.all_states(again._x(b["obs"])).gather(
        2, torch.from_numpy(b["action"])[:, None, None].expand(-1, y.shape[1], 1)).squeeze(2)
    again._loss_sum, again._loss_count = 0.0, 0
    again._update()
    assert again.take_loss() == pytest.approx(float(torch.nn.functional.huber_loss(q, y).detach()), rel=1e-6)


def test_a_checkpoint_of_the_heads_resumes_as_the_uncut_run(tmp_path) -> None:
    path = tmp_path / "heads.ckpt"
    saved = heads(behaviour="round-robin")
    saved.advance(237)
    saved.save(path)
    loaded = Trainer.load(room(), path)
    assert loaded.config.head == "state" and loaded.learner.online.heads and loaded.learner.online.state_in is None
    assert all(torch.equal(x, y) for x, y in zip(loaded.learner.online.state_dict().values(),
                                                  saved.learner.online.state_dict().values()))
    run = resume(room(), path, steps=600)
    assert run.curves.steps.tolist() == [0, 300, 600] and run.stats["updates"] > saved.learner.updates


def test_the_heads_learn_every_task_at_the_optimum() -> None:
    cfg = DeepConfig(steps=3000, eval_interval=1500, learning_starts=200, hidden=(64,), batch_size=16, horizon=30,
                     epsilon_decay_steps=1000, target_update=100, gamma=0.9, lr=1e-3, train_every=1, head="state")
    run = train(room(), *TASKS, behaviour="random", config=cfg)
    assert run.optimal_steps == (7, 3, 7)
    assert run.optimal_success == (True, True, True), (run.final_steps, run.optimal_steps)


def test_the_ablation_with_heads_trains_the_behaviour_states_rows_only() -> None:
    t = heads(SMALL.replace(relabel="behaviour", learning_starts=10**6))
    t.advance(100)
    learner = t.learner
    before = copy.deepcopy(learner.online)
    learner._update()
    w0 = before.body[-1].weight.view(learner.states.num_states, -1, 16)
    w1 = learner.online.body[-1].weight.view(learner.states.num_states, -1, 16)
    moved = [u for u in range(learner.states.num_states) if not torch.equal(w0[u], w1[u])]
    # the behaviour's task is the target: its states move, an auxiliary-only state does not
    assert moved and set(moved) <= set(learner.behaviour_states().nonzero()[0].tolist())


def test_the_mode_is_checked() -> None:
    with pytest.raises(ConfigError, match=r"expected head one of 'embedding', 'state', got 'tree'"):
        DeepConfig(head="tree")


def test_an_env_termination_ends_every_states_row() -> None:
    lake = __import__("gymnasium").make("FrozenLake-v1", is_slippery=False)   # holes terminate

    def label(obs, info):
        return frozenset({"goal"} if obs == 15 else ())

    t = Trainer.create(lake, "F goal", ["G !goal"], labeller=label, behaviour="random",
                       config=SMALL.replace(horizon=100, learning_starts=10**6))
    t.advance(600)
    b = t.learner.buffer.sample_every_state(np.random.default_rng(0), 2_000, t.bank)
    hole = np.isin(b["next_obs"], [5, 7, 11, 12])
    assert hole.any() and b["done"][hole].all()
    assert not b["done"][~hole & (b["next_obs"] != 15)][:, 0].any()     # F goal goes on elsewhere
