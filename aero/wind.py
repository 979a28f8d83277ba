"""Wind fields with exact velocity gradients, and the encounter presets.

Every field maps earth-axis positions to the wind and its gradient tensor:

    vel_e, grad_e = field.evaluate(points_e, t)      # t [s], default 0

Axes and units
--------------
Earth axes NED: X north, Y east, Z down [m]; the altitude is ``h = -Z``. The wind
``vel_e = (U, V, W)`` [m/s] has W positive *down*. The gradient tensor [1/s] is
``grad_e[..., i, j] = dU_i / dX_j`` (row = velocity component, column = direction), so
that near a point ``x0`` the wind is ``vel(x) = vel(x0) + grad(x0) (x - x0)``. Its trace
is the divergence; an incompressible field has ``trace(grad_e) = 0``.

Models
------
This module is the public face of the wind side; the pieces live below it:

- :mod:`aero.windfield`: :class:`WindField`, the interface (``evaluate(points_e, t=0)``,
  ``time_derivative(points_e, t=0)``, ``is_steady``);
- :mod:`aero.fields`: :class:`UniformWind`, :class:`LinearWind`, :class:`AmbientWind`
  (power or log profile), :class:`Swirl`, :class:`Superposed`, :class:`Translating`;
- :mod:`aero.microburst`: the axisymmetric :class:`Vicroy`, :class:`OsegueraBowles`,
  :class:`VortexRing`;
- :mod:`aero.cells`: :class:`EllipticalCell` (elliptical, rotated potential cells) and
  :class:`TiltedRing` (a tilted ring with its ground image);
- :mod:`aero.gridded`: :class:`GriddedWind` (NPZ) and :func:`open_gridded` (CF netCDF
  or Zarr, lazy, through the optional xarray/Dask extra);
- :mod:`aero.hazard`: the F-factor hazard index (:func:`f_factor`, its 1-km
  :func:`f_factor_average`, :data:`F_FACTOR_ALERT`);
- :mod:`aero.presets`: the named encounter cases (:class:`WindPreset`, :data:`PRESETS`,
  :func:`get_preset`, :func:`preset_catalogue`).

Every module imports only :mod:`aero.windfield` and the modules above it in this list,
never one below: no import cycle (the old ``aero.wind`` <-> ``aero.microburst`` pair).

All analytic gradients are closed-form (numpy/scipy only; no automatic
differentiation), checked in the tests against central differences of the velocity.
"""

from __future__ import annotations

from aero.cells import EllipticalCell, TiltedRing
from aero.fields import AmbientWind, LinearWind, Superposed, Swirl, Translating, UniformWind
from aero.gridded import CFGriddedWind, GriddedWind, open_gridded, read_wind_file
from aero.hazard import F_FACTOR_ALERT, f_factor, f_factor_average
from aero.microburst import OsegueraBowles, Vicroy, VortexRing
from aero.presets import DEFAULT_PRESET, PRESETS, WindPreset, get_preset, preset_catalogue
from aero.windfield import SPEED_OF_SOUND, WindField

__all__ = [
    "WindField",
    "SPEED_OF_SOUND",
    "UniformWind",
    "LinearWind",
    "AmbientWind",
    "Swirl",
    "Superposed",
    "Translating",
    "Vicroy",
    "OsegueraBowles",
    "VortexRing",
    "EllipticalCell",
    "TiltedRing",
    "GriddedWind",
    "CFGriddedWind",
    "open_gridded",
    "read_wind_file",
    "WindPreset",
    "PRESETS",
    "DEFAULT_PRESET",
    "get_preset",
    "preset_catalogue",
    "F_FACTOR_ALERT",
    "f_factor",
    "f_factor_average",
]
