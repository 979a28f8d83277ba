"""The flight-control system: an LQR tracker of the glide path and the localizer.

Designed on the linearised rigid body at trim (:func:`lqr`, the steps of python-control's
``lqr``)
(:func:`lateral.linearise.jacobian`, calm air), augmented with the servos, the engine lag,
the two path deviations and their integrals. Design state ``xi`` (17)::

    u, v, w, p, q, r, phi, theta, psi     motion states minus trim (9)
    aileron, elevator, rudder             surface positions minus trim [rad] (3)
    thrust                                minus trim [N] (1)
    y_c, h_c                              cross-track (right) and height above the path [m]
    int y_c, int h_c                      their time integrals [m s]

Commands ``nu = nu_0 - K xi`` (surfaces [rad], thrust [N]); the surfaces follow their
commands through first-order servos (:data:`studies.simulation.approach.SERVO_TIME_CONSTANT`)
with position and rate limits, the thrust through the engine lag. One gain matrix does all
the loops: pitch and glide-path hold on elevator and throttle, bank, heading and localizer
on the aileron, yaw damping and turn coordination on the rudder.

Weights by Bryson's rule (``Q = diag(1/x_max^2)``, ``R = diag(1/u_max^2)``) with the
largest acceptable excursions of :data:`STATE_SCALES` and :data:`INPUT_SCALES` [A]. They
favour airspeed and angle of attack (3 m/s each way) over the path (30 m vertically, 20 m
across): in a strong microburst a tracker that holds the path tightly drives the angle of
attack out of the linear range (tried on the "vicroy" preset: 3 m on the path took alpha
past -13 deg in the updraft ahead of the core).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from lateral.linearise import jacobian
from lateral.rigid_body import RigidBody, earth_to_body

#: Names of the design states (see the module docstring).
DESIGN_STATES: tuple[str, ...] = (
    "u", "v", "w", "p", "q", "r", "phi", "theta", "psi",
    "aileron", "elevator", "rudder", "thrust", "y_c", "h_c", "int_y_c", "int_h_c",
)  # fmt: skip
#: Largest acceptable excursion of each design state (Bryson's rule) [A], SI.
STATE_SCALES: tuple[float, ...] = (
    3.0, 5.0, 3.0,
    math.radians(10.0), math.radians(5.0), math.radians(5.0),
    math.radians(15.0), math.radians(10.0), math.radians(20.0),
    math.radians(20.0), math.radians(15.0), math.radians(20.0), 40e3,
    20.0, 30.0, 200.0, 300.0,
)  # fmt: skip
#: Largest acceptable command excursions [A]: aileron, elevator, rudder [rad], thrust [N].
INPUT_SCALES: tuple[float, ...] = (
    math.radians(10.0), math.radians(10.0), math.radians(10.0), 30e3,
)  # fmt: skip


@dataclass(frozen=True)
class FlightControl:
    """An LQR flight-control system (module docstring).

    Attributes
    ----------
    K : (4, 17) gain [command unit per design-state unit]
    nu0 : (4,) trim commands: aileron, elevator, rudder [rad], thrust [N]
    x_trim : (9,) motion states at trim
    A, B : (17, 17), (17, 4) the design plant
    closed_loop_poles : (17,) complex [1/s]
    """

    K: np.ndarray
    nu0: np.ndarray
    x_trim: np.ndarray
    A: np.ndarray
    B: np.ndarray
    closed_loop_poles: np.ndarray

    def __post_init__(self):
        for name in ("K", "nu0", "x_trim", "A", "B", "closed_loop_poles"):
            arr = np.array(getattr(self, name))
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def position_jacobian(path, x) -> np.ndarray:
    """(2, 9) d(y_c, h_c)_dot / d(motion states) at state ``x`` in calm air.

    ``(y_c, h_c)_dot = rows (T^T v_a)``; the Euler columns by central differences of the
    direction-cosine matrix (step 1e-6 rad: truncation 1e-12, round-off 1e-10 relative).
    """
    rows = path.rows[1:]
    v_a = x[3:6]
    out = np.zeros((2, 9))
    T = earth_to_body(*x[9:12])
    out[:, 0:3] = rows @ T.T
    h = 1e-6
    for j in range(3):
        e = np.array(x[9:12], dtype=float)
        ep, em = e.copy(), e.copy()
        ep[j] += h
        em[j] -= h
        d = (earth_to_body(*ep).T @ v_a - earth_to_body(*em).T @ v_a) / (2 * h)
        out[:, 6 + j] = rows @ d
    return out


def design_plant(body: RigidBody, x0, inputs0, surface_index, path, limits):
    """(A, B) of the design state (module docstring) at trim ``x0``, ``inputs0``."""
    a9, b9 = jacobian(body, x0, inputs0)
    n = len(DESIGN_STATES)
    A = np.zeros((n, n))
    B = np.zeros((n, 4))
    si = list(surface_index)
    A[0:9, 0:9] = a9
    A[0:9, 9:12] = b9[:, si]
    A[0:9, 12] = b9[:, -1]
    tau = limits.servo_time_constant
    A[9:12, 9:12] = -np.eye(3) / tau
    B[9:12, 0:3] = np.eye(3) / tau
    A[12, 12] = -1.0 / limits.thrust_time_constant
    B[12, 3] = 1.0 / limits.thrust_time_constant
    A[13:15, 0:9] = position_jacobian(path, x0)
    A[15:17, 13:15] = np.eye(2)
    return A, B


def lqr(A, B, Q, R) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gain K, Riccati solution X and closed-loop poles of ``u = -K x`` minimising
    ``int x^T Q x + u^T R u dt`` for ``x' = A x + B u``: the continuous algebraic Riccati
    equation by scipy (``solve_continuous_are``), ``K = R^-1 B^T X``, the poles of ``A - B K``.

    These are python-control's ``lqr`` steps when slycot is absent (equal to it, tested),
    without importing python-control (2 s of CPU) for one gain.
    """
    A, B, Q, R = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (A, B, Q, R))
    X = scipy.linalg.solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ X)
    poles, _ = np.linalg.eig(A - B @ K)
    return K, X, poles


def design_fcs(approach, *, body: RigidBody | None = None) -> FlightControl:
    """The LQR flight-control system of an :class:`~studies.simulation.approach.Approach`,
    designed on ``body`` (default the approach's, term set ``full``: in calm air at trim the
    term sets give the same linear model, there being no gradient).

    Notes
    -----
    ``lqr(A, B, Q, R)`` minimises ``int xi^T Q xi + nu^T R nu dt``; the gain is
    the same for every term set of a comparison, so differences between runs come from the
    airplane, not the controller.
    """
    body = approach.body if body is None else body
    x0, u0 = approach.x0, approach.inputs0
    A, B = design_plant(body, x0, u0, approach.surface_index, approach.path, approach.limits)
    Q = np.diag(1.0 / np.square(STATE_SCALES))
    R = np.diag(1.0 / np.square(INPUT_SCALES))
    K, _, poles = lqr(A, B, Q, R)
    nu0 = np.concatenate([u0[list(approach.surface_index)], [u0[-1]]])
    return FlightControl(
        K=np.asarray(K),
        nu0=nu0,
        x_trim=np.array(x0[3:12]),
        A=A,
        B=B,
        closed_loop_poles=np.asarray(poles),
    )
