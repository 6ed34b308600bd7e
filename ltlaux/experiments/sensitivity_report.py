"""The sweep's report: the phase table (text and Markdown), the verdict heat map, the files.

One row per setting of a :class:`~ltlaux.experiments.sensitivity.SensitivityResults`, one
column per claim (verdict and effect size, both metrics where they disagree), beside the
mechanism numbers.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ltlaux.experiments.claims import CLAIM_KEYS, Claim
from ltlaux.experiments.sensitivity import AXES, SensitivityResults

__all__ = ["CLAIM_LABELS", "CODES", "format_phase_table", "phase_markdown", "phase_rows", "verdict_figure",
           "write_sensitivity"]

#: Short column names of the claims in the phase table.
CLAIM_LABELS = {
    "target_not_harmed": "not harmed",
    "random_behaviour_hurts_target": "target (greedy)",
    "random_behaviour_hurts_online_target": "target (online)",
    "directed_beats_random_for_aux": "aux: ε-greedy > random",
    "taskexplore_beats_random_tasks": "aux: TaskExplore > random tasks",
    "exploration_concentrates": "zone concentration",
}

#: One-letter-ish verdict codes of the text table.
CODES = {"holds": "H", "reversed": "R", "not significant": "ns", "not learned": "NL", "not tested": "—"}


def _tested_keys(results: SensitivityResults) -> list[str]:
    """The claims some setting could test (a sweep without ``single`` cannot test "not harmed")."""
    return [k for k in CLAIM_KEYS if any(c.tests for claims in results.claims for c in claims if c.key == k)]


def _cell(claim: Claim) -> str:
    """``H +0.18`` (both metrics agree; effect of the AUC), or ``R -0.17 / ns -0.06`` (AUC / final)."""
    if not claim.tests:
        return CODES["not tested"]
    parts = [f"{CODES[t.verdict]}" + ("" if t.verdict == "not learned" or math.isnan(t.effect)
                                      else f" {t.effect:+.2f}") for t in claim.tests]
    return parts[0] if claim.agree else " / ".join(parts)


def _axis_text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, int) and value >= 1_000:
        return f"{value / 1_000_000:g}M" if value >= 1_000_000 else f"{value / 1_000:g}k"
    return str(value)


def phase_rows(results: SensitivityResults) -> list[dict[str, Any]]:
    """One flat row per setting: the axes, per claim and metric the verdict, effect and p, the mechanism.

    >>> from ltlaux.experiments.examples import toy_sensitivity
    >>> row = phase_rows(toy_sensitivity())[0]
    >>> row["q_init"], row["random_behaviour_hurts_target.auc.verdict"]
    (0.0, 'reversed')
    """
    rows = []
    for setting, claims, mech in zip(results.settings, results.claims, results.mechanism):
        row: dict[str, Any] = dict(setting)
        for c in claims:
            row[f"{c.key}.verdict"] = c.verdict
            for t in c.tests:
                row[f"{c.key}.{t.metric}.verdict"] = t.verdict
                row[f"{c.key}.{t.metric}.effect"] = t.effect
                row[f"{c.key}.{t.metric}.p"] = t.p
        for condition, numbers in mech.items():
            for k, v in numbers.items():
                row[f"{condition}.{k}"] = v
        rows.append(row)
    return rows


def format_phase_table(results: SensitivityResults) -> str:
    """The phase table as text: axes that vary, one column per claim, mechanism columns.

    Claims no setting could test are left out, and so is "not harmed" where it holds in
    every row (it holds by construction wherever the target is learned).

    >>> from ltlaux.experiments.examples import toy_sensitivity
    >>> print(format_phase_table(toy_sensitivity()).splitlines()[2])
    0      | R -0.44         | R -0.44         | R -0.19                | H +0.68            | 10/2              | 0.00/0.00
    """
    axes = [a for a in AXES if len(results.grid.axis(a)) > 1] or ["scale"]
    keys = [k for k in _tested_keys(results) if k != "target_not_harmed" or
            any(c.verdict != "holds" for claims in results.claims for c in claims if c.key == k)]
    head = [*axes, *[CLAIM_LABELS[k] for k in keys], "episodes ε-g/rand", "covered last ε-g/rand"]
    body = []
    for setting, claims, mech in zip(results.settings, results.claims, results.mechanism):
        by = {c.key: c for c in claims}
        eg, rnd = mech.get("ours", {}), mech.get("baseline1", {})
        body.append([*[_axis_text(setting[a]) for a in axes], *[_cell(by[k]) for k in keys],
                     f"{eg.get('episodes', float('nan')):,.0f}/{rnd.get('episodes', float('nan')):,.0f}",
                     f"{_share(eg.get('coverage_last'))}/{_share(rnd.get('coverage_last'))}"])
    widths = [max(len(h), *(len(r[i]) for r in body)) for i, h in enumerate(head)]
    lines = [" | ".join(h.ljust(w) for h, w in zip(head, widths)).rstrip()]
    lines.append("-+-".join("-" * w for w in widths))
    lines.extend(" | ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip() for r in body)
    return "\n".join(lines)


def _share(value: Any) -> str:
    """Two decimals, or ``—`` for a share that was not measured (no world of cells).

    >>> _share(0.5), _share(float("nan")), _share(None)
    ('0.50', '—', '—')
    """
    return "—" if value is None or not np.isfinite(value) else f"{value:.2f}"


def phase_markdown(results: SensitivityResults) -> str:
    """The phase table as Markdown (for docs).

    >>> from ltlaux.experiments.examples import toy_sensitivity
    >>> phase_markdown(toy_sensitivity()).splitlines()[1].count("---")
    7
    """
    text = format_phase_table(results).splitlines()
    head = [h.strip() for h in text[0].split(" | ")]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for line in text[2:]:
        lines.append("| " + " | ".join(v.strip() for v in line.split(" | ")) + " |")
    return "\n".join(lines)


# ---- the figure ---------------------------------------------------------------------------

_COLOURS = {"holds": "#2ca02c", "reversed": "#d62728", "not significant": "#c7c7c7", "not learned": "#ffffff",
            "not tested": "#f0f0f0"}


def verdict_figure(results: SensitivityResults, path: str | Path, x: str = "steps", y: str = "q_init") -> Path:
    """A heat map of verdicts over two axes: one panel per (claim, metric).

    A panel's cell (x, y) holds one vertical stripe per setting of the other axes (in
    ``settings()`` order), coloured by its verdict.

    >>> import tempfile
    >>> from ltlaux.experiments.examples import toy_sensitivity
    >>> with tempfile.TemporaryDirectory() as d:
    ...     verdict_figure(toy_sensitivity(), Path(d) / "v.png", x="q_init", y="scale").read_bytes()[:4]
    b'\\x89PNG'
    """
    from matplotlib.patches import Patch, Rectangle

    from ltlaux.experiments.figures import _save, new_figure

    grid = results.grid
    xs, ys = grid.axis(x), grid.axis(y)
    others = [a for a in AXES if a not in (x, y) and len(grid.axis(a)) > 1]
    keys = _tested_keys(results)
    metrics = ("auc", "final")
    fig, axes = new_figure((9, 1.9 * len(keys) + 1.2), len(keys), 2, squeeze=False)
    for row, key in enumerate(keys):
        for col, metric in enumerate(metrics):
            ax = axes[row][col]
            cells: dict[tuple[int, int], list[str]] = {}
            for setting, claims in zip(results.settings, results.claims):
                claim = next(c for c in claims if c.key == key)
                t = claim.by_metric.get(metric)
                verdict = t.verdict if t is not None else "not tested"
                cells.setdefault((xs.index(setting[x]), ys.index(setting[y])), []).append(verdict)
            for (i, j), verdicts in cells.items():
                w = 1.0 / len(verdicts)
                for k, v in enumerate(verdicts):
                    blank = v == "not learned"  # hatched: the hatch takes the edge colour
                    ax.add_patch(Rectangle((i + k * w, j), w, 1, facecolor=_COLOURS[v], lw=0.5,
                                           edgecolor="#b0b0b0" if blank else "white", hatch="///" if blank else None))
            ax.set_xlim(0, len(xs))
            ax.set_ylim(0, len(ys))
            ax.set_xticks(np.arange(len(xs)) + 0.5, [_axis_text(v) for v in xs], fontsize=7)
            ax.set_yticks(np.arange(len(ys)) + 0.5, [_axis_text(v) for v in ys], fontsize=7)
            claim = next(c for c in results.claims[0] if c.key == key)
            ax.set_title(f"{CLAIM_LABELS[key]} — {claim.metric_names.get(metric, metric)}", fontsize=8)
            if row == len(keys) - 1:
                ax.set_xlabel(x, fontsize=8)
            if col == 0:
                ax.set_ylabel(y, fontsize=8)
    stripes = (f"stripes within a cell: {' × '.join(others)} in order "
               f"({'; '.join(f'{a} ' + ', '.join(_axis_text(v) for v in grid.axis(a)) for a in others)})"
               if others else "one setting per cell")
    handles = [Patch(facecolor=_COLOURS[v], edgecolor="grey", label=v, hatch="///" if v == "not learned" else None)
               for v in
               ("holds", "reversed", "not significant", "not learned")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"Verdicts of the paper's claims ({grid.seeds} seeds per setting); {stripes}", fontsize=8)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    return _save(fig, path, dpi=90)


def write_sensitivity(results: SensitivityResults, out: str | Path, x: str = "steps", y: str = "q_init") -> dict[str, str]:
    """Write sensitivity.json (strict), sensitivity.csv (one row per setting), phase.md and the heat map.

    >>> import tempfile
    >>> from ltlaux.experiments.examples import toy_sensitivity
    >>> with tempfile.TemporaryDirectory() as d:
    ...     sorted(write_sensitivity(toy_sensitivity(), d, x="q_init", y="scale"))
    ['csv', 'figure', 'json', 'phase']
    """
    import csv
    import json

    from ltlaux._atomic import atomic_write
    from ltlaux.experiments.report import finite_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = {}
    atomic_write(out / "sensitivity.json", json.dumps(finite_json(results.to_dict()), indent=1, allow_nan=False))
    files["json"] = str(out / "sensitivity.json")
    rows = phase_rows(results)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with open(out / "sensitivity.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for r in rows:
            writer.writerow(["" if r.get(k) is None or (isinstance(r.get(k), float) and math.isnan(r[k]))
                             else (f"{r[k]:.6g}" if isinstance(r.get(k), float) else r[k]) for k in columns])
    files["csv"] = str(out / "sensitivity.csv")
    atomic_write(out / "phase.md", phase_markdown(results) + "\n")
    files["phase"] = str(out / "phase.md")
    files["figure"] = str(verdict_figure(results, out / "sensitivity.png", x=x, y=y))
    return files
