"""``ltlaux experiment worlds``: every world's experiment, one table, written as each world ends."""

from __future__ import annotations


import pytest

import automata
from ltlaux.cli import main
from ltlaux.envs.loading import env_catalogue
from ltlaux.experiments.worlds import SUITE_TASKS, WORLDS, run_worlds, world_configs, worlds_markdown
from tests.strictjson import strict_loads


def test_every_world_has_a_config_and_craft_needs_its_map(tmp_path):
    assert set(world_configs()) == set(WORLDS) - {"craft"}
    craft = tmp_path / "map.txt"
    assert "craft" in world_configs(str(craft)) and world_configs(str(craft))["craft"].env_args == (
        ("map_path", str(craft)),)
    assert {c.seeds for c in world_configs(seeds=3).values()} == {3}


@pytest.mark.parametrize("name", sorted(SUITE_TASKS))
def test_suite_targets_name_objects_of_their_house(name):
    cfg = world_configs()[name]
    catalogue = env_catalogue(cfg.make_env())
    props = automata.propositions(automata.parse(cfg.task))
    assert len(props) == 6 and set(props) <= set(catalogue.names)
    assert len({catalogue[p].zone for p in props}) == 1           # six objects of one zone


def test_env_worlds_make_their_env_and_label_it():
    for name in ("office", "frozenlake", "frozenlake-slippery", "cliffwalking", "taxi"):
        cfg = world_configs()[name]
        env = cfg.make_env()
        env.reset(seed=0)
        assert automata.parse(cfg.task) is not None
        assert cfg.context == ("descriptions" if name == "office" else "experience")


def test_a_skipped_world_has_its_row():
    [r] = run_worlds(["craft"], seeds=1, progress=False, backend="serial")
    md = worlds_markdown([r]).splitlines()
    assert md[2].startswith("| craft | — | — | — | skipped: needs reward_machines' Craft map")
    assert len(md[0].split("|")) == len(md[2].split("|"))


@pytest.mark.slow
def test_frozen_lake_world_row_and_files(tmp_path, capsys):
    code = main(["experiment", "worlds", "--worlds", "frozenlake", "--seeds", "2", "--serial", "--no-progress",
                 "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    row = [line for line in out.splitlines() if line.startswith("| frozenlake |")]
    assert row and "FrozenLake-v1, 50k steps" in row[0] and "| 2/2 | 2 |" in row[0]
    assert "frozenlake: generated 2 of 20 auxiliary tasks" in out
    data = strict_loads((tmp_path / "worlds.json").read_text())
    assert [d["world"] for d in data] == ["frozenlake"] and data[0]["target_learned"] == [True, True]
    assert [c["key"] for c in data[0]["claims"]][-1] == "exploration_concentrates"
    assert (tmp_path / "worlds.md").read_text().splitlines()[2] == row[0]


def test_worlds_flags_are_checked(capsys, tmp_path):
    assert main(["experiment", "worlds", "--worlds", "moon", "--out", str(tmp_path)]) == 2
    assert "expected worlds among house, annex" in capsys.readouterr().err
    assert main(["experiment", "worlds", "--worlds", "craft", "--craft-map", str(tmp_path / "none.txt"),
                 "--out", str(tmp_path)]) == 2
    assert "expected --craft-map a reward_machines Craft map file" in capsys.readouterr().err
