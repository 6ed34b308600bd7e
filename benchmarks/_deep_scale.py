"""What ``benchmarks/deep.py``'s parts ``doorkey``, ``peers``, ``vector`` and ``paper`` share (not a benchmark by itself).

- :func:`doorkey_tasks`: the DoorKey target ``F(key & F(door & F goal))`` and auxiliary
  tasks generated from the propositions an exploration observed (as ``ltlaux train
  --aux-from-generate`` does on an env without a catalogue), each checked satisfiable.
- :func:`held_out_success`: greedy target success over layouts no training run reset to
  (the first reset seeded with :data:`HELD_OUT_SEED`, later ones continuing the env's
  generator: 20 layouts), the same loop for every learner.
- :func:`run_ltlaux`, :func:`run_sb3`, :func:`run_pycrm`: one learner on DoorKey images
  with the same network (:class:`~ltlaux.learning.deep.features.Image`'s convolutions,
  then 128 x 128), batch, update schedule, exploration, target copies and learning rate
  (:data:`SETTINGS`), trained in stretches of ``every`` steps with a held-out evaluation
  between them (not timed). A run stops at the first evaluation with success >= 0.9 or
  at its budget; steps/s are its training steps over its training seconds.

  - ltlaux: target and auxiliary tasks, every transition relabelled for every automaton
    state of every task (``double=False``: the plain max target, as SB3's DQN);
  - Stable-Baselines3 ``DQN`` on the target alone: ``TaskWrapper(observation="dict")``,
    ``MultiInputPolicy`` with the same convolutions as its features extractor;
  - pycrm ``CounterfactualDQN`` (PyPI ``pyrewardmachines``): a ``CrossProduct`` whose
    reward machine is the merged automaton states of the same tasks (one transition
    expression per destination, the letters' minterms), a labelling function that is
    ``minigrid_labeller`` (given the ground step's reward and termination, which pycrm's
    labelling functions do not see), the image flattened into its observation and read
    back by the same convolutions. Its buffer holds rows, each inserted by
    ``ReplayBuffer.add``; it is capped at :data:`PYCRM_BUFFER_ROWS`.

Running this file does nothing (``make bench`` runs every ``benchmarks/*.py``).
"""

from __future__ import annotations

import time
from typing import Any, Callable

import numpy as np

DOORKEY = "MiniGrid-DoorKey-5x5-v0"
TARGET = "F(key & F(door & F goal))"
HELD_OUT_SEED = 10_000
HELD_OUT_LAYOUTS = 20
PYCRM_BUFFER_ROWS = 1_000_000

#: The settings every learner of part ``peers`` shares (the DeepConfig defaults, double off).
SETTINGS: dict[str, Any] = dict(hidden=(128, 128), batch_size=64, train_every=4, gradient_steps=1, buffer_size=100_000,
                                lr=5e-4, gamma=0.95, learning_starts=1_000, target_update=500, epsilon=0.1,
                                epsilon_start=1.0, exploration_fraction=0.4, horizon=200, max_grad_norm=10.0)


OBJECTS_ROOM = "ltlaux.envs.minigrid_rooms:ObjectsRoom-v0"
OBJECTS_TARGET = "F(red_ball & F(blue_key & F green_box))"


def doorkey_env(image_only: bool = True, env_id: str = DOORKEY, categorical: bool = False) -> Any:
    """DoorKey-5x5 (or ``env_id``), a new layout every reset; its image alone (``ImgObsWrapper``) or Minigrid's Dict;
    ``categorical``: the image declared categorical first (``CategoricalImage``: read one-hot by an MLP, not a CNN)."""
    from minigrid.wrappers import ImgObsWrapper

    from ltlaux.envs.loading import make_env
    from ltlaux.envs.minigrid import CategoricalImage

    env = make_env(env_id)
    if categorical:
        env = CategoricalImage(env)
    return ImgObsWrapper(env) if image_only else env


def doorkey_tasks(n_aux: int, seed: int = 0, env_id: str = DOORKEY, target_text: str = TARGET) -> tuple[str, list[str]]:
    """The target and ``n_aux`` generated auxiliary tasks (see the module docstring)."""
    import automata
    from ltlaux.envs.minigrid import minigrid_labeller
    from ltlaux.generation.context import ExperienceContext
    from ltlaux.generation.discovery import discover_catalogue
    from ltlaux.generation.experience import DEFAULT_EXPLORE_STEPS
    from ltlaux.generation.feasibility import graph_of
    from ltlaux.generation.generate import generate_auxiliary_tasks

    env = doorkey_env(env_id=env_id)
    target = automata.parse(target_text)
    catalogue, experience = discover_catalogue(env, target, DEFAULT_EXPLORE_STEPS, seed=seed, labeller=minigrid_labeller)
    context = ExperienceContext(experience=experience, labeller=minigrid_labeller)
    graph = graph_of(env, minigrid_labeller, experience)
    aux = generate_auxiliary_tasks(target, catalogue, n=n_aux, seed=seed, context=context, graph=graph)
    return target_text, [str(a.formula) for a in aux]


def held_out_success(act: Callable[[Any, Any], int], start: Callable[[Any, dict], Any],
                     advance: Callable[[Any, frozenset], Any], done: Callable[[Any], bool | None],
                     horizon: int = 200) -> float:
    """Greedy target success over :data:`HELD_OUT_LAYOUTS` held-out layouts; ``start(obs, info)``
    gives the automaton's state at a reset, ``advance(q, letter)`` its next, ``done(q)`` True
    (accepted), False (dead) or None, ``act(obs, q)`` the action."""
    from ltlaux.envs.minigrid import minigrid_labeller

    env = doorkey_env()
    wins = 0
    for k in range(HELD_OUT_LAYOUTS):
        obs, info = env.reset(seed=HELD_OUT_SEED) if k == 0 else env.reset()
        q = start(obs, info)
        for _ in range(horizon):
            obs, reward, terminated, truncated, info = env.step(int(act(obs, q)))
            q = advance(q, minigrid_labeller(obs, info, float(reward), bool(terminated)))
            verdict = done(q)
            if verdict is not None:
                wins += bool(verdict)
                break
            if terminated or truncated:
                break
    return wins / HELD_OUT_LAYOUTS


def _machine_of(task: str) -> Any:
    import automata

    return automata.reward_machine(automata.parse(task))


def _rm_callbacks(task: str) -> tuple[Any, Any, Any]:
    """``start``, ``advance``, ``done`` of :func:`held_out_success` from the task's reward
    machine; the automaton's state is ``(machine state, rewarded so far)``."""
    from ltlaux.envs.minigrid import minigrid_labeller

    rm = _machine_of(task)

    def start(obs: Any, info: dict) -> Any:
        q, r, _ = rm.step(rm.initial, frozenset(minigrid_labeller(obs, info, 0.0, False)))
        return (q, r > 0)

    def advance(q: Any, letter: frozenset) -> Any:
        q2, r, _ = rm.step(q[0], frozenset(letter))
        return (q2, q[1] or r > 0)

    def done(q: Any) -> bool | None:
        return bool(q[1]) if bool(rm.terminal[q[0]]) else None

    return start, advance, done


def _stretches(train: Callable[[int], None], evaluate: Callable[[], float], budget: int, every: int,
               timed_after: int | None = None, progress: str | None = None) -> dict[str, Any]:
    """Train in stretches of ``every`` steps, evaluate between (untimed), stop at >= 0.9 or the
    budget; with ``timed_after``: ``timed_after`` steps untimed, then ``budget - timed_after``
    timed, no evaluation (:func:`speed`); ``progress``: a line on stderr after each evaluation,
    starting with it."""
    if timed_after is not None:
        train(timed_after)
        began = time.perf_counter()
        train(budget - timed_after)
        seconds = time.perf_counter() - began
        return {"steps": budget - timed_after, "seconds": seconds, "curve": [], "learned_at_step": None,
                "seconds_to_learned": None, "steps_per_second": (budget - timed_after) / seconds}
    steps, seconds, curve = 0, 0.0, []
    reached: tuple[int, float] | None = None
    while steps < budget:
        n = min(every, budget - steps)
        began = time.perf_counter()
        train(n)
        seconds += time.perf_counter() - began
        steps += n
        rate = evaluate()
        curve.append((steps, rate))
        if progress:
            import sys

            print(f"{progress}: step {steps:,}, held-out target success {rate:.2f}, {seconds:.0f} s training",
                  file=sys.stderr, flush=True)
        if rate >= 0.9:
            reached = (steps, seconds)
            break
    return {"steps": steps, "seconds": seconds, "steps_per_second": steps / seconds if seconds else float("nan"),
            "curve": curve, "learned_at_step": None if reached is None else reached[0],
            "seconds_to_learned": None if reached is None else reached[1]}


def run_ltlaux(tasks: tuple[str, list[str]], seed: int, budget: int, every: int, num_envs: int = 1,
               vector: str = "sync", image_only: bool = True, env_id: str = DOORKEY, horizon: int | None = None,
               every_task: bool = False, timed_after: int | None = None,
               fields: dict[str, Any] | None = None, categorical: bool = False,
               progress: str | None = None) -> dict[str, Any]:
    """ltlaux's deep learner on DoorKey images, target and auxiliary tasks (see the module docstring);
    ``fields``: DeepConfig fields over :data:`SETTINGS` (and over ``double=False``); ``categorical``:
    :func:`doorkey_env`'s, for training and evaluation alike."""
    import torch

    from ltlaux.envs.minigrid import minigrid_labeller
    from ltlaux.learning import DeepConfig, Trainer

    torch.set_num_threads(1)
    target, aux = tasks
    settings = {**SETTINGS, "horizon": horizon or SETTINGS["horizon"], "double": False, **(fields or {})}
    cfg = DeepConfig(steps=budget, eval_interval=10**9, seed=seed, num_envs=num_envs, vector=vector,
                     chunk_steps=max(num_envs, 1000 // num_envs * num_envs), eval_episodes=1, **settings)
    def make() -> Any:
        return doorkey_env(image_only, env_id, categorical)

    trainer = Trainer.create(make(), target, aux, labeller=minigrid_labeller, config=cfg)
    policy = None

    def train(n: int) -> None:
        trainer.advance(trainer.step + n)

    def evaluate() -> float:
        nonlocal policy
        import ltlaux

        policy = trainer.result().policy(0)
        result = ltlaux.evaluate(make(), policy, episodes=HELD_OUT_LAYOUTS, seed=HELD_OUT_SEED,
                                 labeller=minigrid_labeller, horizon=settings["horizon"])
        return float(result.success_rate)

    out = _stretches(train, evaluate, budget, every, timed_after, progress)
    if every_task:           # every task's held-out success at the end (the auxiliary tasks too)
        import ltlaux

        run = trainer.result()
        out["held_out_per_task"] = [
            float(ltlaux.evaluate(make(), run.policy(k), episodes=HELD_OUT_LAYOUTS,
                                  seed=HELD_OUT_SEED, labeller=minigrid_labeller, horizon=settings["horizon"]).success_rate)
            for k in range(len(run.tasks))]
    out.update(learner="ltlaux", tasks=1 + len(aux), automaton_states=int(trainer.bank.num_states), fields=fields or {},
               updates=int(trainer.learner.updates), num_envs=num_envs, vector=vector, categorical=categorical)
    if getattr(trainer.stepper, "close", None):
        trainer.stepper.close()
    return out


def _image_extractor(image_shape: tuple[int, ...], rest: int, flat: bool) -> Any:
    """An SB3 features extractor: the image through ltlaux's convolutions, the rest (one-hot states) beside it."""
    import torch
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

    from ltlaux.learning.deep.features import Image

    image = Image(tuple(image_shape))

    class SameCNN(BaseFeaturesExtractor):
        def __init__(self, observation_space: Any) -> None:
            super().__init__(observation_space, features_dim=image.dim + rest)
            self.cnn = image.module(torch.Generator().manual_seed(0))
            self.size = int(np.prod(image_shape))

        def forward(self, obs: Any) -> Any:
            if flat:
                x, tail = obs[:, :self.size], obs[:, self.size:]
                return torch.cat([self.cnn(x.reshape(-1, *image_shape)), tail], dim=1)
            img = obs["env"]
            if img.shape[-1] != image_shape[-1]:          # SB3 transposed it to channels first
                img = img.permute(0, 2, 3, 1)
            return torch.cat([self.cnn(img.float()), obs["automaton"].float().reshape(img.shape[0], -1)], dim=1)

    return SameCNN


def _sb3_kwargs(seed: int) -> dict[str, Any]:
    s = SETTINGS
    return dict(learning_rate=s["lr"], learning_starts=s["learning_starts"], batch_size=s["batch_size"], tau=1.0,
                gamma=s["gamma"], train_freq=s["train_every"], gradient_steps=s["gradient_steps"],
                target_update_interval=s["target_update"] * s["train_every"], exploration_fraction=s["exploration_fraction"],
                exploration_initial_eps=s["epsilon_start"], exploration_final_eps=s["epsilon"],
                max_grad_norm=s["max_grad_norm"], seed=seed, device="cpu", verbose=0)


def run_sb3(tasks: tuple[str, list[str]], seed: int, budget: int, every: int,
            timed_after: int | None = None) -> dict[str, Any]:
    """Stable-Baselines3's DQN on the target alone (see the module docstring)."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import DQN

    from ltlaux.envs.minigrid import minigrid_labeller
    from ltlaux.envs.wrappers import TaskWrapper

    torch.set_num_threads(1)
    target = tasks[0]
    env = gym.wrappers.TimeLimit(TaskWrapper(doorkey_env(), target, minigrid_labeller, observation="dict"),
                                 SETTINGS["horizon"])
    rm_states = int(env.observation_space["automaton"].n)
    extractor = _image_extractor((7, 7, 3), rm_states, flat=False)
    model = DQN("MultiInputPolicy", env, buffer_size=SETTINGS["buffer_size"],
                policy_kwargs=dict(features_extractor_class=extractor, net_arch=list(SETTINGS["hidden"]),
                                   normalize_images=False), **_sb3_kwargs(seed))
    model._setup_learn(budget)            # the exploration schedule over the whole budget, as one learn() call sets
    start, advance, done = _rm_callbacks(target)
    rm = _machine_of(target)

    def train(n: int) -> None:
        model.learn(n, reset_num_timesteps=False)

    def act(obs: Any, q: Any) -> int:
        action, _ = model.predict({"env": obs[None], "automaton": np.array([int(q[0])])}, deterministic=True)
        return int(np.asarray(action).reshape(-1)[0])

    def fixed_total(n: int) -> None:
        model._total_timesteps = budget        # keep the schedule's fraction over the whole budget
        train(n)

    out = _stretches(fixed_total, lambda: held_out_success(act, start, advance, done, SETTINGS["horizon"]), budget, every,
                     timed_after)
    out.update(learner="sb3-dqn", tasks=1, automaton_states=int(rm.num_states))
    return out


def run_pycrm(tasks: tuple[str, list[str]], seed: int, budget: int, every: int,
              timed_after: int | None = None) -> dict[str, Any]:
    """pycrm's CounterfactualDQN on the merged automaton states of the same tasks (see the module docstring)."""
    import enum

    import gymnasium as gym
    import torch
    from pycrm.agents.sb3.dqn import CounterfactualDQN
    from pycrm.automaton import RewardMachine
    from pycrm.crossproduct import CrossProduct
    from pycrm.label import LabellingFunction

    import automata
    from ltlaux.envs.minigrid import minigrid_labeller
    from ltlaux.learning.states import build_states

    torch.set_num_threads(1)
    target, aux = tasks
    formulas = [automata.parse(t) for t in (target, *aux)]
    dfas = [automata.compile_dfa(f) for f in formulas]
    props = sorted({p for f in formulas for p in automata.propositions(f)})
    import itertools

    letters = [frozenset(c) for r in range(len(props) + 1) for c in itertools.combinations(props, r)]
    states = build_states(dfas, [str(f) for f in formulas], letters, start_letter=0, every_state=True)
    Props = enum.Enum("DoorKeyProps", {p.upper(): p for p in props})
    n = states.num_states

    def minterm(letter: frozenset) -> str:
        return " and ".join(p.upper() if p in letter else f"not {p.upper()}" for p in props)

    delta_u: dict[int, dict[str, int]] = {}
    delta_r: dict[int, dict[str, float]] = {}
    for u in range(n):
        groups: dict[tuple[int, float], list[frozenset]] = {}
        for col, letter in enumerate(states.letters):
            nxt = int(states.delta[u, col])
            groups.setdefault((nxt if nxt < n else -1, float(states.reward[u, col])), []).append(letter)
        delta_u[u], delta_r[u] = {}, {}
        for (nxt, r), group in groups.items():
            expr = " or ".join(f"({minterm(letter)})" for letter in group)
            delta_u[u][expr] = nxt
            delta_r[u][expr] = r
    task_start = int(states.task_start[0])

    class Merged(RewardMachine):
        @property
        def u_0(self) -> int:
            return task_start

        def _get_state_transition_function(self) -> dict:
            return delta_u

        def _get_reward_transition_function(self) -> dict:
            return delta_r

    class Labels(LabellingFunction):
        def __init__(self) -> None:
            self.outcome = (0.0, False)

        def __call__(self, obs: Any, action: Any, next_obs: Any) -> set:
            raw = minigrid_labeller(np.asarray(next_obs).reshape(7, 7, 3), {}, *self.outcome)
            return {Props[p.upper()] for p in raw if p.upper() in Props.__members__}

    labels = Labels()

    class Product(CrossProduct):
        def __init__(self) -> None:
            super().__init__(doorkey_env(), Merged(Props), labels, SETTINGS["horizon"])
            size = 147 + len(self.crm.encode_machine_state(0)) + len(self.crm.c_0)
            self.observation_space = gym.spaces.Box(-np.inf, np.inf, (size,), np.float32)
            self.action_space = self.ground_env.action_space
            self._seed: int | None = seed

        def _get_obs(self, ground_obs: Any, u: int, c: tuple) -> np.ndarray:
            return np.concatenate([np.asarray(ground_obs, np.float32).reshape(-1),
                                   self.crm.encode_machine_state(u).astype(np.float32), np.array(c, np.float32)])

        def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
            gym.Env.reset(self, seed=seed)
            self.steps, self.u, self.c = 0, self.crm.u_0, self.crm.c_0
            self._ground_obs, _ = self.ground_env.reset(seed=self._seed)
            self._seed = None
            self._ground_obs_next = self._ground_obs
            labels.outcome = (0.0, False)
            return self._get_obs(self._ground_obs, self.u, self.c), {}

        def step(self, action: Any) -> tuple:
            self.steps += 1
            self._ground_obs = self._ground_obs_next
            self._ground_obs_next, r, term, trunc, _ = self.ground_env.step(action)
            labels.outcome = (float(r), bool(term))
            self.u, self.c, reward_fn = self.crm.transition(self.u, self.c, labels(None, action, self._ground_obs_next))
            reward = reward_fn(self._ground_obs, action, self._ground_obs_next)
            terminated = self.u in self.crm.F or bool(term)      # the ground env's end too (pycrm ignores it)
            return self._get_obs(self._ground_obs_next, self.u, self.c), reward, terminated, \
                self.steps >= self.max_steps, {}

    env = Product()
    rest = int(env.observation_space.shape[0]) - 147
    extractor = _image_extractor((7, 7, 3), rest, flat=True)
    model = CounterfactualDQN("MlpPolicy", env, buffer_size=PYCRM_BUFFER_ROWS,
                              policy_kwargs=dict(features_extractor_class=extractor, net_arch=list(SETTINGS["hidden"]),
                                                 normalize_images=False), **_sb3_kwargs(seed))
    model._setup_learn(budget)
    rm = _machine_of(target)
    start, advance, done = _rm_callbacks(target)
    # greedy on pycrm's network needs its own machine state: the merged state of the target

    def act(obs: Any, q: Any) -> int:
        u = merged_of[q[0]]
        x = env._get_obs(obs, u, env.crm.c_0)
        action, _ = model.predict(x[None], deterministic=True)
        return int(np.asarray(action).reshape(-1)[0])

    # the target's RM states -> merged ids: walk both along the same letters
    merged_of: dict[Any, int] = {}
    frontier = [(rm.initial, task_start)]
    while frontier:
        q, u = frontier.pop()
        if q in merged_of or bool(rm.terminal[q]):
            continue
        merged_of[q] = u
        for col, letter in enumerate(states.letters):
            q2, u2 = int(rm.step(q, frozenset(letter))[0]), int(states.delta[u, col])
            if u2 < n:
                frontier.append((q2, u2))

    def fixed_total(n_steps: int) -> None:
        model._total_timesteps = budget
        model.learn(n_steps, reset_num_timesteps=False)

    out = _stretches(fixed_total, lambda: held_out_success(act, start, advance, done, SETTINGS["horizon"]), budget, every,
                     timed_after)
    out.update(learner="pycrm", tasks=1 + len(aux), automaton_states=n)
    return out


def speed(tasks: tuple[str, list[str]], steps: int, warmup: int, repeats: int) -> list[dict[str, Any]]:
    """Steps/s of each learner over ``steps`` learning steps after ``warmup`` (so that updates
    run throughout), with no evaluation in between: ltlaux (target + auxiliary tasks), SB3's
    DQN (target), pycrm (target + auxiliary tasks), interleaved ``repeats`` times so that the
    machine's load falls on all three alike."""
    rows: list[dict[str, Any]] = []
    for r in range(repeats):
        for name, fn in (("ltlaux", run_ltlaux), ("sb3-dqn", run_sb3), ("pycrm", run_pycrm)):
            try:
                out = fn(tasks, r, warmup + steps, steps, timed_after=warmup)
            except ImportError as exc:
                rows.append({"learner": name, "repeat": r, "error": f"{type(exc).__name__}: {exc}"})
                continue
            rows.append({"learner": name, "repeat": r, "steps": steps, "seconds": out["seconds"],
                         "steps_per_second": steps / out["seconds"]})
    return rows
