"""World sources: where the learner's experience comes from.

Two routes lead from an environment to the learner:

- **exact arrays** (:class:`WorldLike`): the dynamics as ``next_cell[s, a]``, the
  labelling as ``label_id[s]`` into ``letters``, and a ``start`` cell. HomeGrid's
  ``World`` and :class:`ArrayWorld` are such worlds; the whole run happens in compiled
  code, and optima are exact (breadth-first search over cell x automaton state);
- **step-based** (:mod:`ltlaux.learning.stepping`): any Gymnasium env with ``Discrete``
  actions, driven through its own ``reset``/``step`` and a labeller.

:func:`exact_world` decides which: it returns the arrays only when they are the env's
dynamics, i.e. when every wrapper between ``env`` and ``env.unwrapped`` is one of
Gymnasium's bookkeeping wrappers (``TimeLimit``, ``OrderEnforcing``,
``PassiveEnvChecker``). Any other wrapper may change what ``step`` does, so the env is
then used through ``step``; the unwrapped arrays are never silently used instead.

>>> from ltlaux.envs.arrays import ArrayWorld
>>> w = ArrayWorld(np.array([[0, 1], [0, 1]], dtype=np.int32), np.array([0, 1], dtype=np.int32),
...                (frozenset(), frozenset({"goal"})), start=0)
>>> isinstance(w, WorldLike), world_of(w) is w, exact_world(w) is w
(True, True, True)
"""

from __future__ import annotations

import hashlib
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ltlaux._moved import getattr_for
from ltlaux.errors import ConfigError

__all__ = [
    "BOOKKEEPING_WRAPPERS",
    "WorldLike",
    "dynamics_fingerprint",
    "exact_world",
    "time_limit",
    "world_fingerprint",
    "world_of",
    "wrappers_of",
]

#: Gymnasium wrappers that do not change an env's dynamics (the array route may run past them;
#: a ``TimeLimit`` caps the episodes of both routes and is reported as
#: :attr:`ltlaux.learning.TrainingRun.time_limit`).
BOOKKEEPING_WRAPPERS: tuple[str, ...] = ("TimeLimit", "OrderEnforcing", "PassiveEnvChecker")


@runtime_checkable
class WorldLike(Protocol):
    """Dynamics as exact arrays, what the array route of the learner reads.

    - ``next_cell``: ``int (S, A)``, the successor of cell ``s`` under action ``a``;
    - ``label_id``: ``int (S,)``, the index in ``letters`` of each cell's label;
    - ``letters``: the distinct letters (frozensets of propositions);
    - ``start``: the start cell.

    ``homegrid.World`` is one:

    >>> import homegrid
    >>> isinstance(homegrid.make().unwrapped.world, WorldLike)
    True
    """

    next_cell: Any
    label_id: Any
    letters: Any
    start: Any


def _has_arrays(candidate: Any) -> bool:
    return all(hasattr(candidate, name) for name in ("next_cell", "label_id", "letters", "start"))


def wrappers_of(env: Any) -> tuple[str, ...]:
    """The class names of the wrappers between ``env`` and its unwrapped env, outermost first.

    >>> import homegrid
    >>> wrappers_of(homegrid.make())
    ('TimeLimit', 'OrderEnforcing', 'PassiveEnvChecker')
    >>> wrappers_of(homegrid.make().unwrapped)
    ()
    """
    names = []
    current = env
    while hasattr(current, "env") and current is not getattr(current, "unwrapped", current):
        names.append(type(current).__name__)
        current = current.env
    return tuple(names)


def time_limit(env: Any) -> int | None:
    """``max_episode_steps`` of the outermost ``TimeLimit`` wrapper of ``env`` (``None`` without).

    >>> import homegrid
    >>> time_limit(homegrid.make()), time_limit(homegrid.make(max_episode_steps=None))
    (500, None)
    """
    current = env
    while hasattr(current, "env") and current is not getattr(current, "unwrapped", current):
        if type(current).__name__ == "TimeLimit":
            limit = getattr(current, "_max_episode_steps", None)
            return None if limit is None else int(limit)
        current = current.env
    return None


def exact_world(env: Any) -> Any | None:
    """The exact arrays of ``env`` if they are its dynamics, else ``None`` (use ``step``).

    ``env`` itself if it has the arrays (a :class:`WorldLike`); ``env.unwrapped.world``
    if every wrapper on the way is in :data:`BOOKKEEPING_WRAPPERS`; otherwise ``None``.

    >>> import gymnasium, homegrid
    >>> env = homegrid.make()
    >>> exact_world(env) is env.unwrapped.world
    True
    >>> class Mirror(gymnasium.ActionWrapper):
    ...     def action(self, a): return {1: 3, 3: 1}.get(a, a)
    >>> exact_world(Mirror(homegrid.make())) is None
    True
    >>> exact_world(gymnasium.make("FrozenLake-v1")) is None
    True
    """
    if _has_arrays(env):
        return env
    base = getattr(env, "unwrapped", env)
    world = getattr(base, "world", None)
    if world is None or not _has_arrays(world):
        return None
    if any(name not in BOOKKEEPING_WRAPPERS for name in wrappers_of(env)):
        return None
    return world


def world_of(env: Any) -> Any:
    """The exact arrays of an environment (see :func:`exact_world`), or a ``ConfigError``.

    >>> from ltlaux.envs.examples import line_world
    >>> world_of(line_world(3)).num_cells
    3
    >>> world_of(object())
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected an environment with exact arrays (next_cell, label_id, letters, start) and no dynamics-changing wrapper, got object
    """
    world = exact_world(env)
    if world is None:
        raise ConfigError(
            "expected an environment with exact arrays (next_cell, label_id, letters, start) and no "
            f"dynamics-changing wrapper, got {type(env).__name__}"
        )
    return world


def world_fingerprint(world: Any) -> str:
    """Digest of a world's dynamics, labels, letters and start (checkpoints must match it).

    >>> from ltlaux.envs.examples import line_world
    >>> world_fingerprint(line_world(3)) == world_fingerprint(line_world(3)) != world_fingerprint(line_world(4))
    True
    """
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(world.next_cell, dtype=np.int32).tobytes())
    h.update(np.ascontiguousarray(world.label_id, dtype=np.int32).tobytes())
    h.update(str(int(world.start)).encode())
    h.update(repr([sorted(l) for l in world.letters]).encode())
    return h.hexdigest()


def dynamics_fingerprint(world: Any) -> str:
    """Digest of what Q values depend on: successors and each cell's label (not the start).

    >>> from ltlaux.envs.examples import line_world
    >>> dynamics_fingerprint(line_world(3)) == dynamics_fingerprint(line_world(3))
    True
    """
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(world.next_cell, dtype=np.int32).tobytes())
    h.update(repr([sorted(world.letters[int(i)]) for i in np.asarray(world.label_id)]).encode())
    return h.hexdigest()


#: ``ArrayWorld`` lived here (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)
