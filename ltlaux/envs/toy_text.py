"""Labellers for Gymnasium's toy-text worlds, with places to visit beside their goals and hazards.

These are the labellers the project measures on (``docs/claims.md``); they were written
once, before anything was measured with them, and are not tuned to any result.

- :func:`frozen_lake_places`: FrozenLake-v1 (4x4): ``hole`` (H) and ``goal`` (G), both
  ending the episode, ``corner`` (the top-right cell, 3) and ``mid`` (cell 10, row 2
  column 2), two safe cells to visit;
- :func:`cliff_walking_places`: CliffWalking-v1: ``goal`` (cell 47, ends the episode),
  ``waypoint`` (cell 18, row 1 column 6), ``top`` (any cell of row 0) and ``fall`` (the
  step that walked off the cliff: reward -100, back to the start), read from the step's
  reward (a labeller of the four-parameter form, :mod:`ltlaux.envs.labelling`);
- :func:`taxi_places`: Taxi-v4: ``at_red``, ``at_green``, ``at_yellow``, ``at_blue`` (the taxi
  on a landmark), ``carrying`` (the passenger in the taxi) and ``delivered`` (the step that
  dropped the passenger at the destination: reward 20, the episode ends). Taxi's resets
  start anywhere, so the start label varies from episode to episode.

>>> sorted(frozen_lake_places(3, {})), sorted(frozen_lake_places(5, {}))
(['corner'], ['hole'])
>>> sorted(cliff_walking_places(36, {}, -100.0, False)), sorted(cliff_walking_places(5, {}, -1.0, False))
(['fall'], ['top'])
>>> sorted(taxi_places(0, {}, -1.0, False))          # taxi at (0, 0), passenger at red, destination red
['at_red']
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["cliff_walking_places", "frozen_lake_places", "taxi_places"]

_LAKE = "SFFFFHFHFFFHHFFG"
_LAKE_NAMES = {"H": "hole", "G": "goal"}


def frozen_lake_places(obs: Any, info: Mapping[str, Any]) -> frozenset[str]:
    """FrozenLake-v1's default map: ``hole``, ``goal``, ``corner`` (cell 3), ``mid`` (cell 10).

    >>> [sorted(frozen_lake_places(s, {})) for s in (0, 10, 15)]
    [[], ['mid'], ['goal']]
    """
    s = int(obs)
    out = {_LAKE_NAMES[_LAKE[s]]} if _LAKE[s] in _LAKE_NAMES else set()
    if s == 3:
        out.add("corner")
    if s == 10:
        out.add("mid")
    return frozenset(out)


def cliff_walking_places(obs: Any, info: Mapping[str, Any], reward: float, terminated: bool) -> frozenset[str]:
    """CliffWalking-v1 (4 x 12): ``goal`` (47), ``waypoint`` (18), ``top`` (row 0), ``fall`` (reward -100).

    >>> sorted(cliff_walking_places(47, {}, -1.0, True)), sorted(cliff_walking_places(18, {}, -1.0, False))
    (['goal'], ['waypoint'])
    """
    s = int(obs)
    out = set()
    if s == 47:
        out.add("goal")
    if s == 18:
        out.add("waypoint")
    if s < 12:
        out.add("top")
    if reward <= -100:
        out.add("fall")
    return frozenset(out)


_TAXI_LANDMARKS = ((0, 0, "at_red"), (0, 4, "at_green"), (4, 0, "at_yellow"), (4, 3, "at_blue"))


def taxi_places(obs: Any, info: Mapping[str, Any], reward: float, terminated: bool) -> frozenset[str]:
    """Taxi-v4: the taxi's landmark, ``carrying``, ``delivered`` (decoded from the state number).

    The state is ``((row * 5 + column) * 5 + passenger) * 4 + destination``, passenger 4
    meaning in the taxi (Gymnasium's encoding).

    >>> state = ((4 * 5 + 3) * 5 + 4) * 4 + 0          # at blue, carrying, destination red
    >>> sorted(taxi_places(state, {}, -1.0, False)), sorted(taxi_places(0, {}, 20.0, True))
    (['at_blue', 'carrying'], ['at_red', 'delivered'])
    """
    s = int(obs)
    s, _destination = divmod(s, 4)
    s, passenger = divmod(s, 5)
    row, column = divmod(s, 5)
    out = {name for r, c, name in _TAXI_LANDMARKS if (r, c) == (row, column)}
    if passenger == 4:
        out.add("carrying")
    if terminated and reward >= 20:
        out.add("delivered")
    return frozenset(out)
