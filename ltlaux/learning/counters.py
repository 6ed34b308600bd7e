"""The run's counters, one ``int64`` vector: where the agent is and how far the run has come.

Both learners and both routes read and write the same vector (it is part of every
checkpoint); the compiled tabular kernels index it with these constants.

>>> state = new_state(7, 0)
>>> state.tolist(), int(state[S_CELL])
([7, 0, 0, 0, 0, 0], 7)
"""

from __future__ import annotations

import numpy as np

__all__ = ["S_ACCEPTED", "S_CELL", "S_EPISODE", "S_EP_STEP", "S_STEPS", "S_UB", "STATE_SIZE", "new_state"]

#: Indices into the counter vector.
S_CELL = 0        # the agent's current cell (observation row)
S_UB = 1          # bank state of the current episode's behaviour task
S_EP_STEP = 2     # steps taken in the current episode
S_EPISODE = 3     # index of the current episode (= episodes finished so far)
S_ACCEPTED = 4    # finished episodes whose behaviour task was satisfied
S_STEPS = 5       # environment steps taken in the whole run
STATE_SIZE = 6


def new_state(start: int, start_state: int) -> np.ndarray:
    """The counters at the first reset: at row ``start``, the behaviour's task in ``start_state``.

    >>> new_state(3, 1).tolist()
    [3, 1, 0, 0, 0, 0]
    """
    state = np.zeros(STATE_SIZE, dtype=np.int64)
    state[S_CELL] = start
    state[S_UB] = start_state
    return state
