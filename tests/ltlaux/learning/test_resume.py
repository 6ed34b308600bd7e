"""Resume bit-identically, chunking invariance, warm starts, and checkpoint errors."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings

import homegrid
from ltlaux.errors import CheckpointError, ConfigError
from ltlaux.learning import TrainConfig, load_bank, resume, train
from ltlaux.learning.trainer import Trainer
from ltlaux.learning.sources import world_fingerprint as _fingerprint
from tests.ltlaux.learning.tasks import PAPER_TASK, mixed_aux
from tests.strategies import learn_behaviours, learn_seeds, learn_steps


def _same(a, b):
    assert np.array_equal(a.bank.q_cells, b.bank.q_cells)
    assert np.array_equal(a.curves.steps, b.curves.steps)
    assert np.array_equal(a.curves.success, b.curves.success)
    assert np.array_equal(a.curves.normalised_return, b.curves.normalised_return, equal_nan=True)
    for name in ("visits", "visits_first_episode", "visits_last_episode"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert (a.episodes, a.accepted_episodes, a.steps) == (b.episodes, b.accepted_episodes, b.steps)
    assert a.final_success == b.final_success


@pytest.fixture(scope="module")
def house():
    env = homegrid.make()
    return env, mixed_aux(env.unwrapped.catalogue.names)[:10]


@pytest.mark.parametrize("behaviour", ["epsilon-greedy", "random", "round-robin"])
def test_interrupted_and_resumed_equals_uninterrupted(tmp_path, house, behaviour):
    env, aux = house
    cfg = TrainConfig(steps=120_000, eval_interval=10_000, chunk_steps=7_919, horizon=400, seed=3)
    whole = train(env, PAPER_TASK, aux, behaviour=behaviour, config=cfg.replace(steps=300_000))
    path = tmp_path / "run.ckpt"
    first = train(env, PAPER_TASK, aux, behaviour=behaviour, config=cfg, checkpoint_path=path, checkpoint_every=50_000)
    assert first.steps == 120_000
    middle = resume(homegrid.make(), path, steps=212_345)        # a fresh env object, same house
    assert middle.steps == 212_345
    rest = resume(homegrid.make(), path, steps=300_000)
    _same(rest, whole)
    assert whole.episodes > 100


@settings(max_examples=10, deadline=None)
@given(chunk=learn_steps(1, 5_000), seed=learn_seeds(10))
def test_chunk_size_does_not_change_the_run(house, chunk, seed):
    env, aux = house
    cfg = TrainConfig(steps=20_000, eval_interval=3_000, horizon=300, seed=seed)
    _same(train(env, PAPER_TASK, aux[:3], config=cfg), train(env, PAPER_TASK, aux[:3], config=cfg.replace(chunk_steps=chunk)))


def test_seed_argument_overrides_config_and_changes_the_run(house):
    env, aux = house
    cfg = TrainConfig(steps=5_000, eval_interval=5_000, seed=1)
    a, b = train(env, PAPER_TASK, aux[:2], config=cfg, seed=2), train(env, PAPER_TASK, aux[:2], config=cfg.replace(seed=2))
    _same(a, b)
    assert not np.array_equal(train(env, PAPER_TASK, aux[:2], config=cfg).visits, a.visits)


def test_warm_start_initialises_shared_states(tmp_path):
    # 1,000-step episodes (the default horizon; no 500-step TimeLimit, which both routes honour).
    # With 500-step episodes the advantage below holds at seeds 1 and 2 (13 vs 5, 12 vs 7
    # successful evaluations) but not at seed 0 (7 vs 9).
    env = homegrid.make(max_episode_steps=None)
    path = tmp_path / "bank.ckpt"
    cfg = TrainConfig(steps=400_000, eval_interval=100_000)
    first = train(env, "F(fridge & F(chicken & F stove))", [], config=cfg, checkpoint_path=path)
    saved = load_bank(path)
    assert np.array_equal(saved.q_cells, first.bank.q_cells)
    # the new task shares its two last subtasks (F(chicken & F stove), F stove) with the saved bank
    new = Trainer.create(env, "F(seasoning & F(chicken & F stove))", [], config=cfg, warm_start=path)
    assert new.warm_started == 2
    for key in set(new.bank.keys) & set(saved.keys):
        assert np.array_equal(new.bank.q_for_key(key), saved.q_for_key(key))
    fresh_key = [k for k in new.bank.keys if saved.state_of(k) is None]
    assert len(fresh_key) == 1 and np.all(new.bank.q_for_key(fresh_key[0]) == 0.0)
    # warm-started, the new task is solved greedily sooner than from scratch (measured at
    # seeds 0-2: from 60-70k steps against 120-130k)
    short = cfg.replace(steps=150_000, eval_interval=10_000)
    warm = train(env, "F(seasoning & F(chicken & F stove))", [], config=short, warm_start=first.bank)
    cold = train(env, "F(seasoning & F(chicken & F stove))", [], config=short)
    assert warm.curves.success[:, 0].sum() > cold.curves.success[:, 0].sum()
    # a task made only of saved subtasks is solved before its first step
    suffix = train(env, "F(chicken & F stove)", [], config=cfg.replace(steps=0), warm_start=first.bank)
    assert suffix.warm_started == 2 and suffix.final_success == (True,)
    assert suffix.curves.steps.tolist() == [0] and suffix.curves.success.tolist() == [[True]]


def test_warm_start_from_another_grid_is_refused(house):
    env, _ = house
    small = homegrid.load_map("#####\n#@.C#\n#####\n",
                              '[[object]]\nname = "fridge"\nletter = "C"\nzone = "k"\ndescription = "A cup."\n')
    bank = train(small, "F fridge", [], config=TrainConfig(steps=100, eval_interval=100)).bank
    with pytest.raises(ConfigError, match=re.escape(
            "expected a warm-start bank over 609 cells and 4 actions, got 15 cells and 4 actions")):
        Trainer.create(env, "F fridge", [], warm_start=bank)


def test_resume_detects_corruption_and_other_environments(tmp_path, house):
    env, _ = house
    path = tmp_path / "run.ckpt"
    train(env, "F fridge", [], config=TrainConfig(steps=1_000, eval_interval=500), checkpoint_path=path)
    small = homegrid.load_map("#####\n#@.C#\n#####\n",
                              '[[object]]\nname = "fridge"\nletter = "C"\nzone = "k"\ndescription = "A cup."\n')
    made, other = _fingerprint(env.unwrapped.world)[:12], _fingerprint(small.unwrapped.world)[:12]
    with pytest.raises(CheckpointError, match="^" + re.escape(
            f"expected the environment the checkpoint was made in (fingerprint {made}), "
            f"got fingerprint {other} in {path}") + "$"):
        resume(small, path, steps=2_000)
    with pytest.raises(ConfigError, match=re.escape("expected steps an integer >= 1000 (the checkpoint's step), got 10")):
        resume(env, path, steps=10)
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x40
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match=r"\(corrupted file\)$"):
        resume(env, path, steps=2_000)
    path.write_bytes(bytes(data[: len(data) // 3]))
    with pytest.raises(CheckpointError, match=r"\(truncated file\)$"):
        resume(env, path, steps=2_000)


def test_steps_keyword_and_bad_config(house):
    env, _ = house
    run = train(env, "F fridge", [], steps=1_000, seed=0)
    assert run.steps == 1_000 and run.config.steps == 1_000
    with pytest.raises(ConfigError, match=re.escape("expected config a TrainConfig or a DeepConfig, got dict")):
        train(env, "F fridge", [], config={"steps": 5})
    with pytest.raises(ConfigError, match=re.escape("expected config a TrainConfig or a DeepConfig, got dict")):
        train(env, "F fridge", [], config={"steps": 5}, steps=3)


@settings(max_examples=10, deadline=None)
@given(split=learn_steps(0, 30_000), behaviour=learn_behaviours(), seed=learn_seeds(100))
def test_resume_at_any_step_equals_uninterrupted(tmp_path_factory, house, split, behaviour, seed):
    env, aux = house
    cfg = TrainConfig(steps=30_000, eval_interval=4_000, horizon=250, epsilon=0.3, seed=seed)
    path = tmp_path_factory.mktemp("r") / "run.ckpt"
    train(env, PAPER_TASK, aux[:4], behaviour=behaviour, config=cfg.replace(steps=split), checkpoint_path=path)
    _same(resume(env, path, steps=30_000), train(env, PAPER_TASK, aux[:4], behaviour=behaviour, config=cfg))
