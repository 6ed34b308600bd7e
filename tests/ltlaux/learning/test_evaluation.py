"""The exact optimum (backward BFS over grid x bank) against a forward BFS with env.step."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings

import automata
import homegrid
from ltlaux.learning import TrainConfig
from ltlaux.learning.trainer import Trainer
from tests.ltlaux.learning.reference import bfs_optimum
from tests.ltlaux.learning.tasks import PAPER_TASK, mixed_aux
from tests.strategies import learn_maps_and_tasks


def _check_optimum(env, tasks, cfg):
    trainer = Trainer.create(env, tasks[0], tasks[1:], config=cfg)
    for t, task in enumerate(tasks):
        d = bfs_optimum(env, automata.compile_dfa(automata.parse(task)))
        assert int(trainer.optimum.steps[t]) == d, task
        expected = cfg.gamma ** (d - 1) if 1 <= d <= cfg.horizon else 0.0
        assert trainer.optimum.value[t] == expected
    return trainer


def test_optimum_on_the_default_house():
    env = homegrid.make()
    tasks = [PAPER_TASK] + mixed_aux(env.unwrapped.catalogue.names)[:8]
    trainer = _check_optimum(env, tasks, TrainConfig())
    assert int(trainer.optimum.steps[0]) == 48


def test_unreachable_and_decided_tasks_have_no_optimum():
    env = homegrid.make()
    cfg = TrainConfig(horizon=30)
    # a task needing two objects at once is unsatisfiable; "!fridge" is decided at the start;
    # the paper task needs 48 > 30 steps: no optimum within the horizon
    trainer = _check_optimum(env, ["F fridge", "F(fridge & stove)", "!fridge", PAPER_TASK], cfg)
    assert trainer.optimum.steps.tolist()[1:] == [-1, 0, 48]
    e = trainer.greedy_rollouts()
    assert np.isnan(e.normalised[1:]).all()
    assert e.success.tolist()[1:] == [False, True, False]   # "!fridge" holds at the start


@settings(max_examples=15, deadline=None)
@given(case=learn_maps_and_tasks(3, first="F"))
def test_optimum_on_small_maps(case):
    text, toml, _, tasks = case
    env = homegrid.load_map(text, toml)
    _check_optimum(env, tasks, TrainConfig(gamma=0.9, horizon=40))


def test_all_states_optimal_values_after_exact_learning():
    """With alpha = 1 and uniformly random exploration the greedy values of every visited
    product state converge to gamma ** (d - 1) from the BFS distances."""
    text = "#######\n#A...B#\n#..@..#\n#C....#\n#######\n"
    toml = "".join(f'[[object]]\nname = "{n}"\nletter = "{l}"\nzone = "room"\ndescription = "x."\n\n'
                   for n, l in [("a", "A"), ("b", "B"), ("c", "C")])
    env = homegrid.load_map(text, toml)
    tasks = ["F(a & F(b & F c))", "F(c & F a)", "!b U (a & F c)"]
    cfg = TrainConfig(alpha=1.0, gamma=0.9, steps=60_000, horizon=50)
    trainer = Trainer.create(env, tasks[0], tasks[1:], behaviour="random", config=cfg)
    trainer.advance(cfg.steps)
    dist = trainer.distances
    floor = env.unwrapped.world.is_floor
    values = trainer.bank.values()
    optimal = np.where(dist > 0, cfg.gamma ** (np.maximum(dist, 1) - 1.0), 0.0)
    assert np.abs(values[:, floor] - optimal[:, floor]).max() <= 1e-6
