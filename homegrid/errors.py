"""Errors of the environment layer.

>>> issubclass(MapError, ValueError) and issubclass(CatalogueError, HomeGridError)
True
"""

from __future__ import annotations


class HomeGridError(Exception):
    """Base of every error raised by :mod:`homegrid`.

    >>> from homegrid.env import HomeGridEnv
    >>> HomeGridEnv().reset(options={"start": (0, 0)})     # (0, 0) is a wall
    Traceback (most recent call last):
    ...
    homegrid.errors.HomeGridError: expected a start on a floor cell, got (0, 0)
    """


class MapError(HomeGridError, ValueError):
    """A map file or string is malformed.

    >>> from homegrid.grid import parse_grid
    >>> parse_grid("###\\n#.#\\n###\\n")
    Traceback (most recent call last):
    ...
    homegrid.errors.MapError: expected one start cell '@', got none at <map>:1:1
    """


class CatalogueError(HomeGridError, ValueError):
    """An object catalogue is malformed or inconsistent with its map.

    >>> from homegrid.objects_file import parse_catalogue
    >>> parse_catalogue('[[object]]\\nname = "cup"\\nletter = "C"\\n')
    Traceback (most recent call last):
    ...
    homegrid.errors.CatalogueError: expected key 'zone' in object 1, got no such key at <objects>:1:1
    """


__all__ = ["HomeGridError", "MapError", "CatalogueError"]
