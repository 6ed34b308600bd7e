"""The objects file: one TOML file of objects (propositions), zones and walls, read with positions.

::

    [zones]                 # optional: zone-grid character = zone name
    k = "kitchen"

    [[object]]
    name = "fridge"         # a lowercase identifier: the proposition
    letter = "F"            # the one-letter alias drawn on the map (A-Z, a-z), unique
    zone = "kitchen"
    description = "A fridge is ..."
    cells = [[1, 3]]        # optional: cells besides those carrying the letter on the map

    walls = [[2, 0, 3, 0]]  # optional, top level: walls between two side-by-side cells

An object without ``letter`` is placed by its ``cells`` only (so a house may have more
than 52 objects); such objects may share a cell with any other object, which gives
that cell a label of several propositions. At most one object *with* a letter per cell
(the map shows one letter a cell).

The file is parsed with :mod:`tomllib` (never evaluated); every error names the
file, line and column.

>>> entries, zones = parse_catalogue('[[object]]\\nname = "fridge"\\nletter = "F"\\n'
...                                  'zone = "kitchen"\\ndescription = "Cold."\\n')
>>> entries[0].name, entries[0].letter, zones
('fridge', 'F', ())
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from typing import Any

from homegrid.errors import CatalogueError
from homegrid.grid import BOM

__all__ = ["Entry", "ObjectsFile", "OBJECT_KEYS", "parse_catalogue", "parse_objects_file"]

_IDENT = re.compile(r"[a-z][a-z0-9_]*\Z")
#: Lowercase words a formula reads as constants or operators, never as an object (``F(bed & F true)``
#: is ``F bed``): refused as object names.
RESERVED_NAMES = ("false", "true", "xor")
_LETTER = re.compile(r"[A-Za-z]\Z")
_KEY = re.compile(r"""\s*("[^"]*"|'[^']*'|[A-Za-z0-9_-]+)\s*=\s*""")
_HEADER = re.compile(r"\s*(\[\[?)\s*([A-Za-z0-9_.\"' -]+?)\s*\]\]?")
_TOML_POS = re.compile(r"^(.*) \(at line (\d+), column (\d+)\)$")
OBJECT_KEYS = ("name", "letter", "zone", "description", "cells")
REQUIRED_KEYS = ("name", "letter", "zone", "description")
TOP_LEVEL_KEYS = ("zones", "object", "walls")


@dataclass(frozen=True)
class Entry:
    """One ``[[object]]`` as read from the file, with the positions of its keys.

    ``letter`` is ``""`` for an object placed by its ``cells`` only.

    >>> text = '[[object]]\\nname = "cup"\\nletter = "C"\\nzone = "kitchen"\\ndescription = "A cup."\\n'
    >>> (entry,), _zones = parse_catalogue(text, source="objects.toml")
    >>> entry.name, entry.letter, entry.zone, entry.cells, entry.where["zone"]
    ('cup', 'C', 'kitchen', (), 'objects.toml:4:8')
    """

    name: str
    letter: str
    zone: str
    description: str
    cells: tuple[tuple[int, int], ...]
    where: dict[str, str]


@dataclass(frozen=True)
class ObjectsFile:
    """Everything an objects file declares: entries, zones and walls between cells.

    ``walls`` holds ``((x1, y1), (x2, y2))`` pairs as written; ``wall_where[i]`` is the
    ``file:line:col`` of wall ``i``.

    >>> f = parse_objects_file('walls = [[0, 0, 1, 0]]\\n[[object]]\\nname = "cup"\\nletter = "C"\\n'
    ...                        'zone = "kitchen"\\ndescription = "A cup."\\n', source="o.toml")
    >>> f.walls, f.wall_where
    ((((0, 0), (1, 0)),), ('o.toml:1:10',))
    """

    entries: tuple[Entry, ...]
    zones: tuple[tuple[str, str], ...]
    walls: tuple[tuple[tuple[int, int], tuple[int, int]], ...] = ()
    wall_where: tuple[str, ...] = ()


def _locate(text: str, source: str) -> dict[tuple[Any, ...], str]:
    """Map (table, key) to ``file:line:col`` of each key's value, by a light line scan.

    Tables are ``()`` (top level), ``("zones",)`` and ``("object", i)``; the header of a
    table has the key ``None``. Positions only decorate messages; tomllib does the parsing.
    """
    where: dict[tuple[Any, ...], str] = {}
    table: tuple[Any, ...] = ()
    objects = -1
    in_multiline: str | None = None
    for number, line in enumerate(text.split("\n"), start=1):
        if in_multiline is not None:
            if in_multiline in line:
                in_multiline = None
            continue
        header = _HEADER.match(line)
        if header and not _KEY.match(line):
            name = header.group(2).strip().strip("\"'")
            if header.group(1) == "[[" and name == "object":
                objects += 1
                table = ("object", objects)
            else:
                table = (name,)
            where.setdefault((*table, None), f"{source}:{number}:{header.start(1) + 1}")
            continue
        key = _KEY.match(line)
        if key and not line.lstrip().startswith("#"):
            name = key.group(1).strip("\"'")
            where.setdefault((*table, name), f"{source}:{number}:{key.end() + 1}")
            where.setdefault((*table, "@key", name), f"{source}:{number}:{key.start(1) + 1}")
            rest = line[key.end():]
            for quote in ('"""', "'''"):
                if rest.startswith(quote) and quote not in rest[3:]:
                    in_multiline = quote
    return where


def _toml(text: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = _TOML_POS.match(str(exc))
        if match is None:
            raise CatalogueError(f"expected valid TOML, got {str(exc)!r} at {source}:1:1") from None
        msg, line, col = match.groups()
        raise CatalogueError(
            f"expected valid TOML, got {msg.lower()!r} at {source}:{line}:{col}"
        ) from None


def _kind(value: Any) -> str:
    names = {bool: "boolean", int: "integer", float: "float", str: "string",
             list: "array", dict: "table"}
    return f"{names.get(type(value), type(value).__name__)} {value!r}"


def _where(where: dict[tuple[Any, ...], str], *key: Any, source: str) -> str:
    for probe in (key, (*key[:-1], None), ("object", None)):
        if probe in where:
            return where[probe]
    return f"{source}:1:1"


def _zones(data: dict[str, Any], where: dict[tuple[Any, ...], str], source: str) -> tuple[tuple[str, str], ...]:
    raw = data.get("zones", {})
    if not isinstance(raw, dict):
        raise CatalogueError(f"expected a table [zones], got {_kind(raw)} at {_where(where, 'zones', source=source)}")
    seen: dict[str, str] = {}
    for char, zone in raw.items():
        at = _where(where, "zones", "@key", char, source=source)
        if not _LETTER.match(char):
            raise CatalogueError(f"expected a zone character (one letter A-Z or a-z), got {char!r} at {at}")
        at = _where(where, "zones", char, source=source)
        if not isinstance(zone, str) or not _IDENT.match(zone):
            raise CatalogueError(f"expected a zone name (a lowercase identifier), got {_kind(zone)} at {at}")
        if zone in seen.values():
            raise CatalogueError(f"expected a zone declared once, got {zone!r} again at {at}")
        seen[char] = zone
    return tuple(seen.items())


def _string(obj: dict[str, Any], key: str, index: int, where: dict[tuple[Any, ...], str], source: str) -> str:
    at = _where(where, "object", index, key, source=source)
    if key not in obj:
        at = _where(where, "object", index, None, source=source)
        raise CatalogueError(f"expected key {key!r} in object {index + 1}, got no such key at {at}")
    value = obj[key]
    if not isinstance(value, str):
        raise CatalogueError(f"expected a string for {key!r}, got {_kind(value)} at {at}")
    return value


def _cells(obj: dict[str, Any], index: int, where: dict[tuple[Any, ...], str], source: str) -> tuple[tuple[int, int], ...]:
    raw = obj.get("cells", [])
    at = _where(where, "object", index, "cells", source=source)
    ok = isinstance(raw, list) and all(
        isinstance(c, list) and len(c) == 2 and all(type(v) is int and v >= 0 for v in c) for c in raw
    )
    if not ok:
        raise CatalogueError(f"expected cells as a list of [x, y] pairs of integers >= 0, got {_kind(raw)} at {at}")
    return tuple((int(c[0]), int(c[1])) for c in raw)


def _entry(obj: Any, index: int, zones: tuple[str, ...], where: dict[tuple[Any, ...], str], source: str,
           require_descriptions: bool = True) -> Entry:
    if not isinstance(obj, dict):
        raise CatalogueError(f"expected an [[object]] table, got {_kind(obj)} at {_where(where, 'object', None, source=source)}")
    for key in obj:
        if key not in OBJECT_KEYS:
            at = _where(where, "object", index, "@key", key, source=source)
            raise CatalogueError(f"expected one of name, letter, zone, description, cells, got {key!r} at {at}")
    letterless = "letter" not in obj and "cells" in obj
    optional = {"letter"} if letterless else set()
    if not require_descriptions and "description" not in obj:
        optional.add("description")
    name, letter, zone, description = (
        "" if k in optional else _string(obj, k, index, where, source) for k in REQUIRED_KEYS
    )
    if not _IDENT.match(name):
        at = _where(where, "object", index, "name", source=source)
        raise CatalogueError(f"expected a name that is a lowercase identifier, got {name!r} at {at}")
    if name in RESERVED_NAMES:
        at = _where(where, "object", index, "name", source=source)
        raise CatalogueError(f"expected a name that formulas read as an object (not {', '.join(RESERVED_NAMES)}), "
                             f"got {name!r} at {at}")
    if not letterless and not _LETTER.match(letter):
        at = _where(where, "object", index, "letter", source=source)
        raise CatalogueError(f"expected a letter (one of A-Z, a-z), got {letter!r} at {at}")
    if not _IDENT.match(zone) or (zones and zone not in zones):
        at = _where(where, "object", index, "zone", source=source)
        declared = f"a zone declared in [zones] ({', '.join(zones)})" if zones else "a zone name (a lowercase identifier)"
        raise CatalogueError(f"expected {declared}, got {zone!r} at {at}")
    if require_descriptions and not description.strip():
        at = _where(where, "object", index, "description", source=source)
        raise CatalogueError(f"expected a non-empty description, got {description!r} at {at}")
    cells = _cells(obj, index, where, source)
    if letterless and not cells:
        at = _where(where, "object", index, "cells", source=source)
        raise CatalogueError(f"expected at least one cell for {name!r}, which has no letter, got cells = [] at {at}")
    keys = {k: _where(where, "object", index, k, source=source) for k in (*OBJECT_KEYS, None)}
    return Entry(name, letter, zone, description, cells, {str(k): v for k, v in keys.items()})


def _item_positions(text: str, at: str | None, source: str) -> list[str]:
    """``file:line:col`` of each inner ``[`` of the array value that starts at ``at``."""
    if at is None:
        return []
    line, col = (int(v) for v in at.rsplit(":", 2)[1:])
    lines = text.split("\n")
    out: list[str] = []
    depth = 0
    for number in range(line, len(lines) + 1):
        row = lines[number - 1]
        start = col - 1 if number == line else 0
        quoted: str | None = None
        for i in range(start, len(row)):
            ch = row[i]
            if quoted:
                quoted = None if ch == quoted else quoted
            elif ch in "\"'":
                quoted = ch
            elif ch == "#":
                break
            elif ch == "[":
                depth += 1
                if depth == 2:
                    out.append(f"{source}:{number}:{i + 1}")
            elif ch == "]":
                depth -= 1
                if depth == 0:
                    return out
    return out


def _walls(data: dict[str, Any], text: str, where: dict[tuple[Any, ...], str],
           source: str) -> tuple[tuple[tuple[tuple[int, int], tuple[int, int]], ...], tuple[str, ...]]:
    if "walls" not in data:
        return (), ()
    raw = data["walls"]
    at = _where(where, "walls", source=source)
    if not isinstance(raw, list):
        raise CatalogueError(f"expected walls as a list of [x1, y1, x2, y2] arrays, got {_kind(raw)} at {at}")
    positions = _item_positions(text, where.get(("walls",)), source)
    walls = []
    for i, item in enumerate(raw):
        item_at = positions[i] if i < len(positions) else at
        ok = isinstance(item, list) and len(item) == 4 and all(type(v) is int and v >= 0 for v in item)
        if not ok:
            raise CatalogueError(
                f"expected a wall as [x1, y1, x2, y2], four integers >= 0, got {_kind(item)} at {item_at}"
            )
        x1, y1, x2, y2 = item
        if abs(x1 - x2) + abs(y1 - y2) != 1:
            raise CatalogueError(
                "expected a wall between two side-by-side cells (one step apart), "
                f"got ({x1}, {y1}) and ({x2}, {y2}) at {item_at}"
            )
        walls.append(((x1, y1), (x2, y2)))
    return tuple(walls), tuple(positions[i] if i < len(positions) else at for i in range(len(raw)))


def parse_objects_file(text: str, source: str = "<objects>", *, require_descriptions: bool = True) -> ObjectsFile:
    """Parse an objects file: its entries, declared ``(char, zone)`` pairs and walls.

    ``require_descriptions=False`` accepts objects without a description (or an empty
    one), read as ``""``: a file whose descriptions are still to be written.

    >>> parse_objects_file('walls = [[0, 0, 2, 0]]\\n[[object]]\\nname = "cup"\\nletter = "C"\\n'
    ...                    'zone = "k"\\ndescription = "A cup."\\n', source="o.toml")
    Traceback (most recent call last):
    ...
    homegrid.errors.CatalogueError: expected a wall between two side-by-side cells (one step apart), got (0, 0) and (2, 0) at o.toml:1:10
    """
    entries, zones, data, where = _parse(text, source, require_descriptions)
    walls, wall_where = _walls(data, text.removeprefix(BOM), where, source)
    return ObjectsFile(tuple(entries), zones, walls, wall_where)


def parse_catalogue(text: str, source: str = "<objects>", *,
                    require_descriptions: bool = True) -> tuple[list[Entry], tuple[tuple[str, str], ...]]:
    """Parse an objects file into entries and the declared ``(char, zone)`` pairs.

    (:func:`parse_objects_file` also gives the walls.) ``require_descriptions=False``
    reads a missing or empty description as ``""``:

    >>> entries, _ = parse_catalogue('[[object]]\\nname = "cup"\\nletter = "C"\\nzone = "k"\\n',
    ...                              require_descriptions=False)
    >>> entries[0].description
    ''

    >>> parse_catalogue('[[object]]\\nname = "Fridge"\\nletter = "F"\\nzone = "k"\\n'
    ...                 'description = "x"\\n', source="o.toml")
    Traceback (most recent call last):
    ...
    homegrid.errors.CatalogueError: expected a name that is a lowercase identifier, got 'Fridge' at o.toml:2:8
    """
    entries, zones, _data, _where_ = _parse(text, source, require_descriptions)
    return entries, zones


def _parse(text: str, source: str, require_descriptions: bool = True) -> tuple[list[Entry], tuple[tuple[str, str], ...], dict[str, Any],
                                           dict[tuple[Any, ...], str]]:
    text = text.removeprefix(BOM)  # a UTF-8 byte-order mark is not TOML
    data = _toml(text, source)
    where = _locate(text, source)
    for key in data:
        if key not in TOP_LEVEL_KEYS:
            at = _where(where, "@key", key, source=source) if ("@key", key) in where else _where(where, key, None, source=source)
            raise CatalogueError(f"expected a table [zones], [[object]] or walls, got {key!r} at {at}")
    zones = _zones(data, where, source)
    objects = data.get("object", [])
    if not isinstance(objects, list) or not objects:
        got = "none" if objects == [] else _kind(objects)
        raise CatalogueError(f"expected at least one [[object]], got {got} at {source}:1:1")
    entries: list[Entry] = []
    names: set[str] = set()
    letters: set[str] = set()
    for index, obj in enumerate(objects):
        entry = _entry(obj, index, tuple(z for _, z in zones), where, source, require_descriptions)
        if entry.name in names:
            raise CatalogueError(f"expected a unique name, got {entry.name!r} again at {entry.where['name']}")
        if entry.letter and entry.letter in letters:
            raise CatalogueError(f"expected a unique letter, got {entry.letter!r} again at {entry.where['letter']}")
        names.add(entry.name)
        letters.add(entry.letter)
        entries.append(entry)
    return entries, zones, data, where
