"""Whole-process times of the command line against a bare interpreter, in the same run.

Run: ``python benchmarks/bench_cli.py [--repeat N] [--report] [--full] [--coefficients]
[--compare DIR]``

Each command runs as its own process (``python -m studies ...``), ``--repeat`` times,
interleaved with the baseline ``python -c pass``; the minimum of each is reported with its
ratio to the baseline's minimum (on a shared, noisy machine the minimum is the stable
statistic). ``--compare DIR`` runs the same commands a second time against another checkout
of the project (put first on ``PYTHONPATH``), e.g. an export of an earlier commit, so that a
before/after comparison is made in one run. Targets (issue 13): ``--help`` and ``--version``
under 0.3 s; ``report`` within 6 s, ``report --fast`` within 10 s. Never run by pytest.

``--coefficients`` times ``windshear coefficients --n-chord 10 --n-span 50`` (the twin-jet at
2000 panels) against a *bare LU + solve process* (``python -c`` importing numpy and
scipy.linalg, drawing a random 2000 x 2000 matrix and 15 right-hand sides, ``lu_factor`` +
``lu_solve``), the target of issue 13 being 1.5x (issue 25: 1.25x), and the same for a
user's ``.avl`` file (a copy of the shipped ``twin-jet.avl``, wing + stabilizer, written to a
scratch folder and read from there, ``--spacing cosine``: 2000 panels). The twin-jet run is
done three ways: with the automatic
kernel choice of :func:`aero.influence.use_compiled`, and with the compiled kernel forced
from a *cold* numba cache (a new ``NUMBA_CACHE_DIR`` each run: the compilation counted) and a
*warm* one (the cache of the first run). Besides wall seconds every line gives the CPU
seconds of the child (user + system, ``resource.getrusage``), which the other jobs of a
shared machine disturb less. With ``--compare DIR`` the other checkout's three jobs run in
the same rounds, interleaved with this checkout's (the load of a shared machine drifts
within minutes: timed one after the other, the two halves' baselines differed by 1.6x).
Before timing, the packages of each checkout are byte-compiled (``compileall``, as ``pip
install`` does: a checkout used in place, on a machine with ``PYTHONDONTWRITEBYTECODE``
set, would compile every module from source in every process).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _time2(cmd: list[str], env: dict) -> tuple[float, float]:
    """(wall, CPU) seconds of one child process."""
    c0 = _cpu_children()
    wall = _time(cmd, env)
    return wall, _cpu_children() - c0


#: The bare LU + solve process of the same size as the coefficients run.
BARE_LU = (
    "import numpy as np, scipy.linalg; rng = np.random.default_rng(0); n = 2000; "
    "A = rng.standard_normal((n, n)) + n * np.eye(n); b = rng.standard_normal((n, 15)); "
    "scipy.linalg.lu_solve(scipy.linalg.lu_factor(A, check_finite=False), b, "
    "check_finite=False)"
)
#: ``windshear coefficients`` at 2000 panels (``{setup}``: how the kernel is chosen;
#: ``{more}``: further arguments), called as the console script calls it (``main()`` with
#: the arguments in ``sys.argv``: the command's own process, studies.cli.allocator).
COEFFS = (
    "import sys; {setup}from studies.cli import main; "
    "sys.argv = ['windshear', 'coefficients', '--n-chord', '10', '--n-span', '50'{more}]; "
    "sys.exit(main())"
)


def _byte_compile(tree: Path) -> None:
    """Write the bytecode of a checkout's packages, as ``pip install`` does (a machine with
    ``PYTHONDONTWRITEBYTECODE`` set would otherwise compile every module from source in
    every process, 0.03-0.05 s the bare process does not pay)."""
    import compileall

    for pkg in ("aero", "lateral", "studies"):
        compileall.compile_dir(str(tree / pkg), quiet=1)


def _user_avl(folder: str) -> str:
    """A user's ``.avl`` file: the shipped twin-jet's, copied into ``folder``."""
    from importlib.resources import files

    path = Path(folder) / "my-jet.avl"
    path.write_bytes(files("aero").joinpath("data", "twin-jet.avl").read_bytes())
    return str(path)


def _coefficient_jobs(py: str, tree: str | None, scratch: str) -> dict:
    """The jobs of :func:`coefficients` for this checkout (``tree`` None) or another one."""
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = str(Path(tree).absolute())
    auto = COEFFS.format(setup="", more="")
    user = COEFFS.format(setup="", more=f", '--aircraft', {_user_avl(scratch)!r}, "
                         "'--spacing', 'cosine'")  # fmt: skip
    return {
        "bare LU + solve": ([py, "-c", BARE_LU], env),
        "coefficients, auto": ([py, "-c", auto], env),
        "user .avl, cosine": ([py, "-c", user], env),
    }


def coefficients(py: str, repeat: int, tree: str | None) -> None:
    """Whole-process ``coefficients`` at 2000 panels against a bare LU + solve process; with
    ``tree``, the same jobs of that checkout interleaved round by round (same load)."""
    _byte_compile(Path(__file__).resolve().parents[1])
    if tree is not None:
        _byte_compile(Path(tree).absolute())
    warm_dir = tempfile.mkdtemp(prefix="bench-numba-warm-")
    env_warm = dict(os.environ, NUMBA_CACHE_DIR=warm_dir)
    forced = COEFFS.format(
        setup="import aero.influence as i; i.COMPILED_MIN_PANELS = i.COMPILE_MIN_PANELS = 0; ",
        more="",
    )
    trees = {"this checkout": _coefficient_jobs(py, None, warm_dir)}
    if tree is not None:
        trees[tree] = _coefficient_jobs(py, tree, warm_dir)
    subprocess.run([py, "-c", forced], env=env_warm, check=True, capture_output=True)
    trees["this checkout"]["compiled, warm cache"] = ([py, "-c", forced], env_warm)
    cold = "compiled, cold cache"
    best = {(t, n): [float("inf")] * 2 for t, jobs in trees.items() for n in jobs}
    best[("this checkout", cold)] = [float("inf")] * 2
    for _ in range(repeat):
        for label, jobs in trees.items():
            for name, (cmd, e) in jobs.items():
                w, c = _time2(cmd, e)
                b = best[(label, name)]
                best[(label, name)] = [min(b[0], w), min(b[1], c)]
        folder = tempfile.mkdtemp(prefix="bench-numba-cold-")
        w, c = _time2([py, "-c", forced], dict(os.environ, NUMBA_CACHE_DIR=folder))
        shutil.rmtree(folder, ignore_errors=True)
        b = best[("this checkout", cold)]
        best[("this checkout", cold)] = [min(b[0], w), min(b[1], c)]
    shutil.rmtree(warm_dir, ignore_errors=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    for label in trees:
        bw, bc = best[(label, "bare LU + solve")]
        print(f"\ncoefficients at 2000 panels, whole process ({label}), min of {repeat}:")
        for (where, name), (w, c) in best.items():
            if where == label:
                print(f"  {name:<22s} wall {w:6.3f} s = {w / bw:5.2f} x   "
                      f"CPU {c:6.3f} s = {c / bc:5.2f} x")  # fmt: skip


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
    parser.add_argument(
        "--coefficients", action="store_true", help="only the 2000-panel coefficients run"
    )
    args = parser.parse_args(argv)
    if args.coefficients:
        print(f"load average before: {os.getloadavg()[0]:.2f}")
        coefficients(sys.executable, args.repeat, args.compare)
        return 0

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
