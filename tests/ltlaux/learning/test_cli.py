"""``ltlaux train``: table, JSON, checkpoint/resume and one-line user errors."""

from __future__ import annotations


import pytest

from ltlaux.cli import main
from tests.strictjson import strict_loads


def test_train_json(capsys):
    code = main(["train", "F(fridge & F stove)", "--aux", "F stove", "--aux", "F(kitchen_sink & F stove)",
                 "--steps", "300000", "--alpha", "0.5", "--eval-interval", "100000", "--seed", "1", "--json"])
    out = capsys.readouterr()
    assert code == 0
    data = strict_loads(out.out)
    assert [t["formula"] for t in data["tasks"]] == ["F(fridge & F stove)", "F stove", "F(kitchen_sink & F stove)"]
    assert data["tasks"][0]["final_success"] is True and data["tasks"][0]["optimal_steps"] == 28
    assert data["bank"] == {"states": 3, "per_task_total": 5, "distinct": 3, "shared": 1}
    assert data["curves"]["steps"] == [0, 100000, 200000, 300000]
    assert data["config"]["seed"] == 1 and data["steps"] == 300000
    assert out.err == ""                         # --json: no progress bar on stderr


def test_train_table_and_resume(tmp_path, capsys):
    path = tmp_path / "run.ckpt"
    assert main(["train", "F fridge", "--steps", "200000", "--alpha", "0.5", "--checkpoint", str(path), "--no-progress"]) == 0
    table = capsys.readouterr().out
    assert table.splitlines()[0].split() == ["task", "optimal", "steps", "success", "normalised", "return"]
    assert table.splitlines()[1].split()[:3] == ["target", "23", "yes"]
    assert main(["train", "--resume", str(path), "--steps", "250000", "--no-progress", "--json"]) == 0
    assert strict_loads(capsys.readouterr().out)["steps"] == 250000


def test_user_errors_are_one_line(capsys):
    assert main(["train", "F frige", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ltlaux train: error: expected one of the known propositions (")
    assert err.endswith("got 'frige' at position 2") and "\n" not in err
    assert main(["train", "F fridge", "--epsilon", "2", "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == "ltlaux train: error: expected epsilon in [0, 1], got 2.0"
    assert main(["train", "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == "ltlaux train: error: expected a FORMULA or --resume PATH, got neither"
    assert main(["train", "F fridge", "--resume", "x.ckpt"]) == 2
    assert capsys.readouterr().err.strip() == "ltlaux train: error: expected either a FORMULA or --resume PATH, got both"


def test_aux_from_generate_with_the_hashing_encoder(capsys, monkeypatch):
    import ltlaux.generation.embeddings

    def no_minilm(*args, **kwargs):
        raise AssertionError("MiniLM must not load with --encoder hashing")

    monkeypatch.setattr(ltlaux.generation.embeddings.SentenceTransformerEncoder, "__init__", no_minilm)
    code = main(["train", "F(fridge & F stove)", "--aux-from-generate", "3", "--encoder", "hashing",
                 "--steps", "2000", "--no-progress", "--json"])
    assert code == 0
    data = strict_loads(capsys.readouterr().out)
    assert len(data["tasks"]) == 4 and data["tasks"][0]["formula"] == "F(fridge & F stove)"
    assert len({t["formula"] for t in data["tasks"][1:]}) == 3


def test_resume_reads_the_checkpoint_once(tmp_path, capsys, monkeypatch):
    import importlib

    train_module = importlib.import_module("ltlaux.learning.persistence")   # where checkpoints are read
    path = tmp_path / "run.ckpt"
    assert main(["train", "F fridge", "--steps", "1000", "--checkpoint", str(path), "--no-progress", "--json"]) == 0
    capsys.readouterr()
    reads = []
    real = train_module.read_checkpoint
    monkeypatch.setattr(train_module, "read_checkpoint", lambda p: reads.append(p) or real(p))
    assert main(["train", "--resume", str(path), "--steps", "1500", "--no-progress", "--json"]) == 0
    assert strict_loads(capsys.readouterr().out)["steps"] == 1500
    assert reads == [str(path)]
    assert main(["train", "--resume", str(path), "--steps", "10", "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == (
        "ltlaux train: error: expected --steps >= 1500 (the checkpoint's step), got 10")


def test_checkpoint_every_needs_a_checkpoint(capsys):
    assert main(["train", "F fridge", "--checkpoint-every", "100", "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == (
        "ltlaux train: error: expected --checkpoint PATH with --checkpoint-every, got none")


def test_train_on_any_gymnasium_env_with_a_labeller(capsys):
    code = main(["train", "!hole U goal", "--env", "FrozenLake-v1", "--labeller",
                 "tests.ltlaux.learning.worlds:frozen_lake_labeller", "--behaviour", "random",
                 "--steps", "3000", "--no-progress", "--json"])
    report = strict_loads(capsys.readouterr().out)
    assert code == 0 and report["route"] == "step" and report["time_limit"] == 100
    assert report["tasks"][0]["formula"] == "!hole U goal" and report["steps"] == 3000


def test_train_env_args_reach_gymnasium_make(capsys):
    # not slippery: the greedy policy reaches the goal in the shortest 6 steps
    code = main(["train", "!hole U goal", "--env", "FrozenLake-v1", "--env-arg", "is_slippery=false",
                 "--labeller", "ltlaux.envs.labelling:frozen_lake_labeller", "--behaviour", "random",
                 "--steps", "5000", "--no-progress", "--json"])
    report = strict_loads(capsys.readouterr().out)
    assert code == 0 and report["route"] == "step" and report["tasks"][0]["final_success"] is True


def test_train_generates_aux_tasks_on_an_env_without_catalogue(capsys):
    # the objects come from an exploration (its propositions), the similarity from the experience context
    code = main(["train", "!hole U goal", "--env", "FrozenLake-v1", "--env-arg", "is_slippery=false",
                 "--labeller", "ltlaux.envs.labelling:frozen_lake_labeller", "--aux-from-generate", "1", "--aux-random", "1",
                 "--explore-steps", "500", "--steps", "2000", "--no-progress", "--json"])
    out = capsys.readouterr()
    report = strict_loads(out.out)
    assert code == 0
    # both holes and the goal end episodes, so no sequence of two objects is satisfiable: the random task is dropped
    assert [t["formula"] for t in report["tasks"]] == ["!hole U goal", "!goal U hole"]
    assert ("drew 0 of 1 random sequential tasks: only 0 sequences of 2 objects are satisfiable in this env"
            in out.err)


@pytest.mark.parametrize("argv, message", [
    (["--env-arg", "is_slippery=false"], "expected --env ENV_ID with --env-arg, got --env-arg is_slippery=false alone"),
    (["--env", "FrozenLake-v1", "--env-arg", "slippery"],
     "expected --env-arg KEY=VALUE with KEY a Python identifier, got 'slippery'"),
    (["--env", "NoSuchEnv-v9"], "expected a registered Gymnasium environment, got 'NoSuchEnv-v9' (NameNotFound)"),
    (["--env", "FrozenLake-v1", "--labeller", "os.path"], "expected --labeller MODULE:FUNCTION, got 'os.path'"),
    (["--env", "FrozenLake-v1", "--labeller", "no_such_module_xyz:f"],
     "expected an importable module no_such_module_xyz, got ModuleNotFoundError: No module named 'no_such_module_xyz'"),
    (["--env", "FrozenLake-v1", "--labeller", "os:sep"], "expected a callable sep in module os, got str"),
    (["--env", "FrozenLake-v1", "--map", "x.txt"], "expected either --env or --map/--objects, got both"),
])
def test_train_env_errors_are_one_line_with_exit_2(capsys, argv, message):
    assert main(["train", "F goal", "--steps", "10", "--no-progress", *argv]) == 2
    assert capsys.readouterr().err.strip() == f"ltlaux train: error: {message}"
