"""Reaching a user's environment and labeller by name: ``--env ENV_ID``, ``--env-arg``, ``--labeller``.

The command line (``ltlaux train`` and ``ltlaux experiment paper``) and the paper
experiment's workers name an environment by its Gymnasium id and a labeller by
``module:function``; these functions turn the names into objects. Nothing is evaluated:
modules are imported with :mod:`importlib`, ``KEY=VALUE`` arguments are parsed.

An environment without an object catalogue (anything but homegrid's) gets one from what
an exploration saw (:func:`observed_catalogue`): one object per proposition, with no
zone and its name as its only text.

>>> env = make_env("FrozenLake-v1", {"is_slippery": False})
>>> env.spec.id, env.spec.kwargs["is_slippery"]
('FrozenLake-v1', False)
>>> load_labeller("ltlaux.envs.labelling:info_labeller").__name__
'info_labeller'
"""

from __future__ import annotations

import importlib
import math
import os
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ltlaux.errors import ConfigError

__all__ = ["env_catalogue", "import_from_cwd", "load_labeller", "make_env", "observed_catalogue", "parse_env_arg"]


def import_from_cwd(module_name: str) -> Any:
    """Import ``module_name``; a module or package of that name in the working directory is
    found too, as ``python -m`` finds it (the ``ltlaux`` script's own path does not hold the
    working directory, so ``--labeller my_labels:label`` next to you would otherwise fail).

    >>> import_from_cwd("ltlaux.envs.labelling").__name__
    'ltlaux.envs.labelling'
    """
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        top, cwd = module_name.split(".")[0], os.getcwd()
        here = Path(cwd, top + ".py").is_file() or Path(cwd, top, "__init__.py").is_file()
        if exc.name != top or not here or cwd in sys.path or "" in sys.path:
            raise
        sys.path.insert(0, cwd)     # workers started later inherit the path
        return importlib.import_module(module_name)


def load_labeller(spec: str, flag: str = "--labeller") -> Any:
    """The function named by ``module:function`` (imported with :mod:`importlib`, never evaluated;
    a module in the working directory is found, :func:`import_from_cwd`).

    >>> load_labeller("ltlaux.envs.labelling")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --labeller MODULE:FUNCTION, got 'ltlaux.envs.labelling'
    >>> load_labeller("ltlaux.envs.labelling:no_such_thing")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a callable no_such_thing in module ltlaux.envs.labelling, got none
    """
    module_name, sep, attr = str(spec).partition(":")
    if not sep or not module_name or not attr or not all(part.isidentifier() for part in attr.split(".")):
        raise ConfigError(f"expected {flag} MODULE:FUNCTION, got {spec!r}")
    try:
        target: Any = import_from_cwd(module_name)
    except ImportError as exc:
        raise ConfigError(f"expected an importable module {module_name}, got {type(exc).__name__}: {exc}") from None
    for part in attr.split("."):
        target = getattr(target, part, None)
    if not callable(target):
        got = "none" if target is None else type(target).__name__
        raise ConfigError(f"expected a callable {attr} in module {module_name}, got {got}")
    return target


def parse_env_arg(text: str) -> tuple[str, Any]:
    """One ``KEY=VALUE`` keyword for ``gymnasium.make`` (``--env-arg``), parsed, never evaluated.

    ``true``/``false`` are booleans, ``none`` is ``None``, numbers are numbers, anything
    else is a string.

    >>> parse_env_arg("is_slippery=false"), parse_env_arg("map_name=8x8"), parse_env_arg("size=5")
    (('is_slippery', False), ('map_name', '8x8'), ('size', 5))
    >>> parse_env_arg("slippery")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --env-arg KEY=VALUE with KEY a Python identifier, got 'slippery'
    """
    key, sep, value = str(text).partition("=")
    key, value = key.strip(), value.strip()
    if not sep or not key.isidentifier():
        raise ConfigError(f"expected --env-arg KEY=VALUE with KEY a Python identifier, got {text!r}")
    lowered = value.lower()
    if lowered in ("true", "false"):
        return key, lowered == "true"
    if lowered == "none":
        return key, None
    for kind in (int, float):
        try:
            number = kind(value)
        except ValueError:
            continue
        if isinstance(number, float) and not math.isfinite(number):
            break
        return key, number
    return key, value


def make_env(env_id: str, kwargs: Mapping[str, Any] | Iterable[tuple[str, Any]] = (), *,
             wrappers: Iterable[str | Any] = ()) -> Any:
    """``gymnasium.make(env_id, **kwargs)``, with homegrid's environments registered first,
    then each of ``wrappers`` (callables ``env -> env`` or their ``"module:callable"`` names,
    :func:`load_labeller`'s form) applied in order. An id ``module:EnvId`` imports ``module``
    first (Gymnasium's form, e.g. ``minigrid:MiniGrid-DoorKey-5x5-v0``).

    >>> type(make_env("FrozenLake-v1", wrappers=["gymnasium.wrappers:RecordEpisodeStatistics"])).__name__
    'RecordEpisodeStatistics'

    >>> make_env("NoSuchEnv-v0")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a registered Gymnasium environment, got 'NoSuchEnv-v0' (NameNotFound)
    >>> make_env("FrozenLake-v1", {"colour": "red"})    # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected keywords that FrozenLake-v1 takes, got {'colour': 'red'} (TypeError: ...)
    """
    import gymnasium

    import homegrid  # noqa: F401  (registers HomeGrid-v0, OfficeWorld-v0, CraftWorld-v0)

    arguments = dict(kwargs)
    module, sep, _ = str(env_id).partition(":")
    if not sep and str(env_id).startswith(("MiniGrid-", "BabyAI-")):
        module, sep = "minigrid", ":"          # Minigrid's ids, with the package that registers them
    if sep and module:
        try:
            import_from_cwd(module)     # Gymnasium imports it too; this finds one in the working directory
        except ModuleNotFoundError as exc:
            raise ConfigError(f"expected an importable module in {env_id!r}, got {type(exc).__name__}: {exc}") from None
    try:
        env = gymnasium.make(env_id, **arguments)
    except gymnasium.error.Error as exc:
        raise ConfigError(f"expected a registered Gymnasium environment, got {env_id!r} ({type(exc).__name__})") from None
    except ModuleNotFoundError as exc:
        raise ConfigError(f"expected an importable module in {env_id!r}, got {type(exc).__name__}: {exc}") from None
    except TypeError as exc:
        raise ConfigError(f"expected keywords that {env_id} takes, got {arguments!r} (TypeError: {exc})") from None
    except Exception as exc:  # noqa: BLE001 - the env's own constructor refused its arguments: one line
        what = f"arguments {arguments!r}" if arguments else "no arguments"
        raise ConfigError(f"expected {env_id} to be made with {what}, got {type(exc).__name__}: {exc}") from None
    for wrapper in wrappers:
        wrap = load_labeller(wrapper, "--wrapper") if isinstance(wrapper, str) else wrapper
        env = wrap(env)
    return env


def observed_catalogue(propositions: Iterable[str]) -> Any:
    """A catalogue (``homegrid.Catalogue``) of one object per proposition, with no zone.

    An object's description is its name with spaces for underscores: there is nothing
    else to say about it. Objects are sorted by name.

    A proposition a formula cannot name as written (not a lowercase identifier, or one of
    ``true``, ``false``, ``xor``: ``F(bed & F true)`` is ``F bed``) is left out, with one
    ``UserWarning`` naming it: an aux task built on it would mean something else.

    >>> cat = observed_catalogue({"goal", "hole", "coffee_machine"})
    >>> cat.names, cat["coffee_machine"].description, cat["goal"].zone
    (('coffee_machine', 'goal', 'hole'), 'coffee machine', '')
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     observed_catalogue({"goal", "true", "Lava"}).names, str(w[0].message)
    (('goal',), "left out of the objects: 'Lava', 'true' (a formula cannot name them as written: lowercase identifiers, not true, false or xor)")
    """
    import re

    from homegrid import Catalogue, ObjectSpec
    from homegrid.objects_file import RESERVED_NAMES

    names = sorted(set(propositions))
    bad = [p for p in names if not re.fullmatch(r"[a-z][a-z0-9_]*", p) or p in RESERVED_NAMES]
    if bad:
        import warnings

        warnings.warn(f"left out of the objects: {', '.join(map(repr, bad))} (a formula cannot name them as written: "
                      "lowercase identifiers, not true, false or xor)", UserWarning, stacklevel=2)
    return Catalogue([ObjectSpec(p, "", "", p.replace("_", " ")) for p in names if p not in bad])


def env_catalogue(env: Any) -> Any | None:
    """The env's own object catalogue (homegrid's ``env.unwrapped.catalogue``), or ``None``.

    >>> import homegrid
    >>> len(env_catalogue(homegrid.make())) > 40, env_catalogue(make_env("FrozenLake-v1"))
    (True, None)
    """
    catalogue = getattr(getattr(env, "unwrapped", env), "catalogue", None)
    return catalogue if catalogue is not None and hasattr(catalogue, "names") else None
