"""Lattice layout against hand geometry: areas, spacing, normals, mirroring, controls."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aero.errors import GeometryError
from aero.geometry import Aircraft, Control, Section, Surface
from aero.lattice import build_lattice, naca4_camber_slope, spacing_fractions


def test_spacing_fractions_are_avl_distributions():
    n = 8
    f = np.linspace(0.0, 1.0, n + 1)
    # AVL's formulas written out again: fractions in [0, 1] from a few operations each,
    # so the two evaluations differ by a few ulp (1.1e-16 at 1): 1e-15 absolute
    np.testing.assert_allclose(spacing_fractions(n, 0.0), f, atol=1e-15)
    np.testing.assert_allclose(spacing_fractions(n, 1.0), 0.5 * (1 - np.cos(np.pi * f)), atol=1e-15)
    np.testing.assert_allclose(spacing_fractions(n, 2.0), 1 - np.cos(0.5 * np.pi * f), atol=1e-15)
    np.testing.assert_allclose(spacing_fractions(n, -2.0), np.sin(0.5 * np.pi * f), atol=1e-15)
    np.testing.assert_allclose(spacing_fractions(n, 3.0), f, atol=1e-15)
    half = 0.5 * f + 0.5 * 0.5 * (1 - np.cos(np.pi * f))
    np.testing.assert_allclose(spacing_fractions(n, 0.5), half, atol=1e-15)
    # sine bunches at the start, -sine at the end
    d = np.diff(spacing_fractions(n, 2.0))
    assert d[0] < d[-1]
    d = np.diff(spacing_fractions(n, -2.0))
    assert d[0] > d[-1]


def test_naca_mean_line_slope_matches_finite_difference_of_the_ordinate():
    m, p = 0.02, 0.4

    def z(x):  # NACA 2412 mean line ordinate, Abbott & von Doenhoff Sec. 6.4
        return np.where(
            x < p,
            m / p**2 * (2 * p * x - x * x),
            m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x * x),
        )

    x = np.array([0.05, 0.2, 0.39, 0.41, 0.7, 0.95])
    h = 1e-6
    # central difference of a quadratic: exact up to round-off ~1e-10
    np.testing.assert_allclose(
        naca4_camber_slope("2412", x), (z(x + h) - z(x - h)) / (2 * h), atol=1e-8
    )
    assert np.all(naca4_camber_slope("0012", x) == 0.0)
    assert np.all(naca4_camber_slope(None, x) == 0.0)


def test_panel_areas_sum_to_the_trapezoid_area(make_wing):
    ac = make_wing(8.0, 0.4, sweep_le=0.3, dihedral=0.1, n_chord=5, n_span=9)
    lat = build_lattice(ac)
    b, c_root = 8.0, 2.0 / 1.4
    # each half is a flat trapezoid of span (b/2)/cos(dihedral) (measured in its own plane)
    area = 2 * 0.5 * (c_root + 0.4 * c_root) * (0.5 * b) * np.hypot(1.0, np.tan(0.1))
    # exact for flat quadrilaterals (half the diagonals' cross product); summing 90 panel
    # areas accumulates ~90 ulp of round-off: 1e-13 relative
    np.testing.assert_allclose(lat.areas.sum(), area, rtol=1e-13)
    assert lat.n_panels == 2 * 5 * 9
    assert lat.n_strips == 18
    # the 18 widths add up to the two leading-edge lines' y-z length: round-off only
    np.testing.assert_allclose(
        lat.strip_widths.sum(), 2 * 0.5 * b * np.hypot(1.0, np.tan(0.1)), rtol=1e-14
    )


def test_body_axes_and_reference_point(make_wing):
    r_ref = (0.25, 0.0, 0.1)
    lat = build_lattice(make_wing(6.0, 1.0, n_chord=1, n_span=1, r_ref=r_ref))
    # single panel per half, chord 1 at x_g = 0..1, z_g = 0: quarter chord x_g = 0.25
    # (all values here are sums of exactly representable numbers: 1e-15 is round-off)
    # body x = -(x_g - 0.25) = 0, body z = -(0 - 0.1) = +0.1
    np.testing.assert_allclose(lat.bound_a[:, [0, 2]], [[0.0, 0.1]] * 2, atol=1e-15)
    np.testing.assert_allclose(lat.control_points[:, 0], [-0.5, -0.5], atol=1e-15)
    # bound segments run along +y on both halves (the mirrored one reversed)
    vec = lat.bound_vectors
    np.testing.assert_allclose(vec, [[0.0, 3.0, 0.0], [0.0, 3.0, 0.0]], atol=1e-15)
    # flat wing normals point up: body -z
    np.testing.assert_allclose(lat.normals, [[0.0, 0.0, -1.0]] * 2, atol=1e-15)


def test_incidence_and_dihedral_tilt_the_normals(make_wing):
    ac = make_wing(6.0, 1.0, n_chord=2, n_span=3, dihedral=0.2)
    inc = 0.05
    surf = ac.surfaces[0]
    secs = tuple(dataclasses.replace(s, incidence=inc) for s in surf.sections)
    ac = dataclasses.replace(ac, surfaces=(dataclasses.replace(surf, sections=secs),))
    lat = build_lattice(ac)
    right = lat.control_points[:, 1] > 0
    # right half: flat normal (0, -sin G, -cos G) in body axes; leading edge up by inc
    # leans it back (the chord turns about the span axis): n = cos(inc) n0 - sin(inc) x_b,
    # so that n . (-U x_b) = U sin(inc), the same normal wash as an angle of attack inc
    g = 0.2
    n0 = np.array([0.0, -np.sin(g), -np.cos(g)])
    expected = np.cos(inc) * n0 - np.sin(inc) * np.array([1.0, 0.0, 0.0])
    # two rotations of a unit vector (cos/sin of 0.2 and 0.05): a few ulp, 1e-14 absolute
    np.testing.assert_allclose(lat.normals[right], np.tile(expected, (right.sum(), 1)), atol=1e-14)
    mirrored = expected * [1.0, -1.0, 1.0]
    np.testing.assert_allclose(
        lat.normals[~right], np.tile(mirrored, ((~right).sum(), 1)), atol=1e-14
    )
    # unit length to round-off of the norm (one ulp of 1 = 2.2e-16)
    np.testing.assert_allclose(np.linalg.norm(lat.normals, axis=1), 1.0, rtol=1e-15)


def test_vertical_fin_normal_is_lateral():
    fin = Surface(
        name="fin",
        sections=(Section([0.0, 0.0, 0.0], 1.0), Section([0.5, 0.0, 2.0], 0.6)),
        n_chord=3,
        n_span=4,
    )
    lat = build_lattice(Aircraft("fin", (fin,), S_ref=1.6, c_ref=0.8, b_ref=2.0))
    # chord (geometry +x) cross span (geometry +z) = geometry -y = body -y; the span vector
    # (0.5, 0, 2) has its x dropped, so the cross product is exact up to normalising: 1e-15
    np.testing.assert_allclose(lat.normals, np.tile([0.0, -1.0, 0.0], (12, 1)), atol=1e-15)
    assert np.all(lat.control_points[:, 2] < 0.0)  # above the wing plane: body z < 0


def test_aileron_panels_hinges_and_mirror_signs(make_wing):
    lat = build_lattice(make_wing(8.0, 1.0, n_chord=4, n_span=10, aileron=True, s_space=0.0))
    assert lat.control_names == ("aileron",)
    gain = lat.control_gains[0]
    y = lat.control_points[:, 1]
    # cosine chordwise: cp fractions of 4 panels; hinge at 0.75 -> aft panel(s) only
    f = spacing_fractions(4, 1.0)
    x_cp = f[:-1] + 0.75 * np.diff(f)
    n_aft = int(np.sum(x_cp > 0.75))
    on = gain != 0.0
    assert np.all(np.abs(y[on]) > 0.6 * 4.0 - 1e-12)
    # 10 strips per half laid equally over the half span: 4 strips outboard of 60 % each side
    assert on.sum() == 2 * 4 * n_aft
    assert np.all(gain[on & (y > 0)] == 1.0) and np.all(gain[on & (y < 0)] == -1.0)
    # hinge along the hinge line: body +y on the right; -M h = +y on the mirror as well
    # (rectangular wing: the hinge line is exactly along y, normalising leaves ~1 ulp)
    np.testing.assert_allclose(
        lat.control_hinges[0][on], np.tile([0.0, 1.0, 0.0], (on.sum(), 1)), rtol=0, atol=1e-15
    )
    # hinge +y rotates the up normal (-z) aft-up: dn = h x n = y x (-z) = -x (trailing edge
    # down on the right); the mirror (gain -1) gets +x (trailing edge up)
    # (a cross product of unit axis vectors: exact up to the hinge's ~1 ulp)
    dn = lat.normal_derivatives[0]
    right, left = on & (y > 0), on & (y < 0)
    np.testing.assert_allclose(dn[right], np.tile([-1.0, 0, 0], (right.sum(), 1)), atol=1e-15)
    np.testing.assert_allclose(dn[left], np.tile([1.0, 0, 0], (left.sum(), 1)), atol=1e-15)
    # exact rotation: normals stay unit and turn by the deflection angle
    n1 = lat.deflected_normals([0.3])
    cosang = np.sum(n1 * lat.normals, axis=1)
    # Rodrigues' formula: a handful of products of unit vectors, round-off ~1e-16; the
    # panels off the flap are not touched at all
    np.testing.assert_allclose(cosang[on], np.cos(0.3), rtol=1e-14)
    np.testing.assert_allclose(cosang[~on], 1.0, rtol=1e-15)


def test_surface_n_span_snaps_nodes_to_interior_sections(make_wing):
    ac = make_wing(10.0, 0.5, aileron=True, n_span=7, s_space=1.0)
    lat = build_lattice(ac)
    assert lat.n_strips == 14
    edges = np.unique(np.round(np.concatenate((lat.bound_a[:, 1], lat.bound_b[:, 1])), 12))
    assert np.any(np.isclose(edges, 0.6 * 5.0, atol=1e-12))  # the aileron section at 60 %
    lat2 = build_lattice(ac, n_span=3, n_chord=2, spacing="equal")
    assert lat2.n_panels == 2 * 3 * 2
    with pytest.raises(GeometryError, match="n_span"):
        build_lattice(ac, n_span=1)


def test_bad_overrides_name_the_parameter(make_wing):
    ac = make_wing()
    with pytest.raises(GeometryError, match="spacing"):
        build_lattice(ac, spacing="random")
    with pytest.raises(GeometryError, match="n_chord"):
        build_lattice(ac, n_chord=0)


def test_lattice_is_frozen_and_read_only(make_wing):
    lat = build_lattice(make_wing(n_span=2, n_chord=1))
    with pytest.raises(dataclasses.FrozenInstanceError):
        lat.core = 1.0
    with pytest.raises(ValueError):
        lat.normals[0, 0] = 1.0


def test_control_declared_on_non_consecutive_sections_spans_both_intervals():
    ctl = (Control("flap"),)
    surf = Surface(
        name="w",
        sections=(
            Section([0, 0, 0], 1.0, controls=ctl),
            Section([0, 1, 0], 1.0),
            Section([0, 2, 0], 1.0, controls=ctl),
        ),
        n_chord=2,
        n_span=4,
        s_space=0.0,
    )
    lat = build_lattice(Aircraft("w", (surf,), S_ref=2.0, c_ref=1.0, b_ref=2.0))
    on = lat.control_gains[0] != 0
    # aft panel (cp at 0.5 + 0.375 = 0.875 chord for cosine 2 panels) of every strip
    assert on.sum() == 4


def test_surface_in_its_own_mirror_plane_is_refused():
    fin = Surface(
        name="fin",
        sections=(Section([0.0, 0.0, 0.0], 1.0), Section([0.5, 0.0, 2.0], 0.6)),
        n_chord=2,
        n_span=2,
        y_duplicate=0.0,
    )
    with pytest.raises(GeometryError, match="YDUPLICATE"):
        build_lattice(Aircraft("fin", (fin,), S_ref=1.6, c_ref=0.8, b_ref=2.0))


def test_strip_geometry_against_hand_values(make_wing):
    # swept, tapered wing with dihedral and an offset r_ref; two equal strips per half, so
    # the strip midpoints sit at t = 1/4 and 3/4 of the straight leading-edge line
    b, taper, sweep, gam = 8.0, 0.4, 0.3, 0.1
    r_ref = np.array([0.3, 0.0, 0.1])
    ac = make_wing(b, taper, sweep_le=sweep, dihedral=gam, n_chord=5, n_span=2, s_space=0.0)
    lat = build_lattice(dataclasses.replace(ac, r_ref=r_ref))
    c_root = 2.0 / (1.0 + taper)
    tip_le = np.array([0.5 * b * np.tan(sweep), 0.5 * b, 0.5 * b * np.tan(gam)])
    t = np.array([0.25, 0.75])
    chord = c_root * (1.0 + t * (taper - 1.0))
    # quarter-chord point at mid-strip, geometry axes (x aft, z up), then body axes
    c4_g = t[:, None] * tip_le + np.outer(0.25 * chord, [1.0, 0.0, 0.0])
    right_b = (c4_g - r_ref) * [-1.0, 1.0, -1.0]
    left_b = right_b * [1.0, -1.0, 1.0]
    expected = np.concatenate((left_b[::-1], right_b))  # sorted by y
    order = np.argsort(lat.strip_centres[:, 1])
    # a few products of exact inputs: round-off only
    np.testing.assert_allclose(lat.strip_centres[order], expected, rtol=0, atol=1e-14)
    np.testing.assert_allclose(
        lat.strip_chords[order], np.concatenate((chord[::-1], chord)), rtol=1e-14
    )
    # width measured in the dihedral plane: half the leading-edge line's y-z length
    width = 0.5 * np.hypot(0.5 * b, 0.5 * b * np.tan(gam))
    np.testing.assert_allclose(lat.strip_widths, width, rtol=1e-14)  # round-off only
    right = lat.strip_centres[:, 1] > 0.0
    sg, cg = np.sin(gam), np.cos(gam)
    # flat-strip normal: up (body -z) tilted inboard by the dihedral; span axis from the
    # first to the second strip edge (outboard on the right, inboard on the mirror image)
    np.testing.assert_allclose(lat.strip_normals[right], [[0.0, -sg, -cg]] * 2, atol=1e-15)
    np.testing.assert_allclose(lat.strip_normals[~right], [[0.0, sg, -cg]] * 2, atol=1e-15)
    np.testing.assert_allclose(lat.strip_span_axes[right], [[0.0, cg, -sg]] * 2, atol=1e-15)
    np.testing.assert_allclose(lat.strip_span_axes[~right], [[0.0, cg, sg]] * 2, atol=1e-15)
    # one chordwise panel: the bound-vortex midpoint is the strip's quarter-chord point
    one = build_lattice(dataclasses.replace(ac, r_ref=r_ref), n_chord=1)
    np.testing.assert_allclose(
        one.bound_midpoints, one.strip_centres[one.strip_index], rtol=0, atol=1e-14
    )


@pytest.mark.parametrize("naca", ["2412", "4412"])
def test_cambered_normals_are_perpendicular_to_the_mean_line(naca):
    # flat, untwisted, rectangular half wing along +y (mirrored): at each control point the
    # normal must be perpendicular to the mean line's tangent (1, 0, dz/dx) (geometry axes)
    # and point up. The slope comes from a central difference of the ordinate (Abbott &
    # von Doenhoff Sec. 6.4), not from naca4_camber_slope.
    m, p = int(naca[0]) / 100, int(naca[1]) / 10

    def z(x):
        return np.where(
            x < p,
            m / p**2 * (2 * p * x - x * x),
            m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x * x),
        )

    chord = 1.5
    wing = Surface(
        name="w",
        sections=(Section([0, 0, 0], chord, naca=naca), Section([0, 3, 0], chord, naca=naca)),
        n_chord=6,
        n_span=2,
        c_space=1.0,
        y_duplicate=0.0,
    )
    lat = build_lattice(Aircraft("w", (wing,), S_ref=9.0, c_ref=chord, b_ref=6.0))
    x = -lat.control_points[:, 0] / chord  # chord fraction (r_ref at the leading edge)
    h = 1e-6
    slope = (z(x + h) - z(x - h)) / (2 * h)  # exact for a quadratic up to round-off ~1e-10
    tangent_b = np.column_stack((-np.ones_like(x), np.zeros_like(x), -slope))  # body axes
    # 1e-9: round-off of the central difference (1e-16 / 1e-6) times the slope scale
    np.testing.assert_allclose(np.sum(lat.normals * tangent_b, axis=1), 0.0, atol=1e-9)
    # up: body -z; |slope| <= 2 m / p = 0.2 keeps n_z below -cos(atan 0.2) = -0.981
    assert np.all(lat.normals[:, 2] < -0.98)
    assert np.all(np.abs(lat.normals[:, 1]) < 1e-15)  # flat wing: no lateral tilt
    assert np.ptp(slope) > 0.1  # the camber is really there (front up, back down)


def test_hinge_chord_fraction_varying_along_the_span():
    """A flap hinged at 50 % chord at the root and 90 % at the tip of a rectangular wing
    (chord 1 m, half span 4 m, 10 equal strips, 10 equal chordwise panels): by hand, the
    strip centred at y has its hinge at 0.5 + 0.4 y / 4 of the chord, the panels whose
    3/4-chord point lies aft of it are on the flap, and the hinge axis runs from
    (0.5, 0, 0) to (0.9, 4, 0) in geometry axes (x aft), i.e. from root to tip."""
    root, tip = Control("flap", x_hinge=0.5), Control("flap", x_hinge=0.9)
    wing = Surface(
        name="wing",
        sections=(
            Section([0, 0, 0], 1.0, controls=(root,)),
            Section([0, 4, 0], 1.0, controls=(tip,)),
        ),
        n_chord=10,
        c_space=0.0,
        n_span=10,
        s_space=0.0,
    )
    lat = build_lattice(Aircraft("w", (wing,), S_ref=4.0, c_ref=1.0, b_ref=4.0))
    on = lat.control_gains[0] != 0.0
    x_cp = (np.arange(10) + 0.75) / 10  # chord fractions of the control points
    for strip in range(10):
        y_mid = 0.4 * (strip + 0.5)
        x_h = 0.5 + 0.4 * y_mid / 4.0
        rows = np.nonzero(lat.strip_index == strip)[0]
        np.testing.assert_array_equal(on[rows], x_cp > x_h, err_msg=f"strip {strip}")
    # the 10 strips go from 5 flap panels at the root (hinge 0.52) to 1 at the tip (0.88)
    assert on[lat.strip_index == 0].sum() == 5 and on[lat.strip_index == 9].sum() == 1
    # body axes: geometry x aft -> body x forward, so the axis (0.4, 4, 0) becomes
    # (-0.4, 4, 0)/|.|; a normalised hand vector, round-off ~1e-16
    h = np.array([-0.4, 4.0, 0.0]) / np.hypot(0.4, 4.0)
    np.testing.assert_allclose(lat.control_hinges[0][on], np.tile(h, (on.sum(), 1)), atol=1e-15)
