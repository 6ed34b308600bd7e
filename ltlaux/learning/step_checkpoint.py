"""What a checkpoint keeps of a step-route run's source, and how it is restored.

A step-route run (:mod:`ltlaux.learning.stepping`) cannot save its env's own state; its
checkpoint keeps the observation index (observations as tagged JSON), the tasks'
propositions, the start, the labeller's import path and the env's id and spaces
(:func:`source_meta`). :func:`restore_source` rebuilds the source on a fresh env, checked
against those, and :meth:`~ltlaux.learning.stepping.StepSource.resume_episode` then starts
a new episode.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ltlaux.errors import ConfigError

__all__ = ["decode_observation", "encode_observation", "env_identity", "labeller_spec", "restore_source", "source_meta"]


def source_meta(source: Any) -> dict[str, Any]:
    """What a checkpoint keeps of a :class:`~ltlaux.learning.stepping.StepSource` (JSON): the
    observation index, the tasks' propositions, the start, the labeller's import path and
    the env's id and spaces.

    >>> import homegrid
    >>> from ltlaux.learning import Trainer
    >>> meta = source_meta(Trainer.create(homegrid.make(), "F fridge", route="step").stepper)
    >>> meta["offset"], meta["props"], meta["labeller"], meta["env"]["id"]
    (0, ['fridge'], 'ltlaux.envs.labelling:info_labeller', 'HomeGrid-v0')
    """
    cells = source.cells
    table = None
    if cells.offset is None:
        table = [encode_observation(obs) for obs, _ in sorted(cells.table.items(), key=lambda kv: kv[1])]
    return {"offset": cells.offset, "size": cells.size, "table": table,
            "props": None if source.props is None else sorted(source.props), "start": source.start,
            "num_cells": source.num_cells, "labeller": labeller_spec(source.labeller), "env": env_identity(source.env)}


def restore_source(env: Any, meta: dict[str, Any], letters: list[frozenset[str]], labeller: Any, *, seed: int,
                   where: str) -> Any:
    """The :class:`~ltlaux.learning.stepping.StepSource` of a saved run on a fresh ``env``
    (reset with ``seed``), checked against :func:`source_meta`'s record.

    >>> import gymnasium
    >>> from ltlaux.envs.labelling import frozen_lake_labeller
    >>> from ltlaux.learning import Trainer
    >>> old = Trainer.create(gymnasium.make("FrozenLake-v1"), "F goal", labeller=frozen_lake_labeller).stepper
    >>> new = restore_source(gymnasium.make("FrozenLake-v1"), source_meta(old), old.letters, None, seed=1, where="x")
    >>> new.labeller is frozen_lake_labeller, new.letters == old.letters, new.start
    (True, True, 0)
    """
    from ltlaux.errors import CheckpointError
    from ltlaux.learning.observations import ObservationIndex
    from ltlaux.learning.stepping import StepSource

    identity = env_identity(env)
    saved = meta["env"]
    if any(identity.get(k) != saved[k] for k in saved):      # older checkpoints record fewer keys
        raise CheckpointError(f"expected the environment the checkpoint was made in ({_identity_text(meta['env'])}), "
                              f"got {_identity_text(identity)} in {where}")
    given = None if labeller is None else labeller_spec(labeller)
    if given is not None and meta.get("labeller") is not None and given != meta["labeller"]:
        raise CheckpointError(f"expected the labeller the run was trained with ({meta['labeller']}), got {given} "
                              f"for {where}")
    if labeller is None and meta.get("labeller"):
        from ltlaux.envs.loading import load_labeller

        labeller = load_labeller(meta["labeller"], "the checkpoint's labeller")
    elif labeller is None and meta.get("labeller") is None:
        raise CheckpointError(f"expected labeller= (the run was trained with a labeller that cannot be imported "
                              f"by name), got none for {where}")
    if meta["offset"] is not None:
        cells = ObservationIndex(offset=int(meta["offset"]), size=meta["size"])
    else:
        cells = ObservationIndex(offset=None)
        for obs in meta["table"]:
            cells.add(decode_observation(obs))
    props = None if meta["props"] is None else tuple(meta["props"])
    source = StepSource(env, labeller, props, seed, cells=cells, letters=letters, num_cells=meta["num_cells"])
    source.saved_labeller = meta.get("labeller")   # the import path the run was trained with (or None)
    if source.start != int(meta["start"]):
        raise CheckpointError(f"expected the env's reset to give the saved start observation (index "
                              f"{meta['start']}), got index {source.start} in {where}")
    return source


def labeller_spec(labeller: Any) -> str | None:
    """``module:qualname`` of a labeller that can be imported back by name, else ``None``.

    >>> from ltlaux.envs.labelling import info_labeller, frozen_lake_labeller
    >>> labeller_spec(info_labeller), labeller_spec(frozen_lake_labeller), labeller_spec(lambda o, i: frozenset())
    ('ltlaux.envs.labelling:info_labeller', 'ltlaux.envs.labelling:frozen_lake_labeller', None)
    """
    import importlib

    module, name = getattr(labeller, "__module__", None), getattr(labeller, "__qualname__", "")
    if not module or not name or "<" in name:
        return None
    try:
        target: Any = importlib.import_module(module)
        for part in name.split("."):
            target = getattr(target, part)
    except (ImportError, AttributeError):
        return None
    return f"{module}:{name}" if target is labeller else None


def env_identity(env: Any) -> dict[str, Any]:
    """What defines the env of a run, as a checkpoint records it: the registered id, the
    keywords it was made with (``gymnasium.make``'s, as text), the wrappers around it and
    its spaces. A resume compares every one (``--env-arg is_slippery=false`` left out of a
    resume would otherwise continue on other dynamics).

    >>> import gymnasium
    >>> env_identity(gymnasium.make("FrozenLake-v1", is_slippery=False))   # doctest: +NORMALIZE_WHITESPACE
    {'id': 'FrozenLake-v1', 'action_space': 'Discrete(4)', 'observation_space': 'Discrete(16)',
     'kwargs': {'is_slippery': 'False', 'map_name': "'4x4'"}, 'wrappers': ['TimeLimit', 'OrderEnforcing', 'PassiveEnvChecker']}
    """
    spec = getattr(env, "spec", None)
    kwargs = getattr(spec, "kwargs", None) or {}
    wrappers = []
    layer = env
    while hasattr(layer, "env") and layer is not getattr(layer, "unwrapped", layer):
        wrappers.append(type(layer).__name__)
        layer = layer.env
    return {"id": getattr(spec, "id", None), "action_space": repr(getattr(env, "action_space", None)),
            "observation_space": repr(getattr(env, "observation_space", None)),
            "kwargs": {str(k): repr(v) for k, v in sorted(kwargs.items())}, "wrappers": wrappers}


def _identity_text(identity: dict[str, Any]) -> str:
    text = f"{identity.get('id')}, actions {identity.get('action_space')}, observations {identity.get('observation_space')}"
    if "kwargs" in identity:
        made = ", ".join(f"{k}={v}" for k, v in identity["kwargs"].items())
        text += f", made with {made or 'no keywords'}"
    if "wrappers" in identity:
        text += f", wrappers {'/'.join(identity['wrappers']) or 'none'}"
    return text


def encode_observation(obs: Any) -> Any:
    """A hashable observation key (:func:`ltlaux.learning.observations.hashable`'s) as JSON: tuples and bytes tagged.

    >>> encode_observation((1, "a", (2.5, None))), encode_observation(((2,), b"ab"))
    ({'t': [1, 'a', {'t': [2.5, None]}]}, {'t': [{'t': [2]}, {'b': 'YWI='}]})
    >>> decode_observation(encode_observation(((2,), b"ab"))) == ((2,), b"ab")
    True
    >>> encode_observation(object())     # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected observations made of numbers, strings, bytes and tuples to save a checkpoint, got object
    """
    import base64

    if isinstance(obs, tuple):
        return {"t": [encode_observation(x) for x in obs]}
    if isinstance(obs, bytes):
        return {"b": base64.b64encode(obs).decode("ascii")}
    if isinstance(obs, (np.integer, np.floating, np.bool_)):
        return obs.item()
    if obs is None or isinstance(obs, (bool, int, float, str)):
        return obs
    raise ConfigError(f"expected observations made of numbers, strings, bytes and tuples to save a checkpoint, "
                      f"got {type(obs).__name__}")


def decode_observation(value: Any) -> Any:
    """The inverse of :func:`encode_observation`.

    >>> decode_observation({"t": [1, {"b": "YWI="}]})
    (1, b'ab')
    """
    import base64

    if isinstance(value, dict) and "t" in value:
        return tuple(decode_observation(x) for x in value["t"])
    if isinstance(value, dict) and "b" in value:
        return base64.b64decode(value["b"])
    return value
