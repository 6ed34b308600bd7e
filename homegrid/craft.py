"""reward_machines' Craft world as a homegrid environment (``CraftWorld-v0``).

The Craft world of Toro Icarte et al. (after Andreas et al.'s Minecraft-like domain):
a 41 x 41 grid with wall cells ``X`` and objects ``a``..``h`` on single cells, read
from one of reward_machines' map files (``envs/grids/maps/map_N.txt``). Its maps are
not shipped here: give the path of one (``map_path=``). The file is converted, never
evaluated: ``X`` is a wall, a space is floor, ``A`` the start, a lowercase letter an
object whose proposition is that letter (so reward_machines' Craft RM files apply
unchanged, through :func:`automata.load_reward_machine`).

Coordinates: reward_machines indexes cells ``(i, j)`` = (row, column) from the top
left, and "up" decreases ``i``: that is homegrid's ``(x, y) = (j, i)``, actions keep
their numbers (0 up, 1 right, 2 down, 3 left), a move into ``X`` stays put, and the
label of a cell is its letter. Episodes are truncated after 1,000 steps, as its
``Craft-M*-v0``.

>>> text = "XXXXX\\nXA aX\\nX  bX\\nXXXXX\\n"
>>> house = craft_house(text, source="tiny.txt")
>>> w = house.world
>>> w.xy(w.start), w.label(w.cell_index(3, 1)), house.catalogue.names
((1, 1), frozenset({'a'}), ('a', 'b'))
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from homegrid.env import HomeGridEnv
from homegrid.errors import MapError
from homegrid.house import House, load_map_text, read_text_file

#: Episode length of reward_machines' ``Craft-M*-v0``.
MAX_EPISODE_STEPS = 1000
_OBJECTS = "abcdefghijklmnopqrstuvwxyz"


def craft_map_text(text: str, source: str = "<craft map>") -> tuple[str, str]:
    """reward_machines' Craft map text as a homegrid map and objects file (``(map, objects)``).

    Blank lines are skipped, as reward_machines does; trailing spaces are floor.

    >>> m, o = craft_map_text("XXXX\\nXA X\\nX aX\\nXXXX\\n")
    >>> print(m, end="")
    ####
    #@.#
    #.a#
    ####
    >>> craft_map_text("XXXX\\nX?AX\\nXXXX\\n", source="m.txt")
    Traceback (most recent call last):
    ...
    homegrid.errors.MapError: expected a Craft map cell ('X', ' ', 'A' or a lowercase letter), got '?' at m.txt:2:2
    """
    rows: list[str] = []
    seen: list[str] = []
    width = 0
    numbered = [(n, line.rstrip("\r\n")) for n, line in enumerate(text.removeprefix("\ufeff").split("\n"), start=1)]
    numbered = [(n, line) for n, line in numbered if line.rstrip()]
    width = max((len(line) for _, line in numbered), default=0)
    for number, line in numbered:
        out = []
        for col, ch in enumerate(line.ljust(width), start=1):
            if ch == "X":
                out.append("#")
            elif ch == " ":
                out.append(".")
            elif ch == "A":
                out.append("@")
            elif ch in _OBJECTS:
                out.append(ch)
                if ch not in seen:
                    seen.append(ch)
            else:
                raise MapError(
                    f"expected a Craft map cell ('X', ' ', 'A' or a lowercase letter), got {ch!r} at {source}:{number}:{col}"
                )
        rows.append("".join(out))
    if not rows:
        raise MapError(f"expected a Craft map, got an empty file at {source}:1:1")
    objects = "".join(
        f"[[object]]\nname = {json.dumps(ch)}\nletter = {json.dumps(ch)}\nzone = \"craft\"\n"
        f"description = {json.dumps(f'Object {ch} of the Craft world.')}\n\n"
        for ch in sorted(seen)
    )
    return "\n".join(rows) + "\n", objects


def craft_house(text: str, source: str = "<craft map>") -> House:
    """The :class:`~homegrid.house.House` of a reward_machines Craft map text.

    >>> craft_house("XXX\\nXAX\\nXXX\\n").catalogue
    Traceback (most recent call last):
    ...
    homegrid.errors.CatalogueError: expected at least one [[object]], got none at <craft map>:1:1
    """
    map_text, objects = craft_map_text(text, source)
    return load_map_text(map_text, objects or "", map_source=source, objects_source=source)


def load_craft_house(path: str | Path) -> House:
    """Read a reward_machines Craft map file (UTF-8) into a :class:`~homegrid.house.House`.

    >>> load_craft_house("/nonexistent/map_0.txt")
    Traceback (most recent call last):
    ...
    homegrid.errors.MapError: expected a readable file, got No such file or directory at /nonexistent/map_0.txt:1:1
    """
    return craft_house(read_text_file(path), source=str(path))


class CraftWorldEnv(HomeGridEnv):
    """The Craft world of one reward_machines map file (``map_path``, required).

    Other keyword arguments are those of :class:`~homegrid.env.HomeGridEnv`
    (``observation``, ``render_mode``, ``cell_pixels``, ``max_episode_steps``, default 1,000).

    >>> CraftWorldEnv()
    Traceback (most recent call last):
    ...
    homegrid.errors.MapError: expected map_path, a reward_machines Craft map file (envs/grids/maps/map_N.txt), got None
    """

    def __init__(self, map_path: str | Path | None = None, *, max_episode_steps: int | None = MAX_EPISODE_STEPS,
                 **kwargs: Any) -> None:
        if map_path is None:
            raise MapError("expected map_path, a reward_machines Craft map file (envs/grids/maps/map_N.txt), got None")
        kwargs.pop("objects_path", None)
        kwargs.pop("house", None)
        super().__init__(house=load_craft_house(map_path), max_episode_steps=max_episode_steps, **kwargs)


__all__ = ["CraftWorldEnv", "craft_map_text", "craft_house", "load_craft_house", "MAX_EPISODE_STEPS"]
