"""experiment paper loses no finished run: partial.json after every run, Ctrl-C/SIGTERM say so, --resume DIR."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ltlaux.errors import CheckpointError
from ltlaux.experiments import paper
from ltlaux.experiments.config import PaperConfig
from ltlaux.experiments.partial import PARTIAL_NAME, read_partial, write_partial
from ltlaux.generation.embeddings import HashingEncoder

SMALL = PaperConfig(seeds=2, n_aux=2, context="descriptions", task="F(fridge & F stove)").with_changes(
    steps=2_000, eval_interval=1_000)
ARGS = ["experiment", "paper", "--seeds", "2", "--n-aux", "2", "--task", "F(fridge & F stove)", "--context",
        "names", "--steps", "2000", "--eval-interval", "1000", "--serial", "--no-progress"]


def _plain(records):
    """Records without their wall times (the only thing two runs may differ in)."""
    out = []
    for r in records:
        d = r.to_json() if hasattr(r, "to_json") else dict(r)
        d.pop("seconds")
        out.append(d)
    return out


def test_every_finished_run_is_saved_and_a_resume_runs_only_the_rest(tmp_path):
    whole = paper.run_paper(SMALL, backend="serial", progress=False, encoder=HashingEncoder(),
                            save_to=tmp_path / PARTIAL_NAME)
    cfg, aux, saved = read_partial(tmp_path)
    assert cfg == SMALL and aux == whole.aux_sets and _plain(saved) == _plain(whole.runs)
    calls = []
    original = paper.run_one

    def counting(*args, **kwargs):
        calls.append(kwargs.get("condition", args[0] if args else None))
        return original(*args, **kwargs)

    paper.run_one = counting
    try:
        resumed = paper.run_paper(SMALL, backend="serial", progress=False, aux_sets=aux, done=saved[:5])
    finally:
        paper.run_one = original
    assert len(calls) == len(whole.runs) - 5
    assert _plain(resumed.runs) == _plain(whole.runs)


def _interrupt_after(monkeypatch, n):
    original, count = paper.run_one, [0]

    def run(*args, **kwargs):
        count[0] += 1
        if count[0] > n:
            raise KeyboardInterrupt
        return original(*args, **kwargs)

    monkeypatch.setattr(paper, "run_one", run)


def test_ctrl_c_saves_the_finished_runs_and_resume_completes_them(tmp_path, monkeypatch, capsys):
    from ltlaux.cli import main

    out = tmp_path / "paper"
    _interrupt_after(monkeypatch, 3)
    assert main([*ARGS, "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert (f"ltlaux experiment: interrupted: 3 of 8 runs saved in {out / PARTIAL_NAME}; continue with: "
            f"ltlaux experiment paper --resume {out}") in err
    assert len(read_partial(out)[2]) == 3
    monkeypatch.undo()
    import ltlaux.experiments.partial as partial_module

    reads, real = [], partial_module.read_partial
    monkeypatch.setattr(partial_module, "read_partial", lambda d: reads.append(d) or real(d))
    assert main(["experiment", "paper", "--resume", str(out), "--serial", "--no-progress"]) == 0
    assert reads == [str(out)]                        # the saved file is read once
    assert not (out / PARTIAL_NAME).exists()          # every run is in runs.json now
    assert main([*ARGS, "--out", str(tmp_path / "whole")]) == 0
    capsys.readouterr()
    got = json.loads((out / "runs.json").read_text())
    want = json.loads((tmp_path / "whole" / "runs.json").read_text())
    assert got["config"] == want["config"] and _plain(got["runs"]) == _plain(want["runs"])


def test_resume_refuses_flags_that_would_change_the_experiment(tmp_path, capsys):
    from ltlaux.cli import main

    write_partial(tmp_path / PARTIAL_NAME, SMALL, {0: {}, 1: {}}, [])
    assert main(["experiment", "paper", "--resume", str(tmp_path), "--steps", "5"]) == 2
    assert ("ltlaux experiment: error: expected no --steps with --resume (the saved experiment's settings are "
            "used), got 5") in capsys.readouterr().err
    assert main(["experiment", "paper", "--resume", str(tmp_path / "nowhere")]) == 2
    assert "expected a partial experiment" in capsys.readouterr().err


@pytest.mark.parametrize("text, message", [
    ("{", "expected JSON in"),
    ('{"kind": "x"}', "expected kind 'ltlaux-paper-partial' in"),
    ('{"kind": "ltlaux-paper-partial", "format": 2, "config": {}, "aux_sets": {}, "runs": []}',
     "expected the auxiliary tasks of seeds [0, 1, 2, 3, 4, 5, 6] in"),
    ('{"kind": "ltlaux-paper-partial", "format": 2, "config": {"seeds": 1}, "aux_sets": {"0": {}}, '
     '"runs": [{"condition": "ours"}]}', "expected a run record at runs[0] of"),
    ('{"kind": "ltlaux-paper-partial", "format": 2, "config": {"seeds": NaN}, "aux_sets": {}, "runs": []}',
     "expected JSON in"),
])
def test_a_damaged_file_is_one_error(tmp_path, text, message):
    (tmp_path / PARTIAL_NAME).write_text(text)
    with pytest.raises(CheckpointError, match=message.replace("[", r"\[").replace("]", r"\]")):
        read_partial(tmp_path)


def test_a_duplicated_run_is_refused(tmp_path):
    whole = paper.run_paper(SMALL.with_changes(seeds=1, conditions=("single",)), backend="serial", progress=False,
                            encoder=HashingEncoder())
    write_partial(tmp_path / PARTIAL_NAME, whole.config, whole.aux_sets, whole.runs * 2)
    with pytest.raises(CheckpointError, match=r"got \('single', 0\) twice at runs\[1\]"):
        read_partial(tmp_path)


@pytest.mark.slow
def test_sigterm_saves_like_ctrl_c(tmp_path):
    out = tmp_path / "paper"
    script = Path(sys.executable).parent / "ltlaux"
    argv = [str(script), *ARGS[:2], "--seeds", "6", "--n-aux", "2", "--task", "F(fridge & F stove)", "--context",
            "names", "--steps", "60000", "--eval-interval", "1000", "--serial", "--no-progress", "--out", str(out)]
    proc = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        try:
            if read_partial(out)[2]:
                break
        except CheckpointError:
            pass
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    saved = len(read_partial(out)[2])
    assert saved >= 1 and f"interrupted: {saved} of 24 runs saved in {out / PARTIAL_NAME}" in err
