"""The F-factor wind-shear hazard index and its 1-km average along a flight path.

Axes: NED earth axes as in :mod:`aero.windfield` (X north, Y east, Z down; W positive
down). Exported by :mod:`aero.wind`.

References
----------
R. L. Bowles, "Reducing Windshear Risk Through Airborne Systems Technology", 17th
Congress of the International Council of the Aeronautical Sciences (ICAS), 1990 (the
F-factor) [R, recalled].
F. H. Proctor, D. A. Hinton and R. L. Bowles, "A Windshear Hazard Index", 9th Conference
on Aviation, Range and Aerospace Meteorology, AMS, 2000 (hazard from about 0.1-0.15)
[R, recalled].
FAA TSO-C117a, "Airborne Windshear Warning and Escape Guidance Systems for Transport
Airplanes" (reactive alerting on a 1-km average of about 0.105) [R, via secondary
sources; not checked against the TSO].
"""

from __future__ import annotations

import numpy as np

from aero.errors import WindFieldError
from aero.units import G0

__all__ = [
    "F_FACTOR_ALERT",
    "F_FACTOR_HAZARD_RANGE",
    "F_FACTOR_AVERAGE_LENGTH",
    "f_factor",
    "f_factor_average",
]

#: Alert threshold of the 1-km average F-factor [-]: 0.105, the reactive-alerting level of
#: TSO-C117a as quoted in secondary sources [R, not checked against the TSO].
F_FACTOR_ALERT = 0.105
#: Where the hazard begins [-]: about 0.1-0.15 (Proctor, Hinton and Bowles 2000) [R].
F_FACTOR_HAZARD_RANGE = (0.10, 0.15)
#: Length of the path average [m].
F_FACTOR_AVERAGE_LENGTH = 1000.0


def f_factor(wind_e, G_e, wind_rate_e, v_inertial_e, airspeed, *, g: float = G0) -> np.ndarray:
    """The F-factor ``F = (1/g) dW_x/dt - w/V`` at points along a flight path.

    Parameters
    ----------
    wind_e : (n, 3) array [m/s]
        Wind (U, V, W) in NED axes, W positive down.
    G_e : (n, 3, 3) array [1/s]
        Wind gradient ``G_e[i, j] = dU_i/dX_j``.
    wind_rate_e : (n, 3) array [m/s^2]
        Local rate ``dW/dt`` at fixed points (zero for a steady field;
        ``WindField.time_derivative``).
    v_inertial_e : (3,) or (n, 3) array [m/s]
        Inertial (ground) velocity of the airplane, NED.
    airspeed : float or (n,) array [m/s]
        True airspeed V, > 0.
    g : float [m/s^2], keyword, default standard gravity

    Returns
    -------
    (n,) ndarray [-]
        Positive is hazardous (an increasing tailwind or a downdraft).

    Notes
    -----
    ``W_x`` is the horizontal wind along the track (the horizontal direction of the
    inertial velocity), positive as a tailwind; its rate along the path is the total
    derivative ``t_h . (G_e V_i + dW/dt)``; ``w = -W`` is the vertical wind, positive
    up. ``F`` is the loss of specific excess power in units of the airspeed: a sustained
    ``F`` costs a climb angle of ``F`` radians (F = 0.15 for 24 s at 150 kt is about
    900 ft of height).
    """
    wind_e = np.asarray(wind_e, dtype=np.float64)
    G_e = np.asarray(G_e, dtype=np.float64)
    rate = np.asarray(wind_rate_e, dtype=np.float64)
    n = wind_e.shape[0]
    vi = np.broadcast_to(np.asarray(v_inertial_e, dtype=np.float64), (n, 3))
    V = np.broadcast_to(np.asarray(airspeed, dtype=np.float64), (n,))
    if wind_e.shape != (n, 3) or G_e.shape != (n, 3, 3) or rate.shape != (n, 3):
        raise WindFieldError(
            f"wind_e, G_e, wind_rate_e must have shapes (n, 3), (n, 3, 3), (n, 3); got "
            f"{wind_e.shape}, {G_e.shape}, {rate.shape}"
        )
    if np.any(V <= 0.0):
        raise WindFieldError("airspeed must be > 0 m/s for the F-factor")
    ground = np.hypot(vi[:, 0], vi[:, 1])
    if np.any(ground <= 0.0):
        raise WindFieldError("the F-factor needs a horizontal ground speed > 0 m/s")
    tx, ty = vi[:, 0] / ground, vi[:, 1] / ground
    dwdt = np.einsum("nij,nj->ni", G_e, vi) + rate
    along_rate = tx * dwdt[:, 0] + ty * dwdt[:, 1]
    return along_rate / g + wind_e[:, 2] / V


def f_factor_average(distance, F, *, length: float = F_FACTOR_AVERAGE_LENGTH) -> np.ndarray:
    """The F-factor averaged over ``length`` of path centred on each point.

    Parameters
    ----------
    distance : (n,) array [m]
        Distance flown along the path, strictly increasing.
    F : (n,) array [-]
    length : float [m], keyword, default 1000

    Returns
    -------
    (n,) ndarray [-]
        ``(1/length) integral of F over [d - length/2, d + length/2]`` (trapezoidal rule
        on the samples, linear interpolation at the window ends); NaN where the window
        leaves the path. The trailing average an airborne system computes is the same
        series shifted by ``length/2``: the same peak.

    Raises
    ------
    aero.errors.WindFieldError
        Mismatched shapes, a non-increasing distance or a non-positive length.
    """
    d = np.asarray(distance, dtype=np.float64)
    F = np.asarray(F, dtype=np.float64)
    if d.ndim != 1 or F.shape != d.shape:
        raise WindFieldError(f"distance and F must be (n,) arrays, got {d.shape}, {F.shape}")
    if not length > 0.0:
        raise WindFieldError(f"length must be > 0 m, got {length} m")
    if d.size > 1 and not np.all(np.diff(d) > 0.0):
        raise WindFieldError("distance must be strictly increasing (m)")
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (F[1:] + F[:-1]) * np.diff(d))])
    half = 0.5 * length
    lo, hi = d - half, d + half
    # the integral is piecewise quadratic; linear interpolation of it at the window ends
    # is exact when they fall on samples (uniform spacing dividing length/2)
    out = (np.interp(hi, d, integral) - np.interp(lo, d, integral)) / length
    tol = 1e-9 * max(length, 1.0)
    out[(lo < d[0] - tol) | (hi > d[-1] + tol)] = np.nan
    return out
