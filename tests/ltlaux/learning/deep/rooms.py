"""The 5 x 3 room the deep learner's tests share: three objects, the agent in the middle, two tasks beside the target.

BFS optima of ``TASKS`` from the start: 7, 3 and 7 steps.
"""

from __future__ import annotations

import homegrid

OBJECTS = "".join(
    f'[[object]]\nname = "{n}"\nletter = "{c}"\nzone = "room"\ndescription = "A {n}."\n\n'
    for n, c in (("cup", "A"), ("pot", "B"), ("pan", "C"))
)
ROOM = "#######\n#A...B#\n#..@..#\n#C....#\n#######\n"
TASKS = ("F(cup & F pot)", ["F pan", "F(pot & F cup)"])


def room(**kwargs):
    """The room as a HomeGrid env without a time limit (``kwargs``: ``load_map``'s, e.g. ``observation``)."""
    return homegrid.load_map(ROOM, OBJECTS, max_episode_steps=None, **kwargs)
