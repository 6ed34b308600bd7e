"""A house from its two files: the map grid and the objects file, checked together, and the built-in house.

:func:`load_house` reads a map (:mod:`homegrid.grid`) and an objects file
(:mod:`homegrid.objects_file`), places every object, gives every cell its label and
zone, and returns a :class:`House`: the :class:`~homegrid.world.World` arrays and the
:class:`~homegrid.catalogue.Catalogue`. Every error names the file, line and column.

>>> house = load_house()
>>> house.world.num_cells, len(house.catalogue)
(609, 44)
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path

import numpy as np

from homegrid.catalogue import Catalogue, ObjectSpec, format_catalogue
from homegrid.errors import CatalogueError, MapError
from homegrid.grid import DOOR, FLOOR, START, WALL, Grid, parse_grid
from homegrid.objects_file import Entry, parse_objects_file
from homegrid.world import World, _check_walls, _transitions, bfs_distances

__all__ = ["House", "build_house", "copy_house", "default_map_path", "default_objects_path", "load_house",
           "load_map_text", "read_text_file"]


def _object_cells(grid: Grid, entries: list[Entry]) -> dict[str, list[tuple[int, int]]]:
    by_letter = {e.letter: e for e in entries if e.letter}
    cells: dict[str, list[tuple[int, int]]] = {e.name: [] for e in entries}
    for y, row in enumerate(grid.rows):
        for x, ch in enumerate(row):
            if ch in (WALL, FLOOR, DOOR, START):
                continue
            if ch not in by_letter:
                raise MapError(
                    f"expected the letter of an object in the catalogue, got {ch!r} at {grid.where(x, y)}"
                )
            cells[by_letter[ch].name].append((x, y))
    owner = {c: n for n, cs in cells.items() for c in cs}
    for e in entries:
        for x, y in e.cells:
            at = e.where["cells"]
            if x >= grid.width or y >= grid.height:
                raise CatalogueError(
                    f"expected a cell inside the {grid.width}x{grid.height} map, got ({x}, {y}) at {at}"
                )
            ch = grid.rows[y][x]
            if ch in (WALL, START, DOOR):
                kind = {WALL: "a wall", START: "the start cell", DOOR: "a door"}[ch]
                raise CatalogueError(f"expected a floor cell for {e.name!r}, got {kind} ({x}, {y}) at {at}")
            if not e.letter:  # no letter: may share the cell with any object
                if (x, y) not in cells[e.name]:
                    cells[e.name].append((x, y))
                continue
            if owner.get((x, y), e.name) != e.name:
                raise CatalogueError(
                    f"expected one object per cell, got {e.name!r} on the cell of {owner[(x, y)]!r} at {at}"
                )
            if (x, y) not in owner:
                owner[(x, y)] = e.name
                cells[e.name].append((x, y))
        if not cells[e.name]:
            raise CatalogueError(
                f"expected the letter {e.letter!r} of {e.name!r} on the map, got no such cell at {e.where['letter']}"
            )
    return cells


def _zone_ids(grid: Grid, zone_decl: tuple[tuple[str, str], ...], entries: list[Entry],
              cells: dict[str, list[tuple[int, int]]]) -> tuple[np.ndarray, tuple[str, ...], tuple[str, ...]]:
    w = grid.width
    if grid.zone_rows is None:
        char_of = {z: c for c, z in zone_decl}
        zones = tuple(dict.fromkeys([z for _, z in zone_decl] + [e.zone for e in entries]))
        zone_id = np.full(w * grid.height, -1, dtype=np.int32)
        for e in entries:
            for x, y in cells[e.name]:
                zone_id[y * w + x] = zones.index(e.zone)
        return zone_id, zones, tuple(char_of.get(z, "") for z in zones)
    chars = tuple(c for c, _ in zone_decl)
    zones = tuple(z for _, z in zone_decl)
    zone_id = np.full(w * grid.height, -1, dtype=np.int32)
    for y, row in enumerate(grid.zone_rows):
        for x, ch in enumerate(row):
            if ch in (WALL, FLOOR):
                continue
            if ch not in chars:
                declared = ", ".join(chars) if chars else "none"
                raise MapError(
                    f"expected a zone character declared in [zones] ({declared}), got {ch!r} "
                    f"at {grid.where(x, y, zones=True)}"
                )
            zone_id[y * w + x] = chars.index(ch)
    for e in entries:
        for x, y in cells[e.name]:
            z = int(zone_id[y * w + x])
            got = "no zone" if z < 0 else repr(zones[z])
            if z < 0 or zones[z] != e.zone:
                raise CatalogueError(
                    f"expected zone {e.zone!r} for {e.name!r}, got {got} at {grid.where(x, y, zones=True)}"
                )
    return zone_id, zones, chars


def _with_letters(grid: Grid, entries: list[Entry], cells: dict[str, list[tuple[int, int]]]) -> Grid:
    """The grid with every object cell (explicit ``cells`` too) showing its letter."""
    rows = [list(r) for r in grid.rows]
    for e in entries:
        if not e.letter:
            continue
        for x, y in cells[e.name]:
            rows[y][x] = e.letter
    return replace(grid, rows=tuple("".join(r) for r in rows))


@dataclass(frozen=True, eq=False)
class House:
    """A parsed house: the :class:`World` arrays and the :class:`Catalogue` of its objects.

    >>> house = load_house()
    >>> house.world.num_cells, len(house.catalogue), house.catalogue[0].name
    (609, 44, 'kitchen_cabinet')
    >>> house.zone_decl[0]
    ('k', 'kitchen')
    """

    world: World
    catalogue: Catalogue
    zone_decl: tuple[tuple[str, str], ...] = ()

    def objects_text(self) -> str:
        """The catalogue as objects-file TOML (cells come from the map letters).

        >>> load_house().objects_text().splitlines()[:2]
        ['[zones]', 'k = "kitchen"']
        """
        return format_catalogue(self.catalogue, self.zone_decl, self.world.walls)


def _labels(w: int, h: int, entries: list[Entry], cells: dict[str, list[tuple[int, int]]]
            ) -> tuple[tuple[frozenset[str], ...], np.ndarray]:
    """Distinct cell labels and each cell's label index.

    ``letters[0]`` is the empty label, then one singleton per object in catalogue order
    (so single-object maps keep ``label_id == catalogue index + 1``), then the labels of
    cells holding several objects, in row-major order of first appearance.
    """
    names: list[set[str]] = [set() for _ in range(w * h)]
    for e in entries:
        for x, y in cells[e.name]:
            names[y * w + x].add(e.name)
    letters = [frozenset()] + [frozenset({e.name}) for e in entries]
    index = {letter: i for i, letter in enumerate(letters)}
    label_id = np.zeros(w * h, dtype=np.int32)
    for s, here in enumerate(names):
        letter = frozenset(here)
        if letter not in index:
            index[letter] = len(letters)
            letters.append(letter)
        label_id[s] = index[letter]
    return tuple(letters), label_id


def build_house(grid: Grid, entries: list[Entry], zone_decl: tuple[tuple[str, str], ...],
                walls: tuple[tuple[tuple[int, int], tuple[int, int]], ...] = (),
                wall_where: tuple[str, ...] = ()) -> House:
    """Assemble a :class:`House` from a parsed grid, catalogue entries and walls between
    cells; check reachability.

    >>> from homegrid.grid import parse_grid
    >>> from homegrid.objects_file import parse_catalogue
    >>> entries, zones = parse_catalogue('[[object]]\\nname="cup"\\nletter="C"\\nzone="k"\\ndescription="A cup."\\n')
    >>> build_house(parse_grid("#@#C#\\n"), entries, zones)
    Traceback (most recent call last):
    ...
    homegrid.errors.MapError: expected every object reachable from the start, got 'cup' unreachable at <map>:1:4
    """
    cells = _object_cells(grid, entries)
    grid = _with_letters(grid, entries, cells)
    walls = _check_walls(grid, tuple(walls), tuple(wall_where))
    next_cell, is_floor = _transitions(grid, walls)
    w = grid.width
    x0, y0 = grid.start
    start = y0 * w + x0
    dist = bfs_distances(next_cell, start)
    for e in entries:
        for x, y in cells[e.name]:
            if dist[y * w + x] < 0:
                at = grid.where(x, y) if e.letter else e.where["cells"]
                raise MapError(
                    f"expected every object reachable from the start, got {e.name!r} unreachable at {at}"
                )
    zone_id, zones, chars = _zone_ids(grid, zone_decl, entries, cells)
    letters, label_id = _labels(w, grid.height, entries, cells)
    world = World(w, grid.height, next_cell, letters, label_id, start, zone_id, zones,
                  is_floor, grid, chars, walls)
    catalogue = Catalogue([
        ObjectSpec(e.name, e.letter, e.zone, e.description, tuple(sorted(cells[e.name], key=lambda c: (c[1], c[0]))))
        for e in entries
    ])
    return House(world, catalogue, zone_decl)


def load_map_text(text: str, objects: str, *, map_source: str = "<map>",
                  objects_source: str = "<objects>") -> House:
    """Parse a map and an objects file given as strings into a :class:`House`.

    A leading UTF-8 byte-order mark (``"\\ufeff"``) is dropped and ``\\r\\n`` line ends
    are read as ``\\n``, so files saved by Windows editors load unchanged.

    >>> load_map_text("#@A#\\n", '[[object]]\\nname="a"\\nletter="A"\\nzone="z"\\ndescription="d"\\n').catalogue.names
    ('a',)
    >>> load_map_text("\\ufeff#@A#\\r\\n", '\\ufeff[[object]]\\r\\nname="a"\\r\\nletter="A"\\r\\nzone="z"\\r\\n'
    ...               'description="d"\\r\\n').world.to_text()
    '#@A#\\n'
    """
    grid = parse_grid(text, map_source)
    parsed = parse_objects_file(objects, objects_source)
    return build_house(grid, list(parsed.entries), parsed.zones, parsed.walls, parsed.wall_where)


def default_map_path() -> Path:
    """Path of the default house map, ``homegrid/data/house.txt``.

    >>> default_map_path().name
    'house.txt'
    """
    return Path(str(resources.files("homegrid") / "data" / "house.txt"))


def default_objects_path() -> Path:
    """Path of the default object catalogue, ``homegrid/data/house_objects.toml``.

    >>> default_objects_path().name
    'house_objects.toml'
    """
    return Path(str(resources.files("homegrid") / "data" / "house_objects.toml"))


def read_text_file(path: str | Path) -> str:
    """A map or objects file's text (UTF-8, a byte-order mark dropped); a ``MapError`` names the path.

    >>> read_text_file("/nonexistent/map.txt")
    Traceback (most recent call last):
    ...
    homegrid.errors.MapError: expected a readable file, got No such file or directory at /nonexistent/map.txt:1:1
    """
    try:
        return Path(path).read_text(encoding="utf-8-sig")  # -sig: drop a byte-order mark
    except OSError as exc:
        raise MapError(f"expected a readable file, got {exc.strerror or exc} at {path}:1:1") from None
    except UnicodeDecodeError:
        raise MapError(f"expected UTF-8 text, got undecodable bytes at {path}:1:1") from None


@functools.lru_cache(maxsize=16)
def _load_files(map_path: str, objects_path: str, stamp: tuple[float, float]) -> House:
    return load_map_text(read_text_file(map_path), read_text_file(objects_path), map_source=map_path,
                         objects_source=objects_path)


def load_house(map_path: str | Path | None = None, objects_path: str | Path | None = None) -> House:
    """Load a house from files; ``None`` means the default house's file.

    >>> h = load_house()
    >>> len(h.catalogue), h.catalogue.zones
    (44, ('kitchen', 'bathroom', 'living_room', 'bedroom'))
    """
    m = str(map_path if map_path is not None else default_map_path())
    o = str(objects_path if objects_path is not None else default_objects_path())

    def mtime(p: str) -> float:
        try:
            return Path(p).stat().st_mtime
        except OSError:
            return -1.0
    house = _load_files(m, o, (mtime(m), mtime(o)))
    return copy_house(house)


def copy_house(house: House) -> House:
    """A :class:`House` whose world arrays are fresh copies (parsed houses are cached).

    >>> a, b = load_house(), load_house()
    >>> a.world.next_cell is b.world.next_cell, a.catalogue == b.catalogue
    (False, True)
    """
    w = house.world
    world = World(w.width, w.height, w.next_cell.copy(), w.letters, w.label_id.copy(), w.start,
                  w.zone_id.copy(), w.zones, w.is_floor.copy(), w.grid, w.zone_chars, w.walls)
    return House(world, house.catalogue, house.zone_decl)
