"""Gymnasium wrappers for temporally extended tasks: the product of an env and a task.

:class:`TaskWrapper` runs a task's reward machine beside any Gymnasium environment,
reading the propositions of each state from a labeller (``labeller(obs, info) ->
frozenset``, by default ``info["propositions"]``). Semantics are those of docs/semantics.md:

- the trace starts with the label of the reset state: the automaton reads it in
  ``reset``;
- the reward is the reward machine's (for a formula: 1 on the step the trace first
  satisfies the task, else 0); the environment's own reward is kept in
  ``info["env_reward"]``;
- ``terminated`` when the automaton enters an accepting or a dead state (for an
  imported reward machine: its terminal sink), or when the env itself terminates;
- ``info["propositions"]`` (a sorted tuple) and ``info["automaton_state"]`` are set on
  every reset and step.

A task decided by the reset label alone (satisfied or violated before any action)
cannot be rewarded by ``reset``: ``info["task_done"]`` is then ``True`` and
``info["reset_reward"]`` holds the reward, and the first step terminates with reward 0.

Observations (``observation=``):

- ``"tuple"`` (default): ``(env observation, automaton state)``, a ``Tuple`` space;
- ``"dict"``: ``{"env": env observation, "automaton": automaton state}``, a ``Dict``
  space (Stable-Baselines3's ``MultiInputPolicy`` takes it);
- ``"index"``: one integer ``env_obs * U + automaton_state``, ``Discrete(S * U)``, for a
  ``Discrete(S)`` env (SB3's ``MlpPolicy`` one-hot encodes it);
- ``"onehot"``: ``Box`` of the flattened env observation (one-hot for discrete spaces)
  followed by the one-hot automaton state, float32.

>>> import homegrid
>>> env = TaskWrapper(homegrid.load_map("#####\\n#@.C#\\n#####\\n",
...     '[[object]]\\nname = "cup"\\nletter = "C"\\nzone = "k"\\ndescription = "A cup."\\n'), "F cup")
>>> obs, info = env.reset(seed=0)
>>> obs, info["automaton_state"], info["propositions"]
((6, 0), 0, ())
>>> env.step(1)[:3]
((7, 0), 0.0, False)
>>> obs, reward, terminated, truncated, info = env.step(1)
>>> obs, reward, terminated, info["propositions"]
((8, 1), 1.0, True, ('cup',))
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import automata
from ltlaux.errors import ConfigError
from ltlaux.envs.labelling import Labeller, as_letter, label_step, resolve_labeller

__all__ = ["TaskWrapper", "task_machine", "OBSERVATIONS"]

OBSERVATIONS = ("tuple", "dict", "index", "onehot")


def task_machine(task: Any) -> Any:
    """The reward machine of a task: a formula (string or Spot formula), an object with
    ``.formula`` (a generated auxiliary task), a DFA, an :class:`automata.RewardMachine`
    or an imported reward machine (:func:`automata.parse_reward_machine`).

    >>> task_machine("F a").num_states
    2
    >>> task_machine(automata.compile_dfa("F a")).num_states
    2
    >>> task_machine(3)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a task (a formula, a DFA or a reward machine), got int
    """
    if all(hasattr(task, a) for a in ("step", "initial", "num_states", "terminal")) and not isinstance(task, automata.DFA):
        return task
    if isinstance(task, automata.DFA):
        return automata.reward_machine(task)
    if hasattr(task, "formula") and not isinstance(task, str):
        task = task.formula
    if isinstance(task, str):
        return automata.reward_machine(automata.parse(task))
    try:
        import spot
    except ImportError:  # pragma: no cover - spot is a dependency
        spot = None
    if spot is not None and isinstance(task, spot.formula):
        return automata.reward_machine(task)
    raise ConfigError(f"expected a task (a formula, a DFA or a reward machine), got {type(task).__name__}")


class TaskWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """The product of ``env`` and a task's reward machine (see the module docstring).

    >>> import gymnasium
    >>> lake = gymnasium.make("FrozenLake-v1", is_slippery=False)
    >>> def label(obs, info):
    ...     return frozenset({"goal"} if obs == 15 else {"hole"} if obs in (5, 7, 11, 12) else ())
    >>> env = TaskWrapper(lake, "!hole U goal", label, observation="index")
    >>> env.observation_space
    Discrete(48)
    >>> obs, _ = env.reset(seed=0)
    >>> [env.step(a)[1:3] for a in (1, 1, 2, 2, 1, 2)][-1]     # down, down, right, right, down, right
    (1.0, True)
    """

    def __init__(self, env: gym.Env, task: Any, labeller: Labeller | None = None, *,
                 observation: str = "tuple") -> None:
        gym.utils.RecordConstructorArgs.__init__(self, task=task, labeller=labeller, observation=observation)
        gym.Wrapper.__init__(self, env)
        if observation not in OBSERVATIONS:
            raise ConfigError(f"expected observation one of {', '.join(OBSERVATIONS)}, got {observation!r}")
        if not isinstance(env.action_space, spaces.Space):
            raise ConfigError(f"expected a Gymnasium environment with an action space, got {type(env).__name__}")
        self.machine = task_machine(task)
        self.labeller = resolve_labeller(labeller)
        self.observation_mode = observation
        self.num_automaton_states = int(self.machine.num_states)
        self._q = int(self.machine.initial)
        self._done = False
        inner = env.observation_space
        u = self.num_automaton_states
        if observation == "tuple":
            self.observation_space = spaces.Tuple((inner, spaces.Discrete(u)))
        elif observation == "dict":
            self.observation_space = spaces.Dict({"env": inner, "automaton": spaces.Discrete(u)})
        elif observation == "index":
            if not isinstance(inner, spaces.Discrete):
                raise ConfigError(
                    f"expected a Discrete observation space for observation='index', got {type(inner).__name__}"
                )
            self.observation_space = spaces.Discrete(int(inner.n) * u)
        else:
            flat = spaces.flatten_space(inner)
            low = np.concatenate([np.asarray(flat.low, dtype=np.float32).reshape(-1), np.zeros(u, dtype=np.float32)])
            high = np.concatenate([np.asarray(flat.high, dtype=np.float32).reshape(-1), np.ones(u, dtype=np.float32)])
            self.observation_space = spaces.Box(low, high, dtype=np.float32)

    @property
    def automaton_state(self) -> int:
        """The reward machine's current state.

        >>> import homegrid
        >>> env = TaskWrapper(homegrid.make(), "F fridge"); _ = env.reset(seed=0)
        >>> env.automaton_state
        0
        """
        return self._q

    def _observe(self, obs: Any) -> Any:
        q = self._q
        mode = self.observation_mode
        if mode == "tuple":
            return (obs, q)
        if mode == "dict":
            return {"env": obs, "automaton": q}
        if mode == "index":
            return int(obs) * self.num_automaton_states + q
        flat = np.asarray(spaces.flatten(self.env.observation_space, obs), dtype=np.float32).reshape(-1)
        onehot = np.zeros(self.num_automaton_states, dtype=np.float32)
        onehot[q] = 1.0
        return np.concatenate([flat, onehot])

    def _label(self, obs: Any, info: dict[str, Any], reward: float = 0.0, terminated: bool = False) -> frozenset[str]:
        return as_letter(label_step(self.labeller, obs, info, reward, terminated))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the env and the automaton; the automaton reads the reset state's label."""
        obs, info = self.env.reset(seed=seed, options=options)
        letter = self._label(obs, info)
        self._q, reward, self._done = self.machine.step(int(self.machine.initial), letter)
        self._q = int(self._q)
        info = dict(info)
        info.update(propositions=tuple(sorted(letter)), automaton_state=self._q, task_done=bool(self._done),
                    reset_reward=float(reward))
        return self._observe(obs), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Step the env, then the automaton on the new state's label."""
        obs, env_reward, terminated, truncated, info = self.env.step(action)
        letter = self._label(obs, info, env_reward, terminated)
        if self._done:  # decided at reset (or stepped past the end): no more reward
            reward, done = 0.0, True
        else:
            q, reward, done = self.machine.step(self._q, letter)
            self._q = int(q)
        self._done = bool(done)
        info = dict(info)
        info.update(propositions=tuple(sorted(letter)), automaton_state=self._q, env_reward=env_reward)
        return self._observe(obs), float(reward), bool(done or terminated), bool(truncated), info

