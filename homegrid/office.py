"""reward_machines' Office world as a homegrid environment (``OfficeWorld-v0``).

The Office world of Toro Icarte et al. (ICML 2018; "Reward Machines", JAIR 2022): a
12 x 9 grid of 3 x 3-cell rooms, walls *between* cells with doorways, and the
propositions ``a``, ``b``, ``c``, ``d`` (four rooms), ``e`` (mail), ``f`` (coffee, two
cells), ``g`` (the office) and ``n`` (plants, six cells). Its dynamics are reproduced
exactly: the same moves are blocked, the same cells are labelled, the agent starts at
the same cell, and actions keep their numbers (``0`` up, ``1`` right, ``2`` down,
``3`` left). Only the coordinates differ: homegrid's ``y`` is the row counted from the
top, reward_machines' ``y`` counts up from the bottom (its "up" adds 1 to ``y``), so
``rm_y == 8 - y``; :func:`to_rm_xy` and :func:`from_rm_xy` convert. Episodes are
truncated after 1,000 steps, as reward_machines' ``Office-v0``.

This module knows nothing of formulas: the four tasks are in ``ltlaux.envs.office_tasks``.

>>> env = OfficeWorldEnv()
>>> obs, info = env.reset(seed=0)
>>> to_rm_xy(obs), info["propositions"]
((2, 1), ())
>>> [to_rm_xy(env.step(a)[0]) for a in (3, 3, 3)]       # left, left, then the outer wall
[(1, 1), (0, 1), (0, 1)]
>>> env.unwrapped.world.label(from_rm_xy(7, 4))
frozenset({'e'})
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

from homegrid.env import HomeGridEnv

WIDTH, HEIGHT = 12, 9
#: reward_machines' start cell, in its (x, y-up) coordinates.
RM_START = (2, 1)
#: Episode length of reward_machines' ``Office-v0``.
MAX_EPISODE_STEPS = 1000
#: What each proposition is, in reward_machines' words.
PROPOSITIONS = {"a": "room a", "b": "room b", "c": "room c", "d": "room d", "e": "mail",
                "f": "coffee", "g": "office", "n": "plant"}


def office_map_path() -> Path:
    """Path of the Office world's map, ``homegrid/data/office.txt``.

    >>> office_map_path().name
    'office.txt'
    """
    return Path(str(resources.files("homegrid") / "data" / "office.txt"))


def office_objects_path() -> Path:
    """Path of its objects file (walls between cells, the eight propositions).

    >>> office_objects_path().name
    'office_objects.toml'
    """
    return Path(str(resources.files("homegrid") / "data" / "office_objects.toml"))


def to_rm_xy(cell: int) -> tuple[int, int]:
    """reward_machines' ``(x, y)`` (y up) of a homegrid cell index of the Office world.

    >>> to_rm_xy(7 * 12 + 2)
    (2, 1)
    """
    x, y = int(cell) % WIDTH, int(cell) // WIDTH
    return (x, HEIGHT - 1 - y)


def from_rm_xy(x: int, y: int) -> int:
    """The homegrid cell index of reward_machines' ``(x, y)`` (y up).

    >>> from_rm_xy(2, 1)
    86
    """
    return (HEIGHT - 1 - int(y)) * WIDTH + int(x)


class OfficeWorldEnv(HomeGridEnv):
    """The Office world: a :class:`~homegrid.env.HomeGridEnv` of the office map.

    Keyword arguments are those of :class:`~homegrid.env.HomeGridEnv` (``observation``,
    ``render_mode``, ``cell_pixels``, ``max_episode_steps``, default 1,000).

    >>> env = OfficeWorldEnv(observation="xy")
    >>> env.reset(seed=0)[0].tolist()                     # homegrid's (x, y): y from the top
    [2, 7]
    """

    def __init__(self, *, max_episode_steps: int | None = MAX_EPISODE_STEPS, **kwargs: Any) -> None:
        kwargs.pop("map_path", None)
        kwargs.pop("objects_path", None)
        super().__init__(office_map_path(), office_objects_path(), max_episode_steps=max_episode_steps, **kwargs)


__all__ = ["OfficeWorldEnv", "office_map_path", "office_objects_path", "to_rm_xy", "from_rm_xy",
           "RM_START", "MAX_EPISODE_STEPS", "PROPOSITIONS", "WIDTH", "HEIGHT"]
