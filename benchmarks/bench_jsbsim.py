"""Benchmark: JSBSim's own 60-s run of its 737 at its native rate, as a reference.

Run ``python benchmarks/bench_jsbsim.py [repeats]`` (default 3). Three timings of a 60-s
approach at 120 Hz (7200 steps), best of ``repeats``, in the same process:

* ``bare``: JSBSim alone, the trimmed 737 copy with controls and wind held, one
  ``run()`` per step and nothing else (the reference);
* ``harness, no gradient terms``: :func:`studies.jsbsim.fly_approach` through the Vicroy
  microburst (wind from the field at the c.g. every step, autopilot, histories), the
  copy written, loaded and trimmed included;
* ``harness, gradient terms``: the same with the shear loads through external reactions.

Prints the wall times and the ratios harness / bare (what the per-step Python work
costs against JSBSim's own integration). The shear coefficients are computed before
timing (they are an input of the flight).
"""

from __future__ import annotations

import sys
import tempfile
import time

import jsbsim
import numpy as np

from aero.wind import get_preset
from studies import jsbsim as jsb
from studies.encounter import GlidePath
from studies.jsbsim.flight import _trim

DURATION = 60.0


def bare_run(path) -> float:
    """Wall time [s] of JSBSim's own 60 s at 120 Hz (trim and loading not timed)."""
    with tempfile.TemporaryDirectory() as folder:
        jsb.write_aircraft(folder)
        fdm = jsb.open_aircraft(folder)
        fdm.set_dt(1.0 / jsb.NATIVE_RATE_HZ)
        _trim(fdm, jsbsim, path, np.zeros(3), path.ground_speed, "ground")
        n = int(round(DURATION * jsb.NATIVE_RATE_HZ))
        t0 = time.perf_counter()
        for _ in range(n):
            fdm.run()
        return time.perf_counter() - t0


def harness_run(field, path, coefficients, gradient_terms: bool) -> float:
    t0 = time.perf_counter()
    jsb.fly_approach(
        field,
        path=path,
        coefficients=coefficients,
        gradient_terms=gradient_terms,
        duration=DURATION,
    )
    return time.perf_counter() - t0


def main() -> None:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    preset = get_preset("vicroy")
    path = GlidePath(crossing_height=preset.crossing_height)
    coefficients = jsb.default_coefficients()
    bare = min(bare_run(path) for _ in range(repeats))
    plain = min(harness_run(preset.field, path, coefficients, False) for _ in range(repeats))
    terms = min(harness_run(preset.field, path, coefficients, True) for _ in range(repeats))
    print(
        f"JSBSim {jsbsim.__version__}, {jsb.AIRCRAFT}, {DURATION:g} s at "
        f"{jsb.NATIVE_RATE_HZ:g} Hz, best of {repeats}"
    )
    print(f"  bare JSBSim run()            {bare:8.3f} s  (reference)")
    print(f"  harness, no gradient terms   {plain:8.3f} s  x{plain / bare:6.1f}")
    print(f"  harness, gradient terms      {terms:8.3f} s  x{terms / bare:6.1f}")


if __name__ == "__main__":
    main()
