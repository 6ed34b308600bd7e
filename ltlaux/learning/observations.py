"""Observations to rows of the learner's tables, on the step route.

A ``Discrete`` observation is its own row (``obs - start``); any other hashable
observation, or an array, gets the next free row the first time it is seen (the tables
grow). A checkpoint keeps the index (:mod:`ltlaux.learning.step_checkpoint`).
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError

__all__ = ["ObservationIndex", "hashable"]


class ObservationIndex:
    """Observations to rows: ``obs - start`` of a ``Discrete`` space, else first seen.

    >>> index = ObservationIndex(offset=None)
    >>> index.add((0, 1)), index.add((2, 2)), index.add((0, 1)), index.get((5, 5)), len(index)
    (0, 1, 0, None, 2)
    >>> ObservationIndex(offset=0).get(7)
    7
    """

    def __init__(self, offset: int | None, size: int | None = None) -> None:
        self.offset = offset
        self.size = size
        self.table: dict[Hashable, int] = {}

    def get(self, obs: Any) -> int | None:
        """The row of ``obs``, or ``None`` if it was never seen."""
        if self.offset is not None:
            return int(obs) - self.offset
        return self.table.get(hashable(obs))

    def add(self, obs: Any) -> int:
        """The row of ``obs``, giving it the next free one if it is new."""
        if self.offset is not None:
            return int(obs) - self.offset
        key = hashable(obs)
        index = self.table.get(key)
        if index is None:
            index = self.table[key] = len(self.table)
        return index

    def __len__(self) -> int:
        return int(self.size) if self.offset is not None else len(self.table)


def hashable(obs: Any) -> Hashable:
    """A key for an observation: arrays by shape and bytes, dicts by sorted items.

    >>> hashable(np.array([1, 2])) == hashable(np.array([1, 2])), hashable({"b": 1, "a": (2,)})
    (True, (('a', (2,)), ('b', 1)))
    >>> hashable([1, 2])
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a hashable or array observation, got list
    """
    if isinstance(obs, np.ndarray):
        return (obs.shape, obs.tobytes())
    if isinstance(obs, dict):
        return tuple(sorted((k, hashable(v)) for k, v in obs.items()))
    try:
        hash(obs)
    except TypeError:
        raise ConfigError(f"expected a hashable or array observation, got {type(obs).__name__}") from None
    return obs
