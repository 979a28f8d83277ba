"""Fixed-step RK4 integration of the closed loop through a wind field.

The extended state ``z`` (18, :data:`studies.simulation.result.EXTENDED_STATES`) holds the
rigid body's 12 states, the three surface positions, the thrust and the two integrals of
the path deviations. Its derivative (:func:`closed_loop_derivative`)::

    x_dot        = lateral.rigid_body.state_derivative(body, x, inputs, wind at the c.g.)
    delta_dot    = clip((clip(delta_cmd, lower, upper) - delta) / tau_s, -rate, rate)
    thrust_dot   = (clip(thrust_cmd, 0, thrust_max) - thrust) / tau_T
    int_dot      = (y_c, h_c)

with the commands ``nu = nu_0 - K xi`` of :mod:`studies.simulation.fcs`. The wind, its
gradient and its local time rate are evaluated at the c.g. at every RK4 stage (the
stage's position and time), so the integration is fourth order in the step as long as no
limit switches within a step.
"""

from __future__ import annotations

import math

import numpy as np

from aero.errors import WindshearError
from lateral.rigid_body import RigidBody, WindSample, state_derivative
from studies.simulation.approach import ALPHA_RANGE, BETA_LIMIT, CONTROLS, Approach
from studies.simulation.fcs import FlightControl, design_fcs
from studies.simulation.result import SimulationError, SimulationResult

#: Default integration step [s] (100 Hz).
DEFAULT_DT = 0.01
#: A run counts as diverged when the airspeed leaves this range of the trim airspeed [-]
#: or any state is not finite.
AIRSPEED_RANGE = (0.3, 3.0)


class ClosedLoop:
    """The closed loop of one run: the rigid body, the FCS, the limits and the path."""

    def __init__(self, approach: Approach, body: RigidBody, fcs: FlightControl):
        self.approach = approach
        self.body = body
        self.fcs = fcs
        lim = approach.limits
        self.lower, self.upper, self.rate = lim.lower, lim.upper, lim.rate
        self.tau_s, self.tau_t, self.t_max = (
            lim.servo_time_constant,
            lim.thrust_time_constant,
            lim.thrust_max,
        )
        self.rows = approach.path.rows
        self.origin = approach.path.origin_e
        self.idx = list(approach.surface_index)
        self.inputs0 = np.array(approach.inputs0)

    def design_state(self, z) -> np.ndarray:
        """(17,) FCS design state of the extended state ``z``."""
        f = self.fcs
        coords = self.rows @ (z[0:3] - self.origin)
        return np.concatenate([z[3:12] - f.x_trim, z[12:16] - f.nu0, coords[1:3], z[16:18]])

    def commands(self, z) -> np.ndarray:
        """(4,) commands after the position limits: surfaces [rad], thrust [N]."""
        nu = self.fcs.nu0 - self.fcs.K @ self.design_state(z)
        out = np.empty(4)
        out[:3] = np.clip(nu[:3], self.lower, self.upper)
        out[3] = min(max(nu[3], 0.0), self.t_max)
        return out

    def derivative(self, z, sample: WindSample) -> np.ndarray:
        """(18,) time derivative of the extended state in the wind ``sample``."""
        cmd = self.commands(z)
        inputs = self.inputs0.copy()
        inputs[self.idx] = z[12:15]
        inputs[-1] = z[15]
        out = np.empty(18)
        out[:12] = state_derivative(self.body, z[:12], inputs, sample)
        out[12:15] = np.clip((cmd[:3] - z[12:15]) / self.tau_s, -self.rate, self.rate)
        out[15] = (cmd[3] - z[15]) / self.tau_t
        coords = self.rows @ (z[0:3] - self.origin)
        out[16:18] = coords[1:3]
        return out


def _wind_sample(wind, position, t) -> WindSample:
    vel, grad = wind.evaluate(position, t)
    rate = wind.time_derivative(position, t)
    return WindSample(vel_e=vel, grad_e=grad, rate_e=rate)


def initial_state(approach: Approach, fcs: FlightControl) -> np.ndarray:
    """(18,) the trimmed start: the approach's ``x0``, surfaces and thrust at trim, zero
    integrals."""
    z = np.zeros(18)
    z[:12] = approach.x0
    z[12:16] = fcs.nu0
    return z


def _check(z, t, approach: Approach) -> str | None:
    """What went wrong at state ``z`` (None: nothing)."""
    if not np.all(np.isfinite(z)):
        return "the simulation diverged (a state is not finite)"
    h = -z[2]
    if h < 0.0:
        return "the airplane crossed below the ground"
    V = math.sqrt(z[3] ** 2 + z[4] ** 2 + z[5] ** 2)
    lo, hi = AIRSPEED_RANGE
    if not lo * approach.airspeed <= V <= hi * approach.airspeed:
        return f"the simulation diverged (airspeed {V:.1f} m/s)"
    alpha = math.atan2(z[5], z[3])
    if not ALPHA_RANGE[0] <= alpha <= ALPHA_RANGE[1]:
        return (
            f"the angle of attack {math.degrees(alpha):.1f} deg left the range the linear "
            f"coefficients hold ({math.degrees(ALPHA_RANGE[0]):g} to "
            f"{math.degrees(ALPHA_RANGE[1]):g} deg)"
        )
    beta = math.asin(max(-1.0, min(1.0, z[4] / V)))
    if abs(beta) > BETA_LIMIT:
        return (
            f"the sideslip {math.degrees(beta):.1f} deg left the range the linear "
            f"coefficients hold (+-{math.degrees(BETA_LIMIT):g} deg)"
        )
    if abs(z[10]) >= math.radians(89.0):
        return "the simulation diverged (pitch attitude past 89 deg)"
    return None


def simulate(
    approach: Approach,
    *,
    terms: str = "full",
    duration: float | None = None,
    dt: float = DEFAULT_DT,
    fcs: FlightControl | None = None,
    z0=None,
    progress: bool = False,
) -> SimulationResult:
    """Fly the closed loop through the approach's wind field with fixed-step RK4.

    Parameters
    ----------
    approach : Approach (:func:`studies.simulation.approach.setup_approach`)
    terms : one of ``lateral.rigid_body.TERM_SETS``, keyword
        Shear aerodynamic increments; the wind's rate along the path is always on, so
        ``aero`` and ``full`` are the same simulation.
    duration : float [s] or None, keyword (None: the approach's window at the start's
        ground speed)
    dt : float [s], keyword, step (default 0.01: 100 Hz)
    fcs : FlightControl or None, keyword (None: :func:`design_fcs` of the approach)
    z0 : (18,) initial extended state or None (the trimmed start)
    progress : bool, keyword, show a tqdm progress bar

    Returns
    -------
    SimulationResult
        One sample per step, ``time = 0, dt, ..., n dt``.

    Raises
    ------
    SimulationError
        The airplane crossed below the ground, left the coefficients' alpha or sideslip
        range, diverged, or left the wind field's domain: the message names what and when
        (time, position); ``.result`` keeps the histories computed so far.
    aero.errors.StudyError
        Bad options.
    """
    from tqdm import tqdm

    from aero.errors import StudyError

    if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0.0):
        raise StudyError(f"dt must be > 0 s, got {dt!r} s")
    if duration is None:
        duration = approach.default_duration
    if not (math.isfinite(duration) and duration > 0.0):
        raise StudyError(f"duration must be > 0 s, got {duration!r} s")
    n = int(round(duration / dt))
    if n < 1 or n > 10_000_000:
        raise StudyError(f"duration / dt must give 1 .. 1e7 steps, got {duration / dt:.3g}")
    body = approach.body_for(terms)
    fcs = design_fcs(approach) if fcs is None else fcs
    loop = ClosedLoop(approach, body, fcs)
    z = initial_state(approach, fcs) if z0 is None else np.array(z0, dtype=float)
    wind, t_off = approach.wind, approach.time_offset
    Z = np.empty((n + 1, 18))
    C = np.empty((n + 1, 4))
    W = np.empty((n + 1, 3))
    G = np.empty((n + 1, 3, 3))
    R = np.empty((n + 1, 3))
    failure = None
    k_done = 0
    with tqdm(total=n, disable=not progress, desc=f"simulate {terms}", unit="step") as bar:
        for k in range(n + 1):
            t = k * dt
            Z[k] = z
            C[k] = loop.commands(z)
            try:
                s1 = _wind_sample(wind, z[:3], t + t_off)
            except WindshearError as exc:
                failure = (f"the wind field failed ({exc})", t, z[:3])
                break
            W[k], G[k], R[k] = s1.vel_e, s1.grad_e, s1.rate_e
            k_done = k + 1
            problem = _check(z, t, approach)
            if problem is not None:
                failure = (problem, t, z[:3])
                break
            if k == n:
                break
            try:
                k1 = loop.derivative(z, s1)
                za = z + 0.5 * dt * k1
                k2 = loop.derivative(za, _wind_sample(wind, za[:3], t + 0.5 * dt + t_off))
                zb = z + 0.5 * dt * k2
                k3 = loop.derivative(zb, _wind_sample(wind, zb[:3], t + 0.5 * dt + t_off))
                zc = z + dt * k3
                k4 = loop.derivative(zc, _wind_sample(wind, zc[:3], t + dt + t_off))
            except WindshearError as exc:
                failure = (f"the step failed ({exc})", t, z[:3])
                break
            z = z + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if k % 100 == 99:
                bar.update(100)
        bar.update(n - bar.n)
    m = max(k_done, 1)
    result = _result(approach, loop, Z[:m], C[:m], W[:m], G[:m], R[:m], dt, terms, failure)
    if failure is not None:
        what, t, pos = failure
        raise SimulationError(
            f"{what} at t = {t:.2f} s, position X = {pos[0]:.1f} m, Y = {pos[1]:.1f} m, "
            f"h = {-pos[2]:.1f} m ({terms} terms)",
            result,
            t,
            pos,
        )
    return result


def _result(approach, loop, Z, C, W, G, R, dt, terms, failure) -> SimulationResult:
    n = Z.shape[0]
    if W.shape[0] < n:  # the wind failed at the last sample: no wind recorded there
        pad = n - W.shape[0]
        W = np.vstack([W, np.full((pad, 3), np.nan)])
    frac = np.empty((n, 4))
    frac[:, :3] = approach.limits.fraction(Z[:, 12:15])
    frac[:, 3] = Z[:, 15] / approach.limits.thrust_max
    return SimulationResult(
        time=np.arange(n) * dt,
        state=Z,
        commands=C,
        wind_e=W,
        grad_e=G,
        rate_e=R,
        path_coordinates=approach.path.coordinates(Z[:, :3]),
        travel_fraction=frac,
        terms=terms,
        dt=float(dt),
        trim_residual=float(approach.trim.residual),
        controls=CONTROLS,
        completed=failure is None,
    )
