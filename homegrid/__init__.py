"""homegrid: a house-shaped grid world (kitchen, bathroom, living room, bedroom) for Gymnasium.

This package knows nothing of formulas: it exposes objects, zones, a labelling
function and its dynamics as arrays. Importing it registers ``HomeGrid-v0``
(cell-index observations), ``HomeGridXY-v0`` (``(x, y)`` observations) and
``OfficeWorld-v0`` (reward_machines' Office world, :mod:`homegrid.office`) and
``CraftWorld-v0`` (its Craft world, from one of its map files, :mod:`homegrid.craft`).

>>> import gymnasium, homegrid
>>> env = gymnasium.make("HomeGrid-v0")
>>> env.unwrapped.world.xy(env.unwrapped.start)
(14, 13)
"""

import gymnasium as _gym

from homegrid.catalogue import Catalogue, ObjectSpec, format_catalogue
from homegrid.objects_file import parse_catalogue
from homegrid.env import DEFAULT_MAX_EPISODE_STEPS, HomeGridEnv, load_map, make
from homegrid.errors import CatalogueError, HomeGridError, MapError
from homegrid.craft import MAX_EPISODE_STEPS as CRAFT_MAX_EPISODE_STEPS
from homegrid.craft import CraftWorldEnv
from homegrid.grid import Grid, format_grid, parse_grid
from homegrid.office import MAX_EPISODE_STEPS as OFFICE_MAX_EPISODE_STEPS
from homegrid.office import OfficeWorldEnv
from homegrid.render import draw_heatmap, plot_heatmap
from homegrid.house import House, default_map_path, default_objects_path, load_house, load_map_text
from homegrid.world import ACTION_NAMES, World, bfs_distances

#: Environment ids registered with gymnasium on import, with their fixed keyword arguments.
ENV_IDS = {"HomeGrid-v0": {}, "HomeGridXY-v0": {"observation": "xy"}}

for _id, _kwargs in ENV_IDS.items():
    if _id not in _gym.registry:
        # the TimeLimit wrapper truncates; the env's own limit is off inside gymnasium.make
        _gym.register(id=_id, entry_point="homegrid.env:HomeGridEnv",
                      max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
                      kwargs={"max_episode_steps": None, **_kwargs})

#: Other worlds registered on import: reward_machines' Office world (``homegrid.office``)
#: and Craft world (``homegrid.craft``; ``gymnasium.make("CraftWorld-v0", map_path=...)``).
WORLD_IDS = {"OfficeWorld-v0": ("homegrid.office:OfficeWorldEnv", OFFICE_MAX_EPISODE_STEPS),
             "CraftWorld-v0": ("homegrid.craft:CraftWorldEnv", CRAFT_MAX_EPISODE_STEPS)}

for _id, (_entry, _limit) in WORLD_IDS.items():
    if _id not in _gym.registry:
        _gym.register(id=_id, entry_point=_entry, max_episode_steps=_limit, kwargs={"max_episode_steps": None})


def format_map(world: World) -> str:
    """Map-file text of a world (same as ``world.to_text()``).

    >>> text = format_map(make().unwrapped.world)
    >>> text.splitlines()[13]
    '#Z...Ai.....#.@.#...........#'
    """
    return world.to_text()


__all__ = [
    "ACTION_NAMES",
    "Catalogue",
    "CatalogueError",
    "CraftWorldEnv",
    "DEFAULT_MAX_EPISODE_STEPS",
    "ENV_IDS",
    "WORLD_IDS",
    "Grid",
    "HomeGridEnv",
    "HomeGridError",
    "House",
    "MapError",
    "OfficeWorldEnv",
    "ObjectSpec",
    "World",
    "bfs_distances",
    "default_map_path",
    "default_objects_path",
    "draw_heatmap",
    "format_catalogue",
    "format_grid",
    "format_map",
    "load_house",
    "load_map",
    "load_map_text",
    "make",
    "parse_catalogue",
    "parse_grid",
    "plot_heatmap",
]
