"""Figures without pyplot's global state: a ``Figure`` on its own Agg canvas.

Every figure of the package (clusters, learning curves, heat maps) is drawn on one of
these, so importing or drawing never switches the process's matplotlib backend.
"""

from __future__ import annotations

from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["new_figure"]


def new_figure(figsize: tuple[float, float], nrows: int = 1, ncols: int = 1, squeeze: bool = True) -> tuple[Figure, Any]:
    """A figure on its own Agg canvas and its axes, like ``pyplot.subplots`` without pyplot's state.

    >>> fig, axes = new_figure((4, 3), 1, 2)
    >>> type(fig.canvas).__name__, axes.shape
    ('FigureCanvasAgg', (2,))
    """
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, squeeze=squeeze)
