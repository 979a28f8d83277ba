"""Simple and composite wind fields: uniform, linear, an ambient wind profile, a swirl,
superposition and translation (all with exact gradients).

Axes, units and the interface: :mod:`aero.windfield`. Exported by :mod:`aero.wind`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aero.errors import WindFieldError
from aero.microburst import _phi_terms
from aero.windfield import WindField, _positive, _scalar, _vector

# ----------------------------------------------------------------------------------------
# simple fields


@dataclass(frozen=True)
class UniformWind(WindField):
    """A uniform wind: ``vel_e(x) = vel_e``, zero gradient.

    Parameters
    ----------
    vel_e : (3,) array_like [m/s]
        Wind ``(U, V, W)`` in NED axes (W positive down).

    Examples
    --------
    >>> vel, grad = UniformWind([5.0, 0.0, 0.0]).evaluate([[0.0, 0.0, -100.0]])
    >>> vel.tolist(), float(abs(grad).max())
    ([[5.0, 0.0, 0.0]], 0.0)
    """

    vel_e: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "vel_e", _vector(self.vel_e, (3,), "vel_e", "m/s"))

    def _evaluate(self, points):
        n = points.shape[0]
        return np.broadcast_to(self.vel_e, (n, 3)).copy(), np.zeros((n, 3, 3))


@dataclass(frozen=True)
class LinearWind(WindField):
    """An exactly linear wind: ``vel_e(x) = vel0_e + G_e (x - origin)``.

    Parameters
    ----------
    vel0_e : (3,) array_like [m/s]
        Wind at ``origin``, NED axes.
    G_e : (3, 3) array_like [1/s]
        Constant gradient, ``G_e[i, j] = dU_i/dX_j``. It need not be traceless (a sweep
        of a single component, e.g. dW/dZ alone, is a legitimate numerical experiment).
    origin : (3,) array_like [m], default (0, 0, 0)
        Reference point, NED.

    Examples
    --------
    >>> f = LinearWind([0.0, 0.0, 0.0], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.1]])
    >>> float(f.velocity([0.0, 0.0, 10.0])[2])
    1.0
    """

    vel0_e: np.ndarray
    G_e: np.ndarray
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "vel0_e", _vector(self.vel0_e, (3,), "vel0_e", "m/s"))
        object.__setattr__(self, "G_e", _vector(self.G_e, (3, 3), "G_e", "1/s"))
        object.__setattr__(self, "origin", _vector(self.origin, (3,), "origin", "m"))

    def _evaluate(self, points):
        n = points.shape[0]
        vel = self.vel0_e + (points - self.origin) @ self.G_e.T
        return vel, np.broadcast_to(self.G_e, (n, 3, 3)).copy()


# ----------------------------------------------------------------------------------------
# ambient wind profile

_PROFILE_LAWS = ("power", "log")


@dataclass(frozen=True)
class AmbientWind(WindField):
    """A horizontal ambient wind that grows with height (power or logarithmic law).

    Parameters
    ----------
    speed : float [m/s]
        Wind speed at the reference height ``h_ref``; >= 0.
    direction : float [rad], keyword, default 0
        Direction the wind blows *towards*, from north (X) towards east (Y): 0 is a wind
        towards the north (a southerly wind), pi/2 a wind towards the east.
    h_ref : float [m], keyword, default 10
        Reference height; > 0.
    law : {"power", "log"}, keyword, default "power"
        ``f(h) = speed (h/h_ref)^exponent`` or ``f(h) = speed ln(h/z0) / ln(h_ref/z0)``.
    exponent : float [-], keyword, default 1/7
        Power-law exponent, 0 < exponent <= 1 (1/7: the classical neutral value).
    z0 : float [m], keyword, default 0.03
        Roughness length of the log law (0.03 m: open flat terrain), 0 < z0 < h_min.
    h_min : float [m], keyword, default 1
        Below this height both laws (singular at the ground) are replaced by the straight
        line from zero at the ground to ``f(h_min)``; > 0.

    Notes
    -----
    ``U = f(h) cos(direction)``, ``V = f(h) sin(direction)``, ``W = 0``; the only
    gradients are ``dU/dZ = -f'(h) cos(direction)``, ``dV/dZ = -f'(h) sin(direction)``
    (``h = -Z``), with ``f' = exponent f/h`` (power) or ``speed / (h ln(h_ref/z0))`` (log)
    above ``h_min`` and ``f(h_min)/h_min`` below. The field is horizontal and uniform in
    X and Y, so it is divergence-free and ``w = 0`` at the ground; its gradient jumps at
    ``h_min`` (the velocity is continuous). It is defined for ``h >= 0`` only.

    Examples
    --------
    >>> f = AmbientWind(10.0, direction=0.0, h_ref=10.0)
    >>> round(float(f.velocity([0.0, 0.0, -10.0])[0]), 12)
    10.0
    """

    speed: float
    direction: float = 0.0
    h_ref: float = 10.0
    law: str = "power"
    exponent: float = 1.0 / 7.0
    z0: float = 0.03
    h_min: float = 1.0

    def __post_init__(self):
        speed = _scalar(self.speed, "speed", "m/s")
        if speed < 0.0:
            raise WindFieldError(f"speed must be >= 0 m/s, got {speed} m/s")
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "direction", _scalar(self.direction, "direction", "rad"))
        for name in ("h_ref", "z0", "h_min"):
            object.__setattr__(self, name, _positive(getattr(self, name), name, "m"))
        if self.law not in _PROFILE_LAWS:
            raise WindFieldError(f"law must be one of {', '.join(_PROFILE_LAWS)}, got {self.law!r}")
        exponent = _scalar(self.exponent, "exponent", "(dimensionless)")
        if not 0.0 < exponent <= 1.0:
            raise WindFieldError(f"exponent must be in (0, 1], got {exponent}")
        object.__setattr__(self, "exponent", exponent)
        if self.law == "log" and not (self.z0 < self.h_min and self.z0 < self.h_ref):
            raise WindFieldError(
                f"z0 must be < h_min and < h_ref for the log law, got z0 = {self.z0} m, "
                f"h_min = {self.h_min} m, h_ref = {self.h_ref} m"
            )

    def profile(self, h) -> tuple[np.ndarray, np.ndarray]:
        """Speed ``f(h)`` [m/s] and its height derivative ``f'(h)`` [1/s] at heights h [m]."""
        h = np.asarray(h, dtype=np.float64)
        hh = np.maximum(h, self.h_min)
        if self.law == "power":
            f = self.speed * (hh / self.h_ref) ** self.exponent
            df = self.exponent * f / hh
        else:
            scale = self.speed / np.log(self.h_ref / self.z0)
            f = scale * np.log(hh / self.z0)
            df = scale / hh
        low = h < self.h_min
        slope = f / self.h_min  # only used where h < h_min (then f = f(h_min))
        return np.where(low, slope * h, f), np.where(low, slope, df)

    def _evaluate(self, points):
        h = -points[:, 2]
        if np.any(h < 0.0):
            k = int(np.argmax(h < 0.0))
            raise WindFieldError(
                f"AmbientWind is defined above the ground only: altitude must be >= 0 m, "
                f"got h = {h[k]} m at point {k}"
            )
        f, df = self.profile(h)
        c, s = np.cos(self.direction), np.sin(self.direction)
        n = points.shape[0]
        vel = np.zeros((n, 3))
        vel[:, 0] = f * c
        vel[:, 1] = f * s
        grad = np.zeros((n, 3, 3))
        grad[:, 0, 2] = -df * c
        grad[:, 1, 2] = -df * s
        return vel, grad


# ----------------------------------------------------------------------------------------
# swirl


@dataclass(frozen=True)
class Swirl(WindField):
    """A swirl about a vertical axis (a Lamb-Oseen vortex), which adds vertical vorticity.

    Parameters
    ----------
    Gamma : float [m^2/s]
        Circulation far from the axis; > 0 turns clockwise seen from above (from north
        towards east, the sense of a positive yaw), < 0 the other way.
    r_core : float [m]
        Core radius; > 0. The swirl speed peaks at ``1.1209 r_core``.
    depth : float [m], keyword, default inf
        Height scale of the decay ``g(h) = exp(-h/depth)``; inf: the same at all heights.
    center : (2,) array_like [m], keyword, default (0, 0)
        Axis position (X_c, Y_c), NED.

    Notes
    -----
    ``v_theta(r) = Gamma/(2 pi r) [1 - exp(-r^2/r_core^2)]``, written as ``Omega(r) =
    v_theta/r = Gamma/(2 pi r_core^2) phi(r^2/r_core^2)`` with ``phi(x) = (1 - e^-x)/x``:
    ``U = -Omega g dY``, ``V = Omega g dX``, ``W = 0``. Horizontally a pure rotation
    about the axis, so ``dU/dX + dV/dY = 0`` for any ``g(h)``: divergence-free, ``w = 0``
    everywhere, and ``dV/dX - dU/dY = (1/r) d(r v_theta)/dr g`` (the vertical vorticity
    the potential cells lack). Defined for ``h >= 0``.
    """

    Gamma: float
    r_core: float
    depth: float = float("inf")
    center: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def __post_init__(self):
        object.__setattr__(self, "Gamma", _scalar(self.Gamma, "Gamma", "m^2/s"))
        object.__setattr__(self, "r_core", _positive(self.r_core, "r_core", "m"))
        depth = float(self.depth) if self.depth == float("inf") else None
        if depth is None:
            depth = _positive(self.depth, "depth", "m")
        object.__setattr__(self, "depth", depth)
        object.__setattr__(self, "center", _vector(self.center, (2,), "center", "m"))

    def _evaluate(self, points):
        h = -points[:, 2]
        if np.any(h < 0.0):
            k = int(np.argmax(h < 0.0))
            raise WindFieldError(
                f"Swirl is defined above the ground only: altitude must be >= 0 m, "
                f"got h = {h[k]} m at point {k}"
            )
        dx = points[:, 0] - self.center[0]
        dy = points[:, 1] - self.center[1]
        rc2 = self.r_core**2
        x = (dx * dx + dy * dy) / rc2
        phi, xphi1, _, _ = _phi_terms(x)
        c0 = self.Gamma / (2.0 * np.pi * rc2)
        if np.isinf(self.depth):
            g = np.ones_like(h)
            g_h = np.zeros_like(h)
        else:
            g = np.exp(-h / self.depth)
            g_h = -g / self.depth
        om = c0 * phi * g
        # dOmega/dX = c0 phi'(x) 2 dX / rc2 g; phi'(x) 2/rc2 = 2 (x phi')/(r^2) -> write
        # with (x phi') / x / rc2 to stay finite on the axis: phi'(0) = -1/2.
        phi1 = np.divide(xphi1, x, out=np.full_like(x, -0.5), where=x > 0.0)
        k1 = 2.0 * c0 * phi1 * g / rc2  # dOmega/dX = k1 dX
        n = points.shape[0]
        vel = np.zeros((n, 3))
        vel[:, 0] = -om * dy
        vel[:, 1] = om * dx
        grad = np.zeros((n, 3, 3))
        grad[:, 0, 0] = -k1 * dx * dy
        grad[:, 0, 1] = -(om + k1 * dy * dy)
        grad[:, 1, 0] = om + k1 * dx * dx
        grad[:, 1, 1] = k1 * dx * dy
        # d/dZ = -d/dh
        grad[:, 0, 2] = c0 * phi * g_h * dy
        grad[:, 1, 2] = -c0 * phi * g_h * dx
        return vel, grad


# ----------------------------------------------------------------------------------------
# composition: superposition and translation


@dataclass(frozen=True, eq=False)
class Superposed(WindField):
    """The sum of several wind fields (cells, an ambient wind, a swirl ...).

    Parameters
    ----------
    fields : sequence of WindField
        At least one; velocities, gradients and time derivatives add. Continuity and the
        ground condition hold for the sum when they hold for each part.
    """

    fields: tuple

    def __post_init__(self):
        parts = tuple(self.fields)
        if not parts:
            raise WindFieldError("fields must hold at least one WindField, got none")
        for k, f in enumerate(parts):
            if not isinstance(f, WindField):
                raise WindFieldError(f"fields[{k}] must be a WindField, got {type(f).__name__}")
        object.__setattr__(self, "fields", parts)

    @property
    def is_steady(self) -> bool:  # noqa: D102 (see WindField)
        return all(f.is_steady for f in self.fields)

    def _evaluate(self, points):
        return self._evaluate_at(points, 0.0)

    def _evaluate_at(self, points, t):
        vel = np.zeros((points.shape[0], 3))
        grad = np.zeros((points.shape[0], 3, 3))
        for f in self.fields:
            v, g = f._evaluate_at(points, t)
            vel += v
            grad += g
        return vel, grad

    def _time_derivative(self, points, t):
        rate = np.zeros((points.shape[0], 3))
        for f in self.fields:
            if not f.is_steady:
                rate += f._time_derivative(points, t)
        return rate


@dataclass(frozen=True, eq=False)
class Translating(WindField):
    """A wind field carried along at a constant horizontal velocity (a moving cell).

    Parameters
    ----------
    field : WindField
        The field as it is at ``t = 0``.
    translation : (2,) array_like [m/s]
        Translation velocity (north, east); its magnitude must be below the speed of
        sound (an incompressible model means nothing near it).

    Notes
    -----
    ``W(x, t) = W_0(x - c t)`` with ``c = (c_N, c_E, 0)``: the gradient is the field's at
    the shifted point, the local rate is ``dW/dt = -grad c`` (plus the inner field's own
    rate if it is not steady). Continuity and the ground condition are the inner field's.
    """

    field: WindField
    translation: np.ndarray

    is_steady = False

    def __post_init__(self):
        from aero.windfield import SPEED_OF_SOUND

        if not isinstance(self.field, WindField):
            raise WindFieldError(f"field must be a WindField, got {type(self.field).__name__}")
        c = _vector(self.translation, (2,), "translation", "m/s")
        speed = float(np.hypot(c[0], c[1]))
        if speed >= SPEED_OF_SOUND:
            raise WindFieldError(
                f"translation must be slower than sound ({SPEED_OF_SOUND} m/s), got {speed:.6g} m/s"
            )
        object.__setattr__(self, "translation", c)

    def _shifted(self, points, t):
        shift = np.zeros_like(points)
        tt = np.asarray(t, dtype=np.float64)
        shift[:, 0] = self.translation[0] * tt
        shift[:, 1] = self.translation[1] * tt
        return points - shift

    def _evaluate(self, points):
        return self.field._evaluate_at(points, 0.0)

    def _evaluate_at(self, points, t):
        return self.field._evaluate_at(self._shifted(points, t), t)

    def _time_derivative(self, points, t):
        moved = self._shifted(points, t)
        _, grad = self.field._evaluate_at(moved, t)
        rate = -(grad[:, :, 0] * self.translation[0] + grad[:, :, 1] * self.translation[1])
        if not self.field.is_steady:
            rate = rate + self.field._time_derivative(moved, t)
        return rate
