"""Matplotlib figures drawn headless without touching the user's backend.

Library code never calls ``matplotlib.use`` or imports ``pyplot`` (global state that belongs to
the user): a ``Figure`` with its own ``FigureCanvasAgg`` draws and saves the same PNGs.
"""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def agg_figure(figsize: tuple[float, float], dpi: float | None = None) -> Figure:
    """A figure of ``figsize`` [in] with its own Agg canvas (``fig.canvas.draw()``,
    ``fig.savefig``); garbage-collected like any object, no ``pyplot.close`` needed."""
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig
