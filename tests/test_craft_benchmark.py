"""Smoke test of ``benchmarks/craft.py``: ltlaux's side runs and learns on reward_machines' map 1,
its CRM side runs its own code (both need its snapshot on this machine; otherwise the rows
say why)."""

from __future__ import annotations

import importlib.util
import json
import os
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "craft.py"
RM_REPO = os.environ.get("LTLAUX_RM_REPO", "/work/.mirror/RodrigoToroIcarte+reward_machines/repo")


def load():
    spec = importlib.util.spec_from_file_location("craft_benchmark", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def needs_snapshot() -> None:
    if not Path(RM_REPO).exists():
        pytest.skip("reward_machines' snapshot is not on this machine (set LTLAUX_RM_REPO)")


def test_fast_ltlaux_side_learns_the_stick_and_json_is_strict(capsys) -> None:
    needs_snapshot()
    bench = load()
    results = bench.main(["--fast", "--no-crm", "--json", "--rm-repo", RM_REPO])
    printed = json.loads(capsys.readouterr().out)
    assert printed["learners"]["ltlaux"]["seeds"] == 1 and printed["steps"] == 200_000
    summary = results["learners"]["ltlaux"]
    # t2 (a stick: 11 steps on map 1) stays optimal within 200,000 steps; t10 (the gem) not yet
    assert summary["seeds_optimal_at_end"][1] == 1 and 0 < summary["stays_optimal_median"][1] <= 200_000
    assert summary["seeds_optimal_at_end"][9] == 0
    assert results["runs"]["ltlaux"][0]["optima"] == [30, 11, 24, 22, 37, 53, 46, 33, 61, 55]
    assert summary["steps_per_second_median"] > 0
    assert "reward_machines CRM" not in results["learners"]


def test_missing_reward_machines_snapshot_is_reported(tmp_path, capsys) -> None:
    bench = load()
    results = bench.main(["--fast", "--rm-repo", str(tmp_path / "none")])
    assert "snapshot" in results["learners"]["ltlaux"]["error"]
    assert "error" in results["learners"]["reward_machines CRM"]
    out = capsys.readouterr().out
    assert out.count("not run: ") == 2 and "t10 gem" in out


@pytest.mark.slow
def test_reward_machines_crm_runs_with_its_own_code(capsys) -> None:
    needs_snapshot()
    bench = load()
    results = bench.main(["--steps", "20000", "--seeds", "1", "--crm-steps", "3000", "--crm-seeds", "1",
                          "--eval-every", "1000", "--rm-repo", RM_REPO])
    crm = results["learners"]["reward_machines CRM"]
    assert "error" not in crm, crm
    assert results["runs"]["reward_machines CRM"][0]["steps"] >= 3000 and crm["steps_per_second_median"] > 0
    assert crm["seeds_optimal_at_end"] == [0] * 10          # 3,000 steps: nothing learnt yet
    # no fall-off on Craft letters: its RM files under its own rule have the intended optima
    assert results["published_optima"] == results["optima"]
    out = capsys.readouterr().out
    assert "reward_machines CRM 3,000 steps x 1 seeds" in out and "ltlaux / reward_machines CRM steps/s" in out
