"""The object catalogue: the objects (propositions) of a house, with their letters, zones and descriptions.

A :class:`Catalogue` is a sequence of :class:`ObjectSpec` that can also be read by name;
:func:`format_catalogue` writes one as the objects file that
:mod:`homegrid.objects_file` reads.

>>> cat = Catalogue([ObjectSpec("fridge", "F", "kitchen", "Cold.")])
>>> cat.names, cat["fridge"].zone, cat.by_letter("F").name
(('fridge',), 'kitchen', 'fridge')
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, overload

from homegrid._moved import moved_to

if TYPE_CHECKING:
    from homegrid.objects_file import Entry

__all__ = ["Catalogue", "ObjectSpec", "format_catalogue"]


@dataclass(frozen=True)
class ObjectSpec:
    """One object of the house: a proposition with its alias, zone, description and cells.

    >>> ObjectSpec("fridge", "F", "kitchen", "Cold.", ((1, 3),)).cells
    ((1, 3),)
    """

    name: str
    letter: str
    zone: str
    description: str
    cells: tuple[tuple[int, int], ...] = ()

    @property
    def has_letter(self) -> bool:
        """Whether the object has a one-letter alias on the map (``letter != ""``).

        >>> ObjectSpec("mail", "", "office", "Letters.", ((7, 4),)).has_letter
        False
        """
        return bool(self.letter)


class Catalogue(Sequence[ObjectSpec]):
    """An ordered, immutable collection of :class:`ObjectSpec`, indexed by position or name.

    >>> cat = Catalogue([ObjectSpec("fridge", "F", "kitchen", "Cold."),
    ...                  ObjectSpec("bed", "B", "bedroom", "Soft.")])
    >>> cat.names, cat.zones, cat["bed"].letter, "fridge" in cat, len(cat)
    (('fridge', 'bed'), ('kitchen', 'bedroom'), 'B', True, 2)
    """

    def __init__(self, objects: Sequence[ObjectSpec]) -> None:
        self._objects = tuple(objects)
        self._by_name = {o.name: o for o in self._objects}
        self._by_letter = {o.letter: o for o in self._objects if o.letter}

    @property
    def names(self) -> tuple[str, ...]:
        """Object names (propositions) in catalogue order.

        >>> Catalogue([ObjectSpec("fridge", "F", "kitchen", "Cold.")]).names
        ('fridge',)
        """
        return tuple(o.name for o in self._objects)

    @property
    def letters(self) -> tuple[str, ...]:
        """One-letter aliases, in catalogue order (``""`` for an object without one).

        >>> Catalogue([ObjectSpec("fridge", "F", "kitchen", "Cold.")]).letters
        ('F',)
        """
        return tuple(o.letter for o in self._objects)

    @property
    def descriptions(self) -> tuple[str, ...]:
        """Descriptions, in catalogue order.

        >>> Catalogue([ObjectSpec("fridge", "F", "kitchen", "Cold.")]).descriptions
        ('Cold.',)
        """
        return tuple(o.description for o in self._objects)

    @property
    def zones(self) -> tuple[str, ...]:
        """Distinct zones, in order of first appearance.

        >>> Catalogue([ObjectSpec("fridge", "F", "kitchen", "Cold.")]).zones
        ('kitchen',)
        """
        return tuple(dict.fromkeys(o.zone for o in self._objects))

    def by_letter(self, letter: str) -> ObjectSpec:
        """The object whose alias is ``letter``.

        >>> Catalogue([ObjectSpec("fridge", "F", "kitchen", "")]).by_letter("F").name
        'fridge'
        """
        return self._by_letter[letter]

    def keys(self) -> tuple[str, ...]:
        """Object names, as a mapping from name to object would give them (same as :attr:`names`).

        >>> Catalogue([ObjectSpec("fridge", "F", "kitchen", "")]).keys()
        ('fridge',)
        """
        return self.names

    def values(self) -> tuple[ObjectSpec, ...]:
        """The objects in catalogue order (``catalogue[name]`` for every name of :meth:`keys`).

        >>> [o.letter for o in Catalogue([ObjectSpec("fridge", "F", "kitchen", "")]).values()]
        ['F']
        """
        return self._objects

    def items(self) -> tuple[tuple[str, ObjectSpec], ...]:
        """``(name, object)`` pairs in catalogue order.

        >>> [(n, o.zone) for n, o in Catalogue([ObjectSpec("fridge", "F", "kitchen", "")]).items()]
        [('fridge', 'kitchen')]
        """
        return tuple((o.name, o) for o in self._objects)

    def get(self, name: str, default: Any = None) -> Any:
        """The object called ``name``, or ``default``.

        >>> Catalogue([ObjectSpec("fridge", "F", "kitchen", "")]).get("sofa") is None
        True
        """
        return self._by_name.get(name, default)

    def in_zone(self, zone: str) -> tuple[ObjectSpec, ...]:
        """The objects of one zone, in catalogue order.

        >>> len(Catalogue([ObjectSpec("fridge", "F", "kitchen", "")]).in_zone("kitchen"))
        1
        """
        return tuple(o for o in self._objects if o.zone == zone)

    @overload
    def __getitem__(self, key: int) -> ObjectSpec: ...
    @overload
    def __getitem__(self, key: str) -> ObjectSpec: ...
    @overload
    def __getitem__(self, key: slice) -> tuple[ObjectSpec, ...]: ...
    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str):
            return self._by_name[key]
        return self._objects[key]

    def __len__(self) -> int:
        return len(self._objects)

    def __iter__(self) -> Iterator[ObjectSpec]:
        return iter(self._objects)

    def __contains__(self, item: object) -> bool:
        if isinstance(item, str):
            return item in self._by_name
        return item in self._objects

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Catalogue) and self._objects == other._objects

    def __hash__(self) -> int:
        return hash(self._objects)

    def __repr__(self) -> str:
        return f"Catalogue({len(self)} objects, zones={self.zones})"


def format_catalogue(catalogue: Catalogue | Sequence[Entry], zones: Sequence[tuple[str, str]] = (),
                     walls: Sequence[tuple[tuple[int, int], tuple[int, int]]] = ()) -> str:
    """Print a catalogue (and walls) as TOML that :func:`parse_objects_file` reads back.

    ``catalogue`` is a :class:`Catalogue` or the entries :func:`parse_catalogue` returns,
    so ``format_catalogue(*parse_catalogue(text))`` gives ``text`` back when it is written
    the way this function writes. The cells of an object with a letter are omitted: they
    come from the letters on the map. An object without a letter keeps its ``cells``.

    >>> from homegrid.objects_file import parse_catalogue
    >>> text = ('[zones]\\nk = "kitchen"\\n\\n[[object]]\\nname = "cup"\\nletter = "C"\\nzone = "kitchen"\\n'
    ...         'description = "A cup."\\n\\n[[object]]\\nname = "mat"\\nzone = "kitchen"\\n'
    ...         'description = "A mat."\\ncells = [[1, 2]]\\n')
    >>> format_catalogue(*parse_catalogue(text)) == text
    True

    >>> cat = Catalogue([ObjectSpec("mail", "", "office", "Letters.", ((7, 4),))])
    >>> print(format_catalogue(cat, walls=[((2, 0), (3, 0))]))
    walls = [[2, 0, 3, 0]]
    <BLANKLINE>
    [[object]]
    name = "mail"
    zone = "office"
    description = "Letters."
    cells = [[7, 4]]
    <BLANKLINE>

    >>> cat = Catalogue([ObjectSpec("fridge", "F", "kitchen", 'A "cold" box.')])
    >>> [e.description for e in parse_catalogue(format_catalogue(cat))[0]]
    ['A "cold" box.']
    """
    parts: list[str] = []
    if walls:
        parts.append("walls = [" + ", ".join(f"[{a}, {b}, {c}, {d}]" for (a, b), (c, d) in walls) + "]\n")
    if zones:
        parts.append("[zones]\n" + "".join(f"{c} = {json.dumps(z)}\n" for c, z in zones))
    for o in catalogue:
        letter = f"letter = {json.dumps(o.letter)}\n" if o.letter else ""
        cells = "" if o.letter else "cells = [" + ", ".join(f"[{x}, {y}]" for x, y in o.cells) + "]\n"
        parts.append(
            "[[object]]\n"
            f"name = {json.dumps(o.name)}\n{letter}"
            f"zone = {json.dumps(o.zone)}\ndescription = {json.dumps(o.description, ensure_ascii=False)}\n"
            f"{cells}"
        )
    return "\n".join(parts)


#: Names that moved to :mod:`homegrid.objects_file`; ``homegrid.catalogue.<name>`` works for one release.
_MOVED = ("Entry", "ObjectsFile", "OBJECT_KEYS", "REQUIRED_KEYS", "TOP_LEVEL_KEYS", "parse_catalogue",
          "parse_objects_file")
__getattr__ = moved_to("homegrid.catalogue", "homegrid.objects_file", _MOVED)
