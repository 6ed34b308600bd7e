"""benchmarks/deep.py runs its throughput part and prints strict JSON."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[4]


def test_throughput_part_runs_and_writes_strict_json(capsys) -> None:
    spec = importlib.util.spec_from_file_location("deep_benchmark", ROOT / "benchmarks" / "deep.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--parts", "throughput", "--json", "--throughput-steps", "200", "--updates", "3",
                        "--repeats", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    t, c = out["throughput"], out["relabel_costs"]
    assert t["tasks"] == 21 and t["automaton_states"] == c["automaton_states"] == 116
    assert t["relabelled_per_s"] > t["env_steps_per_s"] > 0 and c["transitions"] == 200


def _module():
    spec = importlib.util.spec_from_file_location("deep_benchmark", ROOT / "benchmarks" / "deep.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_correctness_part_runs_with_either_settings(capsys) -> None:
    module = _module()
    for extra in ([], ["--defaults"], ["--defaults", "--deep-fields", "head=state"]):
        assert module.main(["--parts", "correctness", "--json", "--seeds", "1", "--steps", "1000", "--eval-interval",
                            "500", "--aux", "3", "--no-ablation", "--figure", "", *extra]) == 0
        out = json.loads(capsys.readouterr().out)
        deep = [r for r in out["runs"] if r["learner"] == "deep (all)"]
        assert len(deep) == 1 and deep[0]["aux"] == 3
        assert (out["part1_settings"] == "DeepConfig defaults") == bool(extra)
        heads = "--deep-fields" in extra
        assert out["part1_fields"] == ({"head": "state"} if heads else {})
        assert deep[0]["head"] == ("state" if heads else "embedding")


def test_the_scale_parts_tables_print_from_saved_json(tmp_path, capsys) -> None:
    """The tables of parts 4 to 7 from a result of their shape (the numbers are made up)."""
    run = {"learner": "ltlaux", "seed": 0, "steps": 100, "seconds": 2.0, "steps_per_second": 50.0, "tasks": 3,
           "automaton_states": 5, "curve": [[50, 0.0], [100, 0.95]], "learned_at_step": 100, "seconds_to_learned": 2.0}
    saved = {"target": "F a", "behaviour": "random", "steps": 100, "gamma": 0.9, "horizon": 10, "device": "cpu",
             "doorkey_tasks": ["F a", "F b", "F c"], "doorkey": [run],
             "peers": [run, run | {"learner": "sb3-dqn", "steps_per_second": 40.0, "learned_at_step": None,
                                   "seconds_to_learned": None}, {"learner": "pycrm", "error": "ImportError: x"}],
             "speed": [{"learner": "ltlaux", "steps_per_second": 60.0}, {"learner": "sb3-dqn", "steps_per_second": 30.0}],
             "objects_tasks": ["F a", "F b"],
             "objects": [run | {"held_out_per_task": [0.95, 0.5], "categorical": True},
                         run | {"seed": 1, "held_out_per_task": [0.5, 0.95], "learned_at_step": None}],
             "vector": [{"num_envs": 1, "vector": "-", "learning": False, "steps_per_second": 10.0},
                        {"num_envs": 2, "vector": "sync", "learning": True, "steps_per_second": 12.0}],
             "paper": {"task": "F a", "steps": 100, "every": 50, "rows": [
                 {"learner": "deep", "seed": 0, "seconds": 1.0, "steps": 100, "episodes": 8, "accepted_episodes": 2,
                  "target_optimal": False, "aux_optimal": 0, "aux": 2, "steps_to_90": None,
                  "target_first_optimal": None}]}}
    path = tmp_path / "saved.json"
    path.write_text(json.dumps(saved))
    assert _module().main(["--from-json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "ltlaux / SB3: 2.00x" in out and "pycrm      ImportError: x" in out
    assert "learned at 100" in out and "2 of 8" in out and "ltlaux / SB3 steps/s: 1.25x" in out
    assert ("seed 0 (one-hot codes): target held-out success 0.95 (learned at 100, 2 s); auxiliary tasks held-out "
            "success: median 0.50, >= 0.9 for 0 of 1") in out
    assert "seed 1: target held-out success 0.95 (learned at -, 2 s); auxiliary tasks held-out success: median 0.95, " \
           ">= 0.9 for 1 of 1" in out


def test_the_objects_part_runs_its_seeds_with_the_codes_one_hot_and_the_fields_given(tmp_path, capsys) -> None:
    module = _module()
    figure = tmp_path / "objects.png"
    assert module.main(["--parts", "objects", "--json", "--objects-steps", "1200", "--objects-every", "600",
                        "--objects-seeds", "2", "--objects-aux", "2", "--objects-categorical", "--objects-fields", "head=state,gamma=0.9",
                        "--objects-figure", str(figure), "--jobs", "1"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    runs = out["objects"]
    assert "objects seed 1: step 1,200, held-out target success " in captured.err
    assert [r["seed"] for r in runs] == [0, 1] and all(r["categorical"] for r in runs)
    assert all(r["fields"] == {"head": "state", "gamma": 0.9} for r in runs)
    assert all([s for s, _ in r["curve"]] == [600, 1200] for r in runs)
    assert all(len(r["held_out_per_task"]) == len(out["objects_tasks"]) == 3 for r in runs)
    assert figure.stat().st_size > 10_000 and out["objects_figure"] == str(figure)


def test_the_paper_part_adds_a_row_per_variant_with_its_fields(tmp_path, capsys) -> None:
    module = _module()
    figure = tmp_path / "paper.png"
    assert module.main(["--parts", "paper", "--json", "--paper-seeds", "1", "--paper-steps", "400", "--paper-every",
                        "200", "--paper-variant", "optimism=1", "--paper-variant", "gamma=0.99,target_update=7",
                        "--paper-variant", "head=state", "--paper-figure", str(figure), "--jobs", "2"]) == 0
    paper = json.loads(capsys.readouterr().out)["paper"]
    rows = [r for r in paper["rows"] if r["learner"] != "deep head=state"]
    heads = [r for r in paper["rows"] if r["learner"] == "deep head=state"]
    assert [r["head"] for r in heads] == ["state"] and rows[0]["head"] == "embedding"
    assert paper["figure"] == str(figure) and figure.stat().st_size > 10_000
    assert all(r["curve_steps"] == [0, 200, 400] and len(r["curve_aux_optimal"]) == 3 for r in paper["rows"])
    assert module.main(["--parts", "paper", "--json", "--paper-seeds", "1", "--paper-steps", "200", "--paper-every",
                        "100", "--paper-learners", "tabular", "--paper-figure", ""]) == 0
    assert [r["learner"] for r in json.loads(capsys.readouterr().out)["paper"]["rows"]] == ["tabular"]
    assert [(r["learner"], r["fields"], r["steps"]) for r in rows] == [
        ("deep", {}, 400), ("deep optimism=1", {"optimism": 1.0}, 400),
        ("deep gamma=0.99,target_update=7", {"gamma": 0.99, "target_update": 7}, 400), ("tabular", {}, 400)]


def test_the_scale_runs_take_deep_fields_over_the_shared_settings(monkeypatch) -> None:
    import sys

    import pytest

    import ltlaux.learning as learning

    pytest.importorskip("minigrid")
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    import _deep_scale as D

    seen = []
    original = learning.DeepConfig

    class Spy(original):  # type: ignore[misc, valid-type]
        def __post_init__(self) -> None:
            super().__post_init__()
            seen.append((self.double, self.head, self.horizon))

    monkeypatch.setattr(learning, "DeepConfig", Spy)
    out = D.run_ltlaux(("F key", []), 0, 300, 300, horizon=20, fields={"double": True, "head": "state"})
    plain = D.run_ltlaux(("F key", []), 0, 300, 300, horizon=20)
    assert out["fields"] == {"double": True, "head": "state"} and plain["fields"] == {}
    assert [s for s in seen] == [(True, "state", 20), (False, "embedding", 20)]
    assert "_deep_scale" in sys.modules
