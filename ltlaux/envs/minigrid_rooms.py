"""A small Minigrid room of several objects and colours, placed anew every reset (extra ``minigrid``).

``ObjectsRoom`` is a walled ``size x size`` room (default 6: a 4 x 4 floor) holding one of
each of :data:`OBJECTS` (a red ball, a blue key, a green box, a purple ball, a yellow key),
each on a random free cell at every reset, the agent on another, facing a random way.
Nothing ends the episode but its ``max_steps`` (default 100) and there is no reward of its
own: the task is what ``minigrid_labeller`` reads (``red_ball`` while the agent faces or
carries the red ball, ...). Importing the module registers ``ObjectsRoom-v0``, so that
``--env ltlaux.envs.minigrid_rooms:ObjectsRoom-v0 --labeller ltlaux.envs.minigrid:minigrid_labeller``
works, and generated auxiliary tasks swap one object for another.

>>> import gymnasium
>>> env = gymnasium.make("ltlaux.envs.minigrid_rooms:ObjectsRoom-v0")
>>> obs, info = env.reset(seed=0)
>>> obs["image"].shape, sorted({o.color + "_" + o.type for o in env.unwrapped.grid.grid if o is not None and o.type != "wall"})
((7, 7, 3), ['blue_key', 'green_box', 'purple_ball', 'red_ball', 'yellow_key'])
"""

from __future__ import annotations

from typing import Any

import gymnasium
from minigrid.core.grid import Grid
from minigrid.core.mission import MissionSpace
from minigrid.core.world_object import Ball, Box, Key
from minigrid.minigrid_env import MiniGridEnv

__all__ = ["OBJECTS", "ObjectsRoom"]

#: ``(type, colour)`` of the room's objects
OBJECTS: tuple[tuple[str, str], ...] = (("ball", "red"), ("key", "blue"), ("box", "green"), ("ball", "purple"),
                                        ("key", "yellow"))
_KINDS = {"ball": Ball, "key": Key, "box": Box}


class ObjectsRoom(MiniGridEnv):
    """See the module docstring.

    >>> ObjectsRoom(size=5).reset(seed=1)[0]["image"].shape
    (7, 7, 3)
    """

    def __init__(self, size: int = 6, max_steps: int = 100, **kwargs: Any) -> None:
        super().__init__(mission_space=MissionSpace(mission_func=lambda: "visit the objects"), width=size, height=size,
                         see_through_walls=True, max_steps=max_steps, **kwargs)

    def _gen_grid(self, width: int, height: int) -> None:
        self.grid = Grid(width, height)
        self.grid.wall_rect(0, 0, width, height)
        for kind, colour in OBJECTS:
            self.place_obj(_KINDS[kind](colour))
        self.place_agent()
        self.mission = "visit the objects"


gymnasium.register("ObjectsRoom-v0", entry_point=ObjectsRoom)
