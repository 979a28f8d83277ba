"""Benchmark: the control-authority OCP over the whole encounter, and its size.

Run ``python benchmarks/bench_ocp.py [preset] [lateral_offset_m] [substeps]`` (defaults
vicroy, 0, 2). Solves the OCP (studies/ocp.py) for the term sets ``none`` and ``full`` over
the preset's window at 1 s nodes, prints the NLP's size, IPOPT's iterations and solve time,
the peak fractions beside the static numbers (the paper's ratio, the static allocation),
and, as the baseline of the same run, the time of one numpy flight of the same horizon
(the re-check): the ratio solve time / numpy flight. The issue's budget: at most 60 s per
solve on this machine.
"""

from __future__ import annotations

import logging
import math
import sys
import time

from lateral.airplane import consistent_airplane
from studies.ocp import authority_comparison, encounter, numpy_flight


def main(argv) -> None:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    preset = argv[1] if len(argv) > 1 else "vicroy"
    offset = float(argv[2]) if len(argv) > 2 else 0.0
    substeps = int(argv[3]) if len(argv) > 3 else 2
    ap = consistent_airplane()
    tic = time.perf_counter()
    comp = authority_comparison(
        ap, preset=preset, lateral_offset=offset, substeps=substeps, relinearisations=1
    )
    total = time.perf_counter() - tic
    body = ap.rigid_body(terms="full")
    enc = encounter(body, preset=preset, lateral_offset=offset)
    r0 = comp.ocp[0]
    tic = time.perf_counter()
    numpy_flight(enc, r0.trajectory.time, r0.trajectory.inputs, substeps=substeps)
    base = time.perf_counter() - tic
    print(f"preset {preset}, lateral offset {offset:g} m")
    for r in comp.ocp:
        print(
            f"terms {r.terms:5s}: peak fraction {r.peak_fraction:.4f} "
            f"(aileron/elevator/rudder {', '.join(f'{v:.4f}' for v in r.surface_peaks)}), "
            f"{r.n_variables} variables, {r.n_constraints} constraints, {r.n_nodes} nodes at "
            f"{r.dt:.3f} s x {r.substeps} RK4 steps, ipopt {r.iterations} iterations, "
            f"{r.solve_time_s:.1f} s; ratio to one numpy flight {r.solve_time_s / base:.0f}; "
            f"re-check within tolerances: {r.recheck.within_tolerances} (peak dh "
            f"{r.recheck.peak_glide_path_deviation:.2f} m, bank "
            f"{math.degrees(r.recheck.peak_bank):.2f} deg)"
        )
    print(
        f"static: paper roll {comp.paper_roll_pct:.2f} %, elevator {comp.paper_elevator_pct:.2f} "
        f"%, allocation {comp.static_allocation_fraction:.4f}; numpy flight {base:.2f} s; "
        f"everything {total:.1f} s"
    )


if __name__ == "__main__":
    main(sys.argv)
