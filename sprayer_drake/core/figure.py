"""Matplotlib figures without pyplot: drawn on the Agg canvas (no GUI, no
global backend change, so importing the package leaves a notebook's own
matplotlib as it was), shown inline by Jupyter, written as PNG."""

import io
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from sprayer_drake.core.files import atomic_write_bytes

DPI = 110
"""Resolution of every figure and its PNG [dots per inch]."""


class InlineFigure(Figure):
    """A ``Figure`` that Jupyter displays as a PNG image (``_repr_png_``)
    when a cell returns it, with or without pyplot imported."""

    def _repr_png_(self) -> bytes:
        return png_bytes(self)


def new_figure(width_in: float, height_in: float, **kwargs) -> InlineFigure:
    """An :class:`InlineFigure` of ``width_in`` x ``height_in`` inches on
    the Agg canvas (``kwargs`` go to ``Figure``, e.g. ``layout``)."""
    fig = InlineFigure(figsize=(width_in, height_in), dpi=DPI, **kwargs)
    FigureCanvasAgg(fig)
    return fig


def png_bytes(fig: Figure) -> bytes:
    """``fig`` as PNG bytes (no timestamp or software tag: the same figure
    gives the same bytes)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, metadata={"Software": None})
    return buffer.getvalue()


def save_png(fig: Figure, path: str | Path) -> bytes:
    """Write ``fig`` as a PNG (atomically); return the bytes."""
    data = png_bytes(fig)
    atomic_write_bytes(path, data)
    return data
