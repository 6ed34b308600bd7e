"""What an environment allows: its states, their letters, which transitions exist and which end an episode.

A :class:`TransitionGraph` is what the generation of auxiliary tasks checks candidates
against (:mod:`ltlaux.generation.feasibility`): a task no path of the graph can satisfy
is not worth learning. It comes from the env's exact dynamics where the env exposes them
(:func:`exact_graph`: homegrid's ``World`` arrays, HomeGrid, Office and Craft; Gymnasium's
toy-text transition table ``P``, FrozenLake, CliffWalking, Taxi), or from an exploration
(:func:`ltlaux.generation.feasibility.explored_graph`).

>>> from ltlaux.envs.examples import line_world
>>> g = exact_graph(line_world(3))
>>> g.num_states, g.starts, g.letters[2], g.successors(1), g.source
(3, (0,), frozenset({'goal'}), [(0, False), (1, False), (2, False)], 'arrays')
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux.envs.labelling import as_letter, label_step, resolve_labeller

__all__ = ["TransitionGraph", "exact_graph", "known_deterministic"]

#: Wrappers that leave the dynamics alone (Gymnasium's own of ``make``, and episode statistics).
_PASSIVE_WRAPPERS = frozenset({"TimeLimit", "OrderEnforcing", "PassiveEnvChecker", "RecordEpisodeStatistics"})


def known_deterministic(env: Any) -> bool:
    """Whether ``env``'s episodes are known to be the same for the same actions: one start and
    one outcome per action, read from its exact dynamics (homegrid's ``World`` arrays, a
    toy-text ``P`` with ``initial_state_distrib``), under no wrapper that may change them.
    ``False`` means stochastic *or unknown*; the greedy evaluation then averages rollouts.

    >>> import gymnasium
    >>> from ltlaux.envs.examples import line_world
    >>> known_deterministic(line_world(3)), known_deterministic(gymnasium.make("FrozenLake-v1", is_slippery=False))
    (True, True)
    >>> known_deterministic(gymnasium.make("FrozenLake-v1")), known_deterministic(gymnasium.make("Taxi-v4"))
    (False, False)
    """
    layer = env
    while layer is not getattr(layer, "unwrapped", layer) and hasattr(layer, "env"):
        if type(layer).__name__ not in _PASSIVE_WRAPPERS:
            return False
        layer = layer.env
    base = getattr(env, "unwrapped", env)
    world = getattr(base, "world", base)
    if hasattr(world, "next_cell") and hasattr(world, "start"):
        return True
    table, starts = getattr(base, "P", None), getattr(base, "initial_state_distrib", None)
    if not isinstance(table, dict) or not table or starts is None:
        return False
    if int(np.count_nonzero(np.asarray(starts))) != 1:
        return False
    return all(len(outcomes) == 1 or float(outcomes[0][0]) == 1.0
               for actions in table.values() for outcomes in actions.values())


@dataclass(frozen=True)
class TransitionGraph:
    """States ``0..S-1``, each with its letter; edges ``s -> s'`` (any action), each marked
    when it ends the episode; the states episodes start in.

    - ``letters``: the letter of each state (``frozenset`` of propositions);
    - ``ptr``, ``succ``, ``ends``: CSR edges, ``succ[ptr[s]:ptr[s + 1]]`` the successors of
      ``s`` and ``ends`` whether entering them there ends the episode (the env terminates);
    - ``starts``: the states a reset can give;
    - ``exact``: the env's own dynamics (``True``) or what an exploration saw;
    - ``source``: ``"arrays"``, ``"P"`` or ``"exploration"``;
    - ``states``: the env state (cell, ``P``'s state, observation) of each node, when known.

    An edge exists when some action leads there with positive probability: the graph says
    what *some* path can do, so a slippery FrozenLake has the same graph as the deterministic
    one (a slip lands where another action goes).

    >>> g = TransitionGraph.from_edges([frozenset(), frozenset({"goal"})], [(0, 1, True), (0, 0, False)], [0])
    >>> g.successors(0), g.terminal_propositions
    ([(0, False), (1, True)], frozenset({'goal'}))
    """

    letters: tuple[frozenset[str], ...]
    ptr: np.ndarray
    succ: np.ndarray
    ends: np.ndarray
    starts: tuple[int, ...]
    exact: bool = True
    source: str = "arrays"
    states: tuple[Any, ...] = ()

    @classmethod
    def from_edges(cls, letters: Sequence[frozenset[str]], edges: Sequence[tuple[int, int, bool]],
                   starts: Sequence[int], *, exact: bool = True, source: str = "arrays",
                   states: Sequence[Any] = ()) -> TransitionGraph:
        """A graph from ``(s, s', ends)`` triples (duplicates merged; an edge that both can
        and cannot end is kept twice).

        >>> TransitionGraph.from_edges([frozenset()] * 2, [(1, 0, False), (1, 0, False)], [1]).successors(1)
        [(0, False)]
        """
        unique = sorted({(int(s), int(t), bool(e)) for s, t, e in edges})
        n = len(letters)
        counts = np.zeros(n + 1, dtype=np.int64)
        for s, _, _ in unique:
            counts[s + 1] += 1
        ptr = np.cumsum(counts)
        succ = np.array([t for _, t, _ in unique], dtype=np.int64)
        ends = np.array([e for _, _, e in unique], dtype=bool)
        return cls(tuple(frozenset(x) for x in letters), ptr, succ, ends, tuple(sorted({int(s) for s in starts})),
                   exact, source, tuple(states))

    @property
    def num_states(self) -> int:
        """``S``, the number of states."""
        return len(self.letters)

    def successors(self, s: int) -> list[tuple[int, bool]]:
        """``(s', ends)`` of every edge out of ``s``."""
        lo, hi = int(self.ptr[s]), int(self.ptr[s + 1])
        return [(int(t), bool(e)) for t, e in zip(self.succ[lo:hi], self.ends[lo:hi])]

    @property
    def terminal_propositions(self) -> frozenset[str]:
        """Propositions seen only on entering a state where the episode ends (FrozenLake's
        holes and goal): a task can only end on them."""
        ending: set[str] = set()
        elsewhere: set[str] = set()
        for s in self.starts:
            elsewhere |= self.letters[s]
        for t, e in zip(self.succ.tolist(), self.ends.tolist()):
            (ending if e else elsewhere).update(self.letters[t])
        return frozenset(ending - elsewhere)


def exact_graph(env: Any, labeller: Any = None) -> TransitionGraph | None:
    """The env's exact transition graph, or ``None`` when it exposes no dynamics.

    From homegrid-style arrays (the env itself, or ``env.unwrapped.world``: ``next_cell``,
    ``label_id``, ``letters``, ``start``; never terminal) or from Gymnasium's toy-text table
    ``env.unwrapped.P`` (``P[s][a] = [(probability, s', reward, terminated), ...]``, edges of
    positive probability, letters from ``labeller`` with ``info = {}`` and the step's reward and
    termination, starts the support of ``initial_state_distrib``; the nodes are the states
    reachable from a start, one per letter a state is entered with).

    >>> from ltlaux.envs.labelling import frozen_lake_labeller
    >>> from ltlaux.envs.loading import make_env
    >>> g = exact_graph(make_env("FrozenLake-v1"), frozen_lake_labeller)
    >>> g.source, g.num_states, g.starts, sorted(g.terminal_propositions)      # the states reachable from the start
    ('P', 16, (0,), ['goal', 'hole'])
    >>> exact_graph(object()) is None
    True
    """
    base = getattr(env, "unwrapped", env)
    world = env if hasattr(env, "next_cell") else getattr(base, "world", None)
    if world is not None and all(hasattr(world, k) for k in ("next_cell", "label_id", "letters", "start")):
        if labeller is not None:
            return None                              # the world's own labels are not the labeller's
        next_cell = np.asarray(world.next_cell)
        label_id = np.asarray(world.label_id)
        letters = [frozenset(world.letters[int(i)]) for i in label_id]
        edges = [(s, int(t), False) for s in range(next_cell.shape[0]) for t in next_cell[s]]
        return TransitionGraph.from_edges(letters, edges, [int(world.start)], source="arrays",
                                          states=range(next_cell.shape[0]))
    table = getattr(base, "P", None)
    if not isinstance(table, dict) or not table:
        return None
    label = resolve_labeller(labeller)
    if sorted(table) != list(range(len(table))):
        return None
    # a node is (state, letter on arrival): a labeller that reads the step's outcome (a fall,
    # a penalty) can give one state several letters
    nodes: dict[tuple[int, frozenset[str]], int] = {}
    letters: list[frozenset[str]] = []

    def node(s: int, letter: frozenset[str]) -> int:
        key = (s, letter)
        if key not in nodes:
            nodes[key] = len(letters)
            letters.append(letter)
            frontier.append(key)
        return nodes[key]

    frontier: list[tuple[int, frozenset[str]]] = []
    initial = np.asarray(getattr(base, "initial_state_distrib", []), dtype=float)
    first = np.flatnonzero(initial > 0).tolist() if initial.size else [int(env.reset(seed=0)[0])]
    starts = [node(int(s), as_letter(label_step(label, int(s), {}))) for s in first]
    edges = []
    while frontier:
        s, letter = frontier.pop()
        here = nodes[(s, letter)]
        for outcomes in table[s].values():
            for prob, t, reward, terminated in outcomes:
                if prob > 0:
                    arrival = as_letter(label_step(label, int(t), {}, float(reward), bool(terminated)))
                    edges.append((here, node(int(t), arrival), bool(terminated)))
    return TransitionGraph.from_edges(letters, edges, starts, source="P", states=[s for s, _ in nodes])
