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
