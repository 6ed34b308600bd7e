"""LTLf progression over letters, and acceptance of the empty continuation.

Semantics (LTLf, non-empty finite traces; ``X`` weak next, ``X[!]`` strong next, as in
Spot's ``from_ltlf``). ``progress(f, a)`` is the residual ``r`` with, for every non-empty
trace ``w``: ``a.w |= f`` iff ``w |= r``; and ``accepts_empty(r)`` iff the one-letter
trace ``a |= f``. Hence, for every non-empty trace ``w``::

    accepts_empty(progress*(f, w)) == (w |= f)

``accepts_empty`` reads a residual on the *empty* continuation: ``F U M X[!]`` and
propositions are false there, ``G R W X`` true, Boolean operators as usual (so
``!p`` is true). Progressing ``X g`` must give "``g``, or the trace has ended";
when ``g`` alone is false on the empty continuation it is written ``g | !FX(0)``.
``FX(0)`` ("a last position is ahead", true on every non-empty trace) is
:data:`NONEMPTY`; its negation :data:`EMPTY` is false on every non-empty trace and
true on the empty continuation. Dually ``X[!] g`` gives ``g & FX(0)`` when needed.

Residuals are simplified by Spot's formula constructors (trivial identities,
canonical operand order, deduplication) and by LTLf-sound absorption rules
(``F b | F(a & F b)`` becomes ``F b``), so that equal subtasks become equal formulas.
Spot's LTL simplifier is *not* used here: it is sound for infinite words only.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from functools import lru_cache

import spot

from automata.errors import FormulaError, TraceError
from automata.syntax import parse, propositions_of

_STRONG_X = spot.formula("X[!]a").kind()
TRUE = spot.formula.tt()
FALSE = spot.formula.ff()
#: True on every non-empty trace, false on the empty continuation.
NONEMPTY = spot.formula("F(X(0))")
#: False on every non-empty trace, true on the empty continuation.
EMPTY = spot.formula.Not(NONEMPTY)

_Or = spot.formula.Or
_And = spot.formula.And
_Not = spot.formula.Not


@lru_cache(maxsize=1 << 16)
def accepts_empty_cached(f: spot.formula) -> bool:
    k = f.kind()
    if k == spot.op_tt:
        return True
    if k in (spot.op_ff, spot.op_ap, spot.op_F, spot.op_U, spot.op_M, _STRONG_X):
        return False
    if k in (spot.op_G, spot.op_R, spot.op_W, spot.op_X):
        return True
    if k == spot.op_Not:
        return not accepts_empty_cached(f[0])
    if k == spot.op_And:
        return all(accepts_empty_cached(c) for c in f)
    if k == spot.op_Or:
        return any(accepts_empty_cached(c) for c in f)
    a, b = accepts_empty_cached(f[0]), accepts_empty_cached(f[1])
    if k == spot.op_Implies:
        return (not a) or b
    if k == spot.op_Equiv:
        return a == b
    if k == spot.op_Xor:
        return a != b
    raise FormulaError(f"expected an LTL operator, got {f.kindstr()} in {f}")


def accepts_empty(f: spot.formula | str) -> bool:
    """Is ``f`` satisfied by the empty continuation (i.e. is the trace so far accepted)?

    >>> f = parse("F(a & F b)")
    >>> accepts_empty(f), accepts_empty(progress_trace(f, [{"a"}, {"b"}]))
    (False, True)
    >>> accepts_empty(parse("G a"))
    True
    """
    return accepts_empty_cached(f if isinstance(f, spot.formula) else parse(f))


def _weak(g: spot.formula) -> spot.formula:
    """``g`` on non-empty continuations, true on the empty one."""
    return g if accepts_empty_cached(g) else _simplify_or([g, EMPTY])


def _strong(g: spot.formula) -> spot.formula:
    """``g`` on non-empty continuations, false on the empty one."""
    return _simplify_and([g, NONEMPTY]) if accepts_empty_cached(g) else g


# ---- sound syntactic implication (both on non-empty traces and on the empty continuation) --


@lru_cache(maxsize=1 << 16)
def _implies(a: spot.formula, b: spot.formula) -> bool:
    """Sufficient syntactic check that ``a`` implies ``b`` (LTLf and empty continuation)."""
    if a == b or a.is_ff() or b.is_tt():
        return True
    ka, kb = a.kind(), b.kind()
    if kb == spot.op_And and all(_implies(a, c) for c in b):
        return True
    if ka == spot.op_Or and all(_implies(c, b) for c in a):
        return True
    if ka == spot.op_And and any(_implies(c, b) for c in a):
        return True
    if kb == spot.op_Or and any(_implies(a, c) for c in b):
        return True
    if kb == spot.op_F:
        # a => b[0] at the first position (and a is false on the empty continuation)
        if not accepts_empty_cached(a) and _implies(a, b[0]):
            return True
        if ka == spot.op_F and (_implies(a[0], b[0]) or _implies(a[0], b)):
            return True
    if ka == spot.op_G:
        if kb == spot.op_G and _implies(a[0], b[0]):
            return True
        if accepts_empty_cached(b) and _implies(a[0], b):
            return True
    return False


def _simplify_junction(args: Sequence[spot.formula], disjunction: bool) -> spot.formula:
    """Spot's ``Or``/``And`` plus finite-trace-sound absorption.

    A disjunction with ``c`` and ``!c`` is ``true`` (a conjunction ``false``); a disjunct
    that implies another is dropped (a conjunct implied by another is dropped).
    """
    make, kind, absorbing = (_Or, spot.op_Or, TRUE) if disjunction else (_And, spot.op_And, FALSE)
    f = make(list(args))
    if f.kind() != kind:
        return f
    kids = list(f)
    for c in kids:
        if c.kind() == spot.op_Not and c[0] in kids:
            return absorbing
    kept = list(kids)
    for c in kids:
        if any(d != c and (_implies(c, d) if disjunction else _implies(d, c)) for d in kept):
            kept.remove(c)
    return make(kept) if len(kept) != len(kids) else f


def _simplify_or(args: Sequence[spot.formula]) -> spot.formula:
    return _simplify_junction(args, disjunction=True)


def _simplify_and(args: Sequence[spot.formula]) -> spot.formula:
    return _simplify_junction(args, disjunction=False)


# ---- progression ------------------------------------------------------------------------


@lru_cache(maxsize=1 << 14)
def formula_depth(f: spot.formula) -> int:
    """The nesting depth of ``f`` (a proposition is 1), computed without recursion, each
    shared subformula once (a formula is a DAG: ``G(a & X a) & X G(a & X a)`` shares).

    >>> formula_depth(parse("a")), formula_depth(parse("F(a & F b)"))
    (1, 4)
    >>> shared = parse("a")
    >>> for _ in range(60):                     # 2 ** 60 paths, 121 distinct subformulas
    ...     shared = spot.formula.And([spot.formula.F(shared), spot.formula.G(shared)])
    >>> formula_depth(shared)
    121
    """
    depth: dict[spot.formula, int] = {}
    expanded: set[spot.formula] = set()
    stack: list[tuple[spot.formula, bool]] = [(f, False)]
    while stack:
        g, ready = stack.pop()
        if g in depth:
            continue
        if ready:
            depth[g] = 1 + max((depth[c] for c in g), default=0)
        elif g not in expanded:
            expanded.add(g)
            stack.append((g, True))
            stack.extend((c, False) for c in g if c not in depth)
    return depth[f]


#: Python frames one level of a formula may take in progression (the recursion and its helpers).
_FRAMES_PER_LEVEL = 8


@contextmanager
def recursion_room(f: spot.formula) -> Iterator[None]:
    """Let the recursive progression go as deep as ``f`` is: the interpreter's recursion
    limit is raised for the duration when ``f`` is deeper than it allows (restored after),
    so a 400-deep ``F(a & F(b & ...))`` progresses from the command line as from Python.

    :func:`progress` and :func:`progress_trace` use it:

    >>> deep = parse("F(" + " & F(".join(f"p{i % 4}" for i in range(200)) + ")" * 200)
    >>> progress(deep, set()) == deep, progress_trace(deep, [{"p0"}, {"p1"}]) == deep, sys.getrecursionlimit()
    (True, False, 1000)
    """
    need = _FRAMES_PER_LEVEL * formula_depth(f) + 1_000
    before = sys.getrecursionlimit()
    if need > before:
        sys.setrecursionlimit(need)
    try:
        yield
    finally:
        if need > before:
            sys.setrecursionlimit(before)


@lru_cache(maxsize=1 << 18)
def _progress(f: spot.formula, letter: frozenset[str]) -> spot.formula:
    k = f.kind()
    if k in (spot.op_tt, spot.op_ff):
        return f
    if k == spot.op_ap:
        return TRUE if f.ap_name() in letter else FALSE
    if k == spot.op_Not:
        return _Not(_progress(f[0], letter))
    if k == spot.op_And:
        return _simplify_and([_progress(c, letter) for c in f])
    if k == spot.op_Or:
        return _simplify_or([_progress(c, letter) for c in f])
    if k == spot.op_X:
        return _weak(f[0])
    if k == _STRONG_X:
        return _strong(f[0])
    if k == spot.op_F:
        return _simplify_or([_progress(f[0], letter), f])
    if k == spot.op_G:
        return _simplify_and([_progress(f[0], letter), f])
    a = _progress(f[0], letter)
    if k == spot.op_Implies:
        return _simplify_or([_Not(a), _progress(f[1], letter)])
    if k == spot.op_Equiv:
        return spot.formula.Equiv(a, _progress(f[1], letter))
    if k == spot.op_Xor:
        return spot.formula.Xor(a, _progress(f[1], letter))
    b = _progress(f[1], letter)
    if k in (spot.op_U, spot.op_W):  # b | (a & f)
        return _simplify_or([b, _simplify_and([a, f])])
    if k in (spot.op_R, spot.op_M):  # b & (a | f)
        return _simplify_and([b, _simplify_or([a, f])])
    raise FormulaError(f"expected an LTL operator, got {f.kindstr()} in {f}")


@lru_cache(maxsize=1 << 16)
def _aps(f: spot.formula) -> frozenset[str]:
    return frozenset(propositions_of(f))


def letter_set(letter: Iterable[str] | str) -> frozenset[str]:
    """A letter as a frozen set of proposition names; a single string is one proposition.

    >>> sorted(letter_set(["a", "b"])), sorted(letter_set("fridge"))
    (['a', 'b'], ['fridge'])
    """
    if isinstance(letter, str):
        return frozenset((letter,))
    try:
        names = frozenset(letter)
    except TypeError:
        raise TraceError(f"expected a letter (a set of proposition names), got {type(letter).__name__}") from None
    for name in names:
        if not isinstance(name, str):
            raise TraceError(f"expected proposition names in a letter, got {name!r}")
    return names


def trace_letters(trace: Iterable[Iterable[str] | str]) -> Iterable[Iterable[str] | str]:
    """``trace`` itself, after checking that it is an iterable of letters and not a string.

    >>> trace_letters([{"a"}, set()])
    [{'a'}, set()]
    >>> trace_letters("ab")
    Traceback (most recent call last):
    ...
    automata.errors.TraceError: expected a sequence of letters, got str 'ab'
    """
    if isinstance(trace, (str, bytes)) or not hasattr(trace, "__iter__"):
        raise TraceError(f"expected a sequence of letters, got {type(trace).__name__} {trace!r}")
    return trace


def progress(f: spot.formula | str, letter: Iterable[str] | str) -> spot.formula:
    """LTLf progression of ``f`` over one letter (the set of true propositions).

    >>> progress(parse("F(a & F b)"), {"a"})
    spot.formula("Fb")
    >>> progress(parse("F(a & F b)"), set())
    spot.formula("F(a & Fb)")
    >>> progress(parse("a U b"), {"c"})
    spot.formula("0")
    """
    formula = f if isinstance(f, spot.formula) else parse(f)
    with recursion_room(formula):
        return _progress(formula, letter_set(letter) & _aps(formula))


def progress_trace(f: spot.formula | str, trace: Iterable[Iterable[str] | str]) -> spot.formula:
    """Progress ``f`` along a whole trace (``progress*``).

    >>> progress_trace(parse("F(a & F b)"), [{"a"}, set(), {"b"}])
    spot.formula("1")
    """
    formula = f if isinstance(f, spot.formula) else parse(f)
    with recursion_room(formula):
        for letter in trace_letters(trace):
            if formula.is_tt() or formula.is_ff():
                # still validate the rest of the letters
                letter_set(letter)
                continue
            formula = _progress(formula, letter_set(letter) & _aps(formula))
    return formula


def clear_progression_cache() -> None:
    """Drop the memo tables of progression (for benchmarks); results are unchanged.

    >>> _ = progress("F(a & F b)", {"a"})
    >>> clear_progression_cache(); accepts_empty_cached.cache_info().currsize
    0
    >>> progress("F(a & F b)", {"a"})
    spot.formula("Fb")
    """
    for fn in (_progress, _implies, _aps, accepts_empty_cached):
        fn.cache_clear()


__all__ = [
    "EMPTY",
    "NONEMPTY",
    "accepts_empty",
    "clear_progression_cache",
    "formula_depth",
    "letter_set",
    "progress",
    "progress_trace",
    "recursion_room",
    "trace_letters",
]
