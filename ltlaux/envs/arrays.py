"""A world given directly as arrays: the dynamics ``next_cell[s, a]``, the labels
``label_id[s]`` into ``letters``, and a start cell.

This is the shape of :class:`homegrid.World` that the learner's array route reads
(:class:`ltlaux.learning.sources.WorldLike`); an :class:`ArrayWorld` lets a user or a test
hand the learner such a world with no Gymnasium env around it.

>>> import numpy as np
>>> w = ArrayWorld(np.array([[0, 1], [0, 1]], dtype=np.int32), np.array([0, 1], dtype=np.int32),
...                (frozenset(), frozenset({"goal"})), start=0)
>>> w.num_cells, w.num_actions
(2, 2)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ArrayEnv", "ArrayWorld"]


@dataclass(frozen=True)
class ArrayWorld:
    """A world given directly as arrays (the shape of :class:`homegrid.World` the learner reads).

    ``next_cell[s, a]`` is the successor cell, ``label_id[s]`` indexes ``letters``.

    >>> import numpy as np
    >>> two = ArrayWorld(np.array([[0, 1], [0, 1]], dtype=np.int32), np.array([0, 1], dtype=np.int32),
    ...                  (frozenset(), frozenset({"goal"})), start=0)
    >>> two.num_cells, two.num_actions, two.letters[two.label_id[1]]
    (2, 2, frozenset({'goal'}))
    """

    next_cell: np.ndarray
    label_id: np.ndarray
    letters: tuple[frozenset[str], ...]
    start: int

    @property
    def num_cells(self) -> int:
        """Number of cells."""
        return int(self.next_cell.shape[0])

    @property
    def num_actions(self) -> int:
        """Number of actions."""
        return int(self.next_cell.shape[1])


class ArrayEnv:
    """A world of exact arrays as a Gymnasium-style env: the observation is the cell index.

    ``reset`` puts the agent on ``world.start``; ``step(a)`` moves it to
    ``next_cell[s, a]``; ``info["propositions"]`` is the new cell's letter (sorted
    names). The env never terminates or truncates; ``env.unwrapped.world`` is the world,
    so the learner knows its exact dynamics (and optima).

    >>> import numpy as np
    >>> w = ArrayWorld(np.array([[0, 1], [0, 1]], dtype=np.int32), np.array([0, 1], dtype=np.int32),
    ...                (frozenset(), frozenset({"goal"})), start=0)
    >>> env = ArrayEnv(w)
    >>> env.reset(seed=0), env.step(1)
    ((0, {'propositions': ()}), (1, 0.0, False, False, {'propositions': ('goal',)}))
    >>> env.observation_space, env.action_space
    (Discrete(2), Discrete(2))
    """

    metadata: dict[str, object] = {"render_modes": []}
    spec = None

    def __init__(self, world: ArrayWorld) -> None:
        from gymnasium import spaces

        self.world = world
        self._next = np.asarray(world.next_cell)
        self._labels = tuple(tuple(sorted(world.letters[int(i)])) for i in np.asarray(world.label_id))
        self.observation_space = spaces.Discrete(int(self._next.shape[0]))
        self.action_space = spaces.Discrete(int(self._next.shape[1]))
        self.cell = int(world.start)

    @property
    def unwrapped(self) -> ArrayEnv:
        """The env itself (it wraps nothing)."""
        return self

    def reset(self, *, seed: int | None = None, options: dict[str, object] | None = None) -> tuple[int, dict[str, object]]:
        """Back to the start cell (deterministic: ``seed`` changes nothing)."""
        self.cell = int(self.world.start)
        return self.cell, {"propositions": self._labels[self.cell]}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, object]]:
        """Move along ``next_cell``; reward 0 (tasks bring their own)."""
        self.cell = int(self._next[self.cell, int(action)])
        return self.cell, 0.0, False, False, {"propositions": self._labels[self.cell]}
