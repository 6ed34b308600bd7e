"""Observation features: what the Q-network reads of an observation (a float32 vector).

A feature map is any callable ``features(obs) -> np.ndarray`` of shape ``(F,)``;
:func:`features_for` picks one from the observation space:

- ``Discrete(n)``: a one-hot vector of length ``n`` (HomeGrid's cell index);
- ``MultiDiscrete([n1, n2, ...])``: one one-hot per component, concatenated
  (HomeGrid's ``(x, y)``: ``W + H`` features);
- ``Box`` of rank 1 (or any rank with ``image=False``): the flattened values scaled to
  [-1, 1] by the bounds when they are finite, as they are otherwise (noisy coordinates);
- ``Box`` of rank 3 (an image, channels last, as Minigrid's 7 x 7 x 3 view or an Atari
  frame): :class:`Image`, read by a small convolutional network in the style of
  Stable-Baselines3's ``NatureCNN`` (its 8/4, 4/2, 3/1 stack for frames of 36 pixels or
  more; 2 x 2 convolutions for small views);
- ``Dict``: one feature map per entry (entries that are not numbers, such as ``Text`` or
  Minigrid's ``mission``, are skipped), concatenated (:class:`DictFeatures`).

What a feature map adds to the network is :meth:`Features.module` (a torch module: the
CNN of an image, identity otherwise), so that the network's first layers learn with the
rest; what the replay buffer stores is :meth:`Features.pack` of each observation (the
observation itself, or one flat array of a ``Dict``'s entries).

>>> import gymnasium as gym
>>> f = features_for(gym.spaces.MultiDiscrete([3, 2]))
>>> f(np.array([2, 0])).tolist(), f.dim
([0.0, 0.0, 1.0, 1.0, 0.0], 5)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError

__all__ = ["Features", "OneHot", "MultiOneHot", "Scaled", "Image", "DictFeatures", "ModuleFeatures", "CallableFeatures",
           "features_for", "FEATURE_KINDS"]

#: ``features_for(space, kind)``: ``"auto"`` (by the space, above), ``"cnn"`` (every image
#: and image entry through :class:`Image`; an error without one), ``"flat"`` (images too are
#: flattened and scaled, an MLP reads them).
FEATURE_KINDS: tuple[str, ...] = ("auto", "cnn", "flat")


class Features:
    """Base of the built-in feature maps: ``dim`` and ``__call__(obs) -> float32 (dim,)``.

    >>> OneHot(3)(1).tolist(), OneHot(3).dim
    ([0.0, 1.0, 0.0], 3)
    """

    dim: int
    #: ``k > 0``: every feature vector is ``k`` ones and zeros elsewhere, and
    #: :meth:`indices` gives the positions of the ones (the network then looks the first
    #: layer up instead of multiplying by the one-hot vector, which is the same function)
    hot: int = 0

    def __call__(self, obs: Any) -> np.ndarray:
        raise NotImplementedError

    def indices(self, observations: Any) -> np.ndarray:
        """Positions of the ones, ``int64 (N, hot)`` (only when :attr:`hot` > 0).

        >>> OneHot(5).indices(np.array([3, 1])).tolist(), MultiOneHot((2, 3)).indices(np.array([[1, 2]])).tolist()
        ([[3], [1]], [[1, 4]])
        """
        raise NotImplementedError

    def batch(self, observations: Any) -> np.ndarray:
        """Features of several observations (a sequence or an array stacked on axis 0), ``float32 (N, dim)``
        (``(N, *input_shape)`` for a map with a :meth:`module`).

        >>> OneHot(2).batch(np.array([0, 1])).tolist()
        [[1.0, 0.0], [0.0, 1.0]]
        """
        return np.stack([self(o) for o in observations]).astype(np.float32)

    def pack(self, obs: Any) -> np.ndarray:
        """What the replay buffer stores of ``obs`` (the observation itself by default; packed
        observations are what :meth:`batch` reads).

        >>> OneHot(3).pack(2).tolist()
        2
        """
        return np.asarray(obs)

    @property
    def input_shape(self) -> tuple[int, ...]:
        """The shape of one row of :meth:`batch` (``(dim,)`` unless a :meth:`module` reads it).

        >>> Image((7, 7, 3)).input_shape, OneHot(4).input_shape
        ((7, 7, 3), (4,))
        """
        return (int(self.dim),)

    #: whether :meth:`module` gives a module (a CNN, your own); the network then runs it first
    has_module: bool = False

    def module(self, generator: Any) -> Any:
        """The torch module between :meth:`batch` and the network's first layer, ``(N, *input_shape)
        -> (N, dim)``, initialised from ``generator`` (a ``torch.Generator``); ``None``: the identity.

        >>> OneHot(3).module(None) is None, OneHot(3).has_module, Image((3, 3, 1)).has_module
        (True, False, True)
        """
        return None


@dataclass
class OneHot(Features):
    """One-hot of an integer observation in ``[0, n)``.

    >>> OneHot(4)(3).tolist()
    [0.0, 0.0, 0.0, 1.0]
    """

    n: int
    hot: int = 1

    @property
    def dim(self) -> int:  # type: ignore[override]
        """``n``."""
        return int(self.n)

    def indices(self, observations: Any) -> np.ndarray:
        """``int64 (N, 1)``: the observations themselves."""
        return np.asarray(observations, dtype=np.int64).reshape(-1, 1)

    def __call__(self, obs: Any) -> np.ndarray:
        out = np.zeros(self.n, dtype=np.float32)
        out[int(obs)] = 1.0
        return out

    def batch(self, observations: Any) -> np.ndarray:
        """Vectorised: ``float32 (N, n)``.

        >>> OneHot(3).batch(np.array([2, 0])).tolist()
        [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]
        """
        idx = np.asarray(observations, dtype=np.int64).reshape(-1)
        out = np.zeros((idx.shape[0], self.n), dtype=np.float32)
        out[np.arange(idx.shape[0]), idx] = 1.0
        return out


@dataclass
class MultiOneHot(Features):
    """One one-hot per component of an integer vector, concatenated.

    >>> MultiOneHot((2, 3))(np.array([1, 2])).tolist()
    [0.0, 1.0, 0.0, 0.0, 1.0]
    """

    sizes: tuple[int, ...]

    def __post_init__(self) -> None:
        self.sizes = tuple(int(n) for n in self.sizes)
        self._offsets = np.cumsum((0,) + self.sizes[:-1]).astype(np.int64)
        self.hot = len(self.sizes)

    def indices(self, observations: Any) -> np.ndarray:
        """``int64 (N, components)``: each component offset into the concatenation."""
        return np.asarray(observations, dtype=np.int64).reshape(-1, len(self.sizes)) + self._offsets

    @property
    def dim(self) -> int:  # type: ignore[override]
        """The sum of the component sizes."""
        return int(sum(self.sizes))

    def __call__(self, obs: Any) -> np.ndarray:
        out = np.zeros(self.dim, dtype=np.float32)
        out[self._offsets + np.asarray(obs, dtype=np.int64).reshape(-1)] = 1.0
        return out

    def batch(self, observations: Any) -> np.ndarray:
        """Vectorised: ``float32 (N, dim)``.

        >>> MultiOneHot((2, 2)).batch(np.array([[0, 1], [1, 0]])).tolist()
        [[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0]]
        """
        idx = np.asarray(observations, dtype=np.int64).reshape(-1, len(self.sizes)) + self._offsets
        out = np.zeros((idx.shape[0], self.dim), dtype=np.float32)
        np.put_along_axis(out, idx, 1.0, axis=1)
        return out


@dataclass
class Scaled(Features):
    """A flattened real vector, affinely mapped from ``[low, high]`` to ``[-1, 1]``
    (components with an infinite bound are passed through).

    >>> Scaled(np.array([0.0, 0.0]), np.array([10.0, np.inf]))(np.array([5.0, 3.0])).tolist()
    [0.0, 3.0]
    """

    low: np.ndarray
    high: np.ndarray

    def __post_init__(self) -> None:
        low = np.asarray(self.low, dtype=np.float64).reshape(-1)
        high = np.asarray(self.high, dtype=np.float64).reshape(-1)
        finite = np.isfinite(low) & np.isfinite(high) & (high > low)
        self._centre = np.where(finite, (low + high) / 2, 0.0)
        self._half = np.where(finite, (high - low) / 2, 1.0)

    @property
    def dim(self) -> int:  # type: ignore[override]
        """The number of components."""
        return int(self._centre.shape[0])

    def __call__(self, obs: Any) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64).reshape(-1)
        return ((x - self._centre) / self._half).astype(np.float32)

    def batch(self, observations: Any) -> np.ndarray:
        """Vectorised: ``float32 (N, dim)``.

        >>> Scaled(np.array([0.0]), np.array([2.0])).batch(np.array([[0.0], [2.0]])).tolist()
        [[-1.0], [1.0]]
        """
        x = np.asarray(observations, dtype=np.float64).reshape(-1, self.dim)
        return ((x - self._centre) / self._half).astype(np.float32)


def _init_uniform(module: Any, generator: Any) -> None:
    """PyTorch's default initialisation of every ``Linear`` and ``Conv2d`` (uniform in
    +-1/sqrt(fan in)), drawn from ``generator`` instead of torch's global state."""
    import math

    import torch
    from torch import nn

    with torch.no_grad():
        for m in module.modules():
            if isinstance(m, (nn.Linear, nn.Conv2d)):
                fan_in = int(np.prod(m.weight.shape[1:]))
                bound = 1.0 / math.sqrt(fan_in)
                m.weight.uniform_(-bound, bound, generator=generator)
                if m.bias is not None:
                    m.bias.uniform_(-bound, bound, generator=generator)


#: Frames at least this many pixels on their short side get NatureCNN's 8/4, 4/2, 3/1 stack.
NATURE_MIN_SIDE = 36
#: Smaller views at least this wide get the Minigrid baselines' network (with its max-pool).
POOL_MIN_SIDE = 7


@dataclass
class Image(Features):
    """An image ``(H, W, C)`` (channels last, as Gymnasium and Minigrid give them), scaled by
    ``scale`` and read by a convolutional network (:meth:`module`):

    - frames of at least :data:`NATURE_MIN_SIDE` pixels a side: NatureCNN (Mnih et al.
      2015; Stable-Baselines3's ``NatureCNN``): 32 8 x 8 filters stride 4, 64 4 x 4 stride
      2, 64 3 x 3 stride 1;
    - small views of at least :data:`POOL_MIN_SIDE` a side (Minigrid's 7 x 7 x 3): the
      network of the Minigrid baselines (``rl-starter-files``): a 2 x 2 convolution of 16
      filters, a 2 x 2 max-pool, 2 x 2 convolutions of 32 and 64 filters (64 features from
      a 7 x 7 view);
    - smaller views: up to three 2 x 2 convolutions of 16, 32 and 64 filters, no pool.

    ``dim`` is the flattened output of the convolutions; the network's first layer reads it.
    ``scale`` multiplies the raw values (default 1: Minigrid's codes are small integers;
    ``1/255`` for pixels).

    >>> f = Image((7, 7, 3)); f.dim, f.batch(np.ones((2, 7, 7, 3), dtype=np.uint8)).shape
    (64, (2, 7, 7, 3))
    >>> Image((84, 84, 4), scale=1 / 255).dim
    3136
    """

    shape: tuple[int, ...]
    scale: float = 1.0
    has_module: bool = True

    def __post_init__(self) -> None:
        self.shape = tuple(int(n) for n in self.shape)
        if len(self.shape) != 3 or min(self.shape) < 1:
            raise ConfigError(f"expected an image shape (height, width, channels), got {self.shape}")

    def _layers(self) -> list[tuple[int, int, int]]:
        """``(filters, kernel, stride)`` of each convolution; ``(0, 2, 2)`` is a 2 x 2 max-pool."""
        h, w, _ = self.shape
        side = min(h, w)
        if side >= NATURE_MIN_SIDE:
            return [(32, 8, 4), (64, 4, 2), (64, 3, 1)]
        if side >= POOL_MIN_SIDE:
            return [(16, 2, 1), (0, 2, 2), (32, 2, 1), (64, 2, 1)]
        return [(16, 2, 1), (32, 2, 1), (64, 2, 1)][:max(0, min(3, side - 1))]

    @property
    def dim(self) -> int:  # type: ignore[override]
        """Filters x height x width after the convolutions."""
        h, w, c = self.shape
        for filters, k, stride in self._layers():
            h, w, c = (h - k) // stride + 1, (w - k) // stride + 1, (filters or c)
        return int(h * w * c)

    @property
    def input_shape(self) -> tuple[int, ...]:
        """``(H, W, C)``."""
        return self.shape

    def __call__(self, obs: Any) -> np.ndarray:
        return (np.asarray(obs, dtype=np.float32) * np.float32(self.scale)).reshape(self.shape)

    def batch(self, observations: Any) -> np.ndarray:
        """``float32 (N, H, W, C)``, scaled.

        >>> Image((2, 2, 1), scale=0.5).batch(np.full((1, 2, 2, 1), 4)).reshape(-1).tolist()
        [2.0, 2.0, 2.0, 2.0]
        """
        x = np.asarray(observations, dtype=np.float32).reshape(-1, *self.shape)
        return x * np.float32(self.scale) if self.scale != 1.0 else x

    def module(self, generator: Any) -> Any:
        """The convolutions (channels last in, flat out), initialised from ``generator``.

        >>> import torch
        >>> m = Image((7, 7, 3)).module(torch.Generator().manual_seed(0)); m(torch.zeros(2, 7, 7, 3)).shape
        torch.Size([2, 64])
        """
        from torch import nn

        from ltlaux.learning.deep.network import ChannelsFirst

        layers: list[Any] = [ChannelsFirst()]
        channels = self.shape[2]
        for filters, k, stride in self._layers():
            if filters == 0:
                layers.append(nn.MaxPool2d(k, stride))
                continue
            layers += [nn.Conv2d(channels, filters, k, stride), nn.ReLU()]
            channels = filters
        layers.append(nn.Flatten())
        net = nn.Sequential(*layers)
        _init_uniform(net, generator)
        return net


class DictFeatures(Features):
    """A ``Dict`` observation: one feature map per entry (in the space's key order), their
    outputs concatenated. The buffer stores one flat array of the entries (:meth:`pack`:
    ``uint8`` when every entry fits, else ``float32``); :meth:`module` splits it again and
    runs each entry's own module (the CNN of an image).

    >>> import gymnasium as gym
    >>> space = gym.spaces.Dict({"image": gym.spaces.Box(0, 255, (7, 7, 3), np.uint8),
    ...                          "direction": gym.spaces.Discrete(4), "mission": gym.spaces.Text(20)})
    >>> f = features_for(space); sorted(f.parts), f.dim, f.pack(space.sample()).shape
    (['direction', 'image'], 68, (148,))
    """

    def __init__(self, parts: dict[str, Features], shapes: dict[str, tuple[int, ...]], small: bool) -> None:
        self.parts = dict(parts)
        self.shapes = {k: tuple(int(n) for n in shapes[k]) for k in self.parts}
        self.sizes = {k: int(np.prod(self.shapes[k], dtype=np.int64)) for k in self.parts}
        self.dtype = np.uint8 if small else np.float32
        self.has_module = any(f.has_module for f in self.parts.values())

    @property
    def dim(self) -> int:  # type: ignore[override]
        """The sum of the entries' dims."""
        return int(sum(f.dim for f in self.parts.values()))

    @property
    def input_shape(self) -> tuple[int, ...]:
        """``(sum of the entries' flattened inputs,)``."""
        return (int(sum(int(np.prod(f.input_shape)) for f in self.parts.values())),)

    def pack(self, obs: Any) -> np.ndarray:
        """The entries, flattened and concatenated (text entries left out).

        >>> import gymnasium as gym
        >>> f = features_for(gym.spaces.Dict({"a": gym.spaces.Discrete(3), "b": gym.spaces.MultiDiscrete([2, 2])}))
        >>> f.pack({"a": 2, "b": np.array([1, 0])}).tolist()
        [2, 1, 0]
        """
        try:
            return np.concatenate([np.asarray(obs[k], dtype=self.dtype).reshape(-1) for k in self.parts])
        except (KeyError, TypeError, IndexError) as exc:
            raise ConfigError(f"expected an observation with the entries {', '.join(self.parts)}, got "
                              f"{type(obs).__name__} ({type(exc).__name__}: {exc})") from None

    def _split(self, packed: Any) -> list[np.ndarray]:
        x = np.asarray(packed).reshape(-1, sum(self.sizes.values()))
        out, at = [], 0
        for k in self.parts:
            out.append(x[:, at:at + self.sizes[k]].reshape(-1, *self.shapes[k]))
            at += self.sizes[k]
        return out

    def __call__(self, obs: Any) -> np.ndarray:
        return self.batch(self.pack(obs)[None])[0]

    def batch(self, observations: Any) -> np.ndarray:
        """``float32 (N, input)``: each entry's :meth:`~Features.batch`, flattened, concatenated."""
        parts = [f.batch(x).reshape(x.shape[0], -1) for f, x in zip(self.parts.values(), self._split(observations))]
        return np.concatenate(parts, axis=1).astype(np.float32, copy=False)

    def module(self, generator: Any) -> Any:
        """Splits the concatenated input, runs each entry's module (identity for one without), concatenates."""
        if not self.has_module:
            return None
        mods = {k: f.module(generator) for k, f in self.parts.items()}
        from ltlaux.learning.deep.network import SplitInputs

        return SplitInputs(list(mods.values()), [f.input_shape for f in self.parts.values()])


class ModuleFeatures(Features):
    """Your own torch module as the feature extractor: it reads the raw observations as
    ``float32 (N, *shape)`` and returns ``(N, dim)`` (``dim`` from one forward pass). Its
    parameters learn with the network; their initialisation is the module's own.

    >>> import torch
    >>> f = ModuleFeatures(torch.nn.Sequential(torch.nn.Flatten(), torch.nn.Linear(6, 5)), np.zeros((2, 3)))
    >>> f.dim, f.input_shape
    (5, (2, 3))
    """

    def __init__(self, module: Any, example: Any) -> None:
        import torch

        self._module = module
        self.has_module = True
        self._shape = tuple(np.asarray(example).shape)
        with torch.no_grad():
            out = module(torch.zeros((1, *self._shape), dtype=torch.float32))
        self.dim = int(np.prod(tuple(out.shape[1:])))

    @property
    def input_shape(self) -> tuple[int, ...]:
        """The observation's shape."""
        return self._shape

    def __call__(self, obs: Any) -> np.ndarray:
        return np.asarray(obs, dtype=np.float32)

    def batch(self, observations: Any) -> np.ndarray:
        """``float32 (N, *shape)``: the observations as they are."""
        return np.asarray(observations, dtype=np.float32).reshape(-1, *self._shape)

    def module(self, generator: Any) -> Any:
        """The module given (flattened after it)."""
        from torch import nn

        return nn.Sequential(self._module, nn.Flatten())


def _is_image(space: Any) -> bool:
    from gymnasium import spaces

    return isinstance(space, spaces.Box) and len(space.shape) == 3


def features_for(space: Any, kind: str = "auto") -> Features:
    """The default feature map of a Gymnasium observation space (see the module docstring).

    >>> import gymnasium as gym
    >>> features_for(gym.spaces.Discrete(5)).dim
    5
    >>> features_for(gym.spaces.Box(0, 255, (7, 7, 3), np.uint8)).dim, features_for(gym.spaces.Box(0, 1, (2,)), "cnn")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected an image observation (a Box of shape (height, width, channels), or a Dict with one) for features 'cnn', got Box(0.0, 1.0, (2,), float32)
    >>> features_for(gym.spaces.Text(4))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a Discrete, MultiDiscrete, Box or Dict observation space (or features=...), got Text
    """
    from gymnasium import spaces

    if kind not in FEATURE_KINDS:
        raise ConfigError(f"expected features one of {', '.join(FEATURE_KINDS)}, got {kind!r}")
    if kind == "cnn":
        entries = space.spaces.values() if isinstance(space, spaces.Dict) else [space]
        if not any(_is_image(s) for s in entries):
            raise ConfigError("expected an image observation (a Box of shape (height, width, channels), or a Dict "
                              f"with one) for features 'cnn', got {space}")
    if isinstance(space, spaces.Dict):
        numeric = (spaces.Discrete, spaces.MultiDiscrete, spaces.Box, spaces.Dict)
        parts = {k: features_for(s, "auto" if kind == "cnn" else kind)
                 for k, s in space.spaces.items() if isinstance(s, numeric)}
        if not parts:
            raise ConfigError(f"expected a Dict observation space with a Discrete, MultiDiscrete or Box entry, got {space}")
        shapes = {k: tuple(space.spaces[k].shape or ()) for k in parts}
        small = all(_fits_uint8(space.spaces[k]) for k in parts)
        return DictFeatures(parts, shapes, small)
    if _is_image(space) and kind != "flat":
        return Image(tuple(space.shape))
    if isinstance(space, spaces.Discrete):
        if int(space.start) != 0:
            raise ConfigError(f"expected a Discrete space starting at 0, got start {int(space.start)}")
        return OneHot(int(space.n))
    if isinstance(space, spaces.MultiDiscrete):
        return MultiOneHot(tuple(int(n) for n in np.asarray(space.nvec).reshape(-1)))
    if isinstance(space, spaces.Box):
        return Scaled(np.asarray(space.low), np.asarray(space.high))
    raise ConfigError(
        f"expected a Discrete, MultiDiscrete, Box or Dict observation space (or features=...), got {type(space).__name__}"
    )


def _fits_uint8(space: Any) -> bool:
    """Whether every value of ``space`` is an integer in [0, 255] (stored as ``uint8``)."""
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        return int(space.start) >= 0 and int(space.start) + int(space.n) <= 256
    if isinstance(space, spaces.MultiDiscrete):
        return int(np.max(space.nvec)) <= 256
    if isinstance(space, spaces.Box):
        return bool(np.issubdtype(space.dtype, np.integer) and np.all(space.low >= 0) and np.all(space.high <= 255))
    return False


class CallableFeatures(Features):
    """A user's ``obs -> vector`` function as a :class:`Features` (``dim`` from one call).

    >>> f = CallableFeatures(lambda obs: np.array([obs, obs ** 2]), example=3)
    >>> f.dim, f.batch([1, 2]).tolist()
    (2, [[1.0, 1.0], [2.0, 4.0]])
    """

    def __init__(self, fn: Callable[[Any], Any], example: Any) -> None:
        self.fn = fn
        self.dim = int(np.asarray(fn(example)).reshape(-1).shape[0])
        #: a ``Dict`` observation cannot be stored as an array: the buffer keeps ``fn(obs)``
        self.stores_output = isinstance(example, Mapping)

    def __call__(self, obs: Any) -> np.ndarray:
        return np.asarray(self.fn(obs), dtype=np.float32).reshape(-1)

    def pack(self, obs: Any) -> np.ndarray:
        """The observation (``fn(obs)`` for a ``Dict`` observation, which no array holds).

        >>> CallableFeatures(lambda o: [o["x"], 1.0], example={"x": 0.0}).pack({"x": 2.0}).tolist()
        [2.0, 1.0]
        """
        return self(obs) if self.stores_output else np.asarray(obs)

    def batch(self, observations: Any) -> np.ndarray:
        """``float32 (N, dim)``: ``fn`` of each (the stored outputs themselves for a ``Dict`` observation)."""
        if self.stores_output:
            return np.asarray(observations, dtype=np.float32).reshape(-1, self.dim)
        return super().batch(observations)
