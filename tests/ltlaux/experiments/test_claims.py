"""Four-way verdicts on constructed samples: holds, reversed, not significant, not learned."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from ltlaux.errors import ConfigError
from ltlaux.experiments.claims import CLAIM_KEYS, VERDICTS, check_claims, decide, format_claims
from ltlaux.experiments.report import claims_markdown, finite_json
from ltlaux.experiments.stats import paired_not_worse
from ltlaux.experiments.examples import toy_record

HIGH = np.array([0.80, 0.85, 0.90, 0.82, 0.88])
LOW = np.array([0.20, 0.25, 0.30, 0.22, 0.28])
MID = np.array([0.50, 0.60, 0.40, 0.55, 0.45])
MID2 = np.array([0.52, 0.41, 0.58, 0.47, 0.53])
ZERO = np.zeros(5)


@pytest.mark.parametrize("a, b, verdict", [
    (HIGH, LOW, "holds"),
    (LOW, HIGH, "reversed"),
    (MID, MID2, "not significant"),
    (ZERO, ZERO, "not learned"),
    (ZERO, LOW, "reversed"),          # one side at zero is a comparison, not "not learned"
    (np.ones(5), np.ones(5), "not significant"),   # both at the ceiling: equal, no direction
])
def test_welch_verdicts(a, b, verdict):
    assert decide("auc", a, b).verdict == verdict
    assert set(VERDICTS) == {"holds", "reversed", "not significant", "not learned"}


@pytest.mark.parametrize("a, b, verdict", [
    (HIGH, HIGH - 0.01 + np.array([0, 0.01, -0.01, 0.005, 0.0]), "holds"),   # within the margin
    (LOW, HIGH, "reversed"),                                                # far worse: inferior
    (MID, MID + np.array([0.0, 0.3, -0.3, 0.2, -0.1]), "not significant"),
    (ZERO, ZERO, "not learned"),
])
def test_non_inferiority_verdicts(a, b, verdict):
    assert decide("auc", a, b, margin=0.05).verdict == verdict


def test_nan_values_are_dropped():
    a = np.array([0.8, np.nan, 0.9, 0.85])
    assert decide("final", a, LOW).verdict == "holds"
    assert decide("final", np.full(3, np.nan), ZERO).verdict == "not learned"
    assert decide("final", np.full(3, np.nan), LOW).verdict == "not significant"


def _runs(condition, targets, auxes, zones=None):
    zones = zones or [0.2] * len(targets)
    return [toy_record(condition, i, target=list(t), aux=list(x), zone_last=z, zone_share_all=z)
            for i, (t, x, z) in enumerate(zip(targets, auxes, zones))]


def test_each_claim_gets_each_state_from_constructed_runs():
    rng = np.random.default_rng(0)
    noise = lambda: rng.uniform(-0.02, 0.02, 2)
    ours = _runs("ours", [[0.0, 0.0]] * 5, [np.array([0.1, 0.2]) + noise() for _ in range(5)],
                 [0.8 + 0.01 * i for i in range(5)])
    b1 = _runs("baseline1", [[0.0, 0.0]] * 5, [np.array([0.6, 0.9]) + noise() for _ in range(5)],
               [0.1 + 0.01 * i for i in range(5)])
    b2 = _runs("baseline2", [[0.0, 0.0]] * 5, [np.array([0.1, 0.2]) + noise() for _ in range(5)])
    claims = {c.key: c for c in check_claims({"ours": ours, "baseline1": b1, "baseline2": b2})}
    assert list(claims) == list(CLAIM_KEYS)
    assert claims["target_not_harmed"].verdict == "not tested"
    assert claims["random_behaviour_hurts_target"].verdict == "not learned"
    assert claims["directed_beats_random_for_aux"].verdict == "reversed"
    assert claims["taskexplore_beats_random_tasks"].verdict == "not significant"
    assert claims["exploration_concentrates"].verdict == "holds"


def test_auc_and_final_can_disagree_and_both_are_printed():
    # ours learns faster (AUC) but both end at the ceiling (final).
    ours = _runs("ours", [[0.6 + 0.01 * i, 1.0] for i in range(5)], [[0.5, 1.0]] * 5)
    b1 = _runs("baseline1", [[0.1 + 0.01 * i, 1.0] for i in range(5)], [[0.5, 1.0]] * 5)
    claim = next(c for c in check_claims({"ours": ours, "baseline1": b1}) if c.key == "random_behaviour_hurts_target")
    assert not claim.agree
    assert claim.verdict == "AUC holds, final not significant"
    assert {t.metric: t.verdict for t in claim.tests} == {"auc": "holds", "final": "not significant"}
    text = format_claims([claim])
    assert "MIXED" in text and "AUC 0.810 vs 0.560" in text and "final 1.000 vs 1.000" in text
    assert "AUC **holds**, final **not significant**" in claims_markdown([claim])
    json.dumps(finite_json(claim.to_dict()), allow_nan=False)


def test_paired_alternative_is_checked():
    with pytest.raises(ConfigError, match=re.escape("expected alternative 'greater' or 'less', got 'two-sided'")):
        paired_not_worse(HIGH, LOW, 0.05, "two-sided")
