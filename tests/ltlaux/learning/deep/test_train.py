"""The counterfactual DQN: determinism, checkpoints and resume, semantics, a tiny env learns."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import homegrid
from ltlaux.learning.deep import DeepConfig, DeepTrainer, resume_deep, train_deep
from ltlaux.envs.examples import NoisyXY, kitchen
from ltlaux.errors import CheckpointError, ConfigError

torch.set_num_threads(1)

OBJECTS = "".join(
    f'[[object]]\nname = "{n}"\nletter = "{c}"\nzone = "room"\ndescription = "A {n}."\n\n'
    for n, c in (("cup", "A"), ("pot", "B"), ("pan", "C"))
)
ROOM = "#######\n#A...B#\n#..@..#\n#C....#\n#######\n"
SMALL = DeepConfig(steps=600, eval_interval=300, learning_starts=50, hidden=(16,), batch_size=16, horizon=20,
                   epsilon_decay_steps=200, buffer_size=400, target_update=50, train_every=4)


def room(**kwargs):
    return homegrid.load_map(ROOM, OBJECTS, max_episode_steps=None, **kwargs)


def weights(trainer: DeepTrainer) -> list[torch.Tensor]:
    return [v.clone() for v in trainer.online.state_dict().values()]


def same(a: list[torch.Tensor], b: list[torch.Tensor]) -> bool:
    return len(a) == len(b) and all(torch.equal(x, y) for x, y in zip(a, b))


TASKS = ("F(cup & F pot)", ["F pan", "F(pot & F cup)"])


def test_equal_seeds_give_equal_runs_and_other_seeds_differ() -> None:
    runs = [DeepTrainer.create(room(), *TASKS, config=SMALL.replace(seed=s)) for s in (3, 3, 4)]
    for t in runs:
        t.advance(400)
    assert same(weights(runs[0]), weights(runs[1]))
    assert np.array_equal(runs[0].buffer.obs, runs[1].buffer.obs)
    assert not same(weights(runs[0]), weights(runs[2]))


def test_checkpoint_round_trip_and_resume_is_bit_identical(tmp_path) -> None:
    path = tmp_path / "deep.ckpt"
    straight = DeepTrainer.create(room(), *TASKS, behaviour="round-robin", config=SMALL)
    straight.advance(600)
    saved = DeepTrainer.create(room(), *TASKS, behaviour="round-robin", config=SMALL)
    saved.advance(237)                          # mid-episode, mid-epsilon-schedule, after updates began
    saved.save(path)
    loaded = DeepTrainer.load(path)
    # the round trip keeps everything
    assert same(weights(loaded), weights(saved))
    assert same([v for v in loaded.target.state_dict().values()], [v for v in saved.target.state_dict().values()])
    for k, v in saved.buffer.state_dict().items():
        assert np.array_equal(np.asarray(loaded.buffer.state_dict()[k]), np.asarray(v)), k
    assert loaded.rng.bit_generator.state == saved.rng.bit_generator.state
    assert (loaded.step, loaded.updates, loaded.u, loaded.t_episode, loaded.task) == \
        (saved.step, saved.updates, saved.u, saved.t_episode, saved.task)
    # and the resumed run continues exactly as the uninterrupted one
    run = resume_deep(path, 600)
    assert same(weights(DeepTrainer.load(path)), weights(straight))
    assert run.curves.steps.tolist() == [0, 300, 600]
    assert np.array_equal(run.curves.success, straight.result().curves.success)
    assert run.relabelled == straight.relabelled and run.episodes == straight.episodes
    again = DeepTrainer.load(path)
    for name in ("visits", "visits_first", "visits_current", "visits_last"):
        assert np.array_equal(getattr(again, name), getattr(straight, name)), name
    # the start cell at every reset and the cell entered at every step
    assert int(straight.visits.sum()) == straight.step + straight.episodes + 1


def test_a_corrupted_or_foreign_checkpoint_is_refused(tmp_path) -> None:
    path = tmp_path / "deep.ckpt"
    t = DeepTrainer.create(room(), "F cup", config=SMALL)
    t.save(path)
    data = bytearray(path.read_bytes())
    data[-10] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="checksum"):
        DeepTrainer.load(path)
    from ltlaux.learning.checkpoint import write_checkpoint

    write_checkpoint(path, {}, {"kind": "ltlaux.learning.Trainer"})
    with pytest.raises(CheckpointError, match="expected a deep training checkpoint, got kind 'ltlaux.learning.Trainer'"):
        DeepTrainer.load(path)


def test_every_step_is_stored_for_every_state_and_the_ablation_stores_one() -> None:
    full = DeepTrainer.create(room(), *TASKS, config=SMALL)
    full.advance(100)
    U = full.space.num_states
    assert full.relabelled == 100 * U and full.buffer.rows == U
    assert full.buffer.state[: full.buffer.size].tolist() == [list(range(U))] * full.buffer.size
    ablation = DeepTrainer.create(room(), *TASKS, config=SMALL.replace(relabel="behaviour"))
    ablation.advance(100)
    assert ablation.relabelled == 100 and ablation.buffer.rows == 1
    # the rows agree with the automaton: reward exactly where the next state is acceptance
    b = full.buffer
    assert np.array_equal(b.reward[: b.size] == 1.0, b.next_state[: b.size] == full.space.accept_id)
    assert np.array_equal(b.done[: b.size], b.next_state[: b.size] >= U)


def test_episodes_end_when_the_behaviour_task_ends_or_at_the_horizon() -> None:
    cfg = SMALL.replace(horizon=5, learning_starts=10**6, epsilon=1.0, epsilon_start=1.0)
    t = DeepTrainer.create(room(), "F cup", config=cfg)
    lengths, start = [], 0
    for _ in range(300):
        before = t.episodes
        t.advance(t.step + 1)
        if t.episodes > before:
            lengths.append(t.step - start)
            start = t.step
    assert max(lengths) == 5 and min(lengths) >= 1 and len(lengths) == t.episodes
    # F cup cannot die: an episode shorter than the horizon ended by acceptance
    short = sum(1 for n in lengths if n < 5)
    assert short >= 1 and short <= t.accepted <= len(lengths)
    assert t.t_episode < 5


def test_round_robin_follows_each_task_in_turn() -> None:
    cfg = SMALL.replace(horizon=3, learning_starts=10**6)
    t = DeepTrainer.create(room(), *TASKS, behaviour="round-robin", config=cfg)
    followed = []
    for _ in range(4):
        followed.append(t.task)
        t.advance(t.step + 3)
    assert followed == [0, 1, 2, 0]


def test_a_tiny_env_learns_every_task_at_the_optimum() -> None:
    cfg = DeepConfig(steps=3000, eval_interval=1500, learning_starts=200, hidden=(64,), batch_size=64, horizon=30,
                     epsilon_decay_steps=1000, target_update=100, gamma=0.9)
    run = train_deep(room(), *TASKS, behaviour="random", config=cfg)
    assert run.optimal_steps == (7, 3, 7)
    assert run.optimal_success == (True, True, True), (run.final_steps, run.optimal_steps)


def test_noisy_xy_observations_use_dense_features() -> None:
    env = NoisyXY(room(observation="xy"), sigma=0.2)
    t = DeepTrainer.create(env, "F cup", config=SMALL)
    t.advance(80)
    assert not t.sparse and t.features.dim == 2 and t.buffer.obs.dtype == np.float32
    assert t.optimum == (3,)         # the unwrapped house still gives the BFS optimum


def test_inputs_are_checked() -> None:
    with pytest.raises(ConfigError, match="expected config a DeepConfig, got dict"):
        DeepTrainer.create(room(), "F cup", config={"steps": 3})
    with pytest.raises(ConfigError, match="expected aux_tasks a list of tasks, got 'F pot'"):
        DeepTrainer.create(room(), "F cup", "F pot", config=SMALL)
    with pytest.raises(ConfigError, match="expected gamma in \\(0, 1\\], got 1.5"):
        DeepConfig(gamma=1.5)
    with pytest.raises(ConfigError, match="expected a target task that the start label does not decide, got G!cup"):
        DeepTrainer.create(room(), "G !cup", config=SMALL)


def test_kitchen_is_the_built_in_kitchen() -> None:
    env = kitchen()
    w, house = env.unwrapped.world, homegrid.make().unwrapped.world
    names = env.unwrapped.catalogue.names
    assert len(names) == 14 and all(env.unwrapped.catalogue[n].zone == "kitchen" for n in names)
    for n in names:
        assert env.unwrapped.catalogue[n].cells == homegrid.make().unwrapped.catalogue[n].cells
    assert int(w.is_floor.sum()) == 99 and house.num_cells > w.num_cells


def test_noise_is_seeded_by_reset_and_the_opaque_env_hides_the_world() -> None:
    from ltlaux.envs.examples import Opaque

    a, b = NoisyXY(kitchen(observation="xy"), sigma=0.5), NoisyXY(kitchen(observation="xy"), sigma=0.5)
    walk = [1, 1, 2, 3, 0]
    seq = [[a.reset(seed=5)[0]] + [a.step(x)[0] for x in walk], [b.reset(seed=5)[0]] + [b.step(x)[0] for x in walk]]
    assert np.array_equal(np.array(seq[0]), np.array(seq[1]))
    assert not np.array_equal(a.reset(seed=6)[0], seq[0][0])
    env = Opaque(kitchen())
    t = DeepTrainer.create(env, "F fridge", config=SMALL)
    assert t.optimum is None and t.result().optimal_success is None


class AlternatingStart(__import__("gymnasium").Wrapper):
    """Every other reset starts on the cup (a label that kills ``!cup U pot`` at once)."""

    def __init__(self, env):
        super().__init__(env)
        self.resets = 0

    def reset(self, *, seed=None, options=None):
        self.resets += 1
        return self.env.reset(seed=seed, options={"start": (1, 1)} if self.resets % 2 == 0 else None)


def test_a_reset_label_that_decides_the_behaviour_task_ends_the_episode_after_one_step() -> None:
    cfg = SMALL.replace(horizon=4, learning_starts=10**6)
    for relabel in ("all", "behaviour"):
        t = DeepTrainer.create(AlternatingStart(room()), "!cup U pot", config=cfg.replace(relabel=relabel))
        t.advance(50)
        assert t.step == 50 and t.episodes >= 50 // 5
        if relabel == "all":
            assert t.buffer.size == 50 and t.relabelled == 50 * t.space.num_states
        else:   # steps taken from a decided start have no behaviour state to store
            assert t.buffer.size == t.relabelled and 0 < t.relabelled < 50
