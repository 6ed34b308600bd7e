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
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux._moved import getattr_for
from ltlaux.errors import ConfigError
from ltlaux.learning import persistence, start
from ltlaux.learning.behaviour import Behaviour
from ltlaux.learning.config import RunConfig
from ltlaux.learning.counters import S_ACCEPTED, S_EPISODE, S_STEPS
from ltlaux.learning.evaluation import Evaluation
from ltlaux.learning.optimum import Optimum, distances, task_optimum
from ltlaux.learning.results import LearningCurves, TrainingRun
from ltlaux.learning.sources import world_fingerprint
from ltlaux.learning.states import TaskStates

__all__ = ["PROBE_STEPS", "NeverSatisfiedWarning", "Progress", "Trainer", "UnusedNamesWarning"]


#: Steps after which a run on the step route checks the labeller's names against the tasks' once.
PROBE_STEPS = 10_000


class UnusedNamesWarning(UserWarning):
    """On the step route with a labeller of your own, once after :data:`PROBE_STEPS` steps (or
    the run, if shorter): task propositions the labeller never gave (a typo such as ``gaol``
    for ``goal``: the task can never progress on them), with the names it gave that no task
    uses beside them. A labeller with a ``propositions`` attribute (the names it can give,
    as :func:`ltlaux.envs.minigrid.minigrid_labeller` has) is trusted for those names: a
    goal not reached yet is not a typo.

    >>> issubclass(UnusedNamesWarning, UserWarning)
    True
    """


class NeverSatisfiedWarning(UserWarning):
    """No training episode satisfied the target: its reward was never seen, so nothing was
    learned for it (all its values are still the initial ones).

    Emitted once at the end of :meth:`Trainer.run` (so by :func:`ltlaux.learning.train`) when
    the behaviour follows the target (``epsilon-greedy`` or ``random``) and not one finished
    episode satisfied it. The message says what to try: more steps, and for the tabular
    learner an optimistic ``q_init`` (which sends epsilon-greedy exploration to untried
    actions, docs/claims.md); for the deep one a larger ``epsilon``.

    >>> import warnings
    >>> from ltlaux.learning import TrainConfig, train
    >>> from ltlaux.envs.examples import line_world
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = train(line_world(40), "F goal", config=TrainConfig(steps=300, horizon=30), seed=0)
    >>> [str(w.message) for w in caught if w.category is NeverSatisfiedWarning]  # doctest: +NORMALIZE_WHITESPACE
    ['no training episode satisfied the target in 300 steps (10 episodes), so its reward was never seen and
      nothing was learned for it; try more steps (--steps) or an optimistic q_init (e.g. --q-init 0.001)']
    """

Progress = Callable[[int], None]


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
    >>> from ltlaux.learning.config import TrainConfig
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
    #: a :class:`~ltlaux.learning.scalars.ScalarLog` (TensorBoard), or ``None``
    scalars: Any = None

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

    #: A fresh run: ``Trainer.create(env, target, aux_tasks, behaviour, config, seed, warm_start, *,
    #: labeller, route, learner, features)`` (:func:`ltlaux.learning.start.create`; the arguments
    #: are :func:`~ltlaux.learning.train`'s).
    create = classmethod(start.create)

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
            return self.stepper.greedy_rollouts(self)
        return self.learner.greedy_rollouts(self)

    _last_eval: tuple[int, Evaluation] | None = None

    def _record(self) -> None:
        e = self.greedy_rollouts()
        self._last_eval = (self.step, e)
        self.curve_steps.append(self.step)
        self.curve_success.append(e.success)
        self.curve_returns.append(e.returns)
        self.curve_normalised.append(e.normalised)
        self.curve_lengths.append(e.lengths)
        if self.scalars is not None:
            self.scalars.evaluation(self, e.success)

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
            if self.scalars is not None:
                self.scalars.stretch(self, n)
            if self.stepper is not None and not self._probed:
                if self._probe_from is None:
                    self._probe_from = self.step - n       # a resumed run probes its own steps
                if self.step - self._probe_from >= PROBE_STEPS or self.step >= max(until, self.config.steps):
                    self._warn_unused_names()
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
        >>> from ltlaux.learning.config import TrainConfig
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
        self._warn_never_satisfied()
        return self.result(seconds)

    def _warn_never_satisfied(self) -> None:
        """:class:`NeverSatisfiedWarning` when the behaviour followed the target and no finished
        episode satisfied it (a target decided by the start, or a rotation, is not warned about)."""
        if self.step == 0 or self.accepted_episodes > 0 or self.behaviour.rotate:
            return
        if int(self.bank.task_start[0]) >= self.bank.num_states:
            return
        import warnings

        q_init = getattr(self.config, "q_init", 0.0)
        hint = ("more steps (--steps) or a larger epsilon (--epsilon)" if self.learner.name == "deep"
                else "more steps (--steps) or an optimistic q_init (e.g. --q-init 0.001)" if q_init <= 0
                else f"more steps (--steps) or a larger q_init than {q_init:g} (--q-init)")
        warnings.warn(f"no training episode satisfied the target in {self.step:,} steps ({self.episodes:,} episodes), "
                      f"so its reward was never seen and nothing was learned for it; try {hint}",
                      NeverSatisfiedWarning, stacklevel=4)

    _probed = False
    _probe_from: int | None = None

    def _warn_unused_names(self) -> None:
        """After the first :data:`PROBE_STEPS` steps (or the run, if shorter), once: a
        :class:`UnusedNamesWarning` when some task proposition was never given by the
        labeller (a typo such as ``gaol``), with the names it gave that no task uses beside it
        (the likely spelling). Extra labeller names alone are not warned about: a labeller may
        name more than one task reads."""
        self._probed = True
        if self.stepper.without_propositions():
            return                  # _warn_without_propositions says it better
        if self.stepper.props is None:
            return                  # automata that do not name their propositions
        missing, unused = self.stepper.unused_names(self.stepper.props)
        declared = getattr(self.stepper.labeller, "propositions", None)
        if declared is not None:     # names the labeller says it gives (a goal not reached yet is no typo)
            missing = [m for m in missing if m not in declared]
        if not missing or self.stepper.own_labels:
            return                  # extra names are harmless; an env's own labels are checked by the env
        import warnings

        def some(names: list[str]) -> str:
            return ", ".join(names[:8]) + (f", ... ({len(names)} in all)" if len(names) > 8 else "")

        text = f"task propositions the labeller never gave in {self.step:,} steps: {', '.join(missing)}"
        text += (f"; names it gave that no task uses: {some(unused)} (a typo?)" if unused else
                 f" (it gave {some(sorted(self.stepper.produced)) or 'no names'}; a name it does not produce?)")
        warnings.warn(text, UnusedNamesWarning, stacklevel=4)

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
        # the evaluation of this step if the curve has it (on a stochastic env a second one would differ)
        final = self._last_eval[1] if self._last_eval is not None and self._last_eval[0] == self.step else \
            self.greedy_rollouts()
        if columns[0][-1] != self.step:
            for column, value in zip(columns, (self.step, final.success, final.returns, final.normalised, final.lengths)):
                column.append(value)
        steps, success, returns, normalised, lengths = columns
        curves = LearningCurves(
            steps=np.array(steps, dtype=np.int64),
            success=np.array(success, dtype=np.float64),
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
            final_success=tuple(bool(x >= 0.5) for x in final.success),
            final_success_rate=tuple(float(x) for x in final.success),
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


#: ``ROUTES`` lived here (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)
