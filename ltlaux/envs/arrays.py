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

__all__ = ["ArrayWorld"]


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
