"""Scaled houses keep rooms, objects and reachability, and stretch distances."""

from __future__ import annotations

import re

import pytest

import homegrid
from homegrid.errors import MapError
from homegrid.grid import parse_grid
from homegrid.scale import scale_grid, scale_map_text
from homegrid.house import default_map_path, default_objects_path


@pytest.mark.parametrize("k", [1, 2, 3])
def test_scaled_house_keeps_objects_zones_and_reachability(k):
    base = homegrid.make().unwrapped
    env = homegrid.load_map(scale_map_text(default_map_path().read_text(), k), default_objects_path().read_text())
    w = env.unwrapped.world
    assert (w.width, w.height) == (base.world.width * k, base.world.height * k)
    assert w.xy(w.start) == (base.world.xy(base.start)[0] * k, base.world.xy(base.start)[1] * k)
    dist = w.distances(w.start)
    for obj in env.unwrapped.catalogue:
        (x, y), = obj.cells
        assert (x // k, y // k) == base.catalogue[obj.name].cells[0]
        assert dist[w.cell_index(x, y)] > 0
        assert w.zone(w.cell_index(x, y)) == obj.zone


def test_distances_grow_about_k_fold():
    base = homegrid.make().unwrapped.world
    w = homegrid.load_map(scale_map_text(default_map_path().read_text(), 2),
                          default_objects_path().read_text()).unwrapped.world
    fridge0, fridge2 = base.cell_index(1, 3), w.cell_index(2, 6)
    d0, d2 = base.distances(base.start)[fridge0], w.distances(w.start)[fridge2]
    assert 2 * d0 - 2 <= d2 <= 2 * d0 + 2


def test_scale_one_is_identity_and_bad_factors_are_pinned():
    text = default_map_path().read_text()
    assert scale_map_text(text, 1) == text
    for bad in (0, -1, 1.5, True):
        with pytest.raises(MapError, match=re.escape(f"expected a scale factor that is an integer >= 1, got {bad!r}")):
            scale_grid(parse_grid("#@#\n"), bad)
