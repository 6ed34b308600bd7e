"""The paper's claims, each checked on the per-seed results with statistical tests.

Every claim is tested on two metrics per seed: ``auc``, the mean of a learning curve
over its evaluation points (how fast it learns), and ``final``, its last value (where
it ends). For the exploration claim, whose quantity is not a curve, ``auc`` is the share
of *all* the run's visits in the target's zone and ``final`` the share of the last
episode's visits.

Each metric gets one of four verdicts (:data:`VERDICTS`):

- ``holds``: the one-sided test in the paper's direction rejects its null at ``alpha``;
- ``reversed``: the one-sided test in the other direction does;
- ``not significant``: neither does;
- ``not learned``: every seed of both conditions is at zero: nothing to compare.

A claim's verdict is the metrics' common verdict, or both (``AUC reversed, final not
significant``) where they disagree.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlaux.experiments.stats import WelchResult, paired_not_worse, welch

#: The four verdicts of one metric, in the order tables list them.
VERDICTS = ("holds", "reversed", "not significant", "not learned")

#: The metrics every claim is tested on.
METRICS = ("auc", "final")

#: The claims' keys, in the order :func:`check_claims` returns them.
CLAIM_KEYS = ("target_not_harmed", "random_behaviour_hurts_target", "random_behaviour_hurts_online_target",
              "directed_beats_random_for_aux", "taskexplore_beats_random_tasks", "exploration_concentrates")

__all__ = ["CLAIM_KEYS", "Claim", "METRICS", "MetricTest", "VERDICTS", "check_claims", "decide", "format_claims"]


@dataclass(frozen=True)
class MetricTest:
    """The verdict of one claim on one metric: the tests both ways and the effect (mean a - mean b).

    >>> t = decide("auc", np.array([0.9, 0.8, 0.85]), np.array([0.2, 0.3, 0.25]))
    >>> t.verdict, round(t.effect, 3), t.p < 0.01
    ('holds', 0.6, True)
    """

    metric: str
    verdict: str
    effect: float
    forward: WelchResult | None
    reverse: WelchResult | None

    @property
    def p(self) -> float:
        """The p-value behind the verdict: of the reverse test when reversed, else of the forward one."""
        chosen = self.reverse if self.verdict == "reversed" else self.forward
        return float("nan") if chosen is None else chosen.p

    @property
    def mean_a(self) -> float:
        return float("nan") if self.forward is None else self.forward.mean_a

    @property
    def mean_b(self) -> float:
        return float("nan") if self.forward is None else self.forward.mean_b

    def to_dict(self) -> dict[str, Any]:
        return {"metric": self.metric, "verdict": self.verdict, "effect": self.effect, "p": self.p,
                "mean_a": self.mean_a, "mean_b": self.mean_b,
                "forward": None if self.forward is None else self.forward.to_dict(),
                "reverse": None if self.reverse is None else self.reverse.to_dict()}


def decide(metric: str, a: np.ndarray, b: np.ndarray, alpha: float = 0.05,
           margin: float | None = None) -> MetricTest:
    """The four-way verdict of "``a`` is greater than ``b``" on per-seed samples.

    Welch one-sided tests both ways; with a ``margin``, paired non-inferiority instead
    (holds: mean(a - b) > -margin; reversed: mean(a - b) < -margin). ``nan`` values
    (e.g. no finished episode) are dropped; an empty sample gives ``not learned`` only
    when the other is all zero too, else ``not significant`` without tests.

    >>> z = np.zeros(3)
    >>> decide("auc", z, z).verdict, decide("auc", np.array([0.1, 0.2, 0.1]), np.array([0.5, 0.6, 0.55])).verdict
    ('not learned', 'reversed')
    >>> decide("final", np.array([0.5, 0.6, 0.4]), np.array([0.5, 0.4, 0.6])).verdict
    'not significant'
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if margin is not None:  # paired: drop a seed if either side is undefined
        keep = ~(np.isnan(a) | np.isnan(b))
        a, b = a[keep], b[keep]
    else:
        a, b = a[~np.isnan(a)], b[~np.isnan(b)]
    if np.all(a == 0) and np.all(b == 0):
        return MetricTest(metric, "not learned", 0.0, None, None)
    if a.size == 0 or b.size == 0:
        return MetricTest(metric, "not significant", float("nan"), None, None)
    if margin is None:
        forward, reverse = welch(a, b, "greater"), welch(a, b, "less")
    else:
        forward, reverse = paired_not_worse(a, b, margin, "greater"), paired_not_worse(a, b, margin, "less")
    if forward.p < alpha:
        verdict = "holds"
    elif reverse.p < alpha:
        verdict = "reversed"
    else:
        verdict = "not significant"
    return MetricTest(metric, verdict, float(a.mean() - b.mean()), forward, reverse)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, the tests run on it (one per metric) and its verdict.

    >>> Claim("k", "A claim.", "a test").verdict
    'not tested'
    >>> auc = decide("auc", np.array([0.1, 0.2, 0.1]), np.array([0.5, 0.6, 0.55]))
    >>> final = decide("final", np.array([1.0, 0.9, 1.0]), np.array([1.0, 1.0, 0.9]))
    >>> c = Claim("k", "A claim.", "Welch", (auc, final))
    >>> c.verdict, c.agree, c.by_metric["auc"].verdict
    ('AUC reversed, final not significant', False, 'reversed')
    """

    key: str
    statement: str
    test: str
    tests: tuple[MetricTest, ...] = ()
    note: str = ""
    metric_names: dict[str, str] = field(default_factory=lambda: {"auc": "AUC", "final": "final"})

    @property
    def by_metric(self) -> dict[str, MetricTest]:
        return {t.metric: t for t in self.tests}

    @property
    def agree(self) -> bool:
        """Do all the metrics give the same verdict?"""
        return len({t.verdict for t in self.tests}) <= 1

    @property
    def verdict(self) -> str:
        if not self.tests:
            return "not tested"
        if self.agree:
            return self.tests[0].verdict
        return ", ".join(f"{self.metric_names.get(t.metric, t.metric)} {t.verdict}" for t in self.tests)

    def to_dict(self) -> dict[str, Any]:
        return {"key": self.key, "statement": self.statement, "test": self.test, "verdict": self.verdict,
                "agree": self.agree, "tests": [t.to_dict() for t in self.tests], "note": self.note,
                "metric_names": dict(self.metric_names)}


def _field(run: Any, key: str) -> Any:
    """A field of a :class:`~ltlaux.experiments.records.RunRecord` (or of a mapping with the same keys)."""
    return run[key] if isinstance(run, Mapping) else getattr(run, key)


def _metric(runs: Sequence[Any], curve: str, kind: str) -> np.ndarray:
    """Per seed: the mean (``auc``) or the last value (``final``) of a curve, ignoring ``nan``."""
    values = []
    for run in runs:
        c = np.asarray(_field(run, curve), dtype=float)
        if kind == "auc":
            values.append(float(np.nanmean(c)) if not np.all(np.isnan(c)) else float("nan"))
        else:
            values.append(float(c[-1]))
    return np.asarray(values)


def _share(runs: Sequence[Any], key: str) -> np.ndarray:
    return np.asarray([float(_field(run, key)) for run in runs])


Sampler = Callable[[Sequence[Any], str], np.ndarray]


def _curve(name: str) -> Sampler:
    return lambda runs, kind: _metric(runs, name, kind)


def _zone(runs: Sequence[Any], kind: str) -> np.ndarray:
    return _share(runs, "zone_share_all" if kind == "auc" else "zone_share_last")


def check_claims(
    by_condition: Mapping[str, Sequence[Any]],
    alpha: float = 0.05,
    margin: float = 0.05,
) -> list[Claim]:
    """Test the paper's claims on runs grouped by condition.

    Each run is a :class:`~ltlaux.experiments.records.RunRecord` (or a mapping with its
    keys): the curves ``target_return`` (greedy evaluation), ``target_online`` (share of
    training episodes that satisfied the target), ``aux_success`` and the shares of
    visits in the target's zone ``zone_share_all`` and ``zone_share_last``. Missing
    conditions give claims that are "not tested".

    >>> from ltlaux.experiments.examples import toy_record as run
    >>> good = lambda c, s: run(c, s, target=[0.5 + s / 10, 1.0], aux=[0.5, 0.9 - s / 10], zone_last=0.9 - s / 10)
    >>> runs = {"ours": [good("ours", 0), good("ours", 1)], "single": [good("single", 0), good("single", 1)],
    ...         "baseline1": [run("baseline1", s, target=[0.1, 0.2 + s / 10], aux=[0.1, 0.2 + s / 10],
    ...                           zone_last=0.2 + s / 10) for s in (0, 1)],
    ...         "baseline2": [run("baseline2", s, target=[0.5, 1.0], aux=[0.1, 0.1 + s / 10]) for s in (0, 1)]}
    >>> [c.verdict for c in check_claims(runs)]
    ['holds', 'holds', 'holds', 'holds', 'holds', 'holds']
    """
    ours = by_condition.get("ours")
    claims: list[Claim] = []

    def add(key: str, statement: str, test: str, other: str, sample: Sampler, *, paired: bool = False,
            note: Callable[[Sequence[Any], Sequence[Any]], str] | None = None,
            names: dict[str, str] | None = None) -> None:
        runs_b = by_condition.get(other)
        metric_names = names or {"auc": "AUC", "final": "final"}
        if not ours or not runs_b:
            claims.append(Claim(key, statement, test, (), f"needs conditions ours and {other}", metric_names))
            return
        samples = {kind: (sample(ours, kind), sample(runs_b, kind)) for kind in METRICS}
        if all(np.all(np.isnan(np.asarray(x, dtype=float))) for pair in samples.values() for x in pair):
            claims.append(Claim(key, statement, test, (), "not measured in this environment (no value in any run: "
                                "no zones, or no world of cells)", metric_names))
            return
        tests = tuple(decide(kind, a, b, alpha, margin if paired else None) for kind, (a, b) in samples.items())
        claims.append(Claim(key, statement, test, tests, note(ours, runs_b) if note else "", metric_names))

    def identical_note(a: Sequence[Any], b: Sequence[Any]) -> str:
        diff = float(np.max(np.abs(np.asarray([_field(r, "target_return") for r in a], float)
                                   - np.asarray([_field(r, "target_return") for r in b], float))))
        if diff == 0:
            # The behaviour follows only the target and the target's Q tables do not depend
            # on the other tasks: the curves are equal by construction, and the test is exact.
            return "identical curves, by construction (max |difference| 0)"
        return f"max |difference| between the curves: {diff:.3g}"

    add("target_not_harmed",
        "Learning the auxiliary tasks does not harm the target task (ours vs target alone).",
        f"non-inferiority, paired one-sided t-test on the target reward, margin {margin}", "single",
        _curve("target_return"), paired=True, note=identical_note)
    add("random_behaviour_hurts_target",
        "A random behaviour policy learns the target worse than ε-greedy on the target (greedy evaluation).",
        "Welch one-sided, target reward of the greedy policy: ours > baseline 1", "baseline1",
        _curve("target_return"))
    add("random_behaviour_hurts_online_target",
        "A random behaviour policy collects less target reward while learning than ε-greedy on the target.",
        "Welch one-sided, share of training episodes that satisfied the target: ours > baseline 1",
        "baseline1", _curve("target_online"))
    add("directed_beats_random_for_aux",
        "TaskExplore aux tasks are learned better under directed (ε-greedy) than random exploration.",
        "Welch one-sided, aux success: ours > baseline 1", "baseline1", _curve("aux_success"))
    add("taskexplore_beats_random_tasks",
        "TaskExplore aux tasks benefit more from directed exploration than random sequential tasks.",
        "Welch one-sided, aux success: ours > baseline 2", "baseline2", _curve("aux_success"))
    zones = sorted({getattr(r, "zone", None) or "" for r in (ours or [])} - {""})
    where = f" ({', '.join(zones)})" if zones else ""
    add("exploration_concentrates",
        f"Late ε-greedy exploration concentrates in the target's zone{where} more than random exploration does.",
        "Welch one-sided, share of visits in the target's zone (all visits; last episode): ours > baseline 1",
        "baseline1", _zone,
        note=lambda a, b: (f"ours first→last episodes: {np.mean(_share(a, 'zone_share_first')):.2f}"
                           f" → {np.mean(_share(a, 'zone_share_last')):.2f}"),
        names={"auc": "all visits", "final": "last episode"})
    return claims


def _metric_text(c: Claim, t: MetricTest) -> str:
    name = c.metric_names.get(t.metric, t.metric)
    if t.forward is None:
        return f"{name}: {t.verdict}"
    return f"{name} {t.mean_a:.3f} vs {t.mean_b:.3f} (Δ {t.effect:+.3f}, p={t.p:.3g})"


def format_claims(claims: Sequence[Claim]) -> str:
    """A plain-text list of the claims, their tests on both metrics and verdicts.

    >>> a, b = np.array([2.0, 3.0, 2.5]), np.array([0.0, 1.0, 0.5])
    >>> c = Claim("k", "More is more.", "Welch", (decide("auc", a, b), decide("final", a, b)))
    >>> print(format_claims([c]))
    [          HOLDS] More is more.
                      Welch: AUC 2.500 vs 0.500 (Δ +2.000, p=0.00402); final 2.500 vs 0.500 (Δ +2.000, p=0.00402)
    """
    lines = []
    for c in claims:
        detail = "; ".join(_metric_text(c, t) for t in c.tests)
        verdict = c.verdict.upper() if c.agree else "MIXED"
        lines.append(f"[{verdict:>15}] {c.statement}\n"
                     f"                  {c.test}: {detail} {c.note}".rstrip())
        if not c.agree:
            lines.append(f"                  verdicts differ: {c.verdict}")
    return "\n".join(lines)
