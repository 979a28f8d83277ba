"""The per-step shortcuts of the JSBSim flight equal the numpy paths they replace.

A flight's histories must not depend on how a step is computed: the shear loads screened
in plain floats (studies.jsbsim.flight._ShearLoads) against ``AeroCoefficients.increments``
through ``_shear_loads``, and the direction cosines of one attitude in plain floats
against :func:`studies.encounter.earth_to_body`, bit for bit; past the limits, the same
error. The recorder's columns are checked against the values put in.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from aero.coefficients import AeroCoefficients, Reference
from aero.errors import FlowConditionError
from studies.encounter import earth_to_body
from studies.jsbsim import flight
from studies.jsbsim.flight import JSBSimTrim, _earth_to_body, _Recorder, _shear_loads, _ShearLoads


def _random_coefficients(rng) -> AeroCoefficients:
    """Coefficients with random slopes and intercepts of a twin-jet's size (the equality
    holds whatever their values; random ones leave no structure to hide behind)."""
    z = np.zeros((6, 9))
    return AeroCoefficients(
        alpha=0.05,
        beta=0.0,
        mach=0.0,
        reference=Reference(S=105.0, b=28.4, c=3.9),
        shear=z,
        C=rng.normal(size=(6, 9)),
        D=rng.normal(size=(6, 9)),
        linearity=z,
        rates=np.zeros((6, 3)),
        alpha_beta=np.zeros((6, 2)),
        controls=np.zeros((6, 0)),
        control_names=(),
        totals=np.zeros(6),
        n_panels=1,
    )


def _outcome(evaluate, *args):
    """(force, moment) as float64 arrays, or the error's type and message."""
    try:
        force, moment = evaluate(*args)
    except FlowConditionError as exc:
        return type(exc), str(exc)
    return np.asarray(force, dtype=np.float64), np.asarray(moment, dtype=np.float64)


def _assert_same(reference, fast):
    if isinstance(reference[0], type):
        assert fast == reference
    else:
        # exact: the same operations on the same float64 values (no tolerance)
        assert isinstance(fast[0], np.ndarray)
        np.testing.assert_array_equal(fast[0], reference[0], strict=True)
        np.testing.assert_array_equal(fast[1], reference[1], strict=True)


def test_screened_loads_equal_the_increments_bit_for_bit_and_refuse_alike():
    rng = np.random.default_rng(20261216)
    co = _random_coefficients(rng)
    fast = _ShearLoads(co)
    semispan = 0.5 * co.reference.b
    taken = past = 0
    for _ in range(4000):
        V = rng.uniform(30.0, 120.0)
        # gradients up to 1.3 times the limit |G| (b/2)/V = 1 in the Frobenius norm: the
        # fast path, the full call where the bound passes 1 but |G|_2 does not, and refusals
        G = rng.normal(size=(3, 3))
        G *= rng.uniform(0.0, 1.3) * V / semispan / np.linalg.norm(G)
        alpha = rng.uniform(-0.3, 0.5) if rng.random() < 0.9 else rng.uniform(-1.58, 1.58)
        args = (G, V, alpha, rng.uniform(-0.2, 0.2), rng.uniform(0.0, 200.0))
        reference = _outcome(lambda *a: _shear_loads(co, *a), *args)
        _assert_same(reference, _outcome(fast, *args))
        taken += fast.plainly_inside(G, V, alpha)
        past += isinstance(reference[0], type)
    # the draw exercises both paths: about 3/4 of the cases inside the screen, the rest
    # past the bound or past 90 deg, and some refused
    assert 2000 < taken < 3900 and past > 100


def test_screened_loads_equal_on_the_lattice_coefficients():
    co = flight.default_coefficients()
    fast = _ShearLoads(co)
    rng = np.random.default_rng(7)
    for _ in range(500):
        G = rng.normal(scale=0.05, size=(3, 3))  # 1/s: a strong microburst's gradients
        args = (G, rng.uniform(60.0, 80.0), rng.uniform(-0.1, 0.25), rng.uniform(-0.1, 0.1), 15.0)
        assert fast.plainly_inside(*args[:3])
        _assert_same(_outcome(lambda *a: _shear_loads(co, *a), *args), _outcome(fast, *args))


@pytest.mark.parametrize(
    "G_scale, V, alpha",
    [
        (math.nan, 70.0, 0.05),
        (math.inf, 70.0, 0.05),
        (1e300, 70.0, 0.05),  # finite, but its squares overflow
        (0.01, math.nan, 0.05),
        (0.01, math.inf, 0.05),
        (0.01, 0.0, 0.05),
        (0.01, -70.0, 0.05),
        (0.01, 70.0, math.nan),
        (0.01, 70.0, math.inf),
        (0.01, 70.0, math.radians(90.0) + 1e-9),
        (0.01, 70.0, -math.radians(90.0) - 1e-9),
        (10.0, 70.0, 0.05),  # |G| (b/2) / V about 4: past the limit
    ],
)
def test_bad_input_raises_what_the_increments_raise(G_scale, V, alpha):
    co = _random_coefficients(np.random.default_rng(3))
    G = np.full((3, 3), G_scale)
    args = (G, V, alpha, 0.0, 15.0)
    # the increments' own Frobenius bound overflows (a RuntimeWarning) at 1e300 before its
    # SVD refuses: silenced for both, which take the same full call
    with np.errstate(over="ignore"):
        reference = _outcome(lambda *a: _shear_loads(co, *a), *args)
        fast = _outcome(_ShearLoads(co), *args)
    assert reference[0] is FlowConditionError  # the input is one the model refuses
    assert not _ShearLoads(co).plainly_inside(G, V, alpha)
    assert fast == reference


def test_screen_hands_the_edge_of_the_limits_to_the_full_call():
    # At alpha = 90 deg exactly and at |G|_F (b/2)/V = 1 exactly (a rank-one G: |G|_2 =
    # |G|_F) the model still accepts; the screen leaves these to the full call.
    co = _random_coefficients(np.random.default_rng(5))
    fast = _ShearLoads(co)
    V, semispan = 70.0, 0.5 * co.reference.b
    G = np.zeros((3, 3))
    G[2, 0] = V / semispan
    for args in ((G, V, 0.05), (0.01 * G, V, math.radians(90.0))):
        assert not fast.plainly_inside(*args)
        full = (*args, 0.01, 15.0)
        _assert_same(_outcome(lambda *a: _shear_loads(co, *a), *full), _outcome(fast, *full))


def test_direction_cosines_of_one_attitude_equal_the_array_function():
    rng = np.random.default_rng(11)
    angles = rng.uniform(-4.0, 4.0, size=(5000, 3))  # rad: past +-pi as well
    batch = earth_to_body(angles[:, 0], angles[:, 1], angles[:, 2])
    one = np.array([_earth_to_body(*a) for a in angles.tolist()])
    # exact: the same products in the same order; math.cos/sin are numpy's on this
    # platform's float64 (a library whose cos differs would show here first)
    np.testing.assert_array_equal(one, batch, strict=True)


def test_recorder_puts_each_value_in_its_history():
    rec = _Recorder(3)
    values = dict(
        t=[1.0],
        pos=[2.0, 3.0, 4.0],
        vel=[5.0, 6.0, 7.0],
        wind=[8.0, 9.0, 10.0],
        G_b=list(np.arange(11.0, 20.0)),
        air=(20.0, 21.0, 22.0, 23.0),
        euler=(24.0, 25.0, 26.0),
        rates=[27.0, 28.0, 29.0],
        controls=[30.0, 31.0, 32.0, 33.0],
        dev=(34.0, 35.0),
        loads=[36.0, 37.0, 38.0, 39.0, 40.0, 41.0],
        reported=[42.0, 43.0, 44.0, 45.0, 46.0, 47.0],
        arm=[48.0, 49.0, 50.0],
    )
    rec.add(0, **{k: v if k != "t" else v[0] for k, v in values.items()})
    rec.add(1, **{k: [2 * x for x in v] if k != "t" else 2 * v[0] for k, v in values.items()})
    trim = JSBSimTrim(70.0, 0.05, 0.0, 0.0, -0.05, 0.5, 0.0, 0.0, np.zeros(3))
    run = rec.result(gradient_terms=True, rate_hz=120.0, trim=trim)
    assert run.time.tolist() == [1.0, 2.0]  # the third row was never recorded
    expected = {
        "position_e": [2.0, 3.0, 4.0],
        "velocity_e": [5.0, 6.0, 7.0],
        "wind_e": [8.0, 9.0, 10.0],
        "gradient_b": [[11.0, 12.0, 13.0], [14.0, 15.0, 16.0], [17.0, 18.0, 19.0]],
        "airspeed": 20.0,
        "alpha": 21.0,
        "beta": 22.0,
        "dynamic_pressure": 23.0,
        "phi": 24.0,
        "theta": 25.0,
        "psi": 26.0,
        "rates_b": [27.0, 28.0, 29.0],
        "controls": [30.0, 31.0, 32.0, 33.0],
        "glide_path_deviation": 34.0,
        "lateral_deviation": 35.0,
        "shear_force_b": [36.0, 37.0, 38.0],
        "shear_moment_b": [39.0, 40.0, 41.0],
        "external_force_b": [42.0, 43.0, 44.0],
        "external_moment_b": [45.0, 46.0, 47.0],
        "arm_b": [48.0, 49.0, 50.0],
    }
    for name, first in expected.items():
        got = getattr(run, name)
        np.testing.assert_array_equal(got[0], first, err_msg=name)
        np.testing.assert_array_equal(got[1], 2 * np.asarray(first), err_msg=name)
