"""Object similarity from the agent's own exploration (the ``experience`` context).

No zone labels, no zone grid, no descriptions and no map: the agent explores the
environment through its ``step`` for a fixed budget of steps, records the transitions it
saw and the propositions it observed, and from those alone estimates how soon it gets
from one object to another.

1. :func:`explore` runs a *systematic* exploration: in every state, an action not yet
   tried there is taken (chosen by the seeded generator); when every action of the current
   state has been tried, the agent walks, along transitions it has seen, to the nearest
   state that still has an untried action; once its model is complete it walks at
   random. Episodes restart at the environment's reset after ``horizon`` steps or when
   the environment ends them. Every step counts against the budget.
2. :func:`successor_features` builds the empirical model ``P`` of a uniformly random
   walk over the seen transitions (untried actions are left out) and its successor
   representation ``M = sum_t gamma^t P^t`` (Dayan 1993). An object's feature vector is
   the mean row ``(M - I)[s]`` over the states ``s`` in which the agent observed that
   object: where a random walk from the object spends its time. Two objects in one room
   behind a door share that mass; objects in different rooms do not, since doors are
   bottlenecks of the walk. The rows are unit-normalised, so the cosine of two vectors is
   the context's similarity. An object the exploration never saw gets its own unit
   vector (similarity 0 to every other object).

>>> import homegrid
>>> env = homegrid.make()
>>> exp = explore(env, steps=3_000, seed=0)
>>> exp.steps, exp.num_states > 100, "fridge" in exp.seen_propositions
(3000, True, True)
>>> feats = successor_features(exp, ["fridge", "stove", "bathtub"])
>>> sim = feats @ feats.T
>>> bool(sim[0, 1] > 0.5 > sim[0, 2])            # fridge ~ stove (kitchen), not ~ bathtub
True
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux.envs.labelling import (
    Labeller,
    as_letter,
    call_labeller,
    check_letter,
    info_labeller,
    resolve_labeller,
    takes_step_context,
)
from ltlaux.errors import ConfigError, EnvError

__all__ = ["DEFAULT_EXPLORE_STEPS", "DEFAULT_SR_GAMMA", "Experience", "explore", "successor_features"]

DEFAULT_EXPLORE_STEPS = 10_000
"""Default exploration budget (environment steps) of the experience context."""

DEFAULT_SR_GAMMA = 0.99
"""Default discount of the successor representation (an effective horizon of 100 steps)."""


@dataclass(frozen=True)
class Experience:
    """What one exploration saw: transitions between observed states and their labels.

    States are numbered in order of first observation. ``counts[(s, a)]`` maps each
    successor ``s'`` to how often ``a`` in ``s`` led there; ``labels[s]`` is the set of
    propositions observed in ``s``.

    >>> import homegrid
    >>> exp = explore(homegrid.make(), steps=100, seed=0)
    >>> exp.steps, exp.episodes, exp.states_of("no_such_object")
    (100, 1, [])
    """

    num_actions: int
    observations: tuple[Hashable, ...]
    labels: tuple[frozenset[str], ...]
    counts: dict[tuple[int, int], dict[int, int]]
    steps: int
    episodes: int
    #: transitions ``(s, a, s')`` on which the environment terminated the episode
    ends: frozenset[tuple[int, int, int]] = frozenset()
    #: the states the environment's resets started in
    starts: tuple[int, ...] = ()

    @property
    def num_states(self) -> int:
        """Number of distinct observations seen."""
        return len(self.observations)

    @property
    def seen_propositions(self) -> frozenset[str]:
        """Every proposition observed at least once."""
        return frozenset().union(*self.labels) if self.labels else frozenset()

    def states_of(self, proposition: str) -> list[int]:
        """The states in which ``proposition`` was observed."""
        return [s for s, lab in enumerate(self.labels) if proposition in lab]

    def tried(self) -> int:
        """Number of distinct (state, action) pairs tried."""
        return len(self.counts)

    @property
    def terminal_propositions(self) -> frozenset[str]:
        """Propositions observed only on arriving where the environment ended the episode
        (FrozenLake's holes and goal): a task can only end on them.

        >>> from ltlaux.envs.labelling import frozen_lake_labeller
        >>> from ltlaux.envs.loading import make_env
        >>> sorted(explore(make_env("FrozenLake-v1"), 2_000, labeller=frozen_lake_labeller).terminal_propositions)
        ['goal', 'hole']
        """
        ending = {s2 for (_, _, s2) in self.ends}
        seen_elsewhere: set[str] = set()
        for s in self.starts:
            seen_elsewhere |= self.labels[s]
        for (s, a), succ in self.counts.items():
            for s2 in succ:
                if (s, a, s2) not in self.ends:
                    seen_elsewhere |= self.labels[s2]
        at_end = frozenset().union(*(self.labels[s] for s in ending)) if ending else frozenset()
        return frozenset(p for p in at_end if p not in seen_elsewhere)


class _Stepper:
    """One interface over a Gymnasium env (``reset``/``step``) and a homegrid ``World`` (arrays)."""

    def __init__(self, env: Any, labeller: Labeller | None, seed: int) -> None:
        self.world = None
        if hasattr(env, "next_cell") and hasattr(env, "label_id") and hasattr(env, "start"):
            self.world = env
            self.num_actions = int(np.asarray(env.next_cell).shape[1])
        elif hasattr(env, "reset") and hasattr(env, "step"):
            space = getattr(env, "action_space", None)
            n = getattr(space, "n", None)
            if n is None:
                raise ConfigError(
                    f"expected an environment with a Discrete action space for exploration, got {space!r}"
                )
            self.env = env
            self.num_actions = int(n)
        else:
            raise ConfigError(
                f"expected a Gymnasium environment or a homegrid World to explore, got {type(env).__name__}"
            )
        self.labeller = resolve_labeller(labeller)
        self.four = takes_step_context(self.labeller)
        self.seed = seed
        self._resets = 0

    def reset(self) -> tuple[Hashable, frozenset[str]]:
        if self.world is not None:
            self.cell = int(self.world.start)
            return self.cell, self.world.letters[int(self.world.label_id[self.cell])]
        try:
            obs, info = self.env.reset(seed=self.seed if self._resets == 0 else None)
        except Exception as exc:  # noqa: BLE001 - the env's own error, in one line
            raise EnvError(f"the env's reset raised {type(exc).__name__}: {exc} (exploring)") from exc
        self._resets += 1
        return _hashable(obs), self._letter(call_labeller(self.labeller, self.four, obs, info), obs)

    def _letter(self, raw: Any, obs: Any) -> frozenset[str]:
        return as_letter(raw) if self.labeller is info_labeller else check_letter(raw, self.labeller, obs)

    def step(self, action: int) -> tuple[Hashable, frozenset[str], bool, bool]:
        """``(observation key, letter, terminated, truncated)`` after ``action``."""
        if self.world is not None:
            self.cell = int(self.world.next_cell[self.cell, action])
            return self.cell, self.world.letters[int(self.world.label_id[self.cell])], False, False
        try:
            obs, reward, terminated, truncated, info = self.env.step(action)
        except Exception as exc:  # noqa: BLE001 - the env's own error, in one line
            raise EnvError(f"the env's step raised {type(exc).__name__}: {exc} (action {action}, exploring)") from exc
        letter = call_labeller(self.labeller, self.four, obs, info, reward, terminated)
        return _hashable(obs), self._letter(letter, obs), bool(terminated), bool(truncated)


def _hashable(obs: Any) -> Hashable:
    if isinstance(obs, np.ndarray):
        return (obs.dtype.str, obs.shape, obs.tobytes())
    if isinstance(obs, (np.integer,)):
        return int(obs)
    if isinstance(obs, dict):                      # Minigrid's {"image": ..., "direction": ..., "mission": ...}
        return tuple(sorted((k, _hashable(v)) for k, v in obs.items()))
    try:
        hash(obs)
    except TypeError:
        raise ConfigError(f"expected hashable or array observations to explore, got {type(obs).__name__}") from None
    return obs


def _path_to_untried(start: int, counts: dict[tuple[int, int], dict[int, int]], untried: list[set[int]],
                     num_actions: int) -> int | None:
    """First action of a shortest known path from ``start`` to a state with an untried action."""
    first: dict[int, int] = {start: -1}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        if untried[s] and s != start:
            return first[s]
        for a in range(num_actions):
            succ = counts.get((s, a))
            if not succ:
                continue
            nxt = max(succ, key=lambda t: (succ[t], -t))  # the most frequent successor
            if nxt not in first:
                first[nxt] = a if s == start else first[s]
                queue.append(nxt)
    return None


def explore(env: Any, steps: int = DEFAULT_EXPLORE_STEPS, *, seed: int = 0, horizon: int | None = 1000,
            labeller: Labeller | None = None) -> Experience:
    """Explore ``env`` systematically for ``steps`` steps (see the module docstring).

    ``env`` is a Gymnasium env with ``Discrete`` actions and hashable (or array)
    observations, labelled by ``labeller`` (default ``info["propositions"]``), or a
    homegrid ``World`` (its arrays stand in for ``step``). ``horizon`` caps an episode
    (``None``: only the environment ends episodes).

    >>> import homegrid
    >>> exp = explore(homegrid.make().unwrapped.world, steps=500, seed=1, horizon=None)
    >>> exp.steps, exp.episodes, exp.tried() <= exp.num_states * 4
    (500, 1, True)
    >>> explore(homegrid.make(), steps=0)
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected an exploration budget of steps >= 1, got 0
    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise ConfigError(f"expected an exploration budget of steps >= 1, got {steps!r}")
    if horizon is not None and (isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer))
                                or horizon < 1):
        raise ConfigError(f"expected an exploration horizon >= 1 or None, got {horizon!r}")
    rng = np.random.default_rng(seed)
    stepper = _Stepper(env, labeller, seed)
    A = stepper.num_actions
    index: dict[tuple[Hashable, frozenset[str]], int] = {}
    observations: list[Hashable] = []
    labels: list[set[str]] = []
    untried: list[set[int]] = []
    counts: dict[tuple[int, int], dict[int, int]] = {}

    def state(obs: Hashable, letter: frozenset[str]) -> int:
        key = (obs, letter)                    # a letter that depends on the step's outcome (a fall) is its own state
        s = index.get(key)
        if s is None:
            s = index[key] = len(observations)
            observations.append(obs)
            labels.append(set())
            untried.append(set(range(A)))
        labels[s].update(letter)
        return s

    s = state(*stepper.reset())
    starts: set[int] = {s}
    ends: set[tuple[int, int, int]] = set()
    parked: set[int] = set()   # entered only where the episode ends: no action can be tried there
    episodes, t = 1, 0
    complete = False
    for _ in range(int(steps)):
        if untried[s]:
            options = sorted(untried[s])
            a = options[int(rng.integers(len(options)))]
        else:
            a = None if complete else _path_to_untried(s, counts, untried, A)
            if a is None:
                complete = not any(untried)
                a = int(rng.integers(A))
        obs, letter, terminated, truncated = stepper.step(a)
        s2 = state(obs, letter)
        untried[s].discard(a)
        succ = counts.setdefault((s, a), {})
        succ[s2] = succ.get(s2, 0) + 1
        if terminated:
            ends.add((s, a, s2))
            if untried[s2] == set(range(A)) and s2 not in starts:
                untried[s2].clear()          # never a target of the search: it would end the episode each time
                parked.add(s2)
        elif s2 in parked:                   # also entered alive: its actions can be tried after all
            parked.discard(s2)
            untried[s2] = set(range(A))
        s, t = s2, t + 1
        if terminated or truncated or (horizon is not None and t >= horizon):
            s = state(*stepper.reset())
            starts.add(s)
            episodes, t = episodes + 1, 0
    return Experience(num_actions=A, observations=tuple(observations), labels=tuple(frozenset(x) for x in labels),
                      counts=counts, steps=int(steps), episodes=episodes, ends=frozenset(ends),
                      starts=tuple(sorted(starts)))


def transition_matrix(exp: Experience):
    """The empirical random-walk model over the seen states (sparse CSR, rows sum to 1).

    Each tried action of a state weighs equally; its successors by their observed
    frequency. A state with no tried action (seen last) stays put.

    >>> import homegrid
    >>> P = transition_matrix(explore(homegrid.make(), steps=200, seed=0))
    >>> bool(np.allclose(P.sum(axis=1), 1.0))
    True
    """
    from scipy import sparse

    n = exp.num_states
    rows, cols, vals = [], [], []
    tried = np.zeros(n, dtype=np.int64)
    for (s, _a) in exp.counts:
        tried[s] += 1
    for (s, _a), succ in exp.counts.items():
        total = sum(succ.values())
        for s2, c in succ.items():
            rows.append(s)
            cols.append(s2)
            vals.append(c / total / tried[s])
    for s in np.flatnonzero(tried == 0):
        rows.append(int(s))
        cols.append(int(s))
        vals.append(1.0)
    return sparse.csr_matrix((vals, (rows, cols)), shape=(n, n))


def successor_features(exp: Experience, propositions: Sequence[str], *, gamma: float = DEFAULT_SR_GAMMA
                       ) -> np.ndarray:
    """Unit feature vectors ``(len(propositions), num_states + len(propositions))`` (see the module docstring).

    The last ``len(propositions)`` columns hold, for a proposition never observed, its
    own unit vector, so it is similar to nothing.

    >>> import homegrid
    >>> exp = explore(homegrid.make(), steps=200, seed=0)
    >>> f = successor_features(exp, ["fridge", "no_such_thing"])
    >>> f.shape[0], float(round(f[1] @ f[1], 6)), float(f[0] @ f[1])
    (2, 1.0, 0.0)
    """
    if not (isinstance(gamma, (int, float)) and 0 < gamma < 1):
        raise ConfigError(f"expected a successor-representation discount 0 < gamma < 1, got {gamma!r}")
    from scipy import sparse
    from scipy.sparse.linalg import splu

    props = list(propositions)
    n = exp.num_states
    out = np.zeros((len(props), n + len(props)), dtype=np.float64)
    seen = [(i, exp.states_of(p)) for i, p in enumerate(props)]
    wanted = sorted({s for _i, states in seen for s in states})
    if wanted:
        P = transition_matrix(exp)
        # rows of M = (I - gamma P)^-1: solve (I - gamma P)^T X = E for the wanted states
        lu = splu(sparse.csc_matrix((sparse.identity(n) - gamma * P).T))
        rhs = np.zeros((n, len(wanted)))
        rhs[wanted, np.arange(len(wanted))] = 1.0
        rows = lu.solve(rhs).T  # (len(wanted), n): row j is M[wanted[j], :]
        rows[np.arange(len(wanted)), wanted] -= 1.0  # M - I: where the walk goes, not where it is
        pos = {s: j for j, s in enumerate(wanted)}
    for i, states in seen:
        if states:
            out[i, :n] = rows[[pos[s] for s in states]].mean(axis=0)
        else:
            out[i, n + i] = 1.0
    norms = np.linalg.norm(out, axis=1, keepdims=True)
    norms[norms == 0] = 1.0
    return out / norms
