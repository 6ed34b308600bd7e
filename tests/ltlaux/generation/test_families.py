"""Task families of ``experiment paper`` on envs without a catalogue, unchecked and checked.

Every task of a checked family is satisfiable by a search independent of the generator's
(LTLf progression over the env's own table ``P``, world arrays, or exploration:
``tests/ltlaux/product_bfs.py``); the unchecked families (``check_tasks=False``, the
generator before the check) hold tasks no path satisfies. ``benchmarks/families.py``
measures the same families over more seeds, with learning.
"""

from __future__ import annotations

import warnings

import pytest

from ltlaux.envs.office_tasks import OFFICE_FORMULAS
from ltlaux.experiments.config import PaperConfig
from ltlaux.experiments.paper import auxiliary_sets, discover_objects
from ltlaux.generation.embeddings import HashingEncoder
from tests.ltlaux.product_bfs import experience_reaches, toy_text_reaches, world_reaches

pytestmark = pytest.mark.slow

# (name, config keywords, satisfiable/generated unchecked, generated checked); written from the
# issue's worlds before the check existed, the counts from the first run of this test
WORLDS = [
    ("FrozenLake", dict(env_id="FrozenLake-v1", env_args={"is_slippery": False}, task="F(corner & F goal)",
                        labeller="ltlaux.envs.toy_text:frozen_lake_places"), (1, 4), 2),
    ("FrozenLake slippery", dict(env_id="FrozenLake-v1", task="F(corner & F goal)",
                                 labeller="ltlaux.envs.toy_text:frozen_lake_places"), (1, 4), 2),
    ("CliffWalking", dict(env_id="CliffWalking-v1", task="F(waypoint & F goal)",
                          labeller="ltlaux.envs.toy_text:cliff_walking_places"), (3, 4), 4),
    ("Taxi", dict(env_id="Taxi-v4", task="F(carrying & F delivered)", labeller="ltlaux.envs.toy_text:taxi_places"),
     (3, 4), 4),
    ("DoorKey", dict(env_id="minigrid:MiniGrid-DoorKey-5x5-v0", task="F(key & F(door & F goal))",
                     wrappers=("ltlaux.envs.minigrid:MinigridState",)), (3, 4), 4),
    ("Office", dict(env_id="OfficeWorld-v0", task=OFFICE_FORMULAS[0]), (4, 4), 4),
]


def config(kwargs: dict, check: bool) -> PaperConfig:
    return PaperConfig().with_changes(seeds=1, n_aux=4, context="experience", conditions=("ours", "baseline2"),
                                      check_tasks=check, **kwargs)


def reaches(cfg: PaperConfig):
    """The independent check for this env: by its table P, its arrays, or its exploration."""
    env = cfg.make_env()
    labeller = cfg.labeller_function()
    if hasattr(env.unwrapped, "P"):
        return lambda task: toy_text_reaches(env, labeller, task)
    if hasattr(env.unwrapped, "world"):
        return lambda task: world_reaches(env.unwrapped.world, task)
    exp = discover_objects(cfg, env, seed=0)[1]
    return lambda task: experience_reaches(exp, task)


@pytest.mark.parametrize("name, kwargs, unchecked, checked", WORLDS, ids=[w[0] for w in WORLDS])
def test_checked_families_are_satisfiable(name, kwargs, unchecked, checked):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        before = auxiliary_sets(config(kwargs, False), encoder=HashingEncoder())[0]
        after = auxiliary_sets(config(kwargs, True), encoder=HashingEncoder())[0]
    ok = reaches(config(kwargs, True))
    assert (sum(map(ok, before["taskexplore"])), len(before["taskexplore"])) == unchecked
    assert len(after["taskexplore"]) == checked
    assert all(ok(t) for t in after["taskexplore"]), after["taskexplore"]
    assert after["random"] and all(ok(t) for t in after["random"]), after["random"]


def test_checked_lake_family_is_learned():
    import ltlaux
    from ltlaux.learning.policies import evaluate

    kwargs = WORLDS[0][1]
    cfg = config(kwargs, True).with_changes(steps=30_000)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        tasks = auxiliary_sets(cfg, encoder=HashingEncoder())[0]["taskexplore"]
    labeller = cfg.labeller_function()
    run = ltlaux.train(cfg.make_env(), cfg.task, tasks, config=cfg.learner_for("ours", 0), labeller=labeller)
    rates = [evaluate(cfg.make_env(), run.policy(i), episodes=10, labeller=labeller).success_rate
             for i in range(len(run.tasks))]
    assert rates == [1.0] * (1 + len(tasks))
