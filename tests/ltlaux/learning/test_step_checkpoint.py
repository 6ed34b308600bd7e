"""Checkpoints of step-route runs: everything but the env's own state is saved; a resume starts a new episode."""

from __future__ import annotations

import json
import re

import gymnasium
import numpy as np
import pytest

import homegrid  # noqa: F401  (registers HomeGrid-v0)
from ltlaux.errors import CheckpointError
from ltlaux.envs.labelling import frozen_lake_labeller
from ltlaux.learning import TrainConfig, Trainer, resume, train
from tests.strictjson import strict_loads

LAKE = "!hole U goal"
CFG = TrainConfig(steps=6_000, eval_interval=2_000, alpha=0.1, gamma=0.99, seed=3)


def _lake():
    return gymnasium.make("FrozenLake-v1", is_slippery=True)


def test_a_saved_step_run_resumes_with_its_tables_counters_and_generator(tmp_path):
    path = tmp_path / "lake.ckpt"
    trainer = Trainer.create(_lake(), LAKE, [], "random", CFG, labeller=frozen_lake_labeller)
    trainer.advance(3_000)
    trainer.save(path)
    loaded = Trainer.load(_lake(), path)         # the labeller is imported back by name
    assert loaded.route == "step" and loaded.step == 3_000
    assert np.array_equal(loaded.bank.q_cells, trainer.bank.q_cells)
    assert loaded.rng.bit_generator.state == trainer.rng.bit_generator.state
    assert loaded.curve_steps == trainer.curve_steps == [0, 2_000]
    # the interrupted episode ends at the checkpoint: one more episode, a fresh one at the start
    assert loaded.episodes == trainer.episodes + 1 and loaded.state[2] == 0 and loaded.state[0] == 0
    assert loaded.stepper.labeller is frozen_lake_labeller
    run = loaded.run()
    assert run.steps == 6_000 and run.curves.steps.tolist() == [0, 2_000, 4_000, 6_000]
    assert run.route == "step" and run.time_limit == 100


def test_resuming_twice_from_one_checkpoint_gives_the_same_run(tmp_path):
    path = tmp_path / "lake.ckpt"
    train(_lake(), LAKE, [], labeller=frozen_lake_labeller, behaviour="random", config=CFG.replace(steps=2_500),
          checkpoint_path=path)
    saved = path.read_bytes()
    a = resume(_lake(), path, steps=6_000)
    path.write_bytes(saved)
    b = resume(_lake(), path, steps=6_000)
    assert np.array_equal(a.bank.q, b.bank.q) and a.episodes == b.episodes
    assert json.dumps(a.curves.to_dict()) == json.dumps(b.curves.to_dict())


def test_hashable_observations_are_saved_and_restored(tmp_path):
    # HomeGrid with (x, y) array observations: the index is a table of first-seen observations
    path = tmp_path / "xy.ckpt"

    def make():
        return gymnasium.make("HomeGrid-v0", observation="xy")

    trainer = Trainer.create(make(), "F(fridge & F stove)", ["F sofa"], "random", TrainConfig(steps=4_000, seed=0),
                             route="step")
    trainer.advance(2_000)
    trainer.save(path)
    loaded = Trainer.load(make(), path)
    assert loaded.stepper.cells.offset is None
    assert loaded.stepper.cells.table == trainer.stepper.cells.table
    assert loaded.bank.q_cells.shape == trainer.bank.q_cells.shape
    assert loaded.run().steps == 4_000


def test_a_checkpoint_refuses_another_env_and_an_anonymous_labeller(tmp_path):
    path = tmp_path / "lake.ckpt"
    train(_lake(), LAKE, [], labeller=frozen_lake_labeller, behaviour="random", config=CFG.replace(steps=500),
          checkpoint_path=path)
    with pytest.raises(CheckpointError, match=re.escape(
            "expected the environment the checkpoint was made in (FrozenLake-v1, actions Discrete(4), observations "
            "Discrete(16), made with is_slippery=True, map_name='4x4', wrappers TimeLimit/OrderEnforcing/"
            "PassiveEnvChecker), got CliffWalking-v1, actions Discrete(4), observations Discrete(48), made with no "
            "keywords, wrappers OrderEnforcing/PassiveEnvChecker in ")):
        resume(gymnasium.make("CliffWalking-v1"), path)
    anonymous = tmp_path / "anon.ckpt"
    label = lambda obs, info: frozen_lake_labeller(obs, info)  # noqa: E731 - a labeller with no import path
    train(_lake(), LAKE, [], labeller=label, behaviour="random", config=CFG.replace(steps=500),
          checkpoint_path=anonymous)
    with pytest.raises(CheckpointError, match=re.escape(
            "expected labeller= (the run was trained with a labeller that cannot be imported by name), got none for ")):
        resume(_lake(), anonymous, steps=1_000)
    assert resume(_lake(), anonymous, steps=1_000, labeller=label).steps == 1_000


def test_cli_checkpoints_and_resumes_a_step_run(tmp_path, capsys):
    from ltlaux.cli import main

    path = tmp_path / "lake.ckpt"
    common = ["--env", "FrozenLake-v1", "--no-progress", "--json"]
    assert main(["train", LAKE, "--labeller", "ltlaux.envs.labelling:frozen_lake_labeller", "--behaviour", "random",
                 "--steps", "2000", "--checkpoint", str(path), *common]) == 0
    first = strict_loads(capsys.readouterr().out)
    assert main(["train", "--resume", str(path), "--steps", "4000", *common]) == 0
    second = strict_loads(capsys.readouterr().out)
    assert first["route"] == second["route"] == "step"
    assert (first["steps"], second["steps"]) == (2_000, 4_000) and second["episodes"] > first["episodes"]


def test_cli_resume_refuses_another_labeller(tmp_path, capsys):
    from ltlaux.cli import main

    path = tmp_path / "lake.ckpt"
    assert main(["train", LAKE, "--env", "FrozenLake-v1", "--labeller", "ltlaux.envs.labelling:frozen_lake_labeller",
                 "--steps", "500", "--checkpoint", str(path), "--no-progress", "--json"]) == 0
    capsys.readouterr()
    assert main(["train", "--resume", str(path), "--env", "FrozenLake-v1", "--labeller",
                 "ltlaux.envs.labelling:frozen_lake_8x8_labeller", "--steps", "1000", "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == (
        "ltlaux train: error: expected the labeller the run was trained with "
        "(ltlaux.envs.labelling:frozen_lake_labeller), got ltlaux.envs.labelling:frozen_lake_8x8_labeller for "
        f"{path}")
