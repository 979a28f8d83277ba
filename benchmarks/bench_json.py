"""JSON output of a 401 x 401 mode map (``windshear modemap --n 401 --json``), in process.

Run: ``python benchmarks/bench_json.py [--n 401] [--compare OLD_jsonout.py]``

Times :func:`studies.cli.jsonout.dumps` on the document ``modemap --json`` prints, against
the baseline ``json.dumps`` of the same document with every array already converted by
``tolist()`` (the C encoder's speed on plain lists), both in the same run (min of 3).
Target (issue 13): at least 5x faster than the previous recursive, indented writer
(0.82 s against a 0.08 s baseline then: 10x the baseline).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import time

import numpy as np

from lateral.calibrate import default_model
from lateral.modemap import STRUCTURES, mode_map
from lateral.modes import HQ_CRITERIA
from lateral.shear import twin_jet_lifting_line
from studies.cli.jsonout import dumps


def _best(fn, repeat=3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=401, help="points per axis (default 401)")
    parser.add_argument("--compare", metavar="FILE.py", help="an earlier jsonout.py to time")
    args = parser.parse_args(argv)
    from aero.coefficients import Reference

    model = default_model()
    ref = Reference(S=model.geometry.S, b=model.geometry.b, c=model.geometry.cbar)
    co = twin_jet_lifting_line(ref, model.condition.alpha0)
    x = np.linspace(-0.3, 0.3, args.n)
    mm = mode_map(model, co, x_name="W_Z", y_name="W_X", x=x, y=x)
    doc = {
        "x_name": mm.x_name,
        "x": mm.x,
        "y": mm.y,
        "structures": list(STRUCTURES),
        "structure": mm.structure,
        "unstable": mm.unstable,
        "oscillatory_pairs": mm.oscillatory_pairs,
        "levels": {k: mm.levels[..., i] for i, k in enumerate(HQ_CRITERIA)},
    }
    plain = {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in doc.items()}
    plain["levels"] = {k: v.tolist() for k, v in doc["levels"].items()}
    t_base = _best(lambda: json.dumps(plain))
    t_ours = _best(lambda: dumps(doc))
    size = len(dumps(doc)) / 1e6
    print(f"{args.n} x {args.n} mode map, {size:.1f} MB of JSON")
    print(f"  baseline json.dumps(tolist()):  {t_base:.3f} s")
    print(f"  studies.cli.jsonout.dumps:      {t_ours:.3f} s = {t_ours / t_base:.2f} x baseline")
    if args.compare:
        spec = importlib.util.spec_from_file_location("earlier_jsonout", args.compare)
        old = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(old)
        t_old = _best(lambda: old.dumps(doc))
        print(
            f"  {args.compare} (earlier writer): {t_old:.3f} s = {t_old / t_base:.2f} x "
            f"baseline; this writer is {t_old / t_ours:.1f} x faster"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
