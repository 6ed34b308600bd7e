"""Labelling functions: which propositions hold after an environment step.

A labeller is any callable ``labeller(obs, info) -> frozenset[str]``: the set of
propositions true in the state the environment has just reached (its *letter*).
HomeGrid, and every environment of this project, puts that set in
``info["propositions"]``; :func:`info_labeller` reads it and is the default.

A labeller may also take the step's outcome, ``labeller(obs, info, reward, terminated)``
(four parameters; detected from its signature, :func:`takes_step_context`), so that a
fall or a penalty can be a proposition (CliffWalking's fall: reward -100, back to the
start). After a reset it gets ``reward=0.0, terminated=False``; :func:`label_step`
calls a labeller of either form.

>>> sorted(info_labeller(17, {"propositions": ("fridge", "stove")}))
['fridge', 'stove']
>>> info_labeller(0, {})
frozenset()
>>> resolve_labeller(None) is info_labeller
True
>>> resolve_labeller(lambda obs, info: frozenset({"goal"} if obs == 15 else ()))(15, {})
frozenset({'goal'})
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

from ltlaux.errors import ConfigError

__all__ = ["Labeller", "as_letter", "frozen_lake_8x8_labeller", "frozen_lake_labeller", "grid_labeller", "info_labeller",
           "label_step", "resolve_labeller", "takes_step_context"]


@runtime_checkable
class Labeller(Protocol):
    """``labeller(obs, info) -> frozenset[str]``: the propositions true after a step.

    >>> isinstance(info_labeller, Labeller)
    True
    """

    def __call__(self, obs: Any, info: Mapping[str, Any], /) -> frozenset[str]: ...


def as_letter(props: Iterable[str] | str | None) -> frozenset[str]:
    """A letter (frozenset of proposition names) from what a labeller or an info dict gives.

    A single string is one proposition, not a sequence of characters.

    >>> sorted(as_letter(("b", "a"))), as_letter("fridge"), as_letter(None)
    (['a', 'b'], frozenset({'fridge'}), frozenset())
    """
    if props is None:
        return frozenset()
    if isinstance(props, str):
        return frozenset((props,))
    return frozenset(props)


def info_labeller(obs: Any, info: Mapping[str, Any]) -> frozenset[str]:
    """The default labeller: ``info["propositions"]`` (missing means no proposition holds).

    >>> info_labeller(None, {"propositions": ()})
    frozenset()
    """
    return as_letter(info.get("propositions"))


def resolve_labeller(labeller: Labeller | None) -> Labeller:
    """``labeller`` itself, or :func:`info_labeller` for ``None``.

    >>> resolve_labeller("info")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a labeller (a callable (obs, info) -> frozenset of propositions) or None, got str
    """
    if labeller is None:
        return info_labeller
    if not callable(labeller):
        raise ConfigError(
            "expected a labeller (a callable (obs, info) -> frozenset of propositions) or None, "
            f"got {type(labeller).__name__}"
        )
    return labeller


def takes_step_context(labeller: Any) -> bool:
    """Whether ``labeller`` takes ``(obs, info, reward, terminated)`` rather than ``(obs, info)``.

    Read from its signature: four or more positional parameters. A callable whose
    signature cannot be read is taken to be of the two-parameter form.

    >>> takes_step_context(info_labeller), takes_step_context(lambda obs, info, reward, terminated: frozenset())
    (False, True)
    """
    import inspect

    try:
        params = inspect.signature(labeller).parameters.values()
    except (TypeError, ValueError):
        return False
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    return len(positional) >= 4 or any(p.kind == p.VAR_POSITIONAL for p in params)


def label_step(labeller: Any, obs: Any, info: Mapping[str, Any], reward: float = 0.0,
               terminated: bool = False) -> Any:
    """Call a labeller of either form (see the module docstring) on one step's outcome.

    >>> fall = lambda obs, info, reward, terminated: frozenset({"fall"} if reward <= -100 else ())
    >>> label_step(fall, 36, {}, -100.0, False), label_step(info_labeller, 0, {"propositions": ("a",)}, -1.0)
    (frozenset({'fall'}), frozenset({'a'}))
    """
    if takes_step_context(labeller):
        return labeller(obs, info, reward, terminated)
    return labeller(obs, info)


def grid_labeller(desc: Sequence[str], names: Mapping[str, str]) -> Labeller:
    """A labeller for a grid env whose observation is the cell index ``row * width + column``.

    ``desc`` is the grid as rows of characters, ``names`` maps a character to its
    proposition (others are unlabelled), as for Gymnasium's toy-text grids.

    >>> label = grid_labeller(["SF", "HG"], {"H": "hole", "G": "goal"})
    >>> [sorted(label(i, {})) for i in range(4)]
    [[], [], ['hole'], ['goal']]
    """
    letters = tuple(frozenset({names[c]}) if c in names else frozenset() for row in desc for c in row)

    def label(obs: Any, info: Mapping[str, Any], /) -> frozenset[str]:
        return letters[int(obs)]

    return label


#: FrozenLake-v1's built-in maps (Gymnasium's ``MAPS``), as rows.
_FROZEN_LAKE_MAPS = {
    "4x4": ("SFFF", "FHFH", "FFFH", "HFFG"),
    "8x8": ("SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF", "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG"),
}

frozen_lake_labeller = grid_labeller(_FROZEN_LAKE_MAPS["4x4"], {"H": "hole", "G": "goal"})
frozen_lake_labeller.__doc__ = """FrozenLake-v1's default 4x4 map: ``hole`` on H, ``goal`` on G (``--labeller ltlaux.envs.labelling:frozen_lake_labeller``).

>>> sorted(frozen_lake_labeller(5, {})), sorted(frozen_lake_labeller(15, {})), frozen_lake_labeller(0, {})
(['hole'], ['goal'], frozenset())
"""
frozen_lake_labeller.__name__ = frozen_lake_labeller.__qualname__ = "frozen_lake_labeller"

frozen_lake_8x8_labeller = grid_labeller(_FROZEN_LAKE_MAPS["8x8"], {"H": "hole", "G": "goal"})
frozen_lake_8x8_labeller.__doc__ = """FrozenLake-v1's 8x8 map (``map_name="8x8"``): ``hole`` on H, ``goal`` on G.

>>> sorted(frozen_lake_8x8_labeller(19, {})), sorted(frozen_lake_8x8_labeller(63, {}))
(['hole'], ['goal'])
"""
frozen_lake_8x8_labeller.__name__ = frozen_lake_8x8_labeller.__qualname__ = "frozen_lake_8x8_labeller"
