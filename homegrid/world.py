"""The dynamics of a house as arrays, built from a map grid and an object catalogue.

Cells are indexed ``y * width + x`` (x the column, y the row, origin top-left); walls
are cells too, but no move enters them. Walls may also stand *between* two floor cells
(``walls`` in the objects file): no move crosses them. Actions are ``0`` up, ``1``
right, ``2`` down, ``3`` left; a move into a wall, across a wall or off the grid stays put.

>>> house = load_house()
>>> w = house.world
>>> w.xy(w.start), w.label(w.start), w.num_actions
((14, 13), frozenset(), 4)
>>> w.label(w.cell_index(1, 3))
frozenset({'fridge'})
"""

from __future__ import annotations

import functools
from collections import deque
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path

import numpy as np

from homegrid.catalogue import Catalogue, Entry, ObjectSpec, format_catalogue, parse_objects_file
from homegrid.errors import CatalogueError, MapError
from homegrid.grid import DOOR, FLOOR, START, WALL, Grid, format_grid, parse_grid

UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3
ACTION_NAMES = ("up", "right", "down", "left")
#: (dx, dy) of each action.
MOVES = ((0, -1), (1, 0), (0, 1), (-1, 0))


@dataclass(frozen=True, eq=False)
class World:
    """A house as arrays: transitions, labels, zones and the start cell.

    ``next_cell[s, a]`` is the cell reached from ``s`` by action ``a``;
    ``letters[label_id[s]]`` is the label of ``s`` (``letters[0]`` is the empty label).

    >>> w = load_map_text("#####\\n#@.C#\\n#####\\n",
    ...     '[[object]]\\nname="cup"\\nletter="C"\\nzone="kitchen"\\ndescription="A cup."\\n').world
    >>> w.num_cells, int(w.next_cell[w.start, RIGHT]), w.letters
    (15, 7, (frozenset(), frozenset({'cup'})))
    >>> int(w.distances(w.start)[w.cell_index(3, 1)])
    2
    """

    width: int
    height: int
    next_cell: np.ndarray
    letters: tuple[frozenset[str], ...]
    label_id: np.ndarray
    start: int
    zone_id: np.ndarray
    zones: tuple[str, ...]
    is_floor: np.ndarray
    grid: Grid
    zone_chars: tuple[str, ...]
    #: Walls between cells, as sorted ``((x1, y1), (x2, y2))`` pairs (sorted, deduplicated).
    walls: tuple[tuple[tuple[int, int], tuple[int, int]], ...] = ()

    @property
    def num_cells(self) -> int:
        """``S = width * height``.

        >>> load_house().world.num_cells
        609
        """
        return self.width * self.height

    @property
    def num_actions(self) -> int:
        """Always 4: up, right, down, left.

        >>> load_house().world.num_actions
        4
        """
        return 4

    def cell_index(self, x: int, y: int) -> int:
        """Index of cell ``(x, y)``: ``y * width + x``.

        >>> load_house().world.cell_index(14, 13)
        391
        """
        return y * self.width + x

    def xy(self, cell: int) -> tuple[int, int]:
        """``(x, y)`` of a cell index.

        >>> load_house().world.xy(391)
        (14, 13)
        """
        return (int(cell) % self.width, int(cell) // self.width)

    def label(self, cell: int) -> frozenset[str]:
        """The propositions true at ``cell`` (the names of its objects).

        >>> w = load_house().world
        >>> w.label(w.cell_index(2, 1)), w.label(w.start)
        (frozenset({'kitchen_cabinet'}), frozenset())
        """
        return self.letters[int(self.label_id[cell])]

    def zone(self, cell: int) -> str | None:
        """Zone name of ``cell``, or ``None`` for walls, doors, hallways.

        >>> w = load_house().world
        >>> w.zone(w.cell_index(20, 11)), w.zone(w.start)
        ('bedroom', None)
        """
        z = int(self.zone_id[cell])
        return None if z < 0 else self.zones[z]

    def distances(self, cell: int) -> np.ndarray:
        """BFS distances (in moves) from ``cell`` to every cell; ``-1`` if unreachable.

        >>> w = load_house().world
        >>> d = w.distances(w.start)
        >>> int(d[w.cell_index(1, 3)]), int(d[0])    # to the fridge; cell 0 is a wall
        (23, -1)
        """
        return bfs_distances(self.next_cell, int(cell))

    def to_text(self) -> str:
        """The map file text of this world (``load_map`` reads it back to an equal world).

        Walls between cells and objects without a letter are not drawn on the map: they
        live in the objects file (:meth:`House.objects_text`).

        >>> load_house().world.to_text().splitlines()[1]
        '#.C.Y.P.I.K.#...#.cbkR....S.#'
        """
        return format_grid(self.grid)

    def __reduce__(self):  # arrays are rebuilt from the grid on unpickling
        return (_rebuild_world, (self.grid, self.letters, self.zones, self.zone_chars,
                                 self.label_id, self.zone_id, self.walls))


def bfs_distances(next_cell: np.ndarray, source: int) -> np.ndarray:
    """Breadth-first distances over a transition table ``next_cell[S, A]``.

    >>> bfs_distances(np.array([[1], [2], [2]], dtype=np.int32), 0).tolist()
    [0, 1, 2]
    """
    dist = np.full(next_cell.shape[0], -1, dtype=np.int32)
    dist[source] = 0
    queue = deque([source])
    while queue:
        s = queue.popleft()
        for t in next_cell[s]:
            if dist[t] < 0:
                dist[t] = dist[s] + 1
                queue.append(int(t))
    return dist


def _transitions(grid: Grid, walls: tuple[tuple[tuple[int, int], tuple[int, int]], ...] = ()
                 ) -> tuple[np.ndarray, np.ndarray]:
    w, h = grid.width, grid.height
    is_floor = np.array([[c != WALL for c in row] for row in grid.rows], dtype=bool).reshape(-1)
    blocked = {frozenset(pair) for pair in walls}
    next_cell = np.empty((w * h, 4), dtype=np.int32)
    for y in range(h):
        for x in range(w):
            s = y * w + x
            for a, (dx, dy) in enumerate(MOVES):
                nx, ny = x + dx, y + dy
                inside = 0 <= nx < w and 0 <= ny < h
                ok = is_floor[s] and inside and is_floor[ny * w + nx]
                ok = ok and frozenset(((x, y), (nx, ny))) not in blocked
                next_cell[s, a] = ny * w + nx if ok else s
    return next_cell, is_floor


def _rebuild_world(grid, letters, zones, zone_chars, label_id, zone_id, walls=()) -> World:
    next_cell, is_floor = _transitions(grid, walls)
    x, y = grid.start
    return World(grid.width, grid.height, next_cell, letters, label_id,
                 y * grid.width + x, zone_id, zones, is_floor, grid, zone_chars, walls)


def _check_walls(grid: Grid, walls: tuple[tuple[tuple[int, int], tuple[int, int]], ...],
                 wall_where: tuple[str, ...]) -> tuple[tuple[tuple[int, int], tuple[int, int]], ...]:
    """Walls between cells, checked against the grid; sorted and deduplicated."""
    out = set()
    for i, (a, b) in enumerate(walls):
        at = wall_where[i] if i < len(wall_where) else f"{grid.source}:1:1"
        for x, y in (a, b):
            if x >= grid.width or y >= grid.height:
                raise CatalogueError(
                    f"expected a wall between cells inside the {grid.width}x{grid.height} map, got ({x}, {y}) at {at}"
                )
        for x, y in (a, b):
            if grid.rows[y][x] == WALL:
                raise CatalogueError(f"expected a wall between two floor cells, got the wall cell ({x}, {y}) at {at}")
        out.add(tuple(sorted((a, b), key=lambda c: (c[1], c[0]))))
    return tuple(sorted(out, key=lambda p: (p[0][1], p[0][0], p[1][1], p[1][0])))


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
    >>> from homegrid.catalogue import parse_catalogue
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


__all__ = ["World", "House", "bfs_distances", "build_house", "load_map_text", "load_house", "read_text_file",
           "copy_house", "default_map_path", "default_objects_path", "ACTION_NAMES", "MOVES",
           "UP", "RIGHT", "DOWN", "LEFT"]
