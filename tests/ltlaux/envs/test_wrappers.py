"""ltlaux.envs.wrappers.TaskWrapper: the product of any env and a task as a Gymnasium env."""

from __future__ import annotations

import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import automata
import homegrid
from ltlaux.errors import ConfigError
from ltlaux.envs.office_tasks import OFFICE_FORMULAS, office_reward_machine
from ltlaux.envs.wrappers import OBSERVATIONS, TaskWrapper

ROOM = "######\n#@..A#\n#B...#\n######\n"
OBJECTS = ('[[object]]\nname = "apple"\nletter = "A"\nzone = "k"\ndescription = "An apple."\n'
           '[[object]]\nname = "bed"\nletter = "B"\nzone = "k"\ndescription = "A bed."\n')
HOLES = (5, 7, 11, 12)


def lake_label(obs, info):
    return frozenset({"goal"} if obs == 15 else {"hole"} if obs in HOLES else ())


def room(**kwargs):
    return homegrid.load_map(ROOM, OBJECTS, **kwargs)


CASES = {
    "room": lambda obs: TaskWrapper(room(max_episode_steps=40), "F(apple & F bed)", observation=obs),
    "lake": lambda obs: TaskWrapper(gym.make("FrozenLake-v1", is_slippery=True), "!hole U goal", lake_label,
                                    observation=obs),
    "office-rm": lambda obs: TaskWrapper(gym.make("OfficeWorld-v0"), office_reward_machine(3), observation=obs),
    "office-xy": lambda obs: TaskWrapper(gym.make("OfficeWorld-v0", observation="xy"), OFFICE_FORMULAS[0],
                                         observation="tuple" if obs == "index" else obs),
}


@pytest.mark.parametrize("observation", OBSERVATIONS)
@pytest.mark.parametrize("case", sorted(CASES))
def test_passes_check_env(case: str, observation: str) -> None:
    env = CASES[case](observation)
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # every checker warning fails, except that it is a wrapper
        warnings.filterwarnings("ignore", message=".*is different from the unwrapped version")
        check_env(env, skip_render_check=True)


@pytest.mark.parametrize("case", sorted(CASES))
def test_same_seed_same_trajectory(case: str) -> None:
    def roll():
        env = CASES[case]("tuple")
        out = [env.reset(seed=4)[0]]
        rng = np.random.default_rng(0)
        for a in rng.integers(0, 4, size=200):
            obs, r, term, trunc, info = env.step(int(a))
            out.append((obs, r, term, trunc, info["automaton_state"], info["propositions"]))
            if term or trunc:
                out.append(env.reset()[0])
        return repr(out)
    assert roll() == roll()


@pytest.mark.parametrize("task", range(4))
def test_reward_and_ends_follow_the_reward_machine(task: int) -> None:
    """Rewards equal automata.RewardMachine's over the label trace (which starts at reset)."""
    env = TaskWrapper(gym.make("OfficeWorld-v0"), OFFICE_FORMULAS[task])
    rm = automata.reward_machine(OFFICE_FORMULAS[task])
    rng = np.random.default_rng(task)
    seen_reward, visited = 0.0, set()
    for episode in range(40):
        obs, info = env.reset(seed=episode)
        trace = [set(info["propositions"])]
        total, q = 0.0, rm.step(rm.initial, trace[0])[0]
        assert obs[1] == info["automaton_state"] == q
        w = env.unwrapped.world
        for t in range(1000):
            cell = int(obs[0])
            safe = [a for a in range(4) if "n" not in w.label(int(w.next_cell[cell, a]))]
            # odd episodes: a random walk; even ones: a walk that avoids plants, so rewards happen
            a = int(rng.integers(4)) if episode % 2 or not safe else int(rng.choice(safe))
            obs, r, term, trunc, info = env.step(a)
            trace.append(set(info["propositions"]))
            total += r
            q, _, done = rm.step(q, trace[-1])
            assert (obs[1], term) == (q, done)
            visited.add(q)
            if term:
                break
        assert total == rm.episode_reward(trace)
        seen_reward += total
    # not vacuous: the walks made progress (and t1, t2 were rewarded), not only ended on plants
    assert len(visited) >= 3 and (seen_reward > 0 or task >= 2)


def test_the_automaton_reads_the_reset_label() -> None:
    env = TaskWrapper(room(), "F apple")
    obs, info = env.reset(seed=0, options={"start": (4, 1)})       # start on the apple
    assert info["task_done"] and info["reset_reward"] == 1.0 and info["propositions"] == ("apple",)
    assert env.step(3)[1:3] == (0.0, True)                          # nothing more to earn
    obs, info = env.reset(seed=0)
    assert not info["task_done"] and info["reset_reward"] == 0.0
    env = TaskWrapper(room(), "!apple U bed")
    assert env.reset(seed=0, options={"start": (4, 1)})[1]["task_done"]   # violated at reset


def test_every_task_form() -> None:
    f = automata.parse("F(apple & F bed)")

    class Aux:
        formula = f

    forms = ["F(apple & F bed)", f, automata.compile_dfa(f), automata.reward_machine(f), Aux(),
             automata.parse_reward_machine("0\n[2]\n(0,0,'!apple',0)\n(0,1,'apple',0)\n(1,1,'!bed',0)\n(1,2,'bed',1)\n")]
    for task in forms:
        env = TaskWrapper(room(), task)
        env.reset(seed=0)
        rewards = [env.step(a)[1] for a in (1, 1, 1, 2, 3, 3, 3)]   # to the apple, then down and to the bed
        assert rewards == [0.0] * 6 + [1.0], type(task).__name__


def test_env_reward_is_kept_in_info_and_flat_observations() -> None:
    env = TaskWrapper(gym.make("FrozenLake-v1", is_slippery=False), "!hole U goal", lake_label, observation="index")
    obs, _ = env.reset(seed=0)
    assert obs == 0 * 3 + env.automaton_state
    for a in (1, 1, 2, 2, 1):
        obs, r, term, trunc, info = env.step(a)
    obs, r, term, trunc, info = env.step(2)
    assert (r, term, info["env_reward"]) == (1.0, True, 1.0) and obs == 15 * 3 + info["automaton_state"]
    env = TaskWrapper(gym.make("FrozenLake-v1", is_slippery=False), "!hole U goal", lake_label, observation="onehot")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (16 + 3,) and obs[0] == 1.0 and obs[16 + env.automaton_state] == 1.0 and obs.sum() == 2.0


def test_errors_are_config_errors_with_pinned_messages() -> None:
    with pytest.raises(ConfigError, match=re.escape("expected observation one of tuple, dict, index, onehot, got 'flat'")):
        TaskWrapper(room(), "F apple", observation="flat")
    with pytest.raises(ConfigError, match=re.escape("expected a Discrete observation space for observation='index', got MultiDiscrete")):
        TaskWrapper(room(observation="xy"), "F apple", observation="index")
    with pytest.raises(ConfigError, match=re.escape("expected a task (a formula, a DFA or a reward machine), got list")):
        TaskWrapper(room(), ["F apple"])
    with pytest.raises(ConfigError, match=re.escape("expected a labeller")):
        TaskWrapper(room(), "F apple", labeller="info")


@pytest.mark.slow
def test_stable_baselines3_ppo_learns_to_reach_the_goal() -> None:
    pytest.importorskip("stable_baselines3")
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)

    def make():
        return TaskWrapper(gym.make("FrozenLake-v1", is_slippery=False, max_episode_steps=50), "!hole U goal",
                           lake_label, observation="index")

    model = PPO("MlpPolicy", make(), seed=0, n_steps=256, batch_size=64, learning_rate=3e-3, ent_coef=0.01,
                device="cpu", verbose=0)
    model.learn(10_000)
    env = make()
    obs, _ = env.reset(seed=0)
    total, info = 0.0, {}
    for _ in range(50):
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, info = env.step(int(action))
        total += r
        if term or trunc:
            break
    assert total == 1.0 and info["propositions"] == ("goal",)
