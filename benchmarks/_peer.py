"""What ``benchmarks/office.py`` and ``benchmarks/craft.py`` share: a peer's world learned by
ltlaux and by reward_machines' own CRM code, in one run (not a benchmark by itself).

- :func:`run_ltlaux`: ``ltlaux.learning.Trainer`` (the compiled kernel) on the world's
  arrays, target the first task and auxiliary tasks the others, ``behaviour="round-robin"``;
  the steps/s come from a second run of the same seed without evaluations.
- :func:`run_crm`: reward_machines' ``rl_agents/qlearning`` ``learn`` with ``use_crm``,
  ``RewardMachineWrapper`` and one of its grid RM environments (``OfficeRMEnv``,
  ``CraftRMEnvM1``, ...), run unmodified in a subprocess (:data:`DRIVER`) from a copy of its
  snapshot (:func:`snapshot`). It was written for old ``gym`` and OpenAI ``baselines``: the
  subprocess gives it a minimal ``gym`` module (``Env``, a forwarding ``Wrapper``,
  Gymnasium's ``spaces``), a no-op ``baselines.logger`` and gym's ``TimeLimit`` behaviour,
  and seeds the stdlib generator its qlearning draws from. Its Q table is read for
  evaluation from ``learn``'s frame. ``fall_off="zero"`` replaces its ``RewardMachine.step``
  at run time by one that gives 0 when no transition holds.
- Every ``every`` steps each task's greedy policy (ties: the lowest action) is rolled out
  from the start; it is *optimal* when it is rewarded in exactly the BFS optimum.
  :func:`stays_optimal` gives the first evaluation step from which it stays optimal.

Running this file does nothing (``make bench`` runs every ``benchmarks/*.py``).
"""

from __future__ import annotations

import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from collections import deque
from pathlib import Path
from typing import Any, Callable

import numpy as np

import ltlaux.learning as L
from ltlaux import jsonio

DEFAULT_RM_REPO = "/work/.mirror/RodrigoToroIcarte+reward_machines/repo"


def stays_optimal(steps: list[int], optimal: list[list[bool]]) -> list[int | None]:
    """Per task, the first evaluation step from which every later evaluation is optimal.

    >>> stays_optimal([0, 10, 20, 30], [[False, True], [True, True], [False, True], [True, True]])
    [30, 0]
    >>> stays_optimal([0, 10], [[True], [False]])
    [None]
    """
    tasks = len(optimal[0]) if optimal else 0
    out: list[int | None] = []
    for t in range(tasks):
        first: int | None = None
        for step, row in zip(steps, optimal):
            if row[t] and first is None:
                first = step
            elif not row[t]:
                first = None
        out.append(first)
    return out


def run_ltlaux(make_env: Callable[[], Any], formulas: tuple[str, ...], expected_optima: tuple[int, ...],
               hyper: dict[str, Any], steps: int, every: int, seed: int, world: str = "") -> dict[str, Any]:
    """One seed of ltlaux's learner: the curve of optimal greedy policies, and steps/s."""
    env = make_env()
    config = L.TrainConfig(steps=steps, eval_interval=every, seed=seed, **hyper)
    trainer = L.Trainer.create(env, formulas[0], list(formulas[1:]), "round-robin", config)
    optima = [int(d) for d in np.asarray(trainer.optimum.steps)]
    if tuple(optima) != tuple(expected_optima):
        raise SystemExit(f"expected the {world} optima {tuple(expected_optima)}, got {tuple(optima)} from the learner")
    trainer.advance(steps)
    curve_steps = [int(s) for s in trainer.curve_steps]
    optimal = [[bool(np.isclose(v, 1.0)) for v in row] for row in trainer.curve_normalised]
    timing = L.Trainer.create(env, formulas[0], list(formulas[1:]), "round-robin",
                              config.replace(eval_interval=steps))
    timing.advance(min(1000, steps))  # compile / warm up outside the timed stretch
    began = time.perf_counter()
    timing.advance(steps)
    seconds = time.perf_counter() - began
    timed = steps - min(1000, steps)
    return {"seed": seed, "steps": steps, "curve_steps": curve_steps, "optimal": optimal,
            "stays_optimal": stays_optimal(curve_steps, optimal), "optima": optima,
            "steps_per_second": timed / seconds if seconds > 0 and timed > 0 else None}


DRIVER = r'''
import json, os, sys, time, types
import gymnasium

spec = json.loads(sys.argv[1])
root, steps, every, seed = spec["root"], spec["steps"], spec["every"], spec["seed"]
optima, fall_off_zero, hyper = spec["optima"], spec["fall_off"] == "zero", spec["hyper"]


class Env:
    metadata = {}

    def seed(self, seed=None):
        return [seed]


class Wrapper(Env):   # old gym's Wrapper: attributes it lacks come from the wrapped env
    def __init__(self, env):
        self.env = env
        self.action_space = env.action_space
        self.observation_space = env.observation_space

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.env, name)

    def reset(self, **kwargs):
        return self.env.reset(**kwargs)

    def step(self, action):
        return self.env.step(action)


gym = types.ModuleType("gym")
gym.Env, gym.Wrapper, gym.spaces = Env, Wrapper, gymnasium.spaces
gym.envs = types.ModuleType("gym.envs")
gym.envs.registration = types.ModuleType("gym.envs.registration")
gym.envs.registration.register = lambda **kwargs: None
logger = types.ModuleType("baselines.logger")
logger.record_tabular = logger.dump_tabular = lambda *args, **kwargs: None
baselines = types.ModuleType("baselines")
baselines.logger = logger
sys.modules.update({"gym": gym, "gym.spaces": gymnasium.spaces, "gym.envs": gym.envs,
                    "gym.envs.registration": gym.envs.registration,
                    "baselines": baselines, "baselines.logger": logger})
os.chdir(root)
sys.path.insert(0, root)
__import__("random").seed(seed)  # reward_machines' qlearning draws from the stdlib generator

import envs.grids.grid_environment as grid_environment
from reward_machines.rm_environment import RewardMachineWrapper
from rl_agents.qlearning.qlearning import learn

RMEnv = getattr(grid_environment, spec["env_class"])

if fall_off_zero:   # the intended meaning: falling off the machine is rewarded 0
    from reward_machines.reward_machine import RewardMachine
    from reward_machines.reward_machine_utils import evaluate_dnf

    published_step = RewardMachine.step

    def step_fall_off_zero(self, u1, true_props, s_info, add_rs=False, env_done=False):
        u2, reward, done = published_step(self, u1, true_props, s_info, add_rs, env_done)
        fell = not any(evaluate_dnf(self.delta_u[u1][v], true_props) for v in self.delta_u[u1])
        return u2, (0 if fell else reward), done

    RewardMachine.step = step_fall_off_zero


class TimeLimit(Wrapper):   # gym.make's TimeLimit of its registration (max_episode_steps)
    def __init__(self, env, limit):
        super().__init__(env)
        self.limit, self.t = limit, 0

    def reset(self, **kwargs):
        self.t = 0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, done, info = self.env.step(action)
        self.t += 1
        return obs, reward, done or self.t >= self.limit, info


ev = RMEnv()   # a second instance of its env, for greedy evaluation with its own code


def greedy_optimal(Q, q_init=hyper["q_init"]):
    out = []
    world = ev.env.env
    for k, rm in enumerate(ev.reward_machines):
        world.reset()
        u = rm.reset()
        ok = False
        for t in range(1, optima[k] + 1):   # not rewarded within the optimum: not optimal
            qs = Q.get(tuple(ev.get_observation(world.get_features(), k, u, False)))
            values = [q_init] * 4 if qs is None else [qs[a] for a in range(4)]
            action = max(range(4), key=lambda a: (values[a], -a))   # ties: the lowest action
            world.execute_action(action)
            u, reward, done = rm.step(u, world.get_true_propositions(), {})
            if done:
                ok = reward > 0 and t == optima[k]
                break
        out.append(ok)
    return out


class Probe(Wrapper):   # counts steps; every `every` steps evaluates learn()'s Q table
    def __init__(self, env):
        super().__init__(env)
        self.n, self.eval_seconds, self.steps, self.optimal = 0, 0.0, [0], None

    def step(self, action):
        out = self.env.step(action)
        self.n += 1
        if self.n % every == 0 and self.n <= steps:
            began = time.perf_counter()
            self.steps.append(self.n)
            self.optimal.append(greedy_optimal(sys._getframe(1).f_locals["Q"]))
            self.eval_seconds += time.perf_counter() - began
        return out


env = Probe(RewardMachineWrapper(TimeLimit(RMEnv(), hyper["horizon"]), True, False, hyper["gamma"], hyper["gamma"]))
env.optimal = [greedy_optimal({})]
began = time.perf_counter()
learn(env, total_timesteps=steps, lr=hyper["alpha"], epsilon=hyper["epsilon"], gamma=hyper["gamma"],
      q_init=hyper["q_init"], use_crm=True, print_freq=10 ** 9)
seconds = time.perf_counter() - began - env.eval_seconds
print(json.dumps({"steps": env.n, "seconds": seconds, "curve_steps": env.steps, "optimal": env.optimal}))
'''


def snapshot(rm_repo: str, into: Path) -> Path | str:
    """Copy reward_machines' ``reward_machines/`` folder into ``into``; a reason string on failure.

    >>> snapshot("/nonexistent/reward_machines", Path("/tmp"))[:40]
    'no reward_machines snapshot at /nonexist'
    """
    repo = Path(rm_repo)
    if (repo / "reward_machines" / "rl_agents").is_dir():   # a checkout
        import shutil

        shutil.copytree(repo / "reward_machines", into / "reward_machines")
        return into / "reward_machines"
    try:
        archive = subprocess.run(["git", "-C", str(repo), "archive", "HEAD", "reward_machines"],
                                 capture_output=True, check=False)
        if not archive.stdout:
            return f"no reward_machines snapshot at {rm_repo} ({archive.stderr.decode(errors='replace').strip()[:200]})"
        subprocess.run(["tar", "-x", "-C", str(into)], input=archive.stdout, check=True, capture_output=True)
    except (OSError, subprocess.CalledProcessError) as exc:
        return f"could not copy reward_machines from {rm_repo}: {exc}"
    return into / "reward_machines"


def bfs_steps(world: Any, rm: Any) -> int:
    """Fewest steps from the start to a rewarded transition (cells x machine states; -1 if none)."""
    delta, reward, done = rm.tables(world.letters)
    label = np.asarray(world.label_id)
    q0 = int(delta[rm.initial, label[world.start]])
    seen = {(int(world.start), q0)}
    queue = deque([(int(world.start), q0, 0)])
    while queue:
        s, q, d = queue.popleft()
        for a in range(world.next_cell.shape[1]):
            t = int(world.next_cell[s, a])
            ell = int(label[t])
            if reward[q, ell] > 0:
                return d + 1
            nxt = (t, int(delta[q, ell]))
            if not done[q, ell] and nxt not in seen:
                seen.add(nxt)
                queue.append((*nxt, d + 1))
    return -1


def run_crm(root: Path, env_class: str, hyper: dict[str, Any], steps: int, every: int, seed: int,
            optima: tuple[int, ...], fall_off: str) -> dict[str, Any]:
    """One seed of reward_machines' CRM with its own code (``env_class`` of its
    ``envs.grids.grid_environment``), in a subprocess.

    ``fall_off="published"`` runs its code as published; ``"zero"`` replaces its
    ``RewardMachine.step`` at run time by one that returns 0 when no transition holds.
    """
    spec = {"root": str(root), "steps": steps, "every": every, "seed": seed, "optima": list(optima),
            "fall_off": fall_off, "env_class": env_class, "hyper": hyper}
    with tempfile.TemporaryDirectory() as tmp:
        driver = Path(tmp) / "driver.py"
        driver.write_text(DRIVER)
        done = subprocess.run([sys.executable, str(driver), json.dumps(spec)],
                              capture_output=True, text=True, check=False)
    if done.returncode != 0:
        return {"seed": seed, "error": done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "failed"}
    out = json.loads(done.stdout.strip().splitlines()[-1])
    seconds = out["seconds"]
    return {"seed": seed, "steps": out["steps"], "curve_steps": out["curve_steps"], "optimal": out["optimal"],
            "stays_optimal": stays_optimal(out["curve_steps"], out["optimal"]),
            "steps_per_second": out["steps"] / seconds if seconds > 0 else None}


def _median(values: list[int | None]) -> float | None:
    """Median over seeds; ``None`` (never stays optimal) counts as +inf; ``None`` if the median is.

    >>> _median([10, None, 30]), _median([None, None, 5])
    (30.0, None)
    """
    xs = sorted(math.inf if v is None else float(v) for v in values)
    if not xs:
        return None
    m = statistics.median(xs)
    return None if math.isinf(m) else m


def summarise(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per task: median stays-optimal step and how many seeds end optimal; median steps/s.

    >>> summarise([{"stays_optimal": [10, None], "steps_per_second": 5.0},
    ...            {"stays_optimal": [20, 30], "steps_per_second": 7.0}])["stays_optimal_median"]
    [15.0, None]
    """
    ok = [r for r in runs if "error" not in r]
    if not ok:
        return {"error": runs[0].get("error") if runs else "no runs"}
    tasks = len(ok[0]["stays_optimal"])
    rates = [r["steps_per_second"] for r in ok if r.get("steps_per_second")]
    return {
        "stays_optimal_median": [_median([r["stays_optimal"][t] for r in ok]) for t in range(tasks)],
        "seeds_optimal_at_end": [sum(r["stays_optimal"][t] is not None for r in ok) for t in range(tasks)],
        "steps_per_second_median": statistics.median(rates) if rates else None,
        "seeds": len(ok),
    }


def _fmt_step(v: float | None) -> str:
    return "-" if v is None else f"{v / 1000:.1f}k"


def learner_rows(learners: dict[str, Any], tasks: int, seeds_width: int = 16, cell: int = 8) -> list[str]:
    """The table's header and one row per learner: stays-optimal medians, optimal seeds, steps/s.

    >>> print("\\n".join(learner_rows({"x": {"stays_optimal_median": [1500.0, None],
    ...     "seeds_optimal_at_end": [1, 0], "steps_per_second_median": 12.0}}, 2)))
    learner                                   t1      t2   optimal seeds       steps/s
    x                                       1.5k       -             1/0            12
    """
    cols = "".join(f"{f't{k}':>{cell}}" for k in range(1, tasks + 1))
    lines = [f"{'learner':<36}{cols}{'optimal seeds':>{seeds_width}}{'steps/s':>14}"]
    for name, summary in learners.items():
        if "error" in summary:
            lines.append(f"{name:<36}not run: {summary['error']}")
            continue
        cells = "".join(f"{_fmt_step(v):>{cell}}" for v in summary["stays_optimal_median"])
        seeds = "/".join(str(n) for n in summary["seeds_optimal_at_end"])
        rate = summary["steps_per_second_median"]
        lines.append(f"{name:<36}{cells}{seeds:>{seeds_width}}{'-' if rate is None else f'{rate:,.0f}':>14}")
    return lines


def ratio_line(learners: dict[str, Any], crm: str) -> list[str]:
    """``ltlaux / reward_machines CRM steps/s`` of this run's medians, if both ran.

    >>> ratio_line({"ltlaux": {"steps_per_second_median": 3000.0}, "c": {"steps_per_second_median": 2.0}}, "c")
    ['ltlaux / reward_machines CRM steps/s (medians, this run): 1,500x']
    """
    a = learners.get("ltlaux", {}).get("steps_per_second_median")
    b = learners.get(crm, {}).get("steps_per_second_median")
    return [f"ltlaux / reward_machines CRM steps/s (medians, this run): {a / b:,.0f}x"] if a and b else []


def dump_json(results: dict[str, Any]) -> str:
    """The results as strict JSON (indent 2; non-finite -> null), through ``ltlaux.jsonio``.

    >>> print(dump_json({"a": float("nan")}))
    {
      "a": null
    }
    """
    return jsonio.dumps(results, indent=2)


def without_curves(runs: dict[str, list[dict[str, Any]]]) -> dict[str, list[dict[str, Any]]]:
    """The per-seed runs without their evaluation curves (what ``--json`` prints).

    >>> without_curves({"x": [{"seed": 0, "optimal": [[True]], "curve_steps": [0]}]})
    {'x': [{'seed': 0}]}
    """
    return {name: [{k: v for k, v in r.items() if k not in ("optimal", "curve_steps")} for r in rs]
            for name, rs in runs.items()}


if __name__ == "__main__":
    pass
