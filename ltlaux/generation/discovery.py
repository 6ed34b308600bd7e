"""The objects of an environment without a catalogue: the propositions an exploration observed.

Generation swaps objects; an env that is not a house (FrozenLake, Office through a
labeller, a user's own) has no object catalogue, so :func:`discover_catalogue` explores
it (:func:`ltlaux.generation.experience.explore`, the exploration the experience context
uses, so it is paid for once) and makes one object per proposition it saw
(:func:`ltlaux.envs.loading.observed_catalogue`).
"""

from __future__ import annotations

from typing import Any

from ltlaux.envs.loading import observed_catalogue

__all__ = ["discover_catalogue"]


def discover_catalogue(env: Any, task: Any, steps: int, *, seed: int = 0, labeller: Any = None) -> tuple[Any, Any]:
    """The objects of an env without a catalogue: what an exploration saw, and the exploration.

    The exploration is :func:`ltlaux.generation.experience.explore` (``steps`` steps through ``env``'s
    ``step``, labelled by ``labeller``), the one the experience context uses, so it is paid
    for once; the catalogue is every proposition it observed plus ``task``'s own.

    >>> from ltlaux.envs.labelling import frozen_lake_labeller
    >>> from ltlaux.envs.loading import make_env
    >>> cat, exp = discover_catalogue(make_env("FrozenLake-v1"), "F goal", 300, labeller=frozen_lake_labeller)
    >>> cat.names, exp.steps
    (('goal', 'hole'), 300)
    """
    import automata
    from ltlaux.generation.experience import explore

    experience = explore(env, steps, seed=seed, labeller=labeller)
    formula = automata.parse(task) if isinstance(task, str) else task
    names = set(experience.seen_propositions) | set(automata.propositions(formula))
    return observed_catalogue(names), experience
