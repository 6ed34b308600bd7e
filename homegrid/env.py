"""The Gymnasium environment of a house.

Deterministic: actions ``0`` up, ``1`` right, ``2`` down, ``3`` left; a move into a
wall stays put. The observation is the cell index (``Discrete(S)``), or ``(x, y)``
with ``observation="xy"`` (``MultiDiscrete([W, H])``). ``info["propositions"]`` is
the label of the new cell as a sorted tuple of object names (JSON-friendly).
The environment gives reward 0 on every step: tasks bring their own rewards. An
episode is never terminated by the environment; it is truncated after
``max_episode_steps`` steps (default 500). Through ``gymnasium.make`` or
:func:`make` the limit is Gymnasium's ``TimeLimit`` (registered default 500,
``max_episode_steps=N`` to change it); :func:`make` also stores ``N`` on the
unwrapped env so that ``env.unwrapped.max_episode_steps`` tells array users the limit.
``make(max_episode_steps=None)`` means no limit: no ``TimeLimit``, and
``env.unwrapped.max_episode_steps`` is ``None``. (``gymnasium.make`` itself reads
``max_episode_steps=None`` as "the registered 500"; it takes ``-1`` for no limit.)

>>> env = HomeGridEnv()
>>> obs, info = env.reset(seed=0)
>>> env.unwrapped.world.xy(obs), info["propositions"]
((14, 13), ())
>>> obs, reward, terminated, truncated, info = env.step(3)   # left
>>> env.unwrapped.world.xy(obs), reward, terminated, truncated
((13, 13), 0.0, False, False)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from homegrid import render as _render
from homegrid.catalogue import Catalogue
from homegrid.errors import HomeGridError
from homegrid.house import House, load_house, load_map_text
from homegrid.world import World

DEFAULT_MAX_EPISODE_STEPS = 500
OBSERVATIONS = ("index", "xy")


def _check_limit(limit: Any) -> None:
    if limit is None:
        return
    if isinstance(limit, bool) or not isinstance(limit, (int, np.integer)) or limit < 1:
        raise HomeGridError(f"expected max_episode_steps an integer >= 1 or None, got {limit!r}")


class HomeGridEnv(gym.Env):
    """A house grid world: visit object cells; no reward of its own.

    Build it from files (``map_path``, ``objects_path``; ``None`` = the default
    house), or from a parsed :class:`~homegrid.house.House` (``house=``).

    >>> env = HomeGridEnv(observation="xy", max_episode_steps=2)
    >>> env.reset(seed=1)[0].tolist()
    [14, 13]
    >>> env.step(0)[3], env.step(0)[3]
    (False, True)
    """

    metadata = {"render_modes": ["ansi", "rgb_array", "human"], "render_fps": 4}

    def __init__(self, map_path: str | Path | None = None, objects_path: str | Path | None = None,
                 *, house: House | None = None, observation: str = "index",
                 max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS,
                 render_mode: str | None = None, cell_pixels: int = 16) -> None:
        if observation not in OBSERVATIONS:
            raise HomeGridError(f"expected observation 'index' or 'xy', got {observation!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise HomeGridError(f"expected render_mode 'ansi', 'rgb_array', 'human' or None, got {render_mode!r}")
        _check_limit(max_episode_steps)
        self.house = house if house is not None else load_house(map_path, objects_path)
        self.observation = observation
        #: The env's own step limit (``None``: only a wrapper truncates).
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.render_mode = render_mode
        self.cell_pixels = int(cell_pixels)
        w = self.world
        self.action_space = spaces.Discrete(4)
        if observation == "index":
            self.observation_space = spaces.Discrete(w.num_cells)
        else:
            self.observation_space = spaces.MultiDiscrete(np.array([w.width, w.height], dtype=np.int64))
        self._cell: int = w.start
        self._t: int = 0
        self._fig: Any = None

    # --- the pinned attributes -------------------------------------------------------
    @property
    def world(self) -> World:
        """The dynamics as arrays (:class:`~homegrid.world.World`).

        >>> HomeGridEnv().world.next_cell.shape
        (609, 4)
        """
        return self.house.world

    @property
    def catalogue(self) -> Catalogue:
        """The objects of the house (:class:`~homegrid.catalogue.Catalogue`).

        >>> HomeGridEnv().catalogue["stove"].letter
        'Y'
        """
        return self.house.catalogue

    @property
    def start(self) -> int:
        """The start cell index (``world.start``).

        >>> HomeGridEnv().start
        391
        """
        return self.house.world.start

    @property
    def cell(self) -> int:
        """The agent's current cell index.

        >>> env = HomeGridEnv(); _ = env.reset(seed=0); _ = env.step(0); env.cell
        362
        """
        return self._cell

    @property
    def elapsed_steps(self) -> int:
        """Steps taken since the last reset.

        >>> env = HomeGridEnv(); _ = env.reset(seed=0); _ = env.step(0); env.elapsed_steps
        1
        """
        return self._t

    # --- gymnasium API ---------------------------------------------------------------
    def _obs(self) -> Any:
        if self.observation == "index":
            return int(self._cell)
        return np.array(self.world.xy(self._cell), dtype=np.int64)

    def _info(self) -> dict[str, Any]:
        return {"propositions": tuple(sorted(self.world.label(self._cell))),
                "cell": int(self._cell), "xy": self.world.xy(self._cell)}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Put the agent on the start cell (or ``options["start"]``, a cell index or ``(x, y)``).

        >>> HomeGridEnv().reset(seed=0, options={"start": (1, 3)})
        (88, {'propositions': ('fridge',), 'cell': 88, 'xy': (1, 3)})
        """
        super().reset(seed=seed)
        start = self.world.start
        if options and options.get("start") is not None:
            start = self._cell_of(options["start"])
        self._cell = start
        self._t = 0
        if self.render_mode == "human":
            self.render()
        return self._obs(), self._info()

    def _cell_of(self, where: Any) -> int:
        w = self.world
        if isinstance(where, (tuple, list, np.ndarray)) and len(where) == 2:
            x, y = (int(v) for v in where)
            ok = 0 <= x < w.width and 0 <= y < w.height
            cell = w.cell_index(x, y) if ok else -1
        else:
            cell = int(where)
        if not (0 <= cell < w.num_cells) or not w.is_floor[cell]:
            raise HomeGridError(f"expected a start on a floor cell, got {where!r}")
        return cell

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Move one cell (walls stay put); reward 0; truncated after max_episode_steps.

        >>> env = HomeGridEnv(); _ = env.reset(seed=0, options={"start": (1, 4)})
        >>> env.step(0)                      # up, onto the fridge
        (88, 0.0, False, False, {'propositions': ('fridge',), 'cell': 88, 'xy': (1, 3)})
        >>> env.step(3)[0]                   # left is a wall: stay put
        88
        """
        try:
            a = int(action)
        except (TypeError, ValueError):
            a = -1
        if a not in (0, 1, 2, 3) or (np.ndim(action) != 0):
            raise HomeGridError(f"expected an action in 0..3, got {action!r}")
        self._cell = int(self.world.next_cell[self._cell, a])
        self._t += 1
        truncated = self.max_episode_steps is not None and self._t >= self.max_episode_steps
        if self.render_mode == "human":
            self.render()
        return self._obs(), 0.0, False, truncated, self._info()

    def render(self) -> str | np.ndarray | None:
        """``ansi``: text; ``rgb_array``: ``(H*p, W*p, 3)`` uint8; ``human``: a matplotlib window.

        >>> env = HomeGridEnv(render_mode="rgb_array", cell_pixels=2); _ = env.reset(seed=0)
        >>> env.render().shape
        (42, 58, 3)
        """
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode=... to make().")
            return None
        if self.render_mode == "ansi":
            return _render.ansi(self.world, self._cell)
        if self.render_mode == "rgb_array":
            return _render.rgb(self.world, self._cell, cell_pixels=self.cell_pixels)
        return self._render_human()

    def _render_human(self) -> None:
        import matplotlib
        import matplotlib.pyplot as plt

        if self._fig is None:  # draw the house once; later frames only move the agent
            self._fig, ax = plt.subplots(figsize=(self.world.width * 0.3, self.world.height * 0.3))
            _render.draw(ax, self.world)
            (self._agent_artist,) = ax.plot([], [], marker="o", markersize=7, color="tab:red")
        x, y = self.world.xy(self._cell)
        self._agent_artist.set_data([x], [y])
        if matplotlib.get_backend().lower() != "agg":  # Agg has no window to update
            self._fig.canvas.draw_idle()
            plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self) -> None:
        """Close the ``human`` window, if any.

        >>> HomeGridEnv().close()
        """
        if self._fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self._fig)
            self._fig = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_fig"] = None
        state.pop("_agent_artist", None)
        return state


def make(map_path: str | Path | None = None, objects_path: str | Path | None = None, *,
         max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS, **kwargs: Any) -> gym.Env:
    """``gymnasium.make("HomeGrid-v0", ...)``: the default house, or the one in the given files.

    Keyword arguments go to :class:`HomeGridEnv` (``observation``, ``render_mode``,
    ``cell_pixels``, ``house``); ``max_episode_steps`` sets the ``TimeLimit`` and
    ``env.unwrapped.max_episode_steps``; ``None`` means no time limit (no ``TimeLimit``
    wrapper, ``env.unwrapped.max_episode_steps is None``).

    >>> env = make(max_episode_steps=10)
    >>> env.unwrapped.start, len(env.unwrapped.catalogue), env.unwrapped.max_episode_steps
    (391, 44, 10)
    >>> endless = make(max_episode_steps=None)
    >>> _ = endless.reset(seed=0)
    >>> any(endless.step(0)[3] for _ in range(1000)), endless.unwrapped.max_episode_steps
    (False, None)
    """
    _check_limit(max_episode_steps)
    # gymnasium.make reads None as "the registered limit" and -1 as "no TimeLimit"
    env = gym.make("HomeGrid-v0", map_path=map_path, objects_path=objects_path,
                   max_episode_steps=-1 if max_episode_steps is None else int(max_episode_steps), **kwargs)
    env.unwrapped.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
    return env


def load_map(text: str, objects: str, *, map_source: str = "<map>", objects_source: str = "<objects>",
             **kwargs: Any) -> gym.Env:
    """``gymnasium.make("HomeGrid-v0", ...)`` of a map and an objects file given as strings.

    ``map_source``/``objects_source`` name the strings in error messages; the other
    keyword arguments are those of :func:`make` (``max_episode_steps=None``: no limit).
    A leading UTF-8 byte-order mark and Windows line ends (``\\r\\n``) are accepted.

    >>> env = load_map("#####\\n#@.C#\\n#####\\n",
    ...     '[[object]]\\nname = "cup"\\nletter = "C"\\nzone = "kitchen"\\ndescription = "A cup."\\n')
    >>> w = env.unwrapped.world
    >>> w.label(w.cell_index(3, 1)), env.unwrapped.catalogue.names
    (frozenset({'cup'}), ('cup',))
    """
    house = load_map_text(text, objects, map_source=map_source, objects_source=objects_source)
    return make(house=house, **kwargs)


__all__ = ["HomeGridEnv", "make", "load_map", "DEFAULT_MAX_EPISODE_STEPS"]
