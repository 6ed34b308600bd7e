"""The training loop: a :class:`Trainer` advances a run in chunks and records its curves.

One run follows one behaviour policy (see :mod:`ltlaux.learning.behaviour`) and, at
every environment step ``(s, a, s')``, updates the Q table of *every* non-terminal state
of the policy bank (see :mod:`ltlaux.learning.kernel` for the exact update). Episode
semantics:

- at a reset each task's automaton has read the label of the start (the trace starts
  with it);
- an episode ends when the behaviour's task enters an accepting or dead state, after
  ``config.horizon`` steps, or (step route) when the env terminates or truncates.
  Truncation is *not* termination: the last update still bootstraps from the next
  state; an env's termination does not;
- the learning curves are greedy rollouts of every task from the start, at step 0,
  every ``config.eval_interval`` steps and at the final step.

The experience comes from a world source (:mod:`ltlaux.learning.sources`): exact arrays,
run entirely in compiled code, or the env's own ``step`` (:mod:`ltlaux.learning.stepping`).
All of the learner's randomness comes from one ``numpy.random.Generator`` seeded with the
run's seed: two uniforms per step, drawn in blocks outside the kernel, so that a run is
the same whatever its chunking, and a run saved and resumed continues bit-identically.

>>> trainer = Trainer.create(line_world(5), "F goal", config=TrainConfig(steps=2_000, gamma=0.5))
>>> run = trainer.run()
>>> trainer.num_timesteps, trainer.episodes == run.episodes, round(float(run.bank.task_value(0, 0)), 6)
(2000, True, 0.125)
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError
from ltlaux.learning import kernel, persistence
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour
from ltlaux.learning.config import TrainConfig, check_int
from ltlaux.learning.evaluation import Evaluation, Optimum, distances, greedy_evaluation, task_optimum
from ltlaux.learning.product import PolicyBank, build_bank
from ltlaux.learning.results import LearningCurves, TrainingRun
from ltlaux.learning.sources import dynamics_fingerprint, exact_world, time_limit, world_fingerprint
from ltlaux.learning.tasks import automaton_of, task_formula, warn_early_acceptance

__all__ = ["Progress", "Trainer"]

Progress = Callable[[int], None]

ROUTES = ("auto", "arrays", "step")


@dataclass
class Trainer:
    """A run in progress: bank, world source, Generator, kernel state and curves so far.

    Use :func:`~ltlaux.learning.train` / :func:`~ltlaux.learning.resume`; the trainer is
    public for step-wise control (``advance``, ``run``, ``result``, ``save``, ``load``).
    Run counters are attributes: ``num_timesteps`` (also ``step``), ``episodes`` and
    ``accepted_episodes``.

    >>> import tempfile, pathlib
    >>> cfg = TrainConfig(steps=300, eval_interval=100)
    >>> trainer = Trainer.create(line_world(3), "F goal", config=cfg, seed=1)
    >>> trainer.advance(150); trainer.step, trainer.curve_steps
    (150, [0, 100])
    >>> tmp = tempfile.TemporaryDirectory(); path = pathlib.Path(tmp.name) / "run.ckpt"
    >>> trainer.save(path)
    >>> again = Trainer.load(line_world(3), path); again.advance(300); trainer.advance(300)
    >>> bool((again.bank.q_cells == trainer.bank.q_cells).all()), again.result().curves.steps.tolist()
    (True, [0, 100, 200, 300])
    >>> Trainer.load(line_world(4), path)
    Traceback (most recent call last):
    ...
    ltlaux.errors.CheckpointError: expected the environment the checkpoint was made in (fingerprint ...), got fingerprint ... in .../run.ckpt
    >>> tmp.cleanup()
    """

    world: Any
    bank: PolicyBank
    config: TrainConfig
    behaviour: Behaviour
    seed: int
    rng: np.random.Generator
    state: np.ndarray
    visits: np.ndarray
    visits_first: np.ndarray
    visits_current: np.ndarray
    visits_last: np.ndarray
    curve_steps: list[int] = field(default_factory=list)
    curve_success: list[np.ndarray] = field(default_factory=list)
    curve_returns: list[np.ndarray] = field(default_factory=list)
    curve_normalised: list[np.ndarray] = field(default_factory=list)
    hoa: tuple[str, ...] = ()
    warm_started: int = 0
    stepper: Any = None
    time_limit: int | None = None
    automata: tuple[Any, ...] | None = None

    def __post_init__(self) -> None:
        self.refresh()
        if self.stepper is None:
            w = self.world
            self.next_cell = np.ascontiguousarray(w.next_cell, dtype=np.int32)
            self.label_id = np.ascontiguousarray(w.label_id, dtype=np.int32)
            self.start = int(w.start)
            self.distances = distances(self.delta_t, self.next_cell, self.label_id)
            self.optimum: Optimum = task_optimum(
                self.distances, self.bank.task_start, self.start, self.config.gamma, self.config.horizon
            )
            if not self.bank.zero_one_rewards:     # BFS optima assume reward 1 at acceptance only
                self.optimum = Optimum(steps=self.optimum.steps, value=np.zeros_like(self.optimum.value))
            self.fingerprint = world_fingerprint(w)
        else:
            self.start = self.stepper.start
            self.optimum = self.stepper.optimum(self.bank)
            self.fingerprint = None

    def refresh(self) -> None:
        """Recompute the kernel's tables from :attr:`bank` (after the bank changed)."""
        self.delta_t = kernel.extended_delta_t(self.bank.delta)
        self.rew_t = kernel.reward_t(self.bank.reward)
        self.episode_tasks = self.behaviour.episode_tasks(self.bank.task_start, self.bank.num_states)

    # -- construction ----------------------------------------------------------------------

    @classmethod
    def create(
        cls,
        env: Any,
        target: Any,
        aux_tasks: Iterable[Any] = (),
        behaviour: str | Behaviour = "epsilon-greedy",
        config: TrainConfig | None = None,
        seed: int | None = None,
        warm_start: PolicyBank | str | os.PathLike[str] | None = None,
        *,
        labeller: Any = None,
        route: str = "auto",
    ) -> Trainer:
        """A fresh run (see :func:`~ltlaux.learning.train` for the arguments)."""
        config = config if config is not None else TrainConfig()
        if not isinstance(config, TrainConfig):
            raise ConfigError(f"expected config a TrainConfig, got {type(config).__name__}")
        if seed is not None:
            config = config.replace(seed=seed)
        behaviour = resolve_behaviour(behaviour)
        if route not in ROUTES:
            raise ConfigError(f"expected route one of {', '.join(map(repr, ROUTES))}, got {route!r}")
        world = exact_world(env) if route != "step" and labeller is None else None
        if route == "arrays" and world is None:
            why = "a labeller was given" if labeller is not None else "the env has no exact arrays or a dynamics-changing wrapper"
            raise ConfigError(f"expected an environment usable through exact arrays for route='arrays', got one where {why}")
        if isinstance(aux_tasks, (str, bytes)) or not isinstance(aux_tasks, Iterable):
            raise ConfigError(f"expected aux_tasks a list of tasks, got {aux_tasks!r}")
        if warm_start is not None and not isinstance(warm_start, (PolicyBank, str, os.PathLike)):
            raise ConfigError(f"expected warm_start a PolicyBank or a checkpoint path, got {type(warm_start).__name__}")
        limit = time_limit(env)
        if limit is not None and limit < config.horizon:   # the env's TimeLimit is honoured on both routes
            config = config.replace(horizon=limit)
        formulas = [task_formula(target)] + [task_formula(t) for t in aux_tasks]
        dfas = [automaton_of(f) for f in formulas]
        stepper = None
        if world is not None:
            letters, start_letter = world.letters, int(np.asarray(world.label_id)[int(world.start)])
            start = int(world.start)
            num_cells, num_actions = (int(x) for x in np.asarray(world.next_cell).shape)
        else:
            from ltlaux.learning.stepping import StepSource

            stepper = StepSource.open(env, dfas, labeller, seed=config.seed)
            letters, start_letter, start = stepper.letters, stepper.start_letter, stepper.start
            num_cells, num_actions = stepper.num_cells, stepper.num_actions
        bank = build_bank(dfas, [str(f) for f in formulas], letters, start_letter=start_letter,
                          num_cells=num_cells, num_actions=num_actions, q_init=config.q_init)
        if int(bank.task_start[0]) >= bank.num_states:
            verdict = "satisfied" if int(bank.task_start[0]) == bank.accept_id else "violated"
            raise ConfigError(
                f"expected a target task that the start cell's label does not decide, got {formulas[0]} ({verdict} at the start)"
            )
        warn_early_acceptance(dfas, formulas, bank.letters, start_letter, stacklevel=4)
        if stepper is None:
            bank.fingerprint = dynamics_fingerprint(world)
        else:
            stepper.attach(dfas, bank, config.q_init)
        warm = 0
        if warm_start is not None:
            warm = persistence.warm_start(bank, warm_start)
        hoa = tuple(d.to_hoa() if hasattr(d, "to_hoa") else "" for d in dfas)
        behaviour_tasks = behaviour.episode_tasks(bank.task_start, bank.num_states)
        trainer = cls(
            world=world,
            bank=bank,
            config=config,
            behaviour=behaviour,
            seed=config.seed,
            rng=np.random.default_rng(config.seed),
            state=kernel.new_state(start, int(bank.task_start[behaviour_tasks[0]])),
            visits=np.zeros(num_cells, dtype=np.int64),
            visits_first=np.zeros(num_cells, dtype=np.int64),
            visits_current=np.zeros(num_cells, dtype=np.int64),
            visits_last=np.zeros(num_cells, dtype=np.int64),
            hoa=hoa,
            warm_started=warm,
            stepper=stepper,
            time_limit=limit,
            automata=tuple(dfas),
        )
        for counts in (trainer.visits, trainer.visits_first, trainer.visits_current):
            counts[start] += 1
        trainer._record()
        return trainer

    # -- counters --------------------------------------------------------------------------

    @property
    def step(self) -> int:
        """Environment steps taken so far."""
        return int(self.state[kernel.S_STEPS])

    @property
    def num_timesteps(self) -> int:
        """Environment steps taken so far (Stable-Baselines3's name; same as :attr:`step`)."""
        return int(self.state[kernel.S_STEPS])

    @property
    def episodes(self) -> int:
        """Training episodes finished so far."""
        return int(self.state[kernel.S_EPISODE])

    @property
    def accepted_episodes(self) -> int:
        """Finished training episodes that satisfied the behaviour's task."""
        return int(self.state[kernel.S_ACCEPTED])

    @property
    def route(self) -> str:
        """``"arrays"`` (exact arrays, compiled loop) or ``"step"`` (the env's own ``step``)."""
        return "arrays" if self.stepper is None else "step"

    # -- running ---------------------------------------------------------------------------

    def evaluate(self) -> Evaluation:
        """Greedy rollouts of every task from the start, with the current Q tables."""
        if self.stepper is not None:
            return self.stepper.evaluate(self)
        return greedy_evaluation(
            self.bank.q_cells, self.delta_t, self.next_cell, self.label_id, self.start,
            self.bank.task_start, self.optimum, self.config.gamma, self.config.horizon, self.rew_t,
        )

    def _record(self) -> None:
        e = self.evaluate()
        self.curve_steps.append(self.step)
        self.curve_success.append(e.success)
        self.curve_returns.append(e.returns)
        self.curve_normalised.append(e.normalised)

    def _stretch(self, uniforms: np.ndarray) -> None:
        cfg = self.config
        if self.stepper is not None:
            self.stepper.run(self, uniforms)
            return
        kernel.run_steps(
            self.bank.q_cells, self.delta_t, self.rew_t, self.next_cell, self.label_id, self.start,
            self.bank.task_start, self.episode_tasks, self.behaviour.random_actions,
            float(cfg.alpha), float(cfg.gamma), float(cfg.epsilon), int(cfg.horizon),
            uniforms, self.state, self.visits, self.visits_first, self.visits_current, self.visits_last,
        )

    def advance(self, until: int, progress: Progress | None = None,
                checkpoint_path: str | os.PathLike[str] | None = None, checkpoint_every: int | None = None) -> None:
        """Run until ``until`` total steps, evaluating on the ``eval_interval`` grid.

        ``progress(n)`` is called after each stretch of ``n`` steps; with a
        ``checkpoint_path`` the run is saved every ``checkpoint_every`` steps (at the end
        of a stretch) and at the end.
        """
        if not isinstance(until, (int, np.integer)) or isinstance(until, bool):
            raise ConfigError(f"expected until an integer number of steps, got {until!r}")
        persistence.check_every(checkpoint_every)
        cfg = self.config
        last_saved = self.step
        while self.step < until:
            next_eval = (self.step // cfg.eval_interval + 1) * cfg.eval_interval
            n = min(cfg.chunk_steps, next_eval - self.step, until - self.step)
            self._stretch(self.rng.random((n, 2)))
            if self.step % cfg.eval_interval == 0:
                self._record()
            if progress is not None:
                progress(n)
            if checkpoint_path is not None and checkpoint_every is not None and self.step - last_saved >= checkpoint_every:
                self.save(checkpoint_path)
                last_saved = self.step
        if checkpoint_path is not None:
            self.save(checkpoint_path)

    def run(self, steps: int | None = None, *, progress: Progress | None = None,
            checkpoint_path: str | os.PathLike[str] | None = None, checkpoint_every: int | None = None) -> TrainingRun:
        """Advance to ``steps`` total steps (default ``config.steps``) and return the result,
        timed (:attr:`TrainingRun.seconds`); :func:`train` and :func:`resume` end with it.

        >>> trainer = Trainer.create(line_world(3), "F goal", config=TrainConfig(steps=100, eval_interval=50))
        >>> trainer.run().curves.steps.tolist(), trainer.run(150).steps
        ([0, 50, 100], 150)
        >>> trainer.run(10)
        Traceback (most recent call last):
        ...
        ltlaux.errors.ConfigError: expected steps an integer >= 150 (the run's current step), got 10
        """
        if steps is not None:
            check_int("steps", steps, self.step, " (the run's current step)")
            self.config = self.config.replace(steps=steps)
        began = time.perf_counter()
        self.advance(self.config.steps, progress, checkpoint_path, checkpoint_every)
        seconds = time.perf_counter() - began
        if self.stepper is not None and self.step > 0:
            self._warn_without_propositions()
        return self.result(seconds)

    def _warn_without_propositions(self) -> None:
        """Warn when the default labeller found no ``info["propositions"]`` at any step: every label was empty."""
        if self.stepper.without_propositions():
            import warnings

            warnings.warn(f"the env never set info['propositions'] in {self.step:,} steps, so every label was empty "
                          "and no task proposition ever held; give labeller=(obs, info) -> frozenset of propositions",
                          UserWarning, stacklevel=4)

    def result(self, seconds: float = 0.0) -> TrainingRun:
        """The :class:`TrainingRun` as of now (adds a final evaluation off the grid)."""
        steps, success, returns, normalised = (list(self.curve_steps), list(self.curve_success),
                                               list(self.curve_returns), list(self.curve_normalised))
        final = self.evaluate()
        if steps[-1] != self.step:
            steps.append(self.step)
            success.append(final.success)
            returns.append(final.returns)
            normalised.append(final.normalised)
        curves = LearningCurves(
            steps=np.array(steps, dtype=np.int64),
            success=np.array(success, dtype=bool),
            normalised_return=np.array(normalised, dtype=np.float64),
            returns=np.array(returns, dtype=np.float64),
        )
        episodes = self.episodes
        last = self.visits_last if episodes > 0 else self.visits_current
        return TrainingRun(
            tasks=self.bank.tasks,
            behaviour=self.behaviour.name,
            config=self.config,
            seed=self.seed,
            curves=curves,
            final_success=tuple(bool(x) for x in final.success),
            final_normalised_return=tuple(float(x) for x in final.normalised),
            optimal_steps=tuple(int(x) for x in self.optimum.steps),
            optimal_return=tuple(float(x) for x in self.optimum.value),
            bank=self.bank,
            visits=self.visits.copy(),
            visits_first_episode=self.visits_first.copy(),
            visits_last_episode=last.copy(),
            episodes=episodes,
            accepted_episodes=self.accepted_episodes,
            steps=self.step,
            warm_started=self.warm_started,
            seconds=seconds,
            route=self.route,
            time_limit=self.time_limit,
            observations=None if self.stepper is None else self.stepper.observation_index(),
            automata=self.automata,
        )

    # -- persistence (delegated to ltlaux.learning.persistence) -----------------------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save the run atomically: everything needed to continue it bit-identically on the
        array route; on the step route everything but the env's own state (see :meth:`load`)."""
        persistence.save_trainer(self, path)

    @classmethod
    def load(cls, env: Any, path: str | os.PathLike[str], *, labeller: Any = None) -> Trainer:
        """Continue a run saved by :meth:`save` in the same environment.

        A step-route run cannot restore the env's own state: the interrupted episode ends at
        the checkpoint and the resumed run starts a new one at a reset of ``env`` (seeded from
        the run's seed and its episode count). Its Q tables, counters, curves, observation
        index and Generator continue exactly. ``labeller`` is needed only when the run's
        labeller cannot be imported by name.
        """
        trainer = cls(**persistence.load_trainer_fields(env, path, labeller))
        if trainer.stepper is not None:
            trainer.stepper.resume_episode(trainer)
        return trainer
