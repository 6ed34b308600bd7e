"""Minigrid ids need no ``minigrid:`` prefix; ObjectsRoom-v0 places its five objects anew every reset."""

from __future__ import annotations

import subprocess
import sys

import numpy as np


def test_a_minigrid_id_imports_the_package_that_registers_it() -> None:
    code = ("import sys; from ltlaux.envs.loading import make_env; assert 'minigrid' not in sys.modules; "
            "env = make_env('MiniGrid-Empty-5x5-v0'); print(type(env.unwrapped).__name__, 'minigrid' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["EmptyEnv", "True"]


def test_objects_room_places_every_object_anew_and_the_labeller_names_them() -> None:
    from ltlaux.envs.loading import make_env
    from ltlaux.envs.minigrid import minigrid_labeller
    from ltlaux.envs.minigrid_rooms import OBJECTS

    env = make_env("ltlaux.envs.minigrid_rooms:ObjectsRoom-v0")
    layouts, names = set(), set()
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        u = env.unwrapped
        layouts.add(tuple(sorted((o.color + "_" + o.type, o.cur_pos) for o in u.grid.grid
                                 if o is not None and o.type != "wall")))
        for _ in range(30):
            obs, reward, terminated, truncated, info = env.step(int(rng.integers(3)))
            names |= minigrid_labeller(obs, info, reward, terminated)
            assert reward == 0 and not terminated
        obs, _ = env.reset()
    assert len(layouts) == 20                                    # a new layout every reset
    assert all(len(layout) == len(OBJECTS) for layout in layouts)
    assert {f"{c}_{k}" for k, c in OBJECTS} <= names              # every object faced at some point
