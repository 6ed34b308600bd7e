"""A labeller, wrapper or env module in the working directory is found, as ``python -m`` finds it."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from ltlaux.envs.loading import import_from_cwd, load_labeller, make_env
from ltlaux.errors import ConfigError

MODULE = textwrap.dedent('''
    import gymnasium

    def label(obs, info):
        return frozenset({"goal"}) if obs == 15 else frozenset()

    def passthrough(env):
        return gymnasium.wrappers.RecordEpisodeStatistics(env)

    gymnasium.register("CwdLake-v0", entry_point="gymnasium.envs.toy_text:FrozenLakeEnv",
                       kwargs={"is_slippery": False}, max_episode_steps=50)
''')


@pytest.fixture
def here(tmp_path, monkeypatch):
    name = f"cwd_labels_{tmp_path.name.replace('-', '_')}"
    (tmp_path / f"{name}.py").write_text(MODULE)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(tmp_path))])
    yield name
    sys.modules.pop(name, None)


def test_a_labeller_and_a_wrapper_next_to_you_are_found(here):
    assert load_labeller(f"{here}:label")(15, {}) == frozenset({"goal"})
    env = make_env(f"{here}:CwdLake-v0", wrappers=[f"{here}:passthrough"])
    assert type(env).__name__ == "RecordEpisodeStatistics" and env.spec.id == "CwdLake-v0"


def test_a_missing_module_is_still_one_line(here):
    with pytest.raises(ConfigError, match="expected an importable module not_here_xyz, got ModuleNotFoundError"):
        load_labeller("not_here_xyz:label")
    with pytest.raises(ModuleNotFoundError):
        import_from_cwd("not_here_xyz")


def test_the_cli_trains_with_a_labeller_in_the_working_directory(tmp_path):
    (tmp_path / "my_labels.py").write_text(MODULE)
    # the console script: its sys.path holds its own folder, not the working directory
    script = Path(sys.executable).parent / "ltlaux"
    done = subprocess.run([str(script),
                           "train", "F goal", "--env", "FrozenLake-v1", "--env-arg", "is_slippery=false",
                           "--labeller", "my_labels:label", "--steps", "3000", "--no-progress", "--json"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert '"final_success": true' in done.stdout
