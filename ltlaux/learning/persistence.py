"""Saving and loading runs of either learner, and policy banks (the file format is :mod:`ltlaux.learning.checkpoint`).

A training checkpoint holds what the pipeline keeps (the merged automaton states and
their tables, the DFAs as HOA, the config, the behaviour, the Generator, the counters,
the visit counts and the curves so far; on the step route the source's record: the
observation index, the labeller's import path, the env's id and spaces) and what the
learner keeps (the tabular learner's Q tables; the deep learner's networks, optimiser
moments, replay buffer and minibatch Generator), as arrays and JSON: no pickles, so
loading a file never runs code. :func:`load_bank` reads only a tabular run's bank (for
warm starts and policies).

>>> import tempfile, pathlib
>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning import train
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

from ltlaux._check import check_int
from ltlaux.errors import CheckpointError, ConfigError
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour
from ltlaux.learning.checkpoint import jsonable_rng_state, read_checkpoint, rng_from, write_checkpoint
from ltlaux.learning.counters import S_EPISODE
from ltlaux.learning.sources import world_fingerprint, world_of
from ltlaux.learning.states import TaskStates

__all__ = ["KIND", "check_every", "load_bank", "load_trainer_fields", "save_trainer", "warm_start"]

#: The ``kind`` of a training checkpoint (both learners; ``meta["learner"]["name"]`` says which).
KIND = "ltlaux.learning.Trainer"


def save_trainer(trainer: Any, path: str | os.PathLike[str]) -> None:
    """Save everything a :class:`~ltlaux.learning.Trainer` needs to continue, atomically.

    >>> import tempfile, pathlib
    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import TrainConfig, Trainer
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
    n = len(trainer.curve_steps)
    arrays = {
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
        "curve_success": np.array(trainer.curve_success, dtype=np.float64).reshape(n, -1),
        "curve_returns": np.array(trainer.curve_returns, dtype=np.float64).reshape(n, -1),
        "curve_normalised": np.array(trainer.curve_normalised, dtype=np.float64).reshape(n, -1),
        "curve_lengths": np.array(trainer.curve_lengths, dtype=np.int64).reshape(n, -1),
        **trainer.learner.arrays(),
    }
    meta = {
        "kind": KIND,
        "learner": {"name": trainer.learner.name, **trainer.learner.meta()},
        "keys": list(b.keys),
        "residuals": list(b.residuals),
        "letters": [sorted(l) for l in b.letters],
        "tasks": list(b.tasks),
        "hoa": list(trainer.hoa),
        "config": trainer.config.to_dict(),
        "behaviour": trainer.behaviour.name,
        "behaviour_flags": {"random_actions": trainer.behaviour.random_actions, "rotate": trainer.behaviour.rotate},
        "bank_fingerprint": getattr(b, "fingerprint", None),
        "every_state": bool(b.every_state),
        "seed": trainer.seed,
        "rng": jsonable_rng_state(trainer.rng),
        "fingerprint": trainer.fingerprint,
        "warm_started": trainer.warm_started,
        "route": trainer.route,
    }
    if trainer.stepper is not None:
        from ltlaux.learning.step_checkpoint import source_meta

        meta["step"] = source_meta(trainer.stepper)
    write_checkpoint(path, arrays, meta)


def load_trainer_fields(env: Any, path: str | os.PathLike[str], labeller: Any = None,
                        features: Any = None) -> dict[str, Any]:
    """The fields of the :class:`~ltlaux.learning.Trainer` saved in ``path``, checked against ``env``.

    ``Trainer.load(env, path)`` is ``Trainer(**load_trainer_fields(env, path))`` (then, for a
    step-route run, the start of a new episode: :meth:`StepSource.resume_episode`).
    ``labeller`` is needed only for a step-route run whose labeller cannot be imported by
    name (a lambda, a closure); ``features`` likewise for a deep run's own features.

    >>> import tempfile, pathlib
    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import train
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = pathlib.Path(d) / "run.ckpt"
    ...     _ = train(line_world(3), "F goal", steps=20, checkpoint_path=path)
    ...     sorted(load_trainer_fields(line_world(3), path))[:3]
    ['automata', 'bank', 'behaviour']
    """
    arrays, meta = _read_training_checkpoint(path)
    learner_meta = meta.get("learner", {"name": "tabular"})
    name = learner_meta.get("name", "tabular") if isinstance(learner_meta, dict) else None
    if name not in ("tabular", "deep"):
        raise CheckpointError(f"expected a checkpoint of the tabular or the deep learner, got {name!r} in {path}")
    config = _config_from(name, meta["config"], path)
    automata = _automata_of(meta["tasks"])
    bank = _states_from(arrays, meta, name, automata)
    extra: dict[str, Any] = {"stepper": None, "time_limit": None}
    if meta.get("route") == "step":
        world = None
        extra = _step_fields(env, path, meta, bank, labeller, arrays["state"])
        from ltlaux.learning.vector import vectorised

        extra["stepper"] = vectorised(extra["stepper"], config)
    else:
        world = world_of(env)
        fingerprint = world_fingerprint(world)
        if meta["fingerprint"] != fingerprint:
            raise CheckpointError(
                f"expected the environment the checkpoint was made in (fingerprint {meta['fingerprint'][:12]}), "
                f"got fingerprint {fingerprint[:12]} in {path}"
            )
        from ltlaux.learning.sources import time_limit

        extra["time_limit"] = time_limit(env)
    learner = None
    if name == "deep":
        from ltlaux.learning.deep.learner import DeepLearner

        learner = DeepLearner(bank, config, env.observation_space, int(env.action_space.n), features)
        learner.load(arrays, learner_meta, str(path))
    n = len(arrays["curve_steps"])
    lengths = arrays.get("curve_lengths")
    return dict(
        world=world,
        bank=bank,
        config=config,
        behaviour=_behaviour_from(meta, path),
        seed=int(meta["seed"]),
        rng=rng_from(meta["rng"], str(path)),
        state=arrays["state"].astype(np.int64).copy(),
        visits=arrays["visits"].copy(),
        visits_first=arrays["visits_first"].copy(),
        visits_current=arrays["visits_current"].copy(),
        visits_last=arrays["visits_last"].copy(),
        curve_steps=[int(x) for x in arrays["curve_steps"]],
        curve_success=[arrays["curve_success"][i].copy() for i in range(n)],
        curve_returns=[arrays["curve_returns"][i].copy() for i in range(n)],
        curve_normalised=[arrays["curve_normalised"][i].copy() for i in range(n)],
        curve_lengths=[(lengths[i].copy() if lengths is not None else np.zeros(len(bank.tasks), dtype=np.int64))
                       for i in range(n)],
        hoa=tuple(meta["hoa"]),
        warm_started=int(meta["warm_started"]),
        automata=automata,
        learner=learner,
        **extra,
    )


def _config_from(name: str, data: Any, path: Any) -> Any:
    from ltlaux.learning.config import TrainConfig

    if name == "deep":
        from ltlaux.learning.deep.config import DeepConfig

        return DeepConfig.from_dict(data)
    return TrainConfig.from_dict(data)


def _automata_of(tasks: list[str]) -> tuple[Any, ...] | None:
    """The tasks' automata, compiled again from their formulas (``None`` for tasks that are
    not formulas, such as reward machines: their letters must then all be in the checkpoint)."""
    from ltlaux.learning.tasks import automaton_of, task_formula

    try:
        return tuple(automaton_of(task_formula(t)) for t in tasks)
    except Exception:  # noqa: BLE001 - a reward machine's text is not a formula
        return None


def _step_fields(env: Any, path: str | os.PathLike[str], meta: dict[str, Any], bank: TaskStates,
                 labeller: Any, state: np.ndarray) -> dict[str, Any]:
    """The step source of a saved step-route run, on ``env`` reset with a seed of its own.

    The env's own state was not saved: the reset's seed comes from the run's seed and the
    number of episodes so far (a Generator seeded with both), so a resumed run is
    repeatable, and it differs from the uninterrupted one from the resume on.
    """
    from ltlaux.learning.sources import time_limit
    from ltlaux.learning.step_checkpoint import restore_source

    episodes = int(state[S_EPISODE])
    seed = int(np.random.default_rng([int(meta["seed"]), episodes]).integers(2**31))
    source = restore_source(env, meta["step"], list(bank.letters), labeller, seed=seed, where=str(path))
    if bank.automata is None and not source.precomputed:
        raise CheckpointError(f"expected the tasks' formulas to rebuild their automata, got tasks that are not "
                              f"formulas in {path}")
    return {"stepper": source, "time_limit": time_limit(env)}


def _states_from(arrays: dict[str, np.ndarray], meta: dict[str, Any], learner: str,
                 automata: tuple[Any, ...] | None) -> TaskStates:
    ptr = arrays["task_states_ptr"]
    flat = arrays["task_states"]
    fields: dict[str, Any] = dict(
        keys=tuple(meta["keys"]),
        residuals=tuple(meta["residuals"]),
        letters=tuple(frozenset(l) for l in meta["letters"]),
        delta=np.ascontiguousarray(arrays["delta"], dtype=np.int32),
        tasks=tuple(meta["tasks"]),
        task_start=np.ascontiguousarray(arrays["task_start"], dtype=np.int32),
        task_states=tuple(tuple(int(u) for u in flat[ptr[i]:ptr[i + 1]]) for i in range(len(ptr) - 1)),
        reward=arrays["reward"].copy() if "reward" in arrays else None,    # absent before reward tables
        automata=automata,
        every_state=bool(meta.get("every_state", False)),
    )
    if learner == "deep":
        return TaskStates(**fields)
    from ltlaux.learning.config import TrainConfig
    from ltlaux.learning.tabular.bank import PolicyBank

    q_init = float(TrainConfig.from_dict(meta["config"]).q_init) if "config" in meta else 0.0
    return PolicyBank(**fields, q_cells=np.ascontiguousarray(arrays["q_cells"], dtype=np.float64).copy(),
                      fingerprint=meta.get("bank_fingerprint"), q_init=q_init)


_META_KEYS = ("keys", "residuals", "letters", "tasks", "hoa", "config", "behaviour", "seed", "rng", "fingerprint",
              "warm_started")
_ARRAY_KEYS = ("delta", "task_start", "task_states_ptr", "task_states", "state", "visits", "visits_first",
               "visits_current", "visits_last", "curve_steps", "curve_success", "curve_returns", "curve_normalised")


def _read_training_checkpoint(path: str | os.PathLike[str]) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    arrays, meta = read_checkpoint(path)
    if not isinstance(meta, dict) or meta.get("kind") != KIND:
        kind = meta.get("kind") if isinstance(meta, dict) else None
        raise CheckpointError(f"expected a training checkpoint, got kind {kind!r} in {path}")
    for name in _META_KEYS:
        if name not in meta:
            raise CheckpointError(f"expected the field {name!r} in a training checkpoint, got none in {path}")
    wanted = _ARRAY_KEYS + (() if meta.get("learner", {}).get("name") == "deep" else ("q_cells",))
    for name in wanted:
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


def load_bank(path: str | os.PathLike[str]) -> Any:
    """The policy bank stored in a checkpoint written by a tabular training run.

    >>> import tempfile, pathlib
    >>> from ltlaux.envs.examples import line_world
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
    name = meta.get("learner", {}).get("name", "tabular")
    if name != "tabular":
        raise CheckpointError(f"expected a checkpoint of the tabular learner (a policy bank), got one of the {name} "
                              f"learner in {path}")
    return _states_from(arrays, meta, "tabular", _automata_of(meta["tasks"]))


def warm_start(bank: Any, saved: Any) -> int:
    """Start every state of ``bank`` whose residual key ``saved`` knows from its Q table.

    ``saved`` is a bank or a checkpoint path; returns how many states were initialised.
    A bank learned on other dynamics (another fingerprint) is refused.

    >>> from ltlaux.envs.examples import line_world
    >>> from ltlaux.learning import train
    >>> first = train(line_world(3), "F goal", steps=500).bank
    >>> warm = train(line_world(3), "F goal", steps=0, warm_start=first)
    >>> warm.warm_started, bool((warm.bank.q_cells == first.q_cells).all())
    (1, True)
    """
    from ltlaux.learning.tabular.bank import PolicyBank

    source = saved if isinstance(saved, PolicyBank) else load_bank(saved)
    where = "" if isinstance(saved, PolicyBank) else f" in {saved}"
    return _copy_bank(bank, source, where)


def _copy_bank(bank: Any, source: Any, where: str) -> int:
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
