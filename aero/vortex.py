"""Biot-Savart kernels of straight vortex filaments, vectorised over targets x sources.

Stage 2b of the pipeline (geometry -> lattice -> *influence* -> solution -> coefficients).

Axes and units
--------------
Any right-handed Cartesian frame; the solver uses body axes (x forward, y right, z down)
in metres. Velocities are per unit circulation [1/m]: multiply by Gamma [m^2/s].

Kernels
-------
A straight segment from A to B carrying circulation Gamma (positive in the right-hand
sense about A -> B) induces at P (Katz & Plotkin 2001, Eq. 10.115)

    v = Gamma / (4 pi) * (r1 x r2) / |r1 x r2|^2 * r0 . (r1/|r1| - r2/|r2|),

with r0 = B - A, r1 = P - A, r2 = P - B. A semi-infinite filament from A along the unit
vector d (circulation flowing from A to infinity) is the limit B = A + L d, L -> inf:

    v = Gamma / (4 pi) * (d x r1) / |d x r1|^2 * (1 + d . r1/|r1|).

Core cutoff
-----------
Both kernels are regularised by replacing the squared distance h^2 of P from the
filament's line with h^2 + core^2 (a Rankine-like core of radius ``core`` [m]; for the
segment, |r1 x r2|^2 = h^2 |r0|^2 becomes (h^2 + core^2) |r0|^2). A point on a filament's
line (h = 0), its end points included, gets exactly zero velocity instead of NaN; far from
the core the relative change is core^2 / h^2. The lattice uses ``core`` = 1e-6 of the
reference span (see :mod:`aero.lattice`): at half a strip width from a leg, the nearest a
control point or bound midpoint gets, the change is (2e-6 N)^2 for N strips per span, below
1e-5 up to N = 1000.

Horseshoes
----------
:func:`horseshoe_velocity` sums, for each horseshoe (A, B): the leg from downstream
infinity to A, the bound segment A -> B and the leg from B to downstream infinity, with
both legs parallel to the body -x axis (downstream). With a Prandtl-Glauert factor
``beta_pg`` = sqrt(1 - M^2) the x coordinates of targets and sources are divided by
``beta_pg`` and the induced x velocity is divided by ``beta_pg`` (the perturbation
potential of the compressible linearised flow is the incompressible one evaluated in the
stretched coordinates, and u = dphi/dx picks up 1/beta_pg); see :mod:`aero.solver`.

Memory
------
The public functions return (M, N, 3) arrays and are meant for modest M x N. The solver
works chunk by chunk through :func:`horseshoe_components` and :func:`row_chunks`, so that
no single (rows, N) temporary exceeds ``CHUNK_BYTES`` (1 MB: the working memory of the
kernel is a few tens of MB at any lattice size). The strip-structured kernel's chunks are
whole strips of targets; at 256 kB a 2000-panel lattice's chunk was one strip, and two
threads were no faster than one (each chunk's numpy calls too short to keep both busy):
1 MB made the kernel passes 1.3-1.7x faster on two threads and 1.1-1.2x on one, at 2000
and 4000 panels, and 4 MB was slower again (out of cache; issue 25, docs/performance.md).

References
----------
J. Katz and A. Plotkin, *Low-Speed Aerodynamics*, 2nd ed., Cambridge, 2001, Sec. 10.4.5.
M. Drela and H. Youngren, *AVL 3.36 User Primer*, MIT, 2017 (horseshoe layout, Prandtl-
Glauert rule).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from aero.errors import GeometryError

#: Largest single (rows, sources) float64 temporary of a chunked evaluation [bytes].
CHUNK_BYTES = 1024 * 1024

_INV_4PI = 1.0 / (4.0 * np.pi)
#: Floor on |r1|, |r2| so that r0 . r1 / |r1| = 0 (not NaN) at an end point [m].
_TINY = 1e-300


def _points(value, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise GeometryError(f"{name} must have shape (N, 3) [m], got {np.shape(value)}")
    return arr


def _core(core: float) -> float:
    core = float(core)
    if not np.isfinite(core) or core <= 0.0:
        raise GeometryError(f"vortex core radius must be finite and > 0 m, got {core} m")
    return core


def row_chunks(n_rows: int, n_cols: int, max_bytes: int = CHUNK_BYTES) -> Iterator[slice]:
    """Slices of ``range(n_rows)`` such that a (rows, n_cols) float64 array fits ``max_bytes``.

    Examples
    --------
    >>> [s.stop for s in row_chunks(10, 1000, max_bytes=8 * 4000)]
    [4, 8, 10]
    """
    per = max(1, int(max_bytes) // (8 * max(1, int(n_cols))))
    for start in range(0, int(n_rows), per):
        yield slice(start, min(int(n_rows), start + per))


def _segment(px, py, pz, ax, ay, az, bx, by, bz, core):
    """Components of the regularised finite-segment kernel (broadcast arrays)."""
    r1x = px - ax
    r1y = py - ay
    r1z = pz - az
    r2x = px - bx
    r2y = py - by
    r2z = pz - bz
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    r0x = bx - ax
    r0y = by - ay
    r0z = bz - az
    n1 = np.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = np.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    np.maximum(n1, _TINY, out=n1)
    np.maximum(n2, _TINY, out=n2)
    dot = (r0x * r1x + r0y * r1y + r0z * r1z) / n1 - (r0x * r2x + r0y * r2y + r0z * r2z) / n2
    den = cx * cx + cy * cy + cz * cz + (core * core) * (r0x * r0x + r0y * r0y + r0z * r0z)
    f = dot / den
    f *= _INV_4PI
    return cx * f, cy * f, cz * f


def _trailing(px, py, pz, ax, ay, az, core):
    """Components of the regularised semi-infinite kernel along -x from A (downstream)."""
    rx = px - ax
    ry = py - ay
    rz = pz - az
    n1 = np.sqrt(rx * rx + ry * ry + rz * rz)
    np.maximum(n1, _TINY, out=n1)
    # d = (-1, 0, 0): d x r = (0, rz, -ry), 1 + d . r/|r| = 1 - rx/|r|
    f = (1.0 - rx / n1) / (ry * ry + rz * rz + core * core)
    f *= _INV_4PI
    return rz * f, -ry * f


def segment_velocity(points, start, end, *, core: float) -> np.ndarray:
    """Velocity induced per unit circulation by straight segments.

    Parameters
    ----------
    points : (M, 3) array [m]
        Field points.
    start, end : (N, 3) arrays [m]
        Segment end points; circulation positive right-handed about start -> end.
    core : float [m], > 0
        Core radius of the regularisation (see the module notes).

    Returns
    -------
    (M, N, 3) array [1/m]
        Velocity at each point due to each segment, per unit circulation.

    Examples
    --------
    >>> v = segment_velocity([[0.0, 0.0, 1.0]], [[-1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]],
    ...                      core=1e-9)
    >>> bool(np.isclose(v[0, 0, 1], -2 * np.sin(np.pi / 4) / (4 * np.pi)))
    True
    """
    p = _points(points, "points")
    a = _points(start, "start")
    b = _points(end, "end")
    if a.shape != b.shape:
        raise GeometryError(f"start and end must have the same shape, got {a.shape}, {b.shape}")
    core = _core(core)
    comps = _segment(
        p[:, 0:1], p[:, 1:2], p[:, 2:3], a[:, 0], a[:, 1], a[:, 2], b[:, 0], b[:, 1], b[:, 2], core
    )
    return np.stack(comps, axis=-1)


def semi_infinite_velocity(points, start, direction, *, core: float) -> np.ndarray:
    """Velocity induced per unit circulation by semi-infinite straight filaments.

    Parameters
    ----------
    points : (M, 3) array [m]
    start : (N, 3) array [m]
        Start point of each filament; the circulation flows from start to infinity.
    direction : (3,) array
        Common direction of the filaments (normalised here).
    core : float [m], > 0

    Returns
    -------
    (M, N, 3) array [1/m]
    """
    p = _points(points, "points")
    a = _points(start, "start")
    d = np.asarray(direction, dtype=np.float64).reshape(3)
    norm = float(np.linalg.norm(d))
    if not np.isfinite(norm) or norm == 0.0:
        raise GeometryError(f"direction must be a finite non-zero vector, got {d.tolist()}")
    d = d / norm
    core = _core(core)
    r = p[:, None, :] - a[None, :, :]
    n1 = np.maximum(np.linalg.norm(r, axis=-1), _TINY)
    c = np.cross(np.broadcast_to(d, r.shape), r)
    f = (1.0 + (r @ d) / n1) / (np.sum(c * c, axis=-1) + core * core) * _INV_4PI
    return c * f[..., None]


def _relative_to_ends(points, a, b, inv_b):
    """r1 = P - a, r2 = P - b, r0 = b - a (x scaled by 1/beta), r_y^2 + r_z^2 and |r| of r1, r2."""
    px = points[:, 0:1] * inv_b
    py = points[:, 1:2]
    pz = points[:, 2:3]
    r1 = (px - a[:, 0] * inv_b, py - a[:, 1], pz - a[:, 2])
    r2 = (px - b[:, 0] * inv_b, py - b[:, 1], pz - b[:, 2])
    r0 = ((b[:, 0] - a[:, 0]) * inv_b, b[:, 1] - a[:, 1], b[:, 2] - a[:, 2])
    s1 = r1[1] * r1[1]
    s1 += r1[2] * r1[2]
    s2 = r2[1] * r2[1]
    s2 += r2[2] * r2[2]
    n1 = np.sqrt(s1 + r1[0] * r1[0])
    np.maximum(n1, _TINY, out=n1)
    n2 = np.sqrt(s2 + r2[0] * r2[0])
    np.maximum(n2, _TINY, out=n2)
    return r0, r1, r2, s1, s2, n1, n2


def _bound_components(r0, r1, r2, n1, n2, c2, skip_bound):
    """Bound segment: (r1 x r2) r0 . (r1/|r1| - r2/|r2|) / (|r1 x r2|^2 + core^2 |r0|^2)."""
    r0x, r0y, r0z = r0
    r1x, r1y, r1z = r1
    r2x, r2y, r2z = r2
    wx = r1y * r2z
    wx -= r1z * r2y
    wy = r1z * r2x
    wy -= r1x * r2z
    wz = r1x * r2y
    wz -= r1y * r2x
    f = r0x * r1x
    f += r0y * r1y
    f += r0z * r1z
    f /= n1
    g = r0x * r2x
    g += r0y * r2y
    g += r0z * r2z
    g /= n2
    f -= g
    den = wx * wx
    den += wy * wy
    den += wz * wz
    den += c2 * (r0x * r0x + r0y * r0y + r0z * r0z)
    f /= den
    f *= _INV_4PI
    if skip_bound is not None:
        rows = np.nonzero(skip_bound >= 0)[0]
        f[rows, skip_bound[rows]] = 0.0
    wx *= f
    wy *= f
    wz *= f
    return wx, wy, wz


def _leg_factor(rx, s, n, c2):
    """(1 - r_x/|r|) / (4 pi (r_y^2 + r_z^2 + core^2)) of one leg; adds core^2 to s in place."""
    f = rx / n
    np.subtract(1.0, f, out=f)
    s += c2
    f /= s
    f *= _INV_4PI
    return f


def horseshoe_components(
    points: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    *,
    core: float,
    beta_pg: float = 1.0,
    skip_bound: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Horseshoe influence as three (M, N) component arrays (the chunked solver's kernel).

    Parameters
    ----------
    points : (M, 3) array [m], body axes
    a, b : (N, 3) arrays [m], body axes
        Bound-segment ends; trailing legs leave a and b along -x to infinity.
    core : float [m], > 0
    beta_pg : float, 0 < beta_pg <= 1
        Prandtl-Glauert factor sqrt(1 - M^2).
    skip_bound : (M,) int array or None
        For each point, the index of a horseshoe whose *bound* segment is left out (its own
        segment, when the points are bound midpoints); -1 for none.

    Returns
    -------
    (wx, wy, wz) : three (M, N) arrays [1/m]
    """
    inv_b = 1.0 / beta_pg
    # Shared terms of the bound segment and both legs: r1 = P - a, r2 = P - b, |r1|, |r2|.
    # In-place updates keep the number of (M, N) temporaries (and the memory traffic) low.
    r0, r1, r2, s1, s2, n1, n2 = _relative_to_ends(points, a, b, inv_b)
    c2 = core * core
    wx, wy, wz = _bound_components(r0, r1, r2, n1, n2, c2, skip_bound)
    # legs along -x from a (reversed) and b: (0, r_z, -r_y) (1 - r_x/|r|) / (r_y^2 + r_z^2 + core^2)
    f = _leg_factor(r1[0], s1, n1, c2)
    g = _leg_factor(r2[0], s2, n2, c2)
    wy += r2[2] * g
    wy -= r1[2] * f
    wz -= r2[1] * g
    wz += r1[1] * f
    if beta_pg != 1.0:
        wx *= inv_b
    return wx, wy, wz


def horseshoe_velocity(
    points, a, b, *, core: float, beta_pg: float = 1.0, bound: bool = True
) -> np.ndarray:
    """Velocity induced per unit circulation by horseshoe vortices with legs along -x.

    Parameters
    ----------
    points : (M, 3) array [m], body axes (x forward)
    a, b : (N, 3) arrays [m]
        Bound segment a -> b; legs from downstream infinity to a and from b to downstream
        infinity, parallel to the body -x axis.
    core : float [m], > 0
    beta_pg : float
        Prandtl-Glauert factor sqrt(1 - M^2) (1 for incompressible flow).
    bound : bool
        Include the bound segment (False gives the trailing legs only).

    Returns
    -------
    (M, N, 3) array [1/m]
    """
    p = _points(points, "points")
    a = _points(a, "a")
    b = _points(b, "b")
    core = _core(core)
    beta_pg = float(beta_pg)
    if not 0.0 < beta_pg <= 1.0:
        raise GeometryError(f"beta_pg must be in (0, 1], got {beta_pg}")
    if not bound:
        # Trailing legs only (no bound segments).
        inv_b = 1.0 / beta_pg
        px = p[:, 0:1] * inv_b
        ty_b, tz_b = _trailing(px, p[:, 1:2], p[:, 2:3], b[:, 0] * inv_b, b[:, 1], b[:, 2], core)
        ty_a, tz_a = _trailing(px, p[:, 1:2], p[:, 2:3], a[:, 0] * inv_b, a[:, 1], a[:, 2], core)
        return np.stack((np.zeros_like(ty_b), ty_b - ty_a, tz_b - tz_a), axis=-1)
    return np.stack(horseshoe_components(p, a, b, core=core, beta_pg=beta_pg), axis=-1)


class StripTerms:
    """Horseshoe kernel of one block of flat strips at targets sharing (y, z) per strip.

    A lattice of flat strips whose edges run along x (as :func:`aero.lattice.build_lattice`
    lays them out) has, per strip, all control points at one (y, z), all bound midpoints at
    another, and all bound-segment ends on the strip's two edges, each at one (y, z). Then
    every y or z difference between a target and a horseshoe depends only on the pair of
    strips, not on the chordwise positions, and the kernel of :func:`horseshoe_components`
    is evaluated over (target strips, target chord, source strips, source chord) with the
    strip-pair terms broadcast: about half the elementwise work and a third of the
    divisions. The formulas are the same (regularised segment and legs along -x, Prandtl-
    Glauert stretch), so the results agree with :func:`horseshoe_components` to round-off.

    Parameters
    ----------
    tx : (T, m) array [m]
        Target x (body axes), m targets per strip.
    ty, tz : (T,) arrays [m]
        Target y, z of each target strip.
    ax, bx : (S, k) arrays [m]
        x of the bound-segment ends of the k horseshoes of each source strip.
    ay, az, by, bz : (S,) arrays [m]
        y, z of the two edges of each source strip.
    core : float [m], > 0
    beta_pg : float, 0 < beta_pg <= 1
    skip : (T * m,) int array or None
        Per target (row-major over (T, m)), the column (over (S, k), row-major) of a
        horseshoe whose bound segment is left out, -1 for none.

    Notes
    -----
    With r1 = P - a, r2 = P - b (x stretched by 1/beta_pg), x1, x2 their x components,
    t_i = X_i / |r_i| and f = r0 . (r1/|r1| - r2/|r2|) / (4 pi (|r1 x r2|^2 + core^2 |r0|^2)):

        w_x = f c_x / beta_pg,  w_y = f c_y + z2 (1 - t2) / (4 pi s2) - z1 (1 - t1) / (4 pi s1),

    and w_z likewise (c = r1 x r2, s_i = y_i^2 + z_i^2 + core^2, y_i, z_i the strip-pair
    differences). c_x, s_i and the y, z parts of every dot product are strip-pair arrays.
    """

    def __init__(self, tx, ty, tz, ax, bx, ay, az, by, bz, *, core, beta_pg=1.0, skip=None):
        inv_b = 1.0 / beta_pg
        T, m = tx.shape
        S, k = ax.shape
        c2 = core * core
        # Axes (T, m, k, S): the source strips last, so that every broadcast strip-pair
        # term (T, 1, 1, S) still runs along a long contiguous inner loop.
        ax = np.ascontiguousarray(ax.T)
        bx = np.ascontiguousarray(bx.T)
        r1y = (ty[:, None] - ay[None, :])[:, None, None, :]
        r1z = (tz[:, None] - az[None, :])[:, None, None, :]
        r2y = (ty[:, None] - by[None, :])[:, None, None, :]
        r2z = (tz[:, None] - bz[None, :])[:, None, None, :]
        r0x = ((bx - ax) * inv_b)[None, None]
        r0y = by - ay
        r0z = bz - az
        s1 = r1y * r1y + r1z * r1z
        s2 = r2y * r2y + r2z * r2z
        px = (tx * inv_b)[:, :, None, None]
        x1 = px - (ax * inv_b)[None, None]
        x2 = px - (bx * inv_b)[None, None]
        i1 = x1 * x1
        i1 += s1
        np.sqrt(i1, out=i1)
        np.maximum(i1, _TINY, out=i1)
        np.reciprocal(i1, out=i1)
        i2 = x2 * x2
        i2 += s2
        np.sqrt(i2, out=i2)
        np.maximum(i2, _TINY, out=i2)
        np.reciprocal(i2, out=i2)
        t1 = x1 * i1
        t2 = x2 * i2
        # bound segment: c = r1 x r2; c_x is a strip-pair term
        cx = r1y * r2z - r1z * r2y
        cy = r1z * x2
        cy -= x1 * r2z
        cz = x1 * r2y
        cz -= r1y * x2
        del x1, x2
        den = cy * cy
        den += cz * cz
        den += cx * cx + c2 * (r0x * r0x + r0y * r0y + r0z * r0z)
        f = t1 - t2
        f *= r0x * _INV_4PI
        i1 *= (r0y * r1y + r0z * r1z) * _INV_4PI
        f += i1
        i2 *= (r0y * r2y + r0z * r2z) * _INV_4PI
        f -= i2
        del i1, i2
        f /= den
        del den
        if skip is not None:
            flat = f.reshape(T * m, k * S)
            rows = np.nonzero(skip >= 0)[0]
            col = skip[rows]
            flat[rows, (col % k) * S + col // k] = 0.0
        # legs: factors (1 - t_i) / (4 pi s_i) per strip pair
        self.g1 = _INV_4PI / (s1 + c2)
        self.g2 = _INV_4PI / (s2 + c2)
        self.shape = (T, m, k, S)
        self.cx_b = cx * inv_b
        self.r1y, self.r1z, self.r2y, self.r2z = r1y, r1z, r2y, r2z
        self.t1, self.t2, self.f, self.cy, self.cz = t1, t2, f, cy, cz

    def normal_wash(self, normals) -> np.ndarray:
        """(T * m, S * k) array [1/m]: n_P . w for target unit normals ``normals`` (T, m, 3)."""
        nx = normals[:, :, 0, None, None]
        ny = normals[:, :, 1, None, None]
        nz = normals[:, :, 2, None, None]  # (T, m, 1, 1)
        out = ny * self.cy
        tmp = nz * self.cz
        out += tmp
        out += nx * self.cx_b
        out *= self.f
        # legs: n . (0, z2, -y2) g2 (1 - t2) - n . (0, z1, -y1) g1 (1 - t1)
        k1 = (nz * self.r1y - ny * self.r1z) * self.g1
        k2 = (ny * self.r2z - nz * self.r2y) * self.g2
        out += k1 + k2
        np.multiply(k1, self.t1, out=tmp)
        out -= tmp
        np.multiply(k2, self.t2, out=tmp)
        out -= tmp
        T, m, k, S = self.shape
        return out.transpose(0, 1, 3, 2).reshape(T * m, S * k)

    def components(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(wx, wy, wz), three (T * m, k * S) arrays [1/m]: columns *chord-major* (source
        panel (s, j) in column j * S + s), see :meth:`chord_major`."""
        T, m, k, S = self.shape
        wx = self.f * self.cx_b
        # w_y = f c_y + z2 g2 (1 - t2) - z1 g1 (1 - t1)
        q1 = self.r1z * self.g1
        q2 = self.r2z * self.g2
        wy = self.f * self.cy
        wy += q2 - q1
        tmp = q1 * self.t1
        wy += tmp
        np.multiply(q2, self.t2, out=tmp)
        wy -= tmp
        # w_z = f c_z - y2 g2 (1 - t2) + y1 g1 (1 - t1)
        q1 = self.r1y * self.g1
        q2 = self.r2y * self.g2
        wz = self.f * self.cz
        wz += q1 - q2
        np.multiply(q1, self.t1, out=tmp)
        wz -= tmp
        np.multiply(q2, self.t2, out=tmp)
        wz += tmp
        rows = T * m
        return wx.reshape(rows, k * S), wy.reshape(rows, k * S), wz.reshape(rows, k * S)

    @staticmethod
    def chord_major(values: np.ndarray, k: int) -> np.ndarray:
        """Rows of a source block (S * k, ...) in strip order, reordered chord-major."""
        S = values.shape[0] // k
        return values.reshape((S, k) + values.shape[1:]).swapaxes(0, 1).reshape(values.shape)
