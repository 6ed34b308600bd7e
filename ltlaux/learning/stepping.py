"""The step route: learn on any Gymnasium env through its own ``reset`` and ``step``.

The env needs ``Discrete`` actions; its observations are discrete (a ``Discrete`` space:
the observation is the cell index) or hashable (mapped to cell indices as they are first
seen; the Q tables grow). Dynamics may be stochastic. A labeller (``(obs, info) ->
frozenset``, :mod:`ltlaux.envs.labelling`) gives each step's letter.

At every real transition ``(s, a, s')`` every state of the policy bank is updated, in
compiled code (:func:`ltlaux.learning.kernel.observe_packed`, one call per step); only the env's
``step`` and the labeller run in Python. Letters are the labeller's sets projected onto
the tasks' propositions. When the tasks have at most :data:`MAX_PRECOMPUTED` propositions
the bank is built over *every* subset of them, so the run updates exactly the states an
array run would (given the same dynamics and the same random stream, a step run and an
array run of HomeGrid learn the same Q values); with more propositions (or automata that do
not name theirs) the bank grows a letter column when a new letter is first seen, and bank
states that only the new letter reaches start then, at ``q_init``.

An episode ends when the behaviour's task is over, when the env terminates (nothing
bootstraps past it) or truncates (its ``TimeLimit``: the update still bootstraps), or
after ``config.horizon`` steps. Greedy evaluation rolls every task out on a deep copy of
the env (one episode per task: on a stochastic env it is one sample; use
:func:`ltlaux.evaluate` for a success rate). Optima are unknown on this route.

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
from collections.abc import Hashable
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError
from ltlaux.envs.labelling import as_letter, info_labeller, resolve_labeller
from ltlaux.learning import kernel
from ltlaux.learning.evaluation import Evaluation, Optimum
from ltlaux.learning.product import PolicyBank, build_bank
from ltlaux.learning.tasks import task_propositions

__all__ = ["MAX_PRECOMPUTED", "ObservationIndex", "StepSource"]

#: Up to this many task propositions the bank is built over every subset of them at once.
MAX_PRECOMPUTED = 8

_INITIAL_CAPACITY = 64


class ObservationIndex:
    """Observations to cell indices: ``obs - start`` of a ``Discrete`` space, else first seen.

    >>> index = ObservationIndex(offset=None)
    >>> index.add((0, 1)), index.add((2, 2)), index.add((0, 1)), index.get((5, 5)), len(index)
    (0, 1, 0, None, 2)
    >>> ObservationIndex(offset=0).get(7)
    7
    """

    def __init__(self, offset: int | None, size: int | None = None) -> None:
        self.offset = offset
        self.size = size
        self.table: dict[Hashable, int] = {}

    def get(self, obs: Any) -> int | None:
        """The index of ``obs``, or ``None`` if it was never seen."""
        if self.offset is not None:
            return int(obs) - self.offset
        return self.table.get(_hashable(obs))

    def add(self, obs: Any) -> int:
        """The index of ``obs``, giving it the next free one if it is new."""
        if self.offset is not None:
            return int(obs) - self.offset
        key = _hashable(obs)
        index = self.table.get(key)
        if index is None:
            index = self.table[key] = len(self.table)
        return index

    def __len__(self) -> int:
        return int(self.size) if self.offset is not None else len(self.table)


def _hashable(obs: Any) -> Hashable:
    if isinstance(obs, np.ndarray):
        return (obs.shape, obs.tobytes())
    if isinstance(obs, dict):
        return tuple(sorted((k, _hashable(v)) for k, v in obs.items()))
    try:
        hash(obs)
    except TypeError:
        raise ConfigError(f"expected a hashable or array observation, got {type(obs).__name__}") from None
    return obs


class StepSource:
    """An env driven through ``step``: observation and letter indices, the loop, evaluation.

    :class:`~ltlaux.learning.Trainer` opens one for an env without exact arrays (or with
    a labeller, or ``route="step"``):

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
        self.columns: dict[frozenset[str], int] = {l: i for i, l in enumerate(self.letters)}
        self.cache: dict[Any, int] = {}
        self.trainer: Any = None
        self.eval_env: Any = None
        obs, info = env.reset(seed=seed)
        self.start_had_propositions = "propositions" in info
        self.hashable_info = isinstance(info.get("propositions"), (tuple, frozenset, str, type(None)))
        self.start = self.cells.add(obs)
        self.start_letter = self.letter(obs, info)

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

    def attach(self, dfas: list[Any], bank: PolicyBank, q_init: float) -> None:
        """Remember the automata and ``q_init`` (to grow the bank) and the bank's tasks."""
        self.dfas = dfas
        self.tasks = bank.tasks
        self.q_init = float(q_init)

    def optimum(self, bank: PolicyBank) -> Optimum:
        """Unknown on this route: ``-1`` steps and value 0 (normalised returns are ``nan``)."""
        n = len(bank.task_start)
        return Optimum(steps=np.full(n, -1, dtype=np.int64), value=np.zeros(n, dtype=np.float64))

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
        """Observations to the rows of the Q tables (for policies)."""
        return self.cells

    # -- checkpoints (what they keep: ltlaux.learning.step_checkpoint) ----------------------

    def resume_episode(self, tr: Any) -> None:
        """After :func:`~ltlaux.learning.step_checkpoint.restore_source`: the interrupted episode ends there and a
        new one starts at the reset."""
        state = tr.state
        tr.visits_last[:] = tr.visits_current
        tr.visits_current[:] = 0
        state[kernel.S_EPISODE] += 1
        state[kernel.S_EP_STEP] = 0
        episode = int(state[kernel.S_EPISODE])
        state[kernel.S_UB] = tr.bank.task_start[tr.episode_tasks[episode % len(tr.episode_tasks)]]
        state[kernel.S_CELL] = self.start
        tr.visits[self.start] += 1
        tr.visits_current[self.start] += 1

    # -- letters and cells ------------------------------------------------------------------

    def letter(self, obs: Any, info: Any) -> int:
        """The column of the letter the labeller gives for ``(obs, info)``."""
        raw = self.labeller(obs, info)
        column = self.cache.get(raw)
        if column is None:
            column = self._column(raw, raw)
        return column

    def _column(self, raw: Any, key: Any) -> int:
        letter = frozenset(raw)
        projected = letter if self.props is None else letter & self.props
        column = self.columns.get(projected)
        if column is None:
            column = len(self.letters)
            self.letters.append(projected)
            self.columns[projected] = column
            if self.trainer is not None:
                self._grow_letters()
        try:
            self.cache[key] = column
        except TypeError:
            raise ConfigError(f"expected a labeller returning a frozenset of propositions, got {type(raw).__name__}") from None
        return column

    def _grow_letters(self) -> None:
        tr = self.trainer
        old = tr.bank
        new = build_bank(self.dfas, list(self.tasks), self.letters, start_letter=self.start_letter,
                         num_cells=old.num_cells, num_actions=old.num_actions, q_init=self.q_init)
        for u, key in enumerate(old.keys):
            new.q_cells[:, new.state_of(key), :] = old.q_cells[:, u, :]
        ub = int(tr.state[kernel.S_UB])
        tr.state[kernel.S_UB] = _remap(ub, old, new)
        tr.bank = new
        tr.refresh()

    def cell(self, obs: Any) -> int:
        """The cell index of ``obs`` (a new one if it was never seen; the tables grow)."""
        index = self.cells.add(obs)
        if index >= self.num_cells and self.trainer is not None:
            self._grow_cells(index + 1)
        return index

    def _grow_cells(self, needed: int) -> None:
        tr = self.trainer
        size = max(needed, 2 * self.num_cells)
        extra = size - self.num_cells
        bank = tr.bank
        pad = np.full((extra, bank.num_states, bank.num_actions), self.q_init, dtype=np.float64)
        bank.q_cells = np.ascontiguousarray(np.concatenate([bank.q_cells, pad]))
        for name in ("visits", "visits_first", "visits_current", "visits_last"):
            setattr(tr, name, np.concatenate([getattr(tr, name), np.zeros(extra, dtype=np.int64)]))
        self.num_cells = size

    # -- the loop ---------------------------------------------------------------------------

    def run(self, tr: Any, uniforms: np.ndarray) -> None:
        """Take ``len(uniforms)`` real steps with counterfactual updates of every bank state."""
        self.trainer = tr
        cfg = tr.config
        alpha, gamma, epsilon = float(cfg.alpha), float(cfg.gamma), float(cfg.epsilon)
        horizon = int(cfg.horizon)
        rnd = bool(tr.behaviour.random_actions)
        env_step, labeller, cache = self.env.step, self.labeller, self.cache
        fast = labeller is info_labeller and self.hashable_info   # key the letter cache by info["propositions"]
        offset = self.cells.offset
        u0, u1 = uniforms[:, 0].tolist(), uniforms[:, 1].tolist()
        observe, choose = kernel.observe_packed, kernel.choose
        n = len(u0)
        q, ib, fb = self._pack(tr, alpha, gamma, epsilon, rnd)
        state = tr.state
        ep_step = int(state[kernel.S_EP_STEP])
        trail: list[int] = []                     # cells entered in this episode, counted in bulk
        s = int(state[kernel.S_CELL])
        a = ib[kernel.IB_ACTION] = choose(q, s, int(state[kernel.S_UB]), rnd, epsilon, u0[0], u1[0])
        for i in range(n):
            obs, _, terminated, truncated, info = env_step(a)
            raw = info.get("propositions") if fast else labeller(obs, info)
            l = cache.get(raw)
            if l is None:
                before = tr.bank
                l = self._column(as_letter(raw) if fast else raw, raw)
                if tr.bank is not before:
                    q, ib, fb = self._pack(tr, alpha, gamma, epsilon, rnd)
                    state = tr.state
            if offset is not None:
                s2 = int(obs) - offset
            else:
                s2 = self.cell(obs)
                q = tr.bank.q_cells
            ep_step += 1
            ended = terminated or truncated or ep_step >= horizon
            if not ended and i + 1 < n:
                a = observe(q, ib, fb, s2, l, 3 if terminated else 2, u0[i + 1], u1[i + 1])
            else:
                a = observe(q, ib, fb, s2, l, 1 if terminated else 0, 0.0, 0.0)
            trail.append(s2)
            if a == -1 or ended:
                self._count(tr, trail)
                trail = []
                s = self._new_episode(tr, a == -1)
                ep_step = 0
                q = tr.bank.q_cells
                if i + 1 < n:
                    a = ib[kernel.IB_ACTION] = choose(q, s, int(state[kernel.S_UB]), rnd, epsilon, u0[i + 1], u1[i + 1])
        self._count(tr, trail)
        tr.state = state.copy()                   # detach from the packed block

    def _pack(self, tr: Any, alpha: float, gamma: float, epsilon: float, rnd: bool) -> tuple[Any, Any, Any]:
        ib, fb = kernel.pack(tr.state, tr.delta_t, tr.rew_t, alpha, gamma, epsilon, rnd)
        tr.state = ib[:kernel.STATE_SIZE]         # the trainer reads its counters through this view
        return tr.bank.q_cells, ib, fb

    def _count(self, tr: Any, trail: list[int]) -> None:
        if not trail:
            return
        counts = np.bincount(np.asarray(trail, dtype=np.int64), minlength=len(tr.visits))
        tr.visits += counts
        tr.visits_current += counts
        if int(tr.state[kernel.S_EPISODE]) == 0:
            tr.visits_first += counts

    def _new_episode(self, tr: Any, task_over: bool) -> int:
        state = tr.state
        if task_over and int(state[kernel.S_UB]) == tr.bank.accept_id:
            state[kernel.S_ACCEPTED] += 1
        tr.visits_last[:] = tr.visits_current
        tr.visits_current[:] = 0
        state[kernel.S_EPISODE] += 1
        state[kernel.S_EP_STEP] = 0
        obs, info = self.env.reset()
        s = self.cell(obs)
        letter = self.letter(obs, info)
        if letter != self.start_letter:
            raise ConfigError(
                f"expected every reset to start with the label {sorted(self.letters[self.start_letter])}, "
                f"got {sorted(self.letters[letter])} (episode {int(state[kernel.S_EPISODE])})"
            )
        episode = int(state[kernel.S_EPISODE])
        state[kernel.S_UB] = tr.bank.task_start[tr.episode_tasks[episode % len(tr.episode_tasks)]]
        state[kernel.S_CELL] = s
        tr.visits[s] += 1
        tr.visits_current[s] += 1
        return s

    # -- evaluation -------------------------------------------------------------------------

    def evaluate(self, tr: Any) -> Evaluation:
        """One greedy episode per task on a deep copy of the env (ties: lowest action)."""
        num_tasks = len(tr.bank.task_start)
        success = np.zeros(num_tasks, dtype=bool)
        returns = np.zeros(num_tasks, dtype=np.float64)
        lengths = np.zeros(num_tasks, dtype=np.int64)
        if self.eval_env is None:
            try:
                self.eval_env = copy.deepcopy(self.env)
            except Exception as exc:  # noqa: BLE001 - any env may refuse a copy; reported, never silent
                warnings.warn(f"cannot copy the env for greedy evaluation ({type(exc).__name__}: {exc}); the learning "
                              "curves record no success (use ltlaux.evaluate on a fresh env)", UserWarning, stacklevel=2)
                self.eval_env = False
            else:
                self.eval_env.reset(seed=self.seed + 1)
        if self.eval_env is False:
            return Evaluation(success=success, returns=np.full(num_tasks, np.nan), normalised=np.full(num_tasks, np.nan),
                              lengths=lengths)
        self.trainer = tr
        horizon, gamma = int(tr.config.horizon), float(tr.config.gamma)
        for t in range(num_tasks):
            success[t], returns[t], lengths[t] = self._rollout(tr, t, horizon, gamma)
        return Evaluation(success=success, returns=returns, normalised=np.full(num_tasks, np.nan), lengths=lengths)

    def _rollout(self, tr: Any, task: int, horizon: int, gamma: float) -> tuple[bool, float, int]:
        u = int(tr.bank.task_start[task])
        n = tr.bank.num_states
        if u >= n:
            return u == n, 0.0, 0
        obs, _ = self.eval_env.reset()
        total = 0.0
        for k in range(1, horizon + 1):
            s = self.cells.get(obs)
            row = tr.bank.q_cells[s, u] if s is not None and s < tr.bank.num_cells else None
            a = 0 if row is None else int(np.argmax(row))
            obs, _, terminated, truncated, info = self.eval_env.step(a)
            bank = tr.bank
            l = self.letter(obs, info)
            if tr.bank is not bank:                 # a new letter grew the bank
                u = _remap(u, bank, tr.bank)
            n = tr.bank.num_states
            total += gamma ** (k - 1) * float(tr.bank.reward[u, l])
            u = int(tr.bank.delta[u, l])
            if u >= n:
                return u == n, total, k
            if terminated or truncated:
                return False, total, k
        return False, total, horizon


def _remap(ub: int, old: PolicyBank, new: PolicyBank) -> int:
    if ub == old.accept_id:
        return new.accept_id
    if ub == old.dead_id:
        return new.dead_id
    return int(new.state_of(old.keys[ub]))
