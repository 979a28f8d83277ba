"""Microburst cells that are not axisymmetric: elliptical and rotated potential cells, and
the tilted vortex ring with its ground image (exact gradients, exact continuity).

Axes, units and the interface: :mod:`aero.windfield`. Exported by :mod:`aero.wind`.

The potential form
------------------
The Oseguera-Bowles and Vicroy models share the structure (Vicroy 1991; Oseguera and
Bowles 1988, written here in this form)

    u_h = lambda P(h) grad psi(x, y),     w = -lambda Q(h) laplacian psi,
    Q' = P,  Q(0) = 0,

so that ``div u = lambda P lap psi - lambda Q' lap psi = 0`` for *any* horizontal
potential psi and ``w = 0`` on the ground. An elliptical cell takes the axisymmetric
model's potential ``psi = k f(s)`` with the scaled squared radius ``s = r^2 / r_0^2``
replaced by the quadratic form ``s = d^T M d`` of the horizontal offset ``d`` from the
centre, ``M = R^T diag(1/a^2, 1/b^2) R`` (R the rotation by ``orientation``). This
generalisation is ours, not a published model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from aero.errors import WindFieldError
from aero.microburst import OsegueraBowles, Vicroy, VortexRing
from aero.windfield import WindField, _positive, _scalar, _vector

__all__ = ["EllipticalCell", "TiltedRing"]


def _ground_check(name: str, h: np.ndarray, points: np.ndarray) -> None:
    if np.any(h < 0.0):
        k = int(np.argmax(h < 0.0))
        raise WindFieldError(
            f"{name} is a ground-based model: altitude must be >= 0 m, got h = {h[k]} m "
            f"(Z = {points[k, 2]} m) at point {k}"
        )


@dataclass(frozen=True, eq=False)
class EllipticalCell(WindField):
    """An elliptical, rotated microburst cell on the Vicroy or Oseguera-Bowles potential.

    Parameters
    ----------
    model : aero.microburst.Vicroy or aero.microburst.OsegueraBowles
        Supplies lambda, the vertical shape ``P, Q`` and the radial shape ``f(s)``; its
        ``center`` is the cell's centre.
    a, b : float [m], keyword
        Radius scales along the cell's major axis and across it (they replace the model's
        ``r_p`` or ``R``); > 0. ``a = b = model radius`` gives the axisymmetric model.
    orientation : float [rad], keyword, default 0
        Direction of the ``a`` axis, from north (X) towards east (Y).

    Notes
    -----
    With ``d = (X - X_c, Y - Y_c)``, ``M`` as in the module notes, ``s = d.M d``,
    ``nu = M d / sqrt(s)`` (bounded; 0 on the axis), ``k = a^2 b^2 / (2 (a^2 + b^2))``
    (so that the laplacian of psi is ``f'(0)``-normalised as in the axisymmetric model:
    the core downdraft does not depend on the ellipse's shape for ``f'(0)`` fixed), and
    ``F = f'(s)/k``, ``F1 = s F'``, ``F1h = sqrt(s) F'``, ``F2h = s^(3/2) F''`` (finite on
    the axis; the model supplies them):

        grad psi      = 2 k F M d
        hess psi      = k (4 F1 nu nu^T + 2 F M)
        L = lap psi   = k (4 F1 |nu|^2 + 2 F tr M)
        grad L        = k (8 F2h |nu|^2 nu + 8 F1h M nu + 4 F1h tr M nu)

    and, in NED (``W = -w``, ``d/dZ = -d/dh``):

        (U, V)        = lambda P grad psi,           W     = lambda Q L
        d(U,V)/d(X,Y) = lambda P hess psi,           d(U,V)/dZ = -lambda P' grad psi
        dW/d(X,Y)     = lambda Q grad L,             dW/dZ = -lambda P L

    The trace is ``lambda P L - lambda P L = 0`` identically; ``dU/dY = dV/dX`` (no
    vertical vorticity: add :class:`aero.fields.Swirl` for that).

    Examples
    --------
    >>> from aero.microburst import OsegueraBowles
    >>> ob = OsegueraBowles(lambda_=0.156, R=300.0, z_star=633.0, eps=95.0)
    >>> cell = EllipticalCell(ob, a=300.0, b=300.0)
    >>> p = [[200.0, 100.0, -150.0]]
    >>> bool(np.allclose(cell.velocity(p), ob.velocity(p), rtol=1e-13, atol=0.0))
    True
    """

    model: Vicroy | OsegueraBowles
    a: float
    b: float
    orientation: float = 0.0
    _M: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.model, Vicroy | OsegueraBowles):
            raise WindFieldError(
                f"model must be a Vicroy or OsegueraBowles cell, got {type(self.model).__name__}"
            )
        a = _positive(self.a, "a (ellipse semi-axis)", "m")
        b = _positive(self.b, "b (ellipse semi-axis)", "m")
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        theta = _scalar(self.orientation, "orientation", "rad")
        object.__setattr__(self, "orientation", theta)
        c, s = math.cos(theta), math.sin(theta)
        R = np.array([[c, s], [-s, c]])  # earth (X, Y) -> cell axes (along a, along b)
        M = R.T @ np.diag([1.0 / a**2, 1.0 / b**2]) @ R
        M = 0.5 * (M + M.T)
        M.setflags(write=False)
        object.__setattr__(self, "_M", M)

    @property
    def center(self) -> np.ndarray:
        """Cell centre (X_c, Y_c) [m], the model's."""
        return self.model.center

    @property
    def k(self) -> float:
        """Scale of the potential ``k = a^2 b^2 / (2 (a^2 + b^2))`` [m^2]."""
        return self.a**2 * self.b**2 / (2.0 * (self.a**2 + self.b**2))

    def _evaluate(self, points):
        h = -points[:, 2]
        _ground_check(type(self).__name__, h, points)
        m11, m12, m22 = self._M[0, 0], self._M[0, 1], self._M[1, 1]
        trM = m11 + m22
        dx = points[:, 0] - self.center[0]
        dy = points[:, 1] - self.center[1]
        mdx = m11 * dx + m12 * dy
        mdy = m12 * dx + m22 * dy
        s = dx * mdx + dy * mdy
        root = np.sqrt(s)
        on_axis = root == 0.0
        inv = 1.0 / np.where(on_axis, 1.0, root)
        nx = np.where(on_axis, 0.0, mdx * inv)
        ny = np.where(on_axis, 0.0, mdy * inv)
        nn = nx * nx + ny * ny
        F, F1, F1h, F2h = self.model._radial_shape(s)
        P, P_h, Q = self.model._vertical_shape(h)
        lam, k = self.model.lambda_, self.k
        lp = lam * P
        lq = lam * Q
        gpsi = 2.0 * k * F  # grad psi = gpsi * (mdx, mdy)
        L = k * (4.0 * F1 * nn + 2.0 * F * trM)
        h4 = 4.0 * k * F1  # hess psi = h4 nu nu^T + 2 k F M
        h2 = 2.0 * k * F
        gl_n = k * (8.0 * F2h * nn + 4.0 * F1h * trM)  # grad L = gl_n nu + gl_m M nu
        gl_m = 8.0 * k * F1h
        n = points.shape[0]
        vel = np.empty((3, n))
        np.multiply(lp * gpsi, mdx, out=vel[0])
        np.multiply(lp * gpsi, mdy, out=vel[1])
        np.multiply(lq, L, out=vel[2])
        grad = np.empty((3, 3, n))
        grad[0, 0] = lp * (h4 * nx * nx + h2 * m11)
        grad[0, 1] = lp * (h4 * nx * ny + h2 * m12)
        grad[1, 0] = grad[0, 1]
        grad[1, 1] = lp * (h4 * ny * ny + h2 * m22)
        dz = -lam * P_h * gpsi
        grad[0, 2] = dz * mdx
        grad[1, 2] = dz * mdy
        grad[2, 0] = lq * (gl_n * nx + gl_m * (m11 * nx + m12 * ny))
        grad[2, 1] = lq * (gl_n * ny + gl_m * (m12 * nx + m22 * ny))
        grad[2, 2] = -lp * L
        return vel.T, grad.transpose(2, 0, 1)


def _similarity(B: np.ndarray, G: np.ndarray) -> np.ndarray:
    """``B G[n] B^T`` for a stack ``G`` (n, 3, 3), as two (3n x 3) matrix products (a
    stacked matmul of 3 x 3 matrices is several times slower)."""
    n = G.shape[0]
    right = (np.ascontiguousarray(G).reshape(3 * n, 3) @ B.T).reshape(n, 3, 3)  # G B^T
    left = right.transpose(0, 2, 1).reshape(3 * n, 3) @ B.T  # rows of (B G B^T)^T
    return left.reshape(n, 3, 3).transpose(0, 2, 1)


def _tilt_matrix(tilt: float, azimuth: float) -> np.ndarray:
    """Ring-to-earth rotation: the ring's vertical axis tilted by ``tilt`` towards
    ``azimuth`` (its upper end moves towards the azimuth)."""
    # Rodrigues rotation by ``tilt`` about the horizontal axis k = (sin az, -cos az, 0).
    kx, ky = math.sin(azimuth), -math.cos(azimuth)
    K = np.array([[0.0, 0.0, ky], [0.0, 0.0, -kx], [-ky, kx, 0.0]])
    return np.eye(3) + math.sin(tilt) * K + (1.0 - math.cos(tilt)) * (K @ K)


@dataclass(frozen=True, eq=False)
class TiltedRing(WindField):
    """A vortex ring whose plane is tilted, with its mirror image under the ground.

    Parameters
    ----------
    Gamma, R_ring, Z_ring, r_core : float
        As :class:`aero.microburst.VortexRing` (m^2/s, m, m, m); ``Z_ring`` the altitude
        of the ring's centre.
    tilt : float [rad], keyword, default 0
        Angle between the ring's axis and the vertical, ``|tilt| < 90 deg``; the ring
        must stay above the ground (``Z_ring > R_ring |sin tilt|``).
    azimuth : float [rad], keyword, default 0
        Direction (from north towards east) towards which the upper end of the ring's
        axis leans: the downflow through the ring is directed away from it.
    center : (2,) array_like [m], keyword, default (0, 0)
        Horizontal position of the ring's centre, NED.

    Notes
    -----
    With ``B`` the ring-to-earth rotation and ``c = (X_c, Y_c, -Z_ring)``, the free
    ring's NED wind and gradient ``u_0, G_0`` (:class:`VortexRing` without image, at the
    origin) give ``u_1(x) = B u_0(B^T (x - c))`` and ``G_1 = B G_0 B^T``. The ground image
    is the mirror field ``u_2(x) = S u_1(S x)``, ``G_2(x) = S G_1(S x) S`` with
    ``S = diag(1, 1, -1)``: on ``Z = 0`` the vertical components cancel (``w = 0`` on the
    ground), and the mirror of a solenoidal field is solenoidal. For ``tilt = 0`` this is
    :class:`VortexRing` with its image.
    """

    Gamma: float
    R_ring: float
    Z_ring: float  # noqa: N815 (symbol of the reference: the ring's altitude)
    r_core: float = 0.0
    tilt: float = 0.0
    azimuth: float = 0.0
    center: np.ndarray = field(default_factory=lambda: np.zeros(2))
    _ring: VortexRing = field(init=False, repr=False, compare=False)
    _B: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        tilt = _scalar(self.tilt, "tilt", "rad")
        if not abs(tilt) < 0.5 * math.pi:
            raise WindFieldError(f"tilt must be within +-90 deg (1.5708 rad), got {tilt} rad")
        object.__setattr__(self, "tilt", tilt)
        object.__setattr__(self, "azimuth", _scalar(self.azimuth, "azimuth", "rad"))
        z_ring = _positive(self.Z_ring, "Z_ring", "m")
        ring = VortexRing(
            Gamma=self.Gamma,
            R_ring=self.R_ring,
            Z_ring=0.0,
            r_core=self.r_core,
            ground_image=False,
        )
        lowest = z_ring - ring.R_ring * abs(math.sin(tilt))
        if lowest <= 0.0:
            raise WindFieldError(
                f"the tilted ring reaches the ground: Z_ring - R_ring |sin tilt| = "
                f"{lowest:.6g} m must be > 0 (Z_ring {z_ring} m, R_ring {ring.R_ring} m, "
                f"tilt {tilt} rad)"
            )
        for name in ("Gamma", "R_ring", "r_core"):
            object.__setattr__(self, name, getattr(ring, name))
        object.__setattr__(self, "Z_ring", z_ring)
        object.__setattr__(self, "center", _vector(self.center, (2,), "center", "m"))
        B = _tilt_matrix(tilt, self.azimuth)
        B.setflags(write=False)
        object.__setattr__(self, "_ring", ring)
        object.__setattr__(self, "_B", B)

    def _free(self, points):
        """The tilted ring without image at NED points: (vel (n, 3), grad (n, 3, 3))."""
        B = self._B
        rel = points - np.array([self.center[0], self.center[1], -self.Z_ring])
        vel0, grad0 = self._ring._evaluate(rel @ B)  # rel @ B = (B^T rel^T)^T
        return vel0 @ B.T, _similarity(B, grad0)

    def _evaluate(self, points):
        _ground_check(type(self).__name__, -points[:, 2], points)
        vel, grad = self._free(points)
        mirror = points * np.array([1.0, 1.0, -1.0])
        vel2, grad2 = self._free(mirror)
        S = np.array([1.0, 1.0, -1.0])
        vel = vel + vel2 * S
        grad = grad + grad2 * (S[:, None] * S[None, :])
        return vel, grad
