"""``CategoricalImage``: Minigrid's image declared categorical, its values and labels unchanged,
read one-hot by the deep learner's default features."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from ltlaux.envs.loading import make_env
from ltlaux.envs.minigrid import CODE_SIZES, CategoricalImage, minigrid_labeller
from ltlaux.errors import ConfigError
from ltlaux.learning.deep.features import MultiOneHot, features_for

ROOM = "ltlaux.envs.minigrid_rooms:ObjectsRoom-v0"


def test_the_code_sizes_are_minigrids_own() -> None:
    from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX, STATE_TO_IDX

    assert CODE_SIZES == (len(OBJECT_TO_IDX), len(COLOR_TO_IDX), len(STATE_TO_IDX))


@pytest.mark.parametrize("image_only", [False, True])
def test_the_values_and_the_labels_are_those_of_the_unwrapped_env(image_only) -> None:
    from minigrid.wrappers import ImgObsWrapper

    def envs() -> tuple[gym.Env, gym.Env]:
        plain, coded = make_env(ROOM), CategoricalImage(make_env(ROOM))
        return (ImgObsWrapper(plain), ImgObsWrapper(coded)) if image_only else (plain, coded)

    plain, coded = envs()
    space = coded.observation_space if image_only else coded.observation_space["image"]
    assert isinstance(space, gym.spaces.MultiDiscrete) and space.shape == (7, 7, 3)
    assert np.array_equal(space.nvec, np.broadcast_to(CODE_SIZES, (7, 7, 3)))
    if not image_only:
        assert set(coded.observation_space.spaces) == set(plain.observation_space.spaces)
    rng = np.random.default_rng(0)
    a, _ = plain.reset(seed=3)
    b, _ = coded.reset(seed=3)
    seen = set()
    for _ in range(300):
        act = int(rng.integers(7))
        a, ra, ta, ua, ia = plain.step(act)
        b, rb, tb, ub, ib = coded.step(act)
        img_a, img_b = (a, b) if image_only else (a["image"], b["image"])
        assert np.array_equal(img_a, img_b) and (ra, ta, ua) == (rb, tb, ub)
        assert space.contains(np.asarray(img_b).astype(np.int64))
        la, lb = minigrid_labeller(a, ia, ra, ta), minigrid_labeller(b, ib, rb, tb)
        assert la == lb
        seen |= lb
        if ta or ua:
            a, _ = plain.reset()
            b, _ = coded.reset()
    assert len(seen) >= 3                      # the walk faced or carried several objects


def test_the_deep_learners_default_features_read_every_code_one_hot() -> None:
    from minigrid.wrappers import ImgObsWrapper

    env = ImgObsWrapper(CategoricalImage(make_env(ROOM)))
    f = features_for(env.observation_space)
    assert isinstance(f, MultiOneHot) and f.dim == 49 * sum(CODE_SIZES) and f.hot == 49 * 3
    obs, _ = env.reset(seed=0)
    x = f(obs)
    cell = x[:sum(CODE_SIZES)]                 # cell (0, 0): object, colour, state one-hot in turn
    o, c, s = (int(v) for v in obs[0, 0])
    want = np.zeros(sum(CODE_SIZES))
    want[[o, CODE_SIZES[0] + c, CODE_SIZES[0] + CODE_SIZES[1] + s]] = 1
    assert np.array_equal(cell, want) and x.sum() == 49 * 3


def test_a_code_out_of_range_and_a_space_without_an_image_are_errors() -> None:
    class Odd(gym.Env):
        observation_space = gym.spaces.Box(0, 255, (2, 2, 3), np.uint8)
        action_space = gym.spaces.Discrete(1)

        def reset(self, *, seed=None, options=None):
            view = np.ones((2, 2, 3), dtype=np.uint8)
            view[1, 0, 1] = 6                      # colour 6: none of Minigrid's six
            return view, {}

    with pytest.raises(ConfigError, match=r"expected Minigrid codes below \(11, 6, 3\) \(object, colour, state\), "
                                          r"got 6 in channel 1 at cell \(1, 0\) of the image"):
        CategoricalImage(Odd()).reset()
    with pytest.raises(ConfigError, match=r"expected a Minigrid image observation \(a Box of shape \(width, height, "
                                          r"3\), or a Dict with an 'image' entry\), got Discrete\(16\)"):
        CategoricalImage(gym.make("FrozenLake-v1"))
