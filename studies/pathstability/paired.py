"""Paired nonlinear flights: the check of the linear time-varying answer.

For every window ``[t0, t0 + T]`` of a nominal flight, the six-degree-of-freedom equations
(:func:`studies.simulation.kernel.plant_derivative`, equal to
:func:`lateral.rigid_body.state_derivative`) are flown open loop from the nominal state at
``t0`` through the exact wind field six times: once as it is and once with each lateral
state (v, p, r, phi, psi) perturbed by ``epsilon`` (:func:`perturbation_sizes`). The
controls and thrust are the nominal flight's at every step (linear between its samples at
the RK4 half steps), so the only difference between a pair is the perturbation. The
differences divided by the perturbations are the finite-difference transition matrix
``Phi(t, t0)`` on the lateral unit vectors, which :func:`lateral.ltv.modal_rates` turns
into decay rates exactly as it does the linear one.

The wind, its gradient and its local rate are evaluated at every RK4 stage at each
flight's own position and time (one batched call for all flights of all windows): a
perturbed flight drifts off the nominal path and meets the field there.

A flight that leaves the model's validity (the coefficients' angle-of-attack and sideslip
ranges, the airspeed range of the simulation, the ground, the wind field's domain) stops
there; its window is marked failed (:class:`PairedFlights`), the others go on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aero.errors import StudyError, WindshearError
from studies.simulation.approach import ALPHA_RANGE, BETA_LIMIT
from studies.simulation.integrate import AIRSPEED_RANGE
from studies.simulation.kernel import batch_derivatives, pack_body

#: The lateral states perturbed, as indices of the rigid-body state (v, p, r, phi, psi).
PERTURBED = (4, 6, 8, 9, 11)
#: Default perturbation [deg]: 0.5 deg of sideslip, bank and heading, 0.5 deg/s of roll
#: and yaw rate (the size of the review's sideslip check).
DEFAULT_PERTURBATION_DEG = 0.5


def perturbation_sizes(epsilon_deg: float, airspeed: float) -> np.ndarray:
    """(5,) perturbations of v [m/s], p, r [rad/s], phi, psi [rad] for ``epsilon_deg``:
    ``v = V sin(epsilon)`` (a sideslip of epsilon), rates of epsilon per second, angles of
    epsilon."""
    if not (math.isfinite(epsilon_deg) and epsilon_deg > 0.0):
        raise StudyError(f"perturbation must be > 0 deg, got {epsilon_deg!r} deg")
    e = math.radians(epsilon_deg)
    return np.array([airspeed * math.sin(e), e, e, e, e])


@dataclass(frozen=True)
class PairedFlights:
    """The nonlinear responses of the windows.

    Attributes
    ----------
    transition : (n_w, L + 1, 12, 5) finite-difference ``Phi(t, t0)`` on the lateral unit
        vectors (the 12 rigid-body states; NaN after a flight of its window failed)
    failure : tuple of (str or None), per window, what stopped one of its flights
    nominal_drift : (n_w,) [-] largest difference between the re-flown nominal (open
        loop) and the closed-loop flight over the window, motion states scaled as in
        :func:`lateral.ltv.scale_states`
    """

    transition: np.ndarray
    failure: tuple[str | None, ...]
    nominal_drift: np.ndarray


def _validity(X, speed0: float):
    """(m,) messages (None: valid) for states ``X`` (m, 12)."""
    V = np.linalg.norm(X[:, 3:6], axis=1)
    with np.errstate(invalid="ignore"):
        alpha = np.arctan2(X[:, 5], X[:, 3])
        beta = np.arcsin(np.clip(X[:, 4] / V, -1.0, 1.0))
    out = [None] * X.shape[0]
    lo, hi = AIRSPEED_RANGE
    for i in np.flatnonzero(
        ~np.all(np.isfinite(X), axis=1)
        | (V < lo * speed0) | (V > hi * speed0)
        | (alpha < ALPHA_RANGE[0]) | (alpha > ALPHA_RANGE[1])
        | (np.abs(beta) > BETA_LIMIT) | (X[:, 2] > 0.0)
    ):  # fmt: skip
        if not np.all(np.isfinite(X[i])):
            out[i] = "the flight diverged (a state is not finite)"
        elif X[i, 2] > 0.0:
            out[i] = "the flight crossed below the ground"
        elif not lo * speed0 <= V[i] <= hi * speed0:
            out[i] = f"the airspeed {V[i]:.1f} m/s left {lo:g}..{hi:g} times the trim airspeed"
        elif abs(beta[i]) > BETA_LIMIT:
            out[i] = (
                f"the sideslip {math.degrees(beta[i]):.1f} deg left the +-"
                f"{math.degrees(BETA_LIMIT):g} deg the coefficients hold"
            )
        else:
            out[i] = (
                f"the angle of attack {math.degrees(alpha[i]):.1f} deg left the "
                f"{math.degrees(ALPHA_RANGE[0]):g}..{math.degrees(ALPHA_RANGE[1]):g} deg "
                "the coefficients hold"
            )
    return out


class _Flights:
    """The batch of flights: states, inputs and the wind of the approach."""

    def __init__(self, approach, body, inputs, starts, dt):
        self.wind, self.t_off = approach.wind, approach.time_offset
        self.packed = pack_body(body)
        self.inputs = np.ascontiguousarray(inputs, dtype=float)
        self.dt = dt
        self.k0 = np.repeat(np.asarray(starts, dtype=int), 1 + len(PERTURBED))
        self.speed0 = approach.airspeed

    def derivative(self, X, s: int, stage: float, alive) -> np.ndarray:
        """(m, 12) derivatives at step ``s`` of the windows, stage time ``stage`` [steps]."""
        k = self.k0 + s
        t = (k + stage) * self.dt + self.t_off
        U = self.inputs[k] if stage == 0.0 else (
            self.inputs[k + 1] if stage == 1.0 else 0.5 * (self.inputs[k] + self.inputs[k + 1])
        )  # fmt: skip
        out = np.zeros_like(X)
        live = np.flatnonzero(alive)
        if live.size == 0:
            return out
        vel, grad = self.wind.evaluate(X[live, :3], t[live])
        if self.wind.is_steady:
            rate = np.zeros_like(vel)
        else:
            rate = self.wind.time_derivative(X[live, :3], t[live])
        out[live] = batch_derivatives(X[live], U[live], vel, grad, rate, self.packed)
        return out


def _step(fl: _Flights, X, s: int, alive) -> np.ndarray:
    """One RK4 step of all live flights (dead ones stay where they stopped)."""
    dt = fl.dt
    k1 = fl.derivative(X, s, 0.0, alive)
    k2 = fl.derivative(X + 0.5 * dt * k1, s, 0.5, alive)
    k3 = fl.derivative(X + 0.5 * dt * k2, s, 0.5, alive)
    k4 = fl.derivative(X + dt * k3, s, 1.0, alive)
    return X + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def fly_pairs(approach, body, flight_states, inputs, starts, length: int, dt: float,
              epsilon: np.ndarray) -> tuple[np.ndarray, list]:  # fmt: skip
    """(n_w * 6, L + 1, 12) states of the paired flights and the failure of each flight.

    Flight ``6 w`` is window ``w``'s nominal, ``6 w + 1 + j`` its perturbation of lateral
    state ``j``; all start from ``flight_states[starts[w]]``.
    """
    starts = np.asarray(starts, dtype=int)
    fl = _Flights(approach, body, inputs, starts, dt)
    n_f = 1 + len(PERTURBED)
    X = np.repeat(np.asarray(flight_states, dtype=float)[starts, :12], n_f, axis=0)
    for j, i in enumerate(PERTURBED):
        X[1 + j :: n_f, i] += epsilon[j]
    out = np.full((X.shape[0], length + 1, 12), np.nan)
    out[:, 0] = X
    alive = np.ones(X.shape[0], dtype=bool)
    failure: list[str | None] = [None] * X.shape[0]
    for s in range(length):
        try:
            x_new = _step(fl, X, s, alive)
        except WindshearError as exc:
            # which flight left the field: fly each live one alone
            x_new = X.copy()
            for i in np.flatnonzero(alive):
                one = np.zeros_like(alive)
                one[i] = True
                try:
                    x_new[i] = _step(fl, X, s, one)[i]
                except WindshearError:
                    failure[i], alive[i] = f"the wind field failed ({exc})", False
        for i, msg in enumerate(_validity(x_new, fl.speed0)):
            if msg is not None and alive[i]:
                t = (fl.k0[i] + s + 1) * dt
                failure[i], alive[i] = f"{msg} at t = {t:.2f} s", False
        if not alive.all():  # windows after the first failed one are dropped: stop them
            first = int(np.flatnonzero(~alive)[0]) // n_f
            alive[(first + 1) * n_f :] = False
        X = np.where(alive[:, None], x_new, X)
        out[alive, s + 1] = X[alive]
    return out, failure


def paired_flights(approach, body, flight_states, inputs, starts, length: int, dt: float,
                   epsilon: np.ndarray, reference_speed: float) -> PairedFlights:  # fmt: skip
    """The paired flights of every window and their transition matrices (module
    docstring); ``flight_states`` (n, >= 12) and ``inputs`` (n, n_inputs) are the nominal
    flight's samples, ``epsilon`` (5,) the perturbations."""
    out, failure = fly_pairs(approach, body, flight_states, inputs, starts, length, dt,
                             epsilon)  # fmt: skip
    n_f = 1 + len(PERTURBED)
    n_w = len(starts)
    Y = out.reshape(n_w, n_f, length + 1, 12)
    P = (Y[:, 1:] - Y[:, :1]) / np.asarray(epsilon)[None, :, None, None]  # (n_w, 5, L+1, 12)
    P = np.moveaxis(P, 1, -1)  # (n_w, L+1, 12, 5)
    fails = tuple(next((m for m in failure[w * n_f : (w + 1) * n_f] if m), None)
                  for w in range(n_w))  # fmt: skip
    scale = np.ones(9)
    scale[:3] = 1.0 / reference_speed
    nominal = np.asarray(flight_states, dtype=float)[:, 3:12]
    drift = np.array([
        np.nanmax(np.abs(Y[w, 0, :, 3:] - nominal[k0 : k0 + length + 1]) * scale)
        for w, k0 in enumerate(starts)
    ])  # fmt: skip
    return PairedFlights(transition=P, failure=fails, nominal_drift=drift)
