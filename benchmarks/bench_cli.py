"""Whole-process times of the command line against a bare interpreter, in the same run.

Run: ``python benchmarks/bench_cli.py [--repeat N] [--report] [--full] [--compare DIR]``

Each command runs as its own process (``python -m studies ...``), ``--repeat`` times,
interleaved with the baseline ``python -c pass``; the minimum of each is reported with its
ratio to the baseline's minimum (on a shared, noisy machine the minimum is the stable
statistic). ``--compare DIR`` runs the same commands a second time against another checkout
of the project (put first on ``PYTHONPATH``), e.g. an export of an earlier commit, so that a
before/after comparison is made in one run. Targets (issue 13): ``--help`` and ``--version``
under 0.3 s; ``report`` within 6 s, ``report --fast`` within 10 s. Never run by pytest.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _time(cmd: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    # Run from a scratch folder: `python -m` puts the working directory first on sys.path.
    subprocess.run(
        cmd,
        env=env,
        cwd=tempfile.gettempdir(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        check=True,
    )
    return time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each command (default 5)")
    parser.add_argument("--report", action="store_true", help="also time `report --fast`")
    parser.add_argument("--full", action="store_true", help="also time the full `report`")
    parser.add_argument("--compare", metavar="DIR", help="another checkout to time as well")
    args = parser.parse_args(argv)

    py = sys.executable
    tmp = Path(tempfile.mkdtemp(prefix="bench-cli-"))
    commands = [("--help", ["--help"]), ("--version", ["--version"])]
    if args.report:
        commands.append(("report --fast", ["report", "--fast", "-q", "--out", "{out}"]))
    if args.full:
        commands.append(("report", ["report", "-q", "--out", "{out}"]))
    trees = [("this checkout", None)] + ([("compare", args.compare)] if args.compare else [])

    best: dict[tuple[str, str], float] = {}
    base = float("inf")
    for rep in range(args.repeat):
        base = min(base, _time([py, "-c", "pass"], dict(os.environ)))
        for label, tree in trees:
            env = dict(os.environ)
            if tree is not None:
                env["PYTHONPATH"] = str(Path(tree).absolute())
            for name, cmd in commands:
                out = tmp / f"{label.replace(' ', '_')}-{rep}-{len(best)}"
                full = [py, "-m", "studies", *(c.replace("{out}", str(out)) for c in cmd)]
                t = _time(full, env)
                best[(label, name)] = min(best.get((label, name), float("inf")), t)
    shutil.rmtree(tmp, ignore_errors=True)
    print(f"baseline `python -c pass`: {base:.3f} s (min of {args.repeat})")
    for label, _ in trees:
        print(f"\n{label}:")
        for name, _ in commands:
            t = best[(label, name)]
            print(f"  windshear {name:<16s} {t:7.3f} s = {t / base:6.1f} x baseline")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
