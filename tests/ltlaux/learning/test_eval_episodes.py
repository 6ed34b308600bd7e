"""On a stochastic env a greedy curve point is the mean of several rollouts, not one sample."""

from __future__ import annotations

import gymnasium
import numpy as np

from ltlaux.envs.labelling import frozen_lake_labeller
from ltlaux.learning import TrainConfig, train
from ltlaux.learning.config import STOCHASTIC_EVAL_EPISODES


def _run(env, **config):
    cfg = TrainConfig(alpha=0.5, gamma=0.95, q_init=0.001, steps=40_000, eval_interval=10_000, **config)
    return train(env, "F goal", labeller=frozen_lake_labeller, config=cfg, seed=0)


def test_a_slippery_lake_is_evaluated_by_several_rollouts_a_deterministic_one_by_one():
    slippery = _run(gymnasium.make("FrozenLake-v1"))
    assert slippery.config.eval_episodes == STOCHASTIC_EVAL_EPISODES
    rates = slippery.curves.success[:, 0]
    assert np.allclose(rates * STOCHASTIC_EVAL_EPISODES, np.rint(rates * STOCHASTIC_EVAL_EPISODES))
    # a learned slippery policy succeeds sometimes: a share strictly between 0 and 1, not a single 0 or 1
    assert 0.0 < slippery.final_success_rate[0] < 1.0
    assert slippery.final_success[0] == (slippery.final_success_rate[0] >= 0.5)
    assert slippery.to_dict()["tasks"][0]["final_success_rate"] == slippery.final_success_rate[0]
    exact = _run(gymnasium.make("FrozenLake-v1", is_slippery=False))
    assert exact.config.eval_episodes == 1
    assert set(exact.curves.success[:, 0].tolist()) <= {0.0, 1.0} and exact.final_success_rate == (1.0,)


def test_final_success_is_a_majority_and_the_final_point_of_the_curve():
    runs = [train(gymnasium.make("FrozenLake-v1"), "F goal", labeller=frozen_lake_labeller, seed=0,
                  config=TrainConfig(alpha=0.5, gamma=0.95, steps=steps, eval_interval=steps))
            for steps in (2_000, 5_000, 10_000)]
    rates = [r.final_success_rate[0] for r in runs]
    assert any(0.0 < x < 0.5 for x in rates), rates          # some policy that succeeds only sometimes
    for r in runs:
        assert r.final_success[0] == (r.final_success_rate[0] >= 0.5)
        assert r.final_success_rate[0] == r.curves.success[-1, 0]      # one evaluation, not a second sample


def test_the_mean_is_of_the_rollouts_asked_for():
    one = _run(gymnasium.make("FrozenLake-v1"), eval_episodes=1)
    assert set(one.curves.success[:, 0].tolist()) <= {0.0, 1.0}
    many = _run(gymnasium.make("FrozenLake-v1"), eval_episodes=40)
    assert many.config.eval_episodes == 40
    # the same training (evaluation draws from the copies' own streams); 40 rollouts resolve 1/40
    assert np.array_equal(one.bank.q_cells, many.bank.q_cells)
    assert np.allclose(many.curves.success * 40, np.rint(many.curves.success * 40))
    assert 0.0 < many.final_success_rate[0] < 1.0


def test_the_cli_takes_eval_episodes(capsys):
    from ltlaux.cli import main
    from tests.strictjson import strict_loads

    code = main(["train", "F goal", "--env", "FrozenLake-v1", "--labeller",
                 "ltlaux.envs.labelling:frozen_lake_labeller", "--steps", "2000", "--eval-episodes", "3",
                 "--no-progress", "--json"])
    report = strict_loads(capsys.readouterr().out)
    assert code == 0 and report["config"]["eval_episodes"] == 3
    assert main(["train", "F goal", "--eval-episodes", "0"]) == 2
    assert "--eval-episodes" in capsys.readouterr().err
