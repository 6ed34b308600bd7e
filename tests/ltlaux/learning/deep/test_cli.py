"""``ltlaux train --learner deep``: table, JSON, checkpoint and resume."""

from __future__ import annotations

import json

from ltlaux.cli import main

ARGS = ["--learner", "deep", "--horizon", "30", "--eval-interval", "100", "--no-progress"]


def test_table_then_checkpoint_and_resume(tmp_path, capsys) -> None:
    ckpt = tmp_path / "deep.ckpt"
    assert main(["train", "F fridge", "--aux", "F stove", "--steps", "200", "--checkpoint", str(ckpt), *ARGS]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split() == ["task", "optimal", "steps", "success", "greedy", "steps", "optimal"]
    assert "steps 200," in out and "aux 1: F stove" in out and ckpt.exists()
    assert main(["train", "--resume", str(ckpt), "--steps", "300", "--json", "--learner", "deep", "--no-progress"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["steps"] == 300 and report["curves"]["steps"] == [0, 100, 200, 300]
    assert [t["optimal_steps"] for t in report["tasks"]] == [23, 22]


def test_options_of_the_other_learner_are_refused(capsys) -> None:
    assert main(["train", "F fridge", "--learner", "deep", "--warm-start", "x.ckpt"]) == 2
    assert capsys.readouterr().err.strip() == \
        "ltlaux train: error: expected no --warm-start with --learner deep (a tabular option), got x.ckpt"


def test_ctrl_c_saves_the_deep_run_and_resume_refuses_changed_flags(tmp_path, capsys, monkeypatch) -> None:
    import signal

    from ltlaux.learning.stepping import StepSource

    ckpt = tmp_path / "deep.ckpt"
    real, calls = StepSource.run, []

    def interrupting(self, tr, uniforms):
        real(self, tr, uniforms)
        calls.append(1)
        if len(calls) == 2:
            signal.raise_signal(signal.SIGINT)           # the handler only sets a flag

    monkeypatch.setattr(StepSource, "run", interrupting)
    code = main(["train", "F fridge", "--steps", "100000", "--checkpoint", str(ckpt), *ARGS])
    err = capsys.readouterr().err
    assert code == 130 and ckpt.exists()
    assert "interrupted at step 200 of 100000; saved a checkpoint holding 200 steps" in err
    monkeypatch.setattr(StepSource, "run", real)
    for flag, want in ((["--alpha", "0.5"], "--alpha 0.5 (a tabular option; the saved run is deep)"),
                       (["--learner", "tabular"], "--learner tabular (saved deep)"),
                       (["--gamma", "0.5"], "--gamma 0.5 (saved 0.9)")):
        assert main(["train", "--resume", str(ckpt), *flag, "--no-progress"]) == 2
        assert want in capsys.readouterr().err
    assert main(["train", "--resume", str(ckpt), "--steps", "400", "--no-progress", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["steps"] == 400


def test_deep_on_any_env_through_env_and_labeller(capsys) -> None:
    code = main(["train", "F goal", "--env", "FrozenLake-v1", "--env-arg", "is_slippery=false", "--labeller",
                 "ltlaux.envs.labelling:frozen_lake_labeller", "--learner", "deep", "--steps", "300",
                 "--eval-interval", "300", "--no-progress", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["learner"] == "deep" and report["steps"] == 300
    assert report["tasks"][0]["optimal_steps"] is None        # a labeller of the user's: optima unknown
