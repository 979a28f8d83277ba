"""Vortex-lattice solution in sheared, rotating flow, and the wind-shear coefficients.

Stage 3-4 of the pipeline (geometry -> lattice -> *solution -> coefficients*).

Axes and units
--------------
Body axes (x forward, y right, z down), origin at the moment reference point r_ref, SI
units, radians. Moments are about r_ref: C_l positive right wing down, C_m nose up, C_n
nose right. C_L and C_D are normal to and along the free stream: with the airplane's
velocity direction ``u_hat = (cos a cos b, sin b, sin a cos b)`` (relative to the air at
r_ref), ``C_D = -F . u_hat / (q S)`` and ``C_L = F . (sin a, 0, -cos a) / (q S)``.

Flow model (Vicroy 1989, Eqs. 1-3, with exact tangency)
-------------------------------------------------------
Relative air velocity at body point r (from r_ref):

    V_rel(r) = -U u_hat + w_0 + G_b r - Omega x r,

with G_b[i, j] = du_i/dx_j [1/s] the body-axis wind gradient, Omega = (p, q, r) [rad/s]
and w_0 an optional uniform wind [m/s]. Flow tangency at every control point,

    n_i . (V_rel(cp_i) + sum_j Gamma_j w_ij) = 0,

gives A Gamma = -n . V_rel(cp), with A_ij = n_i . w_ij and w_ij the velocity at cp_i of
horseshoe j per unit circulation (legs along -x, so A does not depend on alpha or beta).

Prandtl-Glauert
---------------
With beta_PG = sqrt(1 - M^2) the influence velocities w_ij are those of the
incompressible lattice stretched to x / beta_PG, with their x component divided by
beta_PG (the linearised compressible potential phi(x, y, z) = phi_inc(x / beta_PG, y, z)).
Forces use the physical circulations and bound vectors; in two dimensions this gives the
Prandtl-Glauert lift slope 2 pi / beta_PG, and the 3-D result agrees with Goethert's rule
(AVL treats compressibility the same way).

Forces
------
Kutta-Joukowski on every bound segment l_k = b_k - a_k at its midpoint m_k:

    F_k = rho Gamma_k (V_k x l_k),   V_k = V_rel(m_k) + sum_j Gamma_j w'_kj,

with w'_kj the induced velocity of horseshoe j at m_k (trailing legs included, the bound
segment k itself excluded). Total moment M = sum_k m_k x F_k about r_ref. The induced drag
is the near-field (Kutta-Joukowski) value.

Derivatives
-----------
F is bilinear in (onset, Gamma), so the derivative with respect to any parameter s at zero
perturbation is exact from the linear solve:

    dF_k = rho [dGamma_k (V_0k x l_k) + Gamma_0k ((dV_rel(m_k) + sum_j dGamma_j w'_kj) x l_k)].

A control changes the normals (dn = gain * hinge x n), hence A; its circulation derivative
is dGamma = A^-1 (-dn . (V_rel + v_ind)(cp)), the induced part using the rows of w_ij on the
flap. All right-hand sides use one LU factorisation of A, in two triangular-solve calls
(the control right-hand sides need the circulations of the three uniform onsets).

Cost and memory
---------------
The kernel is evaluated twice (control points, then bound midpoints), chunk by chunk (see
:mod:`aero.vortex`), and only at half the points for a mirror-symmetric lattice. Memory is
one n x n matrix (A, factored in place) plus, per control, the rows of the kernel on its
flap; ``benchmarks/bench_lattice.py`` times the stages against a bare LU.

References
----------
D. D. Vicroy, "Effect of Spatial Wind Gradients on Airplane Aerodynamics", J. Aircraft 26,
1989 (Eqs. 1-11). J. Katz and A. Plotkin, *Low-Speed Aerodynamics*, 2nd ed., 2001, Ch. 12.
M. Drela and H. Youngren, *AVL 3.36 User Primer*, MIT, 2017.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from aero.checks import finite_number
from aero.coefficients import ROWS, AeroCoefficients, Reference
from aero.errors import FlowConditionError
from aero.geometry import Aircraft
from aero.lattice import Lattice, build_lattice
from aero.vortex import CHUNK_BYTES, horseshoe_components, row_chunks

#: Angle-of-attack range [deg] outside which a FlowConditionWarning is issued (linear theory).
ALPHA_LINEAR_RANGE_DEG = (-5.0, 15.0)
#: Largest shear velocity over the airplane, |G|_2 r_max / U, before a warning [-].
SHEAR_VELOCITY_LIMIT = 0.1
#: Number of angles of attack of the least-squares line C alpha + D (Eq. 10).
N_FIT = 11

# Column layout of the unit right-hand sides: uniform onset e_x, e_y, e_z; rotations
# Omega = e_x, e_y, e_z; gradients G[i, j] = 1 in row-major order (COLUMNS).
_N_UNIFORM = 3
_N_BASE = 3 + 3 + 9


class FlowConditionWarning(UserWarning):
    """A flow condition is legal but outside what linear lattice theory covers well."""


def _finite(value, name: str, unit: str) -> float:
    return finite_number(value, name, unit, FlowConditionError)


def _check_condition(alpha, beta, mach, U) -> tuple[float, float, float, float]:
    alpha = _finite(alpha, "alpha", "rad")
    beta = _finite(beta, "beta", "rad")
    mach = _finite(mach, "mach", "-")
    U = _finite(U, "airspeed U", "m/s")
    if abs(beta) >= 0.5 * math.pi:
        raise FlowConditionError(f"|beta| must be < 90 deg, got {math.degrees(beta):.6g} deg")
    if not 0.0 <= mach < 1.0:
        raise FlowConditionError(f"mach must be in [0, 1) for Prandtl-Glauert, got {mach}")
    if U <= 0.0:
        raise FlowConditionError(f"airspeed U must be > 0 m/s, got {U} m/s")
    return alpha, beta, mach, U


def _warn_alpha(alpha: float, what: str = "alpha") -> None:
    lo, hi = ALPHA_LINEAR_RANGE_DEG
    deg = math.degrees(alpha)
    if not lo <= deg <= hi:
        warnings.warn(
            f"{what} = {deg:.4g} deg is outside the linear range {lo:g}..{hi:g} deg of "
            "vortex-lattice theory",
            FlowConditionWarning,
            stacklevel=3,
        )


def _u_hat(alpha: float, beta: float) -> np.ndarray:
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    return np.array([ca * cb, sb, sa * cb])


def _unit_onsets(points: np.ndarray) -> np.ndarray:
    """(n, 15, 3) onset velocities of the unit right-hand sides at ``points`` (body)."""
    n = points.shape[0]
    out = np.zeros((n, _N_BASE, 3))
    eye = np.eye(3)
    for c in range(3):
        out[:, c, :] = eye[c]
        out[:, 3 + c, :] = -np.cross(eye[c], points)
    for i in range(3):
        for j in range(3):
            out[:, 6 + 3 * i + j, i] = points[:, j]
    return out


def _beta_pg(mach: float) -> float:
    return math.sqrt(1.0 - mach * mach)


_MIRROR = np.array([1.0, -1.0, 1.0])


def _target_chunks(lattice: Lattice, symmetric: bool, max_bytes: int):
    """Chunks of target indices evaluated directly, with their mirror images (or None).

    With ``symmetric`` (and a mirror-symmetric lattice) only one panel of every mirror pair
    is a direct target: horseshoe k' (the mirror image of k, a -> b reversed) induces at the
    mirror image P' of P the mirror image of what k induces at P, w(P', k') = M w(P, k),
    M = diag(1, -1, 1), so the rows of the mirror targets are M times permuted rows.
    """
    n = lattice.n_panels
    use = symmetric and lattice.mirror_plane is not None
    mi = lattice.mirror_index
    primary = np.nonzero(mi > np.arange(n))[0] if use else np.arange(n)
    for sl in row_chunks(primary.size, n, max_bytes):
        idx = primary[sl]
        yield idx, (mi[idx] if use else None)


def _normal_rows(vec: np.ndarray, wx, wy, wz) -> np.ndarray:
    """vec[r] . w[r, :] for (m, 3) vectors and three (m, n) velocity components."""
    out = wx * vec[:, 0:1]
    out += wy * vec[:, 1:2]
    out += wz * vec[:, 2:3]
    return out


def influence_matrix(
    lattice: Lattice,
    normals: np.ndarray,
    *,
    mach: float = 0.0,
    flap_rows: tuple[tuple[np.ndarray, np.ndarray], ...] = (),
    symmetric: bool = True,
    max_bytes: int = CHUNK_BYTES,
) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """Normal-wash influence matrix A_ij = n_i . w_ij at the control points.

    Parameters
    ----------
    lattice : Lattice
    normals : (n, 3) array
        Unit normals at the control points (deflected or not).
    mach : float
        Prandtl-Glauert Mach number.
    flap_rows : tuple of (rows, vectors)
        For each pair, ``rows`` (m,) int and ``vectors`` (m, 3): also return
        B[r, j] = vectors[r] . w_{rows[r], j} (used for control derivatives).
    symmetric : bool
        Use the mirror symmetry of the lattice (if it has one, ``Lattice.mirror_plane``)
        to evaluate the Biot-Savart kernel at half the control points. Any normals are
        allowed (deflected controls break the symmetry of A, not that of the kernel).
    max_bytes : int
        Size of one (rows, n) temporary of the chunked evaluation.

    Returns
    -------
    A : (n, n) array [1/m]
    B : tuple of (m, n) arrays [1/m], one per ``flap_rows`` entry
    """
    cp = lattice.control_points
    a, b = lattice.bound_a, lattice.bound_b
    n = lattice.n_panels
    mi = lattice.mirror_index
    beta_pg = _beta_pg(mach)
    A = np.empty((n, n))
    B = tuple(np.empty((rows.size, n)) for rows, _ in flap_rows)
    where = []
    for rows, _ in flap_rows:
        pos = np.full(n, -1)
        pos[rows] = np.arange(rows.size)
        where.append(pos)
    for idx, midx in _target_chunks(lattice, symmetric, max_bytes):
        w = horseshoe_components(cp[idx], a, b, core=lattice.core, beta_pg=beta_pg)
        A[idx] = _normal_rows(normals[idx], *w)
        if midx is not None:
            A[midx] = _normal_rows(normals[midx] * _MIRROR, *w)[:, mi]
        for (_, vec), out, pos in zip(flap_rows, B, where, strict=True):
            loc = np.nonzero(pos[idx] >= 0)[0]
            if loc.size:
                r = pos[idx[loc]]
                out[r] = _normal_rows(vec[r], *(c[loc] for c in w))
            if midx is None:
                continue
            loc = np.nonzero(pos[midx] >= 0)[0]
            if loc.size:
                r = pos[midx[loc]]
                out[r] = _normal_rows(vec[r] * _MIRROR, *(c[loc] for c in w))[:, mi]
    return A, B


def control_rows(
    lattice: Lattice, deflections: np.ndarray | None = None
) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """Per control: (indices of the panels it deflects, their dn/d(control) (m, 3) [1/rad]
    at ``deflections`` (n_controls,) [rad], zero if None), the ``flap_rows`` argument of
    :func:`influence_matrix`."""
    if deflections is None:
        dn = lattice.normal_derivatives
    else:
        dn = lattice.deflected_normal_derivatives(deflections)
    out = []
    for k in range(lattice.n_controls):
        rows = np.nonzero(lattice.control_gains[k])[0]
        out.append((rows, dn[k, rows]))
    return tuple(out)


def midpoint_velocities(
    lattice: Lattice,
    gammas: np.ndarray,
    *,
    mach: float = 0.0,
    symmetric: bool = True,
    max_bytes: int = CHUNK_BYTES,
) -> np.ndarray:
    """Induced velocities at the bound midpoints for circulation columns ``gammas``.

    Parameters
    ----------
    lattice : Lattice
    gammas : (n, K) array [m^2/s]
    mach : float
    symmetric : bool
        Use the lattice's mirror symmetry (see :func:`influence_matrix`).

    Returns
    -------
    (n, K, 3) array [m/s]
        Velocity at each midpoint (own bound segment excluded), per column, computed chunk
        by chunk as three matrix products (never holding an (n, n, 3) array).
    """
    mid = lattice.bound_midpoints
    n = lattice.n_panels
    g = np.asarray(gammas, dtype=np.float64).reshape(n, -1)
    g_mirror = g[lattice.mirror_index] if lattice.mirror_plane is not None else None
    out = np.empty((n, g.shape[1], 3))
    beta_pg = _beta_pg(mach)
    for idx, midx in _target_chunks(lattice, symmetric, max_bytes):
        w = horseshoe_components(
            mid[idx],
            lattice.bound_a,
            lattice.bound_b,
            core=lattice.core,
            beta_pg=beta_pg,
            skip_bound=idx,
        )
        for c in range(3):
            out[idx, :, c] = w[c] @ g
        if midx is not None:
            # the mirror of the own bound is the mirror target's own bound: skipped as well
            for c in range(3):
                out[midx, :, c] = _MIRROR[c] * (w[c] @ g_mirror)
    return out


@dataclass(frozen=True)
class SpanLoading:
    """Spanwise loading of a solution, strip by strip.

    Attributes
    ----------
    y, z : (n_strips,) arrays [m], body axes
        Strip centre (quarter chord at mid-strip).
    cl_c : (n_strips,) array [m]
        Section lift coefficient times chord: the strip force component normal to the free
        stream and to the strip's span axis (positive along the strip's normal side),
        divided by q and by the strip width.
    chord, width : (n_strips,) arrays [m]
    surface_index : (n_strips,) int array
    """

    y: np.ndarray
    z: np.ndarray
    cl_c: np.ndarray
    chord: np.ndarray
    width: np.ndarray
    surface_index: np.ndarray

    def __post_init__(self):
        for name in ("y", "z", "cl_c", "chord", "width"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        arr = np.array(self.surface_index, dtype=np.int64)
        arr.setflags(write=False)
        object.__setattr__(self, "surface_index", arr)


@dataclass(frozen=True)
class LatticeSolution:
    """Circulations and forces of a lattice at one full flow condition.

    Attributes
    ----------
    lattice : Lattice
    alpha, beta : float [rad]
    mach, U [m/s], rho [kg/m^3] : float
    gamma : (n,) array [m^2/s]
        Horseshoe circulations (positive right-handed about a -> b).
    forces : (n, 3) array [N], body axes
        Kutta-Joukowski force on each bound segment.
    force, moment : (3,) arrays [N], [N m], body axes, moment about r_ref
    coefficients : (6,) array
        C_L, C_D, C_Y, C_l, C_m, C_n (order of aero.coefficients.ROWS).
    C_X, C_Z : float
        Body-axis force coefficients (x forward, z down).
    """

    lattice: Lattice
    alpha: float
    beta: float
    mach: float
    U: float
    rho: float
    gamma: np.ndarray
    forces: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    coefficients: np.ndarray
    C_X: float
    C_Z: float

    def __post_init__(self):
        for name in ("gamma", "forces", "force", "moment", "coefficients"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def coefficient(self, name: str) -> float:
        """One of ROWS by name, e.g. ``"C_l"``."""
        if name not in ROWS:
            raise KeyError(f"unknown coefficient {name!r}; valid: {', '.join(ROWS)}")
        return float(self.coefficients[ROWS.index(name)])

    def strip_loading(self) -> SpanLoading:
        """Spanwise loading c_l c of every strip (for plots); see :class:`SpanLoading`."""
        lat = self.lattice
        q = 0.5 * self.rho * self.U**2
        f_strip = np.zeros((lat.n_strips, 3))
        np.add.at(f_strip, lat.strip_index, self.forces)
        u_hat = _u_hat(self.alpha, self.beta)
        lift_dir = np.cross(lat.strip_span_axes, u_hat)
        lift_dir /= np.linalg.norm(lift_dir, axis=1)[:, None]
        lift_dir *= np.sign(np.sum(lift_dir * lat.strip_normals, axis=1))[:, None]
        surf = np.zeros(lat.n_strips, dtype=np.int64)
        surf[lat.strip_index] = lat.surface_index
        return SpanLoading(
            y=lat.strip_centres[:, 1],
            z=lat.strip_centres[:, 2],
            cl_c=np.sum(f_strip * lift_dir, axis=1) / (q * lat.strip_widths),
            chord=lat.strip_chords,
            width=lat.strip_widths,
            surface_index=surf,
        )


def _coefficient_rows(F, moment, alpha, beta, ref: Reference, q: float) -> np.ndarray:
    """(..., 6) coefficients (ROWS) of body force F and moment M at fixed axes."""
    u_hat = _u_hat(alpha, beta)
    lift = np.array([math.sin(alpha), 0.0, -math.cos(alpha)])
    q_s = q * ref.S
    return np.stack(
        (
            F @ lift / q_s,
            -(F @ u_hat) / q_s,
            F[..., 1] / q_s,
            moment[..., 0] / (q_s * ref.b),
            moment[..., 1] / (q_s * ref.c),
            moment[..., 2] / (q_s * ref.b),
        ),
        axis=-1,
    )


def _deflection_vector(lattice: Lattice, deflections) -> np.ndarray:
    d = np.zeros(lattice.n_controls)
    if deflections is None:
        return d
    if not isinstance(deflections, Mapping):
        raise FlowConditionError(
            "deflections must be a mapping {control name: deflection [rad]}, "
            f"got {type(deflections).__name__}"
        )
    for name, value in deflections.items():
        if name not in lattice.control_names:
            valid = ", ".join(lattice.control_names) or "none"
            raise FlowConditionError(f"unknown control {name!r}; this lattice has: {valid}")
        d[lattice.control_names.index(name)] = _finite(value, f"deflection of {name}", "rad")
    return d


def solve(
    lattice: Lattice,
    *,
    alpha: float,
    beta: float = 0.0,
    p: float = 0.0,
    q: float = 0.0,
    r: float = 0.0,
    G_b=None,
    wind_b=None,
    deflections: Mapping[str, float] | None = None,
    mach: float | None = None,
    U: float = 1.0,
    rho: float = 1.0,
) -> LatticeSolution:
    """Solve the lattice at one full (nonlinear in the controls) flow condition.

    Parameters
    ----------
    lattice : Lattice
    alpha, beta : float [rad]
        Angle of attack and sideslip of the airplane relative to the air at r_ref.
    p, q, r : float [rad/s]
        Body rates about r_ref.
    G_b : (3, 3) array [1/s] or None
        Body-axis wind gradient, G[i, j] = du_i/dx_j, about r_ref.
    wind_b : (3,) array [m/s] or None
        Extra uniform wind, body axes (added to the relative air velocity). The axes of
        C_L and C_D stay those of (alpha, beta).
    deflections : mapping {control name: rad} or None
        Control variables; each rotates its panels' normals by gain * delta.
    mach : float or None
        Prandtl-Glauert Mach number (None: the aircraft's).
    U : float [m/s], > 0
    rho : float [kg/m^3], > 0

    Returns
    -------
    LatticeSolution

    Raises
    ------
    FlowConditionError
        NaN inputs, |beta| >= 90 deg, mach outside [0, 1), U <= 0, unknown control.

    Warns
    -----
    FlowConditionWarning
        alpha outside ALPHA_LINEAR_RANGE_DEG, or shear velocities |G|_2 r_max / U above
        SHEAR_VELOCITY_LIMIT over the lattice.

    Examples
    --------
    >>> from aero.geometry import Aircraft, Section, Surface
    >>> from aero.lattice import build_lattice
    >>> wing = Surface(name="wing", n_chord=2, n_span=8, y_duplicate=0.0,
    ...                sections=(Section([0, 0, 0], 1.0), Section([0, 4, 0], 1.0)))
    >>> lat = build_lattice(Aircraft("w", (wing,), S_ref=8.0, c_ref=1.0, b_ref=8.0))
    >>> G = np.zeros((3, 3)); G[2, 1] = 0.01    # w_y: downwash growing to the right
    >>> s = solve(lat, alpha=0.05, G_b=G)
    >>> bool(s.coefficient("C_l") > 0)          # right wing down
    True
    """
    mach = lattice.mach if mach is None else mach
    alpha, beta, mach, U = _check_condition(alpha, beta, mach, U)
    rho = _finite(rho, "density rho", "kg/m^3")
    if rho <= 0.0:
        raise FlowConditionError(f"density rho must be > 0 kg/m^3, got {rho} kg/m^3")
    omega = np.array([_finite(v, name, "rad/s") for v, name in ((p, "p"), (q, "q"), (r, "r"))])
    G = np.zeros((3, 3)) if G_b is None else np.array(G_b, dtype=np.float64)
    if G.shape != (3, 3) or not np.all(np.isfinite(G)):
        raise FlowConditionError(f"G_b must be a finite (3, 3) array in 1/s, got {G.tolist()}")
    w0 = np.zeros(3) if wind_b is None else np.array(wind_b, dtype=np.float64).reshape(-1)
    if w0.shape != (3,) or not np.all(np.isfinite(w0)):
        raise FlowConditionError(f"wind_b must be a finite 3-vector in m/s, got {w0.tolist()}")
    defl = _deflection_vector(lattice, deflections)
    _warn_alpha(alpha)
    if G_b is not None:
        r_max = float(np.max(np.linalg.norm(lattice.corners.reshape(-1, 3), axis=1)))
        ratio = float(np.linalg.norm(G, 2)) * r_max / U
        if ratio > SHEAR_VELOCITY_LIMIT:
            warnings.warn(
                f"shear velocity |G_b| r_max / U = {ratio:.3g} exceeds {SHEAR_VELOCITY_LIMIT}:"
                " the theory assumes small shear velocities",
                FlowConditionWarning,
                stacklevel=2,
            )

    def onset(points):
        return -U * _u_hat(alpha, beta) + w0 + points @ G.T - np.cross(omega, points)

    normals = lattice.deflected_normals(defl)
    A, _ = influence_matrix(lattice, normals, mach=mach)
    rhs = -np.sum(normals * onset(lattice.control_points), axis=1)
    gamma = scipy.linalg.solve(A, rhs)
    mid = lattice.bound_midpoints
    V = onset(mid) + midpoint_velocities(lattice, gamma[:, None], mach=mach)[:, 0, :]
    forces = rho * gamma[:, None] * np.cross(V, lattice.bound_vectors)
    F = forces.sum(axis=0)
    moment = np.cross(mid, forces).sum(axis=0)
    qdyn = 0.5 * rho * U * U
    ref = lattice.reference
    return LatticeSolution(
        lattice=lattice,
        alpha=alpha,
        beta=beta,
        mach=mach,
        U=U,
        rho=rho,
        gamma=gamma,
        forces=forces,
        force=F,
        moment=moment,
        coefficients=_coefficient_rows(F, moment, alpha, beta, ref, qdyn),
        C_X=float(F[0] / (qdyn * ref.S)),
        C_Z=float(F[2] / (qdyn * ref.S)),
    )


@dataclass(frozen=True)
class _LinearLattice:
    """Unit circulations and midpoint velocities of every right-hand side (U = rho = 1)."""

    lattice: Lattice
    gamma: np.ndarray  # (n, 15): uniform onsets, rotations, gradients
    gamma_ctl: np.ndarray  # (n, n_controls, 3): control derivative per uniform onset
    v_mid: np.ndarray  # (n, 15, 3)
    v_mid_ctl: np.ndarray  # (n, n_controls, 3, 3)
    onset_mid: np.ndarray  # (n, 15, 3)


def _linearise(lattice: Lattice, mach: float, deflections: np.ndarray) -> _LinearLattice:
    """Unit solutions of ``lattice`` at control variables ``deflections`` (n_controls,) [rad]:
    the normals and their control derivatives are those of the deflected state."""
    n = lattice.n_panels
    nc = lattice.n_controls
    normals = lattice.deflected_normals(deflections)
    flap = control_rows(lattice, deflections)
    A, B = influence_matrix(lattice, normals, mach=mach, flap_rows=flap)
    # A is C-contiguous: its transpose is Fortran-ordered, so LAPACK factors it in place
    # (no n x n copy); A x = b is then solved as (A^T)^T x = b (trans=1).
    lu = scipy.linalg.lu_factor(A.T, overwrite_a=True, check_finite=False)
    del A
    rhs = -np.einsum("nkc,nc->nk", _unit_onsets(lattice.control_points), normals)
    gamma = scipy.linalg.lu_solve(lu, rhs, trans=1, check_finite=False)
    rhs_ctl = np.zeros((n, nc, 3))
    for k, ((rows, vec), b_k) in enumerate(zip(flap, B, strict=True)):
        # -dn . (e_u + v_ind(Gamma_u)) for each uniform onset u
        rhs_ctl[rows, k, :] = -vec - b_k @ gamma[:, :_N_UNIFORM]
    gamma_ctl = scipy.linalg.lu_solve(lu, rhs_ctl.reshape(n, 3 * nc), trans=1, check_finite=False)
    gamma_ctl = gamma_ctl.reshape(n, nc, 3)
    v_all = midpoint_velocities(
        lattice, np.concatenate((gamma, gamma_ctl.reshape(n, 3 * nc)), axis=1), mach=mach
    )
    return _LinearLattice(
        lattice=lattice,
        gamma=gamma,
        gamma_ctl=gamma_ctl,
        v_mid=v_all[:, :_N_BASE],
        v_mid_ctl=v_all[:, _N_BASE:].reshape(n, nc, 3, 3),
        onset_mid=_unit_onsets(lattice.bound_midpoints),
    )


@dataclass(frozen=True)
class _Derivatives:
    """Body force/moment (U = rho = 1) at (alpha, beta) and their derivatives."""

    F: np.ndarray  # (3,)
    moment: np.ndarray  # (3,)
    d_force: np.ndarray  # (P, 3): alpha, beta, p, q, r, 9 gradients, controls
    d_moment: np.ndarray


def _derivatives(lin: _LinearLattice, alpha: float, beta: float, *, full: bool) -> _Derivatives:
    lat = lin.lattice
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    w0 = -np.array([ca * cb, sb, sa * cb])
    gu = lin.gamma[:, :_N_UNIFORM]
    vu = lin.v_mid[:, :_N_UNIFORM]
    gamma0 = gu @ w0
    v0 = w0 + np.einsum("nkc,k->nc", vu, w0)
    ell = lat.bound_vectors
    mid = lat.bound_midpoints
    v0_x_l = np.cross(v0, ell)
    forces0 = gamma0[:, None] * v0_x_l
    d_gamma = [lin.gamma[:, 3:_N_BASE]]
    d_vel = [lin.onset_mid[:, 3:_N_BASE] + lin.v_mid[:, 3:_N_BASE]]
    if full:
        dw = np.array([[sa * cb, 0.0, -ca * cb], [ca * sb, -cb, sa * sb]])  # -U du_hat/d(a, b)
        d_gamma.insert(0, gu @ dw.T)
        d_vel.insert(0, dw[None, :, :] + np.einsum("nkc,pk->npc", vu, dw))
        d_gamma.append(np.einsum("nku,u->nk", lin.gamma_ctl, w0))
        d_vel.append(np.einsum("nkuc,u->nkc", lin.v_mid_ctl, w0))
    d_g = np.concatenate(d_gamma, axis=1)
    d_v = np.concatenate(d_vel, axis=1)
    dforces = d_g[:, :, None] * v0_x_l[:, None, :] + gamma0[:, None, None] * np.cross(
        d_v, ell[:, None, :]
    )
    return _Derivatives(
        F=forces0.sum(axis=0),
        moment=np.cross(mid, forces0).sum(axis=0),
        d_force=dforces.sum(axis=0),
        d_moment=np.cross(mid[:, None, :], dforces).sum(axis=0),
    )


def _shear_matrix(der: _Derivatives, alpha, beta, ref: Reference, offset: int) -> np.ndarray:
    """(6, 9) shear coefficients C_X_s = (2U / l_X) dC_X/ds from derivative rows."""
    sl = slice(offset + 3, offset + 12)
    rows = _coefficient_rows(der.d_force[sl], der.d_moment[sl], alpha, beta, ref, 0.5)
    return (rows * (2.0 / ref.row_lengths)).T


def compute_coefficients(
    aircraft: Aircraft,
    *,
    alpha: float,
    beta: float = 0.0,
    mach: float | None = None,
    alpha_fit_deg: tuple[float, float] = (0.0, 10.0),
    n_chord: int | None = None,
    n_span: int | None = None,
    spacing: str | None = None,
    deflections: Mapping[str, float] | None = None,
) -> AeroCoefficients:
    """Aerodynamic and wind-shear coefficients of ``aircraft`` (Vicroy 1989, Eqs. 8-11).

    Parameters
    ----------
    aircraft : Aircraft
    alpha, beta : float [rad]
        Condition of ``shear``, ``rates``, ``alpha_beta``, ``controls`` and ``totals``.
    deflections : mapping {control name: rad} or None
        Control variables of the state at which *every* output is taken (shear matrix and
        its fit, rates, alpha/beta and control derivatives, totals), as :func:`solve`
        deflects them (each rotates its panels' normals by gain * delta about the hinge).
        None or an empty mapping: all controls at zero.
    mach : float or None
        Prandtl-Glauert Mach number (None: ``aircraft.mach``).
    alpha_fit_deg : (float, float) [deg]
        Range of the least-squares line ``C alpha + D`` through the exact shear
        coefficients at N_FIT equally spaced angles of attack (at ``beta``).
    n_chord, n_span, spacing
        Lattice overrides, see :func:`aero.lattice.build_lattice`.

    Returns
    -------
    AeroCoefficients
        ``shear[X, k] = (2U / l_X) dC_X/dG_k``, ``rates`` per p b/2U, q cbar/2U, r b/2U,
        ``alpha_beta`` per rad, ``controls`` per rad of control variable, all about r_ref,
        with C_L and C_D in the axes of the (alpha, beta) free stream held fixed (except
        the alpha/beta derivatives, which include the rotation of those axes).

    Raises
    ------
    FlowConditionError
        NaN inputs, |beta| >= 90 deg, mach outside [0, 1), a bad fitting range, an
        unknown control name in ``deflections``.

    Warns
    -----
    FlowConditionWarning
        alpha or the fitting range outside ALPHA_LINEAR_RANGE_DEG.

    Notes
    -----
    One LU factorisation of the influence matrix serves every right-hand side: the three
    uniform onsets (any alpha, beta is a combination of them), the three rotations, the
    nine gradient components and, per control, three more (one per uniform onset). The
    rate columns equal antisymmetric gradients: ``C_X_p = (l_X/b)(C_X_v_z - C_X_w_y)``,
    ``C_X_q = (l_X/cbar)(C_X_w_x - C_X_u_z)``, ``C_X_r = (l_X/b)(C_X_u_y - C_X_v_x)``.

    Examples
    --------
    >>> from aero.geometry import Aircraft, Section, Surface
    >>> wing = Surface(name="wing", n_chord=4, n_span=12, y_duplicate=0.0,
    ...                sections=(Section([0, 0, 0], 1.0), Section([0, 4, 0], 1.0)))
    >>> c = compute_coefficients(Aircraft("w", (wing,), S_ref=8.0, c_ref=1.0, b_ref=8.0),
    ...                          alpha=0.05)
    >>> round(c.derivative("C_L_alpha"), 2), round(c.derivative("C_l_p"), 2)
    (4.69, -0.55)
    >>> bool(c.C[3, 1] > 0)  # C_l_u_y grows with alpha: the right wing meets less air
    True
    """
    mach = aircraft.mach if mach is None else mach
    alpha, beta, mach, _ = _check_condition(alpha, beta, mach, 1.0)
    try:
        lo, hi = (float(v) for v in alpha_fit_deg)
    except (TypeError, ValueError) as exc:
        raise FlowConditionError(
            f"alpha_fit_deg must be two numbers in deg, got {alpha_fit_deg!r}"
        ) from exc
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise FlowConditionError(
            f"alpha_fit_deg must be finite with low < high in deg, got ({lo}, {hi})"
        )
    _warn_alpha(alpha)
    _warn_alpha(math.radians(lo), "alpha_fit_deg low end")
    _warn_alpha(math.radians(hi), "alpha_fit_deg high end")

    lattice = build_lattice(aircraft, n_chord=n_chord, n_span=n_span, spacing=spacing)
    defl = _deflection_vector(lattice, deflections)
    ref = lattice.reference
    lin = _linearise(lattice, mach, defl)
    der = _derivatives(lin, alpha, beta, full=True)
    q = 0.5
    totals = _coefficient_rows(der.F, der.moment, alpha, beta, ref, q)
    rows = _coefficient_rows(der.d_force, der.d_moment, alpha, beta, ref, q)  # (P, 6)
    # alpha/beta: the C_L, C_D axes turn with the free stream
    dlift = np.array([[math.cos(alpha), 0.0, math.sin(alpha)], [0.0, 0.0, 0.0]])
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    du = np.array([[-sa * cb, 0.0, ca * cb], [-ca * sb, cb, -sa * sb]])
    alpha_beta = rows[:2].T.copy()  # (6, 2)
    alpha_beta[0] += dlift @ der.F / (q * ref.S)  # C_L row: d(lift axis)/d(alpha, beta)
    alpha_beta[1] += -(du @ der.F) / (q * ref.S)  # C_D row: d(-u_hat)/d(alpha, beta)
    rates = rows[2:5].T * (2.0 / np.array([ref.b, ref.c, ref.b]))
    shear = _shear_matrix(der, alpha, beta, ref, offset=2)
    controls = rows[14:].T

    alphas = np.radians(np.linspace(lo, hi, N_FIT))
    exact = np.array(
        [
            _shear_matrix(_derivatives(lin, a, beta, full=False), a, beta, ref, offset=0)
            for a in alphas
        ]
    )
    design = np.stack((alphas, np.ones_like(alphas)), axis=1)
    coef, *_ = np.linalg.lstsq(design, exact.reshape(N_FIT, -1), rcond=None)
    C = coef[0].reshape(6, 9)
    D = coef[1].reshape(6, 9)
    linearity = np.max(np.abs(exact - (alphas[:, None, None] * C + D)), axis=0)
    return AeroCoefficients(
        alpha=alpha,
        beta=beta,
        mach=mach,
        reference=ref,
        shear=shear,
        C=C,
        D=D,
        linearity=linearity,
        rates=rates,
        alpha_beta=alpha_beta,
        controls=controls,
        control_names=lattice.control_names,
        totals=totals,
        n_panels=lattice.n_panels,
        deflections=defl,
    )


def body_to_stability(alpha: float) -> np.ndarray:
    """(3, 3) rotation taking body-axis vectors to stability axes at ``alpha`` [rad].

    Stability axes: x along the projection of the velocity on the plane of symmetry,
    z down, y right: ``v_s = R v_b`` with R the rotation by alpha about body y, e.g. for
    moment coefficients ``(C_l, C_m, C_n)_s = R (C_l, C_m, C_n)_b`` (with C_l, C_n referred
    to b and C_m to cbar, rotate the dimensional moments or the like-referred pair).
    """
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ca, 0.0, sa], [0.0, 1.0, 0.0], [-sa, 0.0, ca]])
