"""Figures of the paper reproduction: learning curves with confidence bands and heatmaps.

Every function draws from plain arrays and writes a PNG; nothing here trains. Figures are
``matplotlib.figure.Figure`` objects on an Agg canvas (:func:`new_figure`), so importing
or using this module never switches the process's matplotlib backend.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import matplotlib.ticker
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ltlaux.experiments.stats import mean_ci
from ltlaux.plotting import new_figure

#: Display name and colour of each experimental condition.
CONDITION_STYLE: dict[str, tuple[str, str]] = {
    "ours": ("Ours: TaskExplore aux, ε-greedy on target", "tab:blue"),
    "baseline1": ("Baseline 1: TaskExplore aux, random behaviour", "tab:orange"),
    "baseline2": ("Baseline 2: random sequential aux, ε-greedy", "tab:green"),
    "single": ("Target alone (no aux tasks)", "black"),
}

#: Drawn last and dotted, so that a curve equal to another (the target alone vs ours) stays visible.
_ON_TOP = {"single": dict(ls=":", lw=1.4, zorder=5)}


def plot_curves(
    ax: Axes,
    steps: np.ndarray,
    curves: Mapping[str, np.ndarray],
    ylabel: str,
    title: str,
) -> None:
    """Draw, for each condition, the mean over seeds with its 95% CI band.

    ``curves[condition]`` has shape ``(seeds, len(steps))``; conditions whose
    curves are all NaN (no aux tasks) are skipped.

    >>> fig, ax = new_figure((6.4, 4.8))
    >>> plot_curves(ax, np.arange(3), {"ours": np.ones((2, 3))}, "y", "t")
    >>> len(ax.lines)
    1
    """
    for name, values in curves.items():
        values = np.asarray(values, dtype=float)
        if values.size == 0 or np.all(np.isnan(values)):
            continue
        label, colour = CONDITION_STYLE.get(name, (name, None))
        mean, lo, hi = mean_ci(values, bounds=(0.0, 1.0))
        style = _ON_TOP.get(name, dict(lw=1.8))
        ax.plot(steps, mean, label=label, color=colour, **style)
        if name not in _ON_TOP:
            ax.fill_between(steps, lo, hi, color=colour, alpha=0.2, lw=0)
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(_thousands))
    ax.set_xlabel("environment steps")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)


def _save(fig: Figure, path: str | Path, dpi: int) -> Path:
    """Write ``fig`` to ``path`` (creating its folder), return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


def _thousands(x: float, _pos: int | None = None) -> str:
    """Tick labels in thousands or millions.

    >>> _thousands(0), _thousands(150_000), _thousands(2_500_000)
    ('0', '150k', '2.5M')
    """
    if abs(x) >= 1_000_000:
        return f"{x / 1_000_000:g}M"
    if abs(x) >= 1_000:
        return f"{x / 1_000:g}k"
    return f"{x:g}"


def results_figure(
    steps: np.ndarray,
    target_return: Mapping[str, np.ndarray],
    aux_success: Mapping[str, np.ndarray],
    path: str | Path,
    n_seeds: int,
    online: Mapping[str, np.ndarray] | None = None,
    target_label: str = "normalised discounted reward (greedy policy)",
) -> Path:
    """Figures (a) and (b) side by side: target normalised reward (``target_label``) and aux success.

    With ``online`` curves (share of training episodes that satisfied the target) a
    middle panel shows the reward the behaviour actually collects while learning.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = results_figure(np.arange(3), {"ours": np.ones((2, 3))}, {"ours": np.ones((2, 3))},
    ...                        Path(d) / "r.png", 2)
    ...     p.read_bytes()[:4]
    b'\x89PNG'
    """
    panels = 3 if online is not None else 2
    fig, axes = new_figure((5.5 * panels, 4.2), 1, panels)
    plot_curves(axes[0], steps, target_return, target_label,
                f"(a) target task (mean, 95% CI, {n_seeds} seeds)")
    if online is not None:
        plot_curves(axes[1], steps, online, "share of training episodes satisfying it",
                    f"(a') target task while learning ({n_seeds} seeds)")
    plot_curves(axes[-1], steps, aux_success, "success rate over auxiliary tasks",
                f"(b) auxiliary tasks (mean, 95% CI, {n_seeds} seeds)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return _save(fig, path, dpi=90)


def curve_figure(
    steps: np.ndarray,
    curves: Mapping[str, np.ndarray],
    path: str | Path,
    ylabel: str,
    title: str,
) -> Path:
    """One learning-curve panel in its own PNG (figure (a) or (b) alone).

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     curve_figure(np.arange(3), {"ours": np.ones((2, 3))}, Path(d) / "a.png", "y", "t").read_bytes()[:4]
    b'\x89PNG'
    """
    fig, ax = new_figure((6, 4.4))
    plot_curves(ax, steps, curves, ylabel, title)
    if ax.get_legend_handles_labels()[0]:  # a condition without aux tasks draws no (b) curve
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return _save(fig, path, dpi=90)


def heatmap_grid(
    draw: Callable[[Axes, np.ndarray, str], object],
    panels: Sequence[tuple[str, np.ndarray]],
    path: str | Path,
    ncols: int = 2,
) -> Path:
    """Lay out several exploration heatmaps (title, per-cell counts) in one PNG.

    ``draw(ax, counts, title)`` draws one panel (e.g. with ``homegrid.draw_heatmap``).

    >>> import tempfile
    >>> draw = lambda ax, counts, title: ax.imshow(counts.reshape(2, 2))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = heatmap_grid(draw, [("a", np.arange(4)), ("b", np.ones(4)), ("c", np.zeros(4))],
    ...                      Path(d) / "h.png")
    ...     p.read_bytes()[:4]
    b'\x89PNG'
    """
    nrows = (len(panels) + ncols - 1) // ncols
    fig, axes = new_figure((5.2 * ncols, 4.4 * nrows), nrows, ncols, squeeze=False)
    for ax, (title, counts) in zip(axes.flat, panels):
        draw(ax, counts, title)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.tight_layout()
    return _save(fig, path, dpi=80)




__all__ = ["CONDITION_STYLE", "curve_figure", "heatmap_grid", "plot_curves", "results_figure"]
