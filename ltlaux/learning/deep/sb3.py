"""Counterfactual experience for Stable-Baselines3's DQN (optional extra ``ltlaux[sb3]``).

:class:`CounterfactualEnv` wraps an environment for one task at a time (the behaviour):
its observation is ``[features(obs), one-hot(automaton state)]`` over the merged
automaton states of *every* task (:class:`ltlaux.learning.states.TaskStates`, every state), its reward and end
come from the behaviour task's reward machine, and each step's ``info`` carries the
letter's column. :class:`CounterfactualReplayBuffer`, given to SB3's ``DQN`` as its
``replay_buffer_class``, stores each real transition once for every automaton state
(``u' = delta[u, l']``, reward 1 on entering acceptance, done on acceptance, death or
the environment's termination), so SB3 users keep their tooling and learn every task.

>>> import homegrid
>>> env = homegrid.load_map("#####\\n#@.A#\\n#####\\n",
...     '[[object]]\\nname = "cup"\\nletter = "A"\\nzone = "k"\\ndescription = "A cup."\\n', max_episode_steps=None)
>>> model, wrapped = counterfactual_dqn(env, "F cup", ["F(cup & X[!] cup)"], horizon=10, learning_starts=20,
...                                     policy_kwargs={"net_arch": [16]}, seed=0)
>>> _ = model.learn(60)
>>> model.replay_buffer.size() == 60 * wrapped.space.num_states
True
"""

from __future__ import annotations

import copy
from collections.abc import Iterable
from typing import Any

import gymnasium as gym
import numpy as np

from ltlaux.learning.deep.features import CallableFeatures, Features, features_for
from ltlaux.learning.states import TaskStates
from ltlaux.errors import ConfigError
from ltlaux.envs.labelling import label_step, resolve_labeller

try:
    from stable_baselines3.common.buffers import ReplayBuffer as _SB3ReplayBuffer
except ImportError as exc:  # pragma: no cover - the extra is not installed
    raise ImportError("ltlaux.learning.deep.sb3 needs Stable-Baselines3: pip install 'ltlaux[sb3]'") from exc

__all__ = ["CounterfactualEnv", "CounterfactualReplayBuffer", "counterfactual_dqn", "evaluate_sb3"]


class CounterfactualEnv(gym.Wrapper):
    """One task of many as an SB3-ready environment (see the module docstring).

    ``task``: the behaviour's task index (0, the target, by default); ``horizon``: steps
    before truncation (``None``: the wrapped environment's own limit only).

    >>> import homegrid
    >>> env = CounterfactualEnv(homegrid.make(), ["F fridge", "F(fridge & F stove)"])
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, env.space.num_states, obs[-3:].tolist()     # 609 cells + one-hot of 3 states
    ((612,), 3, [1.0, 0.0, 0.0])
    """

    def __init__(self, env: gym.Env, tasks: Iterable[Any], *, features: Any = None, labeller: Any = None,
                 horizon: int | None = None, task: int = 0) -> None:
        super().__init__(env)
        self.space = TaskStates.from_tasks(list(tasks))
        if features is None:
            self.features: Features = features_for(env.observation_space)
        elif isinstance(features, Features):
            self.features = features
        else:
            self.features = CallableFeatures(features, env.observation_space.sample())
        self.labeller = resolve_labeller(labeller)
        self.horizon = horizon
        self.task = int(task)
        dim = self.features.dim + self.space.num_states
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(dim,), dtype=np.float32)
        self.u = 0
        self.t = 0

    def _obs(self, obs: Any, u: int) -> np.ndarray:
        onehot = np.zeros(self.space.num_states, dtype=np.float32)
        if u < self.space.num_states:
            onehot[u] = 1.0
        return np.concatenate([self.features(obs), onehot])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        letter = frozenset(label_step(self.labeller, obs, info))
        self.space.column(letter)
        self.u = int(self.space.start_states(letter)[self.task])
        if self.u >= self.space.num_states:
            raise ConfigError(f"expected a task that the start label does not decide, got {self.space.tasks[self.task]}")
        self.t = 0
        return self._obs(obs, self.u), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, env_reward, terminated, truncated, info = self.env.step(action)
        col = self.space.column(frozenset(label_step(self.labeller, obs, info, env_reward, terminated)))
        reward = float(self.space.reward[self.u, col])
        self.u = int(self.space.delta[self.u, col])
        self.t += 1
        info = dict(info, ltlaux_column=col, ltlaux_env_terminated=bool(terminated))
        over = self.u >= self.space.num_states
        truncated = bool(truncated) or (self.horizon is not None and self.t >= self.horizon)
        return self._obs(obs, self.u), reward, bool(over or terminated), truncated, info


class CounterfactualReplayBuffer(_SB3ReplayBuffer):
    """SB3's replay buffer, storing each real transition for every automaton state.

    Give ``replay_buffer_kwargs={"space": wrapped.space, "feature_dim": wrapped.features.dim}``
    (what :func:`counterfactual_dqn` does). The rows go in vectorised over the states,
    oldest first overwritten; ``buffer_size`` counts rows.

    >>> CounterfactualReplayBuffer.__mro__[1].__name__
    'ReplayBuffer'
    """

    def __init__(self, *args: Any, space: TaskStates, feature_dim: int, **kwargs: Any) -> None:
        kwargs["optimize_memory_usage"] = False      # rows of one step are not consecutive observations
        kwargs["handle_timeout_termination"] = False  # every row carries its own exact done
        super().__init__(*args, **kwargs)
        self.space = space
        self.feature_dim = int(feature_dim)

    def add(self, obs: np.ndarray, next_obs: np.ndarray, action: np.ndarray, reward: np.ndarray,
            done: np.ndarray, infos: list[dict[str, Any]]) -> None:
        """Store ``U`` relabelled rows for each of the ``n_envs`` transitions."""
        U, F = self.space.num_states, self.feature_dim
        obs = np.asarray(obs, dtype=np.float32).reshape(self.n_envs, -1)
        next_obs = np.asarray(next_obs, dtype=np.float32).reshape(self.n_envs, -1)
        action = np.asarray(action).reshape(self.n_envs, -1)
        eye = np.eye(U + 2, U, dtype=np.float32)          # rows U, U + 1 (terminal) are all zeros
        for i in range(self.n_envs):
            col = int(infos[i]["ltlaux_column"])
            nxt = self.space.delta[:, col]
            rows_obs = np.concatenate([np.broadcast_to(obs[i, :F], (U, F)), eye[:U]], axis=1)
            rows_next = np.concatenate([np.broadcast_to(next_obs[i, :F], (U, F)), eye[nxt]], axis=1)
            rows_reward = self.space.reward[:, col].astype(np.float32)
            rows_done = ((nxt >= U) | bool(infos[i].get("ltlaux_env_terminated", False))).astype(np.float32)
            idx = (self.pos + np.arange(U)) % self.buffer_size
            self.observations[idx, i] = rows_obs.reshape((U, *self.obs_shape))
            self.next_observations[idx, i] = rows_next.reshape((U, *self.obs_shape))
            self.actions[idx, i] = action[i]
            self.rewards[idx, i] = rows_reward
            self.dones[idx, i] = rows_done
            self.timeouts[idx, i] = 0.0
        if self.pos + U >= self.buffer_size:
            self.full = True
        self.pos = (self.pos + U) % self.buffer_size


def counterfactual_dqn(env: gym.Env, target: Any, aux_tasks: Iterable[Any] = (), *, features: Any = None,
                       labeller: Any = None, horizon: int | None = None, **dqn_kwargs: Any) -> tuple[Any, CounterfactualEnv]:
    """An SB3 ``DQN`` (``MlpPolicy``) learning every task from the target's behaviour.

    Returns ``(model, wrapped env)``; ``dqn_kwargs`` go to ``DQN`` (``buffer_size``
    counts relabelled rows, default 100,000). See the module docstring.

    >>> import homegrid
    >>> model, wrapped = counterfactual_dqn(homegrid.make(), "F(fridge & F stove)", ["F stove"], horizon=50)
    >>> type(model).__name__, type(model.replay_buffer).__name__, wrapped.space.num_states
    ('DQN', 'CounterfactualReplayBuffer', 2)
    """
    from stable_baselines3 import DQN

    wrapped = CounterfactualEnv(env, [target, *aux_tasks], features=features, labeller=labeller, horizon=horizon)
    kwargs = {"buffer_size": 100_000, "verbose": 0, "device": "cpu", **dqn_kwargs}
    model = DQN("MlpPolicy", wrapped, replay_buffer_class=CounterfactualReplayBuffer,
                replay_buffer_kwargs={"space": wrapped.space, "feature_dim": wrapped.features.dim}, **kwargs)
    return model, wrapped


def evaluate_sb3(model: Any, wrapped: CounterfactualEnv, horizon: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Greedy rollouts of every task from the start: ``(success bool (T,), steps int64 (T,))``.

    >>> import homegrid
    >>> env = homegrid.load_map("####\\n#@A#\\n####\\n",
    ...     '[[object]]\\nname = "cup"\\nletter = "A"\\nzone = "k"\\ndescription = "A cup."\\n', max_episode_steps=None)
    >>> model, wrapped = counterfactual_dqn(env, "F cup", policy_kwargs={"net_arch": [8]}, seed=0)
    >>> success, steps = evaluate_sb3(model, wrapped, horizon=3); success.shape, steps.shape
    ((1,), (1,))
    """
    T = wrapped.space.num_tasks
    success = np.zeros(T, dtype=bool)
    lengths = np.zeros(T, dtype=np.int64)
    for t in range(T):
        e = copy.deepcopy(wrapped)
        e.task = t
        try:
            obs, _ = e.reset(seed=seed)
        except ConfigError:
            success[t] = e.u == e.space.accept_id
            continue
        for _ in range(horizon):
            action, _ = model.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = e.step(int(action))
            lengths[t] += 1
            if terminated or truncated:
                success[t] = reward > 0
                break
    return success, lengths
