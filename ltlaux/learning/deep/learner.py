"""The deep learner: one task-conditioned Q-network over every automaton state, and a replay buffer.

The pipeline is the tabular learner's (:mod:`ltlaux.learning.trainer`): the same merged
automaton states with their reward-machine rewards, the same step loop, episodes,
curves, optima, results and checkpoints. What differs is the value function and the
update. Each real transition ``(s, a, s')`` with letter ``l'`` is stored once
(:class:`~ltlaux.learning.deep.replay.ReplayBuffer`); a sampled row pairs it with any
automaton state ``u`` of any task (counterfactual, as CRM) and reads ``u' = delta[u, l']``,
``r = reward[u, l']`` and ``done`` (``u'`` terminal or the env terminated) from the tables.
One network ``Q(features(s), u)`` (:class:`~ltlaux.learning.deep.network.QNetwork`) learns
them all: Double DQN targets from a target network, the Huber loss, Adam, gradient
clipping. Truncation (the horizon, the env's ``TimeLimit``) bootstraps. With ``optimism > 0``
the behaviour's choices and the bootstraps into the target's states add OPIQ's
count-based term (:mod:`ltlaux.learning.deep.optimism`).

The behaviour draws its uniforms from the run's Generator, as the tabular learner's does;
the network's initialisation and the minibatches come from a second Generator seeded from
the run's seed (``[seed, 1]``), so that the result does not depend on where the run is
cut into stretches, and a run resumed from a checkpoint continues as the pipeline's does.

>>> import torch
>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning import Trainer
>>> from ltlaux.learning.deep.config import DeepConfig
>>> torch.set_num_threads(1)
>>> cfg = DeepConfig(steps=400, eval_interval=200, learning_starts=50, hidden=(16,), horizon=10,
...                  epsilon_decay_steps=100, batch_size=16)
>>> trainer = Trainer.create(line_world(3), "F goal", config=cfg)
>>> run = trainer.run()
>>> run.learner, run.curves.steps.tolist(), run.final_success, run.final_steps, run.optimal_steps
('deep', [0, 200, 400], (True,), (2,), (2,))
"""

from __future__ import annotations

import copy
import time
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F

from ltlaux.errors import CheckpointError, ConfigError
from ltlaux.learning.checkpoint import jsonable_rng_state, rng_from
from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.deep.features import FEATURE_KINDS, CallableFeatures, Features, ModuleFeatures, features_for
from ltlaux.learning.deep.network import Adam, QNetwork, resolve_device
from ltlaux.learning.deep.optimism import VisitCounts
from ltlaux.learning.deep.replay import ReplayBuffer
from ltlaux.learning.deep.shaping import potentials
from ltlaux.learning.learner import Learner, StepHooks
from ltlaux.learning.counters import S_CELL, S_EP_STEP, S_STEPS, S_UB

__all__ = ["DeepLearner", "DeepModel", "make_features"]


def make_features(features: Any, observation_space: Any) -> Features:
    """A :class:`~ltlaux.learning.deep.features.Features` from ``features=`` (``None``: from the space).

    >>> import gymnasium as gym
    >>> make_features(None, gym.spaces.Discrete(3)).dim, make_features(lambda o: [o, o], gym.spaces.Discrete(3)).dim
    (3, 2)
    >>> make_features(5, gym.spaces.Discrete(3))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected features a Features, a torch module, a callable obs -> vector, one of auto, cnn, flat or None, got int
    """
    if features is None:
        return features_for(observation_space)
    if isinstance(features, str):
        return features_for(observation_space, features)
    if isinstance(features, Features):
        return features
    if isinstance(features, torch.nn.Module):
        return ModuleFeatures(features, observation_space.sample())
    if callable(features):
        return CallableFeatures(features, observation_space.sample())
    raise ConfigError("expected features a Features, a torch module, a callable obs -> vector, one of "
                      f"{', '.join(FEATURE_KINDS)} or None, got {type(features).__name__}")


class DeepLearner(Learner):
    """The counterfactual DQN (see the module docstring) over ``states``' automaton states.

    >>> import gymnasium as gym
    >>> from ltlaux.learning.states import TaskStates
    >>> learner = DeepLearner(TaskStates.from_tasks(["F a"]), DeepConfig(hidden=(8,)), gym.spaces.Discrete(4), 2)
    >>> learner.online.state_in.num_embeddings, learner.greedy([0, 3], np.array([0, 3]), np.array([0, 0])).shape
    (1, (2,))
    """

    name: ClassVar[str] = "deep"

    def __init__(self, states: Any, config: DeepConfig, observation_space: Any, num_actions: int,
                 features: Any = None) -> None:
        if not isinstance(config, DeepConfig):
            raise ConfigError(f"expected config a DeepConfig for the deep learner, got {type(config).__name__}")
        self.states = states
        self.config = config
        self.features = make_features(config.features if features is None else features, observation_space)
        self.num_actions = int(num_actions)
        self.rng = np.random.default_rng([int(config.seed), 1])
        init_seed = int(self.rng.integers(2**62))
        self.sparse = int(getattr(self.features, "hot", 0)) > 0
        self.device = resolve_device(config.device)
        self.online = QNetwork(self.features.dim, max(states.num_states, 1), self.num_actions, config.hidden,
                               seed=init_seed, sparse=self.sparse, extractor=self._extractor(),
                               heads=config.head == "state").to(self.device)
        self.target = copy.deepcopy(self.online)
        for p in self.target.parameters():
            p.requires_grad_(False)
        self.optimiser = Adam(self.online.parameters(), lr=config.lr)
        sample = self.features.pack(observation_space.sample())
        self.pack = self.features.pack
        self.buffer = ReplayBuffer(config.buffer_size, sample.shape, sample.dtype)
        self._obs_shape, self._obs_dtype = sample.shape, sample.dtype
        self.counts = VisitCounts(self.num_actions, config.optimism, config.optimism_power) if config.optimism > 0 else None
        self._mask: tuple[tuple[int, int], np.ndarray] | None = None
        self._phi: tuple[tuple[int, ...], np.ndarray] | None = None
        self.updates = 0
        self.random_actions = False           # set from the trainer's behaviour (step_hooks, Trainer)
        self._loss_sum: Any = 0.0
        self._loss_count = 0
        self.timing = {"update": 0.0, "act": 0.0}
        self._obs: Any = None
        self._action = 0

    # -- the network -------------------------------------------------------------------------

    def _extractor(self) -> Any:
        """The features' module factory (``None`` when the features add no module)."""
        return None if self.sparse or not self.features.has_module else self.features.module

    def _x(self, observations: Any) -> torch.Tensor:
        """The network's input of packed observations (on the learner's device)."""
        batch = np.asarray(observations)
        if self.sparse:
            return torch.from_numpy(self.features.indices(batch)).to(self.device)
        return torch.from_numpy(self.features.batch(batch)).to(self.device)

    def q_values(self, observations: Any, states: np.ndarray, network: Any = None) -> torch.Tensor:
        """``Q(features(obs), u)`` of a batch, ``(N, A)`` (the online network by default).

        Terminal ids (no value) are read as state 0; callers mask them."""
        u = torch.from_numpy(np.where(np.asarray(states) >= self.states.num_states, 0, states).astype(np.int64))
        with torch.no_grad():
            return (network or self.online)(self._x(observations), u.to(self.device))

    def greedy(self, observations: list[Any], rows: np.ndarray, states: np.ndarray) -> np.ndarray:
        """``argmax_a Q(obs, u)`` of every pair, one batched forward pass (ties: the lowest)."""
        if len(observations) == 0:
            return np.zeros(0, dtype=np.int64)
        packed = np.stack([self.pack(o) for o in observations])
        return torch.argmax(self.q_values(packed, states), dim=1).cpu().numpy()

    def targets(self, batch: dict[str, np.ndarray], x: torch.Tensor | None = None) -> torch.Tensor:
        """The regression targets of a minibatch: ``r + gamma * (1 - done) * Q_target(s', u', a*)``,
        where ``a*`` is the online network's choice (Double DQN; the target network's max with
        ``double=False``) and a done row (the automaton ended, or the env terminated) does not
        bootstrap (``x``: the batch's observations already packed, which advantage learning
        reads; packed here if not given)."""
        n = self.states.num_states
        dev = self.device
        x2 = self._x(batch["next_obs"])
        u2 = torch.from_numpy(np.where(batch["next_state"] >= n, 0, batch["next_state"]).astype(np.int64)).to(dev)
        done = torch.from_numpy(np.asarray(batch["done"], dtype=bool)).to(dev)
        r = torch.from_numpy(self._shaped(batch).astype(np.float32)).to(dev)
        with torch.no_grad():
            y = self._backup(r, done, self.target(x2, u2), lambda: self.online(x2, u2), self._bootstrap_bonus(batch))
            if self.config.advantage > 0:
                u = torch.from_numpy(np.asarray(batch["state"], dtype=np.int64)).to(dev)
                a = torch.from_numpy(np.asarray(batch["action"], dtype=np.int64)).to(dev)
                y = y - self._gap(self.target(self._x(batch["obs"]) if x is None else x, u), a)
            return y

    def _gap(self, q: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Advantage learning's correction ``alpha * (max_a q - q[action])`` over the last axis of
        ``q`` (``action`` broadcast over the axes before it)."""
        index = action.reshape(action.shape + (1,) * (q.dim() - action.dim())).expand(*q.shape[:-1], 1)
        taken = q.gather(-1, index).squeeze(-1)
        return self.config.advantage * (q.max(dim=-1).values - taken)

    def _backup(self, r: torch.Tensor, done: torch.Tensor, q_target: torch.Tensor, q_online: Any,
                bonus: torch.Tensor | None) -> torch.Tensor:
        """``r + gamma * (1 - done) * Q_target(s', u', a*)`` over the last axis (the actions) of
        ``q_target``: ``a*`` is ``q_online()``'s argmax with ``double`` (called only then), else
        ``q_target``'s own max; ``bonus`` (OPIQ's term, or ``None``) is added to both first."""
        cfg = self.config
        if bonus is not None:
            q_target = q_target + bonus
        if cfg.double:
            online = q_online() if bonus is None else q_online() + bonus
            q_next = q_target.gather(-1, online.argmax(dim=-1, keepdim=True)).squeeze(-1)
        else:
            q_next = q_target.max(dim=-1).values
        return r + cfg.gamma * (~done).float() * q_next

    def _shaped(self, rows: dict[str, np.ndarray]) -> np.ndarray:
        """The rows' rewards (float64), plus ``gamma * phi(u') - phi(u)`` when ``shaping`` > 0
        (``phi`` = 0 where the episode ends)."""
        reward = np.asarray(rows["reward"], dtype=np.float64)
        if self.config.shaping > 0:
            phi = self.potentials()
            ended = np.asarray(rows["done"], dtype=bool)
            reward = reward + self.config.gamma * np.where(ended, 0.0, phi[rows["next_state"]]) - phi[rows["state"]]
        return reward

    def potentials(self) -> np.ndarray:
        """``phi`` of every state id (``U + 2``: accept and dead last, 0), for ``shaping`` > 0,
        from the automaton tables as they stand (re-read when a letter or a state is added).

        >>> import gymnasium as gym
        >>> from ltlaux.learning.states import TaskStates
        >>> s = TaskStates.from_tasks(["F(a & F b)"], letters=[(), ("a",), ("b",)])
        >>> DeepLearner(s, DeepConfig(hidden=(4,), shaping=0.1), gym.spaces.Discrete(3), 2).potentials().round(2).tolist()
        [-0.2, -0.1, 0.0, 0.0]
        """
        states = self.states
        key = (states.version, states.num_states, len(states.letters))
        if self._phi is None or self._phi[0] != key:
            self._phi = (key, potentials(states.delta, self.config.shaping))
        return self._phi[1]

    def behaviour_states(self) -> np.ndarray:
        """``bool (U,)``: the automaton states the behaviour's task (the target) can reach.

        >>> import gymnasium as gym
        >>> from ltlaux.learning.states import TaskStates
        >>> s = TaskStates.from_tasks(["F a", "F(b & F a)"])
        >>> DeepLearner(s, DeepConfig(hidden=(4,)), gym.spaces.Discrete(3), 2).behaviour_states().tolist()
        [True, False]
        """
        states = self.states
        if self._mask is None or self._mask[0] != (states.version, states.num_states):
            mask = np.zeros(states.num_states, dtype=bool)
            mine = [u for u in states.task_states[0] if 0 <= u < states.num_states] if states.task_states else []
            mask[mine] = True
            self._mask = ((states.version, states.num_states), mask)
        return self._mask[1]

    def _bootstrap_bonus(self, batch: dict[str, np.ndarray]) -> torch.Tensor | None:
        """OPIQ's optimistic term on the rows that bootstrap into a behaviour state (else ``None``)."""
        if self.counts is None:
            return None
        u2 = np.asarray(batch["next_state"])
        n = self.states.num_states
        rows = (u2 < n) & ~np.asarray(batch["done"], dtype=bool)
        rows[rows] = self.behaviour_states()[u2[rows]]
        bonus = np.zeros((len(u2), self.num_actions), dtype=np.float32)
        if rows.any():
            bonus[rows] = self.counts.bonus(np.asarray(batch["next_obs"])[rows], u2[rows])
        return torch.from_numpy(bonus).to(self.device)

    def _optimistic(self, q: torch.Tensor, packed: np.ndarray, ub: np.ndarray) -> torch.Tensor:
        """``q`` plus the behaviour's optimistic term (unchanged without optimism)."""
        if self.counts is None:
            return q
        return q + torch.from_numpy(self.counts.bonus(packed, ub).astype(np.float32)).to(q.device)

    def targets_every_state(self, batch: dict[str, np.ndarray], x: torch.Tensor | None = None) -> torch.Tensor:
        """The regression targets ``(B, U)`` of a :meth:`ReplayBuffer.sample_every_state`
        batch for the per-state heads: :meth:`targets` of every (slot, state) row, from one
        forward pass of each network over the slots' next observations (``x``: the batch's
        observations already packed, which advantage learning reads; packed here if not given)."""
        n, dev = self.states.num_states, self.device
        nxt = np.asarray(batch["next_state"])
        size, width = nxt.shape
        flat = {"state": np.tile(np.arange(width), size), "next_state": nxt.reshape(-1),
                "reward": np.asarray(batch["reward"]).reshape(-1), "done": np.asarray(batch["done"]).reshape(-1),
                "next_obs": np.repeat(np.asarray(batch["next_obs"]), width, axis=0) if self.counts is not None else None}
        r = torch.from_numpy(self._shaped(flat).astype(np.float32).reshape(size, width)).to(dev)
        done = torch.from_numpy(np.asarray(batch["done"], dtype=bool)).to(dev)
        u2 = torch.from_numpy(np.where(nxt >= n, 0, nxt)).to(dev)[:, :, None].expand(-1, -1, self.num_actions)
        with torch.no_grad():
            x2 = self._x(batch["next_obs"])
            bonus = self._bootstrap_bonus(flat)
            y = self._backup(r, done, self.target.all_states(x2).gather(1, u2),     # (B, U, A): Q(s', u'(u), .)
                             lambda: self.online.all_states(x2).gather(1, u2),
                             None if bonus is None else bonus.view(size, width, -1))
            if self.config.advantage > 0:
                a = torch.from_numpy(np.asarray(batch["action"], dtype=np.int64)).to(dev)
                y = y - self._gap(self.target.all_states(self._x(batch["obs"]) if x is None else x), a)
            return y

    def _update(self) -> None:
        cfg = self.config
        if self.online.heads and cfg.relabel == "all":
            self._update_every_state()
            return
        b = self.buffer.sample(self.rng, cfg.batch_size, self.states, cfg.relabel)
        x = self._x(b["obs"])
        y = self.targets(b, x)
        dev = self.device
        q = self.online(x, torch.from_numpy(b["state"]).to(dev)).gather(
            1, torch.from_numpy(b["action"]).to(dev)[:, None]).squeeze(1)
        self._step(F.huber_loss(q, y, delta=cfg.huber_delta))

    def _update_every_state(self) -> None:
        """One update of the per-state heads: every sampled transition trains every state."""
        cfg = self.config
        b = self.buffer.sample_every_state(self.rng, cfg.batch_size, self.states)
        x = self._x(b["obs"])
        y = self.targets_every_state(b, x)
        dev = self.device
        a = torch.from_numpy(b["action"]).to(dev)[:, None, None].expand(-1, y.shape[1], 1)
        q = self.online.all_states(x).gather(2, a).squeeze(2)
        self._step(F.huber_loss(q, y, delta=cfg.huber_delta))

    def _step(self, loss: torch.Tensor) -> None:
        """The gradient step of one update's loss, then the target network's sync."""
        cfg = self.config
        self._loss_sum = self._loss_sum + loss.detach()
        self._loss_count += 1
        self.optimiser.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.online.parameters(), cfg.max_grad_norm)
        self.optimiser.step()
        self.updates += 1
        self.sync_target()

    def take_loss(self) -> float | None:
        """The mean loss of the updates since the last call (``None`` if none), for TensorBoard.

        >>> import gymnasium as gym
        >>> from ltlaux.learning.states import TaskStates
        >>> DeepLearner(TaskStates.from_tasks(["F a"]), DeepConfig(hidden=(4,)), gym.spaces.Discrete(3), 2).take_loss()
        """
        if self._loss_count == 0:
            return None
        mean = float(self._loss_sum) / self._loss_count
        self._loss_sum, self._loss_count = 0.0, 0
        return mean

    def sync_target(self) -> None:
        """After an update: Polyak averaging ``target <- (1 - tau) target + tau online`` when
        ``tau < 1``, else a hard copy every ``target_update`` updates."""
        cfg = self.config
        with torch.no_grad():
            if cfg.tau < 1.0:
                for p, pt in zip(self.online.parameters(), self.target.parameters()):
                    pt.mul_(1.0 - cfg.tau).add_(p, alpha=cfg.tau)
            elif self.updates % cfg.target_update == 0:
                self.target.load_state_dict(self.online.state_dict())

    # -- the step hooks ------------------------------------------------------------------------

    def step_hooks(self, tr: Any) -> StepHooks:
        """``(choose, observe)``: store, update on schedule, act epsilon-greedy (see :mod:`ltlaux.learning.learner`)."""
        cfg = self.config
        states = self.states
        random_actions = self.random_actions = bool(tr.behaviour.random_actions)
        num_actions = self.num_actions
        buffer = self.buffer
        pack = self.pack
        train_to = self.train_to
        counts = self.counts

        def choose(obs: Any, s: int, ub: int, r1: float, r2: float) -> int:
            eps = cfg.epsilon_at(int(tr.state[S_STEPS]))
            if random_actions or r1 < eps or ub >= states.num_states:   # decided by the reset label: random
                a = min(int(r2 * num_actions), num_actions - 1)
            else:
                t0 = time.perf_counter()
                packed, u = self.pack(obs)[None], np.array([ub])
                a = int(torch.argmax(self._optimistic(self.q_values(packed, u), packed, u), dim=1)[0])
                self.timing["act"] += time.perf_counter() - t0
            self._obs, self._action = obs, a
            return a

        def observe(obs2: Any, s2: int, l: int, flags: int, r1: float, r2: float) -> int:
            state = tr.state
            ub = int(state[S_UB])
            n = states.num_states
            if ub < n or cfg.relabel == "all":      # a step from a decided start has no behaviour state to store
                packed = pack(self._obs)
                buffer.add(packed, self._action, pack(obs2), column=l, terminated=bool(flags & 1), state=ub)
                if counts is not None and ub < n:
                    counts.add(packed, ub, self._action)
            steps = int(state[S_STEPS]) + 1
            state[S_STEPS] = steps
            train_to(steps - 1, steps)             # the schedule vectorised collection follows too
            ub2 = ub if ub >= n else int(states.delta[ub, l])
            state[S_UB] = ub2
            state[S_EP_STEP] += 1
            state[S_CELL] = s2
            self._obs = obs2
            if ub2 >= n:
                return -1
            if not flags & 2:
                return -2
            return choose(obs2, s2, ub2, r1, r2)

        return choose, observe, True

    # -- vectorised collection (ltlaux.learning.vector) ------------------------------------------

    def act_batch(self, packed: np.ndarray, ub: np.ndarray, r1: np.ndarray, r2: np.ndarray, step: int) -> np.ndarray:
        """The behaviour's actions of ``N`` sub-envs: epsilon-greedy on each one's automaton
        state ``ub`` (random for a decided state or a random behaviour), one forward pass for the
        greedy ones; ``r1``, ``r2``: each sub-env's uniforms, as :meth:`step_hooks`' ``choose``.

        >>> import gymnasium as gym
        >>> from ltlaux.learning.states import TaskStates
        >>> learner = DeepLearner(TaskStates.from_tasks(["F a"]), DeepConfig(hidden=(4,), epsilon_start=0.5,
        ...                       epsilon=0.5), gym.spaces.Discrete(3), 4)
        >>> learner.act_batch(np.array([0, 1]), np.array([0, 0]), np.array([0.1, 0.1]), np.array([0.0, 0.99]), 0).tolist()
        [0, 3]
        """
        n = self.num_actions
        actions = np.minimum((np.asarray(r2) * n).astype(np.int64), n - 1)
        eps = self.config.epsilon_at(int(step))
        greedy = (np.asarray(r1) >= eps) & (np.asarray(ub) < self.states.num_states)
        if self.random_actions:
            greedy[:] = False
        if greedy.any():
            t0 = time.perf_counter()
            idx = np.flatnonzero(greedy)
            u = np.asarray(ub)[idx]
            actions[idx] = torch.argmax(self._optimistic(self.q_values(packed[idx], u), packed[idx], u),
                                        dim=1).cpu().numpy()
            self.timing["act"] += time.perf_counter() - t0
        return actions

    def store_batch(self, packed: np.ndarray, actions: np.ndarray, next_packed: np.ndarray, columns: np.ndarray,
                    terminated: np.ndarray, ub: np.ndarray) -> None:
        """Store ``N`` real transitions at once (``ub``: each one's behaviour state; with
        ``relabel="behaviour"`` a transition from a decided start has none and is not stored)."""
        rows = (packed, actions, next_packed, columns, terminated, np.asarray(ub))
        if self.config.relabel != "all":
            keep = rows[-1] < self.states.num_states
            rows = tuple(np.asarray(x)[keep] for x in rows)
        self.buffer.add_batch(*rows)
        if self.counts is not None:
            mine = np.asarray(ub) < self.states.num_states
            self.counts.add_batch(np.asarray(packed)[mine], np.asarray(ub)[mine], np.asarray(actions)[mine])

    def train_to(self, before: int, after: int) -> None:
        """The updates due as the step count goes from ``before`` to ``after``: ``gradient_steps``
        for every multiple of ``train_every`` passed at or after ``learning_starts``.

        >>> import gymnasium as gym
        >>> from ltlaux.learning.states import TaskStates
        >>> learner = DeepLearner(TaskStates.from_tasks(["F a"], letters=[()]), DeepConfig(hidden=(4,), train_every=4,
        ...                       learning_starts=8, batch_size=2), gym.spaces.Discrete(3), 2)
        >>> learner.buffer.add(0, 1, 1, column=0, terminated=False, state=0)
        >>> learner.train_to(0, 8), learner.updates, learner.train_to(8, 16), learner.updates
        (None, 1, None, 3)
        """
        cfg = self.config
        low = max(int(before), cfg.learning_starts - 1)
        due = max(0, int(after) // cfg.train_every - low // cfg.train_every)
        if due == 0 or self.buffer.size == 0:
            return
        t0 = time.perf_counter()
        for _ in range(due * cfg.gradient_steps):
            self._update()
        self.timing["update"] += time.perf_counter() - t0

    # -- checkpoints and policies ----------------------------------------------------------------

    def arrays(self) -> dict[str, np.ndarray]:
        """Both networks, Adam's moments and the replay buffer, as arrays (no pickles)."""
        out: dict[str, np.ndarray] = {}
        for name, net in (("online", self.online), ("target", self.target)):
            for k, v in net.state_dict().items():
                out[f"deep.{name}.{k}"] = v.detach().cpu().numpy()
        for i, (m, v) in enumerate(zip(self.optimiser.m, self.optimiser.v)):
            out[f"deep.adam.m.{i}"] = m.cpu().numpy()
            out[f"deep.adam.v.{i}"] = v.cpu().numpy()
        out.update({f"deep.buffer.{k}": v for k, v in self.buffer.arrays().items()})
        if self.counts is not None:
            out.update({f"deep.counts.{k}": v for k, v in self.counts.arrays(self._obs_shape, self._obs_dtype).items()})
        return out

    def meta(self) -> dict[str, Any]:
        """Counters, the minibatch Generator's state and the buffer's position (JSON)."""
        return {"updates": self.updates, "adam_t": self.optimiser.t, "rng": jsonable_rng_state(self.rng),
                "buffer": self.buffer.meta(), "timing": dict(self.timing), "action": int(self._action)}

    def load(self, arrays: dict[str, np.ndarray], meta: dict[str, Any], where: str) -> None:
        """Restore :meth:`arrays` and :meth:`meta` output (a checkpoint of the same run's settings)."""
        try:
            for name, net in (("online", self.online), ("target", self.target)):
                keys = list(net.state_dict())
                net.load_state_dict({k: torch.from_numpy(np.array(arrays[f"deep.{name}.{k}"])) for k in keys})
            dev = self.device
            state = {"m": [torch.from_numpy(np.array(arrays[f"deep.adam.m.{i}"])).to(dev) for i in range(len(self.optimiser.m))],
                     "v": [torch.from_numpy(np.array(arrays[f"deep.adam.v.{i}"])).to(dev) for i in range(len(self.optimiser.v))],
                     "t": int(meta["adam_t"])}
            self.optimiser.load_state_dict(state)
        except (KeyError, RuntimeError) as exc:
            raise CheckpointError(f"expected the deep learner's networks of this run's shape, got {type(exc).__name__}: "
                                  f"{exc} in {where}") from None
        prefix = "deep.buffer."
        self.buffer.load({k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}, meta["buffer"], where)
        if self.counts is not None:
            try:
                self.counts.load({k: arrays[f"deep.counts.{k}"] for k in ("obs", "state", "count")},
                                 self._obs_shape, self._obs_dtype, where)
            except KeyError:
                raise CheckpointError(f"expected the deep learner's visit counts (optimism > 0), got none in {where}") from None
        self.rng = rng_from(meta["rng"], where)
        self.updates = int(meta["updates"])
        self.timing = {k: float(v) for k, v in meta["timing"].items()}
        self._action = int(meta.get("action", 0))

    def model(self, observations: Any) -> DeepModel:
        """The greedy policy of every state, from the online network (:class:`DeepModel`)."""
        return DeepModel(self)

    def stats(self) -> dict[str, Any]:
        """Network updates, transitions stored, the counterfactual rows they stand for, timings."""
        rows = self.buffer.added * (self.states.num_states if self.config.relabel == "all" else 1)
        return {"updates": self.updates, "transitions": self.buffer.added, "relabelled": rows,
                "timing": dict(self.timing)}


class DeepModel:
    """``model(obs, u) -> action``: greedy on the online network (terminal states: action 0).

    >>> import gymnasium as gym
    >>> from ltlaux.learning.states import TaskStates
    >>> m = DeepModel(DeepLearner(TaskStates.from_tasks(["F a"]), DeepConfig(hidden=(4,)), gym.spaces.Discrete(3), 2))
    >>> m(0, 0) in (0, 1), m(0, 5)
    (True, 0)
    """

    def __init__(self, learner: DeepLearner) -> None:
        self.learner = learner

    def __call__(self, obs: Any, u: int) -> int:
        if not 0 <= int(u) < self.learner.states.num_states:
            return 0
        return int(self.learner.greedy([obs], np.array([0]), np.array([int(u)]))[0])
