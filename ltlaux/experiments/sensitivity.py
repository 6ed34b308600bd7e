"""Where the paper's claims hold: a sweep of the settings that decide them, and its phase table.

A :class:`SensitivityGrid` names values for each axis of :data:`AXES` (house scale,
step budget, horizon, ε, q_init, generation context) and a number of seeds per cell.
Every setting (one value per axis) is a paper experiment (:class:`~ltlaux.experiments.config.PaperConfig`)
with ``eval_points`` evaluations; every (setting, condition, seed) run is one job on
the chosen backend, so the same seeds give the same sweep on every backend. Each
setting's runs are judged by :func:`~ltlaux.experiments.claims.check_claims`; the
phase table has one row per setting and one column per claim (verdict and effect size,
both metrics where they disagree), beside the mechanism numbers: episodes, the share
of the house each behaviour covers, the share of its visits in the target's zone.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux._check import check_int
from ltlaux._moved import getattr_for
from ltlaux.errors import ConfigError
from ltlaux.experiments.claims import Claim, check_claims
from ltlaux.experiments.config import CONDITIONS, CONTEXTS, PaperConfig
from ltlaux.experiments.records import RunRecord
from ltlaux.experiments.paper import _aux_for, auxiliary_sets, run_one

#: The axes of the sweep, in the order of a setting's key and of the phase table's columns.
AXES = ("scale", "steps", "horizon", "epsilon", "q_init", "context")

__all__ = ["AXES", "SensitivityGrid", "SensitivityResults", "run_sensitivity", "sweep_runs"]

#: The phase table and the figure have a module of their own (``ltlaux/_moved.py``).
__getattr__ = getattr_for(__name__)


def _tuple(name: str, values: Any, kind: type) -> tuple[Any, ...]:
    values = tuple(values) if isinstance(values, (list, tuple)) else (values,)
    if not values:
        raise ConfigError(f"expected at least one value for {name}, got none")
    out = []
    for v in values:
        if kind is int and not (isinstance(v, int) and not isinstance(v, bool)):
            raise ConfigError(f"expected integer values for {name}, got {v!r}")
        if kind is float:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"expected finite numbers for {name}, got {v!r}")
            v = float(v)
        if kind is str and not isinstance(v, str):
            raise ConfigError(f"expected names for {name}, got {v!r}")
        out.append(v)
    if len(set(out)) != len(out):
        raise ConfigError(f"expected distinct values for {name}, got {list(values)!r}")
    return tuple(out)


@dataclass(frozen=True)
class SensitivityGrid:
    """The settings of a sweep: values per axis, seeds per cell, and the experiment around them.

    ``eval_points``: every run is evaluated ``eval_points`` times (``eval_interval =
    steps // eval_points``), so that AUCs compare across step budgets. ``base`` carries
    everything else (α, γ, aux tasks, conditions, the house).

    >>> g = SensitivityGrid(steps=(50_000, 100_000), q_init=(0.0, 1.0), seeds=2)
    >>> len(g.settings()), g.settings()[0]
    (4, {'scale': 1, 'steps': 50000, 'horizon': 1000, 'epsilon': 0.1, 'q_init': 0.0, 'context': 'descriptions'})
    >>> g.config(g.settings()[3]).train.q_init, g.config(g.settings()[3]).train.eval_interval
    (1.0, 2500)
    >>> SensitivityGrid(context=("poems",))
    Traceback (most recent call last):
    ...
    ltlaux.errors.ConfigError: expected context among ('descriptions', 'names', 'masked', 'experience', 'hybrid'), got 'poems'
    """

    scale: tuple[int, ...] = (1,)
    steps: tuple[int, ...] = (400_000,)
    horizon: tuple[int, ...] = (1_000,)
    epsilon: tuple[float, ...] = (0.1,)
    q_init: tuple[float, ...] = (0.0,)
    context: tuple[str, ...] = ("descriptions",)
    seeds: int = 5
    base_seed: int = 0
    eval_points: int = 40
    base: PaperConfig = field(default_factory=lambda: PaperConfig(conditions=CONDITIONS))

    def __post_init__(self) -> None:
        kinds = {"scale": int, "steps": int, "horizon": int, "epsilon": float, "q_init": float, "context": str}
        for name, kind in kinds.items():
            object.__setattr__(self, name, _tuple(name, getattr(self, name), kind))
        for c in self.context:
            if c not in CONTEXTS:
                raise ConfigError(f"expected context among {CONTEXTS}, got {c!r}")
        check_int("eval_points", self.eval_points, 1)
        small = [s for s in self.steps if s < self.eval_points]
        if small:
            raise ConfigError(f"expected steps >= eval_points ({self.eval_points}), got {small[0]}")
        for s in self.settings():  # every cell must be a valid experiment
            self.config(s)

    def axis(self, name: str) -> tuple[Any, ...]:
        if name not in AXES:
            raise ConfigError(f"expected an axis among {AXES}, got {name!r}")
        return getattr(self, name)

    def settings(self) -> list[dict[str, Any]]:
        """Every combination of the axes' values, the first axis slowest."""
        return [dict(zip(AXES, values)) for values in itertools.product(*(getattr(self, a) for a in AXES))]

    def config(self, setting: Mapping[str, Any]) -> PaperConfig:
        """The paper experiment of one setting."""
        steps = int(setting["steps"])
        return self.base.with_changes(
            seeds=self.seeds, base_seed=self.base_seed, scale=int(setting["scale"]), context=setting["context"],
            steps=steps, eval_interval=max(1, steps // self.eval_points), horizon=int(setting["horizon"]),
            epsilon=float(setting["epsilon"]), q_init=float(setting["q_init"]))

    def to_dict(self) -> dict[str, Any]:
        d = {a: list(getattr(self, a)) for a in AXES}
        d.update(seeds=self.seeds, base_seed=self.base_seed, eval_points=self.eval_points, base=self.base.to_dict())
        return d


def _compact_run(condition: str, seed: int, aux: Sequence[str], config: PaperConfig) -> RunRecord:
    """:func:`run_one` without the per-cell visit counts (a sweep keeps only their summaries)."""
    record = run_one(condition, seed, aux, config)
    record.visits, record.visits_first, record.visits_last = [], [], []
    return record


def sweep_runs(grid: SensitivityGrid, *, backend: str = "joblib", n_jobs: int = 2, address: str | None = None,
               progress: bool = True, encoder: Any = None) -> tuple[list[list[RunRecord]], dict[str, float]]:
    """Run every (setting, seed, condition); the runs grouped by setting (in ``grid.settings()`` order).

    Auxiliary tasks are generated once per (scale, context) in this process.

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> base = PaperConfig(n_aux=1, conditions=("ours", "single"), task="F(fridge & F stove)")
    >>> grouped, seconds = sweep_runs(SensitivityGrid(steps=(1_000,), seeds=1, eval_points=1, base=base),
    ...                               backend="serial", progress=False, encoder=HashingEncoder())
    >>> [[(r.condition, r.train["steps"]) for r in runs] for runs in grouped], seconds["runs"]
    ([[('ours', 1000), ('single', 1000)]], 2.0)
    """
    from ltlaux.experiments.sweep import run_jobs

    t0 = time.perf_counter()
    settings = grid.settings()
    configs = [grid.config(s) for s in settings]
    if encoder is None and any(c in grid.base.conditions for c in ("ours", "baseline1")):
        from ltlaux.generation.embeddings import default_encoder

        encoder = default_encoder()
    aux_cache: dict[tuple[int, str], dict[int, dict[str, list[str]]]] = {}
    for cfg in configs:
        key = (cfg.scale, cfg.context)
        if key not in aux_cache:
            aux_cache[key] = auxiliary_sets(cfg, encoder=encoder)
    t1 = time.perf_counter()
    jobs, owner = [], []
    for i, cfg in enumerate(configs):
        sets = aux_cache[(cfg.scale, cfg.context)]
        for s in cfg.seed_list:
            for c in cfg.conditions:
                jobs.append(dict(condition=c, seed=s, aux=_aux_for(c, sets[s]), config=cfg))
                owner.append(i)
    runs = run_jobs(_compact_run, jobs, backend=backend, n_jobs=n_jobs, address=address, progress=progress,
                    desc="sensitivity runs")
    grouped: list[list[RunRecord]] = [[] for _ in settings]
    for i, run in zip(owner, runs):
        grouped[i].append(run)
    t2 = time.perf_counter()
    return grouped, {"generate": t1 - t0, "train": t2 - t1, "total": t2 - t0, "runs": float(len(jobs))}


def _by_condition(runs: Sequence[RunRecord]) -> dict[str, list[RunRecord]]:
    out: dict[str, list[RunRecord]] = {}
    for r in runs:
        out.setdefault(r.condition, []).append(r)
    return out


def _mechanism(by: Mapping[str, Sequence[RunRecord]]) -> dict[str, dict[str, float]]:
    """Per condition: median episodes, mean coverage (run, last episode), zone shares, target and aux metrics."""
    out = {}
    for c, runs in by.items():
        target_auc = [float(np.mean(r.target_return)) for r in runs]
        aux_final = [r.aux_success[-1] for r in runs]
        aux_auc = [float(np.nanmean(r.aux_success)) if not np.all(np.isnan(r.aux_success)) else float("nan")
                   for r in runs]
        out[c] = {
            "episodes": float(np.median([r.episodes for r in runs])),
            "coverage_all": float(np.mean([r.coverage_all for r in runs])),
            "coverage_last": float(np.mean([r.coverage_last for r in runs])),
            "zone_share_all": float(np.mean([r.zone_share_all for r in runs])),
            "zone_share_last": float(np.mean([r.zone_share_last for r in runs])),
            "target_auc": float(np.mean(target_auc)),
            "target_final": float(np.mean([r.target_return[-1] for r in runs])),
            "online_auc": float(np.nanmean([np.nanmean(r.target_online) for r in runs])),
            "aux_final": float(np.mean(aux_final)) if not np.all(np.isnan(aux_final)) else float("nan"),
            "aux_auc": float(np.nanmean(aux_auc)) if not np.all(np.isnan(aux_auc)) else float("nan"),
        }
    return out


@dataclass
class SensitivityResults:
    """A sweep: its grid, the claims and mechanism numbers of every setting, and timings.

    >>> from ltlaux.experiments.examples import toy_sensitivity
    >>> r = toy_sensitivity()
    >>> [s["q_init"] for s in r.settings], sorted(r.to_dict()["rows"][0])
    ([0.0, 1.0], ['claims', 'mechanism', 'setting'])
    """

    grid: SensitivityGrid
    settings: list[dict[str, Any]]
    claims: list[list[Claim]]
    mechanism: list[dict[str, dict[str, float]]]
    seconds: dict[str, float]
    backend: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (non-finite numbers still as floats: pass through ``finite_json``)."""
        return {"grid": self.grid.to_dict(), "backend": self.backend, "seconds": self.seconds,
                "rows": [{"setting": s, "claims": [c.to_dict() for c in claims], "mechanism": m}
                         for s, claims, m in zip(self.settings, self.claims, self.mechanism)]}


def run_sensitivity(grid: SensitivityGrid, *, backend: str = "joblib", n_jobs: int = 2, address: str | None = None,
                    progress: bool = True, encoder: Any = None, alpha: float = 0.05) -> SensitivityResults:
    """Run the sweep and judge every setting's claims.

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> base = PaperConfig(n_aux=2, conditions=("ours", "baseline1"), task="F(fridge & F stove)")
    >>> g = SensitivityGrid(steps=(2_000,), q_init=(0.0, 1.0), seeds=2, eval_points=2, base=base)
    >>> r = run_sensitivity(g, backend="serial", progress=False, encoder=HashingEncoder())
    >>> len(r.settings), [c.key for c in r.claims[0]][:2]
    (2, ['target_not_harmed', 'random_behaviour_hurts_target'])
    """
    grouped, seconds = sweep_runs(grid, backend=backend, n_jobs=n_jobs, address=address, progress=progress,
                                  encoder=encoder)
    claims, mechanism = [], []
    for runs in grouped:
        by = _by_condition(runs)
        claims.append(check_claims(by, alpha=alpha))
        mechanism.append(_mechanism(by))
    return SensitivityResults(grid, grid.settings(), claims, mechanism, seconds, backend)


# ---- the phase table ---------------------------------------------------------------------
