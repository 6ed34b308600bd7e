"""The step route (any Gymnasium env + labeller), wrappers, reward machines, policies out."""

from __future__ import annotations

import re
import warnings

import gymnasium
import numpy as np
import pytest

import homegrid
import ltlaux
from ltlaux.errors import ConfigError
from ltlaux.envs.labelling import frozen_lake_labeller
from ltlaux.learning import TrainConfig, train
from tests.ltlaux.learning.worlds import LineEnv, TwoRewardMachine, line_world

TASKS = ["F(fridge & F stove)", "F(microwave & F stove)", "F(kitchen_sink & F(fridge & F stove))"]


# ---- FrozenLake: stochastic dynamics, a labeller over the map ------------------------------


def _frozen_lake():
    env = gymnasium.make("FrozenLake-v1", is_slippery=True)
    desc = env.unwrapped.desc
    ncol = desc.shape[1]

    def label(obs, info):
        c = desc[obs // ncol, obs % ncol]
        return frozenset({"hole"}) if c == b"H" else frozenset({"goal"}) if c == b"G" else frozenset()

    return env, desc, label


def _reach_probability(env, desc, policy=None):
    """P(reach G before H) from every state: value iteration (policy None) or policy evaluation."""
    P = env.unwrapped.P
    ncol = desc.shape[1]
    S, A = env.observation_space.n, env.action_space.n
    V = np.zeros(S)
    for _ in range(100_000):
        new = np.zeros(S)
        for s in range(S):
            c = desc[s // ncol, s % ncol]
            if c == b"G":
                new[s] = 1.0
                continue
            if c == b"H":
                continue
            values = [sum(p * V[s2] for p, s2, _, _ in P[s][a]) for a in range(A)]
            new[s] = max(values) if policy is None else values[policy[s]]
        done = np.abs(new - V).max() < 1e-13
        V = new
        if done:
            break
    return V


@pytest.mark.slow
def test_frozen_lake_slippery_reaches_the_value_iteration_optimum():
    env, desc, label = _frozen_lake()
    optimum = _reach_probability(env, desc)[0]
    assert 0.8 < optimum < 0.85          # the 4x4 map's optimum is 14/17
    run = train(env, "!hole U goal", labeller=label, behaviour="random",
                config=TrainConfig(alpha=0.05, gamma=0.999, steps=300_000, eval_interval=300_000), seed=0)
    assert run.route == "step" and run.time_limit == 100
    act = run.policy(0)
    q = act.start(frozenset())
    policy = [act(s, q) for s in range(env.observation_space.n)]
    learned = _reach_probability(env, desc, policy)[0]
    assert abs(learned - optimum) <= 0.02, (learned, optimum)
    # the same through the Gymnasium API (rollouts without the 100-step TimeLimit, which
    # cuts the cautious optimal policy short): within sampling error of the exact value
    long = gymnasium.make("FrozenLake-v1", is_slippery=True, max_episode_steps=10_000)
    rollouts = ltlaux.evaluate(long, act, episodes=2_000, seed=1, labeller=label)
    assert abs(rollouts.success_rate - learned) < 0.04


# ---- step route vs array route ---------------------------------------------------------------


def test_step_route_learns_exactly_what_the_array_route_learns_on_homegrid():
    env = homegrid.make(max_episode_steps=None)
    cfg = TrainConfig(steps=30_000, eval_interval=15_000, horizon=300)
    arrays = train(env, TASKS[0], TASKS[1:], config=cfg, seed=3)
    steps = train(env, TASKS[0], TASKS[1:], config=cfg, seed=3, route="step")
    assert (arrays.route, steps.route) == ("arrays", "step")
    assert steps.episodes == arrays.episodes > 10
    assert np.array_equal(steps.visits, arrays.visits)
    for key in arrays.bank.keys:                      # bit for bit, state by state
        assert np.array_equal(steps.bank.q_for_key(key), arrays.bank.q_for_key(key)), key
    assert steps.final_success == arrays.final_success
    np.testing.assert_allclose(steps.curves.returns, arrays.curves.returns, rtol=1e-12)


def test_step_route_on_a_gymnasium_line_equals_the_array_line():
    cfg = TrainConfig(steps=3_000, eval_interval=1_000, horizon=30, gamma=0.9)
    arrays = train(line_world(4), "F goal", ["F(goal & X[!] goal)"], config=cfg, seed=1)
    steps = train(LineEnv(4), "F goal", ["F(goal & X[!] goal)"], config=cfg, seed=1)
    assert steps.route == "step"
    for key in arrays.bank.keys:
        assert np.array_equal(steps.bank.q_for_key(key), arrays.bank.q_for_key(key))


def test_hashable_observations_get_indices_as_they_are_seen():
    run = train(LineEnv(5, tuple_obs=True), "F goal", config=TrainConfig(steps=3_000, horizon=30, gamma=0.9), seed=0)
    assert run.final_success == (True,)
    assert len(run.observations) == 5 and run.observations.get((0,)) == 0
    act = run.policy(0)
    assert act((0,), act.start(frozenset())) == 1
    assert act((99,), 0) == 0                                  # never seen: action 0


def test_many_propositions_grow_the_letter_table_lazily():
    env = homegrid.make(max_episode_steps=None)
    names = env.unwrapped.catalogue.names
    aux = [f"F({a} & F {b})" for a, b in zip(names[:10], names[10:20])]
    run = train(env, TASKS[0], aux, config=TrainConfig(steps=5_000, horizon=200), seed=0, route="step")
    letters = run.bank.letters
    assert len(letters) < 2 ** 10 and len(set(letters)) == len(letters)
    assert frozenset() in letters and run.bank.delta.shape == (run.bank.num_states, len(letters))


# ---- wrappers ------------------------------------------------------------------------------


class SwapLeftRight(gymnasium.ActionWrapper):
    def action(self, action):
        return {1: 3, 3: 1}.get(int(action), int(action))


def test_a_wrapper_that_changes_the_dynamics_is_honoured():
    cfg = TrainConfig(alpha=1.0, gamma=0.9, steps=100_000, eval_interval=100_000, horizon=1_000)
    bare = train(homegrid.make(max_episode_steps=None), "F fridge", behaviour="random", config=cfg, seed=0)
    wrapped_env = SwapLeftRight(homegrid.make(max_episode_steps=None))
    wrapped = train(wrapped_env, "F fridge", behaviour="random", config=cfg, seed=0)
    assert (bare.route, wrapped.route) == ("arrays", "step")
    assert not np.array_equal(bare.visits, wrapped.visits)
    assert not np.array_equal(bare.bank.q_cells, wrapped.bank.q_cells)
    # the wrapped env's Q of "left" is the bare env's Q of "right" (and back) wherever both learned it
    qb, qw = bare.bank.q_cells, wrapped.bank.q_cells[:, :, [0, 3, 2, 1]]
    both = (qb > 0) & (qw > 0)
    assert both.sum() > 1_000 and np.isclose(qb[both], qw[both]).mean() > 0.95
    with pytest.raises(ConfigError, match=r"^expected an environment usable through exact arrays for route='arrays', "
                                          r"got one where the env has no exact arrays or a dynamics-changing wrapper$"):
        train(wrapped_env, TASKS[0], config=cfg, route="arrays")


def test_time_limit_ends_episodes_on_both_routes_and_is_reported():
    env = homegrid.make(max_episode_steps=25)
    run = train(env, "F(sofa & F(fridge & F stove))", behaviour="random", steps=1_000, seed=0, route="step")
    assert run.time_limit == 25 and run.episodes == 1_000 // 25
    arrays = train(env, "F(sofa & F(fridge & F stove))", behaviour="random",
                   config=TrainConfig(steps=1_000, horizon=100), seed=0)
    assert arrays.route == "arrays"               # the array route honours the TimeLimit too
    assert arrays.time_limit == 25 and arrays.episodes == 1_000 // 25 and arrays.config.horizon == 25
    longer = train(env, "F(sofa & F(fridge & F stove))", behaviour="random",
                   config=TrainConfig(steps=1_000, horizon=10), seed=0)
    assert longer.episodes == 1_000 // 10 and longer.config.horizon == 10     # a shorter horizon still rules


def test_step_route_refuses_continuous_actions():
    with pytest.raises(ConfigError, match=r"^expected an env with Discrete actions, got action space Box"):
        train(gymnasium.make("MountainCarContinuous-v0"), "F goal", labeller=lambda o, i: frozenset(), steps=10)


# ---- reward machines with per-transition rewards ---------------------------------------------


@pytest.mark.parametrize("env_factory", [lambda: line_world(3), lambda: LineEnv(3)], ids=["arrays", "step"])
def test_a_reward_machine_with_per_transition_rewards_learns_its_values(env_factory):
    cfg = TrainConfig(alpha=1.0, gamma=0.5, steps=4_000, eval_interval=4_000, horizon=20)
    run = train(env_factory(), TwoRewardMachine(), behaviour="random", config=cfg, seed=0)
    bank = run.bank
    u0, u1 = bank.state_of("rm:('two-reward', 0)"), bank.state_of("rm:('two-reward', 1)")
    assert not bank.zero_one_rewards
    # cell 0 -> 1 -> 2 (goal: reward 2, state 1) -> stay on goal (reward 1, done)
    assert bank.q_cells[1, u0, 1] == 2.0 + 0.5 * 1.0
    assert bank.q_cells[0, u0, 1] == 0.5 * (2.0 + 0.5 * 1.0)
    assert bank.q_cells[2, u1, 0] == 1.0
    assert run.final_success == (True,)
    assert run.curves.returns[-1, 0] == pytest.approx(0.5 * 2.0 + 0.25 * 1.0)
    assert np.isnan(run.final_normalised_return[0])          # BFS optima assume 0/1 rewards
    act = run.policy(0)
    assert [act(s, 0) for s in (0, 1)] == [1, 1] and act(2, 1) in (0, 1, 2)


# ---- policies out, evaluate, the deprecated positional form -----------------------------------


def test_policies_out_roll_out_through_the_gymnasium_api():
    env = homegrid.make(max_episode_steps=None)
    cfg = TrainConfig(steps=200_000, eval_interval=200_000, horizon=500)
    run = train(env, TASKS[0], TASKS[1:], config=cfg, seed=0)
    assert any(run.final_success)
    for t, task in enumerate(TASKS):
        result = ltlaux.evaluate(env, run.policy(task), episodes=2, horizon=500, seed=0, gamma=cfg.gamma)
        assert result.success.tolist() == [run.final_success[t]] * 2, task
        # the same greedy rollout as the trainer's compiled evaluation
        assert result.returns[0] == pytest.approx(run.curves.returns[-1, t]), task
    with pytest.raises(ConfigError, match=r"^expected one of the run's tasks \(.*\), got Fsofa$"):
        run.policy("F sofa")
    with pytest.raises(ConfigError, match=r"^expected a task index in \[0, 3\), got 7$"):
        run.policy(7)
    with pytest.raises(ConfigError, match=r"^expected a task \(formula or automaton\) for a policy without "
                                          r"\.automaton, got none$"):
        ltlaux.evaluate(env, lambda obs, q: 0, episodes=1)


def test_positional_behaviour_and_config_still_work_with_a_deprecation_warning():
    cfg = TrainConfig(steps=300, eval_interval=100)
    with pytest.warns(DeprecationWarning, match=r"passing behaviour, config by position is deprecated"):
        old = train(line_world(3), "F goal", [], "random", cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        new = train(line_world(3), "F goal", [], behaviour="random", config=cfg)
    assert np.array_equal(old.bank.q_cells, new.bank.q_cells) and old.behaviour == "random"
    with pytest.raises(ConfigError, match=r"^expected at most 6 positional arguments, got 7$"):
        train(line_world(3), "F goal", [], "random", cfg, 0, 1)


@pytest.mark.parametrize("behaviour", ["round-robin", "random"])
def test_every_behaviour_agrees_between_the_routes(behaviour):
    env = homegrid.make(max_episode_steps=None)
    cfg = TrainConfig(steps=20_000, eval_interval=20_000, horizon=200)
    arrays = train(env, TASKS[0], TASKS[1:], behaviour=behaviour, config=cfg, seed=5)
    steps = train(env, TASKS[0], TASKS[1:], behaviour=behaviour, config=cfg, seed=5, route="step")
    assert steps.episodes == arrays.episodes and steps.accepted_episodes == arrays.accepted_episodes
    assert np.array_equal(steps.visits_last_episode, arrays.visits_last_episode)
    for key in arrays.bank.keys:
        assert np.array_equal(steps.bank.q_for_key(key), arrays.bank.q_for_key(key)), key


def test_warm_start_between_step_runs_reuses_shared_states():
    cfg = TrainConfig(alpha=1.0, gamma=0.9, steps=3_000, horizon=30)
    first = train(LineEnv(5), "F goal", config=cfg, seed=0)
    warm = train(LineEnv(5), "F(goal & X[!] goal)", config=cfg.replace(steps=0), warm_start=first.bank)
    assert warm.warm_started == 0                      # no residual of the new task is F goal ...
    second = train(LineEnv(5), "F goal", ["F(goal & X[!] goal)"], config=cfg.replace(steps=0), warm_start=first.bank)
    assert second.warm_started == 1                    # ... but F goal itself is
    assert np.array_equal(second.bank.q_for_key(first.bank.keys[0]), first.bank.q_for_key(first.bank.keys[0]))


def test_an_env_that_cannot_be_copied_trains_and_says_its_curves_are_empty():
    class NoCopy(gymnasium.Wrapper):
        def __deepcopy__(self, memo):
            raise TypeError("expected no copy, got a deepcopy")

    with pytest.warns(UserWarning, match=r"^cannot copy the env for greedy evaluation \(TypeError: expected no copy, "
                                         r"got a deepcopy\); the learning curves record no success"):
        run = train(NoCopy(LineEnv(3)), "F goal", steps=500, seed=0)
    assert run.final_success == (False,) and np.isnan(run.curves.returns).all()
    assert run.bank.q_cells.max() > 0                       # it learned all the same
    result = ltlaux.evaluate(LineEnv(3), run.policy(0), episodes=1, horizon=10)
    assert result.success_rate == 1.0


def test_an_env_without_info_propositions_and_no_labeller_is_warned_about():
    # FrozenLake sets no info["propositions"]: with the default labeller "goal" never holds
    with pytest.warns(UserWarning, match=re.escape(
            "the env never set info['propositions'] in 1,000 steps, so every label was empty and no task proposition "
            "ever held; give labeller=(obs, info) -> frozenset of propositions")):
        train(gymnasium.make("FrozenLake-v1"), "F goal", steps=1_000, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")               # a labeller that reports it: no warning
        train(gymnasium.make("FrozenLake-v1"), "F goal", labeller=frozen_lake_labeller, steps=20_000, seed=0)


def test_letters_added_mid_run_learn_what_precomputed_letters_learn(monkeypatch):
    """With more propositions than the precomputed limit the state space grows as letters
    appear, mid-episode and mid-stretch; the Q values learned, state by state, are those of
    the run whose letters were all known from the start (same env, same random stream)."""
    import homegrid
    from ltlaux.learning import TrainConfig, Trainer
    from ltlaux.learning import stepping

    tasks = ("F(fridge & F stove)", ["F(kitchen_sink & F fridge)", "F(stove & F(fridge & F kitchen_sink))", "F sofa"])
    cfg = TrainConfig(steps=30_000, eval_interval=10_000, chunk_steps=777, alpha=0.5, gamma=0.95, epsilon=0.3)
    runs = []
    for limit in (8, 0):
        monkeypatch.setattr(stepping, "MAX_PRECOMPUTED", limit)
        t = Trainer.create(homegrid.make(max_episode_steps=None), *tasks, config=cfg, route="step")
        t.advance(cfg.steps)
        runs.append(t)
    known, grown = runs
    assert not grown.stepper.precomputed and grown.bank.version > 1 and known.bank.version == 0
    assert set(grown.bank.keys) <= set(known.bank.keys) and len(grown.bank.letters) == 5 == grown.bank.version + 1
    for key in grown.bank.keys:
        assert np.array_equal(known.bank.q_for_key(key), grown.bank.q_for_key(key)), key
    assert (known.episodes, known.accepted_episodes) == (grown.episodes, grown.accepted_episodes)
