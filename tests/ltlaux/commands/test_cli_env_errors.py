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
