"""The lattice kernel passes (aero.influence) and the shared linearisation (aero.solver).

References: the influence of every horseshoe is rebuilt here from the single-filament
closed forms of aero.vortex (segment_velocity, semi_infinite_velocity), which
tests/aero/test_vortex.py checks against a quadrature of the Biot-Savart law; neither the
strip-structured nor the general kernel of the solver is used to build them.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import tracemalloc

import numpy as np
import pytest

import aero.influence
from aero.aircraft import load_aircraft
from aero.geometry import Aircraft, Section, Surface
from aero.influence import (
    control_rows,
    induced_velocities,
    influence_matrix,
    mirror_closed,
    use_compiled,
)
from aero.lattice import build_lattice
from aero.solver import _linearise_cached, compute_coefficients, linearise, solve
from aero.vortex import segment_velocity, semi_infinite_velocity


def reference_velocity(lattice, points, *, mach=0.0, skip_own=False):
    """(M, n, 3) velocity of every horseshoe at ``points`` from the single-filament forms.

    Prandtl-Glauert: x of points and filaments divided by beta, the x velocity too.
    """
    beta = np.sqrt(1.0 - mach * mach)
    s = np.array([1.0 / beta, 1.0, 1.0])
    p, a, b = points * s, lattice.bound_a * s, lattice.bound_b * s
    core = lattice.core
    down = [-1.0, 0.0, 0.0]
    bound = segment_velocity(p, a, b, core=core)
    if skip_own:
        idx = np.arange(points.shape[0])
        bound[idx, idx] = 0.0
    legs = semi_infinite_velocity(p, b, down, core=core) - semi_infinite_velocity(
        p, a, down, core=core
    )
    v = bound + legs
    v[..., 0] /= beta
    return v


NAMES = ("symmetric", "with fin")


@pytest.fixture
def lattices(make_wing_tail):
    return {
        "symmetric": build_lattice(make_wing_tail(n_chord=3, n_span=6)),
        "with fin": build_lattice(make_wing_tail(n_chord=2, n_span=4, fin=True)),
    }


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("structured", [True, False])
@pytest.mark.parametrize("symmetric", [True, False])
def test_influence_matrix_equals_the_sum_of_single_filaments(lattices, name, structured, symmetric):
    lat = lattices[name]
    assert (lat.mirror_plane is not None) == (name == "symmetric")
    assert lat.strip_layout is not None
    # deflected normals (antisymmetric aileron): A is not symmetric, the kernel still is
    normals = lat.deflected_normals(np.linspace(0.1, -0.05, lat.n_controls))
    A = influence_matrix(lat, normals, mach=0.3, symmetric=symmetric, structured=structured)
    ref = np.einsum("ijc,ic->ij", reference_velocity(lat, lat.control_points, mach=0.3), normals)
    # the same formulas in another order of operations: round-off, ~1e-15 of the largest
    # entry (mirror images add the round-off of the mirrored coordinates); allow 1e-12
    np.testing.assert_allclose(A, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("structured", [True, False])
def test_induced_velocities_equal_the_sum_of_single_filaments(lattices, name, structured):
    lat = lattices[name]
    g = np.random.default_rng(5).normal(size=(lat.n_panels, 4))
    # midpoints: each panel's own bound segment left out (it passes through its midpoint)
    ref = np.einsum(
        "ijc,jk->ikc", reference_velocity(lat, lat.bound_midpoints, mach=0.5, skip_own=True), g
    )
    for symmetric in (True, False):
        v = induced_velocities(lat, g, mach=0.5, symmetric=symmetric, structured=structured)
        # round-off of sums over n terms of size ~max|ref|: 1e-12 of the largest
        np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
    # a subset of the control points (as for the control right-hand sides)
    rows = np.array([lat.n_panels - 1, 0, 5])
    ref = np.einsum("ijc,jk->ikc", reference_velocity(lat, lat.control_points[rows]), g)
    v = induced_velocities(lat, g, at="control_points", rows=rows, structured=structured)
    np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))


def test_flap_rows_with_their_mirror_images_are_evaluated_at_half_of_them(lattices):
    """The control right-hand sides' pass (the flap control points of duplicated surfaces):
    the kernel at one of each mirror pair, the other filled by symmetry."""
    lat = lattices["symmetric"]
    n, mi = lat.n_panels, lat.mirror_index
    rows = np.unique(np.concatenate([r for r, _ in control_rows(lat)]))
    assert mirror_closed(lat, rows)
    assert not mirror_closed(lat, rows[mi[rows] > rows])  # one side of each pair only
    assert not mirror_closed(lat, np.concatenate((rows, rows[:1])))  # a panel twice
    assert not mirror_closed(lattices["with fin"], np.arange(lattices["with fin"].n_panels))
    g = np.random.default_rng(11).normal(size=(n, 3))
    ref = np.einsum("ijc,jk->ikc", reference_velocity(lat, lat.control_points[rows]), g)
    done = {True: [], False: []}
    for symmetric in (True, False):
        v = induced_velocities(
            lat, g, at="control_points", rows=rows, symmetric=symmetric,
            progress=done[symmetric].append,
        )  # fmt: skip
        # round-off of sums over n terms of size ~max|ref|: 1e-12 of the largest
        np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
    assert sum(done[False]) == rows.size * n
    assert sum(done[True]) == rows.size // 2 * n  # the kernel at half the targets


def wing_and_tail_on_its_legs(z_tail: float) -> Aircraft:
    """A wing with strip edges at y = 0, 1, 2, 3, 4 and a tail behind it whose strip centres
    lie at y = 1 and 2, height ``z_tail`` above the wing: the wing's trailing legs from the
    edges y = 1 and y = 2 pass ``z_tail`` from the tail's control points."""
    wing = Surface(
        name="wing",
        sections=(Section([0.0, 0.0, 0.0], 1.0), Section([0.0, 4.0, 0.0], 1.0)),
        n_chord=1,
        n_span=4,
        s_space=0.0,
        y_duplicate=0.0,
    )
    tail = Surface(
        name="tail",
        sections=(Section([3.0, 0.5, z_tail], 1.0), Section([3.0, 2.5, z_tail], 1.0)),
        n_chord=1,
        n_span=2,
        s_space=0.0,
        y_duplicate=0.0,
    )
    return Aircraft("legs", (wing, tail), S_ref=8.0, c_ref=1.0, b_ref=8.0)


@pytest.mark.parametrize("on_line", [True, False])
def test_vortex_core_inside_the_solver_kernel(on_line):
    """Control points on a trailing leg (h = 0) or one core radius from it (h = core)."""
    core = 1e-6 * 8.0  # CORE_FRACTION * b_ref
    lat = build_lattice(wing_and_tail_on_its_legs(0.0 if on_line else core))
    assert np.isclose(lat.core, core)
    tail = np.nonzero(lat.surface_index == 1)[0]
    ref = np.einsum("ijc,ic->ij", reference_velocity(lat, lat.control_points), lat.normals)
    for structured in (True, False):
        A = influence_matrix(lat, lat.normals, structured=structured)
        assert np.all(np.isfinite(A))
        # elementwise, each entry to its own round-off (1e-12 relative, 1e-13 absolute)
        np.testing.assert_allclose(A, ref, rtol=1e-12, atol=1e-13)
    # independent hand value at h = core: a semi-infinite leg whose start lies 3.5 m
    # upstream of the point induces (1 - cos) h / (4 pi (h^2 + core^2)) ~ 2 / (4 pi 2 core),
    # half of the unregularised 2 / (4 pi h); the tail panel at y = 1 sees the legs of the
    # wing panels with an edge at y = 1 (the wing's strips 0 and 1: a leg each)
    wing = np.nonzero(lat.surface_index == 0)[0]
    cp = lat.control_points[tail]
    target = tail[np.argmin(np.abs(cp[:, 1] - 1.0))]
    g = np.zeros((lat.n_panels, wing.size))
    g[wing, np.arange(wing.size)] = 1.0  # one column per wing horseshoe
    for structured in (True, False):
        v = induced_velocities(
            lat, g, at="control_points", rows=np.array([target]), structured=structured
        )[0]
        speed = np.linalg.norm(v, axis=1)
        if on_line:
            # on the line the leg contributes exactly nothing; every other filament is
            # >= 1 m away and induces at most 2 / (4 pi 1 m) = 0.16 (three per horseshoe)
            assert np.max(speed) < 3 * 2 / (4 * np.pi)
        else:
            x = lat.control_points[target, 0] - lat.bound_a[wing, 0]  # < 0: downstream
            cos = -x / np.sqrt(x * x + core * core)  # seen from the start of the leg
            expected = (1.0 + cos.max()) * core / (4 * np.pi * 2 * core * core)
            # the two wing panels with an edge at y = 1 each carry one such leg; the other
            # filaments induce O(0.1) [1/m], 2e-5 of the leg value: rtol 1e-3
            np.testing.assert_allclose(np.sort(speed)[-2:], expected, rtol=1e-3)
            assert np.sort(speed)[-3] < 1.0  # and no other horseshoe comes near


def _permuted(lattice, seed=3):
    """The same lattice with its panels in a random order (no strip layout any more)."""
    perm = np.random.default_rng(seed).permutation(lattice.n_panels)
    inv = np.argsort(perm)
    per_panel = (
        "corners", "bound_a", "bound_b", "control_points", "normals", "areas",
        "surface_index", "strip_index",
    )  # fmt: skip
    kw = {name: getattr(lattice, name)[perm] for name in per_panel}
    kw["control_hinges"] = lattice.control_hinges[:, perm]
    kw["control_gains"] = lattice.control_gains[:, perm]
    kw["mirror_index"] = inv[lattice.mirror_index[perm]]
    return dataclasses.replace(lattice, **kw), perm


def test_general_kernel_on_a_reordered_lattice_gives_the_same_coefficients(lattices):
    """The whole coefficient set through the general kernel (panels out of strip order)
    equals the strip-structured one: the two kernels and the two paths agree."""
    lat = lattices["symmetric"]
    shuffled, perm = _permuted(lat)
    assert shuffled.strip_layout is None and shuffled.mirror_plane is not None
    defl = {"aileron": 0.05, "elevator": -0.1}
    one = linearise(lat, deflections=defl, cache=False).coefficients(alpha=0.07, beta=0.03)
    two = linearise(shuffled, deflections=defl, cache=False).coefficients(alpha=0.07, beta=0.03)
    for field in ("shear", "C", "D", "rates", "alpha_beta", "controls", "totals"):
        a, b = getattr(one, field), getattr(two, field)
        # sums in another order: round-off times the conditioning of A, ~1e-14; allow 1e-11
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-11 * max(1.0, np.max(np.abs(a))))


def test_linearised_solve_equals_the_full_solve(lattices):
    lat = lattices["with fin"]
    defl = {"rudder": 0.08, "aileron": -0.03}
    lin = linearise(lat, deflections=defl, mach=0.4, cache=False)
    G = np.array([[0.01, 0.02, -0.01], [0.0, 0.005, 0.03], [0.02, -0.04, 0.0]])
    kw = dict(alpha=0.06, beta=-0.04, p=0.1, q=-0.05, r=0.07, G_b=G, wind_b=[1.0, -2.0, 0.5])
    a = lin.solve(U=60.0, rho=1.1, **kw)
    b = solve(lat, deflections=defl, mach=0.4, U=60.0, rho=1.1, **kw)
    # superposition of unit solutions vs one solve: round-off times cond(A), allow 1e-10
    np.testing.assert_allclose(a.gamma, b.gamma, rtol=1e-10, atol=1e-12 * np.max(np.abs(b.gamma)))
    np.testing.assert_allclose(a.coefficients, b.coefficients, rtol=1e-10, atol=1e-13)


def test_the_cache_finds_an_equal_lattice_and_keeps_states_apart(make_wing_tail):
    _linearise_cached.cache_clear()
    ac = make_wing_tail(n_chord=2, n_span=4)
    first = linearise(build_lattice(ac))
    assert linearise(build_lattice(ac)) is first  # rebuilt, equal content: found
    assert linearise(build_lattice(ac), deflections={"aileron": -0.0}) is first  # -0 = 0
    assert linearise(build_lattice(ac), deflections={"aileron": 0.1}) is not first
    assert linearise(build_lattice(ac), mach=0.3) is not first
    moved = dataclasses.replace(ac, r_ref=ac.r_ref + 0.1)
    assert linearise(build_lattice(moved)) is not first
    # compute_coefficients at two angles of attack shares one factorisation
    _linearise_cached.cache_clear()
    compute_coefficients(ac, alpha=0.02)
    compute_coefficients(ac, alpha=0.08)
    info = _linearise_cached.cache_info()
    assert (info.misses, info.hits) == (1, 1)
    _linearise_cached.cache_clear()


@pytest.mark.slow
def test_memory_is_one_influence_matrix_plus_chunks(make_wing_tail):
    ac = make_wing_tail(n_chord=10, n_span=66)  # 1980 panels: A is 31 MB
    lat = build_lattice(ac)
    n = lat.n_panels
    # The kernel is chosen by what the process did before (numba loaded, or enough numpy
    # kernel evaluations: test order): load the compiled one first where numba is
    # installed, so that both solves below use the same kernel. Once untraced first: the
    # compiled kernel's first call loads it (about 20 MB of Python objects, whatever the
    # lattice size); the arrays of the solve are what this test bounds.
    if importlib.util.find_spec("numba") is not None:
        from aero import strip_kernel
        from aero.compiled import prepare

        prepare(*strip_kernel.KERNELS)
    linearise(lat, cache=False, workers=1).coefficients(alpha=0.05)
    tracemalloc.start()
    try:
        linearise(lat, cache=False, workers=1).coefficients(alpha=0.05)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # At most one n x n of matrices (the whole A, or the mirror split's halves, 8 n^2 / 2,
    # written chunk by chunk by either kernel); besides it
    # O(n) arrays (~200 n floats: unit solutions, velocities, force tensors, 3 MB here)
    # and one thread's chunk temporaries (a few dozen of at most CHUNK_BYTES): measured
    # 0.87 of a matrix; a second n x n array would make it 2.2
    assert peak < 1.5 * 8 * n * n, peak / (8 * n * n)


def test_solution_under_compressibility_away_from_zero_alpha_from_closed_forms(lattices):
    """The whole solve at M = 0.6, alpha = 8 deg, beta = 5 deg, rebuilt here from the
    single-filament closed forms: the induced x velocity (divided by beta_PG) enters the
    forces through V x l, which at alpha = 0 of a flat wing hardly shows."""
    lat = lattices["with fin"]
    mach, alpha, beta = 0.6, np.radians(8.0), np.radians(5.0)
    u_hat = np.array([np.cos(alpha) * np.cos(beta), np.sin(beta), np.sin(alpha) * np.cos(beta)])
    A = np.einsum("ijc,ic->ij", reference_velocity(lat, lat.control_points, mach=mach), lat.normals)
    gamma = np.linalg.solve(A, lat.normals @ u_hat)  # n . (-u_hat + v) = 0
    w_mid = reference_velocity(lat, lat.bound_midpoints, mach=mach, skip_own=True)
    V = -u_hat + np.einsum("ijc,j->ic", w_mid, gamma)
    F = np.sum(gamma[:, None] * np.cross(V, lat.bound_vectors), axis=0)
    q_s = 0.5 * lat.reference.S
    C_L = F @ np.array([np.sin(alpha), 0.0, -np.cos(alpha)]) / q_s
    C_D = -(F @ u_hat) / q_s
    s = solve(lat, alpha=alpha, beta=beta, mach=mach)
    # the same equations solved twice: round-off times cond(A) ~1e-13; allow 1e-10
    np.testing.assert_allclose([s.coefficient("C_L"), s.coefficient("C_D")], [C_L, C_D], rtol=1e-10)
    # and the x velocity matters here: without its 1/beta_PG the drag moves by ~2e-3 of
    # itself, 10^7 times the tolerance above
    w_bad = w_mid.copy()
    w_bad[..., 0] *= np.sqrt(1 - mach**2)
    v_bad = -u_hat + np.einsum("ijc,j->ic", w_bad, gamma)
    f_bad = np.sum(gamma[:, None] * np.cross(v_bad, lat.bound_vectors), axis=0)
    assert abs(-(f_bad @ u_hat) / q_s - C_D) > 1e-3 * abs(C_D)


# ------------------------------------------------------------------ the compiled kernel
# aero.strip_kernel does the arithmetic of the numpy kernel (aero.vortex.StripTerms)
# operation for operation in the same order, compiled without fast-math: IEEE +, -, *, /
# and sqrt are correctly rounded, so the results must be equal *bit for bit*, not merely
# close (what lets aero.influence.use_compiled choose either kernel by speed alone); the
# compiled results are also checked against the single filaments above.

needs_numba = pytest.mark.skipif(
    importlib.util.find_spec("numba") is None, reason="numba not installed (windshear[fast])"
)


@pytest.fixture
def kernel_lattices(make_wing_tail):
    return {
        "symmetric": build_lattice(make_wing_tail(n_chord=3, n_span=6)),
        "with fin": build_lattice(make_wing_tail(n_chord=2, n_span=4, fin=True)),
        "twin-jet": build_lattice(load_aircraft("twin-jet"), n_chord=4, n_span=10),
        "on its legs": build_lattice(wing_and_tail_on_its_legs(0.0)),
    }


KERNEL_NAMES = ("symmetric", "with fin", "twin-jet", "on its legs")


@needs_numba
def test_the_compiled_kernel_is_chosen_when_asked(kernel_lattices):
    lat = kernel_lattices["twin-jet"]
    assert use_compiled(lat, True) is not None
    assert use_compiled(lat, False) is None


@pytest.mark.parametrize("name", KERNEL_NAMES)
@pytest.mark.parametrize("symmetric", [True, False])
@pytest.mark.parametrize("mach", [0.0, 0.3])
@needs_numba
def test_influence_matrix_bit_for_bit(kernel_lattices, name, symmetric, mach):
    lat = kernel_lattices[name]
    normals = lat.normals
    if lat.n_controls:  # deflected normals: the mirror rows get their own normals
        normals = lat.deflected_normals(np.linspace(0.1, -0.05, lat.n_controls))
    kw = {"mach": mach, "symmetric": symmetric}
    A_np = influence_matrix(lat, normals, compiled=False, **kw)
    A_c = influence_matrix(lat, normals, compiled=True, **kw)
    assert np.all(np.isfinite(A_c))
    np.testing.assert_array_equal(A_c, A_np)  # bit for bit (see the module notes)
    # and against the single filaments: the same formulas in another order, round-off of
    # ~1e-15 of the largest entry; allow 1e-12 (as tests/aero/test_influence.py)
    ref = np.einsum("ijc,ic->ij", reference_velocity(lat, lat.control_points, mach=mach), normals)
    np.testing.assert_allclose(A_c, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))


@pytest.mark.parametrize("name", KERNEL_NAMES)
@pytest.mark.parametrize("symmetric", [True, False])
@needs_numba
def test_induced_velocities_bit_for_bit(kernel_lattices, name, symmetric):
    lat = kernel_lattices[name]
    g = np.random.default_rng(7).normal(size=(lat.n_panels, 5))
    kw = {"mach": 0.5, "symmetric": symmetric}
    v_np = induced_velocities(lat, g, compiled=False, **kw)
    v_c = induced_velocities(lat, g, compiled=True, **kw)
    np.testing.assert_array_equal(v_c, v_np)  # bit for bit
    ref = np.einsum(
        "ijc,jk->ikc", reference_velocity(lat, lat.bound_midpoints, mach=0.5, skip_own=True), g
    )
    # round-off of sums over n terms of size ~max|ref|: 1e-12 of the largest
    np.testing.assert_allclose(v_c, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
    rows = np.array([lat.n_panels - 1, 0, 2])
    kw = {"at": "control_points", "rows": rows}
    np.testing.assert_array_equal(
        induced_velocities(lat, g, compiled=True, **kw),
        induced_velocities(lat, g, compiled=False, **kw),
    )


@needs_numba
def test_linearised_lattice_bit_for_bit(monkeypatch):
    """The whole linearisation (every kernel pass, the factorisation, the right-hand sides)
    with the compiled kernel equals the numpy one bit for bit."""
    lat = build_lattice(load_aircraft("twin-jet"), n_chord=3, n_span=8)
    auto = aero.influence.use_compiled
    out = {}
    for compiled in (False, True):
        monkeypatch.setattr(
            aero.influence, "use_compiled", lambda la, c=None, k=compiled: auto(la, k)
        )
        out[compiled] = linearise(lat, mach=0.2, cache=False)
    for field in dataclasses.fields(out[True]):
        if field.name == "lattice":
            continue
        np.testing.assert_array_equal(
            getattr(out[True], field.name), getattr(out[False], field.name)
        )


def _blas_threads() -> list[int]:
    from threadpoolctl import threadpool_info

    return [d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"]


def test_kernel_passes_run_with_one_blas_thread():
    from threadpoolctl import threadpool_limits

    seen = []
    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        aero.influence._run(lambda *c: seen.append(_blas_threads()), [(1,), (2,), (3,)], 2)
        after = _blas_threads()
    assert seen == [[1] * len(before)] * 3  # in every chunk, on the pool's threads too
    assert after == before  # restored


def test_the_passes_give_the_same_bits_whatever_the_blas_threads(monkeypatch):
    """The kernel passes hold BLAS to one thread (aero.influence.one_blas_thread), so their
    matrix products are the same bits whatever BLAS thread count the process has (the
    number of cores of the machine, by default). With BLAS threads in the products they are
    not: OpenBLAS sums in another order (1e-13 relative at 1000 panels, measured), which
    this test also shows, within round-off."""
    import contextlib

    from threadpoolctl import threadpool_limits

    # 1000 panels: chunks large enough for OpenBLAS to thread its products
    lat = build_lattice(load_aircraft("twin-jet"), n_chord=10, n_span=25)
    g = np.random.default_rng(5).normal(size=(lat.n_panels, 30))
    v = {}
    for threads in (1, 2, 4):
        with threadpool_limits(limits=threads, user_api="blas"):
            v[threads] = induced_velocities(lat, g, compiled=False, workers=1)
    np.testing.assert_array_equal(v[2], v[1])
    np.testing.assert_array_equal(v[4], v[1])
    monkeypatch.setattr(aero.influence, "one_blas_thread", contextlib.nullcontext)
    with threadpool_limits(limits=2, user_api="blas"):
        threaded = induced_velocities(lat, g, compiled=False, workers=1)
    # sums of 1000 terms in another order: round-off, 1e-12 of the largest
    np.testing.assert_allclose(threaded, v[1], rtol=0, atol=1e-12 * np.max(np.abs(v[1])))
