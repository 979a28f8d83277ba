"""Benchmark: a 60-s encounter at 100 Hz with the flight-control system.

Run ``python benchmarks/bench_simulation.py [repeats]`` (default 3). In the same process,
best of ``repeats``, the Vicroy preset from 1300 m before the core (through it), term set
``full``:

* ``plain numpy RK4`` (the baseline): the same equations and closed loop, stage by stage,
  :func:`lateral.rigid_body.state_derivative` and one wind-field call per RK4 stage
  (``simulate(..., engine="reference")``);
* ``simulate`` (the engine): the compiled kernel on blocks of steps with batched wind
  evaluations (``engine="fast"``); the numba compilation is done (or loaded from its
  cache) before timing;
* ``JSBSim`` (a reference, when the jsbsim extra is installed): its 737 for 60 s at its
  native 120 Hz through the same field with the project's harness
  (:func:`studies.jsbsim.fly_approach`, gradient loads on).

Prints the wall times and the ratio engine / baseline. The target of issue 9 is at most
1 s for the engine on this machine.
"""

from __future__ import annotations

import importlib.util
import sys
import time

DURATION = 60.0
DT = 0.01


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(repeats: int = 3) -> None:
    from studies.simulation import design_fcs, setup_approach, simulate

    ap = setup_approach(preset="vicroy", start=-1300.0)
    fcs = design_fcs(ap)
    simulate(ap, duration=1.0, fcs=fcs)  # compile (or load) the kernel

    def fast():
        simulate(ap, terms="full", duration=DURATION, dt=DT, fcs=fcs, engine="fast")

    def plain():
        simulate(ap, terms="full", duration=DURATION, dt=DT, fcs=fcs, engine="reference")

    t_fast = _best(fast, repeats)
    t_plain = _best(plain, max(1, repeats // 3))
    print("60 s at 100 Hz (6000 RK4 steps, LQR autopilot), preset vicroy, terms full")
    print(f"  plain numpy RK4 (baseline) {t_plain:8.3f} s")
    print(
        f"  simulate (engine)          {t_fast:8.3f} s   "
        f"ratio engine/baseline {t_fast / t_plain:.4f}"
    )
    if importlib.util.find_spec("jsbsim") is not None:
        from aero.wind import get_preset
        from studies import jsbsim as jsb
        from studies.encounter import GlidePath

        p = get_preset("vicroy")
        path = GlidePath(crossing_height=p.crossing_height, start=-1300.0, end=3000.0)
        jsb.fly_approach(p.field, path=path, duration=1.0)  # load and trim once

        def js():
            jsb.fly_approach(p.field, path=path, duration=DURATION)

        t_js = _best(js, 1)
        print(
            f"  JSBSim 737, 120 Hz         {t_js:8.3f} s   ratio engine/JSBSim {t_fast / t_js:.4f}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
