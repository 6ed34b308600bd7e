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

What a labeller returns is checked in one place, :func:`check_letter` (every route calls
it through :func:`label_step`, or on the first sight of an output): a ``frozenset`` of
proposition names, or any iterable of strings (converted once; a single string is one
name). Anything else, or an exception from the labeller, is an
:class:`~ltlaux.errors.EnvError` naming the labeller, the observation and what it gave.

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

from ltlaux.errors import ConfigError, EnvError

__all__ = ["Labeller", "as_letter", "call_labeller", "check_letter", "describe", "frozen_lake_8x8_labeller", "frozen_lake_labeller", "grid_labeller", "info_labeller",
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
    _check_signature(labeller)
    return labeller


def _check_signature(labeller: Any) -> None:
    """A labeller takes ``(obs, info)`` or ``(obs, info, reward, terminated)``: refuse one that cannot.

    >>> _check_signature(lambda obs: frozenset())
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a labeller taking (obs, info) or (obs, info, reward, terminated), got <lambda>(obs)
    """
    import inspect

    try:
        signature = inspect.signature(labeller)
    except (TypeError, ValueError):
        return
    params = list(signature.parameters.values())
    if any(p.kind == p.VAR_POSITIONAL for p in params):
        return
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    required = [p for p in positional if p.default is p.empty]
    keyword_only = [p for p in params if p.kind == p.KEYWORD_ONLY and p.default is p.empty]
    fits = any(len(required) <= n <= len(positional) for n in (2, 4)) and not keyword_only
    if not fits:
        raise ConfigError(f"expected a labeller taking (obs, info) or (obs, info, reward, terminated), got "
                          f"{_name(labeller)}{signature}")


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


def describe(value: Any, limit: int = 60) -> str:
    """``"<type> <repr>"`` of a value, the repr cut at ``limit`` characters (for messages).

    >>> describe({1, 2}), describe(None), describe("x" * 100)[:12]
    ('set {1, 2}', 'NoneType None', "str 'xxxxxxx")
    """
    text = repr(value)
    if len(text) > limit:
        text = text[:limit - 3] + "..."
    return f"{type(value).__name__} {text}"


def _name(labeller: Any) -> str:
    return getattr(labeller, "__qualname__", None) or getattr(labeller, "__name__", None) or type(labeller).__name__


def check_letter(raw: Any, labeller: Any, obs: Any) -> frozenset[str]:
    """The letter of what ``labeller`` returned for ``obs``: the one check of a labeller's output.

    >>> sorted(check_letter(["b", "a"], info_labeller, 0)), check_letter("goal", info_labeller, 15)
    (['a', 'b'], frozenset({'goal'}))
    >>> check_letter({1, 2}, info_labeller, 4)
    Traceback (most recent call last):
    ...
    ltlaux.errors.EnvError: expected the labeller info_labeller to return a frozenset of proposition names, got set {1, 2} at observation 4
    """
    if isinstance(raw, frozenset) and all(isinstance(p, str) for p in raw):
        return raw
    if isinstance(raw, str):
        return frozenset((raw,))
    bad = raw is None or isinstance(raw, (bytes, bytearray, Mapping)) or not isinstance(raw, Iterable)
    if not bad:
        items = list(raw)
        bad = not all(isinstance(p, str) for p in items)
        if not bad:
            return frozenset(items)
    raise EnvError(f"expected the labeller {_name(labeller)} to return a frozenset of proposition names, got "
                   f"{describe(raw)} at observation {describe(obs, 40).split(' ', 1)[1]}")


def call_labeller(labeller: Any, four: bool, obs: Any, info: Mapping[str, Any], reward: float = 0.0,
                  terminated: bool = False) -> Any:
    """``labeller``'s raw output (of either form: ``four`` parameters or two); an exception
    it raises becomes an :class:`~ltlaux.errors.EnvError` naming it and the observation.

    >>> def broken(obs, info):
    ...     raise KeyError("colour")
    >>> call_labeller(broken, False, 3, {})
    Traceback (most recent call last):
    ...
    ltlaux.errors.EnvError: the labeller broken raised KeyError: 'colour' at observation 3
    """
    try:
        return labeller(obs, info, reward, terminated) if four else labeller(obs, info)
    except EnvError:
        raise
    except Exception as exc:  # noqa: BLE001 - any error of user code, reported in one line
        where = describe(obs, 40).split(" ", 1)[1]
        raise EnvError(f"the labeller {_name(labeller)} raised {type(exc).__name__}: {exc} at observation {where}") \
            from exc


def label_step(labeller: Any, obs: Any, info: Mapping[str, Any], reward: float = 0.0,
               terminated: bool = False) -> frozenset[str]:
    """Call a labeller of either form (see the module docstring) on one step's outcome, and
    check what it returned (:func:`check_letter`).

    >>> fall = lambda obs, info, reward, terminated: frozenset({"fall"} if reward <= -100 else ())
    >>> label_step(fall, 36, {}, -100.0, False), label_step(info_labeller, 0, {"propositions": ("a",)}, -1.0)
    (frozenset({'fall'}), frozenset({'a'}))
    """
    raw = call_labeller(labeller, takes_step_context(labeller), obs, info, reward, terminated)
    return check_letter(raw, labeller, obs)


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
