"""Step-halving convergence of the simulation: the observed order of the RK4 integration.

:func:`step_halving` flies the same encounter with steps ``dt, dt/2, dt/4, ...`` and
compares the peak figures and the final state between successive steps. For a method of
order ``p`` the change shrinks by ``2^p`` per halving: the observed order is
``log2(|y_h - y_{h/2}| / |y_{h/2} - y_{h/4}|)`` (4 for RK4 while no limit switches inside a
step; a saturating surface or a rate limit makes the right-hand side non-smooth and
lowers it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aero.errors import StudyError
from studies.simulation.approach import CONTROLS
from studies.simulation.fcs import FlightControl, design_fcs
from studies.simulation.integrate import simulate

#: Peak figures compared (RunSummary attributes), then the per-control fractions.
FIGURES: tuple[str, ...] = (
    "peak_bank",
    "peak_sideslip",
    "peak_glide_path_deviation",
    "peak_cross_track",
    "min_airspeed",
    *(f"peak_{c}_fraction" for c in CONTROLS),
)


def _figures(result) -> np.ndarray:
    s = result.summary()
    return np.array([getattr(s, f) for f in FIGURES[:5]] + list(s.peak_control_fraction))


@dataclass(frozen=True)
class Convergence:
    """Results of :func:`step_halving`.

    Attributes
    ----------
    dts : (k,) steps [s]
    figures : (k, 9) the peak figures of :data:`FIGURES` per step (SI, rad)
    final_states : (k, 18) the extended state at the end
    changes : (k-1, 9) |figures(dt_i) - figures(dt_{i+1})|
    state_changes : (k-1,) max |final state change| scaled by the state's magnitude + 1
    observed_order : (k-2,) log2 of successive ratios of ``state_changes``
    """

    dts: np.ndarray
    figures: np.ndarray
    final_states: np.ndarray
    changes: np.ndarray
    state_changes: np.ndarray
    observed_order: np.ndarray


def step_halving(
    approach,
    *,
    terms: str = "full",
    duration: float = 20.0,
    dt: float = 0.04,
    levels: int = 4,
    fcs: FlightControl | None = None,
    engine: str = "fast",
) -> Convergence:
    """Fly with ``dt, dt/2, ..., dt/2^(levels-1)`` and measure the convergence."""
    if levels < 3:
        raise StudyError(f"levels must be >= 3 for an observed order, got {levels}")
    fcs = design_fcs(approach) if fcs is None else fcs
    dts = dt / 2.0 ** np.arange(levels)
    figs, finals = [], []
    for h in dts:
        r = simulate(approach, terms=terms, duration=duration, dt=float(h), fcs=fcs, engine=engine)
        figs.append(_figures(r))
        finals.append(r.state[-1])
    figs, finals = np.array(figs), np.array(finals)
    scale = np.abs(finals).max(axis=0) + 1.0
    state_changes = (np.abs(np.diff(finals, axis=0)) / scale).max(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        order = np.log2(state_changes[:-1] / state_changes[1:])
    return Convergence(
        dts=dts,
        figures=figs,
        final_states=finals,
        changes=np.abs(np.diff(figs, axis=0)),
        state_changes=state_changes,
        observed_order=order,
    )


def format_convergence(conv: Convergence) -> str:
    """A few lines: the steps, the changes and the observed orders."""
    lines = ["step-halving convergence (RK4):"]
    for i in range(len(conv.dts) - 1):
        lines.append(
            f"  dt {conv.dts[i]:.4g} -> {conv.dts[i + 1]:.4g} s: final-state change "
            f"{conv.state_changes[i]:.3e}, largest peak-figure change "
            f"{conv.changes[i].max():.3e}"
        )
    lines.append(
        "  observed order: "
        + ", ".join(f"{p:.2f}" for p in conv.observed_order if math.isfinite(p))
    )
    return "\n".join(lines)
