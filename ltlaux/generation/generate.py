"""Generate auxiliary tasks from one task by swapping objects on its template (the paper's eq. 5).

For every trial ``t = 1, 2, ...`` and every slot ``i`` of the :class:`~ltlaux.generation.template.TaskTemplate`
(one distinct proposition; its object ``o_i`` has embedding ``e_i``), the object chosen is

    argmax over obj in candidates(i) of  sim(e_i, e_obj) + c * sqrt(log N_t / N_t^obj)

where ``sim`` is the cosine similarity, ``N_t`` the number of selections made for slot
``i`` so far and ``N_t^obj`` how many of them chose ``obj``. The counts are kept across
trials. The choices the paper leaves open are made as follows:

- **Candidates** are the members of the slot's cluster *other than the slot's own
  object*: every proposition is swapped in every task. (The own object has
  similarity 1, so as a candidate it would win every trial until the bonus of the
  others outgrew a similarity gap of about 0.5, i.e. the rule would keep
  reproducing the target for any moderate ``c``.) The own object of one slot may be
  chosen for another slot. ``include_own=True`` makes the own object a candidate
  too, with the template counted as trial 0 (``N = 1``, one selection of the own
  object), so that tasks can keep some of the target's objects.
- **Unseen objects first**: an object never chosen for the slot has an infinite bonus;
  among several unseen objects the most similar wins.
- **Counts** ``N`` and ``N^obj`` are per slot and kept across all trials of one call;
  every trial gives one task.
- **No repeated objects within one task**: slots are filled in preorder of their first
  occurrence and an object already used by an earlier slot of the same trial is not a
  candidate, so every task is the template under an *injective* renaming. (Two
  propositions mapped to one object would change the task's shape, e.g.
  ``F(a & F b)`` becoming ``F(a & F a)``.) A proposition occurring at several nodes is
  one slot and gets the same object everywhere.
- **Ties** (equal scores up to 1e-12) are broken with the seeded ``numpy`` generator.
- **Distinctness**: slot-by-slot maximisation can reproduce the target or an earlier
  task (slots sharing a cluster cycle in lockstep), or reach a slot whose candidates
  earlier slots have all taken. So each trial takes, among the injective choices, the
  first *new* task in the lexicographic order of the slots' eq. (5) rankings: the
  slot-by-slot choice when it is new, otherwise the last slots move to their
  next-ranked objects first (a depth-first search). Only the chosen task updates the
  counts.
- **Small clusters**: every slot needs ``min_candidates`` candidates (default 2), and together the slots must admit ``n`` distinct tasks. If
  they do not, every slot's candidate list is widened, one object per slot per round,
  with the objects nearest (by cosine) to the slot's embedding from outside its
  cluster. A task that uses such an object lists the slot in
  :attr:`AuxTask.outside_cluster`. With ``fallback=False`` this raises
  :class:`~ltlaux.errors.GenerationError` instead; it is raised in any case when even
  the whole catalogue cannot give ``n`` distinct tasks.

>>> from types import SimpleNamespace as O
>>> from ltlaux.generation.embeddings import HashingEncoder
>>> cat = [O(name=n, zone=z, description=f"{z} {n}") for n, z in [
...     ("pot", "kitchen"), ("pan", "kitchen"), ("stove", "kitchen"),
...     ("towel", "bath"), ("soap", "bath"), ("tub", "bath")]]
>>> tasks = generate_auxiliary_tasks("F(pot & F towel)", cat, n=4, seed=0, encoder=HashingEncoder())
>>> [str(t) for t in tasks]
['F(pan & F soap)', 'F(stove & F tub)', 'F(stove & F soap)', 'F(pan & F tub)']
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import spot

import automata
from ltlaux.generation.clustering import ObjectClusters
from ltlaux.generation.descriptions import DescriptionSource, ObjectLike
from ltlaux.generation.embeddings import Encoder
from ltlaux.errors import ConfigError, GenerationError
from ltlaux.generation.tasks import AuxTask, count_distinct_tasks, format_formula
from ltlaux.generation.template import TaskTemplate
from ltlaux.generation.ucb import DEFAULT_C, first_new, ucb_ranking

if TYPE_CHECKING:
    from ltlaux.envs.graphs import TransitionGraph
    from ltlaux.generation.context import Context

__all__ = ["generate_auxiliary_tasks"]

# -- the generator ---------------------------------------------------------------------


@dataclass
class _Slot:
    name: str
    cluster: int
    pool: list[int]  # catalogue indices, in order of preference (cluster members first)
    in_cluster: set[int]
    sims: np.ndarray  # similarity of the slot's object to every catalogue object
    counts: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  # per catalogue object
    total: int = 0
    own: int = -1
    fits: Callable[[int], bool] = lambda j: True   # may this object fill the slot (its role, :mod:`feasibility`)


def _slots(template: TaskTemplate, min_candidates: int, include_own: bool,
           fits: Callable[[str, int], bool] | None = None) -> list[_Slot]:
    cl = template.clusters
    sim = cl.similarity_matrix()
    out = []
    for s in template.slots:
        i = cl.index(s)
        c = cl.cluster_of(s)
        ok = (lambda j: True) if fits is None else (lambda j, s=s: fits(s, j))
        members = [j for j in range(len(cl.names)) if int(cl.labels[j]) == c and (include_own or j != i) and ok(j)]
        members.sort(key=lambda j: (j != i, -sim[i, j], j))
        counts = np.zeros(len(cl.names), dtype=np.int64)
        total = 0
        if include_own:
            counts[i], total = 1, 1  # the template is trial 0
        in_cluster = {j for j in range(len(cl.names)) if int(cl.labels[j]) == c}
        slot = _Slot(name=s, cluster=c, pool=members, in_cluster=in_cluster, sims=sim[i], counts=counts,
                     total=total, own=i, fits=ok)
        _widen(slot, max(0, min_candidates - len(slot.pool)))
        if not slot.pool:             # no object may take this slot (an avoided one): it keeps its own
            slot.pool = [i]
        out.append(slot)
    return out


def _outside(slot: _Slot) -> list[int]:
    taken = set(slot.pool) | {slot.own}
    rest = [j for j in range(len(slot.sims)) if j not in taken and slot.fits(j)]
    rest.sort(key=lambda j: (-slot.sims[j], j))
    return rest


def _widen(slot: _Slot, extra: int) -> int:
    add = _outside(slot)[:extra]
    slot.pool.extend(add)
    return len(add)


def generate_auxiliary_tasks(
    f: str | spot.formula,
    catalogue: Sequence[ObjectLike],
    n: int = 20,
    c: float = DEFAULT_C,
    seed: int = 0,
    encoder: Encoder | None = None,
    *,
    context: "str | Context | None" = None,
    env: Any = None,
    graph: TransitionGraph | None = None,
    source: str | DescriptionSource | Callable[[str], str] | None = None,
    k: int | None = None,
    clusters: ObjectClusters | None = None,
    template: TaskTemplate | None = None,
    min_candidates: int = 2,
    include_own: bool = False,
    fallback: bool = True,
) -> list[AuxTask]:
    """``n`` distinct auxiliary tasks for ``f`` by eq. (5) on its template (see the module docstring).

    ``f`` is a formula or a string whose propositions name objects of ``catalogue``
    (anything with ``name``, ``zone``, ``description``). ``encoder`` defaults to
    MiniLM; ``context`` picks where the similarity comes from (:mod:`ltlaux.generation.context`:
    ``"descriptions"``, the paper's and the default, ``"names"``, ``"masked"``,
    ``"experience"`` or ``"hybrid"``, the last two with ``env=`` a Gymnasium env or a
    homegrid World, or a context object); ``source`` picks the texts to embed
    (``"descriptions"``, ``"names"`` or a callable); ``k`` the number of clusters
    (default: number of zones, or by silhouette when objects have no zone); ``seed`` seeds
    k-means, tie-breaking and the exploration of an experience context; ``include_own``, ``min_candidates`` and ``fallback`` are
    the choices described in the module docstring.

    ``graph`` (a :class:`~ltlaux.envs.graphs.TransitionGraph`; by default the exact graph of
    ``env`` when it exposes its dynamics) makes every task one the env can satisfy, and
    keeps the objects that end episodes in the slots they can take
    (:mod:`ltlaux.generation.feasibility`). When fewer than ``n`` such tasks exist the
    generator returns those, with one ``UserWarning`` that says how many and why.

    >>> from types import SimpleNamespace as O
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> cat = [O(name="pot", zone="k", description="pot"), O(name="pan", zone="k", description="pan")]
    >>> generate_auxiliary_tasks("F pot", cat, n=2, encoder=HashingEncoder())
    Traceback (most recent call last):
    ...
    ltlaux.errors.GenerationError: expected 2 distinct auxiliary tasks, got a template that admits only 1 even with the whole catalogue of 2 objects as candidates
    """
    if not isinstance(n, int) or n < 0:
        raise ConfigError(f"expected a number of tasks n >= 0, got {n!r}")
    if not (isinstance(c, (int, float)) and math.isfinite(c) and c >= 0):
        raise ConfigError(f"expected an exploration weight c >= 0, got {c!r}")
    if min_candidates < 1:
        raise ConfigError(f"expected min_candidates >= 1, got {min_candidates}")
    if template is None:
        _check_catalogue(catalogue)
        template = TaskTemplate.from_formula(f, catalogue, encoder, context=context, env=env, source=source, k=k,
                                             seed=seed, clusters=clusters)
    target = template.formula
    names = template.clusters.names
    if graph is None and env is not None:
        from ltlaux.envs.graphs import exact_graph

        graph = exact_graph(env)
    check = _Check(graph, target, names)
    slots = _slots(template, min_candidates, include_own, check.fits if graph is not None else None)
    if not fallback and any(set(s.pool) - s.in_cluster for s in slots):
        small = [s.name for s in slots if set(s.pool) - s.in_cluster]
        raise GenerationError(
            f"expected clusters with at least {min_candidates} candidates, got smaller clusters for "
            f"{', '.join(small)} (fallback disabled)"
        )

    def build(mapping: Mapping[str, str]) -> spot.formula:
        return automata.rename(target, mapping)

    def feasible() -> int:
        pools = [[names[j] for j in s.pool] for s in slots]
        return count_distinct_tasks(build, template.slots, pools, target, n, keep=check.keep)

    possible = feasible()
    while possible < n:
        if not fallback:
            raise GenerationError(
                f"expected {n} distinct auxiliary tasks, got a template whose clusters admit only {possible} "
                f"(fallback disabled)"
            )
        if sum(_widen(s, 1) for s in slots) == 0:
            if graph is not None:
                check.warn_fewer(n, possible)
                n = possible
                break
            raise GenerationError(
                f"expected {n} distinct auxiliary tasks, got a template that admits only {possible} "
                f"even with the whole catalogue of {len(names)} objects as candidates"
            )
        possible = feasible()

    rng = np.random.default_rng(seed)
    seen = {format_formula(target)}
    tasks: list[AuxTask] = []
    found: dict[tuple[int, ...], spot.formula] = {}

    def new_task(picks: tuple[int, ...]) -> bool:
        formula = template.instantiate({s.name: names[j] for s, j in zip(slots, picks)})
        if format_formula(formula) in seen or not check.keep(formula):
            return False
        found[picks] = formula
        return True

    for trial in range(1, n + 1):
        rankings = []
        for s in slots:
            pool = np.array(s.pool, dtype=np.int64)
            rankings.append([int(pool[r]) for r in ucb_ranking(s.sims[pool], s.counts[pool], s.total, c, rng)])
        picks = first_new(rankings, new_task)
        if picks is None:  # pragma: no cover - excluded by the feasibility count above
            raise GenerationError(f"expected {n} distinct auxiliary tasks, got only {len(tasks)}")
        for s, j in zip(slots, picks):
            s.counts[j] += 1
            s.total += 1
        formula = found.pop(picks)
        seen.add(format_formula(formula))
        renaming = tuple((s.name, names[j]) for s, j in zip(slots, picks))
        tasks.append(
            AuxTask(
                formula=formula,
                renaming=renaming,
                similarities=tuple((s.name, float(s.sims[j])) for s, j in zip(slots, picks)),
                clusters=tuple((s.name, s.cluster) for s in slots),
                outside_cluster=tuple(s.name for s, j in zip(slots, picks) if j not in s.in_cluster),
                trial=trial,
                method="ucb",
            )
        )
    return tasks



class _Check:
    """What the env allows of the generated tasks: roles of the slots, satisfiability (cached)."""

    def __init__(self, graph: TransitionGraph | None, target: spot.formula, names: Sequence[str]) -> None:
        self.graph = graph
        self.names = list(names)
        self.dropped: set[str] = set()
        self.cache: dict[str, bool] = {}
        if graph is None:
            self.roles: dict[str, str] = {}
            self.ending: frozenset[str] = frozenset()
            return
        from ltlaux.generation.feasibility import slot_roles

        self.roles = slot_roles(target)
        self.ending = graph.terminal_propositions

    def fits(self, slot: str, j: int) -> bool:
        from ltlaux.generation.feasibility import allowed

        return allowed(self.roles.get(slot, "final"), slot in self.ending, self.names[j] in self.ending)

    def keep(self, formula: spot.formula) -> bool:
        if self.graph is None:
            return True
        key = format_formula(formula)
        if key not in self.cache:
            from ltlaux.generation.feasibility import satisfiable

            self.cache[key] = satisfiable(formula, self.graph)
            if not self.cache[key]:
                self.dropped.add(key)
        return self.cache[key]

    def warn_fewer(self, n: int, possible: int) -> None:
        import warnings

        graph = self.graph
        kind = "the env's dynamics" if graph is not None and graph.exact else "what the exploration saw"
        why = [f"{len(self.names)} objects"]
        if self.dropped:
            why.append(f"{len(self.dropped)} renaming{'s' if len(self.dropped) != 1 else ''} no path of {kind} "
                       "satisfies")
        if self.ending:
            why.append(f"{', '.join(sorted(self.ending))} end episodes, so they only take final or avoided slots")
        warnings.warn(f"generated {possible} of {n} auxiliary tasks: the template admits only {possible} "
                      f"task{'s' if possible != 1 else ''} this env can satisfy ({'; '.join(why)})",
                      UserWarning, stacklevel=3)


def _check_catalogue(catalogue: Any) -> None:
    """A catalogue is a sequence of objects with ``name``, ``zone`` and ``description``.

    >>> _check_catalogue({"fridge": "a cold box"})
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a catalogue (a sequence of objects with name, zone and description, such as env.unwrapped.catalogue), got dict
    >>> _check_catalogue(["fridge"])
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected catalogue objects with name, zone and description, got str 'fridge' at index 0
    """
    what = "a catalogue (a sequence of objects with name, zone and description, such as env.unwrapped.catalogue)"
    if isinstance(catalogue, (str, bytes, Mapping)) or not isinstance(catalogue, Sequence):
        raise ConfigError(f"expected {what}, got {type(catalogue).__name__}")
    for i, o in enumerate(catalogue):
        if not all(hasattr(o, a) for a in ("name", "zone", "description")):
            raise ConfigError(f"expected catalogue objects with name, zone and description, got "
                              f"{type(o).__name__} {o!r} at index {i}")
