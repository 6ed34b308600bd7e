"""A failing env or labeller ends the run in one line naming it, after saving what was learned."""

from __future__ import annotations

import pytest

from ltlaux.cli import main
from ltlaux.learning.checkpoint import read_checkpoint

FLAKY = "tests.ltlaux.envs.flaky:Flaky-v0"


def test_env_step_error_saves_the_run_first(capsys, tmp_path):
    ckpt = tmp_path / "run.ckpt"
    code = main(["train", "F goal", "--env", FLAKY, "--steps", "5000", "--checkpoint", str(ckpt), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("ltlaux train: error: the env's step raised RuntimeError: sensor lost (action ")
    assert err[0].endswith(f"; saved a checkpoint holding 1,500 steps to {ckpt}".replace("1,500", "1500"))
    assert ckpt.exists() and read_checkpoint(ckpt) is not None


def test_env_step_error_without_checkpoint(capsys):
    assert main(["train", "F goal", "--env", FLAKY, "--steps", "5000", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("; stopped at step 1500 of 5000, nothing saved (no --checkpoint)")


def test_env_reset_error(capsys):
    assert main(["train", "F goal", "--env", FLAKY, "--env-arg", "fail_reset=true", "--steps", "500",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "the env's reset raised OSError: camera unplugged" in err and "Traceback" not in err


@pytest.mark.parametrize("labeller, message", [
    ("tests.ltlaux.commands.labellers:raises", "the labeller raises raised KeyError: 'colour' at observation 0"),
    ("tests.ltlaux.commands.labellers:ints", "expected the labeller ints to return a frozenset of proposition "
                                              "names, got set {1, 2} at observation 0"),
    ("tests.ltlaux.commands.labellers:nothing", "expected the labeller nothing to return a frozenset of "
                                                 "proposition names, got NoneType None at observation 0"),
    ("tests.ltlaux.commands.labellers:one", "expected a labeller taking (obs, info) or (obs, info, reward, "
                                             "terminated), got one(obs)"),
])
def test_labeller_errors_are_one_line(capsys, labeller, message):
    assert main(["train", "F goal", "--env", "FrozenLake-v1", "--labeller", labeller, "--steps", "500",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"ltlaux train: error: {message}"]


def test_labeller_errors_in_the_paper_experiment(capsys, tmp_path):
    code = main(["experiment", "paper", "--env", "FrozenLake-v1", "--task", "F goal", "--labeller",
                 "tests.ltlaux.commands.labellers:ints", "--seeds", "1", "--steps", "500", "--serial",
                 "--no-progress", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and err[-1].endswith("got set {1, 2} at observation 0") and len(err) == 1


def test_checkpoint_onto_a_fifo_or_device_is_refused(capsys, tmp_path):
    import os

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert main(["train", "F fridge", "--steps", "100", "--checkpoint", str(fifo), "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == (f"ltlaux train: error: expected --checkpoint a regular file or a new "
                                               f"one, got '{fifo}' (a FIFO)")
    assert fifo.is_fifo()
    assert main(["train", "F fridge", "--steps", "100", "--checkpoint", "/dev/null", "--no-progress"]) == 2
    assert "(a character device)" in capsys.readouterr().err


def test_the_writer_never_replaces_a_fifo(tmp_path):
    import os

    from ltlaux._atomic import atomic_write

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(OSError, match="expected a regular file"):
        atomic_write(fifo, "x")
    assert fifo.is_fifo() and [p.name for p in tmp_path.iterdir()] == ["pipe"]


def test_resume_checks_every_env_argument_and_the_labeller(capsys, tmp_path):
    ckpt = tmp_path / "lake.ckpt"
    base = ["--env", "FrozenLake-v1", "--labeller", "ltlaux.envs.labelling:frozen_lake_labeller", "--no-progress"]
    assert main(["train", "F goal", *base, "--env-arg", "is_slippery=false", "--steps", "2000",
                 "--checkpoint", str(ckpt)]) == 0
    capsys.readouterr()
    # the same env id and spaces, other dynamics: refused
    assert main(["train", "--resume", str(ckpt), *base, "--steps", "3000"]) == 2
    err = capsys.readouterr().err
    assert "expected the environment the checkpoint was made in (FrozenLake-v1, actions Discrete(4), observations " \
           "Discrete(16), made with is_slippery=False, map_name='4x4'" in err and \
           "got FrozenLake-v1, actions Discrete(4), observations Discrete(16), made with map_name='4x4'" in err
    other = ["--env", "FrozenLake-v1", "--env-arg", "is_slippery=false", "--labeller",
             "ltlaux.envs.toy_text:frozen_lake_places", "--no-progress"]
    assert main(["train", "--resume", str(ckpt), *other, "--steps", "3000"]) == 2
    assert ("expected the labeller the run was trained with (ltlaux.envs.labelling:frozen_lake_labeller), got "
            "ltlaux.envs.toy_text:frozen_lake_places") in capsys.readouterr().err
    assert main(["train", "--resume", str(ckpt), *base, "--env-arg", "is_slippery=false", "--steps", "3000"]) == 0


def test_interrupt_hint_carries_the_env_flags():
    import argparse

    from ltlaux.commands._interrupt import resume_command

    ns = argparse.Namespace(env_id="Taxi-v4", env_arg=["is_rainy=true"], labeller="ltlaux.envs.toy_text:taxi_places",
                            wrappers=["a.b:C"], map_path=None, objects_path=None)
    assert resume_command(ns, "my run.ckpt") == ("ltlaux train --resume 'my run.ckpt' --env Taxi-v4 --env-arg "
                                                 "is_rainy=true --labeller ltlaux.envs.toy_text:taxi_places "
                                                 "--wrapper a.b:C")
