"""Wind-shear aerodynamic coefficients (Vicroy 1989, Eqs. 8-11): the data object.

Stage 4 of the pipeline (geometry -> lattice -> solution -> coefficients). The lattice
stage fills an :class:`AeroCoefficients`; the lateral and encounter stages read it.

Conventions
-----------
Rows (coefficients): ``C_L, C_D, C_Y, C_l, C_m, C_n``. ``C_L`` and ``C_D`` are the lift
and (induced) drag, normal to and along the free stream (stability/wind axes);
``C_Y, C_l, C_m, C_n`` are side force and rolling, pitching, yawing moments in *body
axes* (x forward, y right, z down) about the moment reference point.

Columns (gradients): ``u_x, u_y, u_z, v_x, v_y, v_z, w_x, w_y, w_z``, the body-axis wind
velocity gradient tensor ``G_b[i, j] = d(u_i)/d(x_j)`` flattened row by row
(``G_b.reshape(9)``).

Nondimensionalisation (Eq. 11): ``C_X_s = dC_X / d(s l_X / (2 V))`` with
``l_X = cbar`` for C_L, C_D, C_m and ``l_X = b`` for C_Y, C_l, C_n, so that

    dC_X = sum_k (alpha C + D)[X, k] * G_k * l_X / (2 V).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aero.checks import frozen_array
from aero.errors import FlowConditionError

ROWS: tuple[str, ...] = ("C_L", "C_D", "C_Y", "C_l", "C_m", "C_n")
COLUMNS: tuple[str, ...] = ("u_x", "u_y", "u_z", "v_x", "v_y", "v_z", "w_x", "w_y", "w_z")
RATES: tuple[str, ...] = ("p", "q", "r")
#: Which reference length each row is made nondimensional with: "c" (cbar) or "b" (span).
ROW_LENGTH: tuple[str, ...] = ("c", "c", "b", "b", "c", "b")


def _frozen(value, shape: tuple[int, ...] | None, name: str) -> np.ndarray:
    return frozen_array(value, shape, name, FlowConditionError)


@dataclass(frozen=True)
class Reference:
    """Reference values: area S [m^2], span b [m], chord cbar [m], r_ref [m] (geometry axes)."""

    S: float
    b: float
    c: float
    r_ref: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        for name in ("S", "b", "c"):
            value = float(getattr(self, name))
            if not np.isfinite(value) or value <= 0.0:
                raise FlowConditionError(f"reference {name} must be > 0, got {value}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "r_ref", _frozen(self.r_ref, (3,), "r_ref"))

    @property
    def row_lengths(self) -> np.ndarray:
        """(6,) array [m]: l_X of each row of ROWS (cbar or b)."""
        return np.array([self.c if k == "c" else self.b for k in ROW_LENGTH])


@dataclass(frozen=True)
class AeroCoefficients:
    """Aerodynamic and wind-shear coefficients of one configuration at one condition.

    Attributes
    ----------
    alpha, beta : float [rad]
        Condition at which ``shear``, ``rates``, ``alpha_beta``, ``controls`` and
        ``totals`` were computed.
    mach : float
    reference : Reference
    shear : (6, 9) array
        Exact shear coefficients ``C_X_s`` at ``alpha, beta`` (rows ROWS, columns COLUMNS).
    C, D : (6, 9) arrays
        Slope [per rad] and intercept of the paper's linear model
        ``C_X_s(alpha) = C alpha + D`` (Eq. 10).
    linearity : (6, 9) array
        Largest deviation of the exact ``C_X_s(alpha)`` from ``C alpha + D`` over the
        fitting range, in the units of the coefficient.
    rates : (6, 3) array
        Rate derivatives per ``p b/2V``, ``q cbar/2V``, ``r b/2V`` about r_ref.
    alpha_beta : (6, 2) array
        ``dC_X/dalpha`` and ``dC_X/dbeta`` [per rad].
    controls : (6, n_controls) array
        Control derivatives per rad of control variable (gain applied).
    control_names : tuple of str
    totals : (6,) array
        The coefficients themselves at the condition (uniform flow, zero rates).
    n_panels : int
    deflections : (n_controls,) array [rad] or None
        Control variables (order of ``control_names``) of the state at which everything
        above was computed; None means all zero.
    """

    alpha: float
    beta: float
    mach: float
    reference: Reference
    shear: np.ndarray
    C: np.ndarray
    D: np.ndarray
    linearity: np.ndarray
    rates: np.ndarray
    alpha_beta: np.ndarray
    controls: np.ndarray
    control_names: tuple[str, ...]
    totals: np.ndarray
    n_panels: int
    deflections: np.ndarray | None = None

    def __post_init__(self):
        for name in ("alpha", "beta", "mach"):
            value = float(getattr(self, name))
            if not np.isfinite(value):
                raise FlowConditionError(f"{name} must be finite, got {value}")
            object.__setattr__(self, name, value)
        for name in ("shear", "C", "D", "linearity"):
            object.__setattr__(self, name, _frozen(getattr(self, name), (6, 9), name))
        object.__setattr__(self, "rates", _frozen(self.rates, (6, 3), "rates"))
        object.__setattr__(self, "alpha_beta", _frozen(self.alpha_beta, (6, 2), "alpha_beta"))
        names = tuple(self.control_names)
        object.__setattr__(self, "control_names", names)
        object.__setattr__(self, "controls", _frozen(self.controls, (6, len(names)), "controls"))
        object.__setattr__(self, "totals", _frozen(self.totals, (6,), "totals"))
        defl = np.zeros(len(names)) if self.deflections is None else self.deflections
        object.__setattr__(self, "deflections", _frozen(defl, (len(names),), "deflections"))

    def shear_at(self, alpha) -> np.ndarray:
        """Shear coefficients of the linear model at ``alpha`` [rad], shape (..., 6, 9)."""
        a = np.asarray(alpha, dtype=np.float64)[..., None, None]
        return a * self.C + self.D

    def increments(self, G_b, V, alpha) -> np.ndarray:
        """Coefficient changes due to gradients, Eq. 11: shape (..., 6).

        Parameters
        ----------
        G_b : (..., 3, 3) array [1/s], body-axis gradient tensor, G[i, j] = du_i/dx_j
        V : (...) array [m/s], true airspeed
        alpha : (...) array [rad], local angle of attack (linear model ``alpha C + D``)
        """
        G = np.asarray(G_b, dtype=np.float64)
        if G.shape[-2:] != (3, 3):
            raise FlowConditionError(f"G_b must have shape (..., 3, 3), got {G.shape}")
        V = np.asarray(V, dtype=np.float64)
        if np.any(~np.isfinite(V)) or np.any(V <= 0.0):
            raise FlowConditionError("airspeed V must be finite and > 0 m/s")
        g = G.reshape(G.shape[:-2] + (9,))
        s = np.einsum("...ij,...j->...i", self.shear_at(alpha), g)
        return s * self.reference.row_lengths / (2.0 * V[..., None])

    def derivative(self, name: str) -> float:
        """A conventional derivative by its textbook name, e.g. ``"C_l_beta"``, ``"C_n_r"``,
        ``"C_m_delta_elevator"`` or a shear coefficient ``"C_l_w_y"`` (at ``alpha``)."""
        for i, row in enumerate(ROWS):
            prefix = row + "_"
            if not name.startswith(prefix):
                continue
            rest = name[len(prefix) :]
            if rest in ("alpha", "beta"):
                return float(self.alpha_beta[i, ("alpha", "beta").index(rest)])
            if rest in RATES:
                return float(self.rates[i, RATES.index(rest)])
            if rest in COLUMNS:
                return float(self.shear[i, COLUMNS.index(rest)])
            if rest.startswith("delta_") and rest[6:] in self.control_names:
                return float(self.controls[i, self.control_names.index(rest[6:])])
        valid = ", ".join(ROWS)
        raise KeyError(
            f"unknown derivative {name!r}: use <row>_<alpha|beta|p|q|r|u_x..w_z|delta_NAME>"
            f" with row one of {valid}"
        )
