"""Write a paper sweep to disk (JSON, CSV, PNG figures) and format its summary table."""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ltlaux._atomic import atomic_write
from ltlaux.experiments.claims import check_claims, format_claims
from ltlaux.experiments.figures import curve_figure, heatmap_grid, results_figure
from ltlaux.experiments.records import AUX_GROUPS, RECORD_FORMAT, PaperResults, aux_task_rows
from ltlaux.experiments.config import PaperConfig


def finite_json(value: Any) -> Any:
    """``value`` with every non-finite float (``nan``, ``inf``) replaced by ``None``, recursively,
    so that ``json.dumps(..., allow_nan=False)`` writes it (numpy scalars become Python numbers).

    >>> finite_json({"p": float("nan"), "t": [1.0, float("inf")], "n": np.int64(3)})
    {'p': None, 't': [1.0, None], 'n': 3}
    """
    if isinstance(value, Mapping):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_curves_csv(results: PaperResults, path: Path) -> Path:
    """One row per (condition, seed, evaluation step), with every curve's value.

    >>> import tempfile
    >>> from ltlaux.experiments.examples import toy_results
    >>> with tempfile.TemporaryDirectory() as d:
    ...     lines = write_curves_csv(toy_results(), Path(d) / "c.csv").read_text().splitlines()
    >>> lines[0], len(lines)
    ('condition,seed,step,target_return,target_success,target_online,aux_success,aux_return', 25)
    """
    keys = ("target_return", "target_success", "target_online", "aux_success", "aux_return")
    rows = [["condition", "seed", "step", *keys]]
    for run in results.runs:
        values = {k: getattr(run, k) for k in keys}
        for i, step in enumerate(run.steps):
            rows.append([run.condition, run.seed, step,
                         *[("" if values[k][i] is None or np.isnan(values[k][i]) else f"{values[k][i]:.6g}")
                           for k in keys]])
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    return path


def write_aux_tasks_csv(results: PaperResults, path: Path) -> Path:
    """One row per (condition, seed, auxiliary task): optimum, zone, groups, success and return.

    >>> import tempfile
    >>> from ltlaux.experiments.examples import toy_results
    >>> with tempfile.TemporaryDirectory() as d:
    ...     write_aux_tasks_csv(toy_results(), Path(d) / "a.csv").read_text().splitlines()[0]
    'condition,seed,task,optimal_steps,zone,short,in_zone,success_final,success_auc,return_final,return_auc'
    """
    keys = ("condition", "seed", "task", "optimal_steps", "zone", "short", "in_zone", "success_final",
            "success_auc", "return_final", "return_auc")
    rows = [list(keys)]
    for run in results.runs:
        for row in aux_task_rows(run):
            rows.append([("" if isinstance(row[k], float) and np.isnan(row[k]) else
                          f"{row[k]:.6g}" if isinstance(row[k], float) else row[k]) for k in keys])
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    return path


def format_aux_breakdown(results: PaperResults) -> str:
    """Aux-task success and normalised return by group, per condition (plain text).

    >>> from ltlaux.experiments.examples import toy_results
    >>> format_aux_breakdown(toy_results()).splitlines()[0].split()[:3]
    ['condition', 'group', 'tasks']
    """
    names = {"all": "all", "short": "≤ target length", "long": "> target length",
             "in_zone": "in target's zone", "out_zone": "other zones"}
    head = (f"{'condition':<10} {'group':<17} {'tasks':>5} {'success final':>13} {'success AUC':>11} "
            f"{'return final':>12} {'return AUC':>10}")
    lines = [head, "-" * len(head)]

    def f(v: float) -> str:
        return "—" if v is None or np.isnan(v) else f"{v:.3f}"

    for row in results.summary_rows():
        if row["condition"] == "single":
            continue
        for group in AUX_GROUPS:
            g = row["aux"][group]
            lines.append(f"{row['condition']:<10} {names[group]:<17} {g['tasks']:>5.1f} {f(g['success_final']):>13} "
                         f"{f(g['success_auc']):>11} {f(g['return_final']):>12} {f(g['return_auc']):>10}")
    return "\n".join(lines)


def heatmap_panels(results: PaperResults) -> list[tuple[str, np.ndarray]]:
    """Figure (c): first and last episode visits, ε-greedy (ours) vs random (baseline 1), summed over seeds.

    >>> from ltlaux.experiments.examples import toy_results
    >>> [title for title, counts in heatmap_panels(toy_results())]   # doctest: +NORMALIZE_WHITESPACE
    ['random behaviour, first episode (2 seeds)', 'random behaviour, last episode (2 seeds)',
     'ε-greedy behaviour, first episode (2 seeds)', 'ε-greedy behaviour, last episode (2 seeds)']
    """
    groups = results.by_condition()
    panels = []
    for condition, name in (("baseline1", "random"), ("ours", "ε-greedy")):
        runs = groups.get(condition) or []
        if not runs:
            continue
        for key, when in (("visits_first", "first episode"), ("visits_last", "last episode")):
            counts = np.sum([np.asarray(getattr(r, key)) for r in runs], axis=0)
            panels.append((f"{name} behaviour, {when} ({len(runs)} seeds)", counts))
    return panels


def write_outputs(results: PaperResults, out: str | Path, *, clusters: bool = True,
                  encoder: Any = None) -> dict[str, str]:
    """Write results.json, runs.json, curves.csv, summary.md and the figures (a)-(d) under ``out``.

    ``clusters=False`` skips figure (d) (which embeds the catalogue with ``encoder``,
    MiniLM by default). Every text file is written atomically.

    >>> import tempfile
    >>> from ltlaux.experiments.examples import toy_results
    >>> with tempfile.TemporaryDirectory() as d:
    ...     sorted(write_outputs(toy_results(), d, clusters=False))
    ['aux_tasks', 'curves', 'fig_a_target', 'fig_b_aux', 'fig_heatmaps', 'fig_results', 'results', 'runs', 'summary']
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, str] = {}
    summary = finite_json(results.to_dict())
    atomic_write(out / "results.json", json.dumps(summary, indent=1, allow_nan=False))
    files["results"] = str(out / "results.json")
    atomic_write(out / "runs.json", json.dumps({"format": RECORD_FORMAT, "config": summary["config"],
                                                 "runs": [r.to_json() for r in results.runs]}, allow_nan=False))
    files["runs"] = str(out / "runs.json")
    files["curves"] = str(write_curves_csv(results, out / "curves.csv"))
    files["aux_tasks"] = str(write_aux_tasks_csv(results, out / "aux_tasks.csv"))
    atomic_write(out / "summary.md", format_markdown(results))
    files["summary"] = str(out / "summary.md")

    steps, target = results.curves("target_return")
    _, online = results.curves("target_online")
    _, aux = results.curves("aux_success")
    label = TARGET_LABELS[results.return_kind]
    files["fig_results"] = str(results_figure(steps, target, aux, out / "results.png", results.config.seeds,
                                              online=online, target_label=label))
    n = results.config.seeds
    files["fig_a_target"] = str(curve_figure(steps, target, out / "fig_a_target.png", label,
                                             f"(a) target task (mean, 95% CI, {n} seeds)"))
    files["fig_b_aux"] = str(curve_figure(steps, aux, out / "fig_b_aux.png", "success rate over auxiliary tasks",
                                          f"(b) auxiliary tasks (mean, 95% CI, {n} seeds)"))

    import homegrid

    from ltlaux.envs.loading import env_catalogue

    env = results.config.make_env()

    def draw_panel(ax, counts, title):
        homegrid.draw_heatmap(ax, env, counts, show_counts=False)
        ax.set_title(title, fontsize=9)

    panels = heatmap_panels(results) if _visits_on_cells(results, env) else []
    if panels:
        files["fig_heatmaps"] = str(heatmap_grid(draw_panel, panels, out / "fig_c_heatmaps.png"))
    catalogue = env_catalogue(env)
    if clusters and catalogue is not None:
        from ltlaux.generation.clustering import cluster_objects, plot_clusters

        seed = results.config.base_seed
        panels = [(title, cluster_objects(catalogue, encoder, source=source, seed=seed))
                  for title, source in (("(d) object names", "names"), ("(d) object descriptions", None))]
        highlight = tuple(n for n in ("kitchen_cabinet", "bathroom_cabinet") if n in catalogue)
        files["fig_clusters"] = str(plot_clusters(panels, out / "fig_d_clusters.png", highlight=highlight))
    return files


#: The y label of the target's greedy curve, by :attr:`PaperResults.return_kind`.
TARGET_LABELS = {"normalised": "normalised discounted reward (greedy policy)",
                 "discounted": "discounted reward (greedy policy; optimum unknown)"}


def _visits_on_cells(results: PaperResults, env: Any) -> bool:
    """Whether the runs counted visits per cell of ``env``'s homegrid world (heat maps need that).

    >>> import homegrid
    >>> from ltlaux.experiments.examples import toy_results
    >>> _visits_on_cells(toy_results(), homegrid.make())
    True
    """
    world = getattr(env.unwrapped, "world", None)
    return world is not None and results.return_kind == "normalised" and all(
        len(r.visits) == world.num_cells for r in results.runs)


def settings_text(cfg: PaperConfig) -> str:
    """The learner's settings in one phrase, with each condition's overrides.

    >>> from ltlaux.experiments.config import PaperConfig
    >>> settings_text(PaperConfig().with_changes(overrides=["baseline1.q_init=1"]))
    'ε 0.1, α 0.5, γ 0.95, horizon 1000, q_init 0.001 (baseline1: q_init 1)'
    """
    t = cfg.train
    text = f"ε {t.epsilon:g}, α {t.alpha:g}, γ {t.gamma:g}, horizon {t.horizon}, q_init {t.q_init:g}"
    by: dict[str, list[str]] = {}
    for condition, name, value in cfg.overrides:
        by.setdefault(condition, []).append(f"{name} {value:g}")
    if by:
        text += " (" + "; ".join(f"{c}: {', '.join(v)}" for c, v in by.items()) + ")"
    return text


def rollouts_note(results: PaperResults) -> str | None:
    """How many greedy rollouts each curve point is, when more than one (a stochastic or
    unknown env: ``eval_episodes``, recorded per run).

    >>> from ltlaux.experiments.examples import toy_results
    >>> r = toy_results(); rollouts_note(r) is None
    True
    >>> for run in r.runs:
    ...     run.train["eval_episodes"] = 10
    >>> rollouts_note(r)
    'greedy curve points (target reward, aux success) are means of 10 rollouts per task (the env is stochastic or not known to be deterministic; --eval-episodes)'
    """
    counts = sorted({int(r.train.get("eval_episodes") or 1) for r in results.runs})
    if counts in ([], [1]):
        return None
    n = " to ".join(str(c) for c in (counts[0], counts[-1]) if c) if len(counts) > 1 else str(counts[0])
    return (f"greedy curve points (target reward, aux success) are means of {n} rollouts per task (the env is "
            "stochastic or not known to be deterministic; --eval-episodes)")


def never_satisfied_note(results: PaperResults) -> str | None:
    """One line when, in some seeds of a condition whose behaviour follows the target
    (ours, baseline 2, target alone: epsilon-greedy on it), no training episode satisfied the
    target: its reward was never seen, nothing was learned for it. Says what to try.

    >>> from ltlaux.experiments.examples import toy_results
    >>> never_satisfied_note(toy_results()) is None
    True
    >>> r = toy_results()
    >>> for run in r.runs:
    ...     run.accepted_episodes = 0
    >>> print(never_satisfied_note(r))  # doctest: +NORMALIZE_WHITESPACE
    no training episode satisfied the target in 2 of 2 seeds of ours, 2 of 2 of baseline 2, 2 of 2 of target alone
    (2,000 steps each): the target's reward was never seen, so nothing was learned for it; try more steps
    (--steps) or a larger --q-init than 0.001 (docs/claims.md)
    """
    names = {"ours": "ours", "baseline2": "baseline 2", "single": "target alone"}
    parts = []
    for condition, label in names.items():
        runs = [r for r in results.runs if r.condition == condition]
        never = sum(1 for r in runs if r.accepted_episodes == 0)
        if never:
            parts.append(f"{never} of {len(runs)}" + (" seeds" if not parts else "") + f" of {label}")
    if not parts:
        return None
    cfg = results.config
    hint = ("more steps (--steps) or a larger --epsilon" if cfg.learner == "deep" else
            "more steps (--steps) or an optimistic start (--q-init 0.001: epsilon-greedy exploration then tries "
            "untried actions first; docs/claims.md)" if cfg.train.q_init <= 0 else
            f"more steps (--steps) or a larger --q-init than {cfg.train.q_init:g} (docs/claims.md)")
    return (f"no training episode satisfied the target in {', '.join(parts)} ({cfg.train.steps:,} steps each): the "
            f"target's reward was never seen, so nothing was learned for it; try {hint}")


def format_summary(results: PaperResults) -> str:
    """The summary table and the claims, as printed by ``ltlaux experiment paper``.

    >>> from ltlaux.experiments.examples import toy_results
    >>> text = format_summary(toy_results())
    >>> text.splitlines()[0].split()[:3], "Claims of the paper" in text
    (['condition', 'target', 'reward'], True)
    """
    def fmt(v: Any, ci: Any) -> str:
        if v is None:
            return "—"
        return f"{v:.3f} [{ci[0]:.2f}, {ci[1]:.2f}]"

    head = (f"{'condition':<10} {'target reward (final)':>24} {'target reward (AUC)':>24} "
            f"{'target online (AUC)':>24} {'aux success (final)':>24} {'aux success (AUC)':>24} "
            f"{'zone share':>10} {'states':>6}")
    lines = [head, "-" * len(head)]
    for row in results.summary_rows():
        lines.append(
            f"{row['condition']:<10} {fmt(row['target_return_final'], row['target_return_final_ci']):>24} "
            f"{fmt(row['target_return_auc'], row['target_return_auc_ci']):>24} "
            f"{fmt(row['target_online_auc'], row['target_online_auc_ci']):>24} "
            f"{fmt(row['aux_success_final'], row['aux_success_final_ci']):>24} "
            f"{fmt(row['aux_success_auc'], row['aux_success_auc_ci']):>24} "
            f"{_share_text(row['zone_share_last']):>10} {row['bank_states']:>6}"
        )
    cfg = results.config
    s = results.seconds
    reward = ("discounted and divided by the BFS optimum" if results.return_kind == "normalised" else
              "discounted (the env is reached through its step: optima unknown, nothing to divide by)")
    lines.append(f"target reward: greedy policy from the start, {reward}; "
                 "target online: share of training episodes that satisfied the target; "
                 "zone share: visits of the last episode in the target's zone; AUC: mean over the curve; "
                 "[95% t interval over seeds, clipped to [0, 1]]")
    lines.append("")
    lines.append(f"{cfg.seeds} seeds x {len(cfg.conditions)} conditions, {cfg.train.steps:,} steps each, "
                 f"{settings_text(cfg)}; "
                 f"backend {results.backend}: generation {s['generate']:.1f} s, training {s['train']:.1f} s, "
                 f"total {s['total']:.1f} s (median run {s['train_run_median']:.2f} s)")
    if cfg.env_id is not None:
        lines.append(f"environment {cfg.env_id}" + (f" {dict(cfg.env_args)}" if cfg.env_args else "")
                     + (f", labeller {cfg.labeller}" if cfg.labeller else ""))
    rollouts = rollouts_note(results)
    if rollouts:
        lines.append(rollouts)
    discovered = any(r.context_steps and r.condition == "baseline2" for r in results.runs)
    if discovered:
        lines.append(f"the env has no object catalogue: the objects are the propositions an exploration of "
                     f"{cfg.explore_steps:,} steps per seed saw, paid for before learning by every condition with "
                     f"auxiliary tasks (docs/learning.md)")
    if cfg.context != "descriptions":
        extra = (f"; it explored the {'environment' if cfg.env_id else 'house'} for {cfg.explore_steps:,} steps per "
                 f"seed before learning, on top of the steps of ours and baseline 1"
                 if cfg.context in ("experience", "hybrid") else "")
        lines.append(f"auxiliary tasks of ours and baseline 1 from the {cfg.context} context{extra} "
                     f"(docs/context.md)")
    lines.append("")
    kind = "normalised discounted return" if results.return_kind == "normalised" else "discounted return"
    lines.append(f"Auxiliary tasks by group (greedy success and {kind}; per seed the mean "
                 "over the group's tasks, then the mean over seeds):")
    lines.append(format_aux_breakdown(results))
    lines.append("")
    lines.append(f"Mechanism: share of the {'environment' if cfg.env_id else 'house'}'s reachable cells visited "
                 "(whole run / last episode), "
                 "training episodes (median over seeds):")
    for row in results.summary_rows():
        lines.append(f"  {row['condition']:<10} covers {_share_text(row['coverage_all'])} / "
                     f"{_share_text(row['coverage_last'])}, {row['episodes_median']:,.0f} episodes, "
                     f"{_share_text(row['zone_share_all'])} of all visits in the target's zone")
    lines.append("")
    note = never_satisfied_note(results)
    if note is not None:
        lines.append(f"Warning: {note}.")
        lines.append("")
    lines.append("Claims of the paper (one-sided tests both ways at alpha = 0.05, on AUC and final values; "
                 "verdicts: holds, reversed, not significant, not learned):")
    lines.append(format_claims(check_claims(results.by_condition())))
    return "\n".join(lines)


def _share_text(value: Any) -> str:
    """A share with two decimals, or ``—`` when it was not measured (``nan``/``None``).

    >>> _share_text(0.256), _share_text(float("nan"))
    ('0.26', '—')
    """
    return "—" if value is None or not np.isfinite(value) else f"{value:.2f}"


def claims_markdown(claims: list[Any]) -> str:
    """The claims as a Markdown table: both metrics (means, effect, p) and the four-way verdict.

    >>> from ltlaux.experiments.examples import toy_results
    >>> md = claims_markdown(check_claims(toy_results().by_condition()))
    >>> md.splitlines()[0]
    '| claim | test | AUC: ours vs other (Δ, p) | final: ours vs other (Δ, p) | verdict |'
    """
    def cell(c: Any, metric: str) -> str:
        t = c.by_metric.get(metric)
        if t is None:
            return "—"
        name = c.metric_names.get(metric, metric)
        prefix = "" if name in ("AUC", "final") else f"{name}: "
        if t.forward is None:
            return f"{prefix}{t.verdict}"
        return f"{prefix}{t.mean_a:.3f} vs {t.mean_b:.3f} ({t.effect:+.3f}, p = {t.p:.2g})"

    lines = ["| claim | test | AUC: ours vs other (Δ, p) | final: ours vs other (Δ, p) | verdict |",
             "|---|---|---|---|---|"]
    for c in claims:
        if c.agree:
            verdict = f"**{c.verdict}**"
        else:
            verdict = ", ".join(f"{c.metric_names.get(t.metric, t.metric)} **{t.verdict}**" for t in c.tests)
        lines.append(f"| {c.statement} | {c.test} | {cell(c, 'auc')} | {cell(c, 'final')} | {verdict} |")
    return "\n".join(lines)


def format_markdown(results: PaperResults) -> str:
    """The summary table and the claims as Markdown (written to ``summary.md``).

    >>> from ltlaux.experiments.examples import toy_results
    >>> md = format_markdown(toy_results())
    >>> md.splitlines()[2].split(" | ")[0], md.count("| claim |")
    ('| ours', 1)
    """
    def fmt(v: Any, ci: Any) -> str:
        return "—" if v is None else f"{v:.3f} [{ci[0]:.2f}, {ci[1]:.2f}]"

    names = {"ours": "ours", "baseline1": "baseline 1", "baseline2": "baseline 2", "single": "target alone"}
    lines = ["| condition | target reward, final | target reward, AUC | target online, AUC "
             "| aux success, final | aux success, AUC | last-episode share in the target's zone | bank states |",
             "|---|---|---|---|---|---|---|---|"]
    for row in results.summary_rows():
        lines.append(
            f"| {names.get(row['condition'], row['condition'])} "
            f"| {fmt(row['target_return_final'], row['target_return_final_ci'])} "
            f"| {fmt(row['target_return_auc'], row['target_return_auc_ci'])} "
            f"| {fmt(row['target_online_auc'], row['target_online_auc_ci'])} "
            f"| {fmt(row['aux_success_final'], row['aux_success_final_ci'])} "
            f"| {fmt(row['aux_success_auc'], row['aux_success_auc_ci'])} "
            f"| {_share_text(row['zone_share_last'])} | {row['bank_states']} |")
    lines.append("")
    lines.append("Mean over seeds [95% t interval over seeds, clipped to [0, 1]]; AUC is the mean over the learning curve.")
    lines.append("")
    note = never_satisfied_note(results)
    if note is not None:
        lines.append(f"**Warning**: {note}.")
        lines.append("")
    lines.extend(claims_markdown(check_claims(results.by_condition())).splitlines())
    return "\n".join(lines) + "\n"


__all__ = ["never_satisfied_note", "format_aux_breakdown", "write_aux_tasks_csv", "claims_markdown", "settings_text", "finite_json", "write_outputs", "format_summary", "format_markdown", "write_curves_csv", "heatmap_panels"]
