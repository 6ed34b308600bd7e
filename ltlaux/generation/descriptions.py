"""Where the text that is embedded for each object comes from.

Four sources, all :class:`DescriptionSource` objects:

- :data:`CATALOGUE` (the default): the object's ``description`` from the catalogue;
- :data:`NAMES`: the name alone, underscores read as spaces (the paper's ablation);
- :data:`MASKED`: the catalogue's description with every room word masked by
  :func:`mask_zones` (every zone name of the catalogue and the common synonyms in
  :data:`ZONE_SYNONYMS` become ``"room"``): an ablation that measures how much of the
  clustering comes from descriptions that name their room;
- :meth:`DescriptionSource.from_callable`: any user function ``name -> description``,
  for instance a call to a language model. Its answers are memoised in the process and,
  when it is given a ``source_id``, stored in the :class:`~ltlaux.generation.embeddings.EmbeddingCache`
  next to the embeddings (so a slow model is asked once per object). Without a
  ``source_id`` nothing is written to disk: a changed function must not be served stale
  descriptions.

Objects are anything with ``name``, ``zone`` and ``description`` attributes
(:class:`ObjectLike`), such as ``homegrid.ObjectSpec``.

>>> from types import SimpleNamespace as O
>>> fridge = O(name="fridge", zone="kitchen", description="A tall cold box for food.")
>>> describe([fridge], "descriptions")
('A tall cold box for food.',)
>>> describe([O(name="kitchen_cabinet", zone="kitchen", description="")], "names")
('kitchen cabinet',)
>>> describe([fridge], lambda name: f"the {name}")
('the fridge',)
>>> describe([O(name="sink", zone="kitchen", description="The kitchen sink, by the bathroom.")], "masked")
('The room sink, by the room.',)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
import re
from typing import Protocol, runtime_checkable

from ltlaux.generation.embeddings import EmbeddingCache
from ltlaux.errors import ConfigError

__all__ = [
    "CATALOGUE",
    "MASKED",
    "NAMES",
    "ZONE_SYNONYMS",
    "DescriptionSource",
    "ObjectLike",
    "describe",
    "mask_zones",
    "masked_source",
    "resolve_source",
    "zone_words",
]


@runtime_checkable
class ObjectLike(Protocol):
    """An environment object as ltlaux needs it: a proposition name, a zone, a description.

    HomeGrid's catalogue entries are object-like, and so is any object with the three
    attributes (the protocol is checked at run time):

    >>> import homegrid
    >>> from types import SimpleNamespace as O
    >>> isinstance(homegrid.load_house().catalogue[0], ObjectLike)
    True
    >>> isinstance(O(name="sofa", zone="living_room", description="A soft couch."), ObjectLike)
    True
    >>> isinstance(O(name="sofa"), ObjectLike)
    False
    """

    @property
    def name(self) -> str: ...

    @property
    def zone(self) -> str: ...

    @property
    def description(self) -> str: ...


@dataclass(eq=False)
class DescriptionSource:
    """A named rule that gives the text to embed for an object.

    ``fn`` receives the object; ``source_id`` names the rule in caches and reports;
    ``persist`` says whether answers may be stored on disk; ``memoise`` whether they are
    kept in the process by object name (only for user callables, which see the name
    alone: the built-in sources read each object afresh). ``bind``, if given, makes the
    source for a whole catalogue (:meth:`for_catalogue`; the masked source uses it to
    learn every zone name of the catalogue).

    >>> src = DescriptionSource.from_callable(str.upper, source_id="upper")
    >>> from types import SimpleNamespace as O
    >>> src(O(name="sink", zone="kitchen", description="")), src.source_id
    ('SINK', 'upper')
    """

    source_id: str
    fn: Callable[[ObjectLike], str]
    persist: bool = False
    memoise: bool = False
    bind: Callable[[Sequence[ObjectLike]], "DescriptionSource"] | None = field(default=None, repr=False)
    _memo: dict[str, str] = field(default_factory=dict, repr=False)

    def __call__(self, obj: ObjectLike, cache: EmbeddingCache | None = None) -> str:
        name = obj.name
        if self.memoise and name in self._memo:
            return self._memo[name]
        text = None
        if self.persist and cache is not None:
            text = cache.get_description(self.source_id, name)
        if text is None:
            text = self.fn(obj)
            if not isinstance(text, str) or not text.strip():
                raise ConfigError(
                    f"expected a non-empty description string for {name!r} from source "
                    f"{self.source_id!r}, got {text!r}"
                )
            if self.persist and cache is not None:
                cache.put_description(self.source_id, name, text)
        if self.memoise:
            self._memo[name] = text
        return text

    def for_catalogue(self, objects: Sequence[ObjectLike]) -> "DescriptionSource":
        """The source to use for the objects of one catalogue (``self`` unless it has a ``bind``).

        >>> from types import SimpleNamespace as O
        >>> CATALOGUE.for_catalogue([]) is CATALOGUE
        True
        >>> MASKED.for_catalogue([O(name="rake", zone="garden_shed", description="")]).fn(
        ...     O(name="rake", zone="garage", description="A rake from the garden shed."))
        'A rake from the room.'
        """
        return self if self.bind is None else self.bind(objects)

    @classmethod
    def from_callable(cls, fn: Callable[[str], str], source_id: str | None = None) -> "DescriptionSource":
        """Wrap a user function ``name -> description``; persisted on disk only with a ``source_id``.

        >>> DescriptionSource.from_callable(lambda n: n).persist
        False
        """
        sid = source_id or f"callable:{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"
        return cls(source_id=sid, fn=lambda obj: fn(obj.name), persist=source_id is not None, memoise=True)


def _catalogue_text(obj: ObjectLike) -> str:
    text = getattr(obj, "description", "") or ""
    return text if text.strip() else _name_text(obj)


def _name_text(obj: ObjectLike) -> str:
    return obj.name.replace("_", " ")


CATALOGUE = DescriptionSource("catalogue", _catalogue_text)
"""The catalogue's descriptions (an empty description falls back to the name)."""

NAMES = DescriptionSource("names", _name_text)
"""The object names with underscores as spaces: the paper's names-only ablation."""

ZONE_SYNONYMS: dict[str, tuple[str, ...]] = {
    "kitchen": ("kitchen", "kitchenette", "scullery", "pantry"),
    "bathroom": ("bathroom", "bath room", "washroom", "restroom", "lavatory", "powder room", "shower room"),
    "living_room": ("living room", "lounge", "sitting room", "family room", "front room", "drawing room",
                    "living area"),
    "bedroom": ("bedroom", "bed room", "bedchamber", "guest room", "sleeping room"),
    "dining_room": ("dining room", "dining area"),
    "garage": ("garage", "carport"),
    "garden": ("garden", "yard", "backyard", "back yard", "front yard"),
    "laundry": ("laundry room", "utility room", "laundry area"),
    "home_office": ("home office", "office", "study"),
    "balcony": ("balcony", "terrace", "veranda"),
    "hallway": ("hallway", "corridor", "entryway", "entrance hall"),
    "classroom": ("classroom", "class room"),
    "library": ("library",),
    "cafeteria": ("cafeteria", "canteen", "lunchroom", "dining hall"),
    "science_lab": ("science lab", "laboratory", "lab"),
    "staff_room": ("staff room", "staffroom", "teachers' lounge", "teachers lounge"),
}
"""Room words masked by :func:`mask_zones`, by zone: the zone's name and its common synonyms."""

_MASK = "room"


def _zone_pattern(words: Iterable[str]) -> re.Pattern[str]:
    """One case-insensitive pattern for the words (longest first), any of space/_/- between parts, plural s."""
    alts = []
    for w in sorted({w.strip().lower() for w in words if w.strip()}, key=len, reverse=True):
        parts = [re.escape(p) for p in re.split(r"[\s_-]+", w) if p]
        alts.append(r"[\s_-]+".join(parts))
    return re.compile(r"(?<![A-Za-z0-9])(?:" + "|".join(alts) + r")(?:e?s|'s)?(?![A-Za-z0-9])", re.IGNORECASE)


def zone_words(zones: Iterable[str]) -> tuple[str, ...]:
    """The words that name the given zones: each zone's name, each word of a multi-word name, its synonyms.

    >>> zone_words(["home_office"])
    ('home office', 'home', 'office', 'study')
    >>> zone_words(["attic"])
    ('attic',)
    """
    out: list[str] = []
    for z in zones:
        parts = [p for p in re.split(r"[\s_-]+", z.strip().lower()) if p]
        if not parts:
            continue
        out.append(" ".join(parts))
        if len(parts) > 1:
            out.extend(parts)
        out.extend(ZONE_SYNONYMS.get("_".join(parts), ()))
    return tuple(dict.fromkeys(out))


_DEFAULT_WORDS = tuple(w for ws in ZONE_SYNONYMS.values() for w in ws)
_DEFAULT_PATTERN = _zone_pattern(_DEFAULT_WORDS)


def mask_zones(text: str, zones: Iterable[str] = (), keep: Iterable[str] = ()) -> str:
    """``text`` with every room word replaced by ``"room"``.

    Room words are the words of :data:`ZONE_SYNONYMS` and, for the given ``zones`` (zone
    names), :func:`zone_words`: the name, each word of a multi-word name and its
    synonyms; ``_``, ``-`` and spaces match each other, case-insensitively, with plurals
    (``kitchens``) and possessives (``kitchen's``). Occurrences of the phrases in
    ``keep`` (an object's own name) are left as they are.

    >>> mask_zones("Kitchen cabinets in the kitchen's corner, not in the living-room or lounges.")
    'room cabinets in the room corner, not in the room or room.'
    >>> mask_zones("A rake in the garden shed.", zones=["garden_shed"])
    'A rake in the room.'
    >>> mask_zones("The garden hose waters the garden from the home office.", zones=["garden", "home_office"],
    ...            keep=["garden_hose"])
    'The garden hose waters the room from the room.'
    """
    words = _DEFAULT_WORDS + zone_words(zones)
    pattern = _zone_pattern(words) if zones else _DEFAULT_PATTERN
    kept = [k for k in keep if k.strip()]
    if not kept:
        return pattern.sub(_MASK, text)
    protect = _zone_pattern(kept)
    pieces, last = [], 0
    for m in protect.finditer(text):
        pieces.append(pattern.sub(_MASK, text[last:m.start()]))
        pieces.append(m.group(0))
        last = m.end()
    pieces.append(pattern.sub(_MASK, text[last:]))
    return "".join(pieces)


def masked_source(zones: Iterable[str] = ()) -> DescriptionSource:
    """The catalogue's descriptions masked by :func:`mask_zones` with ``zones`` and each object's own zone.

    :func:`describe` binds it to the whole catalogue, so every zone name of the
    catalogue is masked in every description; a word of the object's own name is never
    masked (``garden hose`` stays in the description of ``garden_hose``).

    >>> from types import SimpleNamespace as O
    >>> masked_source(["attic"]).fn(O(name="box", zone="garage", description="From the attic to the garage."))
    'From the room to the room.'
    """
    zs = tuple(dict.fromkeys(zones))
    return DescriptionSource(
        "masked",
        lambda obj: mask_zones(_catalogue_text(obj), zs + ((obj.zone,) if obj.zone else ()), keep=(obj.name,)),
        bind=lambda objects: masked_source(zs + tuple(o.zone for o in objects if getattr(o, "zone", None))),
    )


MASKED = masked_source()
"""The catalogue's descriptions with every room word (zone names and synonyms) masked as ``"room"``."""

_ALIASES = {"descriptions": CATALOGUE, "description": CATALOGUE, "catalogue": CATALOGUE, "names": NAMES,
            "name": NAMES, "masked": MASKED}
_EXPECTED = "expected a description source 'descriptions', 'names', 'masked' or a callable"


def resolve_source(source: str | DescriptionSource | Callable[[str], str] | None) -> DescriptionSource:
    """Turn ``None``/``"descriptions"``/``"names"``/``"masked"``/a callable into a :class:`DescriptionSource`.

    >>> resolve_source(None) is CATALOGUE, resolve_source("names") is NAMES, resolve_source("masked") is MASKED
    (True, True, True)
    >>> resolve_source("poems")
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected a description source 'descriptions', 'names', 'masked' or a callable, got 'poems'
    """
    if source is None:
        return CATALOGUE
    if isinstance(source, DescriptionSource):
        return source
    if isinstance(source, str):
        if source in _ALIASES:
            return _ALIASES[source]
        raise ConfigError(f"{_EXPECTED}, got {source!r}")
    if callable(source):
        return DescriptionSource.from_callable(source)
    raise ConfigError(f"{_EXPECTED}, got {source!r}")


def describe(
    objects: Iterable[ObjectLike],
    source: str | DescriptionSource | Callable[[str], str] | None = None,
    cache: EmbeddingCache | None = None,
) -> tuple[str, ...]:
    """The text to embed for every object, in order.

    >>> from types import SimpleNamespace as O
    >>> describe([O(name="bath_towel", zone="bathroom", description="")])
    ('bath towel',)
    """
    objects = list(objects)
    src = resolve_source(source).for_catalogue(objects)
    return tuple(src(obj, cache) for obj in objects)
