"""Resets whose label differs from episode to episode (Taxi, Minigrid's layouts).

``TwoStarts`` starts each episode at one of two cells labelled ``red`` or ``blue``; the
task ``(red & F right) | (blue & F left)`` asks for opposite ends depending on the start,
and at the middle cell the observation does not say which: only the automaton state, set
per episode from the reset's letter, does. A learner that fixed the automaton's start
state at the first reset would reach the wrong end in half the episodes.
"""

from __future__ import annotations

import gymnasium as gym
import pytest

import ltlaux
from ltlaux.envs.examples import TwoStarts
from ltlaux.learning import TrainConfig
from ltlaux.learning.policies import evaluate

TASK = "(red & F right) | (blue & F left)"


def env() -> gym.Env:
    return gym.wrappers.TimeLimit(TwoStarts(7), 50)


class Traces(gym.Wrapper):
    """Records every episode's letters, the reset's first."""

    def __init__(self, inner: gym.Env) -> None:
        super().__init__(inner)
        self.episodes: list[list[frozenset[str]]] = []

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.episodes.append([frozenset(info["propositions"])])
        return obs, info

    def step(self, action):
        out = self.env.step(action)
        self.episodes[-1].append(frozenset(out[4]["propositions"]))
        return out


def starts(episodes: int, seed: int) -> set[tuple[str, ...]]:
    e = env()
    return {e.reset(seed=seed)[1]["propositions"]} | {e.reset()[1]["propositions"] for _ in range(episodes - 1)}


def check(run) -> None:
    assert starts(40, 7) == {("red",), ("blue",)}
    result = evaluate(env(), run.policy(0), episodes=40, seed=7)
    assert result.success_rate == 1.0
    assert result.lengths.tolist() == [4] * 40                   # the optimum from either start


def test_tabular_learns_a_task_decided_by_the_start():
    run = ltlaux.train(env(), TASK, ["F left", "F right"],
                       config=TrainConfig(steps=20_000, eval_interval=500, horizon=50), seed=0)
    assert run.route == "step" and run.final_success == (True, True, True)
    check(run)
    # the greedy evaluations during the run start each rollout from its reset's letter too:
    # once learned, every one succeeds in the optimum's 4 steps (both starts occur among them)
    late = run.curves.success[-20:, 0]
    assert late.all() and (run.curves.lengths[-20:, 0] == 4).all()
    # at the middle cell the two starts' automaton states ask for opposite actions
    bank = run.bank
    states = {bank.start_states(frozenset({"red"}))[0], bank.start_states(frozenset({"blue"}))[0]}
    assert len(states) == 2


def test_training_tracks_each_episode_from_its_own_start():
    """The behaviour's automaton state starts from each reset's letter: the episodes the
    run counts as satisfying the target are exactly those whose trace does (DFA on the
    recorded letters), for both starts."""
    import automata

    traced = Traces(env())
    run = ltlaux.train(traced, TASK, config=TrainConfig(steps=6_000, eval_interval=6_000, horizon=50), seed=0)
    dfa = automata.compile_dfa(automata.parse(TASK))
    finished = traced.episodes[:run.episodes]
    satisfied = [dfa.accepts(trace) for trace in finished]
    assert {t[0] for t in finished} == {frozenset({"red"}), frozenset({"blue"})}
    assert run.accepted_episodes == sum(satisfied) > run.episodes // 2
    assert all(satisfied[i] for i, t in enumerate(finished) if t[0] == {"blue"} and len(t) == 5)


@pytest.mark.slow
def test_deep_learns_a_task_decided_by_the_start():
    from ltlaux.learning.deep.config import DeepConfig

    old_schedule = dict(hidden=(256, 256), batch_size=256, lr=1e-3, train_every=1, epsilon_decay_steps=10_000,
                        buffer_size=50_000, gamma=0.9)       # the settings this check was written with
    run = ltlaux.train(env(), TASK, config=DeepConfig(steps=6_000, eval_interval=2_000, horizon=50, **old_schedule),
                       seed=0)
    check(run)
