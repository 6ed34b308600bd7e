"""Vectorised collection for the deep learner: ``num_envs`` copies of the env through ``gymnasium.vector``.

:class:`VectorStepSource` is the step route (:mod:`ltlaux.learning.stepping`) with
``num_envs`` sub-environments stepped at once by ``gymnasium.vector.SyncVectorEnv`` (one
after the other, in this process) or ``AsyncVectorEnv`` (one process each,
``DeepConfig(vector="async")``). Everything else is the step route's:

- every transition of every sub-env is labelled, stored once in the replay buffer and
  relabelled for every automaton state of every task when sampled
  (:meth:`ltlaux.learning.deep.learner.DeepLearner.store_batch`);
- each sub-env has its own episode: its behaviour task's automaton state, its step
  count, its end (the behaviour task over, the env's termination or truncation, the
  horizon). Sub-envs the env ends are reset by the vector env in the same step
  (``AutoresetMode.SAME_STEP``: the step's own last observation and info come from
  ``final_obs`` / ``final_info``); sub-envs the task or the horizon ends are reset with
  ``reset_mask``. Each new episode, in any sub-env, takes the next behaviour task of the
  rotation and starts where its reset label leaves the tasks;
- ``steps``, ``train_every`` and ``learning_starts`` count transitions of all sub-envs
  (a vector step is ``num_envs`` transitions), so the updates per transition do not
  depend on ``num_envs``; the behaviour's uniforms are the run's, one row per transition;
- greedy evaluation, optima and checkpoints are the step route's (evaluation rolls out on
  copies of the env given, not of the sub-envs). Visit counts add every sub-env's
  transitions; the "first" and "last" episode counts are sub-env 0's. A resumed run resets
  every sub-env (seeded from the run's seed and its episode count), as a resumed
  single-env run resets its env.

The sub-envs are deep copies of the env given (for ``"async"`` they must pickle).
Sub-env ``i``'s first reset uses ``seed + i``.

>>> import gymnasium
>>> from ltlaux.learning import DeepConfig, Trainer
>>> from ltlaux.envs.labelling import frozen_lake_labeller
>>> cfg = DeepConfig(steps=400, eval_interval=200, num_envs=4, hidden=(8,), learning_starts=100, batch_size=8)
>>> trainer = Trainer.create(gymnasium.make("FrozenLake-v1", is_slippery=False), "F goal",
...                          labeller=frozen_lake_labeller, config=cfg, behaviour="random")
>>> run = trainer.run()
>>> type(trainer.stepper).__name__, run.steps, run.stats["transitions"], int(run.visits.sum()) >= 400
('VectorStepSource', 400, 400, True)
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError, EnvError
from ltlaux.learning.counters import S_ACCEPTED, S_CELL, S_EP_STEP, S_EPISODE, S_STEPS, S_UB
from ltlaux.learning.stepping import StepSource

__all__ = ["VectorStepSource", "env_info", "vectorised"]


def _sub(obs: Any, i: int) -> Any:
    """Sub-env ``i``'s observation out of a vector env's batch (a ``Dict`` one entry by entry)."""
    return {k: _sub(v, i) for k, v in obs.items()} if isinstance(obs, dict) else obs[i]


def _add(counts: np.ndarray, trail: list[int]) -> None:
    if trail:
        counts += np.bincount(np.asarray(trail, dtype=np.int64), minlength=len(counts))


def env_info(info: dict[str, Any], i: int) -> dict[str, Any]:
    """Sub-env ``i``'s own info out of a vector env's stacked one (entries its ``_key`` mask
    leaves out are left out; nested dicts likewise).

    >>> stacked = {"prob": np.array([1.0, 0.5]), "_prob": np.array([True, True]),
    ...            "final_info": {"cell": np.array([0, 7]), "_cell": np.array([False, True])},
    ...            "_final_info": np.array([False, True])}
    >>> env_info(stacked, 1), env_info(stacked, 0)
    ({'prob': 0.5, 'final_info': {'cell': 7}}, {'prob': 1.0})
    """
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_"):
            continue
        mask = info.get("_" + key)
        if mask is not None and not bool(mask[i]):
            continue
        item = env_info(value, i) if isinstance(value, dict) else value[i]
        out[key] = item.item() if isinstance(item, np.generic) else item    # as the env itself gave it
    return out


def vectorised(source: StepSource, config: Any) -> StepSource:
    """``source`` itself, or a :class:`VectorStepSource` over it when ``config.num_envs > 1``.

    >>> import gymnasium
    >>> from ltlaux.learning.deep.config import DeepConfig
    >>> plain = StepSource(gymnasium.make("FrozenLake-v1"), None, ("goal",), 0)
    >>> vectorised(plain, DeepConfig()) is plain, type(vectorised(plain, DeepConfig(num_envs=2))).__name__
    (True, 'VectorStepSource')
    """
    n = int(getattr(config, "num_envs", 1))
    if n <= 1:
        return source
    out = VectorStepSource.__new__(VectorStepSource)
    out.__dict__.update(source.__dict__)
    out.num_envs = n
    out.mode = str(getattr(config, "vector", "sync"))
    out.vec = None
    out._version = None
    return out


class VectorStepSource(StepSource):
    """The step route over ``num_envs`` sub-environments (see the module docstring).

    >>> VectorStepSource.__mro__[1].__name__
    'StepSource'
    """

    num_envs: int
    mode: str
    vec: Any

    # -- the vector env ----------------------------------------------------------------------

    def _open(self, tr: Any) -> None:
        """Make the vector env (deep copies of the env) and start an episode in every sub-env."""
        from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv

        try:
            copies = [copy.deepcopy(self.env) for _ in range(self.num_envs)]
        except Exception as exc:  # noqa: BLE001 - the env's own refusal, in one line
            raise ConfigError(f"expected an env that can be copied for num_envs={self.num_envs}, got "
                              f"{type(exc).__name__}: {exc}") from None
        fns = [(lambda e=e: e) for e in copies]
        kind = AsyncVectorEnv if self.mode == "async" else SyncVectorEnv
        try:
            self.vec = kind(fns, autoreset_mode=AutoresetMode.SAME_STEP)
        except Exception as exc:  # noqa: BLE001 - e.g. an env that does not pickle for async
            raise ConfigError(f"expected an env gymnasium.vector.{kind.__name__} can run, got {type(exc).__name__}: "
                              f"{exc}") from None
        obs, info = self._vec_call(self.vec.reset, "reset", seed=int(self.seed))
        n = self.num_envs
        fresh = int(tr.state[S_STEPS]) == 0 and int(tr.state[S_EPISODE]) == 0
        self.v_obs: list[Any] = [None] * n
        self.v_ub = np.zeros(n, dtype=np.int64)
        self.v_ep_step = np.zeros(n, dtype=np.int64)
        self.v_trail: list[int] = []                  # sub-env 0's episode so far (its rows)
        self.first_pending = fresh                    # sub-env 0's first episode is the run's "first episode"
        self.started = int(tr.state[S_EPISODE])       # episodes started so far (each takes the rotation's next task)
        for i in range(n):
            self._begin(tr, i, _sub(obs, i), env_info(info, i), counted=fresh and i == 0)

    def _vec_call(self, method: Any, name: str, **kwargs: Any) -> Any:
        try:
            return method(**kwargs)
        except Exception as exc:  # noqa: BLE001 - a sub-env's own error, in one line
            raise EnvError(f"the env's {name} raised {type(exc).__name__}: {exc} (in a sub-env of "
                           f"gymnasium.vector, num_envs={self.num_envs})") from exc

    def _begin(self, tr: Any, i: int, obs: Any, info: dict[str, Any], counted: bool = False) -> None:
        """Sub-env ``i`` starts an episode at ``obs``: the next behaviour task of the rotation,
        started where the reset label leaves it (``counted``: the trainer counted its start)."""
        s = self.cell(tr, obs)
        letter = self.letter(obs, info)
        task = int(tr.episode_tasks[self.started % len(tr.episode_tasks)])
        self.started += 1
        if not counted:
            tr.visits[s] += 1
        self.v_ub[i] = self.starts(tr, letter)[task]
        self.v_ep_step[i] = 0
        self.v_obs[i] = obs
        if i == 0:
            self.v_trail = [s]

    def close(self) -> None:
        """Close the vector env (its worker processes, for ``"async"``)."""
        if self.vec is not None:
            self.vec.close()
            self.vec = None

    # -- the loop ----------------------------------------------------------------------------

    def run(self, tr: Any, uniforms: np.ndarray) -> None:
        """Take ``len(uniforms)`` transitions, ``num_envs`` per vector step (see the module docstring)."""
        n_env = self.num_envs
        if len(uniforms) % n_env:
            raise ConfigError(f"expected a stretch of a multiple of num_envs={n_env} steps, got {len(uniforms)}")
        learner = tr.learner
        learner.random_actions = bool(tr.behaviour.random_actions)
        if self.vec is None:
            self._open(tr)
        horizon = int(tr.config.horizon)
        pack = learner.pack
        for k in range(len(uniforms) // n_env):
            u = uniforms[k * n_env:(k + 1) * n_env]
            steps = int(tr.state[S_STEPS])
            packed = np.stack([pack(o) for o in self.v_obs])
            actions = learner.act_batch(packed, self.v_ub, u[:, 0], u[:, 1], steps)
            obs, reward, terminated, truncated, info = self._vec_call(self.vec.step, "step", actions=actions)
            terminated = np.asarray(terminated, dtype=bool)
            env_done = terminated | np.asarray(truncated, dtype=bool)
            last: list[Any] = [None] * n_env
            columns = np.empty(n_env, dtype=np.int64)
            cells = np.empty(n_env, dtype=np.int64)
            for i in range(n_env):
                inf = env_info(info, i)
                if env_done[i]:           # reset by the vector env in this step: the step's own end is final_*
                    last[i], last_info = inf["final_obs"], inf.get("final_info", {})
                else:
                    last[i], last_info = _sub(obs, i), inf
                columns[i] = self.letter(last[i], last_info, float(reward[i]), bool(terminated[i]))
                cells[i] = self.cell(tr, last[i])
            if tr.bank.version != self._version:     # a letter added a column
                learner.grow_states(tr)
                tr.refresh()
                self._version = tr.bank.version
            states = tr.bank
            nstates = states.num_states
            learner.store_batch(packed, actions, np.stack([pack(o) for o in last]), columns, terminated, self.v_ub)
            tr.state[S_STEPS] = steps + n_env
            learner.train_to(steps, steps + n_env)
            np.add.at(tr.visits, cells, 1)
            self.v_trail.append(int(cells[0]))
            ub2 = np.where(self.v_ub >= nstates, self.v_ub,
                           states.delta[np.minimum(self.v_ub, nstates - 1), columns]).astype(np.int64)
            self.v_ep_step += 1
            over = (self.v_ub >= nstates) | (ub2 >= nstates)
            ends = over | env_done | (self.v_ep_step >= horizon)
            accepted = (ub2 == states.accept_id) & (self.v_ub < nstates)
            self.v_ub = ub2
            mine = ends & ~env_done                          # the task or the horizon ended it: reset here
            for i in np.flatnonzero(ends).tolist():
                if accepted[i]:
                    tr.state[S_ACCEPTED] += 1
                self._finish(tr, i)
            for i in range(n_env):
                if not ends[i]:
                    self.v_obs[i] = last[i]
                elif env_done[i]:
                    self._begin(tr, i, _sub(obs, i), env_info(info, i))
            if mine.any():
                obs_r, info_r = self._vec_call(self.vec.reset, "reset", options={"reset_mask": mine})
                for i in np.flatnonzero(mine).tolist():
                    self._begin(tr, i, _sub(obs_r, i), env_info(info_r, i))
        tr.state[S_EP_STEP] = int(self.v_ep_step[0])
        tr.state[S_UB] = int(self.v_ub[0])
        tr.state[S_CELL] = int(self.v_trail[-1]) if self.v_trail else 0
        tr.visits_current[:] = 0
        _add(tr.visits_current, self.v_trail)

    def _finish(self, tr: Any, i: int) -> None:
        """Sub-env ``i``'s episode ended: count it (sub-env 0's visits as the last episode's, and
        as the first's on a fresh run)."""
        if i == 0:
            tr.visits_last[:] = 0
            _add(tr.visits_last, self.v_trail)
            if self.first_pending:
                tr.visits_first[:] = 0
                _add(tr.visits_first, self.v_trail)
                self.first_pending = False
            self.v_trail = []
        tr.state[S_EPISODE] += 1

    def resume_episode(self, tr: Any) -> None:
        """After a checkpoint was restored: every sub-env starts a new episode at its next reset
        (seeded from the run's seed and episode count)."""
        tr.state[S_EPISODE] += 1
        tr.state[S_EP_STEP] = 0
        self.close()                   # opened again, reset with this source's seed, at the next stretch
