"""Convergence: greedy values reach the exact BFS optimum and greedy rollouts succeed."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

import homegrid
from ltlaux.learning import TrainConfig, train
from ltlaux.learning.sources import world_of
from tests.ltlaux.learning.tasks import PAPER_TASK, mixed_aux
from tests.strategies import learn_behaviours, learn_maps_and_tasks, learn_seeds


def _assert_converged(run, start, tasks):
    for t in tasks:
        opt = run.optimal_return[t]
        assert opt > 0, run.tasks[t]
        value = run.bank.task_value(t, start)
        assert abs(value - opt) <= 1e-6, (run.tasks[t], value, opt)
        assert run.final_success[t], run.tasks[t]
        assert run.final_normalised_return[t] == pytest.approx(1.0, abs=1e-12)


@settings(max_examples=10, deadline=None)
@given(case=learn_maps_and_tasks(4, first="then"), behaviour=learn_behaviours(), seed=learn_seeds(9))
def test_every_task_converges_on_small_maps(case, behaviour, seed):
    text, toml, _, tasks = case
    env = homegrid.load_map(text, toml)
    cfg = TrainConfig(alpha=0.5, gamma=0.9, epsilon=0.3, horizon=60, steps=60_000, eval_interval=20_000)
    run = train(env, tasks[0], tasks[1:], behaviour=behaviour, config=cfg, seed=seed)
    solvable = [t for t in range(len(tasks)) if run.optimal_return[t] > 0]
    assert 0 in solvable
    # random and round-robin experience covers every task; epsilon-greedy on the target
    # is directed, so it need not visit what an unrelated auxiliary task needs: there only
    # the target is guaranteed to converge
    _assert_converged(run, world_of(env).start, solvable if behaviour != "epsilon-greedy" else [0])


def test_target_converges_on_the_default_house_with_twenty_aux_tasks():
    env = homegrid.make()
    aux = mixed_aux(env.unwrapped.catalogue.names)
    cfg = TrainConfig(alpha=0.5, gamma=0.99, epsilon=0.1, horizon=1_000, steps=3_000_000, eval_interval=250_000)
    run = train(env, PAPER_TASK, aux, config=cfg, seed=0)
    assert run.optimal_steps[0] == 48
    _assert_converged(run, world_of(env).start, [0])
    assert run.curves.success[-1, 0]
