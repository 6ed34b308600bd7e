"""Observation features: what the Q-network reads of an observation (a float32 vector).

A feature map is any callable ``features(obs) -> np.ndarray`` of shape ``(F,)``;
:func:`features_for` picks one from the observation space:

- ``Discrete(n)``: a one-hot vector of length ``n`` (HomeGrid's cell index);
- ``MultiDiscrete([n1, n2, ...])``: one one-hot per component, concatenated
  (HomeGrid's ``(x, y)``: ``W + H`` features);
- ``Box``: the flattened values scaled to [-1, 1] by the bounds when they are finite,
  as they are otherwise (noisy coordinates, images).

>>> import gymnasium as gym
>>> f = features_for(gym.spaces.MultiDiscrete([3, 2]))
>>> f(np.array([2, 0])).tolist(), f.dim
([0.0, 0.0, 1.0, 1.0, 0.0], 5)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError

__all__ = ["Features", "OneHot", "MultiOneHot", "Scaled", "CallableFeatures", "features_for"]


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
        """Features of several observations (a sequence or an array stacked on axis 0), ``float32 (N, dim)``.

        >>> OneHot(2).batch(np.array([0, 1])).tolist()
        [[1.0, 0.0], [0.0, 1.0]]
        """
        return np.stack([self(o) for o in observations]).astype(np.float32)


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


def features_for(space: Any) -> Features:
    """The default feature map of a Gymnasium observation space (see the module docstring).

    >>> import gymnasium as gym
    >>> features_for(gym.spaces.Discrete(5)).dim
    5
    >>> features_for(gym.spaces.Text(4))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a Discrete, MultiDiscrete or Box observation space (or features=...), got Text
    """
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        if int(space.start) != 0:
            raise ConfigError(f"expected a Discrete space starting at 0, got start {int(space.start)}")
        return OneHot(int(space.n))
    if isinstance(space, spaces.MultiDiscrete):
        return MultiOneHot(tuple(int(n) for n in np.asarray(space.nvec).reshape(-1)))
    if isinstance(space, spaces.Box):
        return Scaled(np.asarray(space.low), np.asarray(space.high))
    raise ConfigError(
        f"expected a Discrete, MultiDiscrete or Box observation space (or features=...), got {type(space).__name__}"
    )


class CallableFeatures(Features):
    """A user's ``obs -> vector`` function as a :class:`Features` (``dim`` from one call).

    >>> f = CallableFeatures(lambda obs: np.array([obs, obs ** 2]), example=3)
    >>> f.dim, f.batch([1, 2]).tolist()
    (2, [[1.0, 1.0], [2.0, 4.0]])
    """

    def __init__(self, fn: Callable[[Any], Any], example: Any) -> None:
        self.fn = fn
        self.dim = int(np.asarray(fn(example)).reshape(-1).shape[0])

    def __call__(self, obs: Any) -> np.ndarray:
        return np.asarray(self.fn(obs), dtype=np.float32).reshape(-1)
