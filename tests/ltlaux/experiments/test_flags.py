"""`experiment paper` hyper-parameter flags: they reach the learner and are recorded."""

from __future__ import annotations

import json
import re

import pytest

from ltlaux.errors import ConfigError
from ltlaux.experiments.config import PaperConfig, parse_override
from ltlaux.experiments.records import RunRecord
from ltlaux.experiments.paper import run_one

TINY = PaperConfig(seeds=1, n_aux=1, task="F(fridge & F stove)").with_changes(steps=6_000, eval_interval=2_000)


def _curves(record: RunRecord) -> str:
    d = record.to_json()
    return json.dumps([d[k] for k in ("target_return", "target_online", "visits", "episodes")])


def test_q_init_reaches_the_learner():
    zero = run_one("ours", 0, ["F(microwave & F stove)"], TINY.with_changes(q_init=0.0))
    one = run_one("ours", 0, ["F(microwave & F stove)"], TINY.with_changes(q_init=1.0))
    assert zero.train["q_init"] == 0.0 and one.train["q_init"] == 1.0
    assert _curves(zero) != _curves(one)


def test_override_applies_to_its_condition_only():
    cfg = TINY.with_changes(overrides=["baseline1.q_init=1", "baseline1.epsilon=0.3"])
    assert cfg.train_for("baseline1").q_init == 1.0 and cfg.train_for("baseline1").epsilon == 0.3
    assert cfg.train_for("ours") == TINY.train
    ours = run_one("ours", 0, [], cfg)
    assert _curves(ours) == _curves(run_one("ours", 0, [], TINY))
    assert run_one("baseline1", 0, [], cfg).train["q_init"] == 1.0


def test_cli_flags_are_recorded_in_results_json(tmp_path, capsys):
    from ltlaux.cli import main

    out = tmp_path / "o"
    code = main(["experiment", "paper", "--seeds", "1", "--steps", "4000", "--eval-interval", "2000",
                 "--n-aux", "2", "--conditions", "ours,baseline1", "--serial", "--no-progress", "--json",
                 "--epsilon", "0.2", "--alpha", "0.3", "--gamma", "0.9", "--horizon", "300", "--q-init", "0.05",
                 "--override", "baseline1.q_init=1", "--out", str(out)])
    assert code == 0
    payload = json.loads(capsys.readouterr().out)
    saved = json.loads((out / "results.json").read_text())
    for data in (payload, saved):
        train = data["config"]["train"]
        assert (train["epsilon"], train["alpha"], train["gamma"], train["horizon"], train["q_init"]) == (
            0.2, 0.3, 0.9, 300, 0.05)
        assert data["config"]["overrides"] == {"baseline1": {"q_init": 1.0}}
        assert data["train_by_condition"]["baseline1"]["q_init"] == 1.0
        assert data["train_by_condition"]["ours"]["q_init"] == 0.05
    runs = json.loads((out / "runs.json").read_text())
    assert runs["format"] == 2
    assert {r["condition"]: r["train"]["q_init"] for r in runs["runs"]} == {"ours": 0.05, "baseline1": 1.0}
    assert PaperConfig.from_dict(saved["config"]).train_for("baseline1").q_init == 1.0


@pytest.mark.parametrize("text, message", [
    ("baseline1:q_init=1", "expected CONDITION.FIELD=VALUE (e.g. baseline1.q_init=1), got 'baseline1:q_init=1' "
                           "at --override baseline1:q_init=1"),
    ("mine.q_init=1", "expected CONDITION among ('ours', 'baseline1', 'baseline2', 'single'), got 'mine' "
                      "at --override mine.q_init=1"),
    ("ours.q_init=__import__('os')", "expected VALUE a number, got \"__import__('os')\" "
                                     "at --override ours.q_init=__import__('os')"),
    ("ours.horizon=2.5", "expected VALUE an integer, got '2.5' at --override ours.horizon=2.5"),
    ("ours.q_init=nan", "expected VALUE a finite number, got 'nan' at --override ours.q_init=nan"),
])
def test_bad_overrides_are_pinned(text, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_override(text)


def test_bad_override_values_and_duplicates_are_pinned():
    with pytest.raises(ConfigError, match=re.escape("expected epsilon in [0, 1], got 2.0")):
        PaperConfig().with_changes(overrides=["ours.epsilon=2"])
    with pytest.raises(ConfigError, match=re.escape(
            "expected one override per condition and field, got ours.q_init twice")):
        PaperConfig().with_changes(overrides=["ours.q_init=1", "ours.q_init=0"])
    with pytest.raises(ConfigError, match=re.escape(
            "expected context among ('descriptions', 'names', 'masked', 'experience', 'hybrid') in the paper "
            "experiment, got 'poems'")):
        PaperConfig(context="poems")
    with pytest.raises(ConfigError, match=re.escape(
            "expected names_only with context 'descriptions' or 'names' (the default context is 'hybrid'), "
            "got context='hybrid'")):
        PaperConfig(names_only=True)
    with pytest.raises(ConfigError, match=re.escape("expected explore_steps an integer >= 1, got 0")):
        PaperConfig(explore_steps=0)


def test_cli_bad_override_is_one_line(capsys):
    from ltlaux.cli import main

    assert main(["experiment", "paper", "--override", "ours.steps=5", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("ltlaux experiment: error: expected FIELD among ('epsilon', 'alpha', 'gamma', 'horizon', "
                   "'q_init'), got 'steps' at --override ours.steps=5")


def test_format_1_records_are_read():
    from ltlaux.experiments.examples import toy_record

    d = toy_record().to_json()
    for w in ("first", "last", "all"):
        d[f"kitchen_share_{w}"] = d.pop(f"zone_share_{w}")
    del d["train"], d["accepted_episodes"]
    r = RunRecord.from_json(d)
    assert r.zone_share_last == toy_record().zone_share_last and r.train == {}


def test_best_vs_best_tunes_on_held_out_seeds_and_runs_each_at_its_best(tmp_path, capsys):
    from ltlaux.cli import main

    out = tmp_path / "b"
    code = main(["experiment", "paper", "--seeds", "2", "--steps", "6000", "--eval-interval", "2000", "--n-aux", "2",
                 "--conditions", "ours,baseline1", "--serial", "--no-progress", "--best-vs-best", "0,1",
                 "--tune-seeds", "2", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert printed.startswith("Tuning q_init on held-out seeds 1000-1001")
    data = json.loads((out / "results.json").read_text())
    tuning = data["best_vs_best"]
    assert [row["q_init"] for row in tuning["table"]] == [0.0, 1.0] and tuning["tune_seeds"] == [1000, 1001]
    best = tuning["best"]
    for behaviour in ("epsilon-greedy", "random"):
        scores = [row[behaviour] for row in tuning["table"]]
        assert best[behaviour] == tuning["table"][scores.index(max(scores))]["q_init"]
    assert data["train_by_condition"]["ours"]["q_init"] == best["epsilon-greedy"]
    assert data["train_by_condition"]["baseline1"]["q_init"] == best["random"]
    runs = json.loads((out / "runs.json").read_text())["runs"]
    assert sorted({r["seed"] for r in runs}) == [0, 1]


def test_best_vs_best_refuses_overlapping_seeds():
    from ltlaux.experiments.best import best_vs_best

    with pytest.raises(ConfigError, match=re.escape(
            "expected tuning seeds disjoint from the experiment's seeds, got both [1, 2]")):
        best_vs_best(PaperConfig(seeds=3), (0.0,), tune_seeds=2, tune_base_seed=1)


def test_paper_context_reaches_generation_and_counts_the_exploration():
    from ltlaux.generation.embeddings import HashingEncoder
    from ltlaux.experiments.paper import auxiliary_sets, context_steps, run_one

    cfg = PaperConfig().with_changes(seeds=1, n_aux=4, steps=2_000, eval_interval=1_000, context="experience",
                                     explore_steps=3_000, task="F(fridge & F stove)", conditions=["ours", "single"])
    sets = auxiliary_sets(cfg, encoder=HashingEncoder())
    again = auxiliary_sets(cfg, encoder=HashingEncoder())
    assert sets == again and len(sets[0]["taskexplore"]) == 4
    described = auxiliary_sets(cfg.with_changes(context="descriptions"), encoder=HashingEncoder())
    assert described[0]["taskexplore"] != sets[0]["taskexplore"]
    r = run_one("ours", 0, sets[0]["taskexplore"], cfg)
    assert r.context_steps == 3_000 == context_steps(cfg, "baseline1") and context_steps(cfg, "single") == 0
    assert run_one("single", 0, [], cfg).context_steps == 0
    assert PaperConfig.from_dict(cfg.to_dict()) == cfg


def _paper_args(*argv):
    from ltlaux.cli import build_parser
    from ltlaux.commands.experiment import config_from_args

    return config_from_args(build_parser().parse_args(["experiment", "paper", *argv]))


def test_the_default_budget_follows_the_house_size():
    # the built-in house's budget per reachable cell (873 steps), to the nearest 100,000, when --steps is absent
    assert _paper_args().train.steps == 400_000
    assert _paper_args("--scale", "2").train.steps == 1_600_000            # 1,832 cells
    assert _paper_args("--scale", "3", "--fast").train.steps == 2_700_000  # 4,122 cells at --fast's 300k per 458
    assert _paper_args("--scale", "2", "--steps", "5000").train.steps == 5_000
    assert _paper_args("--env", "FrozenLake-v1", "--task", "F goal").train.steps == 400_000
    assert _paper_args("--scale", "2", "--learner", "deep").train.steps == 30_000


def test_the_measured_defaults_and_the_papers_ablation():
    cfg = _paper_args()
    assert (cfg.train.q_init, cfg.context) == (0.001, "hybrid")
    names = _paper_args("--names-only")
    assert (names.names_only, names.context) == (True, "descriptions")
    assert _paper_args("--q-init", "0", "--context", "descriptions").train.q_init == 0.0


def test_the_budget_of_a_scaled_house_is_counted_without_building_it():
    # every cell becomes a k x k block: k ** 2 times the reachable cells (checked against the built houses)
    for k in (2, 3):
        world = PaperConfig(scale=k).make_env().unwrapped.world
        assert PaperConfig(scale=k).reachable_cells() == int((world.distances(world.start) >= 0).sum())
    assert PaperConfig(scale=10_000).reachable_cells() == 458 * 10_000 ** 2     # no 290,000 x 220,000 grid


def test_every_flag_of_experiment_paper_is_a_setting_resume_refuses_or_says_where_and_how_it_runs():
    """``--resume`` refuses a flag that changes the experiment by comparing it with its default in
    ``_CONFIG_FLAGS``: a new flag missing there, or a default changed in one place only, would pass unseen."""
    import argparse

    from ltlaux.commands import experiment

    parser = argparse.ArgumentParser()
    experiment.register(parser.add_subparsers(dest="command"))

    def sub(p: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser:
        return next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices[name]

    paper = sub(sub(parser, "experiment"), "paper")
    defaults = {a.dest: a.default for a in paper._actions if a.dest != "help"}
    how = {"out", "resume", "jobs", "dask", "serial", "no_progress", "json", "tune_seeds", "tune_base_seed",
           "tune_metric"}
    assert set(defaults) - how == set(experiment._CONFIG_FLAGS)
    assert {k: defaults[k] for k in experiment._CONFIG_FLAGS} == experiment._CONFIG_FLAGS
