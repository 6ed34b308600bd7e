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
                       (["--gamma", "0.5"], "--gamma 0.5 (saved 0.95)")):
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


def test_the_deep_flags_reach_the_config_and_are_refused_with_the_tabular_learner(tmp_path, capsys) -> None:
    ckpt = tmp_path / "deep.ckpt"
    assert main(["train", "F fridge", "--steps", "200", "--checkpoint", str(ckpt), "--num-envs", "2", "--hidden", "32,16",
                 "--batch-size", "8", "--train-every", "2", "--gradient-steps", "2", "--lr", "0.002",
                 "--learning-starts", "50", "--device", "cpu", "--features", "flat", "--optimism", "0.5",
                 "--optimism-power", "1", "--shaping", "0.1", "--head", "state", "--advantage", "0.5", "--no-double",
                 "--json", *ARGS]) == 0
    config = json.loads(capsys.readouterr().out)["config"]
    assert {k: config[k] for k in ("num_envs", "hidden", "batch_size", "train_every", "gradient_steps", "lr",
                                   "learning_starts", "device", "features", "optimism", "optimism_power",
                                   "shaping", "head", "advantage", "double")} == \
        {"num_envs": 2, "hidden": [32, 16], "batch_size": 8, "train_every": 2, "gradient_steps": 2, "lr": 0.002,
         "learning_starts": 50, "device": "cpu", "features": "flat", "optimism": 0.5, "optimism_power": 1.0,
         "shaping": 0.1, "head": "state", "advantage": 0.5, "double": False}
    assert main(["train", "F fridge", "--num-envs", "2", "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == ("ltlaux train: error: expected --learner deep with --num-envs (a deep "
                                               "learner option), got the tabular learner")
    # a resumed run keeps its settings: the same value is accepted, another refused by name
    assert main(["train", "--resume", str(ckpt), "--steps", "300", "--hidden", "32,16", "--json", "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["train", "--resume", str(ckpt), "--steps", "400", "--num-envs", "4", "--no-progress"]) == 2
    assert "--num-envs 4 (saved 2)" in capsys.readouterr().err
    assert main(["train", "F fridge", "--learner", "deep", "--hidden", "32,x"]) == 2
    assert "expected widths such as 128,128 (integers >= 1), got '32,x'" in capsys.readouterr().err


def test_tensorboard_scalars(tmp_path, capsys) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    logs = tmp_path / "tb"
    assert main(["train", "F fridge", "--aux", "F stove", "--steps", "300", "--learning-starts", "50", "--tensorboard",
                 str(logs), *ARGS]) == 0
    acc = EventAccumulator(str(logs))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert {"eval/success/00", "eval/success/01", "eval/target_success", "eval/aux_success", "rollout/epsilon",
            "time/steps_per_second", "train/loss", "train/updates", "rollout/episodes"} <= tags
    assert [e.step for e in acc.Scalars("eval/target_success")] == [0, 100, 200, 300]
    eps = [e.value for e in acc.Scalars("rollout/epsilon")]
    assert eps[0] > eps[-1]                           # the schedule falls
    assert main(["train", "F fridge", "--tensorboard", str(tmp_path / "tb" / next(iter(logs.iterdir())).name),
                 "--steps", "10", "--no-progress"]) == 2
    assert "expected --tensorboard a directory, got" in capsys.readouterr().err


def test_a_missing_gpu_is_refused_before_any_work(tmp_path, capsys, monkeypatch) -> None:
    import torch

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)      # as on this machine, GPU or not
    want = "expected a CUDA device torch can use for device='cuda', got none"
    assert main(["train", "F fridge", "--device", "cuda", *ARGS]) == 2
    assert want in capsys.readouterr().err
    import ltlaux.experiments.paper

    def no_run(*args, **kwargs):
        raise AssertionError("the experiment started before its settings were checked")

    monkeypatch.setattr(ltlaux.experiments.paper, "run_paper", no_run)
    out = tmp_path / "exp"
    assert main(["experiment", "paper", "--learner", "deep", "--device", "cuda", "--seeds", "1", "--out", str(out),
                 "--no-progress"]) == 2
    assert want in capsys.readouterr().err and not any(out.iterdir())      # checked and made, nothing written
