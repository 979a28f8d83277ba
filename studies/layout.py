"""Figure layout without a layout engine: panels in fixed margins, checked on the pixels.

matplotlib's constrained layout measures every tick label, axis label and title of a
figure twice before the figure is drawn (about half of the CPU time of the report's
figures). The project's figures are laid out once instead: :func:`panels` places the
panels with margins given in inches (:class:`Margins`), the figure is drawn, and
:func:`misfits` looks at the drawn pixels for what a fixed layout can get wrong:

- ink on the outermost pixels of the picture (a label cut at the edge): that margin is
  too small;
- no blank pixel column between two panels side by side over their common height, or no
  blank row between two panels one above the other (a tick label or title of one running
  into the other): the space between them is too small;
- a figure-level text (the suptitle) overlapping a panel's title or frame: the top margin
  is too small.

Where something does not fit, :func:`draw_fixed` widens what was too small by
:data:`GROWTH_IN` and draws again, at most :data:`MAX_GROWTH` times; the figure's own
margins fit the report's defaults on the first draw (a test of the report says so).
"""

from __future__ import annotations

import io
import math
import weakref
from dataclasses import dataclass, replace

import numpy as np

#: Width of the frame of outermost pixels that must be blank [px]: a text cut at the edge
#: inks some of it unless a gap between its glyphs falls there (a space at 10 pt and
#: 110 dpi is about 3 px wide); matplotlib's constrained layout pads 3 pt (4.6 px).
EDGE_PX = 6
#: What a margin or a space between panels grows by when something did not fit [in].
GROWTH_IN = 0.3
#: Most redraws with grown margins.
MAX_GROWTH = 4
#: Smallest panel [in] that :func:`panels` lays out (below it the margins ate the figure).
MIN_PANEL_IN = 0.4

SIDES = ("left", "right", "bottom", "top", "wspace", "hspace")


@dataclass(frozen=True)
class Margins:
    """Space around and between the panels of a figure laid out by :func:`panels` [in].

    Attributes
    ----------
    left, right, bottom, top : float [in]
        From the figure's edge to the panels' frames (tick labels, axis labels, titles,
        an outside legend or a colour bar's labels go there).
    wspace, hspace : float [in]
        Between the frames of neighbouring panels, across and down.
    """

    left: float = 0.85
    right: float = 0.25
    bottom: float = 0.6
    top: float = 0.4
    wspace: float = 0.9
    hspace: float = 0.75

    def __post_init__(self):
        for side in SIDES:
            value = getattr(self, side)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"margin {side} must be finite and >= 0 in, got {value}")

    def grown(self, sides, by: float = GROWTH_IN) -> Margins:
        """These margins with each of ``sides`` (names of :data:`SIDES`) larger by ``by``."""
        return replace(self, **{s: getattr(self, s) + by for s in sides})


@dataclass(frozen=True)
class _Grid:
    margins: Margins
    nrows: int
    ncols: int


#: The figures laid out by :func:`panels`, with their margins and grid.
_FIXED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def panels(fig, nrows: int = 1, ncols: int = 1, *, margins: Margins | None = None, **kw):
    """``fig.subplots(nrows, ncols, **kw)`` in a fixed layout of ``margins``.

    ``fig`` must have no layout engine (``Figure(figsize=...)``). Returns what
    ``Figure.subplots`` returns. Draw it with :func:`draw_fixed` (the report's
    ``png_bytes`` does).
    """
    if fig.get_layout_engine() is not None:
        raise ValueError("panels() lays out a figure without a layout engine")
    grid = _Grid(Margins() if margins is None else margins, int(nrows), int(ncols))
    _adjust(fig, grid)
    _FIXED[fig] = grid
    return fig.subplots(nrows, ncols, **kw)


def is_fixed(fig) -> bool:
    """True if ``fig`` was laid out by :func:`panels`."""
    return fig in _FIXED


def _panel_size(fig, grid: _Grid) -> tuple[float, float]:
    """Width and height [in] of one panel of ``grid`` in ``fig``."""
    m = grid.margins
    width, height = fig.get_size_inches()
    panel_w = (width - m.left - m.right - (grid.ncols - 1) * m.wspace) / grid.ncols
    panel_h = (height - m.bottom - m.top - (grid.nrows - 1) * m.hspace) / grid.nrows
    return panel_w, panel_h


def _fits_figure(fig, grid: _Grid) -> bool:
    return min(_panel_size(fig, grid)) >= MIN_PANEL_IN


def _adjust(fig, grid: _Grid) -> None:
    """Set the figure's subplot parameters from the margins in inches."""
    m = grid.margins
    width, height = fig.get_size_inches()
    panel_w, panel_h = _panel_size(fig, grid)
    if min(panel_w, panel_h) < MIN_PANEL_IN:
        raise ValueError(
            f"margins {m} leave panels of {panel_w:.2f} x {panel_h:.2f} in in a "
            f"{width:g} x {height:g} in figure"
        )
    fig.subplots_adjust(
        left=m.left / width,
        right=1.0 - m.right / width,
        bottom=m.bottom / height,
        top=1.0 - m.top / height,
        wspace=m.wspace / panel_w,
        hspace=m.hspace / panel_h,
    )


def _save(fig, dpi: float) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def draw_fixed(fig, *, dpi: float) -> tuple[bytes, str]:
    """PNG bytes of a figure laid out by :func:`panels`, and how: ``"fixed"`` (its margins
    fitted), ``"fixed, margins grown N times"``, or, after :data:`MAX_GROWTH` growths or
    where growing would leave panels under :data:`MIN_PANEL_IN`, ``"fixed, did not fit:
    <sides>"`` (the last drawing is kept)."""
    grid = _FIXED[fig]
    fig.set_dpi(dpi)  # drawn at the output resolution: the check reads that drawing
    for grown in range(MAX_GROWTH + 1):
        png = _save(fig, dpi)
        bad = misfits(fig)
        if not bad:
            return png, "fixed" if grown == 0 else f"fixed, margins grown {grown} times"
        wider = replace(grid, margins=grid.margins.grown(bad))
        if grown == MAX_GROWTH or not _fits_figure(fig, wider):
            break
        grid = wider
        _adjust(fig, grid)
        _FIXED[fig] = grid
    return png, "fixed, did not fit: " + ", ".join(s for s in SIDES if s in bad)


def misfits(fig) -> set[str]:
    """What was too small in the figure's last drawing (names of :data:`SIDES`; empty if
    everything fitted). Reads the pixels of the figure's Agg canvas after a draw."""
    img = np.asarray(fig.canvas.buffer_rgba())
    blank = np.all(img == _background(fig), axis=-1)
    bad = _edges(blank)
    boxes = _panel_boxes(fig, blank.shape)
    for a in boxes:
        for b in boxes:
            bad |= _gaps(blank, a, b)
    if _figure_texts_collide(fig, blank.shape):
        bad.add("top")
    return bad


def _background(fig) -> np.ndarray:
    from matplotlib.colors import to_rgba

    return np.round(np.array(to_rgba(fig.get_facecolor())) * 255).astype(np.uint8)


def _edges(blank: np.ndarray) -> set[str]:
    e = EDGE_PX
    inked = {
        "left": blank[:, :e],
        "right": blank[:, -e:],
        "top": blank[:e],
        "bottom": blank[-e:],
    }
    return {side for side, px in inked.items() if not px.all()}


def _panel_boxes(fig, shape) -> list[tuple[int, int, int, int]]:
    """(col0, col1, row0, row1) in pixels (rows from the top) of every grid panel's frame
    (colour bars included, insets not)."""
    h, w = shape
    out = []
    for ax in fig.axes:
        if ax.get_subplotspec() is None or not ax.get_visible():
            continue
        p = ax.get_position()
        out.append(
            (
                int(math.floor(p.x0 * w)),
                int(math.ceil(p.x1 * w)),
                int(math.floor((1.0 - p.y1) * h)),
                int(math.ceil((1.0 - p.y0) * h)),
            )
        )
    return out


def _gaps(blank: np.ndarray, a, b) -> set[str]:
    """"wspace" if ``b`` lies right of ``a`` with no blank column between them over their
    common rows, "hspace" if ``b`` lies below ``a`` with no blank row between them over
    their common columns."""
    ac0, ac1, ar0, ar1 = a
    bc0, bc1, br0, br1 = b
    out = set()
    rows = slice(max(ar0, br0), min(ar1, br1))
    if bc0 >= ac1 and rows.start < rows.stop:
        band = blank[rows, ac1 + 1 : bc0 - 1]
        if band.size == 0 or not band.all(axis=0).any():
            out.add("wspace")
    cols = slice(max(ac0, bc0), min(ac1, bc1))
    if br0 >= ar1 and cols.start < cols.stop:
        band = blank[ar1 + 1 : br0 - 1, cols]
        if band.size == 0 or not band.all(axis=1).any():
            out.add("hspace")
    return out


def _figure_texts_collide(fig, shape) -> bool:
    """True if a figure-level text (suptitle, supxlabel ...) overlaps a panel's frame or
    title (extents of the last drawing)."""
    texts = [t for t in fig.texts if t.get_visible() and t.get_text()]
    if not texts:
        return False
    renderer = fig.canvas.get_renderer()
    others = []
    for ax in fig.axes:
        if ax.get_subplotspec() is None:
            continue
        others.append(ax.get_window_extent(renderer))
        if ax.title.get_visible() and ax.title.get_text():
            others.append(ax.title.get_window_extent(renderer))
    for t in texts:
        box = t.get_window_extent(renderer)
        if any(box.overlaps(o) for o in others):
            return True
    return False
