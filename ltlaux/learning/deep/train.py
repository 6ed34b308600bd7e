"""The counterfactual DQN: one behaviour, every automaton state of every task, one replay buffer.

At every environment step ``(s, a, s')`` with label ``l'`` the transition is stored
for *every* non-terminal automaton state ``u`` of every task (target and auxiliaries),
with ``u' = delta[u, l']`` and the reward and end of the reward machines
(:func:`ltlaux.learning.deep.relabel.relabel`); with ``DeepConfig(relabel="behaviour")`` only
the behaviour task's current state is stored (the ablation). One network
``Q(features(s), u)`` learns them all with Double DQN targets from a target network,
the Huber loss and Adam.

Episode semantics are those of the tabular learner (``docs/learning.md``): after a
reset each task's automaton has read the reset observation's label; an episode ends
when the behaviour's task is satisfied or violated, at ``config.horizon`` steps, or when
the environment terminates or truncates. Only an automaton's end or the environment's
termination stops bootstrapping; the horizon and truncation do not.

Behaviours (:mod:`ltlaux.learning.behaviour`): ``"epsilon-greedy"`` on the target's
current state (the paper's method), ``"random"`` and ``"round-robin"`` over the tasks
not decided by the reset label, by episode.

Randomness: one ``numpy.random.Generator`` from ``config.seed`` draws the network's
initialisation seed, every exploration choice and every minibatch; the environment is
reset with ``seed=config.seed`` once. Runs with equal seeds are equal on the CPU with
the same number of torch threads. A checkpoint holds the networks, the optimiser, the
replay buffer, the generator, the counters and the environment (pickled, mid-episode),
so :meth:`DeepTrainer.load` continues bit-identically.

>>> import homegrid, torch
>>> env = homegrid.load_map("#####\\n#@.A#\\n#####\\n",
...     '[[object]]\\nname = "cup"\\nletter = "A"\\nzone = "k"\\ndescription = "A cup."\\n')
>>> cfg = DeepConfig(steps=300, eval_interval=150, learning_starts=50, hidden=(16,), horizon=10,
...                  epsilon_decay_steps=100, batch_size=32)
>>> run = train_deep(env, "F cup", [], config=cfg)
>>> run.curves.steps.tolist(), run.final_success, run.final_steps, run.optimal_steps
([0, 150, 300], (True,), (2,), (2,))
"""

from __future__ import annotations

import copy
import io
import os
import pickle
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.deep.features import CallableFeatures, Features, features_for
from ltlaux.learning.deep.network import Adam, QNetwork
from ltlaux.learning.deep.relabel import StateSpace
from ltlaux.learning.deep.replay import ReplayBuffer
from ltlaux.errors import CheckpointError, ConfigError
from ltlaux.envs.labelling import resolve_labeller
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour

__all__ = ["DeepCurves", "DeepRun", "DeepTrainer", "train_deep", "resume_deep", "task_optimum_steps"]

Progress = Callable[[int], None]
_KIND = "ltlaux.learning.deep.DeepTrainer"


# ---- results -----------------------------------------------------------------------------


@dataclass(frozen=True)
class DeepCurves:
    """Greedy evaluations during a run: ``steps (E,)``, per task ``success (E, T)`` and
    ``lengths (E, T)`` (steps of the greedy rollout; the horizon when it failed).

    >>> c = DeepCurves(np.array([0]), np.array([[True]]), np.array([[3]]))
    >>> c.to_dict()
    {'steps': [0], 'success': [[True]], 'lengths': [[3]]}
    """

    steps: np.ndarray
    success: np.ndarray
    lengths: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready lists."""
        return {"steps": self.steps.tolist(), "success": self.success.astype(bool).tolist(),
                "lengths": self.lengths.tolist()}


@dataclass
class DeepRun:
    """The outcome of :func:`train_deep`.

    ``final_success`` / ``final_steps``: greedy rollout of each task from the start at the
    end; ``optimal_steps``: the BFS optimum over grid x automaton when the environment has
    a homegrid ``World`` (else ``None``; ``-1`` unreachable within the horizon, ``0``
    decided by the start label); ``relabelled``: relabelled transitions stored;
    ``timing``: seconds spent in the environment, in relabelling and storing, and in
    network updates.

    >>> run = DeepRun(("Fa",), "epsilon-greedy", DeepConfig(), DeepCurves(np.array([0]), np.array([[True]]),
    ...               np.array([[2]])), (True,), (2,), (2,), 10, 3, 2, 10, 1.0, {})
    >>> run.optimal_success, run.to_dict()["tasks"][0]
    ((True,), {'formula': 'Fa', 'final_success': True, 'final_steps': 2, 'optimal_steps': 2, 'optimal': True})
    """

    tasks: tuple[str, ...]
    behaviour: str
    config: DeepConfig
    curves: DeepCurves
    final_success: tuple[bool, ...]
    final_steps: tuple[int, ...]
    optimal_steps: tuple[int, ...] | None
    steps: int
    episodes: int
    accepted_episodes: int
    relabelled: int
    seconds: float
    timing: dict[str, float]
    automaton_states: int = 0

    @property
    def optimal_success(self) -> tuple[bool, ...] | None:
        """Per task: the greedy rollout succeeded in the optimal number of steps."""
        if self.optimal_steps is None:
            return None
        return tuple(bool(s) and int(n) == int(o) for s, n, o in zip(self.final_success, self.final_steps,
                                                                       self.optimal_steps))

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        opt = self.optimal_steps or (None,) * len(self.tasks)
        ok = self.optimal_success or (None,) * len(self.tasks)
        return {
            "tasks": [{"formula": f, "final_success": bool(s), "final_steps": int(n),
                       "optimal_steps": None if o is None else int(o), "optimal": k}
                      for f, s, n, o, k in zip(self.tasks, self.final_success, self.final_steps, opt, ok)],
            "behaviour": self.behaviour,
            "config": self.config.to_dict(),
            "steps": self.steps,
            "episodes": self.episodes,
            "accepted_episodes": self.accepted_episodes,
            "relabelled": self.relabelled,
            "automaton_states": self.automaton_states,
            "seconds": self.seconds,
            "timing": dict(self.timing),
            "curves": self.curves.to_dict(),
        }


# ---- helpers -----------------------------------------------------------------------------


def _world(env: Any) -> Any | None:
    u = getattr(env, "unwrapped", env)
    w = getattr(u, "world", None)
    if w is not None and all(hasattr(w, n) for n in ("next_cell", "label_id", "letters", "start")):
        return w
    return None


def task_optimum_steps(env: Any, space: StateSpace, gamma: float, horizon: int) -> tuple[int, ...] | None:
    """The BFS optimum of every task from the start over grid x automaton, or ``None``
    when the environment exposes no homegrid ``World`` (dynamics as arrays).

    It is the tabular learner's exact optimum (:func:`ltlaux.learning.task_optimum`).

    >>> import homegrid
    >>> env = homegrid.make()
    >>> task_optimum_steps(env, StateSpace.from_tasks(["F fridge", "F(fridge & F stove)"]), 0.9, 500)
    (23, 28)
    """
    world = _world(env)
    if world is None:
        return None
    from ltlaux.learning import kernel
    from ltlaux.learning.evaluation import distances, task_optimum
    from ltlaux.learning.product import build_bank

    next_cell = np.asarray(world.next_cell, dtype=np.int32)
    label_id = np.asarray(world.label_id, dtype=np.int32)
    start = int(world.start)
    bank = build_bank(list(space.dfas), list(space.tasks), world.letters, start_letter=int(label_id[start]),
                      num_cells=int(next_cell.shape[0]), num_actions=int(next_cell.shape[1]))
    dist = distances(kernel.extended_delta_t(bank.delta), next_cell, label_id)
    opt = task_optimum(dist, bank.task_start, start, gamma, horizon)
    return tuple(int(x) if int(x) <= horizon else -1 for x in opt.steps)


def _rng_state(rng: np.random.Generator) -> dict[str, Any]:
    state = rng.bit_generator.state
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in state.items()}


def _features(features: Any, env: Any) -> Features:
    if features is None:
        return features_for(env.observation_space)
    if isinstance(features, Features):
        return features
    if callable(features):
        return CallableFeatures(features, env.observation_space.sample())
    raise ConfigError(f"expected features a Features, a callable obs -> vector or None, got {type(features).__name__}")


# ---- the trainer -------------------------------------------------------------------------


class DeepTrainer:
    """A deep run in progress (use :func:`train_deep` / :func:`resume_deep`; public for
    step-wise control: :meth:`advance`, :meth:`run`, :meth:`result`, :meth:`save`, :meth:`load`).

    >>> import homegrid, tempfile, pathlib
    >>> env = homegrid.load_map("#####\\n#@.A#\\n#####\\n",
    ...     '[[object]]\\nname = "cup"\\nletter = "A"\\nzone = "k"\\ndescription = "A cup."\\n')
    >>> cfg = DeepConfig(steps=200, eval_interval=100, learning_starts=20, hidden=(8,), batch_size=8, horizon=5)
    >>> t = DeepTrainer.create(env, "F cup", config=cfg); t.advance(60)
    >>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "deep.ckpt"; t.save(path)
    >>> again = DeepTrainer.load(path); again.advance(200); t.advance(200)
    >>> all(torch.equal(a, b) for a, b in zip(t.online.state_dict().values(), again.online.state_dict().values()))
    True
    >>> tmp.cleanup()
    """

    def __init__(self, env: Any, space: StateSpace, config: DeepConfig, behaviour: Behaviour,
                 labeller: Any = None, features: Any = None, eval_env: Any = None) -> None:
        self.env = env
        self.space = space
        self.config = config
        self.behaviour = behaviour
        self.labeller = resolve_labeller(labeller)
        self.features = _features(features, env)
        self.num_actions = int(env.action_space.n)
        self.rng = np.random.default_rng(config.seed)
        init_seed = int(self.rng.integers(2**62))
        U = max(space.num_states, 1)
        self.sparse = int(getattr(self.features, "hot", 0)) > 0
        self.online = QNetwork(self.features.dim, U, self.num_actions, config.hidden, seed=init_seed,
                               sparse=self.sparse)
        self.target = copy.deepcopy(self.online)
        for p in self.target.parameters():
            p.requires_grad_(False)
        self.optimiser = Adam(self.online.parameters(), lr=config.lr)
        sample = np.asarray(env.observation_space.sample())
        self.rows = space.num_states if config.relabel == "all" else 1
        self.buffer = ReplayBuffer(config.buffer_size, max(self.rows, 1), sample.shape, sample.dtype)
        self.eval_envs: list[Any] | None = eval_env
        self.optimum = task_optimum_steps(env, space, config.gamma, config.horizon)
        # counters and episode state
        self.step = 0
        self.updates = 0
        self.episodes = 0
        self.accepted = 0
        self.relabelled = 0
        self.timing = {"env": 0.0, "relabel": 0.0, "update": 0.0, "act": 0.0, "evaluate": 0.0}
        self.curve_steps: list[int] = []
        self.curve_success: list[np.ndarray] = []
        self.curve_lengths: list[np.ndarray] = []
        self.obs: Any = None
        self.u = 0
        self.task = 0
        self.t_episode = 0
        self._first_reset = True
        # cell visit counts (for heatmaps), when the environment reports info["cell"]
        world = _world(env)
        n_cells = int(np.asarray(world.next_cell).shape[0]) if world is not None else 0
        self.visits = np.zeros(n_cells, dtype=np.int64)
        self.visits_first = np.zeros(n_cells, dtype=np.int64)
        self.visits_current = np.zeros(n_cells, dtype=np.int64)
        self.visits_last = np.zeros(n_cells, dtype=np.int64)

    # -- construction ----------------------------------------------------------------------

    @classmethod
    def create(cls, env: Any, target: Any, aux_tasks: Iterable[Any] = (), behaviour: str | Behaviour = "epsilon-greedy",
               config: DeepConfig | None = None, *, seed: int | None = None, labeller: Any = None,
               features: Any = None) -> DeepTrainer:
        """A fresh run (see :func:`train_deep`)."""
        config = config if config is not None else DeepConfig()
        if not isinstance(config, DeepConfig):
            raise ConfigError(f"expected config a DeepConfig, got {type(config).__name__}")
        if seed is not None:
            config = config.replace(seed=seed)
        if isinstance(aux_tasks, (str, bytes)) or not isinstance(aux_tasks, Iterable):
            raise ConfigError(f"expected aux_tasks a list of tasks, got {aux_tasks!r}")
        if not hasattr(env, "action_space") or not hasattr(env.action_space, "n"):
            raise ConfigError(f"expected a Gymnasium environment with a Discrete action space, got {type(env).__name__}")
        space = StateSpace.from_tasks([target, *aux_tasks])
        trainer = cls(env, space, config, resolve_behaviour(behaviour), labeller, features)
        trainer.eval_envs = [copy.deepcopy(env) for _ in range(space.num_tasks)]
        trainer._reset()
        if trainer.space.start_states(trainer._reset_letter)[0] >= space.num_states:
            raise ConfigError(f"expected a target task that the start label does not decide, got {space.tasks[0]}")
        trainer._record()
        return trainer

    # -- the environment loop --------------------------------------------------------------

    def _reset(self) -> None:
        if self._first_reset:
            obs, info = self.env.reset(seed=self.config.seed)
            self._first_reset = False
        else:
            obs, info = self.env.reset()
        letter = frozenset(self.labeller(obs, info))
        self._count(info)
        self._reset_letter = letter
        self.space.column(letter)
        starts = self.space.start_states(letter)
        live = [t for t in range(self.space.num_tasks) if starts[t] < self.space.num_states]
        if self.behaviour.rotate and live:
            self.task = live[self.episodes % len(live)]
        else:
            self.task = 0
        self.obs = obs
        self.u = int(starts[self.task])
        self.t_episode = 0

    def _x(self, obs_batch: np.ndarray) -> torch.Tensor:
        if self.sparse:
            return torch.from_numpy(self.features.indices(obs_batch))
        return torch.from_numpy(self.features.batch(obs_batch))

    def _count(self, info: Any) -> None:
        cell = info.get("cell") if isinstance(info, dict) else None
        if cell is not None and 0 <= int(cell) < self.visits.shape[0]:
            self.visits[int(cell)] += 1
            self.visits_current[int(cell)] += 1

    def _q(self, net: QNetwork, obs_batch: np.ndarray, states: np.ndarray) -> torch.Tensor:
        return net(self._x(obs_batch), torch.from_numpy(np.asarray(states, dtype=np.int64)))

    def _act(self) -> int:
        cfg = self.config
        if self.behaviour.random_actions or self.u >= self.space.num_states \
                or self.rng.random() < cfg.epsilon_at(self.step):
            return int(self.rng.integers(self.num_actions))
        with torch.no_grad():
            q = self._q(self.online, np.asarray(self.obs)[None], np.array([self.u]))
        return int(torch.argmax(q[0]).item())

    def _env_step(self) -> None:
        t0 = time.perf_counter()
        action = self._act()
        t1 = time.perf_counter()
        next_obs, _, terminated, truncated, info = self.env.step(action)
        letter = frozenset(self.labeller(next_obs, info))
        self._count(info)
        t2 = time.perf_counter()
        col = self.space.column(letter)
        U = self.space.num_states
        if self.config.relabel == "all":
            states = np.arange(U, dtype=np.int32)
            nxt = self.space.delta[:, col]
        elif self.u < U:
            states = np.array([self.u], dtype=np.int32)
            nxt = self.space.delta[states, col]
        else:
            states = nxt = np.zeros(0, dtype=np.int32)
        done = (nxt >= U) | bool(terminated)
        reward = (nxt == self.space.accept_id).astype(np.float32)
        if len(states):
            self.buffer.add(self.obs, action, next_obs, states, nxt, reward, done)
        self.relabelled += len(states)
        if self.u < U:        # (a reset label that decides the behaviour task ends the episode after one step)
            self.u = int(self.space.delta[self.u, col])
        t3 = time.perf_counter()
        self.timing["act"] += t1 - t0
        self.timing["env"] += t2 - t1
        self.timing["relabel"] += t3 - t2
        self.obs = next_obs
        self.step += 1
        self.t_episode += 1
        if self.u >= U or terminated or truncated or self.t_episode >= self.config.horizon:
            self.accepted += int(self.u == self.space.accept_id)
            if self.episodes == 0:
                self.visits_first[:] = self.visits_current
            self.visits_last[:] = self.visits_current
            self.visits_current[:] = 0
            self.episodes += 1
            self._reset()

    def _update(self) -> None:
        cfg = self.config
        b = self.buffer.sample(self.rng, cfg.batch_size)
        U = self.space.num_states
        x, x2 = self._x(b["obs"]), self._x(b["next_obs"])
        u = torch.from_numpy(b["state"].astype(np.int64))
        done = torch.from_numpy(b["done"])
        u2 = torch.from_numpy(np.where(b["next_state"] >= U, 0, b["next_state"]).astype(np.int64))
        a = torch.from_numpy(b["action"])
        r = torch.from_numpy(b["reward"])
        with torch.no_grad():
            q_next_target = self.target(x2, u2)
            if cfg.double:
                best = self.online(x2, u2).argmax(dim=1, keepdim=True)
                q_next = q_next_target.gather(1, best).squeeze(1)
            else:
                q_next = q_next_target.max(dim=1).values
            y = r + cfg.gamma * (~done).float() * q_next
        q = self.online(x, u).gather(1, a[:, None]).squeeze(1)
        loss = F.huber_loss(q, y, delta=cfg.huber_delta)
        self.optimiser.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.online.parameters(), cfg.max_grad_norm)
        self.optimiser.step()
        self.updates += 1
        with torch.no_grad():
            if cfg.tau < 1.0:
                for p, pt in zip(self.online.parameters(), self.target.parameters()):
                    pt.mul_(1.0 - cfg.tau).add_(p, alpha=cfg.tau)
            elif self.updates % cfg.target_update == 0:
                self.target.load_state_dict(self.online.state_dict())

    def advance(self, until: int, progress: Progress | None = None,
                checkpoint_path: str | os.PathLike[str] | None = None, checkpoint_every: int | None = None) -> None:
        """Run until ``until`` total steps, evaluating every ``eval_interval`` steps; save
        every ``checkpoint_every`` steps and at the end when given a ``checkpoint_path``."""
        if not isinstance(until, (int, np.integer)) or isinstance(until, bool):
            raise ConfigError(f"expected until an integer number of steps, got {until!r}")
        if checkpoint_every is not None and (not isinstance(checkpoint_every, int) or checkpoint_every < 1):
            raise ConfigError(f"expected checkpoint_every an integer >= 1, got {checkpoint_every!r}")
        cfg = self.config
        last_saved, reported = self.step, self.step
        while self.step < until:
            self._env_step()
            if self.step >= cfg.learning_starts and self.step % cfg.train_every == 0:
                t0 = time.perf_counter()
                for _ in range(cfg.gradient_steps):
                    self._update()
                self.timing["update"] += time.perf_counter() - t0
            if self.step % cfg.eval_interval == 0:
                self._record()
            if progress is not None and (self.step - reported >= 1000 or self.step == until):
                progress(self.step - reported)
                reported = self.step
            if checkpoint_path is not None and checkpoint_every is not None and self.step - last_saved >= checkpoint_every:
                self.save(checkpoint_path)
                last_saved = self.step
        if checkpoint_path is not None:
            self.save(checkpoint_path)

    def run(self, steps: int | None = None, *, progress: Progress | None = None,
            checkpoint_path: str | os.PathLike[str] | None = None, checkpoint_every: int | None = None) -> DeepRun:
        """Advance to ``steps`` total (default ``config.steps``) and return the timed :class:`DeepRun`."""
        if steps is not None:
            if not isinstance(steps, int) or isinstance(steps, bool) or steps < self.step:
                raise ConfigError(f"expected steps an integer >= {self.step} (the run's current step), got {steps!r}")
            self.config = self.config.replace(steps=steps)
        began = time.perf_counter()
        self.advance(self.config.steps, progress, checkpoint_path, checkpoint_every)
        return self.result(time.perf_counter() - began)

    # -- evaluation ------------------------------------------------------------------------

    def evaluate(self) -> tuple[np.ndarray, np.ndarray]:
        """Greedy rollouts of every task from the start, in lockstep (one batched forward a
        step): ``(success bool (T,), steps int64 (T,))``. Ties go to the lowest action."""
        t0 = time.perf_counter()
        T, U, H = self.space.num_tasks, self.space.num_states, self.config.horizon
        envs = self.eval_envs or [copy.deepcopy(self.env) for _ in range(T)]
        self.eval_envs = envs
        obs, states = [], np.empty(T, dtype=np.int64)
        for t, e in enumerate(envs):
            o, info = e.reset(seed=self.config.seed)
            letter = frozenset(self.labeller(o, info))
            self.space.column(letter)
            states[t] = self.space.start_states(letter)[t]
            obs.append(o)
        success = states == self.space.accept_id
        lengths = np.zeros(T, dtype=np.int64)
        active = states < U
        for _ in range(H):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            with torch.no_grad():
                q = self._q(self.online, np.stack([np.asarray(obs[i]) for i in idx]), states[idx])
            actions = torch.argmax(q, dim=1).numpy()
            for i, a in zip(idx.tolist(), actions.tolist()):
                o, _, term, trunc, info = envs[i].step(int(a))
                obs[i] = o
                lengths[i] += 1
                col = self.space.column(frozenset(self.labeller(o, info)))
                states[i] = int(self.space.delta[states[i], col])
                if states[i] >= U or term or trunc:
                    active[i] = False
                    success[i] = states[i] == self.space.accept_id
        self.timing["evaluate"] += time.perf_counter() - t0
        return success, lengths

    def _record(self) -> None:
        success, lengths = self.evaluate()
        self.curve_steps.append(self.step)
        self.curve_success.append(success)
        self.curve_lengths.append(lengths)

    def result(self, seconds: float = 0.0) -> DeepRun:
        """The :class:`DeepRun` as of now (adds a final evaluation off the grid)."""
        steps, success, lengths = list(self.curve_steps), list(self.curve_success), list(self.curve_lengths)
        if steps[-1] != self.step:
            s, n = self.evaluate()
            steps.append(self.step)
            success.append(s)
            lengths.append(n)
        curves = DeepCurves(np.array(steps, dtype=np.int64), np.array(success, dtype=bool),
                            np.array(lengths, dtype=np.int64))
        return DeepRun(
            tasks=self.space.tasks, behaviour=self.behaviour.name, config=self.config, curves=curves,
            final_success=tuple(bool(x) for x in success[-1]), final_steps=tuple(int(x) for x in lengths[-1]),
            optimal_steps=self.optimum, steps=self.step, episodes=self.episodes, accepted_episodes=self.accepted,
            relabelled=self.relabelled, seconds=seconds, timing=dict(self.timing),
            automaton_states=self.space.num_states,
        )

    # -- persistence -----------------------------------------------------------------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save everything needed to continue bit-identically, atomically (temporary file,
        fsync, rename; :func:`ltlaux.learning.write_checkpoint`, checksummed).

        The environments are pickled with the run (an unpicklable environment is a
        :class:`~ltlaux.errors.CheckpointError`); load checkpoints only from sources you trust.
        """
        from ltlaux.learning.checkpoint import write_checkpoint

        state = {
            "online": self.online.state_dict(),
            "target": self.target.state_dict(),
            "optimiser": self.optimiser.state_dict(),
            "buffer": {k: (torch.from_numpy(v) if isinstance(v, np.ndarray) else v)
                       for k, v in self.buffer.state_dict().items()},
            "visits": {k: torch.from_numpy(getattr(self, k).copy())
                       for k in ("visits", "visits_first", "visits_current", "visits_last")},
        }
        blob = io.BytesIO()
        torch.save(state, blob)
        try:
            envs = pickle.dumps((self.env, self.eval_envs, self.obs))
        except Exception as exc:
            raise CheckpointError(f"expected a picklable environment, got {type(exc).__name__}: {exc} in {path}") from None
        meta = {
            "kind": _KIND,
            "tasks": list(self.space.tasks),
            "letters": [sorted(l) for l in self.space.letters],
            "config": self.config.to_dict(),
            "behaviour": self.behaviour.name,
            "behaviour_flags": {"random_actions": self.behaviour.random_actions, "rotate": self.behaviour.rotate},
            "rng": _rng_state(self.rng),
            "counters": {"step": self.step, "updates": self.updates, "episodes": self.episodes,
                         "accepted": self.accepted, "relabelled": self.relabelled, "u": self.u, "task": self.task,
                         "t_episode": self.t_episode, "first_reset": self._first_reset},
            "reset_letter": sorted(self._reset_letter),
            "timing": self.timing,
            "optimum": None if self.optimum is None else list(self.optimum),
            "curves": {"steps": self.curve_steps, "success": [s.tolist() for s in self.curve_success],
                       "lengths": [n.tolist() for n in self.curve_lengths]},
        }
        arrays = {"torch": np.frombuffer(blob.getvalue(), dtype=np.uint8), "envs": np.frombuffer(envs, dtype=np.uint8)}
        write_checkpoint(path, arrays, meta)

    @classmethod
    def load(cls, path: str | os.PathLike[str], *, labeller: Any = None, features: Any = None) -> DeepTrainer:
        """Continue a run saved by :meth:`save` (its environment comes from the checkpoint;
        give the ``labeller`` and ``features`` again when the run had its own)."""
        from ltlaux.learning.checkpoint import read_checkpoint

        arrays, meta = read_checkpoint(path)
        if not isinstance(meta, dict) or meta.get("kind") != _KIND:
            kind = meta.get("kind") if isinstance(meta, dict) else None
            raise CheckpointError(f"expected a deep training checkpoint, got kind {kind!r} in {path}")
        env, eval_envs, obs = pickle.loads(arrays["envs"].tobytes())
        config = DeepConfig.from_dict(meta["config"])
        flags = meta["behaviour_flags"]
        behaviour = Behaviour(meta["behaviour"], bool(flags["random_actions"]), bool(flags["rotate"]))
        space = StateSpace.from_tasks(meta["tasks"], letters=meta["letters"])
        t = cls(env, space, config, behaviour, labeller, features, eval_envs)
        state = torch.load(io.BytesIO(arrays["torch"].tobytes()), weights_only=True)
        t.online.load_state_dict(state["online"])
        t.target.load_state_dict(state["target"])
        t.optimiser.load_state_dict(state["optimiser"])
        t.buffer.load_state_dict({k: (v.numpy() if isinstance(v, torch.Tensor) else v) for k, v in state["buffer"].items()})
        for k, v in state["visits"].items():
            setattr(t, k, v.numpy().copy())
        t.rng = np.random.Generator(np.random.PCG64())
        t.rng.bit_generator.state = meta["rng"]
        c = meta["counters"]
        t.step, t.updates, t.episodes, t.accepted, t.relabelled = (int(c[k]) for k in
                                                                    ("step", "updates", "episodes", "accepted", "relabelled"))
        t.u, t.task, t.t_episode, t._first_reset = int(c["u"]), int(c["task"]), int(c["t_episode"]), bool(c["first_reset"])
        t._reset_letter = frozenset(meta["reset_letter"])
        t.obs = obs
        t.timing = {k: float(v) for k, v in meta["timing"].items()}
        cv = meta["curves"]
        t.curve_steps = [int(s) for s in cv["steps"]]
        t.curve_success = [np.array(s, dtype=bool) for s in cv["success"]]
        t.curve_lengths = [np.array(n, dtype=np.int64) for n in cv["lengths"]]
        return t


def train_deep(env: Any, target: Any, aux_tasks: Iterable[Any] = (), behaviour: str | Behaviour = "epsilon-greedy",
               config: DeepConfig | None = None, *, seed: int | None = None, labeller: Any = None,
               features: Any = None, progress: Progress | None = None,
               checkpoint_path: str | os.PathLike[str] | None = None, checkpoint_every: int | None = None) -> DeepRun:
    """Learn the target and every auxiliary task with one counterfactual DQN.

    ``env``: a Gymnasium environment with a ``Discrete`` action space; ``labeller(obs,
    info)``: the propositions after a step (default ``info["propositions"]``);
    ``features``: a :class:`~ltlaux.learning.deep.features.Features` or ``obs -> vector``
    callable (default from the observation space). See the module docstring.

    >>> import homegrid
    >>> env = homegrid.load_map("####\\n#@A#\\n####\\n",
    ...     '[[object]]\\nname = "cup"\\nletter = "A"\\nzone = "k"\\ndescription = "A cup."\\n')
    >>> run = train_deep(env, "F cup", ["F(cup & X[!] cup)"], config=DeepConfig(steps=100, eval_interval=100, hidden=(8,)))
    >>> run.tasks, run.automaton_states, run.relabelled          # 3 automaton states: each step is stored 3 times
    (('Fcup', 'F(cup & X[!]cup)'), 3, 300)
    """
    trainer = DeepTrainer.create(env, target, aux_tasks, behaviour, config, seed=seed, labeller=labeller,
                                 features=features)
    return trainer.run(progress=progress, checkpoint_path=checkpoint_path, checkpoint_every=checkpoint_every)


def resume_deep(path: str | os.PathLike[str], steps: int | None = None, *, labeller: Any = None,
                features: Any = None, progress: Progress | None = None, checkpoint_every: int | None = None) -> DeepRun:
    """Continue the run saved in ``path`` to ``steps`` total steps, saving back to it.

    >>> resume_deep("no/such.ckpt")
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected a readable checkpoint file, got FileNotFoundError: No such file or directory in no/such.ckpt
    """
    trainer = DeepTrainer.load(path, labeller=labeller, features=features)
    return trainer.run(steps, progress=progress, checkpoint_path=path, checkpoint_every=checkpoint_every)
