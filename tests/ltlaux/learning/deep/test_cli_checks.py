"""``train --learner deep`` shares the tabular command's checks: bad paths and flags fail before training."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("argv, message", [
    (["train", "F fridge", "--learner", "deep", "--checkpoint", "nodir/x.ckpt", "--steps", "300"],
     "expected --checkpoint in an existing directory, got 'nodir/x.ckpt' (no directory 'nodir')"),
    (["train", "--learner", "deep"], "expected a FORMULA or --resume PATH, got neither"),
    (["train", "F fridge", "--learner", "deep", "--checkpoint-every", "10"],
     "expected --checkpoint PATH with --checkpoint-every, got none"),
])
def test_deep_train_fails_in_one_line_before_any_work(argv, message, capsys, tmp_path, monkeypatch):
    from ltlaux.cli import main
    from ltlaux.learning.trainer import Trainer

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(Trainer, "create", lambda *a, **k: pytest.fail("trained before the checks"))
    assert main(argv + ["--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"ltlaux train: error: {message}"
