"""The compiled kernel equals a plain-Python reference learner (env.step + dfa.step)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings

import automata
import homegrid
from ltlaux.learning import EarlyAcceptanceWarning, TrainConfig
from ltlaux.learning.trainer import Trainer
from tests.ltlaux.learning.reference import ReferenceLearner
from tests.ltlaux.learning.tasks import PAPER_TASK, mixed_aux
from tests.strategies import learn_behaviours, learn_kernel_configs, learn_maps_and_tasks


def _compare(env, tasks, cfg, behaviour, steps):
    trainer = Trainer.create(env, tasks[0], tasks[1:], behaviour=behaviour, config=cfg)
    trainer.advance(steps)
    dfas = [automata.compile_dfa(automata.parse(t)) for t in tasks]
    ref = ReferenceLearner(env, dfas, alpha=cfg.alpha, gamma=cfg.gamma, epsilon=cfg.epsilon,
                           q_init=cfg.q_init, horizon=cfg.horizon, behaviour=behaviour)
    ref.run(np.random.default_rng(cfg.seed).random((steps, 2)))
    bank = trainer.bank
    assert set(ref.Q) == set(bank.keys)          # the same shared state space
    worst = max(float(np.abs(ref.Q[k] - bank.q_for_key(k)).max()) for k in ref.Q)
    assert worst <= 1e-12, worst
    assert ref.episode == trainer.result().episodes
    assert ref.s == int(trainer.state[0])
    return trainer, ref


def _reaches_dead(bank, t):
    return any(int(bank.delta[u, l]) == bank.dead_id for u in bank.task_states[t] for l in range(len(bank.letters)))


def test_the_21_task_fixture_is_not_plain_reachability():
    """Every fixture task has a non-trivial automaton for the learner: two or more bank
    states, or a violation (dead) state; none is a plain ``F o``; the next-step task
    has a multi-step optimum beyond its first object; no task is ended early."""
    env = homegrid.make()
    names = env.unwrapped.catalogue.names
    tasks = [PAPER_TASK] + mixed_aux(names)
    with warnings.catch_warnings():
        warnings.simplefilter("error", EarlyAcceptanceWarning)
        bank = Trainer.create(env, tasks[0], tasks[1:]).bank
        plain = Trainer.create(env, "F " + names[0], ["F " + o for o in names[1:]])
    sizes = [len(s) for s in bank.task_states]
    assert all(n >= 2 or _reaches_dead(bank, t) for t, n in enumerate(sizes)), sizes
    assert set(sizes) == {1, 2, 3, 4, 5, 6}      # sequences of every length, until, next
    plain_keys = set(plain.bank.keys)
    assert not [bank.tasks[t] for t in range(21) if bank.keys[int(bank.task_start[t])] in plain_keys]
    nxt = tasks.index("F(fridge & X[!](!chicken U stove))")
    fridge = plain.optimum.steps[list(names).index("fridge")]
    assert sizes[nxt] == 2 and Trainer.create(env, tasks[nxt]).optimum.steps[0] == 28 > fridge == 23


def test_kernel_equals_reference_21_tasks_10000_steps():
    env = homegrid.make()
    aux = mixed_aux(env.unwrapped.catalogue.names)
    # optimistic q_init and a short horizon: many greedy ties, resets and nonzero updates
    cfg = TrainConfig(alpha=0.5, gamma=0.9, epsilon=0.2, q_init=0.3, horizon=200, seed=11)
    trainer, ref = _compare(env, [PAPER_TASK] + aux, cfg, "epsilon-greedy", 10_000)
    assert len(trainer.bank.tasks) == 21
    assert trainer.bank.sharing() == {"per_task_total": 89, "distinct": 51, "shared": 5}
    assert ref.episode >= 10                     # resets were exercised
    assert int((trainer.bank.q != 0.3).sum()) > 10_000   # many entries were updated
    assert float(trainer.bank.q.max()) > 0.9             # rewards were seen (q_init is 0.3)


@pytest.mark.parametrize("behaviour", ["random", "round-robin"])
def test_kernel_equals_reference_other_behaviours(behaviour):
    env = homegrid.make()
    aux = mixed_aux(env.unwrapped.catalogue.names)[:6]
    cfg = TrainConfig(alpha=0.7, gamma=0.95, epsilon=0.3, q_init=0.0, horizon=60, seed=5)
    _, ref = _compare(env, [PAPER_TASK] + aux, cfg, behaviour, 3_000)
    assert ref.episode >= 3


@settings(max_examples=12, deadline=None)
@given(case=learn_maps_and_tasks(3), behaviour=learn_behaviours(), config=learn_kernel_configs())
def test_kernel_equals_reference_on_small_maps(case, behaviour, config):
    text, toml, _, tasks = case
    env = homegrid.load_map(text, toml)
    cfg = TrainConfig(**config)
    assume(_live(env, tasks[0]))                 # a target decided by the start cell has no run
    _compare(env, tasks, cfg, behaviour, 400)


def _live(env, task):
    dfa = automata.compile_dfa(automata.parse(task))
    world = env.unwrapped.world
    q0 = dfa.step(dfa.initial, world.label(world.start))
    return not (dfa.is_accepting(q0) or dfa.is_dead(q0))
