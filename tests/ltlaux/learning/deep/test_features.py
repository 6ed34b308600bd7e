"""Feature maps of every observation space: images (CNN), Dict observations, your own module, the device."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from ltlaux.errors import ConfigError
from ltlaux.learning import Trainer, resume, train
from ltlaux.learning.deep.config import DeepConfig
from ltlaux.learning.deep.features import DictFeatures, Image, ModuleFeatures, features_for
from ltlaux.learning.deep.network import QNetwork, resolve_device

from tests.ltlaux.learning.deep.rooms import ROOM, TASKS, room

torch.set_num_threads(1)

CFG = DeepConfig(steps=3000, eval_interval=1500, learning_starts=200, hidden=(64,), batch_size=64, horizon=30,
                 epsilon_decay_steps=1000, target_update=50, gamma=0.9, train_every=2, lr=1e-3)


class Pictures(gym.ObservationWrapper):
    """The room seen as a 5 x 7 x 2 image: channel 0 marks the agent's cell, channel 1 the objects."""

    def __init__(self, env, as_dict=False):
        super().__init__(env)
        self.as_dict = as_dict
        image = gym.spaces.Box(0, 255, (5, 7, 2), np.uint8)
        self.observation_space = gym.spaces.Dict({"image": image, "steps": gym.spaces.Discrete(40),
                                                  "mission": gym.spaces.Text(10)}) if as_dict else image
        self.cells = {int(c): divmod(int(c), 7) for c in range(35)}
        self.objects = np.zeros((5, 7), np.uint8)
        for row, line in enumerate(ROOM.splitlines()):
            for col, ch in enumerate(line):
                self.objects[row, col] = 1 if ch in "ABC" else 2 if ch == "#" else 0
        self.t = 0

    def reset(self, **kwargs):
        self.t = 0
        return super().reset(**kwargs)

    def step(self, action):
        self.t += 1
        return super().step(action)

    def observation(self, obs):
        xy = self.env.unwrapped.world.xy(int(obs))
        img = np.zeros((5, 7, 2), np.uint8)
        x, y = (int(v) for v in xy)
        img[y, x, 0] = 1
        img[:, :, 1] = self.objects
        if self.as_dict:
            return {"image": img, "steps": min(self.t, 39), "mission": "go"}
        return img


def test_an_image_observation_is_read_by_a_cnn_and_every_task_is_learned_at_the_optimum() -> None:
    env = Pictures(room())
    run = train(env, *TASKS, behaviour="random", config=CFG, labeller=lambda o, i: frozenset(i["propositions"]))
    trainer_features = features_for(env.observation_space)
    assert isinstance(trainer_features, Image) and trainer_features.dim == 64 * 2 * 4
    assert run.final_success == (True, True, True), run.final_steps
    assert run.final_steps == (7, 3, 7)                       # the room's BFS optima (test_learner)


def test_dict_observations_concatenate_their_entries_and_skip_text() -> None:
    env = Pictures(room(), as_dict=True)
    f = features_for(env.observation_space)
    assert isinstance(f, DictFeatures) and list(f.parts) == ["image", "steps"]
    obs, _ = env.reset(seed=0)
    packed = f.pack(obs)
    assert packed.dtype == np.uint8 and packed.shape == (5 * 7 * 2 + 1,)
    # differential: the entries' own feature maps, concatenated
    row = f.batch(packed[None])[0]
    assert np.array_equal(row[:70], Image((5, 7, 2)).batch(obs["image"][None]).reshape(-1))
    assert np.array_equal(row[70:], features_for(gym.spaces.Discrete(40))(0))
    run = train(env, *TASKS, behaviour="random", config=CFG, labeller=lambda o, i: frozenset(i["propositions"]))
    assert run.final_success == (True, True, True)


def test_a_dict_with_an_entry_that_is_not_a_number_only_is_refused() -> None:
    with pytest.raises(ConfigError, match="^expected a Dict observation space with a Discrete, MultiDiscrete or Box "
                                          "entry, got Dict"):
        features_for(gym.spaces.Dict({"mission": gym.spaces.Text(5)}))
    with pytest.raises(ConfigError, match="^expected features one of auto, cnn, flat, got 'convolutional'$"):
        DeepConfig(features="convolutional")


def test_flat_features_read_an_image_as_an_mlp_would_and_cnn_insists_on_one() -> None:
    space = gym.spaces.Box(0, 255, (5, 7, 2), np.uint8)
    assert features_for(space, "flat").dim == 70 and not features_for(space, "flat").has_module
    with pytest.raises(ConfigError, match=r"^expected an image observation .* for features 'cnn', got Discrete\(4\)$"):
        features_for(gym.spaces.Discrete(4), "cnn")
    learner_dims = {}
    for kind in ("auto", "flat"):
        tr = Trainer.create(Pictures(room()), *TASKS, config=CFG.replace(features=kind),
                            labeller=lambda o, i: frozenset(i["propositions"]))
        learner_dims[kind] = tr.learner.online.obs_in.in_features
    assert learner_dims == {"auto": 512, "flat": 70}


def test_the_cnn_is_nature_cnn_for_frames_and_small_for_views() -> None:
    big = Image((84, 84, 4)).module(torch.Generator().manual_seed(0))
    convs = [m for m in big if isinstance(m, torch.nn.Conv2d)]
    assert [(c.out_channels, c.kernel_size, c.stride) for c in convs] == [(32, (8, 8), (4, 4)), (64, (4, 4), (2, 2)),
                                                                           (64, (3, 3), (1, 1))]
    assert big(torch.zeros(1, 84, 84, 4)).shape == (1, Image((84, 84, 4)).dim)
    view = Image((7, 7, 3)).module(torch.Generator().manual_seed(0))
    kinds = [(type(m).__name__, getattr(m, "out_channels", None)) for m in view
             if isinstance(m, (torch.nn.Conv2d, torch.nn.MaxPool2d))]
    assert kinds == [("Conv2d", 16), ("MaxPool2d", None), ("Conv2d", 32), ("Conv2d", 64)]
    assert Image((7, 7, 3)).dim == 64 and Image((6, 6, 3)).dim == 64 * 3 * 3     # 6 x 6: no pool
    for shape in ((1, 1, 3), (2, 3, 1), (6, 9, 3), (7, 7, 3), (12, 12, 3), (36, 40, 3)):
        assert Image(shape).module(torch.Generator()).forward(torch.zeros(2, *shape)).shape == (2, Image(shape).dim)


def test_the_cnn_weights_come_from_the_run_seed() -> None:
    def weights(seed):
        net = QNetwork(Image((5, 7, 2)).dim, 3, 4, hidden=(8,), seed=seed, extractor=Image((5, 7, 2)).module)
        return [v.clone() for v in net.state_dict().values()]

    a, b, c = weights(1), weights(1), weights(2)
    assert all(torch.equal(x, y) for x, y in zip(a, b))
    assert not all(torch.equal(x, y) for x, y in zip(a, c))


def test_a_cnn_run_resumes_from_its_checkpoint(tmp_path) -> None:
    path = tmp_path / "cnn.ckpt"
    label = "ltlaux.envs.labelling:info_labeller"
    from ltlaux.envs.loading import load_labeller

    cfg = CFG.replace(steps=600, eval_interval=300)
    first = train(Pictures(room()), *TASKS, behaviour="random", config=cfg, labeller=load_labeller(label),
                  checkpoint_path=path)
    trainer = Trainer.load(Pictures(room()), path)
    assert all(torch.equal(x, y) for x, y in zip(trainer.learner.online.extractor.state_dict().values(),
                                                 first.model.learner.online.extractor.state_dict().values()))
    again = resume(Pictures(room()), path, steps=900)
    assert again.steps == 900 and again.learner == "deep"


def test_your_own_torch_module_learns_with_the_network() -> None:
    torch.manual_seed(0)          # the module's own initialisation is torch's (the run's seed does not reach it)
    module = torch.nn.Sequential(torch.nn.Flatten(), torch.nn.Linear(70, 32), torch.nn.ReLU())
    before = module[1].weight.detach().clone()
    env = Pictures(room())
    run = train(env, *TASKS, behaviour="random", config=CFG, features=module,
                labeller=lambda o, i: frozenset(i["propositions"]))
    assert isinstance(run.model.learner.features, ModuleFeatures)
    assert not torch.equal(run.model.learner.online.extractor[0][1].weight.detach(), before)   # trained
    assert run.final_success == (True, True, True)


def test_devices() -> None:
    assert resolve_device("cpu").type == "cpu"
    if not torch.cuda.is_available():
        with pytest.raises(ConfigError, match=r"^expected a CUDA device torch can use for device='cuda', got none"):
            Trainer.create(room(), *TASKS, config=CFG.replace(device="cuda"))
    with pytest.raises(ConfigError, match="^expected device 'auto', 'cpu', 'cuda' or 'cuda:N', got 'gpu'$"):
        DeepConfig(device="gpu")
    tr = Trainer.create(room(), *TASKS, config=CFG.replace(device="cpu"))
    assert next(tr.learner.online.parameters()).device.type == "cpu"
