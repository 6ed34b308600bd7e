"""Closed-form pins on tiny hand-built worlds for behaviour the other learning tests left open:
dead episodes, env truncation, table growth, the optimum at the horizon, checkpoint checks."""

from __future__ import annotations

from typing import ClassVar

import gymnasium
import numpy as np
import pytest

from ltlaux.envs.arrays import ArrayEnv, ArrayWorld
from ltlaux.envs.examples import line_world
from ltlaux.errors import CheckpointError
from ltlaux.learning import DeepConfig, TrainConfig, Trainer, resume, stepping, task_optimum, train


class Belt(gymnasium.Env):
    """Cells ``0..n-1`` in a row; every action moves one cell right (the last cell stays put).

    ``labels`` maps a cell to its propositions (``info["propositions"]``); the env truncates
    by itself (no ``TimeLimit``, so the run's horizon is untouched) after ``limit`` steps of
    an episode and never terminates. ``obs="array"`` gives ``MultiDiscrete`` observations
    (rows are indexed as first seen), else ``Discrete`` ones. ``seeds`` records every reset's seed.
    """

    metadata: ClassVar[dict] = {"render_modes": []}

    def __init__(self, n, labels, *, limit=None, actions=1, obs="index"):
        self.n, self.labels, self.limit, self.obs = n, labels, limit, obs
        self.action_space = gymnasium.spaces.Discrete(actions)
        self.observation_space = (gymnasium.spaces.MultiDiscrete([n]) if obs == "array"
                                  else gymnasium.spaces.Discrete(n))
        self.cell, self.t, self.seeds = 0, 0, []

    def _out(self):
        return np.array([self.cell], dtype=np.int64) if self.obs == "array" else self.cell

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.seeds.append(seed)
        self.cell, self.t = 0, 0
        return self._out(), {"propositions": self.labels.get(0, ())}

    def step(self, action):
        self.cell, self.t = min(self.cell + 1, self.n - 1), self.t + 1
        truncated = self.limit is not None and self.t >= self.limit
        return self._out(), 0.0, False, truncated, {"propositions": self.labels.get(self.cell, ())}


def _goal_or_lava():
    """Start 0; action 1 enters ``goal`` (cell 1), action 2 ``lava`` (cell 2), action 0 stays; both ends absorb."""
    return ArrayWorld(np.array([[0, 1, 2], [1, 1, 1], [2, 2, 2]], dtype=np.int32), np.array([0, 1, 2], dtype=np.int32),
                      (frozenset(), frozenset({"goal"}), frozenset({"lava"})), start=0)


# ---- bug 1: an episode that dies is not an accepted one ---------------------------------------


@pytest.mark.parametrize("route", ["arrays", "step"])
def test_dead_episodes_are_not_counted_as_accepted(route):
    # every episode enters goal (accept) or lava (dead) exactly once: accepted = goal entries only
    env = _goal_or_lava() if route == "arrays" else ArrayEnv(_goal_or_lava())
    t = Trainer.create(env, "!lava U goal", behaviour="random", config=TrainConfig(steps=300, eval_interval=300),
                       seed=0, route=route)
    t.advance(300)
    assert t.route == route
    goal, lava = int(t.visits[1]), int(t.visits[2])
    assert goal > 0 and lava > 0
    assert t.accepted_episodes == goal and t.episodes == goal + lava


# ---- bug 2: the env's own truncation ends the episode and still bootstraps ----------------------


def test_env_truncation_ends_the_episode_on_the_step_route():
    # the env truncates after 2 steps and goal is 3 steps away: 50 episodes of 2 steps, none accepted
    t = Trainer.create(Belt(4, {3: ("goal",)}, limit=2), "F goal", config=TrainConfig(steps=100, eval_interval=100))
    t.advance(100)
    assert (t.episodes, t.accepted_episodes) == (50, 0)
    assert t.visits.tolist() == [51, 50, 50, 0]


@pytest.mark.parametrize("limit, horizon", [(1, 1_000), (None, 1)], ids=["env-truncation", "horizon"])
def test_a_truncated_step_bootstraps_on_the_tabular_step_route(limit, horizon):
    # one-step episodes 0 -> 1: Q[0, a] = 0 + gamma * max Q[1] = 0.5 * q_init (0 if truncation were termination)
    cfg = TrainConfig(alpha=1.0, gamma=0.5, q_init=1.0, horizon=horizon, steps=10, eval_interval=10)
    t = Trainer.create(Belt(3, {2: ("goal",)}, limit=limit), "F goal", config=cfg)
    t.advance(10)
    u0 = int(t.bank.task_start[0])
    assert t.episodes == 10 and t.bank.q_cells[0, u0, 0] == 0.5


def test_the_deep_replay_buffer_marks_env_truncation_as_not_terminated():
    # the env truncates every step and never terminates: no stored transition is terminal
    cfg = DeepConfig(hidden=(8,), learning_starts=10**6, steps=20, eval_interval=20, horizon=1_000)
    t = Trainer.create(Belt(3, {2: ("goal",)}, limit=1), "F goal", config=cfg)
    t.advance(20)
    buffer = t.learner.buffer
    assert t.episodes == 20 and buffer.size == 20
    assert not buffer.terminated[: buffer.size].any()


# ---- bug 5: growing the tables keeps learned values; new rows and states start at q_init ------------


def test_a_state_added_mid_run_keeps_learned_values_and_starts_at_q_init(monkeypatch):
    # belt 0 -> 1 -> 2 (a) -> 3 (c); "F c" is added on seeing a, at step 2 (alpha 1, gamma 0.5, q_init 1)
    monkeypatch.setattr(stepping, "MAX_PRECOMPUTED", 0)
    cfg = TrainConfig(alpha=1.0, gamma=0.5, q_init=1.0, steps=3, eval_interval=3)
    belt = Belt(4, {3: ("c",)})
    t = Trainer.create(belt, "F(a & F c)", config=cfg)
    belt.labels[2] = ("a",)          # after the step-0 evaluation (on copies of the env): a is new to training
    assert t.bank.num_states == 1
    t.advance(3)
    bank = t.bank
    u0 = int(bank.task_start[0])
    u1 = int(bank.delta[u0, bank.column(frozenset({"a"}))])
    assert bank.num_states == 2 and t.accepted_episodes == 1
    assert bank.q_cells[:, u0, 0].tolist() == [0.5, 0.5, 0.5, 1.0]   # learned before the growth, kept
    assert bank.q_cells[:, u1, 0].tolist() == [1.0, 0.5, 1.0, 1.0]   # born at q_init, then updated


def test_rows_added_mid_run_keep_learned_values_and_start_at_q_init():
    # 70 array observations (rows first seen; the tables grow past 64): one pass 0 -> 69 (goal)
    cfg = TrainConfig(alpha=1.0, gamma=0.5, q_init=1.0, steps=69, eval_interval=69)
    t = Trainer.create(Belt(70, {69: ("goal",)}, obs="array"), "F goal", config=cfg)
    t.advance(69)
    q = t.bank.q_cells[:, int(t.bank.task_start[0]), 0]
    assert t.accepted_episodes == 1 and len(q) > 70
    assert np.all(q[:68] == 0.5) and q[68] == 1.0 and np.all(q[69:] == 1.0)


# ---- bug 6: a task exactly `horizon` steps away is reachable --------------------------------------


def test_a_task_exactly_horizon_steps_away_has_its_optimum():
    # goal 3 steps from the start: value gamma ** 2 with horizon 3, none with horizon 2
    dist = np.array([[3, 2, 1]])
    ts = np.array([0], dtype=np.int32)
    assert task_optimum(dist, ts, start=0, gamma=0.5, horizon=3).value.tolist() == [0.25]
    assert task_optimum(dist, ts, start=0, gamma=0.5, horizon=2).value.tolist() == [0.0]
    t = Trainer.create(line_world(4), "F goal", config=TrainConfig(gamma=0.5, horizon=3))
    assert t.optimum.steps.tolist() == [3] and t.optimum.value.tolist() == [0.25]


# ---- bug 7: a checkpoint belongs to its start cell ----------------------------------------------


def test_resume_refuses_a_world_with_another_start(tmp_path):
    # same dynamics and labels, start moved from 0 to 1: the array-route checkpoint is refused
    path = tmp_path / "run.ckpt"
    w = line_world(4)
    train(w, "F goal", config=TrainConfig(steps=50, eval_interval=50), checkpoint_path=path)
    moved = ArrayWorld(w.next_cell, w.label_id, w.letters, start=1)
    with pytest.raises(CheckpointError, match="expected the environment the checkpoint was made in"):
        resume(moved, path, steps=100)
    assert resume(line_world(4), path, steps=100).steps == 100


# ---- bug 8: a resumed step-route run resets the env with a seed of its own ----------------------------


def test_a_resumed_step_run_resets_with_a_seed_from_the_run_seed_and_its_episodes(tmp_path):
    # the first reset after a resume is seeded by Generator([seed, episodes]), not by the run's seed
    path = tmp_path / "run.ckpt"
    t = Trainer.create(Belt(4, {3: ("goal",)}, actions=2), "F goal", config=TrainConfig(horizon=5), seed=7)
    t.advance(40)
    t.save(path)
    fresh = Belt(4, {3: ("goal",)}, actions=2)
    again = Trainer.load(fresh, path)
    assert again.route == "step" and again.episodes == t.episodes + 1
    assert fresh.seeds == [int(np.random.default_rng([7, t.episodes]).integers(2**31))]
