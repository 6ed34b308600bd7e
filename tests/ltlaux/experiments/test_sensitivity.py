"""The sensitivity sweep: backends agree, outputs are strict and complete, the CLI works."""

from __future__ import annotations

import json
import re

import pytest

from ltlaux.generation.embeddings import HashingEncoder
from ltlaux.errors import ConfigError
from ltlaux.experiments.config import PaperConfig
from ltlaux.experiments.report import finite_json
from ltlaux.experiments.sensitivity import SensitivityGrid, run_sensitivity
from ltlaux.experiments.sensitivity_report import format_phase_table, write_sensitivity

BASE = PaperConfig(n_aux=2, conditions=("ours", "baseline1", "single"), task="F(fridge & F stove)")
GRID = SensitivityGrid(steps=(3_000, 6_000), q_init=(0.0, 1.0), seeds=2, eval_points=3, base=BASE)


def _text(results) -> str:
    d = finite_json(results.to_dict())
    d.pop("seconds"), d.pop("backend")
    return json.dumps(d, sort_keys=True, allow_nan=False)


@pytest.fixture(scope="module")
def serial():
    return run_sensitivity(GRID, backend="serial", progress=False, encoder=HashingEncoder())


def test_every_setting_is_judged(serial):
    assert len(serial.settings) == len(serial.claims) == len(serial.mechanism) == 4
    assert [s["q_init"] for s in serial.settings] == [0.0, 1.0, 0.0, 1.0]
    assert serial.seconds["runs"] == 4 * 2 * 3
    for claims in serial.claims:
        by = {c.key: c for c in claims}
        assert by["target_not_harmed"].tests and not by["taskexplore_beats_random_tasks"].tests
    # q_init reaches the learner: the settings that differ only in q_init differ
    rows = finite_json(serial.to_dict())["rows"]
    assert rows[0]["mechanism"] != rows[1]["mechanism"]


def test_joblib_and_dask_give_the_serial_sweep(serial):
    import distributed  # a test extra: its absence must fail, not skip

    on_joblib = run_sensitivity(GRID, backend="joblib", n_jobs=2, progress=False, encoder=HashingEncoder())
    assert _text(on_joblib) == _text(serial)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        on_dask = run_sensitivity(GRID, backend="dask", address=cluster.scheduler_address, progress=False,
                                  encoder=HashingEncoder())
    assert _text(on_dask) == _text(serial)
    assert on_dask.backend == "dask"


def test_outputs_are_strict_and_complete(serial, tmp_path):
    files = write_sensitivity(serial, tmp_path, x="steps", y="q_init")
    data = json.loads(open(files["json"]).read())   # strict: json.loads accepts no NaN from allow_nan=False
    assert len(data["rows"]) == 4 and data["grid"]["q_init"] == [0.0, 1.0]
    lines = open(files["csv"]).read().splitlines()
    assert len(lines) == 1 + 4 and lines[0].startswith("scale,steps,horizon,epsilon,q_init,context,")
    assert open(files["figure"], "rb").read()[:8] == b"\x89PNG\r\n\x1a\n"
    text = format_phase_table(serial)
    assert text.splitlines()[0].startswith("steps | q_init | ")
    assert open(files["phase"]).read().startswith("| steps | q_init |")


def test_bad_grids_are_pinned():
    with pytest.raises(ConfigError, match=re.escape("expected distinct values for q_init, got [0.0, 0.0]")):
        SensitivityGrid(q_init=(0.0, 0.0))
    with pytest.raises(ConfigError, match=re.escape("expected steps >= eval_points (40), got 10")):
        SensitivityGrid(steps=(10,))
    with pytest.raises(ConfigError, match=re.escape("expected integer values for scale, got 1.5")):
        SensitivityGrid(scale=(1.5,))


def test_cli_sensitivity_writes_the_phase_table(tmp_path, capsys):
    from ltlaux.cli import main

    out = tmp_path / "s"
    code = main(["experiment", "sensitivity", "--steps", "3k", "--q-init", "0,1", "--seeds", "2", "--n-aux", "2",
                 "--eval-points", "3", "--conditions", "ours,baseline1", "--serial", "--no-progress",
                 "--axes", "q_init,scale", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert printed.splitlines()[0].startswith("q_init | ") and "4 runs" not in printed and "8 runs" in printed
    assert (out / "sensitivity.png").stat().st_size > 0


@pytest.mark.parametrize("argv, message", [
    (["--steps", "5x"], "expected comma-separated integers, got '5x' at --steps"),
    (["--axes", "steps,steps"], "expected two different axes among ('scale', 'steps', 'horizon', 'epsilon', "
                                "'q_init', 'context') as X,Y, got 'steps,steps' at --axes"),
    (["--context", "poems"], "expected context among ('descriptions', 'names', 'masked', 'experience', "
                             "'hybrid'), got 'poems'"),
])
def test_cli_sensitivity_errors_are_one_line(argv, message, capsys):
    from ltlaux.cli import main

    assert main(["experiment", "sensitivity", "--no-progress", *argv]) == 2
    assert capsys.readouterr().err.strip() == f"ltlaux experiment: error: {message}"
