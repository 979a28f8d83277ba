"""Vortex lattice of an :class:`~aero.geometry.Aircraft`: panels, horseshoes, normals.

Stage 2 of the pipeline (geometry -> *lattice* -> solution -> coefficients).

Axes of the lattice
-------------------
The geometry is in AVL's geometry axes (x aft, y right, z up, metres). Every array of a
:class:`Lattice` is in *body axes* (x forward, y right, z down) with origin at the moment
reference point: ``r_b = diag(-1, 1, -1) (r_g - r_ref)`` (a half turn about y, a proper
rotation, so cross products and right-hand rotations keep their meaning).

Layout (as AVL)
---------------
* Each surface is cut into spanwise *strips* between its sections (leading edge, chord and
  incidence interpolated linearly), and each strip into ``n_chord`` chordwise panels.
  Strip edges are parallel to the chord (x); a strip is therefore a flat quadrilateral.
* Spanwise spacing of a surface's ``n_span`` (or of each section's ``n_span``): AVL's
  spacing parameter, fractional values blended as AVL's SPACER does (0 equal, 1 cosine,
  2 sine bunched at the start, -2 sine bunched at the end, 3 equal again, see
  :func:`spacing_fractions`). With ``n_span`` on the surface the nodes are laid over the
  whole arc length of the leading-edge line (in the y-z plane) and the node nearest to
  each interior section is moved onto it, as AVL does; with per-section values each
  interval is spaced on its own. Chordwise spacing uses ``c_space`` the same way.
* Horseshoe: bound segment on the panel's quarter-chord line (from the strip's first edge
  to its second edge in the section order), control point at the panel's 3/4-chord point
  at mid-strip, trailing legs along body -x (see :mod:`aero.vortex`).
* Normals: ``n0 = x_g x s`` (chord direction cross the strip's spanwise unit vector in the
  section order; "up" for a surface laid out toward +y), then rotated by the local angle
  ``theta = incidence - atan(dz_c/dx)`` (NACA 4-digit mean line slope at the control
  point's chord fraction, interpolated linearly across the span) about the spanwise axis:
  ``n = cos(theta) n0 + sin(theta) c_hat``. Incidence is the right-hand rotation of the
  section about the spanwise direction of the section order (leading edge up for a surface
  laid out toward +y). The geometry stays flat; only the normals rotate.
* Controls: a control declared on section i acts on the strips from section i to the next
  section that declares the same control (AVL's rule for consecutive sections). A panel is
  on the flap when its control point lies aft of the hinge (chord fraction > x_hinge,
  interpolated across the strip). The hinge vector is the control's ``hinge_vector`` or, if
  zero, the hinge line from section i to that next section. A deflection delta of the
  control variable rotates the normal by ``gain * delta`` right-handed about the hinge
  (trailing edge down for a hinge along +y).
* YDUPLICATE: mirrored panels (y -> 2 y_dup - y) have their bound segments reversed, so the
  mirrored normal is the mirror image of the original normal; a mirrored control acts with
  gain ``sign_duplicate * gain`` about the hinge ``-M h`` (M = diag(1, -1, 1)), i.e. for
  ``sign_duplicate = +1`` the mirror image of the original deflection (elevator) and for -1
  the antisymmetric one (aileron).

References
----------
M. Drela and H. Youngren, *AVL 3.36 User Primer*, MIT, 2017 (geometry input, spacing,
controls, YDUPLICATE). I. H. Abbott and A. E. von Doenhoff, *Theory of Wing Sections*,
Dover, 1959, Sec. 6.4 (NACA 4-digit mean line).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import numpy as np

from aero.checks import frozen_array
from aero.coefficients import Reference
from aero.errors import GeometryError, ProblemSizeError
from aero.geometry import COINCIDENT_TOL, Aircraft, Surface

#: Vortex core radius as a fraction of the reference span (see aero.vortex).
CORE_FRACTION = 1e-6

#: Spacing names accepted by the ``spacing`` override, with the AVL parameter they mean.
SPACING_CODES = {"equal": 0.0, "cosine": 1.0, "sine": -2.0}

#: Body axes from geometry axes: r_b = BODY_FROM_GEOMETRY @ (r_g - r_ref).
BODY_FROM_GEOMETRY = np.diag([-1.0, 1.0, -1.0])

_MIRROR = np.array([1.0, -1.0, 1.0])


def spacing_fractions(n: int, space: float) -> np.ndarray:
    """Node fractions 0 = f_0 < ... < f_n = 1 of AVL's spacing parameter ``space``.

    Parameters
    ----------
    n : int, >= 1, number of intervals
    space : float
        AVL spacing: 0 equal, 1 cosine (bunched at both ends), 2 sine (bunched at the
        start), -2 -sine (bunched at the end), 3 equal; values in between blend the two
        neighbouring distributions linearly, as AVL's SPACER does (|space| > 3 is taken
        modulo the same pattern's last weights, clipped to 3).

    Returns
    -------
    (n + 1,) array

    Examples
    --------
    >>> spacing_fractions(2, 0.0).tolist()
    [0.0, 0.5, 1.0]
    >>> bool(np.allclose(spacing_fractions(2, 1.0), [0.0, 0.5, 1.0]))
    True
    """
    n = int(n)
    if n < 1:
        raise GeometryError(f"number of panels must be >= 1, got {n}")
    p = min(abs(float(space)), 3.0)
    if p <= 1.0:
        w_equal, w_cos, w_sin = 1.0 - p, p, 0.0
    elif p <= 2.0:
        w_equal, w_cos, w_sin = 0.0, 2.0 - p, p - 1.0
    else:
        w_equal, w_cos, w_sin = p - 2.0, 0.0, 3.0 - p
    f = np.linspace(0.0, 1.0, n + 1)
    theta = np.pi * f
    f_cos = 0.5 * (1.0 - np.cos(theta))
    f_sin = 1.0 - np.cos(0.5 * theta) if float(space) >= 0.0 else np.sin(0.5 * theta)
    out = w_equal * f + w_cos * f_cos + w_sin * f_sin
    out[0], out[-1] = 0.0, 1.0
    return out


def naca4_camber_slope(naca: str | None, x: np.ndarray) -> np.ndarray:
    """Slope dz_c/dx of a NACA 4-digit mean line at chord fractions ``x`` (0 if None).

    z_c = m/p^2 (2 p x - x^2) for x < p, m/(1-p)^2 ((1 - 2p) + 2 p x - x^2) for x >= p,
    with m the first digit / 100 and p the second / 10 (Abbott & von Doenhoff, Sec. 6.4).
    """
    x = np.asarray(x, dtype=np.float64)
    if naca is None:
        return np.zeros_like(x)
    m = int(naca[0]) / 100.0
    p = int(naca[1]) / 10.0
    if m == 0.0 or p == 0.0:
        return np.zeros_like(x)
    return np.where(x < p, 2.0 * m / p**2 * (p - x), 2.0 * m / (1.0 - p) ** 2 * (p - x))


def _readonly(value, shape, name) -> np.ndarray:
    return frozen_array(value, shape, f"lattice {name}", GeometryError)


@dataclass(frozen=True)
class Lattice:
    """Horseshoe-vortex lattice in body axes (x forward, y right, z down, origin r_ref).

    Attributes
    ----------
    corners : (n, 4, 3) array [m]
        Panel corners: leading edge at the first strip edge, leading edge at the second,
        trailing edge at the second, trailing edge at the first.
    bound_a, bound_b : (n, 3) arrays [m]
        Bound-segment ends (quarter-chord line of the panel); circulation positive about
        a -> b; trailing legs from a and b along -x.
    control_points : (n, 3) array [m]
        3/4-chord points at mid-strip.
    normals : (n, 3) array
        Unit normals at zero control deflection (incidence and camber included).
    control_hinges : (n_controls, n, 3) array
        Unit hinge vector acting on each panel (zero off the flap).
    control_gains : (n_controls, n) array
        Rotation of the panel normal per unit control variable [rad/rad] (sign of the
        mirrored side included; zero off the flap).
    areas : (n,) array [m^2]
    surface_index, strip_index : (n,) int arrays
    strip_centres : (n_strips, 3) array [m]
        Quarter-chord point at mid-strip.
    strip_chords, strip_widths : (n_strips,) arrays [m]
        Chord at mid-strip and strip width normal to x.
    strip_normals : (n_strips, 3) array
        Unit normal of the flat strip (n0, before incidence and camber).
    strip_span_axes : (n_strips, 3) array
        Unit spanwise vector (first edge -> second edge).
    control_names, surface_names : tuples of str
    reference : Reference
        S, b, cbar, r_ref (geometry axes) of the aircraft.
    mach : float
        The aircraft's default Mach number.
    core : float [m]
        Vortex core radius used by the solver (CORE_FRACTION * b).
    mirror_index : (n,) int array
        Index of each panel's YDUPLICATE mirror image (-1 for a panel without one).
    mirror_plane : float or None [m]
        Body y of the plane about which the *whole* lattice is mirror symmetric (every
        surface duplicated about the same plane), else None. The solver then evaluates the
        influence of all horseshoes on half the points only: the mirror image (a -> b
        reversed) of horseshoe j induces at the mirror image of P the mirror image of
        horseshoe j's velocity at P.
    """

    corners: np.ndarray
    bound_a: np.ndarray
    bound_b: np.ndarray
    control_points: np.ndarray
    normals: np.ndarray
    control_hinges: np.ndarray
    control_gains: np.ndarray
    areas: np.ndarray
    surface_index: np.ndarray
    strip_index: np.ndarray
    strip_centres: np.ndarray
    strip_chords: np.ndarray
    strip_widths: np.ndarray
    strip_normals: np.ndarray
    strip_span_axes: np.ndarray
    control_names: tuple[str, ...]
    surface_names: tuple[str, ...]
    reference: Reference
    mach: float
    core: float
    mirror_index: np.ndarray | None = None
    mirror_plane: float | None = None

    def __post_init__(self):
        n = np.asarray(self.bound_a).shape[0]
        nc = len(self.control_names)
        ns = np.asarray(self.strip_chords).shape[0]
        object.__setattr__(self, "control_names", tuple(self.control_names))
        object.__setattr__(self, "surface_names", tuple(self.surface_names))
        for name, shape in (
            ("corners", (n, 4, 3)),
            ("bound_a", (n, 3)),
            ("bound_b", (n, 3)),
            ("control_points", (n, 3)),
            ("normals", (n, 3)),
            ("control_hinges", (nc, n, 3)),
            ("control_gains", (nc, n)),
            ("areas", (n,)),
            ("strip_centres", (ns, 3)),
            ("strip_chords", (ns,)),
            ("strip_widths", (ns,)),
            ("strip_normals", (ns, 3)),
            ("strip_span_axes", (ns, 3)),
        ):
            object.__setattr__(self, name, _readonly(getattr(self, name), shape, name))
        for name in ("surface_index", "strip_index"):
            arr = np.array(getattr(self, name), dtype=np.int64)
            if arr.shape != (n,):
                raise GeometryError(f"lattice {name} must have shape ({n},), got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if n == 0:
            raise GeometryError("lattice has no panels")
        object.__setattr__(self, "mach", float(self.mach))
        object.__setattr__(self, "core", float(self.core))
        mi = np.full(n, -1) if self.mirror_index is None else np.array(self.mirror_index)
        mi = mi.astype(np.int64)
        if mi.shape != (n,):
            raise GeometryError(f"lattice mirror_index must have shape ({n},), got {mi.shape}")
        paired = mi >= 0
        if np.any(mi >= n) or np.any(mi[mi[paired]] != np.nonzero(paired)[0]):
            raise GeometryError("lattice mirror_index must pair panels with each other")
        mi.setflags(write=False)
        object.__setattr__(self, "mirror_index", mi)
        if self.mirror_plane is not None:
            if not np.all(paired):
                raise GeometryError("a mirror_plane needs a mirror image for every panel")
            object.__setattr__(self, "mirror_plane", float(self.mirror_plane))

    @functools.cached_property
    def strip_layout(self) -> StripLayout | None:
        """The panels grouped by flat strip (see :class:`StripLayout`), or None if this
        lattice is not laid out strip by strip (the solver then uses the general kernel)."""
        return StripLayout.of(self)

    @property
    def n_panels(self) -> int:
        """Number of panels (horseshoes)."""
        return int(self.bound_a.shape[0])

    @property
    def n_strips(self) -> int:
        """Number of spanwise strips."""
        return int(self.strip_chords.shape[0])

    @property
    def n_controls(self) -> int:
        """Number of control variables."""
        return len(self.control_names)

    @property
    def bound_midpoints(self) -> np.ndarray:
        """(n, 3) array [m]: midpoints of the bound segments (where forces act)."""
        return 0.5 * (self.bound_a + self.bound_b)

    @property
    def bound_vectors(self) -> np.ndarray:
        """(n, 3) array [m]: bound segment vectors b - a."""
        return self.bound_b - self.bound_a

    @property
    def normal_derivatives(self) -> np.ndarray:
        """(n_controls, n, 3) array [1/rad]: dn/d(control) = gain * (hinge x n) at zero."""
        return self.control_gains[..., None] * np.cross(self.control_hinges, self.normals)

    def deflected_normals(self, deflections: np.ndarray) -> np.ndarray:
        """Unit normals with control variables ``deflections`` [rad] (n_controls,) applied.

        Each control rotates the normal by ``gain * delta`` about its hinge (Rodrigues);
        the rotations of several controls on one panel are applied in control order.
        """
        d = np.asarray(deflections, dtype=np.float64).reshape(self.n_controls)
        n = np.array(self.normals)
        for k in range(self.n_controls):
            angle = self.control_gains[k] * d[k]
            if not np.any(angle):
                continue
            h = self.control_hinges[k]
            c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
            n = c * n + s * np.cross(h, n) + (1.0 - c) * h * np.sum(h * n, axis=1)[:, None]
        return n

    def deflected_normal_derivatives(self, deflections: np.ndarray) -> np.ndarray:
        """(n_controls, n, 3) array [1/rad]: dn/d(control k) at ``deflections`` [rad].

        The derivative of :meth:`deflected_normals`: with n_k = R_k(gain_k delta_k) n_(k-1)
        (hinges fixed, rotations in control order), dn/d delta_k = R_K ... R_(k+1)
        (gain_k hinge_k x n_k). At zero deflection this is :attr:`normal_derivatives`.
        """
        d = np.asarray(deflections, dtype=np.float64).reshape(self.n_controls)
        if not np.any(d):
            return self.normal_derivatives
        rotations = []  # (k, c, s, h) of each control that rotates some normal
        n = np.array(self.normals)
        out = np.empty((self.n_controls, self.n_panels, 3))
        for k in range(self.n_controls):
            h = self.control_hinges[k]
            angle = self.control_gains[k] * d[k]
            if np.any(angle):
                c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
                n = c * n + s * np.cross(h, n) + (1.0 - c) * h * np.sum(h * n, axis=1)[:, None]
                rotations.append((k, c, s, h))
            out[k] = self.control_gains[k][:, None] * np.cross(h, n)
        for k in range(self.n_controls):
            v = out[k]
            for j, c, s, h in rotations:
                if j > k:
                    v = c * v + s * np.cross(h, v) + (1.0 - c) * h * np.sum(h * v, axis=1)[:, None]
            out[k] = v
        return out


@dataclass(frozen=True)
class StripLayout:
    """Panels of a lattice grouped by flat strip, for the strip-structured kernel.

    Valid when the panels of every strip are consecutive (strip by strip in strip order)
    and, within a strip, all control points share one (y, z), all bound midpoints another
    and all bound-segment ends lie on the strip's two edges at one (y, z) each (exactly, as
    :func:`build_lattice` lays out flat strips with edges along x).

    Attributes
    ----------
    first, count : (n_strips,) int arrays
        First panel and number of panels of each strip.
    blocks : tuple of (int, int)
        Runs [start, stop) of consecutive strips with the same panel count.
    cp_yz, mid_yz, a_yz, b_yz : (n_strips, 2) arrays [m]
        Body y, z of the control points, bound midpoints and the two edges of each strip.
    """

    first: np.ndarray
    count: np.ndarray
    blocks: tuple[tuple[int, int], ...]
    cp_yz: np.ndarray
    mid_yz: np.ndarray
    a_yz: np.ndarray
    b_yz: np.ndarray

    @staticmethod
    def of(lattice: Lattice) -> StripLayout | None:
        """The layout of ``lattice``, or None if it is not strip-structured."""
        si = lattice.strip_index
        ns = lattice.n_strips
        if np.any(np.diff(si) < 0) or si[0] != 0 or si[-1] != ns - 1:
            return None
        count = np.bincount(si, minlength=ns)
        if np.any(count == 0):
            return None
        first = np.concatenate(([0], np.cumsum(count)[:-1]))
        yz = {}
        for name, pts in (
            ("cp", lattice.control_points),
            ("mid", lattice.bound_midpoints),
            ("a", lattice.bound_a),
            ("b", lattice.bound_b),
        ):
            per_strip = pts[first, 1:]
            if not np.array_equal(pts[:, 1:], per_strip[si]):
                return None
            yz[name] = per_strip
        change = np.nonzero(np.diff(count))[0] + 1
        edges = np.concatenate(([0], change, [ns]))
        blocks = tuple((int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True))
        return StripLayout(
            first=first,
            count=count,
            blocks=blocks,
            cp_yz=yz["cp"],
            mid_yz=yz["mid"],
            a_yz=yz["a"],
            b_yz=yz["b"],
        )


#: Most panels a lattice is built with (its matrix would need 8 TB; the solver's memory
#: limit refuses far fewer, see aero.solver.estimate_cost): guards the building itself.
MAX_PANELS = 1_000_000


def _check_panel_count(aircraft: Aircraft, n_chord, n_span) -> None:
    total = 0
    for s in aircraft.surfaces:
        nc = int(n_chord) if n_chord is not None else s.n_chord
        if n_span is not None:
            ns = int(n_span)
        elif s.n_span is not None:
            ns = s.n_span
        else:
            ns = sum(int(sec.n_span) for sec in s.sections[:-1])
        total += nc * ns * (2 if s.y_duplicate is not None else 1)
    if total > MAX_PANELS:
        raise ProblemSizeError(
            f"the lattice would have {total} panels, more than {MAX_PANELS} (its matrix "
            f"alone would need {8.0 * min(total, 10**150) ** 2 / 1e12:.3g} TB): use fewer panels "
            "(n_span, n_chord)"
        )


def _check_overlaps(cp: np.ndarray, surf: np.ndarray, aircraft: Aircraft) -> None:
    """Refuse panels at the same place (a duplicated or overlapping surface makes the
    influence matrix singular), naming the surfaces."""
    tol = COINCIDENT_TOL * max(1.0, aircraft.b_ref)
    key = np.round(cp / tol)
    if not _has_equal_rows(key):
        return
    _, first, inverse, counts = np.unique(
        key, axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    dup = np.nonzero(counts[inverse.reshape(-1)] > 1)[0]
    if dup.size == 0:
        return
    k = int(dup[np.argmax(dup != first[inverse.reshape(-1)][dup])])
    j = int(first[inverse.reshape(-1)][k])
    a, b = aircraft.surfaces[surf[j]].name, aircraft.surfaces[surf[k]].name
    which = f"surface {a!r} overlaps itself" if a == b else f"surfaces {a!r} and {b!r} overlap"
    raise GeometryError(
        f"{which}: {dup.size} panels share their control points with another panel "
        "(a duplicated SURFACE or section?), so the lattice equations are singular"
    )


def _has_equal_rows(key: np.ndarray) -> bool:
    """Whether two rows of the (n, 3) array ``key`` are equal: its rows sorted, any two
    neighbours equal (a fifth of the time of ``np.unique(key, axis=0)``, which
    :func:`_check_overlaps` then runs only to name the panels)."""
    rows = key[np.lexsort(key.T[::-1])]
    return bool(np.any(np.all(rows[1:] == rows[:-1], axis=1)))


def _check_control_extent(gains: np.ndarray, names: tuple[str, ...], aircraft) -> None:
    """Warn about a control that deflects no panel (its derivatives would be zero)."""
    for k, name in enumerate(names):
        if np.any(gains[k]):
            continue
        where = [
            s.name for s in aircraft.surfaces for sec in s.sections
            if any(c.name == name for c in sec.controls)
        ]  # fmt: skip
        warnings.warn(
            f"control {name!r} deflects no panel (declared on surface(s) "
            f"{', '.join(repr(w) for w in dict.fromkeys(where))}): a control spans from a "
            "section to the next section that declares it, and acts on panels whose control "
            "point lies aft of the hinge; its derivatives are zero",
            UserWarning,
            stacklevel=3,
        )


def _surface_nodes(surface: Surface, n_span, space_override) -> list[np.ndarray]:
    """Spanwise node fractions of each section interval of ``surface``."""
    secs = surface.sections
    n_int = len(secs) - 1
    if n_span is None and surface.n_span is None:
        out = []
        for sec in secs[:-1]:
            if space_override is not None:
                sp = space_override
            elif sec.s_space is not None:
                sp = sec.s_space
            else:
                sp = surface.s_space if surface.s_space is not None else 1.0
            out.append(spacing_fractions(int(sec.n_span), sp))
        return out
    total = int(n_span if n_span is not None else surface.n_span)
    if total < n_int:
        raise GeometryError(
            f"surface {surface.name!r}: n_span = {total} is fewer than its {n_int} section "
            "intervals (each needs at least one strip)"
        )
    if space_override is not None:
        sp = space_override
    else:
        sp = surface.s_space if surface.s_space is not None else 1.0
    le = np.array([s.leading_edge for s in secs])
    seg = np.linalg.norm(np.diff(le[:, 1:], axis=0), axis=1)
    arc = np.concatenate(([0.0], np.cumsum(seg))) / np.sum(seg)
    nodes = spacing_fractions(total, sp)
    idx = [0]
    for k in range(1, n_int):
        j = int(np.argmin(np.abs(nodes - arc[k])))
        j = max(j, idx[-1] + 1)
        j = min(j, total - (n_int - k))
        idx.append(j)
        nodes[j] = arc[k]
    idx.append(total)
    nodes = np.maximum.accumulate(nodes)
    out = []
    for k in range(n_int):
        part = nodes[idx[k] : idx[k + 1] + 1]
        frac = (part - arc[k]) / (arc[k + 1] - arc[k])
        frac[0], frac[-1] = 0.0, 1.0
        if np.any(np.diff(frac) <= 0.0):
            raise GeometryError(
                f"surface {surface.name!r}: n_span = {total} cannot place a strip in every "
                "section interval; increase n_span"
            )
        out.append(frac)
    return out


def _control_spans(surface: Surface) -> list[tuple[int, int, object, object]]:
    """(first interval, end section, control at start, control at end) of each control."""
    spans = []
    secs = surface.sections
    for i, sec in enumerate(secs[:-1]):
        for ctl in sec.controls:
            for k in range(i + 1, len(secs)):
                match = [c for c in secs[k].controls if c.name == ctl.name]
                if match:
                    spans.append((i, k, ctl, match[0]))
                    break
    return spans


def build_lattice(
    aircraft: Aircraft,
    *,
    n_chord: int | None = None,
    n_span: int | None = None,
    spacing: str | None = None,
) -> Lattice:
    """Build the vortex lattice of ``aircraft`` (body axes, origin r_ref).

    Parameters
    ----------
    aircraft : Aircraft
    n_chord : int or None
        Chordwise panels on every surface (overrides ``Surface.n_chord``).
    n_span : int or None
        Spanwise panels per defined (half) surface, as AVL's Nspan (overrides the surface
        and section values; mirrored copies get the same number).
    spacing : {"equal", "cosine", "sine"} or None
        Spanwise spacing override on every surface: AVL 0, 1 and -2 (sine bunched toward
        the last section, the tip of a half surface laid out root to tip).

    Returns
    -------
    Lattice

    Raises
    ------
    GeometryError
        Bad overrides, or n_span too small for the number of section intervals.

    Notes
    -----
    See the module docstring for the layout, normals, controls and mirroring rules.

    Examples
    --------
    >>> from aero.geometry import Aircraft, Section, Surface
    >>> wing = Surface(name="wing", n_chord=2, n_span=3, y_duplicate=0.0,
    ...                sections=(Section([0, 0, 0], 1.0), Section([0, 4, 0], 1.0)))
    >>> lat = build_lattice(Aircraft("w", (wing,), S_ref=8.0, c_ref=1.0, b_ref=8.0))
    >>> lat.n_panels, lat.n_strips, round(float(lat.areas.sum()), 12)
    (12, 6, 8.0)
    """
    space_override = _check_overrides(aircraft, n_chord, n_span, spacing)
    _check_panel_count(aircraft, n_chord, n_span)
    names = aircraft.control_names
    surfaces = [
        _surface_panels(surf, n_chord, n_span, space_override, names) for surf in aircraft.surfaces
    ]
    return _assemble(surfaces, aircraft)


_X_HAT = np.array([1.0, 0.0, 0.0])


def _check_overrides(aircraft, n_chord, n_span, spacing):
    """The overrides of :func:`build_lattice` checked; the spacing override's AVL code
    (None: each surface's own)."""
    if not isinstance(aircraft, Aircraft):
        raise GeometryError(f"aircraft must be an aero.geometry.Aircraft, got {type(aircraft)}")
    if n_chord is not None and int(n_chord) < 1:
        raise GeometryError(f"n_chord must be >= 1, got {n_chord}")
    if n_span is not None and int(n_span) < 1:
        raise GeometryError(f"n_span must be >= 1, got {n_span}")
    if spacing is None:
        return None
    if spacing not in SPACING_CODES:
        raise GeometryError(f"spacing must be one of {', '.join(SPACING_CODES)}, got {spacing!r}")
    return SPACING_CODES[spacing]


def _interval_axes(surf, i):
    """Leading edge, its step, the spanwise vector and unit axis and the untwisted normal
    of the interval between sections i and i + 1 (a YDUPLICATE plane through it refused)."""
    s0, s1 = surf.sections[i], surf.sections[i + 1]
    le0, le1 = s0.leading_edge, s1.leading_edge
    if (
        surf.y_duplicate is not None
        and max(abs(le0[1] - surf.y_duplicate), abs(le1[1] - surf.y_duplicate)) <= COINCIDENT_TOL
    ):
        raise GeometryError(
            f"surface {surf.name!r}: sections {i + 1}-{i + 2} lie in the YDUPLICATE "
            f"plane y = {surf.y_duplicate} m, so the mirror image would coincide "
            "with them; drop YDUPLICATE for a surface in the plane of symmetry"
        )
    d = le1 - le0
    span_vec = np.array([0.0, d[1], d[2]])
    s_hat = span_vec / np.linalg.norm(span_vec)
    n0 = np.cross(_X_HAT, s_hat)
    return le0, d, span_vec, s_hat, n0


@dataclass(frozen=True)
class _SurfacePanels:
    """The panels and strips of one surface and its mirror image as laid out (geometry
    axes), strip by strip (each strip followed by its mirror image): the arrays of
    :class:`Lattice` before the change of axes. Internal: built only by
    :func:`_surface_panels`, which fixes the shapes, so nothing is validated here.

    Attributes
    ----------
    corners, a, b, cp, normal : (m, 4, 3), (m, 3) arrays: panels
    hinge, gain : (n_controls, m, 3), (n_controls, m) arrays
    centre, chord, width, n0, span : (k, 3), (k,), (k,), (k, 3), (k, 3) arrays: strips
    mirror : (m,) int array
        Index within the surface of each panel's mirror image (-1 for none).
    """

    corners: np.ndarray
    a: np.ndarray
    b: np.ndarray
    cp: np.ndarray
    normal: np.ndarray
    hinge: np.ndarray
    gain: np.ndarray
    centre: np.ndarray
    chord: np.ndarray
    width: np.ndarray
    n0: np.ndarray
    span: np.ndarray
    mirror: np.ndarray


@dataclass(frozen=True)
class _Strips:
    """The spanwise strips of one surface (without its mirror image), each described by
    the section interval it lies in and its edges' fractions of that interval, with that
    interval's axes (see :func:`_interval_axes`) gathered per strip.

    Attributes
    ----------
    interval : (k,) int array
        Index i of the interval (sections i, i + 1) of each strip.
    t0, t1, tm : (k,) arrays
        Fractions of the interval at the strip's first edge, second edge and middle.
    le0, d, s_hat, n0 : (k, 3) arrays
        The interval's first leading edge [m], leading-edge step [m], unit spanwise axis
        and untwisted normal.
    width : (k,) array [m]
        Strip width normal to x.
    """

    interval: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    tm: np.ndarray
    le0: np.ndarray
    d: np.ndarray
    s_hat: np.ndarray
    n0: np.ndarray
    width: np.ndarray

    @staticmethod
    def of(surf: Surface, nodes: list[np.ndarray]) -> _Strips:
        """The strips of ``surf`` between the spanwise ``nodes`` of each interval."""
        axes = [_interval_axes(surf, i) for i in range(len(nodes))]
        sizes = [t.size - 1 for t in nodes]
        interval = np.repeat(np.arange(len(nodes)), sizes)
        t0 = np.concatenate([t[:-1] for t in nodes])
        t1 = np.concatenate([t[1:] for t in nodes])
        span_length = np.array([float(np.linalg.norm(ax[2])) for ax in axes])
        le0, d, s_hat, n0 = (np.array([ax[k] for ax in axes])[interval] for k in (0, 1, 3, 4))
        return _Strips(
            interval=interval,
            t0=t0,
            t1=t1,
            tm=0.5 * (t0 + t1),
            le0=le0,
            d=d,
            s_hat=s_hat,
            n0=n0,
            width=span_length[interval] * (t1 - t0),
        )


def _strip_controls(spans, secs, strips: _Strips, x_cp, names):
    """Hinge axes (n_controls, k, nc, 3), gains (n_controls, k, nc) and mirror signs
    (n_controls, k) of the panels of every strip of one surface (chord fractions ``x_cp``
    of their control points)."""
    x_hat = _X_HAT
    k_strips, nc = strips.tm.size, x_cp.size
    hinge = np.zeros((len(names), k_strips, nc, 3))
    gain = np.zeros((len(names), k_strips, nc))
    sign_dup = np.ones((len(names), k_strips))
    iv = strips.interval
    for first, end, c0, c1 in spans:
        inside = (first <= iv) & (iv < end)
        se = secs[end]
        # position of each strip's centre within the control's span [0, 1]
        tau = (iv + strips.tm - first) / (end - first)
        x_h = c0.x_hinge + tau * (c1.x_hinge - c0.x_hinge)
        on = (x_cp > x_h[:, None]) & inside[:, None]
        hv = np.array(c0.hinge_vector)
        if not np.any(hv):
            hv = (se.leading_edge + c1.x_hinge * se.chord * x_hat) - (
                secs[first].leading_edge + c0.x_hinge * secs[first].chord * x_hat
            )
        hv = hv / np.linalg.norm(hv)
        k = names.index(c0.name)
        hinge[k, on] = hv
        gain[k, on] = c0.gain
        sign_dup[k, inside] = c0.sign_duplicate
    return hinge, gain, sign_dup


def _strip_panels(secs, strips: _Strips, f_chord, x_bound, x_cp):
    """Corners (k, nc, 4, 3), bound-vortex ends, control points and normals (k, nc, 3) of
    every strip's panels, the strips' centres (quarter chord, (k, 3)) and mid chords."""
    x_hat = _X_HAT
    iv, t0, t1, tm = strips.interval, strips.t0, strips.t1, strips.tm
    chord = np.array([s.chord for s in secs])
    incidence = np.array([s.incidence for s in secs])
    d_chord = np.diff(chord)[iv]  # s1.chord - s0.chord of each strip's interval
    d_inc = np.diff(incidence)[iv]
    slopes = np.array([naca4_camber_slope(s.naca, x_cp) for s in secs])
    pa = strips.le0 + t0[:, None] * strips.d
    pb = strips.le0 + t1[:, None] * strips.d
    pm = strips.le0 + tm[:, None] * strips.d
    ca = chord[iv] + t0 * d_chord
    cb = chord[iv] + t1 * d_chord
    cm = chord[iv] + tm * d_chord
    inc = incidence[iv] + tm * d_inc
    slope = (1.0 - tm)[:, None] * slopes[iv] + tm[:, None] * slopes[iv + 1]
    theta = inc[:, None] - np.arctan(slope)
    normal = np.cos(theta)[..., None] * strips.n0[:, None] + np.sin(theta)[..., None] * x_hat

    def along_chord(p, fraction, c):
        return p[:, None] + (fraction * c[:, None])[..., None] * x_hat

    corners = np.stack(
        (
            along_chord(pa, f_chord[:-1], ca),
            along_chord(pb, f_chord[:-1], cb),
            along_chord(pb, f_chord[1:], cb),
            along_chord(pa, f_chord[1:], ca),
        ),
        axis=2,
    )
    a = along_chord(pa, x_bound, ca)
    b = along_chord(pb, x_bound, cb)
    cp = along_chord(pm, x_cp, cm)
    centre = pm + (0.25 * cm)[:, None] * x_hat
    return corners, a, b, cp, normal, centre, cm


def _mirror(p, y2):
    """Points reflected in the plane y = y2 / 2."""
    q = np.array(p, dtype=np.float64)
    q[..., 1] = y2 - q[..., 1]
    return q


def _surface_panels(surf, n_chord, n_span, space_override, names) -> _SurfacePanels:
    """Lay out every strip of one surface (and of its mirror image)."""
    nc = int(n_chord) if n_chord is not None else surf.n_chord
    f_chord = spacing_fractions(nc, surf.c_space)
    x_bound = f_chord[:-1] + 0.25 * np.diff(f_chord)
    x_cp = f_chord[:-1] + 0.75 * np.diff(f_chord)
    secs = surf.sections
    strips = _Strips.of(surf, _surface_nodes(surf, n_span, space_override))
    corners, a, b, cp, normal, centre, cm = _strip_panels(secs, strips, f_chord, x_bound, x_cp)
    hinge, gain, sign_dup = _strip_controls(_control_spans(surf), secs, strips, x_cp, names)
    panels = {"corners": corners, "a": a, "b": b, "cp": cp, "normal": normal}
    controls = {"hinge": hinge, "gain": gain}
    per_strip = {"centre": centre, "chord": cm, "width": strips.width}
    per_strip.update(n0=strips.n0, span=strips.s_hat)
    k = strips.tm.size
    if surf.y_duplicate is None:
        mirror = np.full(k * nc, -1, dtype=np.int64)
    else:
        _add_mirror_images(panels, controls, per_strip, sign_dup, 2.0 * surf.y_duplicate)
        # panel j of strip 2 i (original) and of strip 2 i + 1 (its image) pair up
        mirror = np.arange(2 * k * nc).reshape(k, 2, nc)[:, ::-1].reshape(-1)
    flat = {key: v.reshape((-1,) + v.shape[2:]) for key, v in panels.items()}
    m = flat["a"].shape[0]
    flat.update({key: v.reshape(v.shape[:1] + (m,) + v.shape[3:]) for key, v in controls.items()})
    return _SurfacePanels(**flat, **per_strip, mirror=mirror)


def _add_mirror_images(panels, controls, per_strip, sign_dup, y2):
    """Follow every strip of ``panels``, ``controls`` and ``per_strip`` (dicts of arrays,
    strips along the first axis, after the control axis for ``controls``) by its mirror
    image in the plane y = y2 / 2, in place."""
    corners, a, b = panels["corners"], panels["a"], panels["b"]
    images = {
        "corners": _mirror(corners[:, :, [1, 0, 3, 2]], y2),
        "a": _mirror(b, y2),
        "b": _mirror(a, y2),
        "cp": _mirror(panels["cp"], y2),
        "normal": panels["normal"] * _MIRROR,
    }
    for key, image in images.items():
        panels[key] = np.stack((panels[key], image), axis=1).reshape((-1,) + image.shape[1:])
    for key, image in (
        ("hinge", -controls["hinge"] * _MIRROR),
        ("gain", controls["gain"] * sign_dup[..., None]),
    ):
        pair = np.stack((controls[key], image), axis=2)
        controls[key] = pair.reshape(image.shape[:1] + (2 * image.shape[1],) + image.shape[2:])
    for key, image in (
        ("centre", _mirror(per_strip["centre"], y2)),
        ("chord", per_strip["chord"]),
        ("width", per_strip["width"]),
        ("n0", per_strip["n0"] * _MIRROR),
        ("span", -per_strip["span"] * _MIRROR),
    ):
        per_strip[key] = np.stack((per_strip[key], image), axis=1).reshape((-1,) + image.shape[1:])


def _panel_areas(corners: np.ndarray) -> np.ndarray:
    """Areas of flat quadrilateral panels: half the norm of the diagonals' cross product."""
    d1 = corners[:, 2] - corners[:, 0]
    d2 = corners[:, 3] - corners[:, 1]
    return 0.5 * np.linalg.norm(np.cross(d1, d2), axis=1)


def _assemble(surfaces: list[_SurfacePanels], aircraft) -> Lattice:
    """The :class:`Lattice` of the laid-out surfaces, in body axes about r_ref, checked for
    overlapping surfaces and controls past their surface."""
    names = aircraft.control_names
    r_ref = aircraft.r_ref

    def body(points):
        return (np.asarray(points) - r_ref) @ BODY_FROM_GEOMETRY

    def body_vec(vecs):
        return np.asarray(vecs) @ BODY_FROM_GEOMETRY

    def cat(key, axis=0):
        return np.concatenate([getattr(s, key) for s in surfaces], axis=axis)

    counts = [s.a.shape[0] for s in surfaces]
    n_total = sum(counts)
    hinges = cat("hinge", axis=1) if names else np.zeros((0, n_total, 3))
    gains = cat("gain", axis=1) if names else np.zeros((0, n_total))
    starts = np.cumsum([0] + counts[:-1])
    mirror_index = np.concatenate(
        [
            np.where(s.mirror >= 0, s.mirror + start, -1)
            for s, start in zip(surfaces, starts, strict=True)
        ]
    )
    surface_index = np.repeat(np.arange(len(surfaces)), counts)
    per_strip = [s.a.shape[0] // s.chord.shape[0] for s in surfaces]
    strip_counts = [s.chord.shape[0] for s in surfaces]
    strip_index = np.repeat(np.arange(sum(strip_counts)), np.repeat(per_strip, strip_counts))
    corners = cat("corners")
    _check_overlaps(body(cat("cp")), surface_index, aircraft)
    _check_control_extent(gains, names, aircraft)
    planes = {s.y_duplicate for s in aircraft.surfaces}
    mirror_plane = None
    if None not in planes and len(planes) == 1:
        mirror_plane = planes.pop() - float(r_ref[1])
    return Lattice(
        corners=body(corners),
        bound_a=body(cat("a")),
        bound_b=body(cat("b")),
        control_points=body(cat("cp")),
        normals=body_vec(cat("normal")),
        control_hinges=body_vec(hinges),
        control_gains=gains,
        areas=_panel_areas(corners),
        surface_index=surface_index,
        strip_index=strip_index,
        strip_centres=body(cat("centre")),
        strip_chords=cat("chord"),
        strip_widths=cat("width"),
        strip_normals=body_vec(cat("n0")),
        strip_span_axes=body_vec(cat("span")),
        control_names=names,
        surface_names=tuple(s.name for s in aircraft.surfaces),
        reference=Reference(
            S=aircraft.S_ref, b=aircraft.b_ref, c=aircraft.c_ref, r_ref=aircraft.r_ref
        ),
        mach=aircraft.mach,
        core=CORE_FRACTION * aircraft.b_ref,
        mirror_index=mirror_index,
        mirror_plane=mirror_plane,
    )
