"""What generation returns: :class:`AuxTask`, the text of formulas, and how many tasks a
template admits.

>>> import automata
>>> t = AuxTask(formula=automata.parse("F(b & F c)"), renaming=(("a", "b"), ("c", "c")))
>>> str(t), t.swaps
('F(b & F c)', (('a', 'b'),))
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import spot

import automata

__all__ = ["AuxTask", "count_distinct_tasks", "format_formula"]


@dataclass(frozen=True)
class AuxTask:
    """One generated task: its formula and how it was made from the target.

    ``renaming`` maps every proposition of the target to its object in this task;
    ``swaps`` lists only the propositions that changed. ``similarities`` is the cosine
    similarity between each target object and its replacement, ``clusters`` the cluster
    of each target object, ``outside_cluster`` the propositions whose replacement was
    taken from outside that cluster (the small-cluster fallback). ``method`` is
    ``"ucb"``, ``"random-swap"`` or ``"random-sequential"``.

    >>> t = AuxTask(formula=automata.parse("F b"), renaming=(("a", "b"),))
    >>> t.swaps, t.mapping, str(t)
    ((('a', 'b'),), {'a': 'b'}, 'F b')
    """

    formula: spot.formula
    renaming: tuple[tuple[str, str], ...] = ()
    similarities: tuple[tuple[str, float], ...] = ()
    clusters: tuple[tuple[str, int], ...] = ()
    outside_cluster: tuple[str, ...] = ()
    trial: int = 0
    method: str = "ucb"

    @property
    def swaps(self) -> tuple[tuple[str, str], ...]:
        """The (target proposition, new object) pairs that actually changed."""
        return tuple((a, b) for a, b in self.renaming if a != b)

    @property
    def mapping(self) -> dict[str, str]:
        """The renaming as a dict."""
        return dict(self.renaming)

    def __str__(self) -> str:
        return _fmt(self.formula)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {
            "formula": _fmt(self.formula),
            "swaps": [list(p) for p in self.swaps],
            "renaming": dict(self.renaming),
            "similarities": {k: round(float(v), 4) for k, v in self.similarities},
            "clusters": dict(self.clusters),
            "outside_cluster": list(self.outside_cluster),
            "trial": self.trial,
            "method": self.method,
        }


#: The spaced text of a formula (``F stove``, not Spot's ``Fstove``); it parses back to
#: the same formula. An alias of :func:`automata.to_text`, kept for the generation API.
format_formula = automata.to_text


_fmt = format_formula


def _injective_maps(pools: Sequence[Sequence[str]]) -> Iterator[tuple[str, ...]]:
    chosen: list[str] = []
    used: set[str] = set()

    def rec(i: int) -> Iterator[tuple[str, ...]]:
        if i == len(pools):
            yield tuple(chosen)
            return
        for obj in pools[i]:
            if obj not in used:
                used.add(obj)
                chosen.append(obj)
                yield from rec(i + 1)
                chosen.pop()
                used.discard(obj)

    return rec(0)


def count_distinct_tasks(
    build: Callable[[Mapping[str, str]], spot.formula],
    slots: Sequence[str],
    pools: Sequence[Sequence[str]],
    target: spot.formula,
    limit: int,
    max_maps: int = 200_000,
    keep: Callable[[spot.formula], bool] | None = None,
) -> int:
    """How many distinct formulas other than ``target`` injective choices from ``pools`` give, up to ``limit``.

    Different renamings can give one formula (``F a & F b`` under a<->b), so formulas,
    not renamings, are counted; with ``keep`` only those it accepts (the ones an env can
    satisfy). Stops after ``max_maps`` renamings, returning the count so far.

    >>> f = automata.parse("F a & F b")
    >>> count_distinct_tasks(lambda m: automata.rename(f, m), ["a", "b"], [["a", "b"], ["a", "b"]], f, 10)
    0
    >>> count_distinct_tasks(lambda m: automata.rename(f, m), ["a", "b"], [["a", "c"], ["b", "a"]], f, 10)
    2
    >>> count_distinct_tasks(lambda m: automata.rename(f, m), ["a", "b"], [["a", "c"], ["b", "a"]], f, 10,
    ...                      keep=lambda g: "c" not in automata.propositions(g))
    0
    """
    seen = {_fmt(target)}
    found = 0
    for i, objs in enumerate(_injective_maps(pools)):
        if found >= limit or i >= max_maps:
            break
        formula = build(dict(zip(slots, objs)))
        key = _fmt(formula)
        if key not in seen:
            seen.add(key)
            if keep is None or keep(formula):
                found += 1
    return found
