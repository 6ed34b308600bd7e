"""A reference BFS over a world's cells x a reward machine's states, for the peers' worlds' tests.

Independent of the learner's compiled optima (``ltlaux.learning.optimum``): the tests
of ``ltlaux.envs.office_tasks`` and ``ltlaux.envs.craft_tasks`` compare the two.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np


def product_bfs(w: Any, rm: Any) -> int:
    """Fewest steps from the start to a rewarded transition, over cells x automaton states
    (the automaton reads the start cell's label first: the trace starts with it); -1 if none."""
    delta, reward, done = rm.tables(w.letters)
    label = np.asarray(w.label_id)
    q0 = int(delta[rm.initial, label[w.start]])
    assert not done[rm.initial, label[w.start]]
    seen = {(int(w.start), q0)}
    queue = deque([(int(w.start), q0, 0)])
    while queue:
        s, q, d = queue.popleft()
        for a in range(w.next_cell.shape[1]):
            t = int(w.next_cell[s, a])
            ell = int(label[t])
            if reward[q, ell] > 0:
                return d + 1
            if done[q, ell]:
                continue
            nxt = (t, int(delta[q, ell]))
            if nxt not in seen:
                seen.add(nxt)
                queue.append((*nxt, d + 1))
    return -1
