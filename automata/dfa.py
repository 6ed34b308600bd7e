"""The DFA of an LTLf formula: a complete, minimal, canonically numbered table with queries.

:func:`~automata.compiler.compile_dfa` builds it. Route: ``spot.from_ltlf`` -> ``spot.translate`` -> a finite automaton (by default our
own reading of which states accept an ``!alive`` continuation; ``route="to_finite"``
uses ``spot.to_finite`` instead, and a differential test checks that both agree), then
a dense table over the ``2**n`` letters of the formula's ``n`` propositions (letter
index bit ``i`` <=> ``propositions[i]`` is true), a subset construction when Spot's
automaton is not deterministic, one rejecting sink for missing transitions, Moore
partition refinement, and a breadth-first renumbering from the initial state (letters
in index order). Two formulas with the same language (and the same
``accepts_empty``) over the same propositions therefore get identical tables.

The state before any letter is :attr:`DFA.initial` (residual = the formula). A state is
accepting iff the trace read so far satisfies the formula, so the initial state is
accepting iff ``accepts_empty(formula)`` (only relevant for formulas such as ``G a``);
:attr:`DFA.num_states` counts every state of the complete DFA, the sink included.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np
import spot

from automata import dfa_export
from automata.construct import dead_states, language_key, reaches_rejecting
from automata.errors import AutomatonLimitError, TraceError
from automata.progression import FALSE, TRUE, letter_set, progress_trace, trace_letters


class DFA:
    """A complete minimal DFA of an LTLf formula, over the letters of its propositions.

    >>> from automata import compile_dfa
    >>> dfa = compile_dfa("F(kitchen_cabinet & F fridge)")
    >>> dfa.num_states, dfa.propositions
    (3, ('fridge', 'kitchen_cabinet'))
    >>> dfa.accepts([set(), {"kitchen_cabinet"}, {"fridge"}])
    True
    >>> q = dfa.step(dfa.initial, {"kitchen_cabinet", "sofa"})
    >>> dfa.residual(q), dfa.is_accepting(dfa.step(q, {"fridge"}))
    (spot.formula("Ffridge"), True)
    """

    __slots__ = (
        "formula", "propositions", "delta", "accepting", "dead", "initial",
        "_index", "_parent", "_parent_letter", "_residuals", "_keys", "_compile",
    )

    def __init__(
        self,
        formula: spot.formula,
        propositions: tuple[str, ...],
        delta: np.ndarray,
        accepting: np.ndarray,
        parent: np.ndarray,
        parent_letter: np.ndarray,
        compile: Callable[[spot.formula], DFA] | None = None,
    ) -> None:
        #: ``compile``: the compiler that built this DFA (``automata.compiler.compile_dfa``),
        #: used by :meth:`residual` to check a simplified residual; without one residuals
        #: are not simplified. (Passed in, so that this module does not import the compiler.)
        self._compile = compile
        self.formula = formula
        self.propositions = propositions
        self.delta = delta
        self.accepting = accepting
        self.dead = dead_states(delta, accepting)
        self.initial = 0
        self._index = {p: i for i, p in enumerate(propositions)}
        self._parent = parent
        self._parent_letter = parent_letter
        self._residuals: dict[int, spot.formula] = {}
        self._keys: dict[int, str] = {}
        for array in (self.delta, self.accepting, self.dead):
            array.setflags(write=False)

    def __reduce__(self) -> tuple:
        return (
            DFA,
            (self.formula, self.propositions, np.array(self.delta), np.array(self.accepting),
             self._parent, self._parent_letter, self._compile),
        )

    # ---- basic queries -----------------------------------------------------------------

    @property
    def num_states(self) -> int:
        """Number of states (the rejecting sink included, when there is one)."""
        return int(self.delta.shape[0])

    @property
    def num_letters(self) -> int:
        """``2 ** len(propositions)``."""
        return int(self.delta.shape[1])

    def letter_index(self, letter: Iterable[str] | str) -> int:
        """Column of a letter in :attr:`delta`; names outside :attr:`propositions` are ignored.

        >>> from automata import compile_dfa
        >>> compile_dfa("a U b").letter_index({"b", "zzz"})
        2
        """
        index = 0
        for name in letter_set(letter):
            bit = self._index.get(name)
            if bit is not None:
                index |= 1 << bit
        return index

    def letter(self, index: int) -> frozenset[str]:
        """The letter (set of true propositions) of a column index.

        >>> from automata import compile_dfa
        >>> sorted(compile_dfa("a U b").letter(3))
        ['a', 'b']
        """
        if not isinstance(index, (int, np.integer)) or isinstance(index, bool) or not 0 <= index < self.num_letters:
            raise TraceError(f"expected a letter index in 0..{self.num_letters - 1}, got {index!r}")
        return frozenset(p for i, p in enumerate(self.propositions) if index >> i & 1)

    def _check_state(self, q: int) -> int:
        if not isinstance(q, (int, np.integer)) or not 0 <= q < self.num_states:
            raise TraceError(f"expected a state in 0..{self.num_states - 1}, got {q!r}")
        return int(q)

    def step(self, q: int, letter: Iterable[str] | str) -> int:
        """The successor of state ``q`` on ``letter`` (an iterable of true propositions).

        >>> from automata import compile_dfa
        >>> dfa = compile_dfa("F a")
        >>> dfa.step(dfa.initial, {"a"}) != dfa.initial
        True
        """
        return int(self.delta[self._check_state(q), self.letter_index(letter)])

    def run(self, trace: Iterable[Iterable[str] | str], q: int | None = None) -> int:
        """The state reached from ``q`` (default: initial) after the whole trace.

        >>> from automata import compile_dfa
        >>> dfa = compile_dfa("F(a & F b)")
        >>> dfa.is_accepting(dfa.run([{"a"}, {"b"}]))
        True
        """
        state = self.initial if q is None else self._check_state(q)
        for letter in trace_letters(trace):
            state = int(self.delta[state, self.letter_index(letter)])
        return state

    def accepts(self, trace: Sequence[Iterable[str] | str]) -> bool:
        """Does the non-empty finite trace satisfy the formula?

        >>> from automata import compile_dfa
        >>> compile_dfa("X[!] a").accepts([set()]), compile_dfa("X a").accepts([set()])
        (False, True)
        """
        if isinstance(trace, (str, bytes)) or not hasattr(trace, "__len__") or len(trace) == 0:
            raise TraceError(f"expected a non-empty sequence of letters, got {trace!r}")
        return bool(self.accepting[self.run(trace)])

    def is_accepting(self, q: int) -> bool:
        """Has the trace that led to ``q`` satisfied the formula?"""
        return bool(self.accepting[self._check_state(q)])

    def accepting_sinks(self) -> tuple[int, ...]:
        """Accepting states that no letter leaves: the task is satisfied whatever comes next.

        >>> from automata import compile_dfa
        >>> compile_dfa("F(a & X[!] b)").accepting_sinks()
        (2,)
        """
        loops = (self.delta == np.arange(self.num_states)[:, None]).all(axis=1)
        return tuple(int(q) for q in np.flatnonzero(self.accepting & loops))

    def nonsink_accepting(self) -> tuple[int, ...]:
        """Accepting states, reachable by a non-empty trace, that some letter leaves.

        The trace read so far satisfies the task *if it ends here*, but a longer one may
        not. Under "the task is over at first acceptance" (docs/semantics.md) whatever a longer
        trace would still have to do from such a state is never asked for. Typical causes:
        a weak ``X`` (true on the last position: ``F(a & X b)`` is accepted as soon as
        ``a`` holds; write ``X[!]`` to require a next position) and ``G`` obligations
        (``F a & G !b`` is accepted after ``a`` and falsified by a later ``b``). Empty for
        co-safe tasks. The initial state counts only if a letter leads back to it (its own
        acceptance is that of the empty trace, which no episode has).

        >>> from automata import compile_dfa
        >>> compile_dfa("F(a & X b)").nonsink_accepting(), compile_dfa("F(a & X[!] b)").nonsink_accepting()
        ((1,), ())
        """
        leavable = reaches_rejecting(self.delta, self.accepting)  # minimal: all but the accept-all sink
        return tuple(int(q) for q in np.flatnonzero(self.accepting & leavable & self._after_a_letter()))

    def _after_a_letter(self) -> np.ndarray:
        """Mask of the states reachable by a non-empty trace."""
        reached = np.zeros(self.num_states, dtype=bool)
        todo = sorted(set(self.delta[self.initial].tolist()))
        reached[todo] = True
        while todo:
            nxt = [t for t in set(self.delta[todo].ravel().tolist()) if not reached[t]]
            reached[nxt] = True
            todo = nxt
        return reached

    def is_dead(self, q: int) -> bool:
        """Is no accepting state reachable from ``q`` (itself included)?

        >>> from automata import compile_dfa
        >>> dfa = compile_dfa("a U b")
        >>> dfa.is_dead(dfa.step(dfa.initial, set()))
        True
        """
        return bool(self.dead[self._check_state(q)])

    def table(self, letters: Sequence[Iterable[str] | str]) -> np.ndarray:
        """Dense transition table ``T[q, j] = step(q, letters[j])``, int32 (num_states, len(letters)).

        >>> from automata import compile_dfa
        >>> compile_dfa("F a").table([set(), {"a"}]).tolist()
        [[0, 1], [1, 1]]
        """
        columns = np.fromiter((self.letter_index(x) for x in trace_letters(letters)), dtype=np.int64)
        return np.ascontiguousarray(self.delta[:, columns], dtype=np.int32)

    # ---- residuals ---------------------------------------------------------------------

    def shortest_trace(self, q: int) -> list[frozenset[str]]:
        """The canonical shortest trace from the initial state to ``q`` (BFS tree).

        >>> from automata import compile_dfa
        >>> [sorted(x) for x in compile_dfa("F(a & F b)").shortest_trace(2)]
        [['a', 'b']]
        """
        state = self._check_state(q)
        path: list[frozenset[str]] = []
        while state != self.initial:
            path.append(self.letter(int(self._parent_letter[state])))
            state = int(self._parent[state])
        return path[::-1]

    def _accepts_all(self, q: int) -> bool:
        return bool(self.accepting[q]) and bool((self.delta[q] == q).all())

    def residual(self, q: int) -> spot.formula:
        """What is left to do in state ``q``: ``progress*(formula, shortest_trace(q))``.

        Accept-all states give ``true``, dead states ``false``; otherwise the progressed
        formula, replaced by Spot's simplification of it when that is verified to have
        the same language (same :meth:`residual_key`).

        >>> from automata import compile_dfa
        >>> dfa = compile_dfa("F(a & F b)")
        >>> [str(dfa.residual(q)) for q in range(dfa.num_states)]
        ['F(a & Fb)', 'Fb', '1']
        """
        state = self._check_state(q)
        cached = self._residuals.get(state)
        if cached is not None:
            return cached
        if self._accepts_all(state):
            result = TRUE
        elif self.dead[state]:
            result = FALSE
        else:
            result = progress_trace(self.formula, self.shortest_trace(state))
            simpler = result.simplify()
            if simpler != result and simpler.size() < result.size() and self._compile is not None:
                try:
                    other = self._compile(simpler)
                except AutomatonLimitError:  # pragma: no cover - a simpler formula is smaller
                    other = None
                if other is not None and other.residual_key(other.initial) == self.residual_key(state):
                    result = simpler
        self._residuals[state] = result
        return result

    def residual_key(self, q: int) -> str:
        """Canonical key of the language of state ``q``: equal keys <=> equal languages.

        The key is the canonical minimal DFA reachable from ``q``, restricted to the
        propositions that language depends on, so it can be compared across tasks with
        different propositions.

        >>> from automata import compile_dfa
        >>> a, b = compile_dfa("F(a & F b)"), compile_dfa("F(c & F b)")
        >>> a.residual_key(a.step(0, {"a"})) == b.residual_key(b.step(0, {"c"}))
        True
        """
        state = self._check_state(q)
        key = self._keys.get(state)
        if key is None:
            key = self._keys[state] = language_key(self.delta, self.accepting, self.propositions, state)
        return key

    # ---- export (automata.dfa_export) -------------------------------------------------------

    def to_twa(self) -> spot.twa_graph:
        """This DFA as a Spot automaton (:func:`automata.dfa_export.to_twa`)."""
        return dfa_export.to_twa(self)

    def to_hoa(self) -> str:
        """HOA text of the DFA over finite words (:func:`automata.dfa_export.to_hoa`).

        >>> from automata import compile_dfa
        >>> compile_dfa("F a").to_hoa().splitlines()[1]
        'name: "DFA over finite words: F a"'
        """
        return dfa_export.to_hoa(self)

    def to_dot(self) -> str:
        """GraphViz text of the DFA (:func:`automata.dfa_export.to_dot`)."""
        return dfa_export.to_dot(self)

    def to_dict(self, residuals: bool = True) -> dict:
        """A JSON-ready description of the DFA (:func:`automata.dfa_export.to_dict`).

        >>> from automata import compile_dfa
        >>> compile_dfa("F a").to_dict()["num_states"]
        2
        """
        return dfa_export.to_dict(self, residuals)

    def __repr__(self) -> str:
        return f"DFA({str(self.formula)!r}, num_states={self.num_states}, propositions={self.propositions!r})"


# The construction lives in its own modules; its names stay importable from here (compile_dfa is
# also what the doctests above and DFA.residual use). automata/__init__ imports this module first,
# so automata.compiler always finds DFA already defined.
__all__ = ["DFA"]

#: Names that moved out of this module (their home is ``automata.compiler`` or
#: ``automata.translate``); ``automata.dfa.<name>`` still works for one release and warns.
_MOVED = {name: "automata.compiler" for name in ("DEFAULT_MAX_PROPOSITIONS", "DEFAULT_MAX_STATES", "DEFAULT_TIMEOUT",
                                                 "cache_size", "clear_cache", "compile_dfa")}
_MOVED.update({name: "automata.translate" for name in ("ALIVE", "GUARD_PROPOSITIONS", "GUARD_SIZE", "ROUTES",
                                                       "TO_FINITE_OPTIONS", "TRANSLATE_OPTIONS")})
_MOVED["DEFAULT_CACHE_SIZE"] = "automata.cache"


def __getattr__(name: str) -> object:
    """``automata.dfa.compile_dfa`` and the other moved names, warned (PEP 562).

    The modules they moved to are loaded by ``import automata`` before this module can be
    reached, so they are read from ``sys.modules`` (this module imports neither of them).

    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     from automata.dfa import compile_dfa
    >>> compile_dfa.__module__, str(caught[0].message)
    ('automata.compiler', 'automata.dfa.compile_dfa moved to automata.compiler.compile_dfa')
    """
    import sys
    import warnings

    home = _MOVED.get(name)
    if home is None:
        raise AttributeError(f"module 'automata.dfa' has no attribute {name!r}")
    warnings.warn(f"automata.dfa.{name} moved to {home}.{name}", DeprecationWarning, stacklevel=2)
    return getattr(sys.modules[home], name)
