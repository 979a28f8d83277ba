"""Benchmark: the lateral calibration against the eigenvalue work it cannot avoid.

Run: ``python benchmarks/bench_calibration.py``. Times :func:`lateral.calibrate.calibrate`
(the default search over every freed subset; best of 5) and, in the same run, one batched
``numpy.linalg.eigvals`` call on as many 5 x 5 matrices as the search evaluates in total
(the floor of any implementation of this algorithm), and prints their ratio. The issue's
target is 50 ms on this machine; the ratio is what to compare between machines.
"""

from __future__ import annotations

import time

import numpy as np

import lateral.calibrate as cal


def _best(fn, repeat=5) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    cal.calibrate()  # warm-up (imports, caches)
    count = {"n": 0}
    original = cal._state_matrices_full

    def counting(airplane, base, L):
        count["n"] += len(L)
        return original(airplane, base, L)

    cal._state_matrices_full = counting
    cal.calibrate()
    cal._state_matrices_full = original
    n = count["n"]
    t_cal = _best(cal.calibrate)
    A = np.random.default_rng(0).normal(size=(n, 5, 5))
    t_eig = _best(lambda: np.linalg.eigvals(A))
    print(f"calibrate(): {1e3 * t_cal:.1f} ms ({n} matrices evaluated)")
    print(f"one batched eigvals of {n} 5x5 matrices: {1e3 * t_eig:.2f} ms")
    print(f"ratio calibrate / eigvals floor: {t_cal / t_eig:.1f}")


if __name__ == "__main__":
    main()
