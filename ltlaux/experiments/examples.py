"""Small synthetic sweep results for examples and tests (no training involved)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ltlaux.experiments.config import CONDITIONS, PaperConfig
from ltlaux.experiments.records import PaperResults, RunRecord

if TYPE_CHECKING:
    from ltlaux.experiments.sensitivity import SensitivityResults

__all__ = ["toy_record", "toy_results", "toy_sensitivity"]


def toy_record(condition: str = "ours", seed: int = 0, *, target: list[float] | None = None,
               aux: list[float] | None = None, zone_first: float = 0.2, zone_last: float = 0.2,
               **changes: object) -> RunRecord:
    """A :class:`RunRecord` with the given curves (``target`` serves return, success and
    online; ``aux`` success and return) and small defaults for everything else.

    >>> r = toy_record("baseline1", target=[0.0, 0.5], aux=[0.1, 0.2])
    >>> r.behaviour, r.steps, r.target_online
    ('random', [0, 1000], [0.0, 0.5])
    """
    target = [0.0, 1.0] if target is None else list(target)
    aux = [float("nan")] * len(target) if aux is None else list(aux)
    fields = dict(
        condition=condition, seed=seed, behaviour="random" if condition == "baseline1" else "epsilon-greedy",
        task="F(a & F b)", aux_tasks=[], train={}, steps=[1000 * i for i in range(len(target))],
        target_return=target, target_success=[float(v > 0.5) for v in target], target_online=list(target),
        aux_success=aux, aux_return=aux, aux_final_success=[], optimal_steps=[2], bank_states=2,
        episodes=10, accepted_episodes=5, visits=[1, 1], visits_first=[1, 0], visits_last=[0, 1], zone="kitchen",
        zone_share_first=zone_first, zone_share_last=zone_last, zone_share_all=zone_last,
    )
    fields.update(changes)
    return RunRecord(**fields)  # type: ignore[arg-type]


def toy_results(seeds: int = 2, points: int = 3, seed: int = 0) -> PaperResults:
    """A :class:`PaperResults` of random-looking curves for every condition, from a seed.

    The curves are drawn from ``numpy.random.default_rng(seed)``; visit counts cover
    the built-in house's cells.

    >>> r = toy_results()
    >>> len(r.runs), sorted(r.by_condition())
    (8, ['baseline1', 'baseline2', 'ours', 'single'])
    """
    import homegrid

    rng = np.random.default_rng(seed)
    cells = homegrid.make().unwrapped.world.num_cells
    cfg = PaperConfig(seeds=seeds, n_aux=2).with_changes(steps=1000 * (points - 1), eval_interval=1000)
    runs: list[RunRecord] = []
    for s in cfg.seed_list:
        for condition in CONDITIONS:
            curve = np.sort(rng.random(points)).round(3).tolist()
            aux = [float("nan")] * points if condition == "single" else np.sort(rng.random(points)).round(3).tolist()
            runs.append(toy_record(
                condition, s, target=curve, aux=aux, target_online=[float("nan"), *curve[1:]],
                train=cfg.train_for(condition, s).to_dict(),
                visits=rng.integers(0, 5, cells).tolist(), visits_first=rng.integers(0, 3, cells).tolist(),
                visits_last=rng.integers(0, 3, cells).tolist(), bank_states=6,
                zone_share_first=float(rng.random()), zone_share_last=float(rng.random()),
            ))
    return PaperResults(cfg, runs, {}, {"generate": 0.0, "train": 0.0, "total": 0.0, "train_run_median": 0.0},
                        "serial")


def toy_sensitivity(seeds: int = 3) -> SensitivityResults:
    """A :class:`~ltlaux.experiments.sensitivity.SensitivityResults` over q_init 0 and 1 from
    constructed runs (no training): at q_init 0 random behaviour learns the target better
    (reversed), at q_init 1 worse (holds).

    >>> r = toy_sensitivity()
    >>> [c.verdict for c in r.claims[0]][1], [c.verdict for c in r.claims[1]][1]
    ('reversed', 'holds')
    """
    from ltlaux.experiments.claims import check_claims
    from ltlaux.experiments.sensitivity import SensitivityGrid, SensitivityResults, _mechanism

    grid = SensitivityGrid(q_init=(0.0, 1.0), seeds=seeds, eval_points=2,
                           base=PaperConfig(conditions=("ours", "baseline1"), n_aux=2))
    claims, mechanism = [], []
    for setting in grid.settings():
        good = setting["q_init"] > 0
        by = {"ours": [toy_record("ours", s, target=[0.2 + 0.05 * s, 0.9 if good else 0.3],
                                  aux=[0.3, 0.6 + 0.05 * s], zone_last=0.8) for s in range(seeds)],
              "baseline1": [toy_record("baseline1", s, target=[0.1, 0.4 + 0.05 * s] if good else [0.5, 0.9 + 0.03 * s],
                                       aux=[0.4, 0.9 + 0.03 * s], zone_last=0.1 + 0.02 * s, episodes=2)
                            for s in range(seeds)]}
        claims.append(check_claims(by))
        mechanism.append(_mechanism(by))
    return SensitivityResults(grid, grid.settings(), claims, mechanism, {"total": 0.0}, "serial")
