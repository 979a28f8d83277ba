"""Time :func:`aero.lattice.build_lattice` against an earlier version, and check that both
build the same lattice bit for bit.

Run: ``python benchmarks/bench_build_lattice.py [--ref main] [--repeat 20] [--random 300]``

The earlier version is ``aero/lattice.py`` at the git revision ``--ref``, written by
``git show`` into a scratch folder and imported from there under another module name (it
imports the rest of ``aero`` from this checkout, so only the lattice module differs). Both
versions then build, in the same process:

* every shipped aircraft (:data:`aero.aircraft.AIRCRAFT_NAMES`) and every ``.avl`` file under
  ``aero/data`` and ``tests/data``, at the default mesh and at 10 x 50, 4 x 13 and 1 x 1
  (n_chord x n_span), with each ``spacing`` override (None, "equal", "cosine", "sine");
* every AVL text written inline in ``tests/`` (string literals with a ``SURFACE`` keyword,
  alone or after the header of ``tests/aero/test_avl.py``) that parses;
* the wings of ``tests/aero/conftest.py`` (with and without aileron, swept, with dihedral,
  the wing-tail with and without its fin), and two airplanes the overlap check refuses (the
  twin-jet with a copy of its wing, a wing across its own YDUPLICATE plane);
* ``--random`` random airplanes (seeded): 1-3 surfaces of 2-5 sections, wings and fins,
  with and without YDUPLICATE (at y = 0 and off it), NACA camber and incidence per
  section, fractional spacings, per-section or whole-surface n_span, and controls with
  SgnDup +-1, given or default hinge vectors, hinge fractions varying along the span, more
  than one control on a strip and controls declared on one section only.

A case passes when both raise the same error with the same message, or both return a
lattice whose every array (the fields, ``strip_layout``, ``bound_midpoints``,
``normal_derivatives`` and, for a random deflection of every control,
``deflected_normals`` and ``deflected_normal_derivatives``) has the same dtype, shape and
bytes (``tobytes``: signed zeros count) and whose other fields are equal, with the same
warnings. The timing is the minimum over ``--repeat`` interleaved calls of each version
for the twin-jet at n_chord = 10, n_span = 50 (2000 panels). Exits 1 on any difference.
Never run by pytest.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import importlib.util
import subprocess
import sys
import tempfile
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import aero.lattice as new_lattice  # noqa: E402
from aero.aircraft import AIRCRAFT_NAMES, load_aircraft  # noqa: E402
from aero.avl import parse_avl, read_avl  # noqa: E402
from aero.errors import WindshearError  # noqa: E402
from aero.geometry import Aircraft, Control, Section, Surface  # noqa: E402

MESHES = ((None, None), (10, 50), (4, 13), (1, 1))
SPACINGS = (None, "equal", "cosine", "sine")


def load_reference(ref: str, folder: Path):
    """The module ``aero/lattice.py`` of git revision ``ref``, imported from ``folder``."""
    text = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{ref}:aero/lattice.py"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    path = folder / "lattice_reference.py"
    path.write_text(text, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("lattice_reference", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["lattice_reference"] = module
    spec.loader.exec_module(module)
    return module


# --- the cases -----------------------------------------------------------------------------


def _file_cases():
    """(label, aircraft) of the shipped aircraft and the .avl files of the tree."""
    for name in AIRCRAFT_NAMES:
        yield f"shipped {name}", load_aircraft(name)
    for path in sorted([*ROOT.glob("aero/data/*.avl"), *ROOT.glob("tests/data/**/*.avl")]):
        yield f"file {path.relative_to(ROOT)}", read_avl(path)


def _inline_texts():
    """(label, text) of the AVL texts written in the tests (string constants holding a
    SURFACE keyword), and the header of tests/aero/test_avl.py that its bodies follow."""
    texts, header = [], None
    for path in sorted(ROOT.glob("tests/**/*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Assign) and path.name == "test_avl.py":
                if any(getattr(t, "id", None) == "HEADER" for t in node.targets):
                    header = node.value.value
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                if "SURFACE" in node.value and "\n" in node.value:
                    texts.append((f"{path.relative_to(ROOT)}:{node.lineno}", node.value))
    if header is None:
        raise RuntimeError("tests/aero/test_avl.py has no HEADER: the inline cases need it")
    return texts, header


def _inline_cases():
    """(label, aircraft) of every inline AVL text of the tests that parses (alone, or after
    the header of tests/aero/test_avl.py)."""
    texts, header = _inline_texts()
    for label, text in texts:
        body = textwrap.dedent(text)
        for variant in (body, header + body):
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    ac = parse_avl(variant)
            except WindshearError:
                continue
            yield f"inline {label}", ac
            break


def _conftest_cases():
    """(label, aircraft) of the wings built in tests/aero/conftest.py."""
    path = ROOT / "tests" / "aero" / "conftest.py"
    spec = importlib.util.spec_from_file_location("aero_test_wings", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    yield "conftest tapered", module.tapered_wing()
    yield "conftest aileron", module.tapered_wing(4.0, 0.4, aileron=True, r_ref=(0.2, 0, 0.1))
    yield "conftest swept", module.tapered_wing(sweep_le=0.5, dihedral=0.1, s_space=-2.0)
    yield "conftest wing_tail", module.wing_tail()
    yield "conftest wing_tail fin", module.wing_tail(fin=True)


def _overlap_cases():
    """(label, aircraft) of airplanes whose panels coincide (refused by the overlap check):
    the twin-jet with its wing twice, and a wing across its own YDUPLICATE plane."""
    twin = load_aircraft("twin-jet")
    copy = dataclasses.replace(twin.surfaces[0], name="wing copy")
    yield (
        "overlap wing twice",
        dataclasses.replace(twin, surfaces=(*twin.surfaces, copy)),
    )
    across = Surface(
        name="across",
        sections=(Section([0.0, -2.0, 0.0], 1.0), Section([0.0, 2.0, 0.0], 1.0)),
        n_chord=2,
        n_span=4,
        s_space=0.0,
        y_duplicate=0.0,
    )
    yield "overlap across its mirror plane", Aircraft("across", (across,), 4.0, 1.0, 4.0)


def _random_controls(rng, names):
    controls = []
    for name in names:
        if rng.random() < 0.35:
            hv = rng.normal(size=3) if rng.random() < 0.3 else np.zeros(3)
            controls.append(
                Control(
                    name,
                    gain=float(rng.choice([1.0, -1.0, 0.5, 2.0])),
                    x_hinge=float(rng.uniform(0.2, 0.9)),
                    hinge_vector=hv,
                    sign_duplicate=float(rng.choice([1.0, -1.0])),
                )
            )
    return tuple(controls)


def _random_surface(rng, k):
    """A random wing or fin, placed apart from the other surfaces (x offset 30 k m)."""
    fin = rng.random() < 0.3
    n_sec = int(rng.integers(2, 6))
    le = np.zeros((n_sec, 3))
    le[0] = [30.0 * k + rng.uniform(-1, 1), rng.choice([0.0, 0.0, 1.5]), rng.uniform(-1, 1)]
    for i in range(1, n_sec):
        step = [rng.uniform(-0.5, 1.5), rng.uniform(0.3, 3.0), rng.uniform(-0.3, 0.6)]
        if fin:
            step[1], step[2] = rng.uniform(-0.1, 0.2), rng.uniform(0.3, 2.0)
        le[i] = le[i - 1] + step
    per_section = rng.random() < 0.4
    space = [0.0, 1.0, 2.0, -2.0, 3.0, 0.5, 1.5, -1.5, 2.5, -3.2]
    sections = tuple(
        Section(
            le[i],
            float(rng.uniform(0.3, 3.0)),
            incidence=float(rng.uniform(-0.2, 0.2)),
            naca=rng.choice([None, "0012", "2412", "4415", "6409", "2300", "9912"]),
            n_span=int(rng.integers(1, 7)) if per_section else None,
            s_space=float(rng.choice(space)) if rng.random() < 0.5 else None,
            controls=_random_controls(rng, ("flap", "aileron", "elevator", "rudder")),
        )
        for i in range(n_sec)
    )
    y_dup = rng.choice([None, 0.0, -0.5]) if not fin else rng.choice([None, 0.0])
    return Surface(
        name=f"s{k}",
        sections=sections,
        n_chord=int(rng.integers(1, 9)),
        c_space=float(rng.choice(space)),
        n_span=None if per_section else int(rng.integers(n_sec - 1, 20)),
        s_space=float(rng.choice(space)) if rng.random() < 0.7 else None,
        y_duplicate=None if y_dup is None else float(y_dup),
    )


def _random_cases(count, seed=25):
    rng = np.random.default_rng(seed)
    for k in range(count):
        surfaces = tuple(_random_surface(rng, j) for j in range(int(rng.integers(1, 4))))
        r_ref = rng.uniform(-2, 2, size=3)
        try:
            ac = Aircraft(f"random {k}", surfaces, 10.0, 1.0, 8.0, r_ref=r_ref, mach=0.2)
        except WindshearError:
            continue
        yield f"random {k}", ac


# --- the comparison ------------------------------------------------------------------------


def _arrays(lat, deflection):
    """Every array a lattice carries or derives, by name."""
    out = {}
    for f in dataclasses.fields(lat):
        value = getattr(lat, f.name)
        if isinstance(value, np.ndarray):
            out[f.name] = value
    layout = lat.strip_layout
    if layout is not None:
        for f in dataclasses.fields(layout):
            value = getattr(layout, f.name)
            if isinstance(value, np.ndarray):
                out[f"strip_layout.{f.name}"] = value
    out["bound_midpoints"] = lat.bound_midpoints
    out["normal_derivatives"] = lat.normal_derivatives
    out["deflected_normals"] = lat.deflected_normals(deflection)
    out["deflected_normal_derivatives"] = lat.deflected_normal_derivatives(deflection)
    return out


def _scalars(lat):
    out = {
        f.name: getattr(lat, f.name)
        for f in dataclasses.fields(lat)
        if not isinstance(getattr(lat, f.name), np.ndarray) and f.name != "reference"
    }
    ref = lat.reference
    out["reference"] = (ref.S, ref.b, ref.c, ref.r_ref.tobytes())
    out["strip_layout is None"] = lat.strip_layout is None
    if lat.strip_layout is not None:
        out["strip_layout.blocks"] = lat.strip_layout.blocks
    return out


def _build(module, aircraft, kwargs):
    """(lattice or None, error text or None, warning texts) of one build."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            lat, err = module.build_lattice(aircraft, **kwargs), None
        except WindshearError as exc:
            lat, err = None, f"{type(exc).__name__}: {exc}"
    return lat, err, [str(w.message) for w in caught]


def differences(ref_module, aircraft, kwargs, rng):
    """What differs between the two versions' lattices of ``aircraft`` (empty if nothing),
    and whether the reference version refused it."""
    a, a_err, a_warn = _build(ref_module, aircraft, kwargs)
    b, b_err, b_warn = _build(new_lattice, aircraft, kwargs)
    if a_err or b_err:
        return [] if a_err == b_err else [f"errors: {a_err!r} vs {b_err!r}"], True
    diffs = [] if a_warn == b_warn else [f"warnings: {a_warn} vs {b_warn}"]
    deflection = rng.uniform(-0.3, 0.3, size=a.n_controls)
    xa, xb = _arrays(a, deflection), _arrays(b, deflection)
    if xa.keys() != xb.keys():
        return diffs + [f"arrays: {sorted(xa)} vs {sorted(xb)}"], False
    for name, va in xa.items():
        vb = xb[name]
        if va.dtype != vb.dtype or va.shape != vb.shape or va.tobytes() != vb.tobytes():
            diffs.append(f"{name}: {va.dtype}{va.shape} vs {vb.dtype}{vb.shape}")
    sa, sb = _scalars(a), _scalars(b)
    diffs += [f"{k}: {sa[k]!r} vs {sb.get(k)!r}" for k in sa if sa[k] != sb.get(k)]
    return diffs, False


def all_cases(n_random):
    """(label, aircraft, build_lattice keyword arguments) of every case."""
    for label, ac in _file_cases():
        for n_chord, n_span in MESHES:
            for spacing in SPACINGS:
                kw = {"n_chord": n_chord, "n_span": n_span, "spacing": spacing}
                yield f"{label} {n_chord}x{n_span} {spacing}", ac, kw
    for label, ac in [*_inline_cases(), *_conftest_cases(), *_overlap_cases()]:
        for spacing in SPACINGS:
            yield f"{label} {spacing}", ac, {"spacing": spacing}
    for label, ac in _random_cases(n_random):
        yield label, ac, {}
        yield f"{label} 3x7 cosine", ac, {"n_chord": 3, "n_span": 7, "spacing": "cosine"}


def time_both(ref_module, repeat):
    """Minimum seconds of each version's build of the twin-jet at 10 x 50, interleaved."""
    ac = load_aircraft("twin-jet")
    best = {"reference": np.inf, "this tree": np.inf}
    for _ in range(repeat):
        for key, module in (("reference", ref_module), ("this tree", new_lattice)):
            t0 = time.perf_counter()
            module.build_lattice(ac, n_chord=10, n_span=50)
            best[key] = min(best[key], time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ref", default="main", help="git revision to compare with (main)")
    parser.add_argument("--repeat", type=int, default=20, help="timed calls of each (20)")
    parser.add_argument("--random", type=int, default=300, help="random airplanes (300)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        ref_module = load_reference(args.ref, Path(tmp))
        rng = np.random.default_rng(0)
        n_cases, n_errors, failed = 0, 0, []
        for label, ac, kwargs in all_cases(args.random):
            diffs, refused = differences(ref_module, ac, kwargs, rng)
            n_cases += 1
            n_errors += refused
            if diffs:
                failed.append((label, diffs))
        best = time_both(ref_module, args.repeat)
    print(f"cases compared: {n_cases} ({n_errors} of them refused by both with one message)")
    print(f"cases differing: {len(failed)}")
    for label, diffs in failed[:20]:
        print(f"  {label}: {'; '.join(diffs)[:300]}")
    print("build_lattice, twin-jet 10 x 50 (2000 panels), min of", args.repeat, "calls:")
    for key, value in best.items():
        print(f"  {key:10s} {1e3 * value:8.2f} ms")
    print(f"  speed-up  {best['reference'] / best['this tree']:8.2f}x")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
