"""``experiment paper --env ENV_ID --labeller module:function``: the paper's pipeline on any Gymnasium env.

Two envs: ``OfficeWorld-v0`` (it has exact arrays and a catalogue; with a labeller it is
reached through ``step``), and ``Rooms-v0`` (``tests/ltlaux/experiments/rooms.py``: no
catalogue, no propositions in ``info``, only a labeller).
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from ltlaux.errors import ConfigError
from ltlaux.experiments.config import PaperConfig
from ltlaux.experiments.paper import auxiliary_sets, discover_objects, run_one, run_paper
from tests.strictjson import strict_loads

ROOMS = "tests.ltlaux.experiments.rooms:Rooms-v0"
ROOMS_LABEL = "tests.ltlaux.experiments.rooms:label"
OFFICE_COFFEE = "!n U (f & (!n U (g & !n)))"
ROOMS_CFG = PaperConfig(seeds=2, n_aux=3, task="F(a & F c)", env_id=ROOMS, labeller=ROOMS_LABEL,
                        context="experience", explore_steps=2_000).with_changes(steps=3_000, eval_interval=1_000)


def _strip(runs):
    return json.dumps([{k: v for k, v in r.to_json().items() if k != "seconds"} for r in runs], sort_keys=True,
                      allow_nan=False)


def test_objects_of_an_env_without_catalogue_come_from_exploration():
    catalogue, experience = discover_objects(ROOMS_CFG, ROOMS_CFG.make_env(), seed=0)
    assert catalogue.names == ("a", "b", "c", "d")
    assert all(o.zone == "" for o in catalogue) and experience.steps == 2_000


def test_experience_aux_tasks_swap_within_rooms():
    # a, b share the left room and c, d the right one: the successor features tell them apart
    from ltlaux.generation.context import ExperienceContext

    catalogue, experience = discover_objects(ROOMS_CFG, ROOMS_CFG.make_env(), seed=0)
    v = ExperienceContext(experience=experience).vectors(list(catalogue))
    sim = v @ v.T
    assert sim[0, 1] > sim[0, 2] and sim[0, 1] > sim[0, 3] and sim[2, 3] > sim[2, 0] and sim[2, 3] > sim[2, 1]
    sets = auxiliary_sets(ROOMS_CFG)
    assert sets[0]["taskexplore"][0] == "F(b & F d)"        # the first pick swaps each object with its roommate
    assert all(len(s["taskexplore"]) == 3 and ROOMS_CFG.task not in s["random"] for s in sets.values())


@pytest.fixture(scope="module")
def rooms_serial():
    return run_paper(ROOMS_CFG, backend="serial", progress=False)


def test_rooms_runs_on_the_step_route_with_discounted_returns(rooms_serial):
    by = rooms_serial.by_condition()
    assert rooms_serial.return_kind == "discounted"
    for run in rooms_serial.runs:
        assert run.return_kind == "discounted" and run.optimal_steps[0] == -1
        assert math.isnan(run.zone_share_all) and math.isnan(run.coverage_all) and run.zone == ""
        # the greedy return is gamma^(k-1) for a success in k steps, 0 for a failure
        for success, ret in zip(run.target_success, run.target_return):
            assert (ret > 0) == bool(success) and ret <= 1.0
    # the target is F(a & F c): 10 steps at best (2 to a, 8 through the door to c), so the greedy
    # return is at most 0.95^9, and the learned policies reach it
    assert all(r.target_return[-1] <= 0.95 ** 9 + 1e-12 for r in rooms_serial.runs)
    assert all(r.target_return[-1] == pytest.approx(0.95 ** 9) for r in by["single"])
    # the objects came from the exploration: every condition with aux tasks paid for it
    assert {(r.condition, r.context_steps) for r in rooms_serial.runs} == {
        ("ours", 2_000), ("baseline1", 2_000), ("baseline2", 2_000), ("single", 0)}


def test_rooms_joblib_gives_the_serial_results(rooms_serial):
    other = run_paper(ROOMS_CFG, backend="joblib", n_jobs=2, progress=False)
    assert _strip(other.runs) == _strip(rooms_serial.runs)


def test_rooms_outputs_skip_what_needs_a_house(rooms_serial, tmp_path):
    from ltlaux.experiments.claims import check_claims
    from ltlaux.experiments.report import format_summary, write_outputs

    files = write_outputs(rooms_serial, tmp_path)
    assert "fig_heatmaps" not in files and "fig_clusters" not in files
    data = strict_loads((tmp_path / "runs.json").read_text())
    assert data["runs"][0]["zone_share_all"] is None and data["runs"][0]["return_kind"] == "discounted"
    zone = next(c for c in check_claims(rooms_serial.by_condition()) if c.key == "exploration_concentrates")
    assert zone.verdict == "not tested" and "not measured in this environment" in zone.note
    text = format_summary(rooms_serial)
    assert f"environment {ROOMS}, labeller {ROOMS_LABEL}" in text
    assert "the objects are the propositions an exploration of 2,000 steps per seed saw" in text
    assert "discounted (the env is reached through its step: optima unknown" in text


def test_office_step_route_returns_are_the_array_route_normalised_times_the_optimum():
    # OfficeWorld-v0 through its arrays and through its step (a labeller forces it): the same random
    # stream gives the same Q values, so the greedy returns differ only by the normalisation
    base = PaperConfig(seeds=1, n_aux=2, task=OFFICE_COFFEE, env_id="OfficeWorld-v0", context="experience",
                       explore_steps=2_000).with_changes(steps=20_000, eval_interval=5_000, q_init=2.0, gamma=0.9)
    aux = auxiliary_sets(base)[0]["taskexplore"]
    arrays = run_one("ours", 0, aux, base)
    # the env's own labels through step: the optima are still exact, the records equal the array route's
    own = run_one("ours", 0, aux, base.with_changes(labeller="ltlaux.envs.labelling:info_labeller"))
    assert own.return_kind == "normalised" and own.optimal_steps == arrays.optimal_steps
    assert np.allclose(own.target_return, arrays.target_return, atol=1e-12)      # gamma ** k in Python vs compiled
    assert np.allclose(own.aux_task_return, arrays.aux_task_return, atol=1e-12, equal_nan=True)
    assert own.zone_share_all == arrays.zone_share_all and own.visits == arrays.visits
    # a labeller of the user's (the same labels, but the learner cannot know that): optima unknown
    step = run_one("ours", 0, aux, base.with_changes(labeller="tests.ltlaux.experiments.rooms:info_copy"))
    assert arrays.return_kind == "normalised" and step.return_kind == "discounted"
    assert arrays.optimal_steps[0] == 15 and step.optimal_steps[0] == -1
    assert arrays.target_return[-1] == pytest.approx(1.0)
    expected = np.asarray(arrays.target_return) * 0.9 ** (15 - 1)
    assert np.allclose(step.target_return, expected, atol=1e-12)
    assert step.target_success == arrays.target_success
    assert json.dumps(step.to_json()["target_online"]) == json.dumps(arrays.to_json()["target_online"])
    assert step.aux_task_success == arrays.aux_task_success
    assert not math.isnan(arrays.zone_share_all) and math.isnan(step.zone_share_all)


def test_cli_experiment_paper_env_labeller_json(tmp_path, capsys):
    from ltlaux.cli import main

    code = main(["experiment", "paper", "--env", ROOMS, "--labeller", ROOMS_LABEL, "--task", "F(a & F c)",
                 "--n-aux", "3", "--seeds", "2", "--steps", "2000", "--eval-interval", "1000",
                 "--explore-steps", "1000", "--serial", "--no-progress", "--json", "--out", str(tmp_path)])
    assert code == 0
    payload = strict_loads(capsys.readouterr().out)
    assert payload["config"]["env_id"] == ROOMS and payload["config"]["context"] == "experience"
    assert payload["config"]["labeller"] == ROOMS_LABEL
    assert {c["key"]: c["verdict"] for c in payload["claims"]}["exploration_concentrates"] == "not tested"


def test_cli_env_args_reach_gymnasium_make(tmp_path, capsys):
    from ltlaux.cli import main

    code = main(["experiment", "paper", "--env", "FrozenLake-v1", "--env-arg", "is_slippery=false",
                 "--labeller", "ltlaux.envs.labelling:frozen_lake_labeller", "--task", "!hole U goal",
                 "--n-aux", "1", "--seeds", "1", "--conditions", "ours,single", "--steps", "3000",
                 "--eval-interval", "1000", "--explore-steps", "500", "--serial", "--no-progress", "--json",
                 "--out", str(tmp_path)])
    assert code == 0
    payload = strict_loads(capsys.readouterr().out)
    assert payload["config"]["env_args"] == {"is_slippery": False}
    assert payload["aux_sets"]["0"]["taskexplore"] == ["!goal U hole"]


@pytest.mark.parametrize("argv, message", [
    (["--env", ROOMS], "expected --task FORMULA with --env (the default task names the built-in house's objects), "
                       f"got none for --env {ROOMS}"),
    (["--env", ROOMS, "--task", "F a", "--scale", "2"],
     f"expected either --env or a house (--map/--objects/--scale), got both (--env {ROOMS})"),
    (["--env-arg", "is_slippery=false"], "expected --env ENV_ID with --env-arg, got --env-arg is_slippery=false alone"),
    (["--env", ROOMS, "--task", "F a", "--labeller", "tests.ltlaux.experiments.rooms"],
     "expected --labeller MODULE:FUNCTION, got 'tests.ltlaux.experiments.rooms'"),
    (["--env", ROOMS, "--task", "F a", "--labeller", ROOMS_LABEL, "--context", "descriptions"],
     f"expected --context names, experience or hybrid with --env {ROOMS} (it has no object catalogue, so no "
     "descriptions), got descriptions"),
    (["--env", "NoSuchEnv-v0", "--task", "F a"],
     "expected a registered Gymnasium environment, got 'NoSuchEnv-v0' (NameNotFound)"),
    (["--env", "FrozenLake-v1", "--env-arg", "colour=red", "--task", "F goal"],
     "expected keywords that FrozenLake-v1 takes, got {'colour': 'red'} (TypeError: "),
])
def test_cli_env_errors_are_one_line(argv, message, tmp_path, capsys):
    from ltlaux.cli import main

    code = main(["experiment", "paper", *argv, "--serial", "--no-progress", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err
    assert err.startswith("ltlaux experiment: error: " + message)


def test_config_pins_env_combinations():
    with pytest.raises(ConfigError, match=re.escape("expected env_id with env_args, got env_args {'a': 1} alone")):
        PaperConfig(env_args=(("a", 1),))
    with pytest.raises(ConfigError, match=re.escape(
            "expected either env_id or a house (map_path, objects_path, scale), got both")):
        PaperConfig(env_id="FrozenLake-v1", scale=2)
    cfg = PaperConfig(env_id="FrozenLake-v1").with_changes(env_args=["is_slippery=false", "map_name=8x8"])
    assert cfg.env_args == (("is_slippery", False), ("map_name", "8x8"))
    assert PaperConfig.from_dict(cfg.to_dict()) == cfg


def test_cli_sensitivity_env(tmp_path, capsys):
    from ltlaux.cli import main

    code = main(["experiment", "sensitivity", "--env", ROOMS, "--labeller", ROOMS_LABEL, "--task", "F(a & F c)",
                 "--n-aux", "2", "--steps", "2k", "--q-init", "0,1", "--seeds", "2", "--eval-points", "2",
                 "--serial", "--no-progress", "--json", "--out", str(tmp_path)])
    assert code == 0
    payload = strict_loads(capsys.readouterr().out)
    assert payload["grid"]["base"]["env_id"] == ROOMS and payload["grid"]["context"] == ["experience"]
