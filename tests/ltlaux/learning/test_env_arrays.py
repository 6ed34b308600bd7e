"""The learner's dynamics arrays agree with the Gymnasium environment (the source of truth)."""

from __future__ import annotations

from hypothesis import given, settings

import homegrid
from ltlaux.learning.sources import world_of
from tests.strategies import learn_small_maps


def _check(env):
    raw = env.unwrapped
    world = world_of(env)
    obs, info = raw.reset(seed=0)
    assert obs == world.start
    assert frozenset(info["propositions"]) == world.letters[world.label_id[world.start]]
    checked = 0
    for s in range(world.num_cells):
        if not world.is_floor[s]:
            continue
        for a in range(4):
            raw.reset(options={"start": s})
            obs, _, _, _, info = raw.step(a)
            assert obs == world.next_cell[s, a], (s, a)
            assert frozenset(info["propositions"]) == world.letters[world.label_id[obs]], (s, a)
            checked += 1
    return checked


def test_default_house_arrays_match_env_step():
    env = homegrid.make()
    assert _check(env) == 4 * int(env.unwrapped.world.is_floor.sum())


@settings(max_examples=15)
@given(learn_small_maps())
def test_small_map_arrays_match_env_step(case):
    text, toml, _ = case
    assert _check(homegrid.load_map(text, toml)) > 0
