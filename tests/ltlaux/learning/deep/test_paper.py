"""``experiment paper --learner deep``: the paper's pipeline with the counterfactual DQN."""

from __future__ import annotations

import json



def test_cli_deep_paper_runs_all_conditions_and_writes_the_usual_outputs(tmp_path, capsys) -> None:
    from ltlaux.cli import main

    out = tmp_path / "deep"
    code = main(["experiment", "paper", "--learner", "deep", "--json", "--seeds", "2", "--steps", "600",
                 "--eval-interval", "300", "--n-aux", "2", "--serial", "--no-progress", "--out", str(out)])
    assert code == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["config"]["learner"] == "deep" and payload["config"]["train"]["steps"] == 600
    assert len(payload["claims"]) == 6
    for name in ("fig_a_target.png", "fig_b_aux.png", "fig_c_heatmaps.png", "results.png"):
        assert (out / name).stat().st_size > 0


def test_the_deep_budget_is_the_default_and_runs_match_the_tabular_fields() -> None:
    import argparse

    from ltlaux.commands.experiment import register
    from ltlaux.experiments.config import PaperConfig
    from ltlaux.experiments.paper import run_one

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    from ltlaux.commands.experiment import config_from_args

    cfg = config_from_args(parser.parse_args(["experiment", "paper", "--learner", "deep", "--fast"]))
    assert (cfg.learner, cfg.train.steps, cfg.train.eval_interval, cfg.seeds) == ("deep", 30_000, 5_000, 3)
    small = dict(steps=400, eval_interval=200, horizon=60, task="F(fridge & F stove)")
    tab = run_one("ours", 0, ["F stove"], PaperConfig().with_changes(**small)).to_json()
    deep = run_one("ours", 0, ["F stove"], PaperConfig(learner="deep").with_changes(**small)).to_json()
    assert set(tab) == set(deep)
    assert deep["steps"] == tab["steps"] and deep["optimal_steps"] == tab["optimal_steps"]
    assert sum(deep["visits"]) == 400 + deep["episodes"] + 1
    assert deep["target_online"][0] is None and len(deep["target_online"]) == 3 and deep["train"]["learner"] == "deep"


def test_the_paper_runs_have_one_head_per_automaton_state_unless_the_flag_says_otherwise() -> None:
    import argparse

    from ltlaux.commands.experiment import config_from_args, register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    base = ["experiment", "paper", "--learner", "deep", "--fast"]
    assert config_from_args(parser.parse_args(base)).learner_for("ours", 0).head == "state"
    cfg = config_from_args(parser.parse_args([*base, "--head", "embedding"]))
    assert cfg.learner_for("baseline1", 1).head == "embedding"
