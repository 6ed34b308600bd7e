"""Test scaffolding for the learner: a hand-written DFA (no Spot) and the example world.

``LineTask`` is a fake automaton of ``F goal`` that bypasses Spot: it exercises the
learner's ``DfaLike`` path with an object that is not an ``automata.DFA``.
"""

from __future__ import annotations

import numpy as np

from ltlaux.envs.examples import line_world
from ltlaux.envs.arrays import ArrayWorld

__all__ = ["ArrayWorld", "LineEnv", "LineTask", "TwoRewardMachine", "line_world"]


class LineTask:
    """A hand-written DFA of ``F goal``: state 0 waits, state 1 accepts.

    >>> LineTask().table([frozenset(), frozenset({"goal"})]).tolist()
    [[0, 1], [1, 1]]
    """

    initial = 0
    accepting = np.array([False, True])
    dead = np.array([False, False])
    propositions = ("goal",)

    def table(self, letters: object) -> np.ndarray:
        """The transition table over ``letters``."""
        letters = list(letters)  # type: ignore[call-overload]
        return np.array([[1 if "goal" in l else 0 for l in letters], [1] * len(letters)], dtype=np.int32)

    def residual_key(self, q: int) -> str:
        """Residual key of state ``q``."""
        return ["F goal", "1"][q]

    def residual(self, q: int) -> str:
        """Residual formula of state ``q``."""
        return self.residual_key(q)

    def __str__(self) -> str:
        return "F goal"


class LineEnv:
    """``line_world(n)`` as a Gymnasium env (Discrete observations and actions): the step
    route's counterpart of the array world. ``tuple_obs`` gives ``(cell,)`` observations
    (hashable, not ``Discrete``)."""

    def __new__(cls, n: int = 4, tuple_obs: bool = False):  # noqa: D102 - a factory
        import gymnasium
        from gymnasium import spaces

        world = line_world(n)

        class _LineEnv(gymnasium.Env):
            metadata: dict = {"render_modes": []}

            def __init__(self) -> None:
                self.observation_space = (spaces.Tuple((spaces.Discrete(n),)) if tuple_obs else spaces.Discrete(n))
                self.action_space = spaces.Discrete(4)
                self.cell = 0

            def _obs(self):
                return (self.cell,) if tuple_obs else self.cell

            def _info(self):
                return {"propositions": tuple(world.letters[world.label_id[self.cell]])}

            def reset(self, *, seed=None, options=None):
                super().reset(seed=seed)
                self.cell = int(world.start)
                return self._obs(), self._info()

            def step(self, action):
                self.cell = int(world.next_cell[self.cell, int(action)])
                return self._obs(), 0.0, False, False, self._info()

        return _LineEnv()


class TwoRewardMachine:
    """A hand-written reward machine with per-transition rewards, over ``goal``:
    state 0 --goal / 2.0--> state 1 --goal / 1.0, done--> terminal 2; other letters loop with 0."""

    initial = 0
    num_states = 3
    terminal = np.array([False, False, True])
    propositions = ("goal",)

    def tables(self, letters):
        letters = [frozenset(l) for l in letters]
        g = np.array(["goal" in l for l in letters])
        delta = np.array([np.where(g, 1, 0), np.where(g, 2, 1), np.full(len(letters), 2)], dtype=np.int32)
        reward = np.array([np.where(g, 2.0, 0.0), np.where(g, 1.0, 0.0), np.zeros(len(letters))])
        done = np.array([np.zeros(len(letters), bool), g, np.ones(len(letters), bool)])
        return delta, reward, done

    def step(self, q, letter):
        delta, reward, done = self.tables([frozenset(letter)])
        return int(delta[q, 0]), float(reward[q, 0]), bool(done[q, 0])

    def state_key(self, q):
        return ("two-reward", q)

    def __str__(self) -> str:
        return "two-reward machine"


from ltlaux.envs.labelling import frozen_lake_labeller  # noqa: E402,F401  (the CLI tests name it here)
