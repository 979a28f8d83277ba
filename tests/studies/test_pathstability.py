"""Stability along the flown path, checked against paired nonlinear flights.

The oracle is outside the linear analysis: the six-degree-of-freedom equations flown open
loop through the exact wind field, with and without a small perturbation of each lateral
state. The tests show that the LTV's decay rates agree with those flights, that the
disagreement left is the nonlinearity of the finite perturbation (it halves with the
perturbation), and that the check can fail (the nine-state linearisation with the wind
held at the nominal c.g. misses the spiral, which the position columns carry).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from lateral.ltv import SUBSPACES, lateral_transition, step_maps, time_varying_stability
from studies.cli import main
from studies.pathstability.jacobians import jacobians_along
from studies.pathstability.paired import paired_flights, perturbation_sizes
from studies.pathstability.study import AGREEMENT_TOLERANCE, flight_inputs, run_path_stability

pytestmark = pytest.mark.slow

#: The vicroy encounter up to the far side of the core (the strong gradients are met from
#: about 20 s to 56 s), windows every 4 s.
DURATION, STEP = 56.0, 4.0


@pytest.fixture(scope="module")
def study():
    return run_path_stability(preset="vicroy", duration=DURATION, step=STEP)


@pytest.fixture(scope="module")
def jacobians(study):
    ap, fl = study.approach, study.flight
    body = ap.body_for("full")
    U = flight_inputs(ap, fl)
    A = jacobians_along(body, fl.state, U, field=ap.wind, times=fl.time + ap.time_offset)
    return body, U, A


def test_ltv_agrees_with_the_paired_nonlinear_flights(study):
    """Every subspace within AGREEMENT_TOLERANCE (its comment gives the reason) at every
    window start, including those in the strongest gradients; the responses themselves
    agree to 5 % of their size (the O(epsilon) nonlinearity of a 0.5-deg perturbation)."""
    a = study.analysis
    assert a.n_windows == 12 and study.failure is None
    assert np.all(np.isfinite(study.nonlinear_decay))
    assert np.all(study.agreement <= AGREEMENT_TOLERANCE), study.agreement
    assert np.all(study.response_error < 0.05)
    # the gradient terms do change the decay here: the check is not of two equal numbers
    assert np.abs(a.ltv_change[:, 0]).max() > 5 * AGREEMENT_TOLERANCE
    # the re-flown open-loop nominal stays on the closed-loop flight (inputs interpolated)
    assert np.all(study.nominal_drift < 1e-5)


def test_the_remaining_difference_is_the_perturbation_s_nonlinearity(study, jacobians):
    """One-sided differences are first order in epsilon: halving the perturbation halves
    the response error (ratio 2 within 1.5..2.5: the second-order terms dominate the
    difference when it is this small, the third order moves the ratio by ~epsilon)."""
    body, U, A = jacobians
    a = study.analysis
    k = np.flatnonzero(study.max_gradient > 0.05)[:3]
    starts = np.round(a.t0[k] / a.dt).astype(int)
    length = int(round(a.window / a.dt))
    phi_ltv = lateral_transition(step_maps(A, a.dt), starts, length)[:, :, 3:]
    errors = []
    for eps_deg in (0.5, 0.25):
        eps = perturbation_sizes(eps_deg, study.approach.airspeed)
        pf = paired_flights(study.approach, body, study.flight.state, U, starts, length, a.dt,
                            eps, study.approach.airspeed)  # fmt: skip
        d = np.abs(pf.transition[:, :, 3:] - phi_ltv)
        errors.append(d.max(axis=(1, 2, 3)) / np.abs(phi_ltv).max(axis=(1, 2, 3)))
    ratio = errors[0] / errors[1]
    assert np.all((ratio > 1.5) & (ratio < 2.5)), ratio


def test_the_check_can_fail_without_the_position_columns(study, jacobians):
    """The nine-state linearisation (wind held at the nominal c.g.: no position columns)
    misses the spiral's decay by more than the tolerance in the strong gradients, where
    a perturbed airplane drifts metres through the field; its Dutch roll still agrees. So
    the comparison discriminates, and the position columns are needed."""
    body, U, A = jacobians
    fl = study.flight
    a9 = time_varying_stability(A[:, 3:, 3:], A[:, 3:, 3:], dt=fl.dt, airspeed=fl.airspeed,
                                reference_speed=study.approach.airspeed, window=12.0,
                                step=STEP)  # fmt: skip
    miss = np.abs(a9.ltv_decay_full - study.nonlinear_decay)
    assert np.nanmax(miss[:, SUBSPACES.index("spiral")]) > 4 * AGREEMENT_TOLERANCE
    assert np.nanmax(miss[:, SUBSPACES.index("dutch_roll")]) <= AGREEMENT_TOLERANCE


def test_fast_jacobians_equal_the_reference(study, jacobians):
    """Compiled central differences against the analytic linearisation (motion block) and
    Python central differences (position rows and columns), at 12 samples inside the
    strong gradients: 1e-7 of the largest entry (central differences of relative step 1e-5:
    truncation and rounding ~1e-10; the position steps of 0.1 m: ~1e-8)."""
    body, U, A = jacobians
    fl, ap = study.flight, study.approach
    k = np.linspace(2500, 4500, 12).astype(int)
    ref = jacobians_along(body, fl.state[k], U[k], field=ap.wind,
                          times=fl.time[k] + ap.time_offset, engine="reference")  # fmt: skip
    scale = np.abs(ref).max(axis=(1, 2), keepdims=True)
    assert np.all(np.abs(A[k] - ref) <= 1e-7 * scale)
    assert np.abs(ref[:, 3:, :3]).max() > 0.0  # the position columns are not empty here


def test_read_only_states_and_inputs_give_the_same_jacobians(study, jacobians):
    """The frozen results hand out read-only arrays: the compiled batch derivative (one
    declared signature, writable states) must get copies, not a numba TypeError."""
    body, U, A = jacobians
    fl, ap = study.flight, study.approach
    k = np.arange(2500, 2510)
    X, u_k = fl.state[k].copy(), U[k].copy()
    X.flags.writeable = u_k.flags.writeable = False
    got = jacobians_along(body, X, u_k, field=ap.wind, times=fl.time[k] + ap.time_offset)
    np.testing.assert_array_equal(got, A[k])  # the same operations on the same numbers


def test_json_has_the_fields_the_issue_lists(study):
    doc = study.summary()
    assert doc["n_windows"] == len(doc["windows"]) == 12
    for w in doc["windows"]:
        for key in ("t0_s", "window_s", "ltv_decay_full", "ltv_decay_calm",
                    "nonlinear_decay_full", "frozen_decay_full", "frozen_decay_calm",
                    "sign_agrees", "ftle"):  # fmt: skip
            assert key in w
        assert len(w["ftle"]) == 12
        assert set(w["subspaces"]) == set(SUBSPACES)
    largest = max(abs(w["ltv_decay_full"] - w["nonlinear_decay_full"]) for w in doc["windows"])
    assert doc["agreement"] == largest


def _cli(capsys, *argv):
    code = main(["path-stability", "--no-progress", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_window_longer_than_the_flight_is_refused_before_flying(capsys):
    code, out, err = _cli(capsys, "--window", "100", "--duration", "30")
    assert code == 2 and out == ""
    assert err.strip() == (
        "windshear: error: window of 100 s is longer than the flight (30.00 s flown)"
    )
    code, _, err = _cli(capsys, "--window", "0.001")
    assert code == 2
    assert "at least one time step (0.01 s), got 0.001 s" in err


def test_a_perturbation_out_of_the_model_keeps_the_windows_before_it(capsys, tmp_path):
    """10 deg perturbations stay inside what the coefficients hold in the calm approach
    (the Dutch roll grows slowly there) and leave it in the core: the command exits 2
    naming the window, the size, the value and the limit, and --out holds the windows
    before it."""
    out_dir = tmp_path / "ps"
    code, out, err = _cli(capsys, "--perturbation", "10", "--duration", "56", "--step", "4",
                          "--out", str(out_dir), "--json")  # fmt: skip
    assert code == 2
    last = err.strip().splitlines()[-1]
    assert last.startswith("windshear: error: the paired flight of the window at t0 = ")
    assert "perturbation of 10 deg left the model: the " in last
    assert "deg the coefficients hold at t = " in last
    doc = json.loads((out_dir / "path_stability.json").read_text())
    kept = len(doc["windows"])
    assert kept >= 1 and f"{kept} window(s) before it were computed" in last
    assert json.loads(out)["windows"] == doc["windows"]
    assert (out_dir / "path_stability_windows.csv").read_text().count("\n") == kept + 1


def test_on_the_axis_the_closed_loop_stays_symmetric_and_off_it_the_terms_act():
    """The paper's track through the axis of an axisymmetric cell: the field is symmetric
    about the flight's vertical plane, so neither flight banks or sideslips (rounding:
    1e-9 rad); 300 m off the axis the gradient terms change the aileron's use (the
    report's answer rests on this difference being real, not noise)."""
    from studies.pathstability.cases import answer_case

    axis = answer_case("vicroy", step=8.0)
    for peaks in (axis.peak_none, axis.peak_full):
        assert peaks["bank"] < 1e-9 and peaks["sideslip"] < 1e-9 and peaks["heading"] < 1e-9
    off = answer_case("vicroy", lateral_offset=300.0, step=8.0)
    assert abs(off.change("aileron")) > 1e-3
    assert off.status.startswith("[A] an analytic surrogate")
