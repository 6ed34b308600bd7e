"""The front door: :func:`compile_dfa`, its option checks and the cache it goes through.

Steps: parse the formula (:mod:`automata.syntax`), translate it with Spot
(:mod:`automata.translate`), make the canonical table (:mod:`automata.construct`),
wrap it in a :class:`~automata.dfa.DFA`, and remember it (:mod:`automata.cache`).

>>> compile_dfa("F a").num_states
2
"""

from __future__ import annotations

import time
from collections.abc import Iterable

import numpy as np
import spot

from automata import cache, construct
from automata.dfa import DFA
from automata.errors import AutomatonLimitError, OptionError
from automata.syntax import parse, propositions_of
from automata.translate import ROUTES

DEFAULT_MAX_STATES = 10_000
DEFAULT_TIMEOUT = 30.0
DEFAULT_MAX_PROPOSITIONS = 16


def _is_int(x: object) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool)


def _check_int(name: str, value: object, low: int) -> None:
    """The automata layer's one integer check (``bool`` is not an integer here)."""
    if not _is_int(value) or value < low:  # type: ignore[operator]
        raise OptionError(f"expected {name} an integer >= {low}, got {value!r}")


def _check_options(max_states: object, timeout: object, max_propositions: object, route: object) -> None:
    _check_int("max_states", max_states, 1)
    if not (_is_int(timeout) or isinstance(timeout, (float, np.floating))) or not timeout >= 0:
        raise OptionError(f"expected timeout to be a non-negative number of seconds, got {timeout!r}")
    _check_int("max_propositions", max_propositions, 0)
    if not isinstance(route, str) or route not in ROUTES:
        raise OptionError(f"expected a route in {ROUTES}, got {route!r}")


def compile_dfa(
    f: spot.formula | str,
    alphabet: Iterable[str] | None = None,
    *,
    max_states: int = DEFAULT_MAX_STATES,
    timeout: float = DEFAULT_TIMEOUT,
    max_propositions: int = DEFAULT_MAX_PROPOSITIONS,
    route: str = "alive",
    max_intermediate_states: int | None = None,
) -> DFA:
    """Compile an LTLf formula to its complete minimal canonical DFA (cached).

    ``alphabet``, when given, is the set of allowed propositions (an unknown one is a
    :class:`FormulaError`); the DFA reads letters over the formula's own propositions
    and ignores every other name. ``max_states`` bounds the DFA you get (its states, the
    rejecting sink included); ``max_intermediate_states`` (default ``max(max_states,
    DEFAULT_MAX_STATES)``) bounds Spot's automaton and the subset construction, which can
    be larger than the minimal DFA. ``timeout`` (seconds) bounds the construction: large
    formulas are translated by Spot in a child process that is killed at the deadline,
    and the deadline is checked between Spot's phases and inside the table construction,
    the subset construction and the minimisation (so it is overshot by at most one step of
    those loops). ``max_propositions`` bounds the table width ``2**n``. Exceeding one raises
    :class:`AutomatonLimitError` naming the limit. DFAs are cached by the formula's
    canonical string (an LRU of at most ``automata.cache.DEFAULT_CACHE_SIZE`` distinct formulas; the texts
    already seen for a formula find it without parsing). ``route`` picks how Spot's automaton becomes a finite one:
    ``"alive"`` (default, fast: our reading of the ``!alive`` continuations of a "low"
    Büchi translation) or ``"to_finite"`` (``spot.to_finite`` on a "high" deterministic
    translation); both give the same canonical DFA (a differential test checks it). A bad
    option raises :class:`OptionError`.

    >>> food = "F(kitchen_cabinet & F(cooking_pot & F(seasoning & F(fridge & F(chicken & F stove)))))"
    >>> compile_dfa(food).num_states
    7
    >>> compile_dfa("F(a & F b)", max_states=3).num_states
    3
    >>> compile_dfa("F(a & F b)", max_states=2)
    Traceback (most recent call last):
    ...
    automata.errors.AutomatonLimitError: expected at most max_states=2 automaton states, got 3 at the minimal DFA
    """
    _check_options(max_states, timeout, max_propositions, route)
    if max_intermediate_states is not None:
        _check_int("max_intermediate_states", max_intermediate_states, 1)
    max_states, max_propositions = int(max_states), int(max_propositions)
    intermediate = int(max_intermediate_states) if max_intermediate_states is not None else max(
        max_states, DEFAULT_MAX_STATES)
    raw = f if isinstance(f, str) else str(f) if isinstance(f, spot.formula) else None
    spelling = None if raw is None else (raw, max_states, max_propositions, route, intermediate)
    if spelling is not None and alphabet is None:  # fast path: this text was compiled before
        dfa = cache.lookup(spelling)
        if dfa is not None:
            return dfa
    formula = parse(f, propositions=alphabet)
    key = (str(formula), max_states, max_propositions, route, intermediate)
    dfa = cache.get(key)
    if dfa is None:
        start = time.perf_counter()
        props = propositions_of(formula)
        if len(props) > max_propositions:
            raise AutomatonLimitError(
                f"expected at most max_propositions={max_propositions} propositions, got {len(props)}"
            )
        delta, acc, parent, parent_letter = construct.build(formula, props, intermediate, timeout, start, route)
        construct.check_states(delta.shape[0], max_states, "the minimal DFA")
        dfa = DFA(formula, props, delta, acc, parent, parent_letter, compile_dfa)
        cache.put(key, dfa)
    cache.remember(key, key)
    if spelling is not None:
        cache.remember(spelling, key)
    return dfa


def clear_cache() -> None:
    """Forget every compiled DFA (used by benchmarks to measure cold compiles).

    >>> _ = compile_dfa("F a")
    >>> clear_cache(); cache_size()
    0
    """
    cache.clear()


def cache_size() -> int:
    """Number of distinct cached DFAs (two spellings of one formula share one DFA).

    >>> clear_cache()
    >>> _ = compile_dfa("F a"); _ = compile_dfa("F(a)"); _ = compile_dfa("G a")
    >>> cache_size()
    2
    """
    return cache.size()


__all__ = [
    "DEFAULT_MAX_PROPOSITIONS",
    "DEFAULT_MAX_STATES",
    "DEFAULT_TIMEOUT",
    "cache_size",
    "clear_cache",
    "compile_dfa",
]
