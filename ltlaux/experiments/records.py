"""The paper experiment's records: one :class:`RunRecord` per run, :class:`PaperResults` for a sweep.

Record format 2 (``runs.json`` carries ``"format": 2``): the share of visits in the
target's zone is ``zone_share_first`` / ``zone_share_last`` / ``zone_share_all``
(format 1 called them ``kitchen_share_*``, after the food task's zone; :meth:`RunRecord.from_json`
reads both), each record carries the ``train`` configuration it ran with, and
non-finite numbers are written as ``null``. Re-exported by :mod:`ltlaux.experiments.paper`.

>>> RECORD_FORMAT, AUX_GROUPS[0]
(2, 'all')
"""

from __future__ import annotations

import dataclasses
import math
import platform
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux.experiments.config import PaperConfig

__all__ = ["AUX_GROUPS", "RECORD_FORMAT", "PaperResults", "RunRecord", "aux_breakdown", "aux_task_rows"]

#: Version of the :class:`RunRecord` JSON layout (see the module docstring).
RECORD_FORMAT = 2


def _nan_to_none(values: Any) -> Any:
    """Lists of floats with ``nan`` as ``None`` (nested lists too), for strict JSON."""
    if isinstance(values, list):
        return [_nan_to_none(v) for v in values]
    if isinstance(values, float) and not math.isfinite(values):
        return None
    return values


def _none_to_nan(values: Any) -> Any:
    if isinstance(values, list):
        return [_none_to_nan(v) for v in values]
    return float("nan") if values is None else values


#: Record fields that are float curves (``nan`` allowed, written as ``null``).
_CURVES = ("target_return", "target_success", "target_online", "aux_success", "aux_return", "aux_task_return")

#: Record fields that are float numbers that may be ``nan`` (no zone, no world of cells).
_SCALARS = ("zone_share_first", "zone_share_last", "zone_share_all", "coverage_all", "coverage_last")

#: The groups of auxiliary tasks that :func:`aux_breakdown` reports.
AUX_GROUPS = ("all", "short", "long", "in_zone", "out_zone")



@dataclass
class RunRecord:
    """One (condition, seed) run of the paper experiment: curves, counts and the settings it ran with.

    Curves are lists over the evaluation points ``steps`` (``target_online[0]`` is ``nan``:
    no training episode before step 0; aux curves are ``nan`` without aux tasks).
    ``zone_share_*`` are the shares of the first / last / all visits in the target's
    zone ``zone``; ``train`` is the :class:`~ltlaux.learning.TrainConfig` of the run as a dict.
    Per auxiliary task (the columns of ``aux_task_success`` / ``aux_task_return``, curves
    ``[evaluation][task]``): ``optimal_steps[1:]`` (index 0 is the target) and ``aux_zones``,
    the zone most of its objects live in. ``coverage_all`` / ``coverage_last``: share of the
    house's reachable cells visited during the run / its last episode. ``context_steps``:
    environment steps spent exploring for an experience or hybrid context before learning
    (they come on top of ``steps``; 0 for the other contexts). ``return_kind``: the
    returns are ``"normalised"`` by the task's optimum (exact arrays), or plain
    ``"discounted"`` returns of the greedy rollout (an env reached through ``step``, whose
    optima are unknown); there ``zone_share_*`` and ``coverage_*`` are ``nan``.

    >>> import json
    >>> from ltlaux.experiments.examples import toy_results
    >>> r = toy_results().runs[0]
    >>> RunRecord.from_json(json.loads(json.dumps(r.to_json(), allow_nan=False))).to_json() == r.to_json()
    True
    """

    condition: str
    seed: int
    behaviour: str
    task: str
    aux_tasks: list[str]
    train: dict[str, Any]
    steps: list[int]
    target_return: list[float]
    target_success: list[float]
    target_online: list[float]
    aux_success: list[float]
    aux_return: list[float]
    aux_final_success: list[bool]
    optimal_steps: list[int]
    bank_states: int
    episodes: int
    accepted_episodes: int
    visits: list[int]
    visits_first: list[int]
    visits_last: list[int]
    zone: str
    zone_share_first: float
    zone_share_last: float
    zone_share_all: float
    aux_task_success: list[list[float]] = field(default_factory=list)
    aux_task_return: list[list[float]] = field(default_factory=list)
    aux_zones: list[str] = field(default_factory=list)
    coverage_all: float = 0.0
    coverage_last: float = 0.0
    seconds: float = 0.0
    context_steps: int = 0
    return_kind: str = "normalised"

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (``nan`` as ``None``; ``json.dumps(..., allow_nan=False)`` accepts it)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        for key in _CURVES:
            d[key] = _nan_to_none(list(d[key]))
        for key in _SCALARS:
            d[key] = _nan_to_none(float(d[key]))
        return d

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> RunRecord:
        """Read :meth:`to_json` output, or a format-1 dict (``kitchen_share_*`` keys; its missing
        ``train``, ``accepted_episodes`` and ``zone_share_all`` read as ``{}``, 0 and 0.0).

        >>> from ltlaux.experiments.examples import toy_results
        >>> d = toy_results().runs[0].to_json()
        >>> d["kitchen_share_last"] = d.pop("zone_share_last")
        >>> RunRecord.from_json(d).zone_share_last == toy_results().runs[0].zone_share_last
        True
        """
        d = dict(data)
        for which in ("first", "last", "all"):
            old = f"kitchen_share_{which}"
            if old in d:
                d.setdefault(f"zone_share_{which}", d.pop(old))
        d.setdefault("train", {})
        d.setdefault("accepted_episodes", 0)
        d.setdefault("zone_share_all", 0.0)
        for key in _CURVES:
            if key in d:
                d[key] = _none_to_nan(list(d[key]))
        for key in _SCALARS:
            if key in d:
                d[key] = _none_to_nan(d[key])
        known = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in known})



def aux_task_rows(run: RunRecord) -> list[dict[str, Any]]:
    """One row per auxiliary task of a run: its optimum, zone, groups and metrics.

    ``short``: the task's optimal length is at most the target's; ``in_zone``: its
    objects live mostly in the target's zone. ``success_*`` / ``return_*``: greedy
    success and normalised discounted return, ``final`` (last evaluation) and ``auc``
    (mean over the evaluations; ``nan`` for a task without optimum).

    >>> from ltlaux.experiments.examples import toy_record
    >>> r = toy_record(aux_tasks=["F a", "F(a & F b & F c)"], optimal_steps=[4, 2, 9], aux_zones=["kitchen", "hall"],
    ...                aux_task_success=[[0, 0], [1, 0]], aux_task_return=[[0.0, 0.0], [1.0, 0.5]])
    >>> [(row["short"], row["in_zone"], row["success_final"], row["return_auc"]) for row in aux_task_rows(r)]
    [(True, True, 1.0, 0.5), (False, False, 0.0, 0.25)]
    """
    success = np.asarray(run.aux_task_success, dtype=float).reshape(len(run.steps), -1)
    returns = np.asarray(run.aux_task_return, dtype=float).reshape(len(run.steps), -1)
    target_steps = run.optimal_steps[0]
    rows = []
    for i, task in enumerate(run.aux_tasks):
        if i >= success.shape[1]:
            break
        r = returns[:, i]
        rows.append({
            "condition": run.condition, "seed": run.seed, "task": task,
            "optimal_steps": int(run.optimal_steps[1 + i]),
            "zone": run.aux_zones[i] if i < len(run.aux_zones) else "",
            "short": (None if target_steps < 0 or run.optimal_steps[1 + i] < 0
                      else bool(run.optimal_steps[1 + i] <= target_steps)),
            "in_zone": (None if not run.zone
                        else bool(i < len(run.aux_zones) and run.aux_zones[i] == run.zone)),
            "success_final": float(success[-1, i]), "success_auc": float(success[:, i].mean()),
            "return_final": float(r[-1]),
            "return_auc": float(np.nanmean(r)) if not np.all(np.isnan(r)) else float("nan"),
        })
    return rows


def _in_group(row: Mapping[str, Any], group: str) -> bool:
    """Whether an aux-task row is in a group (an unknown optimum or zone is in neither half)."""
    if group == "all":
        return True
    flag = row["short"] if group in ("short", "long") else row["in_zone"]
    if flag is None:
        return False
    return bool(flag) if group in ("short", "in_zone") else not flag


def aux_breakdown(runs: Sequence[RunRecord]) -> dict[str, dict[str, Any]]:
    """Aux-task metrics of some runs by group (:data:`AUX_GROUPS`): per seed, the mean over
    the group's tasks; then the mean over seeds (``nan`` when no seed has such a task).

    >>> from ltlaux.experiments.examples import toy_record
    >>> r = toy_record(aux_tasks=["F a", "F b"], optimal_steps=[4, 2, 9], aux_zones=["kitchen", "hall"],
    ...                aux_task_success=[[0, 0], [1, 0]], aux_task_return=[[0.0, 0.0], [1.0, 0.5]])
    >>> b = aux_breakdown([r])
    >>> b["short"]["success_final"], b["long"]["success_final"], b["all"]["tasks"], b["in_zone"]["return_auc"]
    (1.0, 0.0, 2.0, 0.5)
    """
    keys = ("success_final", "success_auc", "return_final", "return_auc")
    out: dict[str, dict[str, Any]] = {}
    rows_by_run = [aux_task_rows(r) for r in runs]
    for group in AUX_GROUPS:
        per_seed: dict[str, list[float]] = {k: [] for k in keys}
        counts = []
        for rows in rows_by_run:
            chosen = [row for row in rows if _in_group(row, group)]
            counts.append(len(chosen))
            if not chosen:
                continue
            for k in keys:
                values = np.asarray([row[k] for row in chosen], dtype=float)
                per_seed[k].append(float(np.nanmean(values)) if not np.all(np.isnan(values)) else float("nan"))
        entry: dict[str, Any] = {"tasks": float(np.mean(counts)) if counts else 0.0}
        for k in keys:
            values = np.asarray(per_seed[k], dtype=float)
            entry[k] = float(np.nanmean(values)) if values.size and not np.all(np.isnan(values)) else float("nan")
        out[group] = entry
    return out



@dataclass
class PaperResults:
    """Every run of a paper sweep, with its configuration and timings.

    >>> from ltlaux.experiments.examples import toy_results
    >>> r = toy_results()
    >>> [row["condition"] for row in r.summary_rows()], r.curves("aux_success")[1]["ours"].shape
    (['ours', 'baseline1', 'baseline2', 'single'], (2, 3))
    """

    config: PaperConfig
    runs: list[RunRecord]
    aux_sets: dict[int, dict[str, list[str]]]
    seconds: dict[str, float]
    backend: str
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def return_kind(self) -> str:
        """``"normalised"`` when every run's returns are divided by the optimum, else ``"discounted"``.

        >>> from ltlaux.experiments.examples import toy_results
        >>> toy_results().return_kind
        'normalised'
        """
        return "normalised" if all(r.return_kind == "normalised" for r in self.runs) else "discounted"

    def by_condition(self) -> dict[str, list[RunRecord]]:
        out: dict[str, list[RunRecord]] = {c: [] for c in self.config.conditions}
        for run in self.runs:
            out[run.condition].append(run)
        return out

    def curves(self, key: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        groups = self.by_condition()
        steps = np.asarray(self.runs[0].steps)
        return steps, {c: np.asarray([getattr(r, key) for r in runs], dtype=float)
                       for c, runs in groups.items() if runs}

    def summary_rows(self) -> list[dict[str, Any]]:
        """One row per condition: final and mean (AUC) values with 95% CIs over seeds.

        The metrics are rates in [0, 1]; their t intervals are clipped to that range.
        ``zone_share_last`` is the mean share of last-episode visits in the target's zone.
        """
        from ltlaux.experiments.stats import mean_ci

        rows = []
        for condition, runs in self.by_condition().items():
            if not runs:
                continue
            row: dict[str, Any] = {"condition": condition, "seeds": len(runs)}
            for key in ("target_return", "target_success", "target_online", "aux_success"):
                curves = np.asarray([getattr(r, key) for r in runs], dtype=float)
                for kind, values in (("final", curves[:, -1]), ("auc", np.nanmean(curves, axis=1)
                                                                  if not np.all(np.isnan(curves)) else curves[:, -1])):
                    m, lo, hi = mean_ci(values[:, None], bounds=(0.0, 1.0))
                    row[f"{key}_{kind}"] = None if np.isnan(m[0]) else float(m[0])
                    row[f"{key}_{kind}_ci"] = None if np.isnan(m[0]) else [float(lo[0]), float(hi[0])]
            row["zone_share_last"] = float(np.mean([r.zone_share_last for r in runs]))
            row["zone_share_all"] = float(np.mean([r.zone_share_all for r in runs]))
            row["coverage_all"] = float(np.mean([r.coverage_all for r in runs]))
            row["coverage_last"] = float(np.mean([r.coverage_last for r in runs]))
            row["aux"] = aux_breakdown(runs)
            row["episodes_median"] = float(np.median([r.episodes for r in runs]))
            row["bank_states"] = int(np.median([r.bank_states for r in runs]))
            row["seconds_median"] = float(np.median([r.seconds for r in runs]))
            rows.append(row)
        return rows

    def to_dict(self) -> dict[str, Any]:
        """The summary written to ``results.json``: configuration (and each condition's
        learner settings), timings, summary rows, claims and auxiliary tasks."""
        from ltlaux.experiments.claims import check_claims

        return {
            "config": self.config.to_dict(),
            "train_by_condition": {c: self.config.train_for(c).to_dict() for c in self.config.conditions},
            "backend": self.backend,
            "environment": {"python": platform.python_version(), "machine": platform.machine()},
            "seconds": self.seconds,
            "summary": self.summary_rows(),
            "claims": [c.to_dict() for c in check_claims(self.by_condition())],
            "aux_sets": {str(k): v for k, v in self.aux_sets.items()},
            **self.extra,
        }
