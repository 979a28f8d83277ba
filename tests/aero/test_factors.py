"""The mirror split of the lattice equations (aero.factors) against the whole solve.

The split solves the same equations as the whole LU, in another order of operations, so the
two agree to round-off, not bit for bit. Tolerance 1e-12 relative, per column: both are
backward-stable LU solves of equations whose condition number is small (2-norm 14 for the
wing-tail's 72 panels here), so they differ by a few eps times it; the largest difference
seen is 3e-15 here and 8.5e-14 on the twin-jet at 2000 panels. 1e-12 leaves a margin of
300 and still fails at the first wrong sign or index of a half (a wrong split is wrong at
order one: swapping x_s - x_a for x_s + x_a fails five of these tests).
"""

from __future__ import annotations

import numpy as np
import pytest

import aero.influence
from aero.aircraft import load_aircraft
from aero.factors import factor_lattice
from aero.influence import influence_matrix, mirror_influence
from aero.lattice import build_lattice
from aero.solver import _linearise_steps, _Progress, estimate_cost

RTOL = 1e-12  # per column, relative to its largest entry (module docstring)


def _close(x, y):
    """Largest per-column difference relative to the column's largest entry."""
    x = np.asarray(x).reshape(x.shape[0], -1)
    y = np.asarray(y).reshape(y.shape[0], -1)
    scale = np.max(np.abs(y), axis=0)
    assert np.all(scale > 0)
    return float(np.max(np.max(np.abs(x - y), axis=0) / scale))


@pytest.fixture
def lattice(make_wing_tail):
    return build_lattice(make_wing_tail(n_chord=3, n_span=8))


def _rhs(lattice, kind: str, seed=0):
    rng = np.random.default_rng(seed)
    mi = lattice.mirror_index
    b = rng.standard_normal((lattice.n_panels, 4))
    if kind == "symmetric":
        b[mi > np.arange(lattice.n_panels)] = b[mi[mi > np.arange(lattice.n_panels)]]
    elif kind == "antisymmetric":
        b[mi > np.arange(lattice.n_panels)] = -b[mi[mi > np.arange(lattice.n_panels)]]
    return b


@pytest.mark.parametrize("kind", ["symmetric", "antisymmetric", "any"])
def test_the_split_solve_equals_the_whole_solve(lattice, kind):
    normals = lattice.deflected_normals(np.zeros(lattice.n_controls))
    split = factor_lattice(lattice, normals, mach=0.3)
    whole = factor_lattice(lattice, normals, mach=0.3, split=False)
    assert split.split and not whole.split
    b = _rhs(lattice, kind)
    x = split.solve(b)
    assert _close(x, whole.solve(b)) < RTOL
    # and it solves the equations themselves (A from influence_matrix, not from the halves)
    A = influence_matrix(lattice, normals, mach=0.3)
    assert _close(A @ x, b) < RTOL


def test_a_symmetric_right_hand_side_gives_an_exactly_symmetric_solution(lattice):
    normals = lattice.deflected_normals(np.zeros(lattice.n_controls))
    x = factor_lattice(lattice, normals).solve(_rhs(lattice, "symmetric"))
    mi = lattice.mirror_index
    np.testing.assert_array_equal(x[mi], x)  # exact: the antisymmetric half solves b_a = 0
    y = factor_lattice(lattice, normals).solve(_rhs(lattice, "antisymmetric"))
    np.testing.assert_array_equal(y[mi], -y)


def test_the_halves_are_the_blocks_of_the_whole_matrix(lattice):
    normals = lattice.deflected_normals(np.zeros(lattice.n_controls))
    primary, A_s, A_a = mirror_influence(lattice, normals)
    A = influence_matrix(lattice, normals)
    mirror = lattice.mirror_index[primary]
    B, C = A[np.ix_(primary, primary)], A[np.ix_(primary, mirror)]
    # A[P', P'] = A[P, P] and A[P', P] = A[P, P'] bit for bit: influence_matrix fills the
    # mirror rows from the same kernel values
    np.testing.assert_array_equal(A[np.ix_(mirror, mirror)], B)
    np.testing.assert_array_equal(A[np.ix_(mirror, primary)], C)
    np.testing.assert_array_equal(A_s, B + C)
    np.testing.assert_array_equal(A_a, B - C)


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("blocks", [1, 2])
def test_the_halves_are_written_without_the_rows_of_a(lattice, monkeypatch, blocks, compiled):
    """Each chunk's primary and mirror columns are added and subtracted as they come (no
    (n/2, n) array of the rows A[P, :]: half the memory and its traffic), by the numpy and
    by the compiled kernel: the same bits as gathering B and C from those rows afterwards
    (what both kernels did before). With one source block (the wing-tail: one chord count)
    and two (the twin-jet's default mesh: wing and stabilizer with different chord counts,
    so each block's columns land at its own offset of the halves)."""
    if compiled:
        pytest.importorskip("numba")
    if blocks == 2:
        lattice = build_lattice(load_aircraft("twin-jet"))
    assert len(lattice.strip_layout.blocks) == blocks
    normals = lattice.deflected_normals(np.zeros(lattice.n_controls))

    def no_rows(*args):
        raise AssertionError("the rows A[P, :] were computed")

    with monkeypatch.context() as m:
        m.setattr(aero.influence, "_primary_rows", no_rows)
        chunked = mirror_influence(lattice, normals, compiled=compiled, max_bytes=4000)
    monkeypatch.setattr(aero.influence, "_chunk_halves", lambda *args: None)
    gathered = mirror_influence(lattice, normals, compiled=compiled)
    for a, b in zip(chunked, gathered, strict=True):
        np.testing.assert_array_equal(a, b)
    if compiled:  # and the compiled kernel's halves are the numpy kernel's
        for a, b in zip(chunked, mirror_influence(lattice, normals, compiled=False), strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("compiled", [False, True])
def test_every_unit_solution_of_the_linearisation_equals_the_whole_solve(lattice, compiled):
    """All 15 onset columns (3 uniform, 3 rates, 9 gradients), the control columns of the
    aileron (SgnDup -1) and the elevator (SgnDup +1), and the midpoint velocities."""
    if compiled:
        pytest.importorskip("numba")
    assert lattice.control_names == ("aileron", "elevator")
    zero = np.zeros(lattice.n_controls)

    def lin(split):
        bar = _Progress(estimate_cost(lattice), False)
        return _linearise_steps(lattice, 0.2, zero, None, bar, split=split)

    a, b = lin(True), lin(False)
    assert a.gamma.shape == (lattice.n_panels, 15)
    for field in ("gamma", "gamma_ctl", "v_mid", "v_mid_ctl"):
        assert _close(getattr(a, field), getattr(b, field)) < RTOL, field


def test_a_configuration_without_a_mirror_plane_is_solved_whole(make_wing_tail):
    lattice = build_lattice(make_wing_tail(n_chord=2, n_span=4, fin=True))
    assert lattice.mirror_plane is None
    normals = lattice.deflected_normals(np.zeros(lattice.n_controls))
    assert mirror_influence(lattice, normals) is None
    assert not factor_lattice(lattice, normals).split


def test_asymmetric_normals_are_solved_whole(lattice):
    """A deflected aileron (SgnDup -1) breaks the mirror symmetry of the normals."""
    defl = np.zeros(lattice.n_controls)
    defl[lattice.control_names.index("aileron")] = 0.1
    normals = lattice.deflected_normals(defl)
    assert mirror_influence(lattice, normals) is None
    lu = factor_lattice(lattice, normals)
    assert not lu.split
    b = _rhs(lattice, "any")
    A = influence_matrix(lattice, normals)
    assert _close(A @ lu.solve(b), b) < RTOL
    # a deflected elevator (SgnDup +1) keeps it
    defl[:] = 0.0
    defl[lattice.control_names.index("elevator")] = 0.1
    assert factor_lattice(lattice, lattice.deflected_normals(defl)).split
