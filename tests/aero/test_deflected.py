"""compute_coefficients at a deflected control state against full nonlinear solves there.

The configuration is that of a flaps-down landing: inboard and outboard trailing-edge
flaps, an aileron on the same strips as the outboard flap (two controls rotating one panel,
so the order of the rotations matters), an elevator and a rudder.
"""

from __future__ import annotations

import numpy as np
import pytest

from aero.coefficients import COLUMNS
from aero.errors import FlowConditionError
from aero.geometry import Aircraft, Control, Section, Surface
from aero.lattice import build_lattice
from aero.solver import N_FIT, compute_coefficients, solve

IDX = {name: k for k, name in enumerate(COLUMNS)}

#: A landing configuration: flaps 20 deg down, some aileron, elevator up, rudder.
DEFLECTIONS = {
    "flap_in": np.radians(20.0),
    "flap_out": np.radians(15.0),
    "aileron": np.radians(4.0),
    "elevator": np.radians(-6.0),
    "rudder": np.radians(3.0),
}


def landing_airplane(*, n_chord=3, n_span=10) -> Aircraft:
    flap_in = Control("flap_in", x_hinge=0.7)
    flap_out = Control("flap_out", x_hinge=0.7)
    aileron = Control("aileron", x_hinge=0.8, sign_duplicate=-1.0)
    wing = Surface(
        name="wing",
        sections=(
            Section([0.0, 0.0, 0.0], 1.4, incidence=0.02, naca="2412", controls=(flap_in,)),
            Section([0.6, 2.5, 0.2], 1.0, controls=(flap_in, flap_out, aileron)),
            Section([1.3, 5.0, 0.42], 0.5, controls=(flap_out, aileron)),
        ),
        n_chord=n_chord,
        n_span=n_span,
        y_duplicate=0.0,
    )
    tail = Surface(
        name="stabilizer",
        sections=(
            Section([4.0, 0.0, 0.6], 0.7, controls=(Control("elevator", x_hinge=0.7),)),
            Section([4.5, 1.8, 0.8], 0.35, controls=(Control("elevator", x_hinge=0.7),)),
        ),
        n_chord=n_chord,
        n_span=max(2, n_span // 2),
        y_duplicate=0.0,
    )
    fin = Surface(
        name="fin",
        sections=(
            Section([3.8, 0.0, 0.0], 1.0, controls=(Control("rudder", x_hinge=0.7),)),
            Section([4.6, 0.0, 1.5], 0.5, controls=(Control("rudder", x_hinge=0.7),)),
        ),
        n_chord=n_chord,
        n_span=max(2, n_span // 2),
    )
    return Aircraft(
        "landing", (wing, tail, fin), S_ref=9.0, c_ref=0.95, b_ref=10.0, r_ref=(0.3, 0.0, 0.0)
    )


@pytest.fixture(scope="module")
def landing():
    ac = landing_airplane()
    alpha, beta = 0.05, 0.03
    c = compute_coefficients(ac, alpha=alpha, beta=beta, deflections=DEFLECTIONS)
    return ac, build_lattice(ac), alpha, beta, c


# central differences with h = 1e-5 of smooth functions: truncation ~h^2 * C''' ~1e-9,
# round-off ~1e-16 / 1e-5 ~1e-11 (times the conditioning of A); tolerance 1e-7 absolute
H = 1e-5
TOL = dict(atol=1e-7)


def _central(lat, alpha0, beta0, /, **kw):
    """(C(+h) - C(-h)) / 2h of full solves at the deflected state, ``kw`` as (plus, minus)."""
    out = []
    for side in (0, 1):
        args = dict(alpha=alpha0, beta=beta0, deflections=dict(DEFLECTIONS))
        for key, value in kw.items():
            if key == "deflections":
                args["deflections"].update(value[side])
            else:
                args[key] = value[side]
        out.append(solve(lat, **args).coefficients)
    return (out[0] - out[1]) / (2 * H)


def test_every_shear_column_equals_central_differences_at_the_deflected_state(landing):
    ac, lat, alpha, beta, c = landing
    lengths = c.reference.row_lengths
    for name, k in IDX.items():
        G = np.zeros(9)
        G[k] = 1.0
        G = G.reshape(3, 3)
        fd = _central(lat, alpha, beta, G_b=(H * G, -H * G)) * 2 / lengths
        np.testing.assert_allclose(c.shear[:, k], fd, err_msg=name, **TOL)


def test_rates_alpha_beta_controls_and_totals_at_the_deflected_state(landing):
    ac, lat, alpha, beta, c = landing
    fd = _central(lat, alpha, beta, alpha=(alpha + H, alpha - H))
    np.testing.assert_allclose(c.alpha_beta[:, 0], fd, **TOL)
    fd = _central(lat, alpha, beta, beta=(beta + H, beta - H))
    np.testing.assert_allclose(c.alpha_beta[:, 1], fd, **TOL)
    for k, (name, ref_len) in enumerate((("p", ac.b_ref), ("q", ac.c_ref), ("r", ac.b_ref))):
        fd = _central(lat, alpha, beta, **{name: (H, -H)}) * 2 / ref_len
        np.testing.assert_allclose(c.rates[:, k], fd, err_msg=name, **TOL)
    for k, name in enumerate(c.control_names):
        d0 = DEFLECTIONS[name]
        fd = _central(lat, alpha, beta, deflections=({name: d0 + H}, {name: d0 - H}))
        np.testing.assert_allclose(c.controls[:, k], fd, err_msg=name, **TOL)
    # the totals are the nonlinear solution itself, solved once more: equal up to round-off
    # times the conditioning of A (~1e-13), allow 1e-10
    full = solve(lat, alpha=alpha, beta=beta, deflections=DEFLECTIONS)
    np.testing.assert_allclose(c.totals, full.coefficients, rtol=1e-10, atol=1e-14)
    # the deflections are recorded in control order
    np.testing.assert_array_equal(c.deflections, [DEFLECTIONS[n] for n in c.control_names])


def test_the_fit_is_that_of_central_differences_at_the_deflected_state(landing):
    ac, lat, alpha, beta, c = landing
    alphas = np.radians(np.linspace(0.0, 10.0, N_FIT))  # the default alpha_fit_deg
    lengths = c.reference.row_lengths
    for name in ("u_y", "w_x", "v_z"):
        G = np.zeros(9)
        G[IDX[name]] = 1.0
        G = G.reshape(3, 3)
        fd = np.array([_central(lat, a, beta, G_b=(H * G, -H * G)) * 2 / lengths for a in alphas])
        design = np.stack((alphas, np.ones_like(alphas)), axis=1)
        (slope, icpt), *_ = np.linalg.lstsq(design, fd, rcond=None)
        # a least-squares line through values each within 1e-7 (see TOL): the slope error is
        # at most ~1e-7 / (spread of alpha ~0.06 rad) ~2e-6; allow 1e-5 and 1e-6
        np.testing.assert_allclose(c.C[:, IDX[name]], slope, atol=1e-5, err_msg=name)
        np.testing.assert_allclose(c.D[:, IDX[name]], icpt, atol=1e-6, err_msg=name)


def test_flaps_change_the_shear_coefficients(landing):
    """The deflected state is really used: flaps down raise the lift and change C_l_w_y."""
    ac, lat, alpha, beta, c = landing
    clean = compute_coefficients(ac, alpha=alpha, beta=beta)
    assert c.totals[0] > clean.totals[0] + 0.3  # 20/15 deg of flap: Delta C_L of order 0.5
    assert abs(c.shear[3, IDX["w_y"]] - clean.shear[3, IDX["w_y"]]) > 1e-3


FIELDS = ("shear", "C", "D", "linearity", "rates", "alpha_beta", "controls", "totals")


def test_zero_deflection_is_the_undeflected_computation_bit_for_bit():
    ac = landing_airplane(n_chord=2, n_span=6)
    ref = compute_coefficients(ac, alpha=0.04, beta=0.02)
    zeros = {name: 0.0 for name in DEFLECTIONS}
    for defl in ({}, zeros, {"flap_in": -0.0}):
        got = compute_coefficients(ac, alpha=0.04, beta=0.02, deflections=defl)
        for field in FIELDS:
            np.testing.assert_array_equal(getattr(got, field), getattr(ref, field), field)
        np.testing.assert_array_equal(got.deflections, np.zeros(5))


def test_unknown_control_is_a_one_line_error():
    ac = landing_airplane(n_chord=2, n_span=4)
    with pytest.raises(FlowConditionError) as err:
        compute_coefficients(ac, alpha=0.0, deflections={"spoiler": 0.1})
    msg = str(err.value)
    assert "\n" not in msg and "'spoiler'" in msg and "flap_in" in msg
    with pytest.raises(FlowConditionError, match="deflection of elevator"):
        compute_coefficients(ac, alpha=0.0, deflections={"elevator": float("nan")})
    with pytest.raises(FlowConditionError, match="mapping"):
        compute_coefficients(ac, alpha=0.0, deflections=[0.1])
