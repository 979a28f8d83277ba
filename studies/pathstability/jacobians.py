"""The Jacobians of the 12 rigid-body states at every sample of a flight, in the exact field.

``A = d f / d x`` of :func:`lateral.rigid_body.state_derivative` with respect to all
twelve states (:data:`lateral.rigid_body.STATES`). The motion columns hold the wind at the
c.g. fixed (as :mod:`lateral.linearise`); the position columns are what a displaced
airplane meets: the wind, its gradient and its rate evaluated by the field at
``x +- h e_j`` (:data:`POSITION_STEP`), central differences (so ``dW = G dx`` and the
change of G with position, the field's second derivatives, are both in them). "Calm" is
the same Jacobian with no wind at all (no gradient term; zero position columns).

Two engines, the same Jacobian (``tests/studies/test_pathstability.py`` holds them
together):

* ``"reference"``: :func:`lateral.linearise.jacobian` (analytic, the chain rule through
  the coefficients) for the motion rows and columns at each sample; the position rows and
  columns by central differences of :func:`lateral.rigid_body.state_derivative`;
* ``"fast"``: central differences of the compiled rigid-body derivative
  (:func:`studies.simulation.kernel.plant_derivative`, which a test holds equal to
  :func:`lateral.rigid_body.state_derivative`), each column two calls of the compiled
  batch :func:`studies.simulation.kernel.plant_derivatives` on all samples (which the
  paired flights call too): steps of :data:`FD_STEP` times V for the velocities and
  :data:`FD_STEP` rad or rad/s for the rest (truncation ``h^2 f'''/6`` and rounding
  ``eps |f|/h`` both about 1e-10 relative).
"""

from __future__ import annotations

import numpy as np

from aero.errors import StudyError
from lateral.rigid_body import RigidBody, WindSample
from studies.simulation.kernel import batch_derivatives, pack_body

#: Relative step of the central differences of the motion states [-] (module docstring).
FD_STEP = 1e-5
#: Step of the position differences [m]: truncation (h/L)^2 / 6 ~ 1e-8 relative for a
#: field that varies over L ~ 500 m; rounding eps |W| / (h |G|) ~ 1e-12.
POSITION_STEP = 0.1
ENGINES = ("fast", "reference")


def _central_differences(X, U, center, displaced, steps, positions: bool, packed):
    """(n, 12, 12) central differences of the rigid-body derivative at each sample: the
    motion-state columns from ``X`` displaced by ``steps`` (n, 9) in the wind ``center``
    (W, G, R); the position columns from the displaced wind samples ``displaced`` (w_d
    (n, 3, 2, 3), g_d (n, 3, 2, 3, 3), r_d (n, 3, 2, 3); axis 1: the coordinate, axis 2:
    +h, -h), or zero without ``positions`` (no field: nothing depends on the position).
    Each column is two calls of the compiled batch (:func:`batch_derivatives`) on all
    samples at once."""

    def f(states, wind):
        return batch_derivatives(states, U, *wind, packed)

    A = np.zeros((X.shape[0], 12, 12))
    if positions:
        for j in range(3):
            plus, minus = ([d[:, j, s] for d in displaced] for s in (0, 1))
            A[:, :, j] = (f(X, plus) - f(X, minus)) / (2.0 * POSITION_STEP)
    x = X.copy()
    for j in range(3, 12):
        h = steps[:, j - 3]
        x[:, j] = X[:, j] + h
        fp = f(x, center)
        x[:, j] = X[:, j] - h
        fm = f(x, center)
        x[:, j] = X[:, j]
        A[:, :, j] = (fp - fm) / (2.0 * h)[:, None]
    return A


def _samples(field, positions, times):
    """Wind, gradient and local rate of ``field`` at ``positions`` (..., 3), ``times``."""
    vel, grad = field.evaluate(positions, times)
    rate = np.zeros_like(vel) if field.is_steady else field.time_derivative(positions, times)
    return vel, grad, rate


def wind_samples(field, states, times):
    """The wind samples at the c.g. of ``states`` (n, >= 3) and at the displaced points of
    the position columns: ``(W, G, R)`` (n, ...) and ``(w_d, g_d, r_d)`` (n, 3, 2, ...);
    zeros for ``field=None`` (calm)."""
    n = states.shape[0]
    if field is None:
        return (
            (np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3))),
            (np.zeros((n, 3, 2, 3)), np.zeros((n, 3, 2, 3, 3)), np.zeros((n, 3, 2, 3))),
        )
    pos = np.asarray(states, dtype=float)[:, :3]
    t = np.asarray(times, dtype=float)
    offsets = np.zeros((3, 2, 3))
    for j in range(3):
        offsets[j, 0, j], offsets[j, 1, j] = POSITION_STEP, -POSITION_STEP
    displaced = pos[:, None, None, :] + offsets[None]
    t_d = np.broadcast_to(t[:, None, None], displaced.shape[:-1])
    return _samples(field, pos, t), _samples(field, displaced, t_d)


def _reference(body, X, U, center, displaced) -> np.ndarray:
    """The reference engine (module docstring), one sample at a time."""
    from lateral.linearise import jacobian
    from lateral.rigid_body import state_derivative

    n = X.shape[0]
    out = np.empty((n, 12, 12))
    for k in range(n):
        sample = WindSample(*(c[k] for c in center))
        out[k, 3:, 3:] = jacobian(body, X[k], U[k], sample)[0]
        for j in range(3):
            plus = WindSample(*(d[k, j, 0] for d in displaced))
            minus = WindSample(*(d[k, j, 1] for d in displaced))
            out[k, :, j] = (
                state_derivative(body, X[k], U[k], plus) - state_derivative(body, X[k], U[k], minus)
            ) / (2 * POSITION_STEP)
        V = np.linalg.norm(X[k, 3:6])
        for j in range(3, 12):
            h = FD_STEP * (V if j < 6 else 1.0)
            xp, xm = X[k].copy(), X[k].copy()
            xp[j] += h
            xm[j] -= h
            out[k, :3, j] = (
                state_derivative(body, xp, U[k], sample)[:3]
                - state_derivative(body, xm, U[k], sample)[:3]
            ) / (2 * h)
    return out


def jacobians_along(
    body: RigidBody, states, inputs, *, field=None, times=None, engine: str = "fast",
) -> np.ndarray:  # fmt: skip
    """(n, 12, 12) Jacobians of the rigid-body states at ``n`` samples of a flight.

    Parameters
    ----------
    body : RigidBody
    states : (n, >= 12) states (:data:`lateral.rigid_body.STATES` first)
    inputs : (n, n_inputs) controls [rad] and thrust [N] at each sample
    field : aero.windfield.WindField or None (calm: no wind, no gradient terms)
    times : (n,) [s], the field's time at each sample (needed with a field)
    engine : "fast" (central differences of the compiled derivative) or "reference" (module
        docstring)
    """
    if engine not in ENGINES:
        raise StudyError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    X = np.ascontiguousarray(np.asarray(states, dtype=float)[:, :12])
    U = np.ascontiguousarray(inputs, dtype=float)
    n = X.shape[0]
    if U.shape != (n, body.n_inputs):
        raise StudyError(f"inputs must be (n, {body.n_inputs}) for {n} states, got {U.shape}")
    if field is not None and (times is None or np.shape(times) != (n,)):
        raise StudyError(f"a field needs the time of each of the {n} samples [s]")
    center, displaced = wind_samples(field, X, times)  # calm: zeros, no field call
    if engine == "reference":
        return _reference(body, X, U, center, displaced)
    speed = np.linalg.norm(X[:, 3:6], axis=1)
    steps = np.full((n, 9), FD_STEP)
    steps[:, 0:3] *= speed[:, None]
    return _central_differences(X, U, center, displaced, steps, field is not None, pack_body(body))
