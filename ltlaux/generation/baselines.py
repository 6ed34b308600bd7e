"""Baselines of the paper's comparison: auxiliary tasks chosen without embeddings.

:func:`random_sequential_tasks` is the paper's Baseline 2 (random sequences of distinct
objects, :func:`sequence_formula`); :func:`random_swap_tasks` renames the target's
objects at random, the eq. (5) swap without similarities. Both return
:class:`~ltlaux.generation.tasks.AuxTask` lists.

>>> [str(t) for t in random_sequential_tasks(["a", "b"], 2, 2, seed=0)]
['F(a & F b)', 'F(b & F a)']
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any
from itertools import permutations

import numpy as np
import spot

import automata
from ltlaux.generation.descriptions import ObjectLike
from ltlaux.errors import ConfigError, GenerationError
from ltlaux.generation.tasks import AuxTask, count_distinct_tasks
from ltlaux.generation.tasks import format_formula as _fmt
from ltlaux.generation.template import as_formula


__all__ = ["random_sequential_tasks", "random_swap_tasks", "sequence_formula"]


def _names(catalogue: Sequence[ObjectLike] | Sequence[str]) -> list[str]:
    out = [o if isinstance(o, str) else o.name for o in catalogue]
    if len(set(out)) != len(out):
        raise ConfigError("expected distinct object names in the catalogue, got duplicates")
    return out


def sequence_formula(names: Sequence[str]) -> spot.formula:
    """``F(p1 & F(p2 & ... F pk))``: visit the objects in order.

    >>> from ltlaux.generation.tasks import format_formula
    >>> format_formula(sequence_formula(["a", "b", "c"]))
    'F(a & F(b & F c))'
    """
    if not names:
        raise ConfigError("expected at least one proposition, got none")
    text = f"F {names[-1]}"
    for p in reversed(names[:-1]):
        text = f"F({p} & {text})"
    return automata.parse(text)


def random_sequential_tasks(
    catalogue: Sequence[ObjectLike] | Sequence[str],
    length: int,
    n: int,
    seed: int = 0,
    *,
    exclude: Sequence[str | spot.formula] = (),
    max_trials: int | None = None,
    graph: Any = None,
) -> list[AuxTask]:
    """The paper's Baseline 2: ``n`` distinct random sequences of ``length`` distinct objects.

    ``exclude`` lists formulas (e.g. the target) that must not be returned. With ``graph``
    (a :class:`~ltlaux.envs.graphs.TransitionGraph`) only sequences the env can satisfy are
    drawn, objects that end episodes last (:mod:`ltlaux.generation.feasibility`), as for the
    generated tasks they are compared with; when fewer than ``n`` exist the baseline returns
    those, with one ``UserWarning``.

    >>> [str(t) for t in random_sequential_tasks(["a", "b", "c"], 2, 3, seed=1)]
    ['F(a & F b)', 'F(c & F b)', 'F(c & F a)']
    """

    names = _names(catalogue)
    if not 1 <= length <= len(names):
        raise ConfigError(f"expected a sequence length between 1 and {len(names)}, got {length}")
    if n < 0:
        raise ConfigError(f"expected a number of tasks n >= 0, got {n}")
    excluded = {_fmt(as_formula(e)) for e in exclude}
    possible = math.perm(len(names), length)
    if possible - len(excluded) < n and possible <= 50_000:  # count exactly which exclusions are sequences
        possible = sum(_fmt(sequence_formula(seq)) not in excluded for seq in permutations(names, length))
    elif possible - len(excluded) < n:
        possible -= len(excluded)
    if possible < n and graph is None:
        raise GenerationError(
            f"expected {n} distinct sequences of {length} of {len(names)} objects, got only {max(possible, 0)} possible"
        )
    ending = frozenset() if graph is None else graph.terminal_propositions
    if graph is not None:
        from ltlaux.generation.feasibility import satisfiable

        usable = [seq for seq in permutations(names, length)
                  if not (set(seq[:-1]) & ending) and _fmt(sequence_formula(seq)) not in excluded
                  and satisfiable(sequence_formula(seq), graph)] if math.perm(len(names), length) <= 50_000 else None
        if usable is not None and len(usable) < n:
            import warnings

            warnings.warn(f"drew {len(usable)} of {n} random sequential tasks: only {len(usable)} sequences of "
                          f"{length} objects are satisfiable in this env", UserWarning, stacklevel=2)
            n = len(usable)
    rng = np.random.default_rng(seed)
    seen = set(excluded)
    tasks: list[AuxTask] = []
    trial = 0
    limit = max_trials if max_trials is not None else 100 * n + 1000
    while len(tasks) < n and trial < limit:
        trial += 1
        picks = [names[int(j)] for j in rng.choice(len(names), size=length, replace=False)]
        formula = sequence_formula(picks)
        key = _fmt(formula)
        if key in seen:
            continue
        seen.add(key)
        if graph is not None:
            from ltlaux.generation.feasibility import satisfiable

            if set(picks[:-1]) & ending or not satisfiable(formula, graph):
                continue
        tasks.append(AuxTask(formula=formula, trial=trial, method="random-sequential"))
    if len(tasks) < n:
        raise GenerationError(f"expected {n} distinct random sequences, got {len(tasks)} after {trial} trials")
    return tasks


def random_swap_tasks(
    f: str | spot.formula,
    catalogue: Sequence[ObjectLike] | Sequence[str],
    n: int,
    seed: int = 0,
    *,
    max_trials: int | None = None,
) -> list[AuxTask]:
    """Template swaps that ignore embeddings: each task renames the target injectively at random.

    Every proposition gets an object drawn uniformly from the whole catalogue (distinct
    within a task); tasks are distinct and differ from ``f``.

    >>> [str(t) for t in random_swap_tasks("!a U b", ["a", "b", "c"], 3, seed=0)]
    ['!b U c', '!c U a', '!c U b']
    """

    target = as_formula(f)
    names = _names(catalogue)
    slots = list(automata.propositions(target))
    unknown = [p for p in slots if p not in names]
    if unknown:
        raise GenerationError(
            f"expected propositions that name catalogue objects, got {', '.join(repr(u) for u in unknown)}"
        )

    def build(mapping: Mapping[str, str]) -> spot.formula:
        return automata.rename(target, mapping)

    possible = count_distinct_tasks(build, slots, [names] * len(slots), target, n)
    if possible < n:
        raise GenerationError(
            f"expected {n} distinct auxiliary tasks, got a template that admits only {possible} "
            f"with the catalogue of {len(names)} objects"
        )
    rng = np.random.default_rng(seed)
    seen = {_fmt(target)}
    tasks: list[AuxTask] = []
    trial = 0
    limit = max_trials if max_trials is not None else 100 * n + 1000
    while len(tasks) < n and trial < limit:
        trial += 1
        picks = [names[int(j)] for j in rng.choice(len(names), size=len(slots), replace=False)]
        renaming = tuple(zip(slots, picks))
        formula = build(dict(renaming))
        key = _fmt(formula)
        if key in seen:
            continue
        seen.add(key)
        tasks.append(AuxTask(formula=formula, renaming=renaming, trial=trial, method="random-swap"))
    if len(tasks) < n:
        raise GenerationError(f"expected {n} distinct random swaps, got {len(tasks)} after {trial} trials")
    return tasks
