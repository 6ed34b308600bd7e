"""Object names a formula would read as something else are refused where they are written."""

from __future__ import annotations

import pytest

from homegrid.errors import CatalogueError
from homegrid.objects_file import RESERVED_NAMES, parse_catalogue


@pytest.mark.parametrize("name", RESERVED_NAMES)
def test_reserved_words_are_not_object_names(name):
    text = f'[[object]]\nname = "{name}"\nletter = "A"\nzone = "k"\ndescription = "x"\n'
    with pytest.raises(CatalogueError) as err:
        parse_catalogue(text, source="o.toml")
    assert str(err.value) == (f"expected a name that formulas read as an object (not false, true, xor), got "
                              f"{name!r} at o.toml:2:8")


def test_spot_reads_them_as_constants_or_operators():
    """Why: as an object, 'true' would vanish from the task (the reason for the rule)."""
    import automata

    assert str(automata.parse("F(bed & F true)")) == "Fbed"
    assert str(automata.parse("F(bed & F truth)")) == "F(bed & Ftruth)"
