"""Throughput of the wind fields: velocity + gradient tensor of 10^6 points.

Run: ``python benchmarks/bench_wind.py [n_points]`` (never run by pytest; a few seconds).

Prints points per second for each analytic model with its gradient (target >= 10^6 /s
for every one, issue 10) and for a sampled grid, and the ratio of each time to two baselines
timed in the same run (so the ratios are comparable between machines and loads):
``numpy.exp`` of 10^6 values, and a plain numpy evaluation of the Vicroy *velocity*
alone (no gradient, no validation), written out below.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from aero.wind import (
    AmbientWind,
    EllipticalCell,
    GriddedWind,
    OsegueraBowles,
    Superposed,
    Swirl,
    TiltedRing,
    Translating,
    Vicroy,
    VortexRing,
)


def best_of(fn, repeat=5):
    """Smallest wall time of ``repeat`` calls [s]."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def vicroy_velocity_only(pts, u_m=8.3, r_p=500.0, z_m=96.0, alpha=2.9, c1=-0.15, c2=-3.2175):
    """Baseline: the Vicroy wind alone, straight numpy (Vicroy 1991 equations)."""
    lam = 2 * u_m / (r_p * (np.exp(c1) - np.exp(c2)) * np.exp(1 / (2 * alpha)))
    r = np.hypot(pts[:, 0], pts[:, 1])
    h = -pts[:, 2]
    s = (r / r_p) ** (2 * alpha)
    E = np.exp((2 - s) / (2 * alpha))
    e1, e2 = np.exp(c1 * h / z_m), np.exp(c2 * h / z_m)
    q = 0.5 * lam * (e1 - e2) * E
    g = (z_m / c1) * (e1 - 1) - (z_m / c2) * (e2 - 1)
    return np.column_stack([q * pts[:, 0], q * pts[:, 1], lam * g * (1 - s / 2) * E])


def main(n=1_000_000):
    rng = np.random.default_rng(0)
    pts = np.column_stack(
        [rng.uniform(-3000, 3000, n), rng.uniform(-3000, 3000, n), -rng.uniform(0, 1500, n)]
    )
    values = rng.uniform(-5.0, 0.0, n)
    t_base = best_of(lambda: np.exp(values))
    t_vel = best_of(lambda: vicroy_velocity_only(pts))
    print(f"baseline numpy.exp of {n} values: {t_base * 1e3:.1f} ms")
    print(f"baseline Vicroy velocity only, plain numpy: {t_vel * 1e3:.1f} ms")

    grid_axes = (
        np.linspace(-3000, 3000, 121),
        np.linspace(-3000, 3000, 121),
        np.linspace(-1500, 0, 31),
    )
    vicroy = Vicroy(u_m=8.3, r_p=500.0, z_m=96.0, alpha=2.9)
    ob = OsegueraBowles(lambda_=0.156, R=300.0, z_star=633.0, eps=95.0)
    ring = dict(Gamma=1.05e4, R_ring=255.0, Z_ring=705.0, r_core=105.0)
    ellipse = EllipticalCell(vicroy, a=800.0, b=350.0, orientation=0.8)
    fields = {
        "Vicroy": vicroy,
        "OsegueraBowles": ob,
        "VortexRing (core + image)": VortexRing(**ring),
        "EllipticalCell (Vicroy)": ellipse,
        "EllipticalCell (Oseguera-Bowles)": EllipticalCell(ob, a=500.0, b=250.0),
        "TiltedRing (core + image)": TiltedRing(**ring, tilt=0.35, azimuth=1.0),
        "AmbientWind (power law)": AmbientWind(10.0, direction=1.0),
        "Swirl": Swirl(5e4, 400.0, depth=800.0),
        "Translating (ellipse), t = 10 s": Translating(ellipse, translation=(0.0, 10.0)),
        "Superposed (3 cells + wind)": Superposed(
            (
                ellipse,
                EllipticalCell(ob, a=500.0, b=250.0),
                Vicroy(u_m=6.0, r_p=400.0, z_m=80.0, alpha=2.0, center=(900.0, 400.0)),
                AmbientWind(10.0, direction=math.pi / 2),
            )
        ),
        "GriddedWind (Vicroy, 121x121x31)": GriddedWind.sample(vicroy, *grid_axes),
    }
    print(f"{'field':36s} {'time [ms]':>10s} {'points/s':>12s} {'/ exp':>8s} {'/ vel':>8s}")
    for name, field in fields.items():
        t = best_of(lambda field=field: field.evaluate(pts, 10.0), repeat=3)
        print(f"{name:36s} {t * 1e3:10.1f} {n / t:12.3g} {t / t_base:8.1f} {t / t_vel:8.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000)
