"""Making envs from the command line's words: ids (``module:EnvId``), keywords, wrappers, labellers."""

from __future__ import annotations

import pytest

from ltlaux.cli import main
from ltlaux.envs.loading import load_labeller, make_env
from ltlaux.errors import ConfigError


def test_wrappers_apply_in_order():
    env = make_env("FrozenLake-v1", wrappers=["gymnasium.wrappers:RecordEpisodeStatistics",
                                              "gymnasium.wrappers:OrderEnforcing"])
    assert type(env).__name__ == "OrderEnforcing" and type(env.env).__name__ == "RecordEpisodeStatistics"
    assert make_env("FrozenLake-v1", wrappers=[lambda e: ("wrapped", e)])[0] == "wrapped"


def test_a_module_prefix_imports_the_package_first():
    pytest.importorskip("minigrid")
    env = make_env("minigrid:MiniGrid-DoorKey-5x5-v0", wrappers=["ltlaux.envs.minigrid:MinigridState"])
    obs, info = env.reset(seed=0)
    assert obs.shape == (20,) and info["propositions"] == ()


@pytest.mark.parametrize("env_id, message", [
    ("nosuchmodule:Thing-v0", "expected an importable module in 'nosuchmodule:Thing-v0', got ModuleNotFoundError"),
    ("Thing-v0", "expected a registered Gymnasium environment, got 'Thing-v0' (NameNotFound)"),
])
def test_env_id_errors(env_id, message):
    with pytest.raises(ConfigError) as err:
        make_env(env_id)
    assert str(err.value).startswith(message)


def test_wrapper_errors_name_the_flag():
    with pytest.raises(ConfigError, match=r"^expected --wrapper MODULE:FUNCTION, got 'gymnasium.wrappers'$"):
        make_env("FrozenLake-v1", wrappers=["gymnasium.wrappers"])
    with pytest.raises(ConfigError, match=r"^expected a callable Nope in module gymnasium.wrappers, got none$"):
        load_labeller("gymnasium.wrappers:Nope", "--wrapper")


def test_cli_wrapper_needs_env(capsys, tmp_path):
    assert main(["train", "F goal", "--wrapper", "gymnasium.wrappers:OrderEnforcing", "--steps", "10"]) == 2
    assert "expected --env ENV_ID with --wrapper, got --wrapper gymnasium.wrappers:OrderEnforcing alone" in \
        capsys.readouterr().err
    assert main(["experiment", "paper", "--wrapper", "gymnasium.wrappers:OrderEnforcing", "--out",
                 str(tmp_path)]) == 2
    assert "expected --env ENV_ID with --wrapper" in capsys.readouterr().err
    assert main(["experiment", "paper", "--env", "FrozenLake-v1", "--task", "F goal", "--wrapper", "x:y",
                 "--out", str(tmp_path)]) == 2
    assert "expected an importable module x" in capsys.readouterr().err


def test_cli_trains_through_a_wrapper(capsys):
    pytest.importorskip("minigrid")
    assert main(["train", "F key", "--env", "minigrid:MiniGrid-DoorKey-5x5-v0", "--wrapper",
                 "ltlaux.envs.minigrid:MinigridState", "--steps", "20000", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[1].split()[:3] == ["target", "-", "yes"]
