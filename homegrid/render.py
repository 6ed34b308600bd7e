"""Pictures of a house: ANSI text, RGB arrays, and matplotlib figures (heatmaps).

>>> from homegrid.house import load_house
>>> w = load_house().world
>>> ansi(w, w.start).splitlines()[13][12:17]
'#.@.#'
>>> rgb(w, w.start, cell_pixels=4).shape
(84, 116, 3)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from homegrid.grid import DOOR, START, WALL
from homegrid.world import World

AGENT = "@"
#: How text and figures show a cell that holds only objects without a letter.
LETTERLESS = "*"
WALL_RGB = (64, 64, 72)
FLOOR_RGB = (236, 236, 230)
DOOR_RGB = (170, 120, 70)
AGENT_RGB = (220, 30, 40)
#: Zone tints, by zone index (cycled).
ZONE_RGB = ((250, 214, 165), (170, 215, 245), (190, 230, 180), (220, 195, 240),
            (245, 240, 160), (200, 200, 200), (245, 190, 200), (180, 235, 230))


def _cell_chars(world: World) -> list[list[str]]:
    """One character a cell: the map's, the start drawn ``.``, objects without a letter ``*``."""
    rows = [list(row.replace(START, ".")) for row in world.grid.rows]
    for s in np.flatnonzero(world.label_id > 0):
        x, y = world.xy(int(s))
        if rows[y][x] in (".", DOOR):
            rows[y][x] = LETTERLESS
    return rows


def ansi(world: World, agent: int | None = None) -> str:
    """The map as text with the agent drawn as ``@`` (the start cell is drawn ``.``).

    Cells holding only objects without a letter are drawn ``*``. A world with walls
    between cells is drawn at double resolution: cells at odd rows and columns, ``|``
    and ``-`` for walls between cells, ``+`` at the corners of the border.

    >>> from homegrid.house import load_map_text
    >>> w = load_map_text("#@.A#\\n", '[[object]]\\nname="a"\\nletter="A"\\nzone="z"\\ndescription="d"\\n').world
    >>> ansi(w, 3)
    '#..@#\\n'
    >>> w = load_map_text("@A.\\n...\\n", 'walls = [[0, 0, 1, 0], [1, 0, 1, 1]]\\n[[object]]\\nname="a"\\n'
    ...                   'letter="A"\\nzone="z"\\ndescription="d"\\n').world
    >>> print(ansi(w, 0), end="")
    +-+-+-+
    |@|A .|
    |  -  |
    |. . .|
    +-+-+-+
    """
    rows = _cell_chars(world)
    if agent is not None:
        x, y = world.xy(agent)
        rows[y][x] = AGENT
    if not world.walls:
        return "\n".join("".join(r) for r in rows) + "\n"
    w, h = world.width, world.height
    out = [[" "] * (2 * w + 1) for _ in range(2 * h + 1)]
    for y in range(h):
        for x in range(w):
            out[2 * y + 1][2 * x + 1] = rows[y][x]
    for x in range(w):
        out[0][2 * x + 1] = out[2 * h][2 * x + 1] = "-"
    for y in range(1, 2 * h):
        out[y][0] = out[y][2 * w] = "|"
    for y in (0, 2 * h):
        for x in range(0, 2 * w + 1, 2):
            out[y][x] = "+"
    for (x1, y1), (x2, y2) in world.walls:
        if y1 == y2:   # side by side: a vertical wall
            out[2 * y1 + 1][2 * max(x1, x2)] = "|"
        else:          # one above the other: a horizontal wall
            out[2 * max(y1, y2)][2 * x1 + 1] = "-"
    return "\n".join("".join(r).rstrip() for r in out) + "\n"


def cell_colours(world: World) -> np.ndarray:
    """``(H, W, 3)`` uint8 colours of the cells: walls, doors, floor tinted by zone.

    >>> from homegrid.house import load_house
    >>> cell_colours(load_house().world)[0, 0].tolist()
    [64, 64, 72]
    """
    img = np.empty((world.height, world.width, 3), dtype=np.uint8)
    img[:] = FLOOR_RGB
    zone = world.zone_id.reshape(world.height, world.width)
    for z in range(len(world.zones)):
        img[zone == z] = ZONE_RGB[z % len(ZONE_RGB)]
    chars = np.array([list(r) for r in world.grid.rows])
    img[chars == WALL] = WALL_RGB
    img[chars == DOOR] = DOOR_RGB
    return img


def rgb(world: World, agent: int | None = None, *, cell_pixels: int = 16) -> np.ndarray:
    """An RGB image ``(H*p, W*p, 3)`` of the house: objects as dark squares, the agent red.

    >>> from homegrid.house import load_house
    >>> w = load_house().world
    >>> img = rgb(w, w.start, cell_pixels=4)
    >>> img[13 * 4 + 2, 14 * 4 + 2].tolist()
    [220, 30, 40]
    """
    p = cell_pixels
    img = np.repeat(np.repeat(cell_colours(world), p, axis=0), p, axis=1)
    lo, hi = max(1, p // 4), p - max(1, p // 4)
    for s in np.flatnonzero(world.label_id > 0):
        x, y = world.xy(int(s))
        block = img[y * p + lo:y * p + hi, x * p + lo:x * p + hi]
        block[:] = (block.astype(np.int32) * 6 // 10).astype(np.uint8)
    t = max(1, p // 8)   # walls between cells: a dark line on the shared edge
    for (x1, y1), (x2, y2) in world.walls:
        if y1 == y2:
            x = max(x1, x2) * p
            img[y1 * p:(y1 + 1) * p, max(0, x - t):x + t] = WALL_RGB
        else:
            y = max(y1, y2) * p
            img[max(0, y - t):y + t, x1 * p:(x1 + 1) * p] = WALL_RGB
    if agent is not None:
        x, y = world.xy(agent)
        yy, xx = np.mgrid[0:p, 0:p]
        disc = (yy - (p - 1) / 2) ** 2 + (xx - (p - 1) / 2) ** 2 <= (p * 0.4) ** 2
        img[y * p:(y + 1) * p, x * p:(x + 1) * p][disc] = AGENT_RGB
    return img


def draw(ax: Any, world: World, counts: np.ndarray | None = None, *, agent: int | None = None,
         log: bool = True, letters: bool = True, show_counts: bool = True) -> Any:
    """Draw the house on a matplotlib ``Axes``: zones, walls, letters, optional counts.

    Returns the image artist of the counts (for a colour bar), or ``None``.

    >>> from matplotlib.figure import Figure
    >>> from homegrid.house import load_house
    >>> draw(Figure().add_subplot(), load_house().world) is None
    True
    """
    from matplotlib.colors import LogNorm, Normalize

    ax.imshow(cell_colours(world), interpolation="nearest")
    artist = None
    if counts is not None:
        c = np.asarray(counts, dtype=float).reshape(world.height, world.width)
        masked = np.ma.masked_where(c <= 0, c)
        vmax = max(float(c.max()), 1.0)
        norm = LogNorm(vmin=1.0, vmax=max(vmax, 1.0 + 1e-9)) if log else Normalize(vmin=0.0, vmax=vmax)
        artist = ax.imshow(masked, cmap="magma_r", norm=norm, interpolation="nearest", alpha=0.85)
    small = 8 if world.width <= 32 else 6
    chars = _cell_chars(world)
    for (x1, y1), (x2, y2) in world.walls:
        if y1 == y2:
            xs, ys = [max(x1, x2) - 0.5] * 2, [y1 - 0.5, y1 + 0.5]
        else:
            xs, ys = [x1 - 0.5, x1 + 0.5], [max(y1, y2) - 0.5] * 2
        ax.plot(xs, ys, color="#404048", linewidth=2.5, solid_capstyle="projecting")
    for s in range(world.num_cells):
        x, y = world.xy(s)
        ch = chars[y][x]
        dark = artist is not None and c[y, x] > 0 and float(artist.norm(c[y, x])) > 0.55
        if letters and world.label_id[s] > 0:
            ax.text(x, y, ch, ha="center", va="center", fontsize=small, fontweight="bold",
                    color="white" if dark else "black")
        elif counts is not None and show_counts and world.is_floor[s] and c[y, x] > 0 and world.width * world.height <= 900:
            n = int(c[y, x])
            label = str(n) if n < 1000 else f"{n / 1000:.0f}k"
            ax.text(x, y, label, ha="center", va="center", fontsize=4, color="white" if dark else "dimgray")
    sx, sy = world.xy(world.start)
    ax.plot([sx], [sy], marker="s", markersize=6, markerfacecolor="none", markeredgecolor="tab:blue")
    if agent is not None:
        ax.plot(*world.xy(agent), marker="o", markersize=7, color="tab:red")
    ax.set_xticks(range(0, world.width, 2))
    ax.set_yticks(range(0, world.height, 2))
    ax.tick_params(labelsize=6)
    ax.set_xlim(-0.5, world.width - 0.5)
    ax.set_ylim(world.height - 0.5, -0.5)
    return artist


def draw_heatmap(ax: Any, env: Any, visit_counts: np.ndarray | None = None, *, log: bool = True,
                 title: str | None = None, show_counts: bool = True) -> Any:
    """Draw a heatmap panel on a matplotlib ``Axes`` (for figure grids); see :func:`plot_heatmap`.

    >>> from matplotlib.figure import Figure
    >>> import homegrid
    >>> ax = Figure().add_subplot()
    >>> env = homegrid.make()
    >>> draw_heatmap(ax, env, np.ones(609), title="uniform").get_array().shape
    (21, 29)
    """
    world = _world_of(env)
    counts = None if visit_counts is None else _counts(world, visit_counts)
    artist = draw(ax, world, counts, log=log, show_counts=show_counts)
    if title:
        ax.set_title(title, fontsize=9)
    return artist


def _counts(world: World, visit_counts: Any) -> np.ndarray:
    counts = np.asarray(visit_counts)
    if counts.size != world.num_cells:
        from homegrid.errors import HomeGridError

        raise HomeGridError(
            f"expected visit counts of shape ({world.num_cells},) or ({world.height}, {world.width}), "
            f"got {counts.shape}"
        )
    return counts


def _world_of(env_or_world: Any) -> World:
    if isinstance(env_or_world, World):
        return env_or_world
    return env_or_world.unwrapped.world


def plot_heatmap(env: Any, visit_counts: np.ndarray | None, path: str | Path, *,
                 log: bool = True, title: str | None = None, dpi: int = 110) -> Path:
    """Write a PNG of the house with cell visit counts (log colour scale by default).

    ``env`` is a HomeGrid env (wrapped or not) or a :class:`World`; ``visit_counts``
    has shape ``(S,)`` or ``(H, W)``, or is ``None`` for the bare map. Returns the path.

    >>> import tempfile, os, numpy as np, homegrid
    >>> env = homegrid.make()
    >>> counts = np.arange(env.unwrapped.world.num_cells)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = plot_heatmap(env, counts, os.path.join(d, "h.png"))
    ...     open(out, "rb").read(4)
    b'\\x89PNG'
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    world = _world_of(env)
    counts = None if visit_counts is None else _counts(world, visit_counts)
    fig = Figure(figsize=(world.width * 0.26 + 1.6, world.height * 0.26 + 0.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    artist = draw(ax, world, counts, log=log)
    if artist is not None:
        fig.colorbar(artist, ax=ax, fraction=0.035, pad=0.02, label="visits")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=dpi)
    return out


__all__ = ["ansi", "rgb", "cell_colours", "draw", "draw_heatmap", "plot_heatmap"]
