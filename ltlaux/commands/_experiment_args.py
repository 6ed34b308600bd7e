"""What ``experiment paper`` and ``experiment sensitivity`` share on the command line: the env flags and the checks.

Every check runs before any work, so that a bad flag fails in one line at once.
"""

from __future__ import annotations

import argparse
from typing import Any

from ltlaux.commands._io import check_map_objects, check_output_dir

__all__ = ["add_env_arguments", "check_arguments", "parse_values"]


def add_env_arguments(p: argparse.ArgumentParser) -> None:
    """``--env ENV_ID``, ``--env-arg KEY=VALUE`` and ``--labeller MODULE:FUNCTION`` (``experiment paper``).

    >>> p = argparse.ArgumentParser()
    >>> add_env_arguments(p)
    >>> a = p.parse_args(["--env", "FrozenLake-v1", "--env-arg", "is_slippery=false"])
    >>> a.env_id, a.env_arg, a.labeller
    ('FrozenLake-v1', ['is_slippery=false'], None)
    """
    p.add_argument("--env", dest="env_id", default=None, metavar="ENV_ID",
                   help="any registered Gymnasium environment instead of a house (gymnasium.make(ENV_ID); with "
                        "--task; default context experience; docs/learning.md)")
    p.add_argument("--env-arg", action="append", default=[], metavar="KEY=VALUE",
                   help="a keyword for gymnasium.make with --env, e.g. is_slippery=false (parsed; repeatable)")
    p.add_argument("--labeller", default=None, metavar="MODULE:FUNCTION",
                   help="labelling function (obs, info) or (obs, info, reward, terminated) -> frozenset of "
                        "propositions (default info['propositions']; imported in every worker)")
    p.add_argument("--wrapper", dest="wrappers", action="append", default=[], metavar="MODULE:CALLABLE",
                   help="wrap the --env env, env -> env, in order (repeatable; e.g. "
                        "ltlaux.envs.minigrid:MinigridState for the tabular learner on Minigrid)")
    p.add_argument("--no-task-check", dest="check_tasks", action="store_false",
                   help="generate auxiliary tasks without checking that the env can satisfy them (an ablation; "
                        "docs/generation.md)")


def check_arguments(args: argparse.Namespace) -> None:
    """What can be checked before any seed runs: ``--out``, ``--jobs``, ``--dask``, ``--map`` with ``--task``.

    Used by ``experiment paper``, ``demo`` and ``experiment sensitivity``.

    >>> p = argparse.ArgumentParser()
    >>> from ltlaux.commands.experiment import add_paper_arguments
    >>> add_paper_arguments(p, out_default="o")
    >>> check_arguments(p.parse_args(["--jobs", "0"]))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected --jobs an integer >= 1, got 0
    """
    from ltlaux._check import check_int
    from ltlaux.errors import ConfigError

    check_int("--jobs", args.jobs, 1)
    map_path = getattr(args, "map", None)
    check_map_objects(map_path, getattr(args, "objects", None))
    if map_path is not None and getattr(args, "task", None) is None:
        raise ConfigError("expected --task FORMULA with --map (the default task names the built-in house's "
                          f"objects), got none for --map {map_path!r}")
    env_id = getattr(args, "env_id", None)
    if env_id is not None:
        if map_path is not None or getattr(args, "objects", None) is not None or str(getattr(args, "scale", 1)).strip() != "1":
            raise ConfigError(f"expected either --env or a house (--map/--objects/--scale), got both (--env {env_id})")
        if getattr(args, "task", None) is None:
            raise ConfigError("expected --task FORMULA with --env (the default task names the built-in house's "
                              f"objects), got none for --env {env_id}")
    elif getattr(args, "env_arg", None):
        raise ConfigError(f"expected --env ENV_ID with --env-arg, got --env-arg {args.env_arg[0]} alone")
    elif getattr(args, "wrappers", None):
        raise ConfigError(f"expected --env ENV_ID with --wrapper, got --wrapper {args.wrappers[0]} alone")
    elif getattr(args, "labeller", None):
        raise ConfigError(f"expected --env ENV_ID with --labeller (a house labels its own steps), got "
                          f"--labeller {args.labeller} alone")
    from ltlaux.envs.loading import load_labeller

    if getattr(args, "labeller", None) is not None:
        load_labeller(args.labeller)                     # fails here, not in every worker
    for wrapper in getattr(args, "wrappers", None) or []:
        load_labeller(wrapper, "--wrapper")
    if args.dask:
        _check_scheduler(args.dask)
    check_output_dir(args.out, "--out")


def _check_scheduler(address: str, timeout: float = 3.0) -> None:
    """A Dask scheduler address that accepts a TCP connection within ``timeout`` seconds.

    >>> _check_scheduler("tcp://127.0.0.1:1")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a reachable Dask scheduler at --dask tcp://127.0.0.1:1, got ...
    """
    import socket
    from urllib.parse import urlsplit

    from ltlaux.errors import ConfigError

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if parts.scheme not in ("tcp", "tls") or not host or port is None:
        raise ConfigError(f"expected --dask a scheduler address such as tcp://127.0.0.1:8786, got {address!r}")
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ConfigError(f"expected a reachable Dask scheduler at --dask {address}, got {reason}") from None


def parse_values(text: str, kind: type, option: str) -> tuple[Any, ...]:
    """A comma-separated list of values for a sweep axis; integers may end in ``k`` or ``M``.

    >>> parse_values("50k, 100k,2M", int, "--steps")
    (50000, 100000, 2000000)
    >>> parse_values("0,0.05,1", float, "--q-init")
    (0.0, 0.05, 1.0)
    >>> parse_values("1,x", int, "--scale")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected comma-separated integers, got 'x' at --scale
    """
    from ltlaux.errors import ConfigError

    out: list[Any] = []
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        try:
            if kind is int:
                factor = {"k": 1_000, "M": 1_000_000}.get(item[-1], 1)
                number = float(item[:-1] if factor > 1 else item) * factor
                if not number.is_integer():
                    raise ValueError(item)
                out.append(int(number))
            elif kind is float:
                out.append(float(item))
            else:
                out.append(item)
        except ValueError:
            what = {int: "integers", float: "numbers"}.get(kind, "names")
            raise ConfigError(f"expected comma-separated {what}, got {item!r} at {option}") from None
    if not out:
        raise ConfigError(f"expected at least one value, got {text!r} at {option}")
    return tuple(out)
