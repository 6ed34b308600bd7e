"""parse_catalogue and format_catalogue are inverses on the shipped objects files."""

from __future__ import annotations

from pathlib import Path

import pytest

from homegrid.catalogue import format_catalogue
from homegrid.objects_file import parse_catalogue

DATA = Path(__file__).resolve().parents[2] / "homegrid" / "data"


def _plain(entries):
    return [(e.name, e.letter, e.zone, e.description, e.cells) for e in entries]


@pytest.mark.parametrize("name", ["house_objects.toml", "office_objects.toml"])
def test_format_then_parse_gives_the_entries_and_zones_back(name):
    entries, zones = parse_catalogue((DATA / name).read_text(), source=name)
    text = format_catalogue(entries, zones)
    again, zones_again = parse_catalogue(text)
    assert _plain(again) == _plain(entries) and zones_again == zones
    assert format_catalogue(again, zones_again) == text   # and the text is a fixed point
