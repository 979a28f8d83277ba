"""JSBSim's 737 beside the project's rigid-body model, open loop (see :mod:`studies.jsbsim`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studies.jsbsim.flight import (
    NATIVE_RATE_HZ,
    ApproachAutopilot,
    JSBSimFlightError,
    JSBSimRun,
    _path_geometry,
    _read_only,
    fly_approach,
)

# ----------------------------------------------------------------------------------------
# JSBSim beside the project's rigid-body model (open loop)

#: Open-loop "autopilot": every gain zero, so the controls stay at their trim values.
OPEN_LOOP = ApproachAutopilot(
    k_h=0.0, k_hdot=0.0, k_theta=0.0, k_q=0.0, k_v=0.0, k_vi=0.0, k_y=0.0, k_ydot=0.0,
    k_phi=0.0, k_p=0.0, track_path=False,
)  # fmt: skip


@dataclass(frozen=True)
class ModelRun:
    """Open-loop time histories of the project's rigid body (:mod:`lateral.rigid_body`).

    Attributes
    ----------
    time : (n,) [s]
    position_e : (n, 3) [m], NED
    airspeed, alpha, beta, phi, theta, psi : (n,) [m/s, rad]
    glide_path_deviation : (n,) [m], height above the glide path
    terms : str, the rigid body's term set
    wind_inertia : bool, whether ``-T dW/dt`` was included
    stopped : str, why the flight ended early ("" if it ran to the end)
    """

    time: np.ndarray
    position_e: np.ndarray
    airspeed: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    psi: np.ndarray
    glide_path_deviation: np.ndarray
    terms: str
    wind_inertia: bool
    stopped: str = ""

    def __post_init__(self):
        n = np.shape(self.time)[0]
        for name in ("time", "airspeed", "alpha", "beta", "phi", "theta", "psi"):
            object.__setattr__(self, name, _read_only(getattr(self, name), (n,), name))
        object.__setattr__(self, "position_e", _read_only(self.position_e, (n, 3), "position_e"))
        object.__setattr__(
            self,
            "glide_path_deviation",
            _read_only(self.glide_path_deviation, (n,), "glide_path_deviation"),
        )


def fly_rigid_body(body, wind_field, *, path, duration: float, rate_hz: float = NATIVE_RATE_HZ):
    """Fly the project's rigid body open loop (controls and thrust at trim) down ``path``.

    Trimmed in still air at the path's ground speed and angle (the wind at the path start
    should be small), heading along the track; classical RK4 at ``rate_hz`` with the wind
    and its gradient of ``wind_field`` sampled at every stage's position (steady field:
    ``rate_e = 0``). Stops early, keeping the histories, at the ground, outside the field
    or where the model refuses a state (:class:`aero.errors.LateralModelError`).

    Returns
    -------
    ModelRun
    """
    from aero.errors import LateralModelError, WindFieldError
    from lateral.rigid_body import WindSample, state_derivative, trim

    tr = trim(body, V=float(path.ground_speed), gamma=-float(path.gamma))
    start, along, right = _path_geometry(path)
    centre = np.array([path.center[0], path.center[1], 0.0])
    x = np.array(tr.x, dtype=float)
    x[0:3] = start
    x[11] = path.heading
    u_in = np.array(tr.inputs, dtype=float)
    dt = 1.0 / rate_hz
    n = int(round(duration * rate_hz)) + 1

    def f(state):
        vel, grad = wind_field.evaluate(state[0:3])
        return state_derivative(body, state, u_in, WindSample(vel_e=vel, grad_e=grad))

    states, times, stopped = [], [], ""
    for k in range(n):
        states.append(x.copy())
        times.append(k * dt)
        if k == n - 1:
            break
        try:
            k1 = f(x)
            k2 = f(x + 0.5 * dt * k1)
            k3 = f(x + 0.5 * dt * k2)
            k4 = f(x + dt * k3)
        except (LateralModelError, WindFieldError) as exc:
            stopped = f"{exc} (t = {k * dt:.2f} s)"
            break
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if x[2] > 0.0:
            stopped = f"the airplane reached the ground (t = {(k + 1) * dt:.2f} s)"
            break
    X = np.array(states)
    u, v, w = X[:, 3], X[:, 4], X[:, 5]
    V = np.sqrt(u * u + v * v + w * w)
    rel = X[:, 0:3] - centre
    s = rel @ along
    return ModelRun(
        time=np.array(times),
        position_e=X[:, 0:3],
        airspeed=V,
        alpha=np.arctan2(w, u),
        beta=np.arcsin(v / V),
        phi=X[:, 9],
        theta=X[:, 10],
        psi=X[:, 11],
        glide_path_deviation=-X[:, 2] - path.height_at(s),
        terms=body.terms,
        wind_inertia=bool(body.wind_inertia),
        stopped=stopped,
    )


@dataclass(frozen=True)
class OpenLoopComparison:
    """JSBSim's 737 and the project's rigid body, open loop, in the same wind and path.

    ``jsbsim[0]``/``project[0]``: without the gradient terms (the project's term set
    ``none`` with the inertial wind term, which JSBSim's ground-referenced equations always
    have); ``[1]``: with them (JSBSim: the external reactions; the project: ``full``).
    """

    jsbsim: tuple[JSBSimRun, JSBSimRun]
    project: tuple[ModelRun, ModelRun]


def compare_open_loop(
    wind_field, *, path, duration: float = 60.0, airplane: str = "consistent"
) -> OpenLoopComparison:
    """Fly JSBSim's 737 and the project's rigid body through ``wind_field`` with their
    controls held at trim, without and with the gradient terms.

    Parameters
    ----------
    wind_field : aero.wind.WindField
    path : studies.encounter.GlidePath, keyword
    duration : float [s], keyword
    airplane : str, keyword
        The project's airplane (:func:`lateral.airplane.airplane`: "consistent" or
        "paper"); its coefficients also drive JSBSim's gradient loads.

    Returns
    -------
    OpenLoopComparison
    """
    from lateral.airplane import airplane as project_airplane

    plane = project_airplane(airplane)
    bodies = (
        plane.rigid_body(terms="none"),
        plane.rigid_body(terms="full"),
    )
    # "none" has no inertial wind term by default; JSBSim always has it
    from dataclasses import replace

    bodies = (replace(bodies[0], wind_inertia=True), bodies[1])
    project = tuple(fly_rigid_body(b, wind_field, path=path, duration=duration) for b in bodies)
    runs = []
    for terms in (False, True):
        try:
            runs.append(
                fly_approach(
                    wind_field,
                    path=path,
                    coefficients=plane.coefficients,
                    gradient_terms=terms,
                    duration=duration,
                    autopilot=OPEN_LOOP,
                    trim_reference="air",
                )
            )
        except JSBSimFlightError as exc:
            runs.append(exc.run)
    return OpenLoopComparison(jsbsim=tuple(runs), project=project)
