"""Offline refit of the "vicroy" preset to the paper's ranges with a plausible updraft.

Run: ``python benchmarks/fit_vicroy_preset.py`` (a few seconds; never run by pytest).

Why (issue 10): the reference file's fit (u_m 8.3 m/s, r_p 500 m, z_m 96 m, alpha 2.9,
crossed at 512 m) meets the paper's airspeed and shear ranges but raises alpha by +9.3 deg
at the updraft ring against the paper's about +3. In Vicroy's model the ring's updraft
relative to the central downdraft is set by alpha alone: ``w ~ (1 - s/2) exp(-s/(2
alpha))`` with ``s = (r/r_p)^(2 alpha)`` has its most negative value ``-alpha
exp(-1 - 1/alpha)`` at ``s = 2 alpha + 2``, i.e. 0.76 of the core's downdraft for
alpha = 2.9, 0.22 for alpha = 1.3 and 0.14 for alpha = 1. The paper's -13..+3 deg needs
a ratio of about 0.2: a smaller alpha. This script refits all five numbers (u_m, r_p, z_m,
alpha and the crossing height) by ``scipy.optimize.least_squares`` on the paper's six
range ends, with the scales of benchmarks/fit_ring_preset.py.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from aero.units import KT
from aero.wind import Vicroy

GAMMA = math.radians(3.0)
X = np.arange(-3000.0, 3000.0 + 5.0, 10.0)
TARGET = np.array([130.0, 148.0, -0.12, 0.15, -13.0, 3.0])
SCALE = np.array([1.0, 1.0, 0.005, 0.005, 0.5, 0.5])


def path_ranges(field, crossing_height):
    """(TAS min, max [kt], shear min, max [1/s], alpha change min, max [deg])."""
    h = crossing_height - X * math.tan(GAMMA)
    vel, G = field.evaluate(np.column_stack([X, np.zeros_like(X), -h]))
    v_ground = 140.0 * KT
    air = np.array([v_ground, 0.0, v_ground * math.tan(GAMMA)]) - vel
    tas = np.linalg.norm(air, axis=1) / KT
    d_alpha = np.degrees(np.arctan2(air[:, 2], air[:, 0]) - GAMMA)
    return np.array([tas.min(), tas.max(), G.min(), G.max(), d_alpha.min(), d_alpha.max()])


def cell(p):
    return Vicroy(u_m=p[0], r_p=p[1], z_m=p[2], alpha=p[3])


def main():
    old = [8.3, 500.0, 96.0, 2.9, 512.0]
    print("reference fit:", np.round(path_ranges(cell(old), old[4]), 4))

    def residual(p):
        return (path_ranges(cell(p), p[4]) - TARGET) / SCALE

    best = None
    for alpha0 in (1.0, 1.3, 1.6):
        start = [8.3, 500.0, 96.0, alpha0, 512.0]
        fit = least_squares(
            residual,
            start,
            x_scale=[1.0, 50.0, 10.0, 0.1, 20.0],
            bounds=([1.0, 100.0, 10.0, 0.6, 100.0], [40.0, 3000.0, 500.0, 4.0, 1500.0]),
            diff_step=1e-4,
        )
        print(f"start alpha {alpha0}: x = {np.round(fit.x, 3)}, cost {fit.cost:.3f}")
        if best is None or fit.cost < best.cost:
            best = fit
    rounded = [round(best.x[0], 1), round(best.x[1]), round(best.x[2]), round(best.x[3], 2)]
    rounded.append(round(best.x[4]))
    print("rounded:", rounded, np.round(path_ranges(cell(rounded), rounded[4]), 4))
    a = rounded[3]
    print(f"updraft / downdraft ratio -alpha exp(-1 - 1/alpha): {a * math.exp(-1 - 1 / a):.3f}")


if __name__ == "__main__":
    main()
