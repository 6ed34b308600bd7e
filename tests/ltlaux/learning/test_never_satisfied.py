"""A run in which no training episode satisfied the target says so, once, with what to try."""

from __future__ import annotations

import warnings

import pytest

from ltlaux.cli import main
from ltlaux.envs.examples import line_world
from ltlaux.learning import NeverSatisfiedWarning, TrainConfig, train


def caught(**kwargs) -> list[str]:
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        train(**kwargs)
    return [str(w.message) for w in got if w.category is NeverSatisfiedWarning]


def test_tabular_hint_and_counts():
    said = caught(env=line_world(40), target="F goal", config=TrainConfig(steps=300, horizon=30), seed=0)
    assert said == ["no training episode satisfied the target in 300 steps (10 episodes), so its reward was never "
                    "seen and nothing was learned for it; try more steps (--steps) or an optimistic q_init "
                    "(e.g. --q-init 0.001)"]


def test_no_warning_once_an_episode_satisfied_it():
    assert caught(env=line_world(3), target="F goal", config=TrainConfig(steps=300, horizon=30), seed=0) == []


def test_no_warning_for_a_rotation():
    assert caught(env=line_world(40), target="F goal", aux_tasks=["F key"], behaviour="round-robin",
                  config=TrainConfig(steps=300, horizon=30), seed=0) == []


def test_random_behaviour_is_warned_too():
    assert len(caught(env=line_world(60), target="F goal", behaviour="random",
                      config=TrainConfig(steps=200, horizon=20), seed=0)) == 1


@pytest.mark.slow
def test_deep_hint():
    from ltlaux.learning.deep.config import DeepConfig

    said = caught(env=line_world(40), target="F goal", config=DeepConfig(steps=200, horizon=20, eval_interval=200),
                  seed=0)
    assert len(said) == 1 and said[0].endswith("try more steps (--steps) or a larger epsilon (--epsilon)")


def test_cli_prints_it_once(capsys):
    assert main(["train", "F stove", "--steps", "200", "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert err.count("no training episode satisfied the target in 200 steps") == 1
    assert "--q-init 0.001" in err
