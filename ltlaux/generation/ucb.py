"""The paper's equation (5): cosine similarity plus an upper-confidence bonus, per slot.

    score(obj) = sim(e_i, e_obj) + c * sqrt(log N_t / N_t^obj)

Objects never chosen for a slot come first (an infinite bonus), most similar first; exact
ties are broken by a seeded ``numpy.random.Generator``. :func:`first_new` walks the
injective choices of several slots in ranking order (the generator's distinctness rule,
:mod:`ltlaux.generation.generate`).

>>> import numpy as np
>>> ucb_ranking(np.array([0.9, 0.5, 0.2]), np.array([1, 1, 0]), 2, DEFAULT_C, np.random.default_rng(0)).tolist()
[2, 0, 1]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from ltlaux.errors import ConfigError

__all__ = ["DEFAULT_C", "first_new", "ucb_choice", "ucb_ranking", "ucb_scores"]

DEFAULT_C = 0.25
"""Default exploration weight ``c`` of eq. (5); cosine similarities lie in [-1, 1]."""

_TIE = 1e-12


def ucb_scores(similarities: np.ndarray, counts: np.ndarray, total: int, c: float) -> np.ndarray:
    """``sim + c * sqrt(log total / count)`` per object, ``inf`` where ``count == 0``.

    >>> ucb_scores(np.array([0.9, 0.5, 0.2]), np.array([3, 1, 0]), 4, 0.5).round(4).tolist()
    [1.2399, 1.0887, inf]
    """
    sims = np.asarray(similarities, dtype=np.float64)
    counts = np.asarray(counts, dtype=np.float64)
    if total < 1:
        raise ConfigError(f"expected a total number of selections >= 1, got {total}")
    with np.errstate(divide="ignore"):
        bonus = c * np.sqrt(math.log(total) / np.where(counts > 0, counts, 1.0))
    return np.where(counts > 0, sims + bonus, np.inf)


def ucb_ranking(
    similarities: np.ndarray,
    counts: np.ndarray,
    total: int,
    c: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Indices of the objects from best to worst by eq. (5): unseen first (most similar first).

    Seen objects are ordered by :func:`ucb_scores`; exact ties (up to 1e-12) are put in
    an order drawn from ``rng``.

    >>> rng = np.random.default_rng(0)
    >>> ucb_ranking(np.array([0.9, 0.5, 0.2, 0.3]), np.array([3, 1, 0, 0]), 4, 0.5, rng).tolist()
    [3, 2, 0, 1]
    """
    sims = np.asarray(similarities, dtype=np.float64)
    counts = np.asarray(counts)
    unseen = counts == 0
    if unseen.all():
        values = sims
    else:
        values = np.where(unseen, sims, ucb_scores(sims, np.where(unseen, 1, counts), total, c))
    values = np.round(values / _TIE) * _TIE
    tiebreak = rng.permutation(len(sims))
    return np.lexsort((tiebreak, -values, ~unseen))


def ucb_choice(
    similarities: np.ndarray,
    counts: np.ndarray,
    total: int,
    c: float,
    rng: np.random.Generator,
    allowed: np.ndarray | None = None,
) -> int | None:
    """Index of the eq. (5) choice among ``allowed`` objects, or ``None`` if none is allowed.

    >>> rng = np.random.default_rng(0)
    >>> ucb_choice(np.array([0.9, 0.5, 0.2]), np.array([3, 1, 0]), 4, 0.5, rng)
    2
    >>> ucb_choice(np.array([0.9, 0.5, 0.2]), np.array([3, 1, 1]), 5, 0.5, rng)
    0
    """
    ok = np.ones(len(similarities), dtype=bool) if allowed is None else np.asarray(allowed, dtype=bool)
    for i in ucb_ranking(similarities, counts, total, c, rng):
        if ok[i]:
            return int(i)
    return None


def first_new(
    rankings: Sequence[Sequence[int]], leaf: Callable[[tuple[int, ...]], bool]
) -> tuple[int, ...] | None:
    """Depth-first search over injective choices in ranking order; the first accepted leaf.

    ``rankings[i]`` is slot ``i``'s candidates from best to worst; a choice is injective
    (no candidate twice) and ``leaf`` says whether a full choice is acceptable.

    >>> first_new([[0, 1], [0, 1]], lambda choice: True)
    (0, 1)
    >>> first_new([[0, 1], [0, 1]], lambda choice: choice != (0, 1))
    (1, 0)
    >>> first_new([[0], [0]], lambda choice: True) is None
    True
    """
    chosen: list[int] = []
    used: set[int] = set()

    def rec(i: int) -> tuple[int, ...] | None:
        if i == len(rankings):
            return tuple(chosen) if leaf(tuple(chosen)) else None
        for j in rankings[i]:
            if j in used:
                continue
            used.add(j)
            chosen.append(j)
            found = rec(i + 1)
            if found is not None:
                return found
            chosen.pop()
            used.discard(j)
        return None

    return rec(0)
