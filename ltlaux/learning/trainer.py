"""The training loop of both learners: a :class:`Trainer` advances a run in stretches and records its curves.

One run follows one behaviour policy (:mod:`ltlaux.learning.behaviour`) and, at every
environment step ``(s, a, s')``, updates *every* non-terminal automaton state of every
task (the learner decides how: :mod:`ltlaux.learning.learner`). Episode semantics
(``docs/semantics.md``):

- at a reset each task's automaton has read the label of the start (the trace starts
  with it);
- an episode ends when the behaviour's task enters an accepting or dead state, after
  ``config.horizon`` steps, or (step route) when the env terminates or truncates.
  Truncation is *not* termination: the last update still bootstraps from the next
  state; an env's termination does not;
- the learning curves are greedy rollouts of every task from the start, at step 0,
  every ``config.eval_interval`` steps and at the final step.

The experience comes from a world source: exact arrays, run entirely in compiled code
(the tabular learner only; :mod:`ltlaux.learning.sources`), or the env's own ``step``
(:mod:`ltlaux.learning.stepping`; both learners). The behaviour's randomness comes from
one ``numpy.random.Generator`` seeded with the run's seed: two uniforms per step, drawn in
blocks outside the learner, so that a run is the same whatever its stretches, and a run
saved and resumed on the array route continues bit-identically.

>>> from ltlaux.envs.examples import line_world
>>> from ltlaux.learning.config import TrainConfig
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
from ltlaux.learning import persistence
from ltlaux.learning.behaviour import Behaviour, resolve_behaviour
from ltlaux.learning.config import RunConfig, TrainConfig
from ltlaux.learning.counters import S_ACCEPTED, S_EPISODE, S_STEPS, new_state
from ltlaux.learning.evaluation import Evaluation
from ltlaux.learning.optimum import Optimum, distances, task_optimum
from ltlaux.learning.results import LearningCurves, TrainingRun
from ltlaux.learning.sources import dynamics_fingerprint, exact_world, time_limit, world_fingerprint
from ltlaux.learning.states import TaskStates, build_states
from ltlaux.learning.tasks import automaton_of, task_formula, warn_early_acceptance

__all__ = ["LEARNERS", "Progress", "ROUTES", "Trainer"]

Progress = Callable[[int], None]

#: The environment routes: ``"auto"`` picks the array route when it can.
ROUTES = ("auto", "arrays", "step")
#: The learners of the pipeline.
LEARNERS = ("tabular", "deep")


def resolve_learner(learner: str | None, config: RunConfig | None) -> tuple[str, RunConfig]:
    """The learner's name and its configuration: ``learner`` if given, else the config's type.

    >>> resolve_learner(None, None)
    ('tabular', TrainConfig(alpha=0.1, gamma=0.99, epsilon=0.1, q_init=0.0, horizon=1000, steps=200000, eval_interval=5000, seed=0, chunk_steps=100000))
    >>> resolve_learner("deep", None)[1].batch_size
    256
    >>> resolve_learner("deep", TrainConfig())
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a DeepConfig for learner='deep', got TrainConfig
    """
    if learner is not None and learner not in LEARNERS:
        raise ConfigError(f"expected learner one of {', '.join(map(repr, LEARNERS))}, got {learner!r}")
    if config is not None and not isinstance(config, RunConfig):
        raise ConfigError(f"expected config a TrainConfig or a DeepConfig, got {type(config).__name__}")
    name = learner or (config.learner if config is not None else "tabular")
    if config is None:
        if name == "deep":
            from ltlaux.learning.deep.config import DeepConfig

            return name, DeepConfig()
        return name, TrainConfig()
    if config.learner != name:
        want = "DeepConfig" if name == "deep" else "TrainConfig"
        raise ConfigError(f"expected a {want} for learner={name!r}, got {type(config).__name__}")
    return name, config


@dataclass
class Trainer:
    """A run in progress: state space, learner, world source, Generator, counters and curves so far.

    Use :func:`~ltlaux.learning.train` / :func:`~ltlaux.learning.resume`; the trainer is
    public for step-wise control (``advance``, ``run``, ``result``, ``save``, ``load``).
    Run counters are attributes: ``num_timesteps`` (also ``step``), ``episodes`` and
    ``accepted_episodes``. ``bank`` is the tasks' merged automaton states (for the tabular
    learner its :class:`~ltlaux.learning.tabular.bank.PolicyBank`, with the Q tables).

    >>> import tempfile, pathlib
    >>> from ltlaux.envs.examples import line_world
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
    bank: TaskStates
    config: RunConfig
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
    curve_lengths: list[np.ndarray] = field(default_factory=list)
    hoa: tuple[str, ...] = ()
    warm_started: int = 0
    stepper: Any = None
    time_limit: int | None = None
    automata: tuple[Any, ...] | None = None
    learner: Any = None

    def __post_init__(self) -> None:
        if self.learner is None:                      # a tabular run (its bank holds the Q tables)
            from ltlaux.learning.tabular.learner import TabularLearner

            self.learner = TabularLearner(self.bank, self.config)
        if self.stepper is not None:
            self.stepper.attach(self.bank)
        self.refresh()
        if self.stepper is None:
            w = self.world
            self.next_cell = np.ascontiguousarray(w.next_cell, dtype=np.int32)
            self.label_id = np.ascontiguousarray(w.label_id, dtype=np.int32)
            self.start = int(w.start)
            from ltlaux.learning.tabular.kernel import extended_delta_t

            self.distances = distances(extended_delta_t(self.bank.delta), self.next_cell, self.label_id)
            self.optimum: Optimum = task_optimum(
                self.distances, self.bank.task_start, self.start, self.config.gamma, self.config.horizon
            )
            self.fingerprint = world_fingerprint(w)
        else:
            self.start = self.stepper.start
            self.optimum = self.stepper.optimum(self.bank, self.config.gamma, self.config.horizon)
            self.fingerprint = None
        if not self.bank.zero_one_rewards:     # BFS optima assume reward 1 at acceptance only
            self.optimum = Optimum(steps=self.optimum.steps, value=np.zeros_like(self.optimum.value))

    def refresh(self) -> None:
        """Recompute what depends on the state space's ids (after it grew)."""
        self.episode_tasks = self.behaviour.episode_tasks(self.bank.task_start, self.bank.num_states)

    @property
    def delta_t(self) -> np.ndarray:
        """The tabular kernel's successor table ``int32 (L, U + 2)``."""
        return self.learner.tables()[0]

    @property
    def rew_t(self) -> np.ndarray:
        """The tabular kernel's reward table ``float64 (L, U)``."""
        return self.learner.tables()[1]

    # -- construction ----------------------------------------------------------------------

    @classmethod
    def create(
        cls,
        env: Any,
        target: Any,
        aux_tasks: Iterable[Any] = (),
        behaviour: str | Behaviour = "epsilon-greedy",
        config: RunConfig | None = None,
        seed: int | None = None,
        warm_start: Any = None,
        *,
        labeller: Any = None,
        route: str = "auto",
        learner: str | None = None,
        features: Any = None,
    ) -> Trainer:
        """A fresh run (see :func:`~ltlaux.learning.train` for the arguments)."""
        name, config = resolve_learner(learner, config)
        if seed is not None:
            config = config.replace(seed=seed)
        behaviour = resolve_behaviour(behaviour)
        if route not in ROUTES:
            raise ConfigError(f"expected route one of {', '.join(map(repr, ROUTES))}, got {route!r}")
        if name == "deep" and route == "arrays":
            raise ConfigError("expected route 'auto' or 'step' with learner='deep' (a network learns through the "
                              "env's step), got 'arrays'")
        if name == "deep" and warm_start is not None:
            raise ConfigError("expected no warm_start with learner='deep' (a warm start reuses Q tables), got one")
        if features is not None and name != "deep":
            raise ConfigError("expected features= only with learner='deep', got it with the tabular learner")
        if name == "deep" and not hasattr(env, "action_space") and exact_world(env) is not None:
            from ltlaux.envs.arrays import ArrayEnv

            env = ArrayEnv(exact_world(env))         # a world of arrays, seen through step like any env
        world = exact_world(env) if route != "step" and labeller is None and name == "tabular" else None
        if route == "arrays" and world is None:
            why = "a labeller was given" if labeller is not None else "the env has no exact arrays or a dynamics-changing wrapper"
            raise ConfigError(f"expected an environment usable through exact arrays for route='arrays', got one where {why}")
        if isinstance(aux_tasks, (str, bytes)) or not isinstance(aux_tasks, Iterable):
            raise ConfigError(f"expected aux_tasks a list of tasks, got {aux_tasks!r}")
        if warm_start is not None and not isinstance(warm_start, (TaskStates, str, os.PathLike)):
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
        texts = [str(f) for f in formulas]
        if name == "tabular":
            from ltlaux.learning.tabular.bank import build_bank

            bank: TaskStates = build_bank(dfas, texts, letters, start_letter=start_letter, num_cells=num_cells,
                                          num_actions=num_actions, q_init=config.q_init)   # type: ignore[attr-defined]
        else:
            bank = build_states(dfas, texts, letters, start_letter=start_letter, every_state=True)
        if int(bank.task_start[0]) >= bank.num_states:
            verdict = "satisfied" if int(bank.task_start[0]) == bank.accept_id else "violated"
            raise ConfigError(
                f"expected a target task that the start cell's label does not decide, got {formulas[0]} ({verdict} at the start)"
            )
        warn_early_acceptance(dfas, formulas, bank.letters, start_letter, stacklevel=4)
        if world is not None:
            bank.fingerprint = dynamics_fingerprint(world)   # type: ignore[attr-defined]
        warm = 0
        if warm_start is not None:
            warm = persistence.warm_start(bank, warm_start)
        hoa = tuple(d.to_hoa() if hasattr(d, "to_hoa") else "" for d in dfas)
        behaviour_tasks = behaviour.episode_tasks(bank.task_start, bank.num_states)
        the_learner = None
        if name == "deep":
            from ltlaux.learning.deep.learner import DeepLearner

            the_learner = DeepLearner(bank, config, env.observation_space, num_actions, features)  # type: ignore[arg-type]
        trainer = cls(
            world=world,
            bank=bank,
            config=config,
            behaviour=behaviour,
            seed=config.seed,
            rng=np.random.default_rng(config.seed),
            state=new_state(start, int(bank.task_start[behaviour_tasks[0]])),
            visits=np.zeros(num_cells, dtype=np.int64),
            visits_first=np.zeros(num_cells, dtype=np.int64),
            visits_current=np.zeros(num_cells, dtype=np.int64),
            visits_last=np.zeros(num_cells, dtype=np.int64),
            hoa=hoa,
            warm_started=warm,
            stepper=stepper,
            time_limit=limit,
            automata=tuple(dfas),
            learner=the_learner,
        )
        for counts in (trainer.visits, trainer.visits_first, trainer.visits_current):
            counts[start] += 1
        trainer._record()
        return trainer

    # -- counters --------------------------------------------------------------------------

    @property
    def step(self) -> int:
        """Environment steps taken so far."""
        return int(self.state[S_STEPS])

    @property
    def num_timesteps(self) -> int:
        """Environment steps taken so far (Stable-Baselines3's name; same as :attr:`step`)."""
        return int(self.state[S_STEPS])

    @property
    def episodes(self) -> int:
        """Training episodes finished so far."""
        return int(self.state[S_EPISODE])

    @property
    def accepted_episodes(self) -> int:
        """Finished training episodes that satisfied the behaviour's task."""
        return int(self.state[S_ACCEPTED])

    @property
    def route(self) -> str:
        """``"arrays"`` (exact arrays, compiled loop) or ``"step"`` (the env's own ``step``)."""
        return "arrays" if self.stepper is None else "step"

    @property
    def rows_are_cells(self) -> bool:
        """Whether the observation rows (visit counts, tables) are the cells of the env's exact world."""
        return self.stepper is None or self.stepper.exact() is not None

    # -- running ---------------------------------------------------------------------------

    def greedy_rollouts(self) -> Evaluation:
        """Greedy rollouts of every task from the start, with the current values."""
        if self.stepper is not None:
            return self.stepper.evaluate(self)
        return self.learner.evaluate_arrays(self)

    def _record(self) -> None:
        e = self.greedy_rollouts()
        self.curve_steps.append(self.step)
        self.curve_success.append(e.success)
        self.curve_returns.append(e.returns)
        self.curve_normalised.append(e.normalised)
        self.curve_lengths.append(e.lengths)

    def _stretch(self, uniforms: np.ndarray) -> None:
        if self.stepper is not None:
            self.stepper.run(self, uniforms)
        else:
            self.learner.run_arrays(self, uniforms)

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

        >>> from ltlaux.envs.examples import line_world
        >>> trainer = Trainer.create(line_world(3), "F goal", config=TrainConfig(steps=100, eval_interval=50))
        >>> trainer.run().curves.steps.tolist(), trainer.run(150).steps
        ([0, 50, 100], 150)
        >>> trainer.run(10)
        Traceback (most recent call last):
        ...
        ltlaux.errors.ConfigError: expected steps an integer >= 150 (the run's current step), got 10
        """
        from ltlaux._check import check_int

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
        columns = [list(self.curve_steps), list(self.curve_success), list(self.curve_returns),
                   list(self.curve_normalised), list(self.curve_lengths)]
        final = self.greedy_rollouts()
        if columns[0][-1] != self.step:
            for column, value in zip(columns, (self.step, final.success, final.returns, final.normalised, final.lengths)):
                column.append(value)
        steps, success, returns, normalised, lengths = columns
        curves = LearningCurves(
            steps=np.array(steps, dtype=np.int64),
            success=np.array(success, dtype=bool),
            normalised_return=np.array(normalised, dtype=np.float64),
            returns=np.array(returns, dtype=np.float64),
            lengths=np.array(lengths, dtype=np.int64),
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
            learner=self.learner.name,
            optimum_known=self.rows_are_cells,
            final_steps=tuple(int(x) for x in final.lengths),
            stats=self.learner.stats(),
            model=self.learner.model(None if self.stepper is None else self.stepper.observation_index()),
        )

    # -- persistence (delegated to ltlaux.learning.persistence) -----------------------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save the run atomically: everything needed to continue it bit-identically on the
        array route; on the step route everything but the env's own state (see :meth:`load`)."""
        persistence.save_trainer(self, path)

    @classmethod
    def load(cls, env: Any, path: str | os.PathLike[str], *, labeller: Any = None, features: Any = None) -> Trainer:
        """Continue a run saved by :meth:`save` in the same environment.

        A step-route run cannot restore the env's own state: the interrupted episode ends at
        the checkpoint and the resumed run starts a new one at a reset of ``env`` (seeded from
        the run's seed and its episode count). Its values, counters, curves, observation
        index and Generators continue exactly. ``labeller`` (and, for the deep learner,
        ``features``) are needed only when the run's own cannot be imported by name.
        """
        trainer = cls(**persistence.load_trainer_fields(env, path, labeller, features))
        if trainer.stepper is not None:
            trainer.stepper.resume_episode(trainer)
        return trainer
