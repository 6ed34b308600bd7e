"""What a greedy evaluation of every task gives, whichever learner and route made it.

The learning curves sample, at step 0, every ``eval_interval`` steps and at the end, a
greedy rollout of every task from the start: :class:`Evaluation`. Normalised returns
divide by the exact optimum where one is known (:mod:`ltlaux.learning.optimum`), and are
``nan`` elsewhere (:func:`normalised`).

>>> from ltlaux.learning.optimum import Optimum
>>> normalised(np.array([0.5, 0.2]), Optimum(np.array([2, -1]), np.array([0.5, 0.0]))).tolist()
[1.0, nan]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlaux._moved import getattr_for
from ltlaux.learning.optimum import Optimum

__all__ = ["Evaluation", "normalised"]


@dataclass(frozen=True)
class Evaluation:
    """Greedy rollouts of every task: success within the horizon, discounted return,
    return normalised by the optimum (``nan`` without optimum) and steps taken.

    >>> e = Evaluation(np.array([True]), np.array([0.5]), np.array([1.0]), np.array([2]))
    >>> e.success.tolist(), e.lengths.tolist()
    ([True], [2])
    """

    success: np.ndarray
    returns: np.ndarray
    normalised: np.ndarray
    lengths: np.ndarray


def normalised(returns: np.ndarray, optimum: Optimum) -> np.ndarray:
    """``returns`` divided by the optimum's value where it is positive, ``nan`` elsewhere.

    >>> normalised(np.array([0.25]), Optimum(np.array([3]), np.array([0.5]))).tolist()
    [0.5]
    """
    value = np.asarray(optimum.value, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(value > 0, np.asarray(returns, dtype=np.float64) / np.where(value > 0, value, 1.0), np.nan)


#: The optimum, the compiled rollouts and the deprecated ``evaluate`` lived here (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)
