"""A small Gymnasium env with no object catalogue, for ``experiment paper --env``: two rooms and a door.

::

    #########
    #a..#..c#
    #...+...#
    #b..#..d#
    #########

The agent starts in the middle of the left room. Objects ``a`` and ``b`` are in the left
room, ``c`` and ``d`` in the right one; the observation is the cell index and ``info``
carries nothing: :func:`label` is the labelling function
(``--labeller tests.ltlaux.experiments.rooms:label``). Importing the module registers
``Rooms-v0``, so ``gymnasium.make("tests.ltlaux.experiments.rooms:Rooms-v0")`` works in any
process.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium import spaces

LAYOUT = (
    "#########",
    "#a..#..c#",
    "#...+...#",
    "#b..#..d#",
    "#########",
)
MOVES = ((0, -1), (1, 0), (0, 1), (-1, 0))      # up, right, down, left

CELLS = tuple((x, y) for y, row in enumerate(LAYOUT) for x, ch in enumerate(row) if ch != "#")
INDEX = {xy: i for i, xy in enumerate(CELLS)}
START = INDEX[(2, 2)]
LABELS = tuple(frozenset({LAYOUT[y][x]}) if LAYOUT[y][x] in "abcd" else frozenset() for x, y in CELLS)


def info_copy(obs: Any, info: Any) -> frozenset[str]:
    """``info["propositions"]`` read by a function of the user's (the learner cannot tell it
    gives the env's own labels, so it treats the optima as unknown)."""
    return frozenset(info.get("propositions", ()))


def label(obs: Any, info: Any) -> frozenset[str]:
    """The object on cell ``obs``, if any."""
    return LABELS[int(obs)]


class Rooms(gym.Env):
    """Two 3x3 rooms joined by a door; deterministic moves, walls block."""

    metadata = {"render_modes": []}

    def __init__(self) -> None:
        self.observation_space = spaces.Discrete(len(CELLS))
        self.action_space = spaces.Discrete(4)
        self.cell = START

    def reset(self, *, seed: int | None = None, options: Any = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self.cell = START
        return self.cell, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        x, y = CELLS[self.cell]
        dx, dy = MOVES[int(action)]
        self.cell = INDEX.get((x + dx, y + dy), self.cell)
        return self.cell, 0.0, False, False, {}


if "Rooms-v0" not in gym.registry:
    gym.register(id="Rooms-v0", entry_point=Rooms, max_episode_steps=200)
