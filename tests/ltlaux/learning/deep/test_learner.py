"""The deep learner on the one pipeline: determinism, checkpoints, relabelled rows, targets, semantics, learning."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

import automata
from ltlaux.envs.examples import NoisyXY, Opaque, kitchen
from ltlaux.errors import CheckpointError, ConfigError
from ltlaux.learning import TrainConfig, Trainer, resume, train
from ltlaux.learning.counters import S_UB
from ltlaux.learning.deep.config import DeepConfig

from tests.ltlaux.learning.deep.rooms import TASKS, room

torch.set_num_threads(1)

SMALL = DeepConfig(steps=600, eval_interval=300, learning_starts=50, hidden=(16,), batch_size=16, horizon=20,
                   epsilon_decay_steps=200, buffer_size=400, target_update=50, train_every=4, chunk_steps=100)


def deep(env=None, tasks=TASKS, config=SMALL, **kwargs) -> Trainer:
    return Trainer.create(env if env is not None else room(), tasks[0], tasks[1], config=config, **kwargs)


def weights(trainer: Trainer) -> list[torch.Tensor]:
    return [v.clone() for v in trainer.learner.online.state_dict().values()]


def same(a: list[torch.Tensor], b: list[torch.Tensor]) -> bool:
    return len(a) == len(b) and all(torch.equal(x, y) for x, y in zip(a, b))


def test_equal_seeds_give_equal_runs_and_other_seeds_differ() -> None:
    runs = [deep(config=SMALL.replace(seed=s)) for s in (3, 3, 4)]
    for t in runs:
        t.advance(400)
    assert same(weights(runs[0]), weights(runs[1]))
    assert np.array_equal(runs[0].learner.buffer.obs, runs[1].learner.buffer.obs)
    assert not same(weights(runs[0]), weights(runs[2]))


def test_the_result_does_not_depend_on_the_stretches() -> None:
    a, b = deep(config=SMALL.replace(chunk_steps=7)), deep(config=SMALL.replace(chunk_steps=300))
    a.advance(400), b.advance(400)
    assert same(weights(a), weights(b)) and a.episodes == b.episodes


def test_checkpoint_round_trip_keeps_everything_and_resumes_repeatably(tmp_path) -> None:
    path = tmp_path / "deep.ckpt"
    saved = deep(behaviour="round-robin")
    saved.advance(237)                          # mid-episode, mid-epsilon-schedule, after updates began
    saved.save(path)
    loaded = Trainer.load(room(), path)
    a, b = loaded.learner, saved.learner
    assert same(weights(loaded), weights(saved))
    assert same(list(a.target.state_dict().values()), list(b.target.state_dict().values()))
    assert all(torch.equal(x, y) for x, y in zip(a.optimiser.m + a.optimiser.v, b.optimiser.m + b.optimiser.v))
    for k, v in b.buffer.arrays().items():
        assert np.array_equal(a.buffer.arrays()[k], v), k
    assert a.rng.bit_generator.state == b.rng.bit_generator.state
    assert loaded.rng.bit_generator.state == saved.rng.bit_generator.state
    assert (loaded.step, a.updates, a.optimiser.t) == (saved.step, b.updates, b.optimiser.t)
    # the env's own state is not saved: the resumed run starts a new episode, repeatably
    assert loaded.episodes == saved.episodes + 1 and loaded.state[S_UB] == loaded.bank.task_start[1]
    twin = tmp_path / "twin.ckpt"
    twin.write_bytes(path.read_bytes())          # resume saves back to its file: resume each copy once
    first, second = resume(room(), path, steps=600), resume(room(), twin, steps=600)
    assert first.curves.steps.tolist() == [0, 300, 600]
    assert np.array_equal(first.curves.success, second.curves.success) and first.episodes == second.episodes
    assert first.stats["updates"] == second.stats["updates"] > b.updates


def test_a_checkpoint_holds_no_pickle_and_a_foreign_one_is_refused(tmp_path) -> None:
    path = tmp_path / "deep.ckpt"
    t = deep(tasks=("F cup", []))
    t.save(path)
    from ltlaux.learning.checkpoint import read_checkpoint, write_checkpoint

    arrays, meta = read_checkpoint(path)
    assert all(a.dtype != object for a in arrays.values()) and meta["learner"]["name"] == "deep"
    data = bytearray(path.read_bytes())
    data[-10] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="checksum"):
        Trainer.load(room(), path)
    write_checkpoint(path, {}, {"kind": "ltlaux.learning.Trainer", "learner": {"name": "quantum"}, **{
        k: 0 for k in ("keys", "residuals", "letters", "tasks", "hoa", "config", "behaviour", "seed", "rng",
                       "fingerprint", "warm_started")}})
    with pytest.raises(CheckpointError, match="expected the array 'delta' in a training checkpoint"):
        Trainer.load(room(), path)


def test_sampled_rows_are_the_state_space_tables_and_the_ablation_keeps_the_behaviour_state() -> None:
    t = deep()
    t.advance(300)
    learner, states = t.learner, t.bank
    batch = learner.buffer.sample(np.random.default_rng(0), 5_000, states, "all")
    col = learner.buffer.column[: learner.buffer.size]
    assert set(batch["state"].tolist()) == set(range(states.num_states))     # every state of every task
    slot_col = batch["next_state"]
    assert np.array_equal(slot_col, states.delta[batch["state"], _columns(learner, batch)])
    assert np.array_equal(batch["reward"], states.reward[batch["state"], _columns(learner, batch)].astype(np.float32))
    assert np.array_equal(batch["done"], batch["next_state"] >= states.num_states)     # the room never terminates
    assert learner.stats()["relabelled"] == 300 * states.num_states and len(col) == 300
    ablation = deep(config=SMALL.replace(relabel="behaviour"))
    ablation.advance(300)
    b = ablation.learner.buffer
    rows = b.sample(np.random.default_rng(1), 2_000, ablation.bank, "behaviour")
    assert set(rows["state"].tolist()) <= set(b.state[: b.size].tolist())
    assert ablation.learner.stats()["relabelled"] == 300


def _columns(learner, batch) -> np.ndarray:
    # which slot each sampled row came from is not returned: find it by the unique (obs, action, next_obs)
    b = learner.buffer
    keys = {(int(o), int(a), int(n)): int(c) for o, a, n, c in zip(b.obs[: b.size], b.action[: b.size],
                                                                  b.next_obs[: b.size], b.column[: b.size])}
    return np.array([keys[(int(o), int(a), int(n))] for o, a, n in zip(batch["obs"], batch["action"], batch["next_obs"])])


RM_TEXT = """0 # initial state
[3]
(0, 1, 'a&!b', ConstantRewardFunction(0.25))
(0, 0, '!a', ConstantRewardFunction(-0.5))
(0, 2, 'a&b', ConstantRewardFunction(2))
(1, 3, 'b', ConstantRewardFunction(1))
(1, 1, '!b', ConstantRewardFunction(0))
(2, 3, 'True', ConstantRewardFunction(0.5))
"""


def test_reward_machine_rewards_reach_the_deep_learner_as_they_reach_the_tabular_bank() -> None:
    """Every state of every task, every letter: the deep learner's reward table equals the
    tabular bank's, and both equal the automaton's own step (``rm.step``; a DFA: 1 on
    entering acceptance), an independent route; and the minibatches carry them."""
    from ltlaux.learning.policies import advance_automaton
    from ltlaux.learning.transitions import state_key_of

    rm = automata.parse_reward_machine(RM_TEXT, "two_rewards.txt")
    gym = __import__("gymnasium")

    def label(obs, info):
        return frozenset({"a"} if obs in (1, 2, 3) else {"a", "b"} if obs == 6 else {"b"} if obs in (14, 15) else ())

    make = lambda: gym.make("FrozenLake-v1", is_slippery=False)           # noqa: E731
    tab = Trainer.create(make(), rm, ["F(a & F b)"], labeller=label, config=TrainConfig(steps=300), behaviour="random")
    dee = Trainer.create(make(), rm, ["F(a & F b)"], labeller=label, config=SMALL, behaviour="random")
    tab.advance(300), dee.advance(300)
    letters = [frozenset(), frozenset({"a"}), frozenset({"b"}), frozenset({"a", "b"})]
    checked = set()
    for t, automaton in enumerate(dee.automata):
        for q in range(automaton.num_states):
            ud, ut = dee.bank.state_of(state_key_of(automaton, t, q)), tab.bank.state_of(state_key_of(automaton, t, q))
            if ud is None:                                  # a terminal state: no value, no row
                continue
            for letter in letters:
                _, expect, _, _ = advance_automaton(automaton, q, letter)
                assert dee.bank.reward[ud, dee.bank.column(letter)] == expect, (t, q, sorted(letter))
                if ut is not None:
                    assert tab.bank.reward[ut, tab.bank.column(letter)] == expect, (t, q, sorted(letter))
                    checked.add((t, q))
    assert len(checked) == 3 + 2               # the RM's three states and the DFA's two, reached by both learners
    assert {0.25, -0.5, 2.0, 1.0, 0.5} <= set(np.unique(dee.bank.reward).tolist())
    batch = dee.learner.buffer.sample(np.random.default_rng(0), 4_000, dee.bank, "all")
    assert set(np.unique(batch["reward"]).tolist()) - {0.0, 1.0}, "non-constant rewards reach the minibatches"


def test_the_targets_mask_done_rows_and_bootstrap_from_the_target_network_at_the_online_choice() -> None:
    t = deep(tasks=("F cup", ["F pot"]), config=SMALL.replace(gamma=0.5))
    learner = t.learner
    with torch.no_grad():
        for p in learner.target.parameters():
            p.add_(0.3)                        # the target network differs from the online one
    batch = {"next_obs": np.array([3, 3, 5]), "next_state": np.array([0, 1, 0]), "reward": np.array([0.0, 1.0, 0.5]),
             "done": np.array([False, True, False])}
    y = learner.targets(batch).numpy()
    x2 = learner._x(batch["next_obs"])
    u2 = torch.tensor([0, 1, 0])
    with torch.no_grad():
        best = learner.online(x2, u2).argmax(dim=1)
        want = learner.target(x2, u2).gather(1, best[:, None]).squeeze(1).numpy()
    assert y[1] == pytest.approx(1.0)                                    # done: no bootstrap
    assert y[0] == pytest.approx(0.5 * want[0]) and y[2] == pytest.approx(0.5 + 0.5 * want[2])
    plain = copy.copy(learner)
    plain.config = learner.config.replace(double=False)
    with torch.no_grad():
        most = learner.target(x2, u2).max(dim=1).values.numpy()
    assert plain.targets(batch).numpy()[0] == pytest.approx(0.5 * most[0])


def test_advantage_learning_subtracts_alpha_times_the_taken_actions_gap_under_the_target_network() -> None:
    t = deep(tasks=("F cup", ["F pot"]), config=SMALL.replace(gamma=0.5))
    learner = t.learner
    with torch.no_grad():
        for p in learner.target.parameters():
            p.add_(0.05 * torch.randn(p.shape, generator=torch.Generator().manual_seed(2)))
    batch = {"obs": np.array([1, 3, 4, 4]), "state": np.array([0, 1, 0, 0]), "action": np.array([0, 1, 2, 3]),
             "next_obs": np.array([3, 3, 5, 2]), "next_state": np.array([0, 1, 0, 1]),
             "reward": np.array([0.0, 1.0, 0.5, 0.0]), "done": np.array([False, True, False, False])}
    plain = learner.targets(batch).numpy()
    gapped = copy.copy(learner)
    gapped.config = learner.config.replace(advantage=0.75)
    with torch.no_grad():
        q = learner.target(learner._x(batch["obs"]), torch.tensor(batch["state"])).numpy()
    gap = q.max(axis=1) - q[np.arange(4), batch["action"]]
    assert (gap > 0).sum() >= 2                            # some rows took a non-greedy action
    assert np.allclose(gapped.targets(batch).numpy(), plain - 0.75 * gap, atol=1e-6)
    packed = gapped._x(batch["obs"])                       # the observations packed once, as _update passes them
    assert np.allclose(gapped.targets(batch, packed).numpy(), plain - 0.75 * gap, atol=1e-6)
    assert not np.allclose(gapped.targets(batch, gapped._x(batch["next_obs"])).numpy(), plain - 0.75 * gap, atol=1e-6)
    with pytest.raises(ConfigError, match=r"expected advantage in \[0, 1\), got 1.0"):
        DeepConfig(advantage=1.0)


def test_polyak_averaging_moves_the_target_by_tau_and_hard_copies_wait_for_target_update() -> None:
    t = deep(config=SMALL.replace(tau=0.25))
    learner = t.learner
    with torch.no_grad():
        for p in learner.online.parameters():
            p.add_(1.0)
    before = [p.clone() for p in learner.target.parameters()]
    learner.sync_target()
    for old, new, online in zip(before, learner.target.parameters(), learner.online.parameters()):
        assert torch.allclose(new, 0.75 * old + 0.25 * online)
    hard = deep(config=SMALL.replace(target_update=3)).learner
    with torch.no_grad():
        for p in hard.online.parameters():
            p.add_(1.0)
    hard.updates = 2
    hard.sync_target()
    assert not same(list(hard.target.state_dict().values()), list(hard.online.state_dict().values()))
    hard.updates = 3
    hard.sync_target()
    assert same(list(hard.target.state_dict().values()), list(hard.online.state_dict().values()))


def test_termination_does_not_bootstrap_and_truncation_does() -> None:
    lake = __import__("gymnasium").make("FrozenLake-v1", is_slippery=False)   # holes terminate, 100-step limit

    def label(obs, info):
        return frozenset({"goal"} if obs == 15 else ())

    t = Trainer.create(lake, "F goal", labeller=label, config=SMALL.replace(horizon=100, learning_starts=10**6),
                       behaviour="random")
    t.advance(600)
    b = t.learner.buffer
    holes = np.isin(b.next_obs[: b.size], [5, 7, 11, 12])
    ends = holes | (b.next_obs[: b.size] == 15)                    # FrozenLake terminates in holes and at the goal
    assert holes.any() and np.array_equal(b.terminated[: b.size], ends)
    batch = b.sample(np.random.default_rng(0), 3_000, t.bank, "all")
    in_hole = np.isin(batch["next_obs"], [5, 7, 11, 12])
    assert batch["done"][in_hole].all()
    short = Trainer.create(room(), "F cup", config=SMALL.replace(horizon=3, learning_starts=10**6, epsilon=1.0))
    short.advance(60)
    assert not short.learner.buffer.terminated[: short.learner.buffer.size].any()   # the horizon only truncates


def test_episodes_end_when_the_behaviour_task_ends_or_at_the_horizon() -> None:
    cfg = SMALL.replace(horizon=5, learning_starts=10**6, epsilon=1.0, epsilon_start=1.0, chunk_steps=1)
    t = deep(tasks=("F cup", []), config=cfg)
    lengths, start = [], 0
    for _ in range(300):
        before = t.episodes
        t.advance(t.step + 1)
        if t.episodes > before:
            lengths.append(t.step - start)
            start = t.step
    assert max(lengths) == 5 and min(lengths) >= 1 and len(lengths) == t.episodes
    short = sum(1 for n in lengths if n < 5)          # F cup cannot die: shorter episodes ended by acceptance
    assert 1 <= short <= t.accepted_episodes <= len(lengths)


def test_a_tiny_env_learns_every_task_at_the_optimum() -> None:
    cfg = DeepConfig(steps=3000, eval_interval=1500, learning_starts=200, hidden=(64,), batch_size=64, horizon=30,
                     epsilon_decay_steps=1000, target_update=100, gamma=0.9, lr=1e-3, train_every=1)
    run = train(room(), *TASKS, behaviour="random", config=cfg)
    assert run.learner == "deep" and run.optimal_steps == (7, 3, 7)
    assert run.optimal_success == (True, True, True), (run.final_steps, run.optimal_steps)
    act = run.policy(1)
    q = act.start(frozenset())
    assert act(room().reset(seed=0)[0], q) == 2 and act.bank_state(q) is not None     # F pan: first step down


def test_noisy_xy_observations_use_dense_features_and_a_wrapper_hides_the_optimum() -> None:
    env = NoisyXY(room(observation="xy"), sigma=0.2)
    t = deep(env, tasks=("F cup", []))
    t.advance(80)
    assert not t.learner.sparse and t.learner.features.dim == 2 and t.learner.buffer.obs.dtype == np.float32
    assert t.optimum.steps.tolist() == [-1] and not t.result().optimum_known
    assert deep(room(), tasks=("F cup", [])).optimum.steps.tolist() == [3]      # the house itself: exact


def test_inputs_are_checked() -> None:
    with pytest.raises(ConfigError, match="expected config a TrainConfig or a DeepConfig, got dict"):
        Trainer.create(room(), "F cup", config={"steps": 3})
    with pytest.raises(ConfigError, match="expected aux_tasks a list of tasks, got 'F pot'"):
        Trainer.create(room(), "F cup", "F pot", config=SMALL)
    with pytest.raises(ConfigError, match="expected gamma in \\(0, 1\\], got 1.5"):
        DeepConfig(gamma=1.5)
    with pytest.raises(ConfigError, match="expected a target task that the start cell's label does not decide, got G!cup"):
        Trainer.create(room(), "G !cup", config=SMALL)
    with pytest.raises(ConfigError, match="expected no warm_start with learner='deep'"):
        Trainer.create(room(), "F cup", config=SMALL, warm_start="x.ckpt")
    with pytest.raises(ConfigError, match="expected route 'auto' or 'step' with learner='deep'"):
        Trainer.create(room(), "F cup", config=SMALL, route="arrays")
    with pytest.raises(ConfigError, match="expected a DeepConfig for learner='deep', got TrainConfig"):
        train(room(), "F cup", learner="deep", config=TrainConfig())


def test_an_opaque_env_trains_without_optimum() -> None:
    t = deep(Opaque(kitchen()), tasks=("F fridge", []))
    t.advance(50)
    assert t.optimum.steps.tolist() == [-1] and t.result().optimal_success == (False,)


class AlternatingStart(__import__("gymnasium").Wrapper):
    """Every other reset starts on the cup (a label that kills ``!cup U pot`` at once)."""

    def __init__(self, env):
        super().__init__(env)
        self.resets = 0

    def reset(self, *, seed=None, options=None):
        self.resets += 1
        return self.env.reset(seed=seed, options={"start": (1, 1)} if self.resets % 2 == 0 else None)


@pytest.mark.parametrize("learner", ["tabular", "deep"])
def test_a_reset_label_that_decides_the_behaviour_task_ends_the_episode_after_one_step(learner) -> None:
    cfg = (SMALL.replace(horizon=4, learning_starts=10**6) if learner == "deep"
           else TrainConfig(horizon=4, steps=50, eval_interval=50, chunk_steps=1))
    for relabel in (("all", "behaviour") if learner == "deep" else ("all",)):
        c = cfg.replace(relabel=relabel) if learner == "deep" else cfg
        t = Trainer.create(AlternatingStart(room()), "!cup U pot", config=c, route="step")
        lengths, start = [], 0
        for _ in range(50):
            before = t.episodes
            t.advance(t.step + 1)
            if t.episodes > before:
                lengths.append(t.step - start)
                start = t.step
        assert t.step == 50 and lengths.count(1) >= len(lengths) // 2 - 1 > 3      # every other episode: one step
        if learner == "deep" and relabel == "all":
            assert t.learner.buffer.size == 50
        elif learner == "deep":   # steps taken from a decided start have no behaviour state to store
            assert 0 < t.learner.buffer.size < 50
