"""Best vs best: each behaviour at the q_init that is best for it, then compared on fresh seeds.

A claim such as "random behaviour learns the target worse" can hinge on one shared
setting that suits one behaviour and not the other. Here each behaviour (ε-greedy: the
``ours`` condition, whose target curve ``baseline2`` and ``single`` share; random:
``baseline1``) is tuned on *held-out* seeds: for every candidate value the tuning runs
score the behaviour's own condition on ``metric`` (AUC, mean over the tuning seeds),
the best value per behaviour is kept (ties: the first candidate), and the paper
experiment then runs on the configuration's own, disjoint seeds with ε-greedy
conditions at their best value and ``baseline1`` at its own (a per-condition override).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlaux.errors import ConfigError
from ltlaux.experiments.config import PaperConfig
from ltlaux.experiments.records import PaperResults
from ltlaux.experiments.paper import auxiliary_sets, run_paper

#: The metrics a behaviour can be tuned on (the AUC of these curves of its own condition).
TUNE_METRICS = ("target_return", "aux_success")

#: Which condition scores each behaviour, and which conditions follow it.
BEHAVIOURS = {"epsilon-greedy": ("ours", ("ours", "baseline2", "single")), "random": ("baseline1", ("baseline1",))}

__all__ = ["BestVsBest", "TUNE_METRICS", "best_vs_best", "format_tuning"]


@dataclass
class BestVsBest:
    """The tuning table (one row per candidate: each behaviour's score), the chosen values and the final run.

    >>> b = BestVsBest([{"q_init": 0.0, "epsilon-greedy": 0.2, "random": 0.8}], {"epsilon-greedy": 0.0, "random": 0.0},
    ...                [1000], "target_return", None)
    >>> b.to_dict()["best"]
    {'epsilon-greedy': 0.0, 'random': 0.0}
    """

    table: list[dict[str, float]]
    best: dict[str, float]
    tune_seeds: list[int]
    metric: str
    results: PaperResults | None

    def to_dict(self) -> dict[str, Any]:
        return {"field": "q_init", "metric": f"{self.metric} AUC", "tune_seeds": self.tune_seeds,
                "table": self.table, "best": dict(self.best)}


def best_vs_best(
    cfg: PaperConfig,
    candidates: Sequence[float] = (0.0, 0.05, 1.0),
    *,
    tune_seeds: int = 3,
    tune_base_seed: int | None = None,
    metric: str = "target_return",
    backend: str = "joblib",
    n_jobs: int = 2,
    address: str | None = None,
    progress: bool = True,
    encoder: Any = None,
) -> BestVsBest:
    """Tune q_init per behaviour on held-out seeds, then run ``cfg`` with each behaviour at its best.

    The tuning seeds are ``tune_base_seed + i`` (default: ``cfg.base_seed + 1000``) and
    must not meet ``cfg.seed_list``. The final results carry the tuning in
    ``results.extra["best_vs_best"]``.

    >>> from ltlaux.generation.embeddings import HashingEncoder
    >>> cfg = PaperConfig(seeds=1, n_aux=1, conditions=("ours", "baseline1"), task="F(fridge & F stove)")
    >>> b = best_vs_best(cfg.with_changes(steps=2_000, eval_interval=1_000), (0.0, 1.0), tune_seeds=1,
    ...                  backend="serial", progress=False, encoder=HashingEncoder())
    >>> [row["q_init"] for row in b.table], sorted(b.best), b.results.config.train_for("baseline1").q_init in (0.0, 1.0)
    ([0.0, 1.0], ['epsilon-greedy', 'random'], True)
    """
    if metric not in TUNE_METRICS:
        raise ConfigError(f"expected a tuning metric among {TUNE_METRICS}, got {metric!r}")
    values = [float(v) for v in candidates]
    if not values:
        raise ConfigError("expected at least one candidate q_init, got none")
    base = cfg.base_seed + 1000 if tune_base_seed is None else tune_base_seed
    tune = list(range(base, base + tune_seeds))
    clash = sorted(set(tune) & set(cfg.seed_list))
    if clash:
        raise ConfigError(f"expected tuning seeds disjoint from the experiment's seeds, got both {clash}")
    if metric == "aux_success" and cfg.n_aux < 1:
        raise ConfigError("expected auxiliary tasks to tune on aux_success, got n_aux 0")
    others = tuple(o for o in cfg.overrides if o[1] != "q_init")
    tune_cfg = cfg.with_changes(seeds=tune_seeds, base_seed=base, conditions=("ours", "baseline1"), overrides=others)
    aux = auxiliary_sets(tune_cfg, encoder=encoder)
    table = []
    for v in values:
        r = run_paper(tune_cfg.with_changes(q_init=v), backend=backend, n_jobs=n_jobs, address=address,
                      progress=progress, encoder=encoder, aux_sets=aux)
        by = r.by_condition()
        row: dict[str, float] = {"q_init": v}
        for behaviour, (scorer, _) in BEHAVIOURS.items():
            row[behaviour] = float(np.mean([np.nanmean(getattr(run, metric)) for run in by[scorer]]))
        table.append(row)
    best = {b: max(table, key=lambda row: row[b])["q_init"] for b in BEHAVIOURS}
    final_cfg = cfg.with_changes(q_init=best["epsilon-greedy"],
                                 overrides=[*others, ("baseline1", "q_init", best["random"])])
    results = run_paper(final_cfg, backend=backend, n_jobs=n_jobs, address=address, progress=progress,
                        encoder=encoder)
    out = BestVsBest(table, best, tune, metric, results)
    results.extra["best_vs_best"] = out.to_dict()
    return out


def format_tuning(b: BestVsBest) -> str:
    """The tuning table as text.

    >>> b = BestVsBest([{"q_init": 0.0, "epsilon-greedy": 0.2, "random": 0.8},
    ...                 {"q_init": 1.0, "epsilon-greedy": 0.9, "random": 0.3}],
    ...                {"epsilon-greedy": 1.0, "random": 0.0}, [1000, 1001], "target_return", None)
    >>> print(format_tuning(b))
    Tuning q_init on held-out seeds 1000-1001 (target_return AUC of each behaviour's own condition):
      q_init   ε-greedy     random
           0      0.200     0.800*
           1      0.900*    0.300
    """
    lines = [f"Tuning q_init on held-out seeds {b.tune_seeds[0]}-{b.tune_seeds[-1]} "
             f"({b.metric} AUC of each behaviour's own condition):",
             f"  {'q_init':>6} {'ε-greedy':>10} {'random':>10}"]
    for row in b.table:
        cells = []
        for behaviour in BEHAVIOURS:
            mark = "*" if row["q_init"] == b.best[behaviour] else " "
            cells.append(f"{row[behaviour]:>10.3f}{mark}")
        lines.append(f"  {row['q_init']:>6g} " + "".join(cells).rstrip())
    return "\n".join(lines)
