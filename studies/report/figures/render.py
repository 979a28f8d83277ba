"""Figures to PNG bytes, each drawn once.

``Figure.savefig`` on a figure with a layout engine (``layout="constrained"``) draws the
figure twice: once with drawing disabled, to run the layout, then for real. Here the layout
runs once at the output resolution, the engine is detached, and the one real draw follows:
the pixels are the same (a test compares them), the time is about two thirds.
"""

from __future__ import annotations

import io

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: Resolution of every PNG the project writes [dots per inch].
DPI = 110


def png_bytes(fig: Figure, *, dpi: int = DPI) -> bytes:
    """The figure as PNG (no time stamp or software tag, so equal figures give equal bytes).

    The figure's layout engine is run once and then detached, so the figure is laid out
    for ``dpi`` afterwards (draw it again at the same resolution only).
    """
    FigureCanvasAgg(fig)
    engine = fig.get_layout_engine()
    if engine is not None:
        fig.set_dpi(dpi)
        engine.execute(fig)
        fig.set_layout_engine(None)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()
