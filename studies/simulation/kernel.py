"""The lean closed-loop derivative and RK4 block of the simulation, compiled with numba.

The same equations as :func:`lateral.rigid_body.state_derivative` (the reference; a test
holds the two equal to round-off) and :meth:`studies.simulation.integrate.ClosedLoop.derivative`,
written on flat float64 arrays so that numba (a dependency of windshear) compiles them.
Without numba the same functions run as plain Python, slower but
identical.

Wind at the stages
------------------
:func:`rk4_block` integrates ``n`` steps with the wind sampled beforehand at predicted
stage positions ``x_hat`` (one batched call of the wind field for the whole block); at the
actual stage position ``x`` it uses ``W(x) = W(x_hat) + G(x_hat) (x - x_hat)`` and
``G(x_hat)``, ``dW/dt|_x(x_hat)``. The caller repeats the block with the returned stage
positions as the next prediction until they move less than a tolerance, so the wind is
that at the c.g. to ``|grad G| tol`` (gradient) and ``|grad grad W| tol^2`` (velocity).

Compilation
-----------
:func:`rk4_block` has one signature (:data:`RK4_SIGNATURES`): :func:`aero.compiled.prepare`
of :data:`KERNELS` loads it from the on-disk cache or compiles it, with the functions it
calls (the simulation does so before its first block). The named steps of
:func:`plant_derivative` (attitude matrix, coefficients, force, translation, rotation) are
inlined into it by numba (``inline="always"``): as separate calls they made the 60-s run
about 4 % slower and the first compilation about 15 % longer. :func:`loop_derivative` is
inlined into :func:`rk4_block` the same way: a first compilation of the block cost 5.1 s
of CPU with it as a call and 4.6 s inlined (issue 25). The code is scalar loops on
purpose: no array expressions (``z + c * k``, slices assigned) and no matrix product (``@``), whose
typing in numba made the first compilation cost about twice as much CPU (15 s against 8 s
on a loaded 2-core machine); every operation is the same, in the same order, so the
numbers are the same bits.
"""

from __future__ import annotations

import math

import numpy as np

from aero.compiled import HAVE_NUMBA, compile_kernel, prepare


@compile_kernel()
def body_gradient(T, grad):
    """(3, 3) body-axis gradient ``G_b = T G_e T^T`` of the earth-axis ``grad`` [1/s], as
    scalar loops (the products in the order of ``(T @ grad) @ T.T``)."""
    tg = np.empty((3, 3))
    G_b = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            tg[i, j] = T[i, 0] * grad[0, j] + T[i, 1] * grad[1, j] + T[i, 2] * grad[2, j]
    for i in range(3):
        for j in range(3):
            G_b[i, j] = tg[i, 0] * T[j, 0] + tg[i, 1] * T[j, 1] + tg[i, 2] * T[j, 2]
    return G_b


@compile_kernel(inline="always")
def _attitude_matrix(cf, sf, ct, st, cp, sp):
    """(3, 3) earth-to-body rotation ``T`` from the cosines and sines of phi, theta, psi."""
    T = np.empty((3, 3))
    T[0, 0] = ct * cp
    T[0, 1] = ct * sp
    T[0, 2] = -st
    T[1, 0] = sf * st * cp - cf * sp
    T[1, 1] = sf * st * sp + cf * cp
    T[1, 2] = sf * ct
    T[2, 0] = cf * st * cp + sf * sp
    T[2, 1] = cf * st * sp - sf * cp
    T[2, 2] = cf * ct
    return T


@compile_kernel(inline="always")
def _coefficients(alpha, beta, rates_hat, V, u_in, G_b, aero, shear_c, shear_d, controls, body):
    """(6,) force and moment coefficients: the alpha polynomials of the columns, the
    controls and the shear increments (``rates_hat`` the tuple ``p_hat, q_hat, r_hat``)."""
    p_hat, q_hat, r_hat = rates_hat
    n_ctl = controls.shape[2]
    K = aero.shape[0] - 1
    da = alpha - body[6]
    c = np.empty(6)
    col = np.empty(5)
    inc_row = np.zeros(6)
    for i in range(6):
        for j in range(5):
            s = aero[K, i, j]
            for k in range(K - 1, -1, -1):
                s = s * da + aero[k, i, j]
            col[j] = s
        ci = col[0] + col[1] * beta + col[2] * p_hat + col[3] * q_hat + col[4] * r_hat
        for j in range(n_ctl):
            s = controls[K, i, j]
            for k in range(K - 1, -1, -1):
                s = s * da + controls[k, i, j]
            ci += s * (u_in[j] - body[26 + j])
        if aero[0, i, 6] != 0.0:
            inc = 0.0
            for k in range(9):
                inc += (alpha * shear_c[i, k] + shear_d[i, k]) * G_b[k // 3, k % 3]
            inc_row[i] = inc * aero[0, i, 5] / (2.0 * V)
            if aero[0, i, 6] == 1.0:
                ci += inc_row[i]
        c[i] = ci
    if aero[0, 3, 6] == 2.0:
        # the paper's terms: the rolling moment about the stability x axis, in body axes
        ca_, sa_ = math.cos(alpha), math.sin(alpha)
        roll_s = ca_ * inc_row[3] + sa_ * inc_row[5]
        c[3] += ca_ * roll_s
        c[5] += sa_ * roll_s
    return c


@compile_kernel(inline="always")
def _body_force(c, qs, alpha, beta):
    """Body-axis aerodynamic force ``(fx, fy, fz)`` [N] of the coefficients ``c`` (6,) at
    dynamic pressure times area ``qs`` [N]: drag along the wind."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    # F = C_L l_hat + a u_hat + b y_b (lateral.aerodynamics.body_force): drag along the wind
    a_u = -(c[1] + c[2] * sb) / (cb * cb)
    b_y = (c[2] + c[1] * sb) / (cb * cb)
    fx_b = qs * (c[0] * sa + a_u * ca * cb)
    fy_b = qs * (a_u * sb + b_y)
    fz_b = qs * (-c[0] * ca + a_u * sa * cb)
    return fx_b, fy_b, fz_b


@compile_kernel(inline="always")
def _translation(x, T, force, thrust, vel, grad, rate, body, out):
    """``out[0:6]``: the inertial velocity (earth axes) and the body-axis acceleration
    ``(du, dv, dw)`` [m/s^2], with the wind's inertial term when ``body[7]`` is set."""
    u, v, w = x[3], x[4], x[5]
    p, q, r = x[6], x[7], x[8]
    fx_b, fy_b, fz_b = force
    mass, g = body[0], body[2]
    # inertial velocity, earth axes
    vi0 = T[0, 0] * u + T[1, 0] * v + T[2, 0] * w + vel[0]
    vi1 = T[0, 1] * u + T[1, 1] * v + T[2, 1] * w + vel[1]
    vi2 = T[0, 2] * u + T[1, 2] * v + T[2, 2] * w + vel[2]
    out[0], out[1], out[2] = vi0, vi1, vi2
    du = fx_b / mass + T[0, 2] * g - (q * w - r * v) + thrust / mass
    dv = fy_b / mass + T[1, 2] * g - (r * u - p * w)
    dw = fz_b / mass + T[2, 2] * g - (p * v - q * u)
    if body[7] != 0.0:
        a0 = grad[0, 0] * vi0 + grad[0, 1] * vi1 + grad[0, 2] * vi2 + rate[0]
        a1 = grad[1, 0] * vi0 + grad[1, 1] * vi1 + grad[1, 2] * vi2 + rate[1]
        a2 = grad[2, 0] * vi0 + grad[2, 1] * vi1 + grad[2, 2] * vi2 + rate[2]
        du -= T[0, 0] * a0 + T[0, 1] * a1 + T[0, 2] * a2
        dv -= T[1, 0] * a0 + T[1, 1] * a1 + T[1, 2] * a2
        dw -= T[2, 0] * a0 + T[2, 1] * a1 + T[2, 2] * a2
    out[3], out[4], out[5] = du, dv, dw


@compile_kernel(inline="always")
def _rotation(p, q, r, moment, pitch_thrust, body, out):
    """``out[6:9]``: the angular acceleration from ``J omega_dot = M - omega x (J omega)``,
    ``moment`` the aerodynamic ``(L, M, N)`` [N m], ``pitch_thrust`` the thrust's [N m]."""
    l_b, m_b, n_b = moment
    J = body[17:26]
    j_inv = body[8:17]
    h0 = J[0] * p + J[1] * q + J[2] * r
    h1 = J[3] * p + J[4] * q + J[5] * r
    h2 = J[6] * p + J[7] * q + J[8] * r
    m0 = l_b - (q * h2 - r * h1)
    m1 = m_b + pitch_thrust - (r * h0 - p * h2)
    m2 = n_b - (p * h1 - q * h0)
    out[6] = j_inv[0] * m0 + j_inv[1] * m1 + j_inv[2] * m2
    out[7] = j_inv[3] * m0 + j_inv[4] * m1 + j_inv[5] * m2
    out[8] = j_inv[6] * m0 + j_inv[7] * m1 + j_inv[8] * m2


@compile_kernel()
def plant_derivative(x, u_in, vel, grad, rate, aero, shear_c, shear_d, controls, body):
    """(12,) rigid-body state derivative (as ``lateral.rigid_body.state_derivative``).

    ``aero`` (K + 1, 6, 7): the alpha polynomials of the columns value, d/dbeta, d/dp_hat,
    d/dq_hat, d/dr_hat (in ``alpha - alpha0``), then the row length and the shear mask (1:
    the row takes its shear increment; 2: rows C_l and C_n make the paper's stability-axis
    rolling moment, :meth:`lateral.rigid_body.RigidBody.shear_projection`; both in
    ``aero[0]``); ``shear_c``, ``shear_d`` (6, 9);
    ``controls`` (K + 1, 6, n) the alpha polynomials of the control derivatives;
    ``body`` (27 + n,): mass, rho, g, S, b, cbar, alpha0, wind_inertia, the inverse inertia
    and the inertia (row-major 3x3 each), the control datum, the thrust line's offset below
    the c.g.; see :func:`pack_body`.
    """
    out = np.empty(12)
    phi, theta, psi = x[9], x[10], x[11]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    T = _attitude_matrix(cf, sf, ct, st, cp, sp)
    u, v, w = x[3], x[4], x[5]
    p, q, r = x[6], x[7], x[8]
    V = math.sqrt(u * u + v * v + w * w)
    alpha = math.atan2(w, u)
    beta = math.asin(v / V)
    S, b, cbar = body[3], body[4], body[5]
    qbar = 0.5 * body[1] * V * V
    G_b = body_gradient(T, grad)
    rates_hat = (b * p / (2.0 * V), cbar * q / (2.0 * V), b * r / (2.0 * V))
    c = _coefficients(alpha, beta, rates_hat, V, u_in, G_b, aero, shear_c, shear_d, controls, body)
    qs = qbar * S
    force = _body_force(c, qs, alpha, beta)
    n_ctl = controls.shape[2]
    thrust = u_in[n_ctl]
    _translation(x, T, force, thrust, vel, grad, rate, body, out)
    moment = (qs * b * c[3], qs * cbar * c[4], qs * b * c[5])
    _rotation(p, q, r, moment, body[26 + n_ctl] * thrust, body, out)
    tt = st / ct
    out[9] = p + (q * sf + r * cf) * tt
    out[10] = q * cf - r * sf
    out[11] = (q * sf + r * cf) / ct
    return out


def pack_body(body) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Flat arrays of a :class:`lateral.rigid_body.RigidBody` for :func:`plant_derivative`:
    ``aero`` (K + 1, 6, 7), ``shear_c``, ``shear_d`` (6, 9), ``controls`` (K + 1, 6, n),
    ``body`` (27 + n,)."""
    a = body.aero
    aero = np.zeros((a.poly.shape[0], 6, 7))
    aero[:, :, :5] = a.poly[:, :, :5]
    aero[0, :, 5] = a.row_lengths
    # shear mask: 1 the row takes its increment, 2 the paper's stability-axis roll
    aero[0, list(body.shear_rows), 6] = 2.0 if body.terms == "paper" else 1.0
    n = len(a.control_names)
    vec = np.zeros(27 + n)
    vec[:8] = (
        body.mass,
        body.rho,
        body.g,
        a.S,
        a.b,
        a.cbar,
        a.alpha0,
        1.0 if body.wind_inertia else 0.0,
    )
    vec[8:17] = np.asarray(body._inertia_inv).reshape(9)
    vec[17:26] = np.asarray(body.inertia).reshape(9)
    vec[26 : 26 + n] = a.control_datum
    vec[26 + n] = body.thrust_offset
    return (
        aero,
        np.ascontiguousarray(a.shear_C),
        np.ascontiguousarray(a.shear_D),
        np.ascontiguousarray(a.poly[:, :, 5:]),
        vec,
    )


@compile_kernel(inline="always")
def loop_derivative(z, vel, grad, rate, aero, shear_c, shear_d, controls, body, fcs, gain, idx):
    """(18,) closed-loop derivative of the extended state (see
    :meth:`studies.simulation.integrate.ClosedLoop.derivative`).

    ``fcs`` (55+n_in,): see :func:`pack_fcs`; ``gain`` (4, 17); ``idx`` (3,) int, surface
    columns of the inputs.
    """
    cmd = loop_commands(z, fcs, gain)
    n_in = controls.shape[2] + 1
    u_in = np.empty(n_in)
    for k in range(n_in):
        u_in[k] = fcs[40 + k]
    for k in range(3):
        u_in[idx[k]] = z[12 + k]
    u_in[n_in - 1] = z[15]
    out = np.empty(18)
    xp = plant_derivative(z, u_in, vel, grad, rate, aero, shear_c, shear_d, controls, body)
    for k in range(12):
        out[k] = xp[k]
    tau_s, tau_t = fcs[35], fcs[36]
    for k in range(3):
        d = (cmd[k] - z[12 + k]) / tau_s
        lim = fcs[32 + k]
        out[12 + k] = min(max(d, -lim), lim)
    out[15] = (cmd[3] - z[15]) / tau_t
    e0, e1, e2 = z[0] - fcs[17], z[1] - fcs[18], z[2] - fcs[19]
    out[16] = fcs[23] * e0 + fcs[24] * e1 + fcs[25] * e2
    out[17] = fcs[26] * e0 + fcs[27] * e1 + fcs[28] * e2
    return out


@compile_kernel()
def loop_commands(z, fcs, gain):
    """(4,) FCS commands after the position limits."""
    xi = np.empty(17)
    for k in range(9):
        xi[k] = z[3 + k] - fcs[k]
    for k in range(4):
        xi[9 + k] = z[12 + k] - fcs[9 + k]
    e0, e1, e2 = z[0] - fcs[17], z[1] - fcs[18], z[2] - fcs[19]
    xi[13] = fcs[23] * e0 + fcs[24] * e1 + fcs[25] * e2
    xi[14] = fcs[26] * e0 + fcs[27] * e1 + fcs[28] * e2
    xi[15] = z[16]
    xi[16] = z[17]
    cmd = np.empty(4)
    for i in range(4):
        s = fcs[9 + i]
        for j in range(17):
            s -= gain[i, j] * xi[j]
        cmd[i] = s
    for k in range(3):
        cmd[k] = min(max(cmd[k], fcs[13 + k]), fcs[29 + k])
    cmd[3] = min(max(cmd[3], 0.0), fcs[16])
    return cmd


def pack_fcs(loop) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flat arrays of a :class:`studies.simulation.integrate.ClosedLoop`: ``fcs`` vector,
    gain (4, 17), surface index (3,).

    Layout of ``fcs``: 0-8 trim motion states, 9-12 trim commands, 13-15 lower surface
    limits, 16 largest thrust, 17-19 path origin, 20-28 path rows (3x3, row-major),
    29-31 upper surface limits, 32-34 rate limits, 35 servo time constant, 36 thrust time
    constant, 37-39 unused, 40- trim inputs (controls..., thrust).
    """
    f = loop.fcs
    vec = np.zeros(40 + loop.inputs0.size)
    vec[0:9] = f.x_trim
    vec[9:13] = f.nu0
    vec[13:16] = loop.lower
    vec[16] = loop.t_max
    vec[17:20] = loop.origin
    vec[20:29] = np.asarray(loop.rows).reshape(9)
    vec[29:32] = loop.upper
    vec[32:35] = loop.rate
    vec[35] = loop.tau_s
    vec[36] = loop.tau_t
    vec[40:] = loop.inputs0
    return vec, np.ascontiguousarray(f.K, dtype=np.float64), np.array(loop.idx, dtype=np.int64)


def _rk4_signature() -> tuple:
    """The one argument-type signature of :func:`rk4_block` (read-only C arrays: writable
    ones are accepted too), or none without numba."""
    if not HAVE_NUMBA:  # pragma: no cover
        return ()
    from numba import types

    def ro(ndim, dtype=types.float64):
        return types.Array(dtype, ndim, "C", readonly=True)

    return (
        (ro(1), types.float64, types.int64, ro(3), ro(3), ro(4), ro(3), ro(3), ro(2), ro(2),
         ro(3), ro(1), ro(1), ro(2), ro(1, types.int64)),
    )  # fmt: skip


#: Argument types of :func:`rk4_block` (z0, dt, n, pos_hat, vel, grad, rate, the five
#: arrays of :func:`pack_body`, the three of :func:`pack_fcs`): compiled for these only.
RK4_SIGNATURES = _rk4_signature()


@compile_kernel(*RK4_SIGNATURES)
def rk4_block(z0, dt, n, pos_hat, vel, grad, rate, aero, shear_c, shear_d, controls, body, fcs,
              gain, idx):  # fmt: skip
    """Integrate ``n`` RK4 steps from ``z0`` with the stage winds sampled at ``pos_hat``
    (n, 4, 3) (``vel`` (n, 4, 3), ``grad`` (n, 4, 3, 3), ``rate`` (n, 4, 3)).

    Returns ``Z`` (n + 1, 18) and the stage positions used ``pos`` (n, 4, 3).
    """
    Z = np.empty((n + 1, 18))
    pos = np.empty((n, 4, 3))
    z = np.empty(18)
    for i in range(18):
        Z[0, i] = z0[i]
        z[i] = z0[i]
    coef = (0.0, 0.5, 0.5, 1.0)
    ks = np.empty((4, 18))
    zs = np.empty(18)
    w = np.empty(3)
    h6 = dt / 6.0
    for k in range(n):
        for s in range(4):
            c = coef[s] * dt
            for i in range(18):
                zs[i] = z[i] if s == 0 else z[i] + c * ks[s - 1, i]
            for i in range(3):
                pos[k, s, i] = zs[i]
            for i in range(3):
                w[i] = vel[k, s, i]
                for j in range(3):
                    w[i] += grad[k, s, i, j] * (zs[j] - pos_hat[k, s, j])
            d = loop_derivative(
                zs, w, grad[k, s], rate[k, s], aero, shear_c, shear_d, controls, body, fcs,
                gain, idx,
            )  # fmt: skip
            for i in range(18):
                ks[s, i] = d[i]
        for i in range(18):
            z[i] = z[i] + h6 * (((ks[0, i] + 2.0 * ks[1, i]) + 2.0 * ks[2, i]) + ks[3, i])
            Z[k + 1, i] = z[i]
    return Z, pos


def _batch_signature() -> tuple:
    """The one signature of :func:`plant_derivatives`: the states, inputs and winds
    writable C arrays and the rest read-only, so that every row it passes to
    :func:`plant_derivative` has the types :func:`rk4_block` gives it (one compilation of
    the derivative for both), or none without numba."""
    if not HAVE_NUMBA:  # pragma: no cover
        return ()
    from numba import types

    def arr(ndim, readonly):
        return types.Array(types.float64, ndim, "C", readonly=readonly)

    rw, ro = (lambda n: arr(n, False)), (lambda n: arr(n, True))
    return ((rw(2), rw(2), rw(2), ro(3), ro(2), ro(3), ro(2), ro(2), ro(3), ro(1)),)


@compile_kernel(*_batch_signature())
def plant_derivatives(X, U, vel, grad, rate, aero, shear_c, shear_d, controls, body):
    """(m, 12) rigid-body derivatives of m states (one wind sample and input row each):
    :func:`plant_derivative` row by row. The path-stability check's one compiled loop (its
    central differences and its paired flights), prepared with :func:`rk4_block` in one
    process so that the derivative is compiled once for both (issue 25)."""
    out = np.empty_like(X)
    for i in range(X.shape[0]):
        d = plant_derivative(X[i], U[i], vel[i], grad[i], rate[i], aero, shear_c, shear_d,
                             controls, body)  # fmt: skip
        for j in range(12):  # (a scalar loop: an array assignment cost 2.3 s more to compile)
            out[i, j] = d[j]
    return out


def batch_derivatives(X, U, vel, grad, rate, packed) -> np.ndarray:
    """(m, 12) :func:`plant_derivatives` of any float arrays of those shapes and the five of
    :func:`pack_body` (``packed``): the kernel prepared (from the cache, or compiled, once
    per process), each array passed as a writable C-contiguous float64 one (a copy only
    where it is not one: a read-only array in the declared signature, such as a frozen
    result's, would be a numba TypeError)."""
    prepare(plant_derivatives)
    arrays = (X, U, vel, grad, rate)
    parts = (np.require(a, dtype=np.float64, requirements=("C", "W")) for a in arrays)
    return plant_derivatives(*parts, *packed)


#: The kernels of this module with signatures, for :func:`aero.compiled.prepare`.
KERNELS = (rk4_block, plant_derivatives)
