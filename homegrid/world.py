"""The dynamics of a house as arrays, built from a map grid and an object catalogue.

Cells are indexed ``y * width + x`` (x the column, y the row, origin top-left); walls
are cells too, but no move enters them. Walls may also stand *between* two floor cells
(``walls`` in the objects file): no move crosses them. Actions are ``0`` up, ``1``
right, ``2`` down, ``3`` left; a move into a wall, across a wall or off the grid stays put.

>>> from homegrid.house import load_house
>>> house = load_house()
>>> w = house.world
>>> w.xy(w.start), w.label(w.start), w.num_actions
((14, 13), frozenset(), 4)
>>> w.label(w.cell_index(1, 3))
frozenset({'fridge'})
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from homegrid._moved import moved_to
import numpy as np

from homegrid.errors import CatalogueError
from homegrid.grid import WALL, Grid, format_grid

__all__ = ["ACTION_NAMES", "DOWN", "LEFT", "MOVES", "RIGHT", "UP", "World", "bfs_distances"]

UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3
ACTION_NAMES = ("up", "right", "down", "left")
#: (dx, dy) of each action.
MOVES = ((0, -1), (1, 0), (0, 1), (-1, 0))


@dataclass(frozen=True, eq=False)
class World:
    """A house as arrays: transitions, labels, zones and the start cell.

    ``next_cell[s, a]`` is the cell reached from ``s`` by action ``a``;
    ``letters[label_id[s]]`` is the label of ``s`` (``letters[0]`` is the empty label).

    >>> from homegrid.house import load_map_text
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

        >>> from homegrid.house import load_house
        >>> load_house().world.num_cells
        609
        """
        return self.width * self.height

    @property
    def num_actions(self) -> int:
        """Always 4: up, right, down, left.

        >>> from homegrid.house import load_house
        >>> load_house().world.num_actions
        4
        """
        return 4

    def cell_index(self, x: int, y: int) -> int:
        """Index of cell ``(x, y)``: ``y * width + x``.

        >>> from homegrid.house import load_house
        >>> load_house().world.cell_index(14, 13)
        391
        """
        return y * self.width + x

    def xy(self, cell: int) -> tuple[int, int]:
        """``(x, y)`` of a cell index.

        >>> from homegrid.house import load_house
        >>> load_house().world.xy(391)
        (14, 13)
        """
        return (int(cell) % self.width, int(cell) // self.width)

    def label(self, cell: int) -> frozenset[str]:
        """The propositions true at ``cell`` (the names of its objects).

        >>> from homegrid.house import load_house
        >>> w = load_house().world
        >>> w.label(w.cell_index(2, 1)), w.label(w.start)
        (frozenset({'kitchen_cabinet'}), frozenset())
        """
        return self.letters[int(self.label_id[cell])]

    def zone(self, cell: int) -> str | None:
        """Zone name of ``cell``, or ``None`` for walls, doors, hallways.

        >>> from homegrid.house import load_house
        >>> w = load_house().world
        >>> w.zone(w.cell_index(20, 11)), w.zone(w.start)
        ('bedroom', None)
        """
        z = int(self.zone_id[cell])
        return None if z < 0 else self.zones[z]

    def distances(self, cell: int) -> np.ndarray:
        """BFS distances (in moves) from ``cell`` to every cell; ``-1`` if unreachable.

        >>> from homegrid.house import load_house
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

        >>> from homegrid.house import load_house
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


#: The house's building and its files are :mod:`homegrid.house`; ``homegrid.world.<name>`` works for one release.
_MOVED = ("House", "build_house", "copy_house", "default_map_path", "default_objects_path", "load_house",
          "load_map_text", "read_text_file")
__getattr__ = moved_to("homegrid.world", "homegrid.house", _MOVED)
