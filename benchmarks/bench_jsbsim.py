"""Benchmark: the JSBSim flights' CPU against JSBSim's own run of its 737, same process.

Run ``python benchmarks/bench_jsbsim.py [repeats]`` (default 3). CPU times
(``time.process_time``: the machine is shared, wall times are not the code's), best of
``repeats``, in the same process:

* ``bare``: JSBSim alone, the trimmed 737 copy with controls and wind held, one
  ``run()`` per step and nothing else (the reference), for as many steps as the flight;
* the report's two ``--fast`` flights (``studies.report.simulation``: the Vicroy
  microburst, 300 m off the axis, the consistent airplane's coefficients, the whole 83 s
  window at 120 Hz), without and with the gradient terms, the copy written, loaded and
  trimmed included;
* the flight with the gradient terms once more with every step's loads through the full
  ``AeroCoefficients.increments`` call (the screen of ``_ShearLoads`` switched off): what
  the screened loads save.

Prints the CPU times, the ratios flight / bare and the rest per step, ``(flight - bare) /
steps``: the harness's Python and what JSBSim does more when its inputs change every step
(its ``run()`` inside a flight costs more than the bare one). The coefficients are
computed before timing (an input of the flight).
"""

from __future__ import annotations

import sys
import tempfile
import time
from unittest import mock

import jsbsim
import numpy as np

from aero.wind import get_preset
from lateral.airplane import consistent_airplane
from studies import jsbsim as jsb
from studies.encounter import GlidePath
from studies.jsbsim import flight
from studies.jsbsim.flight import _trim

#: The report's off-axis distance of its JSBSim flights [m] (studies.report.simulation).
OFFSET_M = 300.0


def bare_run(path, steps: int) -> float:
    """CPU time [s] of ``steps`` JSBSim steps at 120 Hz (trim and loading not timed)."""
    with tempfile.TemporaryDirectory() as folder:
        jsb.write_aircraft(folder)
        fdm = jsb.open_aircraft(folder)
        fdm.set_dt(1.0 / jsb.NATIVE_RATE_HZ)
        _trim(fdm, jsbsim, path, np.zeros(3), path.ground_speed, "ground")
        t0 = time.process_time()
        for _ in range(steps):
            fdm.run()
        return time.process_time() - t0


def flight_run(field, path, coefficients, gradient_terms: bool) -> tuple[float, int]:
    """CPU time [s] of one whole flight and its number of steps."""
    t0 = time.process_time()
    run = jsb.fly_approach(
        field, path=path, coefficients=coefficients, gradient_terms=gradient_terms
    )
    return time.process_time() - t0, run.time.size


def main() -> None:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    preset = get_preset("vicroy")
    path = GlidePath(crossing_height=preset.crossing_height, lateral_offset=OFFSET_M)
    coefficients = consistent_airplane().coefficients
    flight_run(preset.field, path, coefficients, True)  # warm: imports, first allocations
    plain = [flight_run(preset.field, path, coefficients, False) for _ in range(repeats)]
    terms = [flight_run(preset.field, path, coefficients, True) for _ in range(repeats)]
    # a plain function, not a Mock (calling a Mock costs more than the screen it replaces)
    with mock.patch.object(flight._ShearLoads, "plainly_inside", lambda self, *args: False):
        full = [flight_run(preset.field, path, coefficients, True) for _ in range(repeats)]
    steps = terms[0][1]
    bare = min(bare_run(path, steps) for _ in range(repeats))
    print(
        f"JSBSim {jsbsim.__version__}, {jsb.AIRCRAFT}, the report's flights: {steps} steps at "
        f"{jsb.NATIVE_RATE_HZ:g} Hz, CPU, best of {repeats}"
    )
    print(f"  bare JSBSim run()                   {bare:7.3f} s  (reference)")
    for label, runs in (
        ("flight, no gradient terms", plain),
        ("flight, gradient terms", terms),
        ("  the same, loads by increments()", full),
    ):
        cpu = min(t for t, _ in runs)
        rest = (cpu - bare) / steps * 1e6
        print(f"  {label:34s} {cpu:7.3f} s  x{cpu / bare:5.2f}  rest {rest:5.1f} us/step")


if __name__ == "__main__":
    main()
