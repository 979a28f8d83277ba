"""Figure defects of issue 12 (item 9) on the lateral figures, checked on the drawn figure."""

from __future__ import annotations

import numpy as np

from aero.coefficients import Reference
from lateral.calibrate import default_model
from lateral.modemap import mode_map
from lateral.shear import twin_jet_lifting_line
from lateral.sweep import sweep_gradient, sweep_values
from studies.report.figures.lateral import plot_eigenvalue_distribution, plot_mode_map
from studies.report.figures.render import png_bytes

MODEL = default_model()
REF = Reference(S=MODEL.geometry.S, b=MODEL.geometry.b, c=MODEL.geometry.cbar)
COEFFS = twin_jet_lifting_line(REF, MODEL.condition.alpha0)


def test_fig10_colour_bar_label_clears_the_right_panels_y_label():
    sw = sweep_gradient(MODEL, COEFFS, values=sweep_values(-0.3, 0.3, 0.05), closure="2d")
    fig = plot_eigenvalue_distribution(sw)
    png_bytes(fig)  # lay out and draw
    renderer = fig.canvas.get_renderer()
    ax2 = fig.axes[1]
    cbar_ax = fig.axes[2]
    cbar_box = cbar_ax.get_tightbbox(renderer)
    ylabel_box = ax2.yaxis.label.get_window_extent(renderer)
    # At least 0.2 in of white between them: the earlier layout left 0.1 in (11 px at
    # 110 dpi), and the two labels read as one.
    assert ylabel_box.x0 - cbar_box.x1 >= 0.2 * fig.dpi


def test_mode_map_names_the_unstable_count_of_each_region_in_readable_text():
    grid = np.linspace(-0.3, 0.3, 31)
    mm = mode_map(MODEL, COEFFS, x_name="W_Z", y_name="W_X", x=grid, y=grid, closure="2d")
    fig = plot_mode_map(mm)
    texts = [t for t in fig.axes[0].texts if "unstable root" in t.get_text()]
    counts = sorted(int(t.get_text().split()[0]) for t in texts)
    assert counts == sorted(int(n) for n in np.unique(mm.unstable))
    for t in texts:
        assert t.get_fontsize() >= 9 and t.get_color() in ("k", "black")
        # The label sits on a grid point whose count it names.
        ix = int(np.argmin(np.abs(mm.x - t.get_position()[0])))
        iy = int(np.argmin(np.abs(mm.y - t.get_position()[1])))
        assert mm.unstable[iy, ix] == int(t.get_text().split()[0])
