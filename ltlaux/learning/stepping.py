"""The step route: learn on any Gymnasium env through its own ``reset`` and ``step``.

The env needs ``Discrete`` actions; its observations are discrete (a ``Discrete`` space:
the observation's row is its index) or hashable (rows given as they are first seen; the
tables grow). Dynamics may be stochastic. A labeller (``(obs, info) -> frozenset``,
:mod:`ltlaux.envs.labelling`) gives each step's letter. Both learners learn here (the deep
learner always does): the loop below runs the env, and the learner's two step hooks
(:mod:`ltlaux.learning.learner`) update and act; for the tabular learner they are one
compiled call per real transition.

Letters are the labeller's sets projected onto the tasks' propositions. When the tasks
have at most :data:`MAX_PRECOMPUTED` propositions the state space is built over *every*
subset of them, so the run updates exactly the states an array run would (given the same
dynamics and the same random stream, a step run and an array run of HomeGrid learn the
same Q values); with more propositions (or automata that do not name theirs) a letter gets
its column when first seen, and states only it reaches are added then (at ``q_init``).

An episode ends when the behaviour's task is over, when the env terminates (nothing
bootstraps past it) or truncates (its ``TimeLimit``: the update still bootstraps), or
after ``config.horizon`` steps. Starts may vary: each episode's tasks start where its own
reset label leaves them (:meth:`~ltlaux.learning.states.TaskStates.start_states`); an
episode whose behaviour task that label already decides takes one random step (every
other task still learns from it) and ends. Greedy evaluation rolls every task out at once, one deep
copy of the env per task (one episode per task: on a stochastic env it is one sample; use
:func:`ltlaux.evaluate` for a success rate). Optima are known only where the env's
dynamics are its exact arrays and its own labels are read (:meth:`StepSource.exact`).

>>> import gymnasium
>>> env = gymnasium.make("FrozenLake-v1", is_slippery=False)
>>> def label(obs, info):
...     return frozenset({"goal"} if obs == 15 else {"hole"} if obs in (5, 7, 11, 12) else ())
>>> from ltlaux.learning import train
>>> run = train(env, "!hole U goal", labeller=label, behaviour="random", steps=20_000, seed=0)
>>> run.route, run.final_success, run.time_limit
('step', (True,), 100)
"""

from __future__ import annotations

import copy
import itertools
import warnings
from typing import Any

import numpy as np

from ltlaux._moved import getattr_for
from ltlaux.envs.labelling import (as_letter, call_labeller, check_letter, info_labeller, resolve_labeller,
                                   takes_step_context)
from ltlaux.errors import ConfigError, EnvError
from ltlaux.learning.counters import S_ACCEPTED, S_CELL, S_EP_STEP, S_EPISODE, S_UB
from ltlaux.learning.evaluation import Evaluation, normalised
from ltlaux.learning.observations import ObservationIndex
from ltlaux.learning.optimum import Optimum
from ltlaux.learning.tasks import task_propositions

__all__ = ["MAX_PRECOMPUTED", "StepSource"]

#: Up to this many task propositions the state space is built over every subset of them at once.
MAX_PRECOMPUTED = 8

_INITIAL_CAPACITY = 64


class StepSource:
    """An env driven through ``step``: observation rows and letter columns, the loop, evaluation.

    :class:`~ltlaux.learning.Trainer` opens one for an env without exact arrays (or with
    a labeller, or ``route="step"``, or the deep learner):

    >>> import homegrid
    >>> from ltlaux.learning import Trainer
    >>> trainer = Trainer.create(homegrid.make(), "F fridge", route="step")
    >>> source = trainer.stepper
    >>> source.num_cells, source.num_actions, source.letters
    (609, 4, [frozenset(), frozenset({'fridge'})])
    """

    def __init__(self, env: Any, labeller: Any, props: tuple[str, ...] | None, seed: int, *,
                 cells: ObservationIndex | None = None, letters: list[frozenset[str]] | None = None,
                 num_cells: int | None = None) -> None:
        from gymnasium import spaces

        action_space = getattr(env, "action_space", None)
        if not isinstance(action_space, spaces.Discrete):
            raise ConfigError(f"expected an env with Discrete actions, got action space {action_space!r}")
        self.env = env
        self.labeller = resolve_labeller(labeller)
        self.four = takes_step_context(self.labeller)          # (obs, info, reward, terminated)
        self.own_labels = self.labeller is info_labeller     # the env's own labels (info["propositions"])
        self.seed = seed
        self.num_actions = int(action_space.n)
        space = getattr(env, "observation_space", None)
        if isinstance(space, spaces.Discrete):
            self.cells = ObservationIndex(offset=int(space.start), size=int(space.n))
            self.num_cells = int(space.n)
        else:
            self.cells = ObservationIndex(offset=None)
            self.num_cells = _INITIAL_CAPACITY
        self.props = None if props is None else frozenset(props)
        if cells is not None:                      # restored from a checkpoint
            self.cells = cells
        if num_cells is not None:
            self.num_cells = int(num_cells)
        if props is not None and len(props) <= MAX_PRECOMPUTED:
            self.precomputed = True
            self.letters = [frozenset(c) for r in range(len(props) + 1) for c in itertools.combinations(props, r)]
        else:
            self.precomputed = False
            self.letters = []
        if letters is not None:
            self.letters = list(letters)
        self.cache: dict[Any, int] = {}
        self.produced: set[str] = set()            # every name the labeller gave, before projection
        self.states: Any = None                    # the trainer's TaskStates, once attached
        self.eval_envs: Any = None
        obs, info = env_call(env.reset, "reset", seed=seed)
        self.start_had_propositions = "propositions" in info
        self.hashable_info = isinstance(info.get("propositions"), (tuple, frozenset, str, type(None)))
        self.obs = obs
        self.start = self.cells.add(obs)
        self.start_letter = self._raw_column(self._checked(call_labeller(self.labeller, self.four, obs, info), obs))

    @classmethod
    def open(cls, env: Any, dfas: list[Any], labeller: Any, *, seed: int) -> StepSource:
        """Reset ``env`` with ``seed`` and read its start observation and letter."""
        props: set[str] | None = set()
        for d in dfas:
            mine = task_propositions(d)
            if mine is None:
                props = None
                break
            props.update(mine)
        return cls(env, labeller, None if props is None else tuple(sorted(props)), seed)

    def attach(self, states: Any) -> None:
        """Use ``states`` (the trainer's :class:`~ltlaux.learning.states.TaskStates`) for letter columns."""
        self.states = states
        self.letters = list(states.letters)

    # -- what is known of the env ------------------------------------------------------------

    def exact(self) -> Any | None:
        """The env's exact arrays when they are what this route sees: the env exposes a
        homegrid-style world through bookkeeping wrappers only, its own labels are read
        (no labeller given) and its observation is the cell index. ``None`` otherwise."""
        from ltlaux.learning.sources import exact_world

        world = exact_world(self.env)
        if world is None or not self.own_labels or self.cells.offset != 0:
            return None
        if self.num_cells != int(np.asarray(world.next_cell).shape[0]):
            return None
        return world

    def optimum(self, states: Any, gamma: float, horizon: int) -> Optimum:
        """The BFS optimum where :meth:`exact` holds, else unknown: ``-1`` steps and value 0
        (normalised returns are then ``nan``)."""
        world = self.exact()
        n = len(states.task_start)
        if world is None:
            return Optimum(steps=np.full(n, -1, dtype=np.int64), value=np.zeros(n, dtype=np.float64))
        from ltlaux.learning.optimum import distances, task_optimum
        from ltlaux.learning.tabular.kernel import extended_delta_t

        cols = np.array([self.column(letter) for letter in world.letters], dtype=np.int32)
        label_cols = cols[np.asarray(world.label_id, dtype=np.int64)]
        dist = distances(extended_delta_t(states.delta), np.asarray(world.next_cell), label_cols)
        return task_optimum(dist, states.task_start, int(world.start), gamma, horizon)

    def without_propositions(self) -> bool:
        """Whether the default labeller ran and the env never set ``info["propositions"]`` (every label empty).

        >>> import gymnasium
        >>> from ltlaux.learning import Trainer
        >>> trainer = Trainer.create(gymnasium.make("FrozenLake-v1"), "F goal", route="step")
        >>> trainer.advance(200); trainer.stepper.without_propositions()     # FrozenLake sets none
        True
        """
        return (self.labeller is info_labeller and not self.start_had_propositions
                and all(key is None or key == frozenset() for key in self.cache))

    def observation_index(self) -> ObservationIndex:
        """Observations to the rows of the tables (for policies)."""
        return self.cells

    # -- letters and rows --------------------------------------------------------------------

    def _project(self, raw: Any) -> frozenset[str]:
        letter = frozenset(raw)
        return letter if self.props is None else letter & self.props

    def _raw_column(self, raw: Any) -> int:
        """The column of a labeller's output before the state space exists (the start letter)."""
        self.produced.update(raw)
        letter = self._project(raw)
        if letter not in self.letters:
            self.letters.append(letter)
        return self.letters.index(letter)

    def column(self, letter: frozenset[str]) -> int:
        """The state space's column of a letter (projected onto the tasks' propositions)."""
        return int(self.states.column(self._project(letter)))

    def _checked(self, raw: Any, obs: Any) -> frozenset[str]:
        """The labeller's output as a letter (``info["propositions"]`` with the default one)."""
        return as_letter(raw) if self.own_labels and not isinstance(raw, frozenset) else \
            check_letter(raw, self.labeller, obs)

    def letter(self, obs: Any, info: Any, reward: float = 0.0, terminated: bool = False) -> int:
        """The column of the letter the labeller gives for ``(obs, info)`` (and the step's outcome)."""
        raw = call_labeller(self.labeller, self.four, obs, info, reward, terminated)
        try:
            column = self.cache.get(raw)
        except TypeError:                 # an unhashable output (a list, a set): its letter is the key
            raw = self._checked(raw, obs)
            column = self.cache.get(raw)
        if column is None:
            column = self._cache_column(self._checked(raw, obs), raw)
        return column

    def _cache_column(self, letter: frozenset[str], key: Any) -> int:
        """The column of a checked ``letter``, remembered under the labeller's raw output ``key``."""
        column = self.column(letter)
        self.letters = list(self.states.letters)
        self.cache[key] = column
        self.produced.update(letter)
        return column

    def unused_names(self, task_names: Any) -> tuple[list[str], list[str]]:
        """``(never produced, never used)``: the tasks' propositions the labeller has not given
        so far, and the names it gave that no task uses (sorted).

        >>> import gymnasium
        >>> from ltlaux.learning import Trainer
        >>> from ltlaux.envs.labelling import frozen_lake_labeller
        >>> from ltlaux.learning import TrainConfig
        >>> trainer = Trainer.create(gymnasium.make("FrozenLake-v1", is_slippery=False), "F(gaol & F hole)",
        ...                          labeller=frozen_lake_labeller, behaviour="random", config=TrainConfig(steps=300))
        >>> import warnings
        >>> with warnings.catch_warnings(record=True) as caught:
        ...     warnings.simplefilter("always")
        ...     trainer.advance(300)
        >>> trainer.stepper.unused_names({"gaol", "hole"})
        (['gaol'], ['goal'])
        >>> print(caught[0].message)
        task propositions the labeller never gave in 300 steps: gaol; names it gave that no task uses: goal (a typo?)
        """
        wanted = set(task_names)
        return sorted(wanted - self.produced), sorted(self.produced - wanted)

    def cell(self, tr: Any, obs: Any) -> int:
        """The row of ``obs`` (a new one if it was never seen; the tables grow)."""
        index = self.cells.add(obs)
        if index >= self.num_cells:
            self._grow_cells(tr, index + 1)
        return index

    def _grow_cells(self, tr: Any, needed: int) -> None:
        size = max(needed, 2 * self.num_cells)
        extra = size - self.num_cells
        tr.learner.grow_rows(size)
        for name in ("visits", "visits_first", "visits_current", "visits_last"):
            setattr(tr, name, np.concatenate([getattr(tr, name), np.zeros(extra, dtype=np.int64)]))
        self.num_cells = size

    # -- the loop ----------------------------------------------------------------------------

    def run(self, tr: Any, uniforms: np.ndarray) -> None:
        """Take ``len(uniforms)`` real steps; the learner updates every automaton state at each."""
        cfg = tr.config
        horizon = int(cfg.horizon)
        env_step, labeller, cache = self.env.step, self.labeller, self.cache
        fast = labeller is info_labeller and self.hashable_info   # key the letter cache by info["propositions"]
        four = self.four
        offset = self.cells.offset
        u0, u1 = uniforms[:, 0].tolist(), uniforms[:, 1].tolist()
        n = len(u0)
        learner = tr.learner
        choose, observe, wants_obs = learner.step_hooks(tr)
        bound = (tr.bank.version, self.num_cells)
        ep_step = int(tr.state[S_EP_STEP])
        trail: list[int] = []                     # rows entered in this episode, counted in bulk
        obs = self.obs
        a = choose(obs, int(tr.state[S_CELL]), int(tr.state[S_UB]), u0[0], u1[0])
        try:
            for i in range(n):
                try:
                    obs, reward, terminated, truncated, info = env_step(a)
                except Exception as exc:  # noqa: BLE001 - the env's own error, in one line
                    raise EnvError(f"the env's step raised {type(exc).__name__}: {exc} (action {a})") from exc
                try:
                    raw = info.get("propositions") if fast else (labeller(obs, info, reward, terminated) if four
                                                                  else labeller(obs, info))
                    l = cache.get(raw)
                except Exception as exc:  # noqa: BLE001 - the labeller's own error, or an unhashable output
                    raw, l = self._recover(exc, obs, info, reward, terminated)
                if l is not None and offset is not None:      # the common case: nothing can grow
                    s2 = int(obs) - offset
                else:
                    if l is None:
                        l = self._cache_column(self._checked(raw, obs), raw)
                    s2 = int(obs) - offset if offset is not None else self.cell(tr, obs)
                    if (tr.bank.version, self.num_cells) != bound:     # the tables grew: bind the hooks again
                        choose, observe, wants_obs = self._rebind(tr)
                        bound = (tr.bank.version, self.num_cells)
                ep_step += 1
                ended = terminated or truncated or ep_step >= horizon
                if not ended and i + 1 < n:
                    a = observe(obs, s2, l, 2, u0[i + 1], u1[i + 1]) if wants_obs else \
                        observe(s2, l, 2, u0[i + 1], u1[i + 1])
                else:
                    flags = 1 if terminated else 0
                    a = observe(obs, s2, l, flags, 0.0, 0.0) if wants_obs else observe(s2, l, flags, 0.0, 0.0)
                trail.append(s2)
                if a == -1 or ended:
                    self._count(tr, trail)
                    trail = []
                    obs, s = self._new_episode(tr, a == -1)
                    ep_step = 0
                    if (tr.bank.version, self.num_cells) != bound:
                        choose, observe, wants_obs = self._rebind(tr)
                        bound = (tr.bank.version, self.num_cells)
                    if i + 1 < n:
                        a = choose(obs, s, int(tr.state[S_UB]), u0[i + 1], u1[i + 1])
        finally:
            self._count(tr, trail)
            self.obs = obs
            learner.release(tr)

    def _recover(self, exc: Exception, obs: Any, info: Any, reward: float, terminated: bool) -> tuple[Any, int | None]:
        """After an exception from the labeller or the letter cache: an unhashable output (a
        list, a set) goes on with its letter as the key; the labeller's own error becomes an
        :class:`EnvError` (:func:`~ltlaux.envs.labelling.call_labeller` names it)."""
        raw = call_labeller(self.labeller, self.four, obs, info, reward, terminated)
        letter = self._checked(raw, obs)
        return letter, self.cache.get(letter)

    def _rebind(self, tr: Any) -> Any:
        """The state space or the rows grew: the learner re-reads its tables and binds its hooks again."""
        tr.learner.grow_states(tr)
        tr.refresh()
        return tr.learner.step_hooks(tr)

    def _count(self, tr: Any, trail: list[int]) -> None:
        if not trail:
            return
        counts = np.bincount(np.asarray(trail, dtype=np.int64), minlength=len(tr.visits))
        tr.visits += counts
        tr.visits_current += counts
        if int(tr.state[S_EPISODE]) == 0:
            tr.visits_first += counts

    def _new_episode(self, tr: Any, task_over: bool) -> tuple[Any, int]:
        state = tr.state
        if task_over and int(state[S_UB]) == tr.bank.accept_id:
            state[S_ACCEPTED] += 1
        tr.visits_last[:] = tr.visits_current
        tr.visits_current[:] = 0
        state[S_EPISODE] += 1
        state[S_EP_STEP] = 0
        obs, info = env_call(self.env.reset, "reset")
        s = self.cell(tr, obs)
        self._start_episode(tr, s, self.letter(obs, info))
        return obs, s

    def starts(self, tr: Any, letter: int | None) -> Any:
        """Every task's automaton state at a reset whose label has column ``letter``: the first
        reset's (``task_start``) for the first label (or ``None``), else that label's (a start
        that varies)."""
        if letter is None or letter == self.start_letter:
            return tr.bank.task_start
        return tr.bank.start_states(tr.bank.letters[letter])

    def _start_episode(self, tr: Any, s: int, letter: int | None = None) -> None:
        """The episode's task starts where the reset label leaves it: the first reset's states
        when the label is the first one, else that label's (a start that varies)."""
        state = tr.state
        episode = int(state[S_EPISODE])
        task = int(tr.episode_tasks[episode % len(tr.episode_tasks)])
        state[S_UB] = self.starts(tr, letter)[task]
        state[S_CELL] = s
        tr.visits[s] += 1
        tr.visits_current[s] += 1

    def resume_episode(self, tr: Any) -> None:
        """After a checkpoint was restored: the interrupted episode ends there and a new one
        starts at the reset this source was opened with."""
        tr.visits_last[:] = tr.visits_current
        tr.visits_current[:] = 0
        tr.state[S_EPISODE] += 1
        tr.state[S_EP_STEP] = 0
        self._start_episode(tr, self.start, self.start_letter)

    # -- evaluation --------------------------------------------------------------------------

    def greedy_rollouts(self, tr: Any) -> Evaluation:
        """``config.eval_episodes`` greedy episodes per task, all tasks at once on deep copies of
        the env (ties: lowest action); success, return and length are their means."""
        rounds = int(tr.config.eval_episodes or 1)
        first = self._greedy_round(tr)
        if rounds == 1:
            return first
        success, returns, lengths = first.success.astype(np.float64), first.returns.copy(), first.lengths.astype(np.float64)
        for _ in range(rounds - 1):
            e = self._greedy_round(tr)
            success += e.success
            returns += e.returns
            lengths += e.lengths
        returns /= rounds
        return Evaluation(success=success / rounds, returns=returns, normalised=normalised(returns, tr.optimum),
                          lengths=np.rint(lengths / rounds).astype(np.int64))

    def _greedy_round(self, tr: Any) -> Evaluation:
        """One greedy episode per task, all tasks at once on deep copies of the env."""
        num_tasks = len(tr.bank.task_start)
        success = np.zeros(num_tasks, dtype=bool)
        returns = np.zeros(num_tasks, dtype=np.float64)
        lengths = np.zeros(num_tasks, dtype=np.int64)
        if self.eval_envs is None:
            try:
                self.eval_envs = [copy.deepcopy(self.env) for _ in range(num_tasks)]
            except Exception as exc:  # noqa: BLE001 - any env may refuse a copy; reported, never silent
                warnings.warn(f"cannot copy the env for greedy evaluation ({type(exc).__name__}: {exc}); the learning "
                              "curves record no success (use ltlaux.evaluate on a fresh env)", UserWarning, stacklevel=2)
                self.eval_envs = False
            else:
                for e in self.eval_envs:
                    e.reset(seed=self.seed + 1)
        if self.eval_envs is False:
            return Evaluation(success=success, returns=np.full(num_tasks, np.nan), normalised=np.full(num_tasks, np.nan),
                              lengths=lengths)
        horizon, gamma = int(tr.config.horizon), float(tr.config.gamma)
        u = np.empty(num_tasks, dtype=np.int64)
        obs: list[Any] = [None] * num_tasks
        for t in range(num_tasks):
            obs[t], info = env_call(self.eval_envs[t].reset, "reset")
            l = self.letter(obs[t], info)
            u[t] = int(self.starts(tr, l)[t])
        states = tr.bank
        success[:] = u == states.accept_id
        active = u < states.num_states
        for k in range(1, horizon + 1):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            rows = np.array([_row(self.cells.get(obs[t])) for t in idx.tolist()], dtype=np.int64)
            actions = tr.learner.greedy([obs[t] for t in idx.tolist()], rows, u[idx])
            for t, act in zip(idx.tolist(), actions.tolist()):
                try:
                    o, r, terminated, truncated, info = self.eval_envs[t].step(int(act))
                except Exception as exc:  # noqa: BLE001 - the env's own error, in one line
                    raise EnvError(f"the env's step raised {type(exc).__name__}: {exc} (action {int(act)}, "
                                   "greedy evaluation)") from exc
                obs[t] = o
                l = self.letter(o, info, r, terminated)
                states = tr.bank
                returns[t] += gamma ** (k - 1) * float(states.reward[u[t], l])
                u[t] = int(states.delta[u[t], l])
                lengths[t] = k
                if u[t] >= states.num_states:
                    active[t] = False
                    success[t] = u[t] == states.accept_id
                elif terminated or truncated:
                    active[t] = False
        return Evaluation(success=success, returns=returns, normalised=normalised(returns, tr.optimum), lengths=lengths)


def env_call(method: Any, name: str, **kwargs: Any) -> Any:
    """``method(**kwargs)`` of the env (``reset``); its exception becomes an :class:`EnvError`."""
    try:
        return method(**kwargs)
    except Exception as exc:  # noqa: BLE001 - the env's own error, in one line
        raise EnvError(f"the env's {name} raised {type(exc).__name__}: {exc}") from exc


def _row(index: int | None) -> int:
    return -1 if index is None else int(index)


#: ``ObservationIndex`` lived here (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)
