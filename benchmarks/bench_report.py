"""Time the whole report (full and --fast) against one coefficient solve in the same run.

Run: ``python benchmarks/bench_report.py [--skip-full]``

Prints the wall time of every study of the report, the total, and the ratio of the total to
one ``compute_coefficients`` of the default twin-jet at its shipped panel counts (the
baseline, timed first in the same process, so that the ratio is meaningful on a shared,
noisy machine). Target: the full report within about a minute on a 2-core machine.
Never run by pytest.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

from aero.aircraft import load_aircraft
from aero.solver import compute_coefficients
from studies.report.content import ReportOptions
from studies.report.page import build_report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--skip-full", action="store_true", help="time --fast only")
    args = parser.parse_args(argv)

    airplane = load_aircraft("twin-jet")
    t0 = time.perf_counter()
    coeffs = compute_coefficients(airplane, alpha=math.radians(3.0))
    baseline = time.perf_counter() - t0
    print(f"baseline: one compute_coefficients, {coeffs.n_panels} panels: {baseline:.2f} s")

    runs = [("fast", True)] + ([] if args.skip_full else [("full", False)])
    for label, fast in runs:
        with tempfile.TemporaryDirectory() as tmp:
            result = build_report(
                Path(tmp) / "report", options=ReportOptions(fast=fast), progress=False
            )
        total = result.wall_times["total"]
        print(f"\n{label} report: {total:.1f} s = {total / baseline:.1f} x baseline")
        for name, seconds in result.wall_times.items():
            if name != "total":
                print(f"  {name:<16s} {seconds:6.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
