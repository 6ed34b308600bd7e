"""Small example worlds for doctests, tests, notebooks and benchmarks, in one place.

- :func:`line_world`: cells in a row with a ``goal`` at the end, as exact arrays
  (:class:`~ltlaux.envs.arrays.ArrayWorld`; no Spot, no HomeGrid);
- :func:`kitchen` / :func:`kitchen_map`: the kitchen of the built-in house as a HomeGrid
  map of its own (its 14 objects, start in the middle of the room, the doors walled up): a
  house where the optimum is known and short, to check that the deep learner reaches it;
- :class:`NoisyXY`: ``(x, y)`` observations with Gaussian noise, a ``Box`` the tabular
  learner cannot index;
- :class:`Opaque`: an environment seen only through ``reset`` and ``step`` (no dynamics
  as arrays, as with a robot or a simulator);
- :class:`TwoStarts`: a corridor whose reset starts at one of two cells carrying
  different labels, drawn per episode: a task can depend on the start label.

>>> w = line_world(3)
>>> w.next_cell.tolist(), w.label_id.tolist(), w.letters
([[0, 1, 0, 0], [1, 2, 1, 0], [2, 2, 2, 1]], [0, 0, 1], (frozenset(), frozenset({'goal'})))
>>> env = kitchen()
>>> env.unwrapped.world.xy(env.unwrapped.start), len(env.unwrapped.catalogue)
((6, 4), 14)
"""

from __future__ import annotations

import tomllib
from typing import Any

import gymnasium as gym
import numpy as np

from ltlaux._check import check_int
from ltlaux.envs.arrays import ArrayWorld
from ltlaux.errors import ConfigError

__all__ = ["NoisyXY", "Opaque", "TwoStarts", "kitchen", "kitchen_map", "line_world"]


def line_world(n: int, start_label: str | None = None) -> ArrayWorld:
    """Cells ``0..n-1`` in a row, start at 0, object ``goal`` on the last cell.

    Actions: 0 up and 2 down stay put, 1 moves right, 3 moves left. With
    ``start_label`` the start cell carries that object (HomeGrid maps never put one on
    ``@``; the learner must still read it as the first letter of every trace).

    >>> w = line_world(4)
    >>> w.next_cell[:, 1].tolist(), w.next_cell[:, 3].tolist(), w.label_id.tolist(), w.start
    ([1, 2, 3, 3], [0, 0, 1, 2], [0, 0, 0, 1], 0)
    >>> k = line_world(3, start_label="key")
    >>> k.label_id.tolist(), k.letters[k.label_id[k.start]]
    ([2, 0, 1], frozenset({'key'}))
    """
    check_int("n", n, 2)
    if start_label is not None and (not isinstance(start_label, str) or start_label in ("", "goal")):
        raise ConfigError(f"expected start_label a non-empty object name other than 'goal', got {start_label!r}")
    next_cell = np.empty((n, 4), dtype=np.int32)
    for c in range(n):
        next_cell[c] = (c, min(c + 1, n - 1), c, max(c - 1, 0))
    label_id = np.zeros(n, dtype=np.int32)
    label_id[n - 1] = 1
    letters: tuple[frozenset[str], ...] = (frozenset(), frozenset({"goal"}))
    if start_label is not None:
        letters += (frozenset({start_label}),)
        label_id[0] = 2
    return ArrayWorld(next_cell, label_id, letters, 0)


def kitchen_map() -> tuple[str, str]:
    """``(map text, objects TOML text)`` of the kitchen (see :func:`kitchen`).

    >>> text, objects = kitchen_map()
    >>> print(text.splitlines()[4])
    #.....@....T#
    >>> objects.count("[[object]]")
    14
    """
    from homegrid.house import default_map_path, default_objects_path

    rows = default_map_path().read_text(encoding="utf-8-sig").split("\n\n")[0].splitlines()
    room = [list(r[:13]) for r in rows[:11]]
    for y, row in enumerate(room):
        for x, ch in enumerate(row):
            if ch == "+":
                room[y][x] = "#"                      # the doors to the hallway and the living room
    room[4][6] = "@"
    text = "\n".join("".join(r) for r in room) + "\n"
    letters = {ch for r in room for ch in r if ch.isalpha()}
    data = tomllib.loads(default_objects_path().read_text(encoding="utf-8-sig"))
    out = []
    for obj in data["object"]:
        if obj["letter"] in letters:
            lines = ["[[object]]"] + [f"{k} = {_toml_string(str(v))}" for k, v in obj.items()]
            out.append("\n".join(lines))
    return text, "\n\n".join(out) + "\n"


def _toml_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def kitchen(observation: str = "index", max_episode_steps: int | None = None, **kwargs: Any) -> gym.Env:
    """The kitchen of the built-in house as a HomeGrid environment (11 x 9 floor cells).

    >>> kitchen(observation="xy").observation_space
    MultiDiscrete([13 11])
    """
    import homegrid

    text, objects = kitchen_map()
    return homegrid.load_map(text, objects, map_source="<kitchen>", objects_source="<kitchen objects>",
                             observation=observation, max_episode_steps=max_episode_steps, **kwargs)


class NoisyXY(gym.ObservationWrapper):
    """``(x, y)`` plus Gaussian noise of standard deviation ``sigma`` (in cells), as float32.

    The noise comes from a ``numpy.random.Generator`` seeded by ``reset(seed=...)`` (or by
    ``seed`` before the first seeded reset). The wrapped environment must give ``(x, y)``
    observations (``observation="xy"``).

    >>> env = NoisyXY(kitchen(observation="xy"), sigma=0.3, seed=0)
    >>> obs, info = env.reset(seed=1)
    >>> obs.dtype, obs.shape, bool(np.abs(obs - np.array([6, 4])).max() < 2)
    (dtype('float32'), (2,), True)
    """

    def __init__(self, env: gym.Env, sigma: float = 0.3, seed: int = 0) -> None:
        super().__init__(env)
        self.sigma = float(sigma)
        nvec = np.asarray(env.observation_space.nvec, dtype=np.float32)
        self.observation_space = gym.spaces.Box(low=np.zeros(2, np.float32) - 1.0, high=nvec, dtype=np.float32)
        self.noise_rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        if seed is not None:
            self.noise_rng = np.random.default_rng(seed)
        return super().reset(seed=seed, options=options)

    def observation(self, observation: Any) -> np.ndarray:
        """The noisy coordinates."""
        xy = np.asarray(observation, dtype=np.float32)
        return (xy + self.sigma * self.noise_rng.standard_normal(2)).astype(np.float32)


class Opaque(gym.Env):
    """Only ``reset``, ``step`` and the spaces of another environment: no ``world``
    arrays behind it (``unwrapped`` is the opaque env itself).

    >>> env = Opaque(kitchen())
    >>> env.unwrapped is env, hasattr(env.unwrapped, "world"), env.reset(seed=0)[1]["propositions"]
    (True, False, ())
    """

    def __init__(self, env: gym.Env) -> None:
        self._inner = env
        self.observation_space = env.observation_space
        self.action_space = env.action_space

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        return self._inner.reset(seed=seed, options=options)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        return self._inner.step(action)


class TwoStarts(gym.Env):
    """A corridor of ``n`` cells (actions 0 left, 1 right) whose reset starts at cell ``n // 2 - 1``
    (labelled ``red``) or ``n // 2 + 1`` (``blue``), drawn from the env's generator each episode;
    the ends are ``left`` (cell 0) and ``right`` (cell ``n - 1``). The observation is the cell,
    the propositions are in ``info["propositions"]``; nothing ends an episode but a time limit.

    With the task ``(red & F right) | (blue & F left)`` the way to go from the middle cell
    depends on where the episode started, which only the automaton state remembers.

    >>> env = TwoStarts(7)
    >>> sorted({env.reset(seed=s)[1]["propositions"] for s in range(6)})
    [('blue',), ('red',)]
    >>> env.reset(seed=0)[0], [env.step(1)[4]["propositions"] for _ in range(4)]
    (2, [(), ('blue',), (), ('right',)])
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, n: int = 7) -> None:
        check_int("n", n, 5)
        self.n = int(n)
        self.observation_space = gym.spaces.Discrete(self.n)
        self.action_space = gym.spaces.Discrete(2)
        self.cell = self.n // 2

    def _labels(self) -> tuple[str, ...]:
        names = {0: "left", self.n - 1: "right", self.n // 2 - 1: "red", self.n // 2 + 1: "blue"}
        return (names[self.cell],) if self.cell in names else ()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self.cell = self.n // 2 + (1 if self.np_random.random() < 0.5 else -1)
        return self.cell, {"propositions": self._labels()}

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
        self.cell = min(self.n - 1, max(0, self.cell + (1 if int(action) == 1 else -1)))
        return self.cell, 0.0, False, False, {"propositions": self._labels()}
