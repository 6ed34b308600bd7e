"""Saving and loading runs and policy banks (the file format is :mod:`ltlaux.learning.checkpoint`).

A training checkpoint holds the Q tables keyed by residual key, the bank's tables, the
DFAs (HOA), the config, the Generator state, the kernel state and the curves so far;
:func:`load_bank` reads only the bank (for warm starts and policies).

>>> import tempfile, pathlib
>>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "run.ckpt"
>>> run = train(line_world(3), "F goal", steps=100, checkpoint_path=path)
>>> load_bank(path).tasks, load_bank(path).residuals
(('Fgoal',), ('Fgoal',))
>>> tmp.cleanup()
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ltlaux.errors import CheckpointError, ConfigError
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour
from ltlaux.learning.checkpoint import read_checkpoint, write_checkpoint
from ltlaux.learning.config import TrainConfig, check_int
from ltlaux.learning.product import PolicyBank
from ltlaux.learning.sources import world_fingerprint, world_of

__all__ = ["check_every", "load_bank", "load_trainer_fields", "save_trainer", "warm_start"]


def save_trainer(trainer: Any, path: str | os.PathLike[str]) -> None:
    """Save everything a :class:`~ltlaux.learning.Trainer` needs to continue bit-identically, atomically.

    >>> import tempfile, pathlib
    >>> from ltlaux.learning import Trainer
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = pathlib.Path(d) / "run.ckpt"
    ...     trainer = Trainer.create(line_world(3), "F goal", config=TrainConfig(steps=50))
    ...     trainer.advance(50); save_trainer(trainer, path)
    ...     int(load_trainer_fields(line_world(3), path)["state"][5])
    50
    """
    b = trainer.bank
    ptr = np.cumsum([0] + [len(s) for s in b.task_states]).astype(np.int64)
    flat = np.array([u for s in b.task_states for u in s], dtype=np.int64)
    arrays = {
        "q_cells": b.q_cells,
        "reward": b.reward,
        "delta": b.delta,
        "task_start": b.task_start,
        "task_states_ptr": ptr,
        "task_states": flat,
        "state": trainer.state,
        "visits": trainer.visits,
        "visits_first": trainer.visits_first,
        "visits_current": trainer.visits_current,
        "visits_last": trainer.visits_last,
        "curve_steps": np.array(trainer.curve_steps, dtype=np.int64),
        "curve_success": np.array(trainer.curve_success, dtype=bool).reshape(len(trainer.curve_steps), -1),
        "curve_returns": np.array(trainer.curve_returns, dtype=np.float64).reshape(len(trainer.curve_steps), -1),
        "curve_normalised": np.array(trainer.curve_normalised, dtype=np.float64).reshape(len(trainer.curve_steps), -1),
    }
    meta = {
        "kind": "ltlaux.learning.Trainer",
        "keys": list(b.keys),
        "residuals": list(b.residuals),
        "letters": [sorted(l) for l in b.letters],
        "tasks": list(b.tasks),
        "hoa": list(trainer.hoa),
        "config": trainer.config.to_dict(),
        "behaviour": trainer.behaviour.name,
        "behaviour_flags": {"random_actions": trainer.behaviour.random_actions, "rotate": trainer.behaviour.rotate},
        "bank_fingerprint": b.fingerprint,
        "seed": trainer.seed,
        "rng": _jsonable_rng_state(trainer.rng),
        "fingerprint": trainer.fingerprint,
        "warm_started": trainer.warm_started,
        "route": trainer.route,
    }
    if trainer.stepper is not None:
        from ltlaux.learning.step_checkpoint import source_meta

        meta["step"] = source_meta(trainer.stepper)
    write_checkpoint(path, arrays, meta)


def load_trainer_fields(env: Any, path: str | os.PathLike[str], labeller: Any = None) -> dict[str, Any]:
    """The fields of the :class:`~ltlaux.learning.Trainer` saved in ``path``, checked against ``env``.

    ``Trainer.load(env, path)`` is ``Trainer(**load_trainer_fields(env, path))`` (then, for a
    step-route run, the start of a new episode: :meth:`StepSource.resume_episode`).
    ``labeller`` is needed only for a step-route run whose labeller cannot be imported by
    name (a lambda, a closure).

    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = pathlib.Path(d) / "run.ckpt"
    ...     _ = train(line_world(3), "F goal", steps=20, checkpoint_path=path)
    ...     sorted(load_trainer_fields(line_world(3), path))[:3]
    ['bank', 'behaviour', 'config']
    """
    arrays, meta = _read_training_checkpoint(path)
    bank = _bank_from(arrays, meta)
    extra: dict[str, Any] = {}
    if meta.get("route") == "step":
        world = None
        extra = _step_fields(env, path, meta, bank, labeller, arrays["state"])
    else:
        world = world_of(env)
        fingerprint = world_fingerprint(world)
        if meta["fingerprint"] != fingerprint:
            raise CheckpointError(
                f"expected the environment the checkpoint was made in (fingerprint {meta['fingerprint'][:12]}), "
                f"got fingerprint {fingerprint[:12]} in {path}"
            )
    rng = np.random.Generator(np.random.PCG64())
    try:
        rng.bit_generator.state = meta["rng"]
    except (TypeError, ValueError, KeyError) as exc:
        raise CheckpointError(f"expected a PCG64 generator state, got {exc} in {path}") from None
    n = len(arrays["curve_steps"])
    return dict(
        world=world,
        bank=bank,
        config=TrainConfig.from_dict(meta["config"]),
        behaviour=_behaviour_from(meta, path),
        seed=int(meta["seed"]),
        rng=rng,
        state=arrays["state"].astype(np.int64).copy(),
        visits=arrays["visits"].copy(),
        visits_first=arrays["visits_first"].copy(),
        visits_current=arrays["visits_current"].copy(),
        visits_last=arrays["visits_last"].copy(),
        curve_steps=[int(x) for x in arrays["curve_steps"]],
        curve_success=[arrays["curve_success"][i].copy() for i in range(n)],
        curve_returns=[arrays["curve_returns"][i].copy() for i in range(n)],
        curve_normalised=[arrays["curve_normalised"][i].copy() for i in range(n)],
        hoa=tuple(meta["hoa"]),
        warm_started=int(meta["warm_started"]),
        **extra,
    )


def _step_fields(env: Any, path: str | os.PathLike[str], meta: dict[str, Any], bank: PolicyBank,
                 labeller: Any, state: np.ndarray) -> dict[str, Any]:
    """The step source of a saved step-route run, on ``env`` reset with a seed of its own.

    The env's own state was not saved: the reset's seed comes from the run's seed and the
    number of episodes so far (a Generator seeded with both), so a resumed run is
    repeatable, and it differs from the uninterrupted one from the resume on.
    """
    from ltlaux.learning.sources import time_limit
    from ltlaux.learning.step_checkpoint import restore_source
    from ltlaux.learning.tasks import automaton_of, task_formula

    episodes = int(state[3])
    seed = int(np.random.default_rng([int(meta["seed"]), episodes]).integers(2**31))
    source = restore_source(env, meta["step"], list(bank.letters), labeller, seed=seed, where=str(path))
    try:
        dfas = [automaton_of(task_formula(t)) for t in bank.tasks]
    except Exception as exc:  # noqa: BLE001 - a reward machine's text is not a formula
        if not source.precomputed:
            raise CheckpointError(f"expected the tasks' formulas to rebuild their automata, got {type(exc).__name__}: "
                                  f"{exc} in {path}") from None
        dfas = []                                 # every letter is in the bank already: no growth needs them
    source.attach(dfas, bank, TrainConfig.from_dict(meta["config"]).q_init)
    return {"stepper": source, "time_limit": time_limit(env), "automata": tuple(dfas) or None}


def _jsonable_rng_state(rng: np.random.Generator) -> dict[str, Any]:
    state = rng.bit_generator.state
    if state.get("bit_generator") != "PCG64":
        raise ConfigError(f"expected a PCG64 generator, got {state.get('bit_generator')}")
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in state.items()}


def _bank_from(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> PolicyBank:
    ptr = arrays["task_states_ptr"]
    flat = arrays["task_states"]
    return PolicyBank(
        keys=tuple(meta["keys"]),
        residuals=tuple(meta["residuals"]),
        letters=tuple(frozenset(l) for l in meta["letters"]),
        delta=np.ascontiguousarray(arrays["delta"], dtype=np.int32),
        tasks=tuple(meta["tasks"]),
        task_start=np.ascontiguousarray(arrays["task_start"], dtype=np.int32),
        task_states=tuple(tuple(int(u) for u in flat[ptr[i]:ptr[i + 1]]) for i in range(len(ptr) - 1)),
        q_cells=np.ascontiguousarray(arrays["q_cells"], dtype=np.float64).copy(),
        fingerprint=meta.get("bank_fingerprint"),
        reward=arrays["reward"].copy() if "reward" in arrays else None,    # absent before reward tables
    )


_META_KEYS = ("keys", "residuals", "letters", "tasks", "hoa", "config", "behaviour", "seed", "rng", "fingerprint",
              "warm_started")
_ARRAY_KEYS = ("q_cells", "delta", "task_start", "task_states_ptr", "task_states", "state", "visits", "visits_first",
               "visits_current", "visits_last", "curve_steps", "curve_success", "curve_returns", "curve_normalised")


def _read_training_checkpoint(path: str | os.PathLike[str]) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    arrays, meta = read_checkpoint(path)
    if not isinstance(meta, dict) or meta.get("kind") != "ltlaux.learning.Trainer":
        kind = meta.get("kind") if isinstance(meta, dict) else None
        raise CheckpointError(f"expected a training checkpoint, got kind {kind!r} in {path}")
    for name in _META_KEYS:
        if name not in meta:
            raise CheckpointError(f"expected the field {name!r} in a training checkpoint, got none in {path}")
    for name in _ARRAY_KEYS:
        if name not in arrays:
            raise CheckpointError(f"expected the array {name!r} in a training checkpoint, got none in {path}")
    return arrays, meta


def _behaviour_from(meta: dict[str, Any], path: str | os.PathLike[str]) -> Behaviour:
    flags = meta.get("behaviour_flags")
    if flags is None:
        return resolve_behaviour(meta["behaviour"])
    try:
        return Behaviour(str(meta["behaviour"]), random_actions=bool(flags["random_actions"]), rotate=bool(flags["rotate"]))
    except (TypeError, KeyError):
        raise CheckpointError(f"expected behaviour flags random_actions and rotate, got {flags!r} in {path}") from None


def check_every(checkpoint_every: object) -> None:
    """A ``ConfigError`` unless ``checkpoint_every`` is ``None`` or an integer >= 1.

    >>> check_every(None); check_every(5)
    >>> check_every(0)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected checkpoint_every an integer >= 1, got 0
    """
    if checkpoint_every is not None:
        check_int("checkpoint_every", checkpoint_every, 1)


def load_bank(path: str | os.PathLike[str]) -> PolicyBank:
    """The policy bank stored in a checkpoint written by a training run.

    >>> import tempfile, pathlib
    >>> from ltlaux.learning import train
    >>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "run.ckpt"
    >>> run = train(line_world(3), "F goal", steps=200, checkpoint_path=path)
    >>> bank = load_bank(path)
    >>> bank.tasks, bank.residuals, bool((bank.q_cells == run.bank.q_cells).all())
    (('Fgoal',), ('Fgoal',), True)
    >>> write_checkpoint(path, {}, {"kind": "something else"})
    >>> load_bank(path)
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected a training checkpoint, got kind 'something else' in .../run.ckpt
    >>> tmp.cleanup()
    """
    arrays, meta = _read_training_checkpoint(path)
    return _bank_from(arrays, meta)


def warm_start(bank: PolicyBank, saved: PolicyBank | str | os.PathLike[str]) -> int:
    """Start every state of ``bank`` whose residual key ``saved`` knows from its Q table.

    ``saved`` is a bank or a checkpoint path; returns how many states were initialised.
    A bank learned on other dynamics (another fingerprint) is refused.

    >>> first = train(line_world(3), "F goal", steps=500).bank
    >>> warm = train(line_world(3), "F goal", steps=0, warm_start=first)
    >>> warm.warm_started, bool((warm.bank.q_cells == first.q_cells).all())
    (1, True)
    """
    source = saved if isinstance(saved, PolicyBank) else load_bank(saved)
    where = "" if isinstance(saved, PolicyBank) else f" in {saved}"
    return _copy_bank(bank, source, where)


def _copy_bank(bank: PolicyBank, source: PolicyBank, where: str) -> int:
    if source.num_cells != bank.num_cells or source.num_actions != bank.num_actions:
        raise ConfigError(
            f"expected a warm-start bank over {bank.num_cells} cells and {bank.num_actions} actions, "
            f"got {source.num_cells} cells and {source.num_actions} actions{where}"
        )
    if source.fingerprint != bank.fingerprint:
        got = "no fingerprint" if source.fingerprint is None else f"fingerprint {source.fingerprint[:12]}"
        raise ConfigError(
            f"expected a warm-start bank learned on this environment's dynamics and labels "
            f"(fingerprint {str(bank.fingerprint)[:12]}), got {got}{where}"
        )
    count = 0
    for u, key in enumerate(bank.keys):
        v = source.state_of(key)
        if v is not None:
            bank.q_cells[:, u, :] = source.q_cells[:, v, :]
            count += 1
    return count


