"""Contexts: where the object similarity and the clusters of eq. (5) come from.

A context turns a catalogue into one unit vector per object; the cosine of two vectors
is the objects' similarity and k-means on the vectors gives the clusters. Five are built
in, selectable by name wherever a ``context=`` is taken:

- ``"descriptions"``: the paper's: language-model embeddings of the catalogue's
  descriptions (:class:`SemanticContext`);
- ``"names"``: embeddings of the names alone (the paper's ablation);
- ``"masked"``: the descriptions with every zone word masked (an ablation);
- ``"experience"``: the agent's own exploration (:class:`ExperienceContext`,
  :mod:`ltlaux.generation.experience`): no zone labels, no zone grid, no descriptions. It needs the
  environment (``env=``) and spends ``explore_steps`` environment steps;
- ``"hybrid"``: both, ``w * semantic + (1 - w) * experience`` cosine similarity
  (:class:`HybridContext`; the vectors are the two unit vectors scaled by ``sqrt(w)``
  and ``sqrt(1 - w)`` and concatenated, so their cosine is exactly that weighted sum).
  ``w`` = :data:`HYBRID_WEIGHT` was chosen on the built-in house alone and frozen
  before any other house was measured (docs/context.md).

A context object can be built once and passed instead of a name, with any encoder
(``SemanticContext(encoder=SentenceTransformerEncoder("path/to/model"))``).

>>> from types import SimpleNamespace as O
>>> from ltlaux.generation.embeddings import HashingEncoder
>>> cat = [O(name="pot", zone="kitchen", description="kitchen cooking pot"),
...        O(name="towel", zone="bathroom", description="bath towel")]
>>> ctx = resolve_context("names", encoder=HashingEncoder())
>>> ctx.context_id, ctx.vectors(cat).shape
('names', (2, 64))
>>> resolve_context("experience")
Traceback (most recent call last):
...
ltlaux.errors.ConfigError: expected an environment (env=...) for context 'experience', got none
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ltlaux.generation.descriptions import DescriptionSource, ObjectLike, describe, resolve_source
from ltlaux.generation.embeddings import Encoder, default_encoder, encoder_id, normalise_rows
from ltlaux.errors import ConfigError
from ltlaux.generation.experience import DEFAULT_EXPLORE_STEPS, DEFAULT_SR_GAMMA, Experience, explore, successor_features
from ltlaux.envs.labelling import Labeller

__all__ = [
    "CONTEXTS",
    "HYBRID_WEIGHT",
    "Context",
    "ExperienceContext",
    "HybridContext",
    "SemanticContext",
    "resolve_context",
    "zone_fidelity",
]

CONTEXTS = ("descriptions", "names", "masked", "experience", "hybrid")
"""The built-in context names."""

HYBRID_WEIGHT = 0.5
"""Weight of the semantic similarity in ``"hybrid"``; chosen on the built-in house alone (docs/context.md)."""


@runtime_checkable
class Context(Protocol):
    """Anything that gives every object of a catalogue a unit vector.

    ``context_id`` names it in results; ``model_id`` names what made the vectors;
    ``texts(objects)`` is what a reader is shown per object (the embedded text, or the name).

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> isinstance(SemanticContext(encoder=HashingEncoder()), Context)
    True
    """

    context_id: str

    @property
    def model_id(self) -> str: ...

    def vectors(self, objects: Sequence[ObjectLike]) -> np.ndarray: ...

    def texts(self, objects: Sequence[ObjectLike]) -> tuple[str, ...]: ...


@dataclass
class SemanticContext:
    """Language-model embeddings of a description source (``"descriptions"``, ``"names"``, ``"masked"``, a callable).

    >>> from types import SimpleNamespace as O
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> ctx = SemanticContext("descriptions", encoder=HashingEncoder(dim=8))
    >>> ctx.context_id, ctx.texts([O(name="cup", zone="k", description="A cup.")])
    ('descriptions', ('A cup.',))
    """

    source: str | DescriptionSource | Callable[[str], str] | None = None
    encoder: Encoder | None = None
    context_id: str = field(init=False)

    def __post_init__(self) -> None:
        self._source = resolve_source(self.source)
        name = self._source.source_id
        self.context_id = {"catalogue": "descriptions"}.get(name, name)

    @property
    def source_id(self) -> str:
        """The description source's id (``"catalogue"``, ``"names"``, ``"masked"``, ...)."""
        return self._source.source_id

    def _encoder(self) -> Encoder:
        if self.encoder is None:
            self.encoder = default_encoder()
        return self.encoder

    @property
    def model_id(self) -> str:
        """The encoder's id."""
        return encoder_id(self._encoder())

    def texts(self, objects: Sequence[ObjectLike]) -> tuple[str, ...]:
        """The text embedded for every object."""
        return describe(objects, self._source, getattr(self._encoder(), "cache", None))

    def vectors(self, objects: Sequence[ObjectLike]) -> np.ndarray:
        """Unit embeddings of :meth:`texts`, ``(n, d)`` float32."""
        emb = np.asarray(self._encoder().encode(list(self.texts(objects))), dtype=np.float32)
        return emb


@dataclass
class ExperienceContext:
    """Similarity from the agent's own exploration of ``env`` (see :mod:`ltlaux.generation.experience`).

    The exploration runs once, lazily, with ``explore_steps`` steps and ``seed``; or pass
    an :class:`~ltlaux.generation.experience.Experience` already collected. Only the observed
    propositions and transitions are used: the catalogue's zones and descriptions are
    never read.

    >>> import homegrid
    >>> env = homegrid.make()
    >>> ctx = ExperienceContext(env, explore_steps=3_000, seed=0)
    >>> cat = env.unwrapped.catalogue
    >>> v = ctx.vectors([cat["fridge"], cat["stove"], cat["bathtub"]])
    >>> bool((v[0] @ v[1]) > 0.5 > (v[0] @ v[2])), ctx.steps_used
    (True, 3000)
    """

    env: Any = None
    explore_steps: int = DEFAULT_EXPLORE_STEPS
    seed: int = 0
    gamma: float = DEFAULT_SR_GAMMA
    horizon: int | None = 1000
    labeller: Labeller | None = None
    experience: Experience | None = None
    context_id: str = field(default="experience", init=False)

    def __post_init__(self) -> None:
        if self.env is None and self.experience is None:
            raise ConfigError("expected an environment (env=...) for context 'experience', got none")

    def collect(self) -> Experience:
        """The exploration (run on first use)."""
        if self.experience is None:
            self.experience = explore(self.env, self.explore_steps, seed=self.seed, horizon=self.horizon,
                                      labeller=self.labeller)
        return self.experience

    @property
    def steps_used(self) -> int:
        """Environment steps the exploration spent (0 before it runs)."""
        return 0 if self.experience is None else self.experience.steps

    @property
    def model_id(self) -> str:
        """What made the vectors: the successor representation and the exploration that fed it."""
        steps = self.experience.steps if self.experience is not None else self.explore_steps
        return f"successor-representation(gamma={self.gamma}, steps={steps}, seed={self.seed})"

    def texts(self, objects: Sequence[ObjectLike]) -> tuple[str, ...]:
        """The object names (nothing is embedded as text)."""
        return tuple(o.name for o in objects)

    def vectors(self, objects: Sequence[ObjectLike]) -> np.ndarray:
        """Successor-representation features of every object, ``(n, d)``."""
        return successor_features(self.collect(), [o.name for o in objects], gamma=self.gamma)


@dataclass
class HybridContext:
    """``weight * semantic + (1 - weight) * experience`` cosine similarity.

    >>> import homegrid
    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> env = homegrid.make()
    >>> sem, exp = SemanticContext(encoder=HashingEncoder()), ExperienceContext(env, explore_steps=2_000)
    >>> cat = list(env.unwrapped.catalogue)[:5]
    >>> h = HybridContext(sem, exp, weight=0.3).vectors(cat)
    >>> s, e = sem.vectors(cat), exp.vectors(cat)
    >>> bool(np.allclose(h @ h.T, 0.3 * (s @ s.T) + 0.7 * (e @ e.T), atol=1e-6))
    True
    """

    semantic: Context
    experience: ExperienceContext
    weight: float = HYBRID_WEIGHT
    context_id: str = field(default="hybrid", init=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.weight, (int, float)) and 0 <= self.weight <= 1):
            raise ConfigError(f"expected a hybrid weight between 0 and 1, got {self.weight!r}")

    @property
    def model_id(self) -> str:
        """Both parts and the weight."""
        return f"hybrid(w={self.weight}: {self.semantic.model_id} + {self.experience.model_id})"

    @property
    def steps_used(self) -> int:
        """Environment steps the experience part spent."""
        return self.experience.steps_used

    def texts(self, objects: Sequence[ObjectLike]) -> tuple[str, ...]:
        """The semantic part's texts."""
        return self.semantic.texts(objects)

    def vectors(self, objects: Sequence[ObjectLike]) -> np.ndarray:
        """The two unit vectors, scaled by ``sqrt(w)`` and ``sqrt(1 - w)``, side by side."""
        s = normalise_rows(np.asarray(self.semantic.vectors(objects), dtype=np.float64))
        e = normalise_rows(np.asarray(self.experience.vectors(objects), dtype=np.float64))
        return np.hstack([np.sqrt(self.weight) * s, np.sqrt(1.0 - self.weight) * e])


_EXPECTED = "expected a context " + ", ".join(repr(c) for c in CONTEXTS) + " or a context object"


def resolve_context(
    context: str | Context | None = None,
    *,
    encoder: Encoder | None = None,
    source: str | DescriptionSource | Callable[[str], str] | None = None,
    env: Any = None,
    seed: int = 0,
    explore_steps: int = DEFAULT_EXPLORE_STEPS,
    weight: float = HYBRID_WEIGHT,
    labeller: Labeller | None = None,
    experience: Experience | None = None,
) -> Context:
    """A context object from a name (or the object itself).

    ``experience``: an exploration already made (:func:`ltlaux.generation.experience.explore`), used by
    ``"experience"`` and ``"hybrid"`` instead of exploring ``env`` again.

    ``None`` is the default context: ``"hybrid"`` when an ``env`` is given (the best on
    the context benchmark, docs/context.md), otherwise ``source`` (default the
    descriptions) through ``encoder``: the paper's method, as before contexts existed. ``"experience"`` and ``"hybrid"`` need
    ``env`` (a Gymnasium env or a homegrid World) and explore it with ``seed``;
    ``"hybrid"``'s semantic part uses ``source`` (default the descriptions).

    >>> resolve_context(None).context_id, resolve_context("masked").context_id
    ('descriptions', 'masked')
    >>> resolve_context("poems")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a context 'descriptions', 'names', 'masked', 'experience', 'hybrid' or a context object, got 'poems'
    """
    if context is None:
        if env is not None:
            context = "hybrid"
        else:
            return SemanticContext(source, encoder)
    if isinstance(context, str):
        if context in ("descriptions", "names", "masked"):
            if source is not None and context != "descriptions":
                raise ConfigError(f"expected either context={context!r} or source=, got both")
            return SemanticContext(source if context == "descriptions" else context, encoder)
        if context in ("experience", "hybrid"):
            if env is None and experience is None:
                raise ConfigError(f"expected an environment (env=...) for context {context!r}, got none")
            exp = ExperienceContext(env, explore_steps=explore_steps, seed=seed, labeller=labeller,
                                    experience=experience)
            if context == "experience":
                return exp
            return HybridContext(SemanticContext(source, encoder), exp, weight=weight)
        raise ConfigError(f"{_EXPECTED}, got {context!r}")
    if isinstance(context, Context):
        return context
    raise ConfigError(f"{_EXPECTED}, got {type(context).__name__}")


def zone_fidelity(tasks: Sequence[Any], catalogue: Sequence[ObjectLike]) -> float:
    """Share of swapped-in objects that lie in the zone of the object they replace.

    ``tasks`` are :class:`~ltlaux.generation.tasks.AuxTask` objects (their ``swaps``); ``nan``
    when there is no swap or an object of a swap has no zone.

    >>> from types import SimpleNamespace as O
    >>> cat = [O(name="pot", zone="kitchen"), O(name="pan", zone="kitchen"), O(name="soap", zone="bath")]
    >>> zone_fidelity([O(swaps=(("pot", "pan"),)), O(swaps=(("pot", "soap"),))], cat)
    0.5
    """
    zone = {o.name: (getattr(o, "zone", None) or None) for o in catalogue}
    pairs = [(a, b) for t in tasks for a, b in t.swaps]
    if not pairs or any(zone.get(a) is None or zone.get(b) is None for a, b in pairs):
        return float("nan")
    return sum(zone[a] == zone[b] for a, b in pairs) / len(pairs)
