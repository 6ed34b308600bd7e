"""Minigrid through a labeller, with image observations and layouts that change every reset (extra ``minigrid``).

- :func:`minigrid_labeller` reads the propositions from what the agent sees, Minigrid's
  egocentric ``image`` (7 x 7 x 3: object, colour, state; the agent at the bottom middle,
  what it carries drawn in its own cell), and from the step's outcome (a labeller of the
  four-parameter form, :mod:`ltlaux.envs.labelling`):

  - ``key``: the agent carries a key; ``door``: a door in view is open; ``goal``: the step
    reached the goal (the episode ends with a positive reward);
  - ``<colour>_<type>``: an object the agent carries or faces (``red_ball``, ``blue_key``).

  ``minigrid_labeller.propositions`` is the set of every name it can give.

  Use it with any Minigrid env: ``--env minigrid:MiniGrid-DoorKey-5x5-v0 --labeller
  ltlaux.envs.minigrid:minigrid_labeller --learner deep`` (``minigrid:`` imports the package,
  which registers the envs).
- :class:`MinigridState` is a wrapper for the tabular learner: the observation becomes the
  agent's position and direction, what it carries and where the doors, keys and goal are
  (a small integer vector the tables can index), and ``info["propositions"]`` the same
  propositions read from the env's own state (so the default labeller reads them):
  ``--wrapper ltlaux.envs.minigrid:MinigridState``.
- :class:`CategoricalImage` is a wrapper for the deep learner: the image's values are
  unchanged, but its space becomes a ``MultiDiscrete`` of Minigrid's code sizes (11
  objects, 6 colours, 3 states per cell), so that the network reads every cell's object,
  colour and state one-hot (:class:`~ltlaux.learning.deep.features.MultiOneHot`, an MLP)
  instead of as three numbers through a CNN: ``--wrapper ltlaux.envs.minigrid:CategoricalImage``.

>>> import numpy as np
>>> view = np.zeros((7, 7, 3), dtype=np.uint8); view[:, :, 0] = 1            # empty cells
>>> view[3, 6] = (5, 4, 0); view[3, 5] = (4, 2, 0)                            # carrying a yellow key, facing an open blue door
>>> sorted(minigrid_labeller({"image": view}, {}, 0.0, False))
['blue_door', 'door', 'key', 'yellow_key']
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["CategoricalImage", "MinigridState", "minigrid_labeller"]

# Minigrid's encoding (minigrid.core.constants), copied so that labelling needs no import
_OBJECTS = ("unseen", "empty", "wall", "floor", "door", "key", "ball", "box", "goal", "lava", "agent")
_COLOURS = ("red", "green", "blue", "purple", "yellow", "grey")
_STATES = ("open", "closed", "locked")
_CARRIABLE = {"key", "ball", "box"}
_DOOR, _OPEN = _OBJECTS.index("door"), 0


def _name(code: np.ndarray) -> str | None:
    kind = _OBJECTS[int(code[0])] if int(code[0]) < len(_OBJECTS) else "unseen"
    if kind in ("unseen", "empty", "wall", "floor", "agent"):
        return None
    colour = _COLOURS[int(code[1])] if int(code[1]) < len(_COLOURS) else "grey"
    return f"{colour}_{kind}"


def minigrid_labeller(obs: Any, info: Mapping[str, Any], reward: float, terminated: bool) -> frozenset[str]:
    """The propositions of a Minigrid step from its egocentric image (see the module docstring).

    >>> import numpy as np
    >>> view = np.ones((7, 7, 3), dtype=np.uint8)
    >>> sorted(minigrid_labeller({"image": view}, {}, 0.9, True)), minigrid_labeller(view, {}, 0.0, False)
    (['goal'], frozenset())
    """
    image = np.asarray(obs["image"] if isinstance(obs, Mapping) else obs)
    width = image.shape[0]
    me, front = image[width // 2, image.shape[1] - 1], image[width // 2, image.shape[1] - 2]
    out: set[str] = set()
    carried = _name(me)
    if carried is not None and carried.split("_", 1)[1] in _CARRIABLE:
        out.add(carried)
        if carried.endswith("_key"):
            out.add("key")
    faced = _name(front)
    if faced is not None:
        out.add(faced)
    doors = image[:, :, 0] == _DOOR
    if np.any(doors & (image[:, :, 2] == _OPEN)):
        out.add("door")
    if terminated and reward > 0:
        out.add("goal")
    return frozenset(out)


#: Every name :func:`minigrid_labeller` can give (the probe for unknown task names trusts them)
minigrid_labeller.propositions = frozenset(  # type: ignore[attr-defined]
    {"key", "door", "goal"} | {f"{c}_{k}" for c in _COLOURS for k in ("door", "key", "ball", "box", "goal", "lava")})


class MinigridState:
    """A Minigrid env seen through its state, for the tabular learner: a small integer vector
    as the observation and the propositions in ``info["propositions"]``.

    The observation is ``(x, y, direction, carried type, carried colour)``, then ``(x, y,
    state)`` of the first three doors (state 0 open, 1 closed, 2 locked; ``(0, 0, 1)`` when
    absent), ``(x, y)`` of the first two keys, balls or boxes on the floor (``(0, 0)`` when
    carried or absent) and ``(x, y)`` of the goal: the layout, which changes every reset,
    is part of the state, so that the tables see a Markov world. The propositions are
    :func:`minigrid_labeller`'s, read from the env itself: ``key`` (carrying a key), ``door``
    (a door of the grid is open), ``goal`` (on the goal), ``<colour>_<type>`` (carried or
    faced).

    >>> from ltlaux.envs.loading import make_env
    >>> env = MinigridState(make_env("minigrid:MiniGrid-DoorKey-5x5-v0"))
    >>> obs, info = env.reset(seed=0)
    >>> obs.tolist(), info["propositions"], env.observation_space.contains(obs)
    ([1, 3, 2, 1, 0, 2, 1, 2, 0, 0, 1, 0, 0, 1, 1, 2, 0, 0, 3, 3], (), True)
    """

    def __new__(cls, env: Any) -> Any:
        import gymnasium as gym

        class _MinigridState(gym.Wrapper):
            __doc__ = cls.__doc__

            def __init__(self, env: Any) -> None:
                super().__init__(env)
                u = env.unwrapped
                w, h = u.width, u.height
                self.observation_space = gym.spaces.MultiDiscrete(
                    [w, h, 4, len(_OBJECTS), len(_COLOURS)] + [w, h, 3] * 3 + [w, h] * 2 + [w, h])

            def _state(self) -> tuple[np.ndarray, frozenset[str]]:
                u = self.env.unwrapped
                x, y = (int(v) for v in u.agent_pos)
                carrying = u.carrying
                carried = [_OBJECTS.index(carrying.type), _COLOURS.index(carrying.color)] if carrying else [1, 0]
                doors: list[int] = []
                things: list[int] = []
                goal = [0, 0]
                any_open = False
                for i, o in enumerate(u.grid.grid):
                    if o is None:
                        continue
                    ox, oy = i % u.width, i // u.width
                    if o.type == "door":
                        any_open = any_open or o.is_open
                        if len(doors) < 9:
                            doors += [ox, oy, 0 if o.is_open else 2 if o.is_locked else 1]
                    elif o.type in _CARRIABLE and len(things) < 4:
                        things += [ox, oy]
                    elif o.type == "goal":
                        goal = [ox, oy]
                doors += [0, 0, 1] * ((9 - len(doors)) // 3)
                things += [0, 0] * ((4 - len(things)) // 2)
                props = set()
                if carrying is not None:
                    props.add(f"{carrying.color}_{carrying.type}")
                    if carrying.type == "key":
                        props.add("key")
                if any_open:
                    props.add("door")
                here = u.grid.get(x, y)
                if here is not None and here.type == "goal":
                    props.add("goal")
                fx, fy = (int(v) for v in u.front_pos)
                faced = u.grid.get(fx, fy) if 0 <= fx < u.width and 0 <= fy < u.height else None
                if faced is not None and faced.type not in ("wall", "floor"):
                    props.add(f"{faced.color}_{faced.type}")
                obs = np.array([x, y, int(u.agent_dir), *carried, *doors, *things, *goal], dtype=np.int64)
                return obs, frozenset(props)

            def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
                _, info = self.env.reset(seed=seed, options=options)
                obs, props = self._state()
                return obs, {**info, "propositions": tuple(sorted(props))}

            def step(self, action: Any) -> Any:
                _, reward, terminated, truncated, info = self.env.step(action)
                obs, props = self._state()
                return obs, reward, terminated, truncated, {**info, "propositions": tuple(sorted(props))}

        return _MinigridState(env)


#: The number of codes of each channel of a Minigrid image cell: object, colour, state
CODE_SIZES: tuple[int, int, int] = (len(_OBJECTS), len(_COLOURS), len(_STATES))


class CategoricalImage:
    """A wrapper for the deep learner: Minigrid's image, its values unchanged, declared a
    ``MultiDiscrete`` of :data:`CODE_SIZES` per cell (in a ``Dict`` observation, the
    ``image`` entry; or the observation itself, after ``ImgObsWrapper``), so that the
    learner's default features read every code one-hot
    (:class:`~ltlaux.learning.deep.features.MultiOneHot`, an MLP) rather than as numbers
    through a CNN. :func:`minigrid_labeller` reads the same values as before. A code outside
    its size (an env of another encoding) is an error at the step that gives it.

    >>> from ltlaux.envs.loading import make_env
    >>> env = CategoricalImage(make_env("minigrid:MiniGrid-DoorKey-5x5-v0"))
    >>> space = env.observation_space["image"]; obs, _ = env.reset(seed=0)
    >>> type(space).__name__, space.nvec[0, 0].tolist(), space.contains(obs["image"])
    ('MultiDiscrete', [11, 6, 3], True)
    """

    def __new__(cls, env: Any) -> Any:
        import gymnasium as gym

        from ltlaux.errors import ConfigError

        space = env.observation_space
        entry = "image" if isinstance(space, gym.spaces.Dict) else None
        image = space[entry] if entry else space
        if not isinstance(image, gym.spaces.Box) or len(image.shape) != 3 or image.shape[2] != len(CODE_SIZES):
            raise ConfigError(f"expected a Minigrid image observation (a Box of shape (width, height, 3), or a Dict "
                              f"with an 'image' entry), got {space}")
        coded = gym.spaces.MultiDiscrete(np.broadcast_to(np.array(CODE_SIZES), image.shape).copy())

        class _CategoricalImage(gym.ObservationWrapper):
            __doc__ = cls.__doc__

            def __init__(self, env: Any) -> None:
                super().__init__(env)
                self.observation_space = gym.spaces.Dict({**space.spaces, entry: coded}) if entry else coded

            def observation(self, obs: Any) -> Any:
                view = np.asarray(obs[entry] if entry else obs)
                bad = view >= coded.nvec
                if bad.any():
                    x, y, c = (int(v) for v in np.argwhere(bad)[0])
                    raise ConfigError(f"expected Minigrid codes below {CODE_SIZES} (object, colour, state), got "
                                      f"{int(view[x, y, c])} in channel {c} at cell ({x}, {y}) of the image")
                return {**obs, entry: view} if entry else view

        return _CategoricalImage(env)
