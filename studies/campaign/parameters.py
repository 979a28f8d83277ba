"""The parameters a campaign can vary, one registry entry each.

A case is a tuple of values, one per entry of :data:`PARAMETERS` in registry order. Each
entry knows its unit, its valid values, its default and how it changes the *case setup*
(:class:`CaseSetup`: wind preset and field, crossing height, track offset, configuration);
the entries are applied in registry order, so an entry may rely on those before it (the
``preset`` entry comes first: it chooses the field that the scale factors then change).

Adding a parameter is adding one :class:`Parameter` to :data:`PARAMETERS` (and, if it
changes the wind field in a new way, the function that does it).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from aero.errors import StudyError

#: Ground-track half-window of the paper-surrogate paths [m] (each preset's own window is
#: used: the certification cases end at touchdown).
WINDOW = 3000.0

#: Glide-path angle of every campaign path [rad] (the paper's 3 deg).
GAMMA = math.radians(3.0)

#: Lowest crossing height that keeps a whole +-3 km window above the ground [m].
MIN_CROSSING_HEIGHT = WINDOW * math.tan(GAMMA)

#: Radius field of the models an ellipse can stretch (aero.cells.EllipticalCell).
_RADIUS = {"Vicroy": "r_p", "OsegueraBowles": "R"}


@dataclass(frozen=True, eq=False)
class CaseSetup:
    """What one case flies through and with what (built by :func:`case_setup`).

    Attributes
    ----------
    preset : aero.wind.WindPreset
        The named preset the field starts from.
    field : aero.wind.WindField
        The wind field after every parameter was applied.
    crossing_height : float [m]
        Height of the glide path abeam the microburst centre.
    lateral_offset : float [m]
        Track offset from the microburst axis (positive: centre to the left).
    aircraft : str
        Configuration name (``aero.aircraft.AIRCRAFT_NAMES``).
    lateral_model : str
        Airplane of the frozen-path dynamics (``lateral.airplane.MODELS``).
    """

    preset: object
    field: object
    crossing_height: float
    lateral_offset: float
    aircraft: str
    lateral_model: str = "consistent"


@dataclass(frozen=True)
class Parameter:
    """One design parameter of a campaign.

    Attributes
    ----------
    name : str
        Name in the spec's ``[parameters]`` table and in the results (a coordinate).
    unit : str
        Unit of its values (SI; ``"-"`` for factors, ``""`` for names).
    description : str
        What it is, in one sentence.
    default : float, str or None
        Value when the spec does not name the parameter; None: resolved by
        ``resolve_default`` from the values before it.
    choices : callable or None
        For a named (categorical) parameter: returns the valid names. None: a number.
    lower, upper : float
        Valid numeric values ``lower <= x <= upper`` (``lower_open``: ``lower < x``).
    apply : callable ``(CaseSetup, value) -> CaseSetup``
        How the value changes the case.
    configuration : bool
        True if the value selects the lattice configuration (the lattice work is done
        once per distinct configuration and shared by its cases).
    resolve_default : callable or None
        ``(dict of the case's named values) -> value`` when ``default`` is None (e.g. the
        preset's crossing height).
    """

    name: str
    unit: str
    description: str
    default: float | str | None
    apply: Callable
    choices: Callable | None = None
    lower: float = -math.inf
    upper: float = math.inf
    lower_open: bool = False
    configuration: bool = False
    resolve_default: Callable | None = None

    @property
    def categorical(self) -> bool:
        """True for a parameter whose values are names."""
        return self.choices is not None

    def check(self, value):
        """The value, validated (a number as float, a name as str).

        Raises
        ------
        aero.errors.StudyError
            A value of the wrong kind, a name not in ``choices()`` (the message lists the
            valid ones) or a number outside ``[lower, upper]``.
        """
        if self.categorical:
            valid = self.choices()
            if not isinstance(value, str) or value not in valid:
                raise StudyError(
                    f"parameter {self.name}: unknown value {value!r}; valid: {', '.join(valid)}"
                )
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise StudyError(f"parameter {self.name} must be a number, got {value!r}")
        x = float(value)
        low_ok = x > self.lower if self.lower_open else x >= self.lower
        if not (math.isfinite(x) and low_ok and x <= self.upper):
            lo = "(" if self.lower_open else "["
            raise StudyError(
                f"parameter {self.name} must be in {lo}{self.lower:g}, {self.upper:g}] "
                f"{self.unit}, got {value!r}"
            )
        return x


# ----------------------------------------------------------------------------------------
# how the scale factors change each microburst model

#: Per wind model: the fields a scale factor multiplies, as ``(field, exponent)`` pairs.
#: ``strength`` scales the velocity (the peak outflow at fixed geometry), ``size`` the
#: horizontal lengths at fixed peak outflow, ``height`` the vertical lengths.
_SCALING: dict[str, dict[str, tuple[tuple[str, float], ...]]] = {
    # u_r peaks at u_m (lambda is derived from u_m and r_p)
    "Vicroy": {
        "strength": (("u_m", 1.0),),
        "size": (("r_p", 1.0),),
        "height": (("z_m", 1.0),),
    },
    # u_r ~ lambda R f(r/R) F(h/z*, eps/z*): the peak outflow scales with lambda R
    "OsegueraBowles": {
        "strength": (("lambda_", 1.0),),
        "size": (("R", 1.0), ("lambda_", -1.0)),
        "height": (("z_star", 1.0), ("eps", 1.0)),
    },
    # the induced velocity scales with Gamma / R_ring (its peak also depends on Z_ring / R_ring)
    "VortexRing": {
        "strength": (("Gamma", 1.0),),
        "size": (("R_ring", 1.0), ("r_core", 1.0), ("Gamma", 1.0)),
        "height": (("Z_ring", 1.0),),
    },
}


def _scale(kind: str):
    def apply(setup: CaseSetup, value: float) -> CaseSetup:
        if value == 1.0:
            return setup
        model = type(setup.field).__name__
        if model not in _SCALING:
            raise StudyError(
                f"parameter {kind}_scale: the wind model {model} of preset "
                f"{setup.preset.name!r} has no {kind} scaling; scalable: {', '.join(_SCALING)}"
            )
        changes = {
            name: getattr(setup.field, name) * value**power for name, power in _SCALING[model][kind]
        }
        field = dataclasses.replace(setup.field, **changes)
        return dataclasses.replace(setup, field=field)

    return apply


@functools.cache
def _preset(name: str):
    from aero.wind import get_preset

    return get_preset(name)


def _preset_names() -> tuple[str, ...]:
    from aero.wind import PRESETS

    return tuple(PRESETS)


def _aircraft_names() -> tuple[str, ...]:
    from aero.aircraft import AIRCRAFT_NAMES

    return tuple(AIRCRAFT_NAMES)


def _lateral_models() -> tuple[str, ...]:
    from lateral.airplane import MODELS

    return tuple(MODELS)


def _apply_aspect(setup: CaseSetup, value: float) -> CaseSetup:
    if value == 1.0:
        return setup
    from aero.cells import EllipticalCell

    model = setup.field
    r = getattr(model, _RADIUS[type(model).__name__])
    return dataclasses.replace(setup, field=EllipticalCell(model, a=r, b=value * r))


def _apply_orientation(setup: CaseSetup, value: float) -> CaseSetup:
    if value == 0.0:
        return setup
    return dataclasses.replace(setup, field=dataclasses.replace(setup.field, orientation=value))


def _apply_translation_speed(setup: CaseSetup, value: float) -> CaseSetup:
    if value == 0.0:
        return setup
    from aero.fields import Translating

    return dataclasses.replace(setup, field=Translating(setup.field, translation=(value, 0.0)))


def _apply_translation_direction(setup: CaseSetup, value: float) -> CaseSetup:
    if value == 0.0:
        return setup
    f = setup.field
    c = float(f.translation[0])
    moved = dataclasses.replace(f, translation=(c * math.cos(value), c * math.sin(value)))
    return dataclasses.replace(setup, field=moved)


def _apply_preset(setup: CaseSetup, value: str) -> CaseSetup:
    p = _preset(value)
    return dataclasses.replace(setup, preset=p, field=p.field, crossing_height=p.crossing_height)


#: The registry, in the order the entries are applied (and the coordinates are listed).
PARAMETERS: tuple[Parameter, ...] = (
    Parameter(
        "aircraft",
        "",
        "configuration flown (lattice computed once per configuration)",
        "twin-jet",
        apply=lambda s, v: dataclasses.replace(s, aircraft=v),
        choices=_aircraft_names,
        configuration=True,
    ),
    Parameter(
        "lateral_model",
        "",
        "airplane of the frozen-path dynamics metrics: 'consistent' (the aircraft trimmed on "
        "the lattice; needs flaps: twin-jet-landing) or 'paper' (the paper-faithful airplane, "
        "whatever the aircraft)",
        "consistent",
        apply=lambda s, v: dataclasses.replace(s, lateral_model=v),
        choices=_lateral_models,
        configuration=True,
    ),
    Parameter(
        "preset",
        "",
        "named wind preset the field starts from (aero.wind.PRESETS)",
        "vicroy",
        apply=_apply_preset,
        choices=_preset_names,
    ),
    Parameter(
        "strength_scale",
        "-",
        "factor on the preset's velocity scale (its peak outflow at fixed geometry)",
        1.0,
        apply=_scale("strength"),
        lower=0.0,
        upper=10.0,
        lower_open=True,
    ),
    Parameter(
        "size_scale",
        "-",
        "factor on the preset's horizontal lengths (radius) at fixed peak outflow",
        1.0,
        apply=_scale("size"),
        lower=0.0,
        upper=10.0,
        lower_open=True,
    ),
    Parameter(
        "height_scale",
        "-",
        "factor on the preset's vertical lengths (outflow height or ring altitude)",
        1.0,
        apply=_scale("height"),
        lower=0.0,
        upper=10.0,
        lower_open=True,
    ),
    Parameter(
        "aspect_ratio",
        "-",
        "ellipse of the cell: semi-axis across over along (the preset's radius), 1 = round "
        "(Vicroy and Oseguera-Bowles cells; aero.cells.EllipticalCell)",
        1.0,
        apply=_apply_aspect,
        lower=0.0,
        upper=10.0,
        lower_open=True,
    ),
    Parameter(
        "orientation",
        "rad",
        "direction of the ellipse's first axis from north towards east (needs aspect_ratio != 1)",
        0.0,
        apply=_apply_orientation,
        lower=-math.pi,
        upper=math.pi,
    ),
    Parameter(
        "translation_speed",
        "m/s",
        "speed at which the cell drifts (aero.fields.Translating; it is at its preset "
        "position when the airplane is abeam it)",
        0.0,
        apply=_apply_translation_speed,
        lower=0.0,
        upper=100.0,
    ),
    Parameter(
        "translation_direction",
        "rad",
        "direction of the drift from north towards east (needs translation_speed > 0)",
        0.0,
        apply=_apply_translation_direction,
        lower=-math.pi,
        upper=math.pi,
    ),
    Parameter(
        "crossing_height_m",
        "m",
        "height of the 3 deg path abeam the microburst centre (default: the preset's; "
        "the path must stay above the ground over the preset's window)",
        None,
        apply=lambda s, v: dataclasses.replace(s, crossing_height=v),
        lower=-5000.0,
        upper=5000.0,
        resolve_default=lambda values: _preset(values["preset"]).crossing_height,
    ),
    Parameter(
        "lateral_offset_m",
        "m",
        "track offset from the microburst axis, positive with the centre to the left",
        0.0,
        apply=lambda s, v: dataclasses.replace(s, lateral_offset=v),
        lower=-20000.0,
        upper=20000.0,
    ),
)

#: Parameter names in registry order.
PARAMETER_NAMES: tuple[str, ...] = tuple(p.name for p in PARAMETERS)


def parameter(name: str) -> Parameter:
    """The registry entry ``name`` (StudyError listing the valid names if unknown)."""
    for p in PARAMETERS:
        if p.name == name:
            return p
    raise StudyError(f"unknown parameter {name!r}; valid: {', '.join(PARAMETER_NAMES)}")


def validate_design(columns: dict) -> None:
    """Refuse a design with a case the engines cannot fly, before anything runs.

    Parameters
    ----------
    columns : dict of str -> (n,) array
        The design's columns by parameter name.

    Raises
    ------
    aero.errors.StudyError
        Naming the first case (its index) and the parameter: a scale factor or an ellipse
        on a preset whose model has none, an orientation without an ellipse, a drift
        direction without a drift, or a path below the ground in the preset's window.
    """
    presets = np.asarray(columns["preset"])
    for name in sorted(set(presets.tolist())):
        sel = presets == name
        preset = _preset(name)
        model = type(preset.field).__name__
        idx = np.flatnonzero(sel)

        def first(mask, idx=idx):
            return int(idx[np.flatnonzero(mask)[0]])

        for kind in ("strength", "size", "height"):
            bad = columns[f"{kind}_scale"][sel] != 1.0
            if bad.any() and model not in _SCALING:
                raise StudyError(
                    f"case {first(bad)}: {kind}_scale needs a preset whose model scales "
                    f"(Vicroy, Oseguera-Bowles, vortex ring); {name!r} is a {model}"
                )
        ellipse = columns["aspect_ratio"][sel] != 1.0
        if ellipse.any() and model not in _RADIUS:
            raise StudyError(
                f"case {first(ellipse)}: aspect_ratio needs a Vicroy or Oseguera-Bowles "
                f"preset; {name!r} is a {model}"
            )
        bad = (columns["orientation"][sel] != 0.0) & ~ellipse
        if bad.any():
            raise StudyError(f"case {first(bad)}: orientation needs aspect_ratio != 1")
        bad = (columns["translation_direction"][sel] != 0.0) & (
            columns["translation_speed"][sel] == 0.0
        )
        if bad.any():
            raise StudyError(
                f"case {first(bad)}: translation_direction needs translation_speed > 0"
            )
        start, end = preset.window
        h = columns["crossing_height_m"][sel]
        low = h - max(start, end) * math.tan(GAMMA)
        bad = (low < 0.0) | (h - min(start, end) * math.tan(GAMMA) < 0.0)
        if bad.any():
            k = first(bad)
            need = max(start, end) * math.tan(GAMMA)
            raise StudyError(
                f"case {k}: crossing_height_m {columns['crossing_height_m'][k]:g} m puts the "
                f"path below the ground in the window of preset {name!r} (needs >= {need:.1f} m)"
            )


def case_setup(values: tuple) -> CaseSetup:
    """Build a case from its parameter values (one per :data:`PARAMETERS`, in order).

    Raises
    ------
    aero.errors.StudyError
        Wrong number of values; any value the entries refuse.
    """
    if len(values) != len(PARAMETERS):
        raise StudyError(f"a case needs {len(PARAMETERS)} values, got {len(values)}")
    setup = CaseSetup(
        preset=None, field=None, crossing_height=math.nan, lateral_offset=0.0, aircraft=""
    )
    for p, v in zip(PARAMETERS, values, strict=True):
        setup = p.apply(setup, v)
    return setup
