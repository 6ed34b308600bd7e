"""The paper sweep: backends agree, outputs are complete, claims are computed, CLI works."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from ltlaux.errors import ConfigError
from ltlaux.experiments.claims import check_claims
from ltlaux.experiments.config import CONDITIONS, PaperConfig
from ltlaux.experiments.paper import run_paper
from ltlaux.experiments.report import format_summary, write_outputs
from ltlaux.experiments.stats import mean_ci, paired_not_worse, welch
from ltlaux.experiments.sweep import run_jobs

SMALL = PaperConfig(seeds=2, n_aux=4).with_changes(steps=30_000, eval_interval=10_000)


@pytest.fixture(scope="module")
def encoder():
    from ltlaux.generation.embeddings import default_encoder

    return default_encoder()


@pytest.fixture(scope="module")
def serial(encoder):
    return run_paper(SMALL, backend="serial", progress=False, encoder=encoder)


def _strip(runs):
    """The runs without wall times, as text (so NaN compares equal to NaN)."""
    return json.dumps([{k: v for k, v in r.to_json().items() if k != "seconds"} for r in runs], sort_keys=True,
                      allow_nan=False)


def test_every_condition_and_seed_runs(serial):
    assert [(r.condition, r.seed) for r in serial.runs] == [
        (c, s) for s in SMALL.seed_list for c in SMALL.conditions
    ]
    by = serial.by_condition()
    assert all(len(by[c]) == SMALL.seeds for c in CONDITIONS)
    assert all(len(r.aux_tasks) == SMALL.n_aux for r in by["ours"])
    assert by["ours"][0].aux_tasks == by["baseline1"][0].aux_tasks   # same tasks, other behaviour
    assert by["single"][0].aux_tasks == []
    assert all(SMALL.task not in r.aux_tasks for r in by["baseline2"])
    assert all(np.isnan(r.aux_success).all() for r in by["single"])
    assert {r.behaviour for r in by["baseline1"]} == {"random"}


def test_target_alone_equals_target_with_aux(serial):
    # The behaviour follows only the target, and its Q table does not depend on the
    # other tasks, so the target's curve is the same with or without aux tasks.
    by = serial.by_condition()
    for ours, b2, single in zip(by["ours"], by["baseline2"], by["single"]):
        for key in ("target_return", "target_online", "visits", "visits_first", "visits_last"):
            assert (json.dumps(ours.to_json()[key]) == json.dumps(single.to_json()[key])
                    == json.dumps(b2.to_json()[key])), key
    assert "by construction" in next(c for c in check_claims(by) if c.key == "target_not_harmed").note


def test_joblib_backend_gives_the_serial_results(serial, encoder):
    parallel = run_paper(SMALL, backend="joblib", n_jobs=2, progress=False, encoder=encoder)
    assert _strip(parallel.runs) == _strip(serial.runs)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_serial_results(serial, encoder):
    import distributed  # a test extra: its absence must fail, not skip
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        on_dask = run_paper(SMALL, backend="dask", address=cluster.scheduler_address,
                            progress=False, encoder=encoder)
    assert _strip(on_dask.runs) == _strip(serial.runs)
    assert on_dask.backend == "dask"


def test_outputs_and_summary(serial, tmp_path, encoder):
    files = write_outputs(serial, tmp_path, encoder=encoder)
    for key in ("results", "runs", "curves", "summary", "fig_results", "fig_a_target", "fig_b_aux",
                "fig_heatmaps", "fig_clusters"):
        assert Path(files[key]).stat().st_size > 0, key
    for key in ("fig_results", "fig_a_target", "fig_b_aux", "fig_heatmaps", "fig_clusters"):
        assert Path(files[key]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(Path(files["results"]).read_text())
    assert data["config"]["seeds"] == SMALL.seeds and data["config"]["train"]["steps"] == SMALL.train.steps
    assert [c["key"] for c in data["claims"]] == [
        "target_not_harmed", "random_behaviour_hurts_target", "random_behaviour_hurts_online_target",
        "directed_beats_random_for_aux",
        "taskexplore_beats_random_tasks", "exploration_concentrates",
    ]
    csv_lines = Path(files["curves"]).read_text().splitlines()
    assert csv_lines[0] == "condition,seed,step,target_return,target_success,target_online,aux_success,aux_return"
    assert len(csv_lines) == 1 + len(serial.runs) * len(serial.runs[0].steps)
    text = format_summary(serial)
    assert "Claims of the paper" in text and "baseline2" in text


def test_bad_configs_are_pinned():
    with pytest.raises(ConfigError, match=re.escape("expected seeds an integer >= 1, got 0")):
        PaperConfig(seeds=0)
    with pytest.raises(ConfigError, match=re.escape("expected scale an integer >= 1, got 0")):
        PaperConfig(scale=0)
    with pytest.raises(ConfigError, match=re.escape("expected seeds an integer >= 1, got True")):
        PaperConfig(seeds=True)   # a bool is not a count (it was accepted before the one check)
    with pytest.raises(ConfigError, match=re.escape(
            "expected conditions among ('ours', 'baseline1', 'baseline2', 'single'), got ['mine']")):
        PaperConfig(conditions=("ours", "mine"))
    with pytest.raises(ConfigError, match=re.escape("expected a backend in ('serial', 'joblib', 'dask'), got 'mpi'")):
        run_jobs(abs, [{"x": 1}], backend="mpi", progress=False)
    with pytest.raises(ConfigError, match="expected a scheduler address with the dask backend, got none"):
        run_jobs(abs, [{"x": 1}], backend="dask", progress=False)


def test_statistics_against_hand_values():
    m, lo, hi = mean_ci(np.array([[1.0], [2.0], [3.0], [4.0]]))
    # t_{0.975, 3} = 3.182446; sd = 1.290994; sem = 0.645497
    assert m[0] == 2.5 and abs(hi[0] - (2.5 + 3.182446 * 0.645497)) < 1e-5
    r = welch(np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 3.0]))
    assert abs(r.p - 0.5) < 1e-12
    assert paired_not_worse(np.array([0.5, 0.6]), np.array([0.6, 0.7]), 0.05).p == 1.0


def test_cli_fast_json_prints_claims_and_writes_figures(tmp_path, capsys):
    from ltlaux.cli import main

    out = tmp_path / "fast"
    code = main(["experiment", "paper", "--fast", "--json", "--seeds", "2", "--steps", "20000",
                 "--n-aux", "3", "--serial", "--no-progress", "--out", str(out)])
    assert code == 0
    payload = json.loads(capsys.readouterr().out)
    assert len(payload["claims"]) == 6 and all("verdict" in c for c in payload["claims"])
    for name in ("fig_a_target.png", "fig_b_aux.png", "fig_c_heatmaps.png", "fig_d_clusters.png", "results.png"):
        assert (out / name).stat().st_size > 0
    assert payload["config"]["seeds"] == 2


def test_cli_reports_bad_condition_in_one_line(capsys):
    from ltlaux.cli import main

    assert main(["experiment", "paper", "--conditions", "ours,mine", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("ltlaux experiment: error: expected conditions among "
                   "('ours', 'baseline1', 'baseline2', 'single'), got ['mine']")


def test_aux_breakdown_splits_tasks_by_length_and_zone(serial, tmp_path):
    from ltlaux.experiments.records import aux_task_rows

    files = write_outputs(serial, tmp_path, clusters=False)
    data = json.loads(Path(files["results"]).read_text())
    ours = next(row for row in data["summary"] if row["condition"] == "ours")
    groups = ours["aux"]
    assert set(groups) == {"all", "short", "long", "in_zone", "out_zone"}
    assert groups["short"]["tasks"] + groups["long"]["tasks"] == groups["all"]["tasks"] == SMALL.n_aux
    assert groups["in_zone"]["tasks"] + groups["out_zone"]["tasks"] == SMALL.n_aux
    run = serial.by_condition()["baseline2"][0]
    rows = aux_task_rows(run)
    assert [r["short"] for r in rows] == [s <= run.optimal_steps[0] for s in run.optimal_steps[1:]]
    assert all(r["zone"] for r in rows) and any(not r["in_zone"] for r in rows)
    lines = Path(files["aux_tasks"]).read_text().splitlines()
    assert len(lines) == 1 + sum(len(r.aux_tasks) for r in serial.runs)
    assert 0 < ours["coverage_last"] <= ours["coverage_all"] <= 1
