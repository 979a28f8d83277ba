"""JSBSim: the wind-shear terms as a JSBSim system file, and JSBSim's 737 flown through a
:class:`aero.wind.WindField`.

Two engines share the conventions below:

* :func:`system_file_text` / :func:`write_system_file` turn an
  :class:`~aero.coefficients.AeroCoefficients` into a JSBSim ``<system>`` file: 54 tables
  ``alpha C + D`` (Vicroy 1989, Eq. 10) against ``aero/alpha-rad``, nine gradient
  properties that the host simulator sets, and the six load increments (Eq. 11) in lbs
  and lbs ft, computed by JSBSim's own ``<function>`` machinery. The file is plain XML;
  writing it does not need JSBSim.
* :func:`fly_approach` flies a copy of JSBSim's 737 (sockets stripped, written into a
  temporary folder, never into the package) down a :class:`studies.encounter.GlidePath`
  through any wind field, with the wind set at the c.g. every step and, optionally, the
  gradient loads of the project's coefficients added through ``<external_reactions>``.

JSBSim is an optional dependency (``pip install 'windshear[jsbsim]'``); it is imported
only when a flight or a check runs (:func:`require_jsbsim`).

Axes and units
--------------
Inside: SI, radians, earth axes NED (X north, Y east, Z down; altitude ``h = -Z``), body
axes x forward, y right, z down. JSBSim's local frame is NED at the airplane too; its
``atmosphere/wind-north-fps``, ``-east-fps``, ``-down-fps`` are the project's wind
``(U, V, W)`` in ft/s (W positive down), and ``position/from-start-neu-n-ft``, ``-e-ft``
give the ground track from the trim point. The gradient tensor of the field at the c.g.
is rotated to body axes, ``G_b = T G_e T^T`` (:func:`studies.encounter.rotate_gradient`),
with T from JSBSim's Euler angles; over a few kilometres the curvature of JSBSim's round
earth (0.5 mrad per 3 km) is neglected.

Loads
-----
With ``C_X = (alpha C + D)[X, :] . G_b.reshape(9) * l_X / (2 V)`` (Eq. 11; l_X = cbar for
C_L, C_D, C_m and b for C_Y, C_l, C_n) and the project's reference area S:
lift ``q S C_L`` along ``(sin a, 0, -cos a)``, drag ``q S C_D`` along ``-u_hat``, side
force ``q S C_Y`` along body y, and the moments ``q S l_X C_X`` about the moment reference
point of the coefficients, which is placed at the host's aerodynamic reference point
(``AERORP``): JSBSim then adds the moment of the forces about its c.g.

References
----------
D. D. Vicroy, "Effect of Spatial Wind Gradients on Airplane Aerodynamics", J. Aircraft 26,
1989 (Eqs. 10-11). J. S. Berndt and the JSBSim team, *JSBSim Reference Manual* (system
files, ``<function>``, ``<external_reactions>``).
"""

from __future__ import annotations

import functools
import logging
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aero.checks import finite_number, frozen_array
from aero.coefficients import COLUMNS, ROW_LENGTH, ROWS, AeroCoefficients
from aero.errors import StudyError
from aero.units import FT, INCH, KT, LBF

# ----------------------------------------------------------------------------------------
# names shared by the system file and the flight harness

#: The optional extra that installs JSBSim.
JSBSIM_EXTRA = "jsbsim"
#: Properties the host simulator sets: the body-axis gradient tensor [1/s], G_b[i, j] =
#: du_i/dx_j in the order of :data:`aero.coefficients.COLUMNS` (u_x, u_y, ... w_z).
GRADIENT_PROPERTIES: tuple[str, ...] = tuple(f"windshear/gradient/{c}-per_sec" for c in COLUMNS)
#: The six coefficient increments of Eq. 11 (rows of :data:`aero.coefficients.ROWS`).
COEFFICIENT_PROPERTIES: tuple[str, ...] = tuple(f"windshear/coefficient/{r}" for r in ROWS)
#: The six load increments, in the order of ROWS: lift, drag, side force [lbs] and rolling,
#: pitching, yawing moment [lbs ft] about the moment reference point.
LOAD_PROPERTIES: tuple[str, ...] = (
    "windshear/force/lift-lbs",
    "windshear/force/drag-lbs",
    "windshear/force/side-lbs",
    "windshear/moment/roll-lbsft",
    "windshear/moment/pitch-lbsft",
    "windshear/moment/yaw-lbsft",
)
#: The force increment in body axes (x forward, y right, z down) [lbs].
BODY_FORCE_PROPERTIES: tuple[str, ...] = (
    "windshear/force/x-body-lbs",
    "windshear/force/y-body-lbs",
    "windshear/force/z-body-lbs",
)
#: Reference area [ft^2], span [ft] and chord [ft] of the coefficients (the host may
#: override them, e.g. to scale the terms to its own airplane).
REFERENCE_PROPERTIES: tuple[str, ...] = (
    "windshear/reference/area-sqft",
    "windshear/reference/span-ft",
    "windshear/reference/chord-ft",
)
#: Name of the exported ``<system>``; also how a file written here is recognised.
SYSTEM_NAME = "windshear-gradient-terms"
#: First comment of every exported file (with :data:`SYSTEM_NAME`: "this file is ours").
MARKER = "Written by `windshear export jsbsim`"
#: Breakpoints of the alpha tables [deg]: the linear range of the lattice
#: (aero.solver.ALPHA_LINEAR_RANGE_DEG); JSBSim holds the end values beyond them.
ALPHA_BREAKPOINTS_DEG: tuple[float, ...] = (-5.0, 0.0, 5.0, 10.0, 15.0)
#: Airspeed [ft/s] below which the system file divides by this value instead (keeps the
#: increments finite while JSBSim initialises at zero speed).
MIN_AIRSPEED_FPS = 1.0

_PSF = LBF / FT**2  # Pa per lbf/ft^2


def shear_property(row: str, column: str) -> str:
    """Name of the table property ``(alpha C + D)[row, column]`` of the system file."""
    return f"windshear/shear/{row}_{column}"


def require_jsbsim():
    """Import and return the ``jsbsim`` module, or a one-line :class:`StudyError`.

    Raises
    ------
    aero.errors.StudyError
        JSBSim is not installed (the message names the extra to install).
    """
    try:
        import jsbsim
    except ImportError as exc:
        raise StudyError(
            f"JSBSim is not installed: pip install 'windshear[{JSBSIM_EXTRA}]'"
        ) from exc
    return jsbsim


# ----------------------------------------------------------------------------------------
# the system file


def _num(value: float) -> str:
    return repr(float(value))


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrib) -> ET.Element:
    el = ET.SubElement(parent, tag, attrib)
    if text is not None:
        el.text = text
    return el


def _product(parent: ET.Element, *properties: str, values: tuple[float, ...] = ()):
    prod = _sub(parent, "product")
    for v in values:
        _sub(prod, "value", _num(v))
    for p in properties:
        _sub(prod, "property", p)
    return prod


def _shear_tables(system: ET.Element, coefficients: AeroCoefficients) -> None:
    alphas = np.radians(ALPHA_BREAKPOINTS_DEG)
    for i, row in enumerate(ROWS):
        for k, col in enumerate(COLUMNS):
            fn = _sub(system, "function", name=shear_property(row, col))
            _sub(
                fn,
                "description",
                f"{row}_{col}(alpha) = {coefficients.C[i, k]:.6g} alpha + "
                f"{coefficients.D[i, k]:.6g} (Eq. 10)",
            )
            table = _sub(fn, "table")
            _sub(table, "independentVar", "aero/alpha-rad", lookup="row")
            values = alphas * coefficients.C[i, k] + coefficients.D[i, k]
            data = "".join(
                f"\n{_num(a):>24} {_num(v):>24}" for a, v in zip(alphas, values, strict=True)
            )
            _sub(table, "tableData", data + "\n")


def _coefficient_functions(system: ET.Element) -> None:
    length = {"c": REFERENCE_PROPERTIES[2], "b": REFERENCE_PROPERTIES[1]}
    for row, kind in zip(ROWS, ROW_LENGTH, strict=True):
        fn = _sub(system, "function", name=f"windshear/coefficient/{row}")
        _sub(fn, "description", f"{row} increment, Eq. 11: sum_k {row}_k(alpha) G_k l/(2V)")
        prod = _sub(fn, "product")
        _sub(prod, "value", "0.5")
        _sub(prod, "property", length[kind])
        quot = _sub(prod, "quotient")
        _sub(quot, "value", "1.0")
        vmax = _sub(quot, "max")
        _sub(vmax, "property", "velocities/vt-fps")
        _sub(vmax, "value", _num(MIN_AIRSPEED_FPS))
        total = _sub(prod, "sum")
        for col, grad in zip(COLUMNS, GRADIENT_PROPERTIES, strict=True):
            _product(total, shear_property(row, col), grad)


def _load_functions(system: ET.Element) -> None:
    area, span, chord = REFERENCE_PROPERTIES
    lengths = {"c": (chord,), "b": (span,)}
    for i, (row, kind) in enumerate(zip(ROWS, ROW_LENGTH, strict=True)):
        fn = _sub(system, "function", name=LOAD_PROPERTIES[i])
        moment = i >= 3
        arm = lengths[kind] if moment else ()
        _sub(fn, "description", f"q S{' l' if moment else ''} {row}")
        _product(fn, "aero/qbar-psf", area, *arm, COEFFICIENT_PROPERTIES[i])
    # body-axis forces: F_b = -D u_hat + L (sin a, 0, -cos a) + Y e_y
    lift, drag, side = LOAD_PROPERTIES[:3]
    fx, fy, fz = BODY_FORCE_PROPERTIES
    fn = _sub(system, "function", name=fx)
    _sub(fn, "description", "-D cos(alpha) cos(beta) + L sin(alpha)")
    s = _sub(fn, "sum")
    p = _product(s, drag, values=(-1.0,))
    _sub(_sub(p, "cos"), "property", "aero/alpha-rad")
    _sub(_sub(p, "cos"), "property", "aero/beta-rad")
    p = _product(s, lift)
    _sub(_sub(p, "sin"), "property", "aero/alpha-rad")
    fn = _sub(system, "function", name=fy)
    _sub(fn, "description", "-D sin(beta) + Y")
    s = _sub(fn, "sum")
    p = _product(s, drag, values=(-1.0,))
    _sub(_sub(p, "sin"), "property", "aero/beta-rad")
    _sub(s, "property", side)
    fn = _sub(system, "function", name=fz)
    _sub(fn, "description", "-D sin(alpha) cos(beta) - L cos(alpha)")
    s = _sub(fn, "sum")
    p = _product(s, drag, values=(-1.0,))
    _sub(_sub(p, "sin"), "property", "aero/alpha-rad")
    _sub(_sub(p, "cos"), "property", "aero/beta-rad")
    p = _product(s, lift, values=(-1.0,))
    _sub(_sub(p, "cos"), "property", "aero/alpha-rad")


def system_file_text(coefficients: AeroCoefficients, *, source: str = "") -> str:
    """The wind-shear terms of ``coefficients`` as a JSBSim ``<system>`` file.

    Parameters
    ----------
    coefficients : AeroCoefficients
        Slopes ``C`` and intercepts ``D`` (Eq. 10) and the reference values.
    source : str, keyword
        One line naming where the coefficients came from (written into the header).

    Returns
    -------
    str
        XML text: ``<system name="windshear-gradient-terms">`` with the interface
        properties (:data:`GRADIENT_PROPERTIES`, default 0, and
        :data:`REFERENCE_PROPERTIES`, default the coefficients' S, b, cbar in ft), one
        table per coefficient against ``aero/alpha-rad`` (:func:`shear_property`), the
        coefficient increments :data:`COEFFICIENT_PROPERTIES`, the loads
        :data:`LOAD_PROPERTIES` and the body-axis forces :data:`BODY_FORCE_PROPERTIES`.

    Notes
    -----
    ``C_X = (l_X / 2V) sum_k (alpha C + D)[X, k] G_k`` with V = ``velocities/vt-fps`` (at
    least :data:`MIN_AIRSPEED_FPS`), then lift ``= qbar S C_L`` [lbs] and moment ``= qbar
    S l C`` [lbs ft] with qbar = ``aero/qbar-psf``. The tables are exact for the linear
    model between the breakpoints (:data:`ALPHA_BREAKPOINTS_DEG`) and hold the end values
    beyond them. JSBSim evaluates system functions before its auxiliary model, so in a
    running simulation they use the alpha, airspeed and qbar of the previous step.
    """
    ref = coefficients.reference
    system = ET.Element("system", name=SYSTEM_NAME)
    system.append(ET.Comment(f" {MARKER}: do not edit; regenerate it instead. "))
    lines = [
        "Wind-shear (spatial wind gradient) increments, D. D. Vicroy, J. Aircraft 26, 1989,",
        "Eqs. 10-11: C_X = sum_k (alpha C + D)[X, k] G_k l_X / (2 V).",
        "Inputs (the host sets them every step): the body-axis wind gradient tensor",
        "G[i, j] = du_i/dx_j [1/s], body axes x forward, y right, z down:",
        *("  " + p for p in GRADIENT_PROPERTIES),
        "Outputs: lift, drag, side force [lbs] (C_L, C_D in the free-stream axes, C_Y",
        "body y), rolling, pitching, yawing moment [lbs ft] about the moment reference",
        "point of the coefficients (put the forces at AERORP), body-axis forces [lbs]:",
        *("  " + p for p in LOAD_PROPERTIES + BODY_FORCE_PROPERTIES),
        f"Coefficients: Mach {coefficients.mach:.4g}, {coefficients.n_panels} panels"
        + (f", {source}" if source else "")
        + ".",
    ]
    system.append(ET.Comment("\n" + "\n".join("  " + line for line in lines) + "\n"))
    for name in GRADIENT_PROPERTIES:
        _sub(system, "property", name, value="0.0")
    for name, value in zip(
        REFERENCE_PROPERTIES, (ref.S / FT**2, ref.b / FT, ref.c / FT), strict=True
    ):
        _sub(system, "property", name, value=_num(value))
    _shear_tables(system, coefficients)
    _coefficient_functions(system)
    _load_functions(system)
    ET.indent(system, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(system, encoding="unicode") + "\n"


def is_system_file(path) -> bool:
    """True if ``path`` is a file this module wrote (its marker comment and system name)."""
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.read(4096)
    except (OSError, UnicodeDecodeError):
        return False
    return MARKER in head and f'name="{SYSTEM_NAME}"' in head


def write_system_file(text: str, path) -> Path:
    """Write ``text`` to ``path``, refusing to replace a file this module did not write.

    Parameters
    ----------
    text : str
        The file (:func:`system_file_text`).
    path : str or Path
        Target; a missing parent folder is created. An existing file is replaced only if
        :func:`is_system_file` recognises it; the new file appears atomically.

    Returns
    -------
    Path

    Raises
    ------
    aero.errors.StudyError
        ``path`` is a folder, or an existing file that was not written by this command.
    """
    path = Path(path)
    if path.is_dir():
        raise StudyError(f"--out {path} is a folder; give a file name such as windshear.xml")
    if path.exists() and not is_system_file(path):
        raise StudyError(
            f"--out {path} exists and was not written by windshear export jsbsim; "
            "not replaced (choose another name or move it away)"
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".windshear-", suffix=".xml", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# ----------------------------------------------------------------------------------------
# JSBSim's 737, copied

#: The JSBSim aircraft flown here (shipped with the jsbsim package).
AIRCRAFT = "737"
#: Names of the external reactions added to the copy: body-axis forces at AERORP [lbs]
#: and body-axis moments [lbs ft] (see :func:`aircraft_definition`).
REACTION_FORCES: tuple[str, ...] = ("windshear-fx", "windshear-fy", "windshear-fz")
REACTION_MOMENTS: tuple[str, ...] = ("windshear-roll", "windshear-pitch", "windshear-yaw")


def _package_root(jsbsim) -> Path:
    return Path(jsbsim.get_default_root_dir())


def _location(el: ET.Element) -> np.ndarray:
    unit = el.get("unit", "IN").upper()
    scale = {"IN": 1.0, "FT": 12.0, "M": 1.0 / INCH}.get(unit)
    if scale is None:
        raise StudyError(f"JSBSim location unit {unit!r} not understood")
    return np.array([float(el.findtext(a)) for a in "xyz"]) * scale


def aircraft_definition(*, system_file: str | None = None, loads_from_system: bool = False) -> str:
    """JSBSim's 737 definition with network sockets stripped and the shear loads added.

    Parameters
    ----------
    system_file : str or None, keyword
        Name of a system file (in the aircraft folder) to include, e.g. the exported one.
    loads_from_system : bool, keyword
        False: the magnitudes of the external reactions are properties the harness sets
        (``external_reactions/NAME/magnitude`` [lbs], ``.../magnitude-lbsft``). True:
        they are ``<function>`` elements reading :data:`BODY_FORCE_PROPERTIES` and the
        moments of :data:`LOAD_PROPERTIES` (the wiring of an exported system file).

    Returns
    -------
    str
        The XML text. The stock file's top-level ``<input>`` (ports 5137 and 5139) and
        ``<output>`` elements are removed; an ``<external_reactions>`` block adds three
        body-axis forces (:data:`REACTION_FORCES`) at the aerodynamic reference point
        ``AERORP`` and three body-axis moments (:data:`REACTION_MOMENTS`).
    """
    jsbsim = require_jsbsim()
    src = _package_root(jsbsim) / "aircraft" / AIRCRAFT / f"{AIRCRAFT}.xml"
    root = ET.parse(src).getroot()
    for el in list(root):
        if el.tag in ("input", "output"):
            root.remove(el)
    aerorp = _location(root.find("metrics/location[@name='AERORP']"))
    ext = ET.SubElement(root, "external_reactions")
    sources = BODY_FORCE_PROPERTIES + LOAD_PROPERTIES[3:]
    names = REACTION_FORCES + REACTION_MOMENTS
    for k, name in enumerate(names):
        moment = k >= 3
        el = _sub(ext, "moment" if moment else "force", name=name, frame="BODY")
        if loads_from_system:
            _sub(_sub(el, "function"), "property", sources[k])
        if not moment:
            loc = _sub(el, "location", unit="IN")
            for axis, value in zip("xyz", aerorp, strict=True):
                _sub(loc, axis, _num(value))
        direction = _sub(el, "direction")
        for j, axis in enumerate("xyz"):
            _sub(direction, axis, "1.0" if j == k % 3 else "0.0")
    if system_file is not None:
        ET.SubElement(root, "system", file=system_file)
    ET.indent(root, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_aircraft(folder, **options) -> Path:
    """Write :func:`aircraft_definition` as ``folder/aircraft/737/737.xml``; return folder."""
    folder = Path(folder)
    target = folder / "aircraft" / AIRCRAFT
    target.mkdir(parents=True, exist_ok=True)
    (target / f"{AIRCRAFT}.xml").write_text(aircraft_definition(**options), encoding="utf-8")
    return folder


_LOG = logging.getLogger(__name__)
_LOGGER = []  # the installed JSBSim log backend (kept alive; JSBSim's logger is global)


def _route_jsbsim_log(jsbsim) -> None:
    """Send JSBSim's console messages to :mod:`logging` (library code never prints)."""
    if _LOGGER:
        return

    class _Backend(jsbsim.FGLogger):
        def __init__(self):
            super().__init__()
            self.level, self.parts = 0, []

        def set_level(self, level):
            self.level, self.parts = int(level), []

        def file_location(self, filename, line):
            self.parts.append(f"{filename}:{line}: ")

        def message(self, message):
            self.parts.append(message)

        def format(self, fmt):
            pass

        def flush(self):
            text = " ".join("".join(self.parts).split())
            self.parts = []
            if text:
                warn = self.level >= int(jsbsim.LogLevel.WARN)
                _LOG.log(logging.WARNING if warn else logging.DEBUG, "JSBSim: %s", text)

    backend = _Backend()
    jsbsim.set_logger(backend)
    _LOGGER.append(backend)


def open_aircraft(folder):
    """A ``jsbsim.FGFDMExec`` with the 737 copy in ``folder`` loaded (engines and systems
    from the package, read only). JSBSim's messages go to :mod:`logging` (logger
    ``studies.jsbsim``: warnings as WARNING, the rest as DEBUG) instead of the console;
    JSBSim's log backend and debug level are process-wide settings of the jsbsim module."""
    jsbsim = require_jsbsim()
    root = _package_root(jsbsim)
    # JSBSim's messages go to logging; its debug level (global) keeps them few
    _route_jsbsim_log(jsbsim)
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(str(folder), None)
    fdm.set_debug_level(0)
    fdm.set_engine_path(str(root / "engine"))
    fdm.set_systems_path(str(root / "systems"))
    if not fdm.load_model(AIRCRAFT):
        raise StudyError(f"JSBSim could not load the {AIRCRAFT} copy in {folder}")
    return fdm


# ----------------------------------------------------------------------------------------
# the approach autopilot


@dataclass(frozen=True)
class ApproachAutopilot:
    """Gains of a small approach autopilot for JSBSim's 737 (classical loops).

    Pitch: ``theta_cmd = theta_trim - k_h dh - k_hdot dh_dot`` (dh: height above the glide
    path [m]); elevator command ``= trim + k_theta (theta - theta_cmd) + k_q q`` (JSBSim's
    positive elevator command is nose down). Speed: throttle ``= trim + k_v d_v + k_vi
    int d_v`` (d_v = airspeed error [m/s], negative when slow). Roll: ``phi_cmd = -k_y y -
    k_ydot y_dot`` (y: distance right of the track [m]) limited to ``max_bank``; aileron
    command ``= trim + k_phi (phi_cmd - phi) - k_p p``. The 737's own yaw damper stays on.
    ``track_path=False`` holds the trim pitch attitude and wings level instead of the
    path (air-relative only: what a uniform wind must not change).

    Units: k_h [rad/m], k_hdot [rad/(m/s)], k_theta [1/rad], k_q [1/(rad/s)], k_v
    [1/(m/s)], k_vi [1/m], k_y [rad/m], k_ydot [rad/(m/s)], k_phi [1/rad], k_p [1/(rad/s)],
    max_bank [rad]; commands are JSBSim's normalised ones (-1..1, throttle 0..1).
    """

    k_h: float = 0.004
    k_hdot: float = 0.012
    k_theta: float = 10.0
    k_q: float = 4.0
    k_v: float = 0.08
    k_vi: float = 0.01
    k_y: float = 0.002
    k_ydot: float = 0.03
    k_phi: float = 2.0
    k_p: float = 1.0
    max_bank: float = math.radians(25.0)
    track_path: bool = True

    def __post_init__(self):
        for name in (
            "k_h",
            "k_hdot",
            "k_theta",
            "k_q",
            "k_v",
            "k_vi",
            "k_y",
            "k_ydot",
            "k_phi",
            "k_p",
        ):
            value = finite_number(getattr(self, name), name, "(see the class notes)", StudyError)
            object.__setattr__(self, name, value)
        bank = finite_number(self.max_bank, "max_bank", "rad", StudyError)
        if not 0.0 < bank < 0.5 * math.pi:
            raise StudyError(f"max_bank must be in (0, 90) deg, got {math.degrees(bank):.4g} deg")
        object.__setattr__(self, "max_bank", bank)


# ----------------------------------------------------------------------------------------
# the flight

#: Control surfaces and throttle recorded, in the order of JSBSimRun.controls.
CONTROL_NAMES: tuple[str, ...] = ("elevator", "aileron", "rudder", "throttle")
#: JSBSim positions as travel fractions (-1..1; throttle 0..1), order of CONTROL_NAMES.
_CONTROL_POSITIONS = (
    "fcs/elevator-pos-norm",
    "fcs/left-aileron-pos-norm",
    "fcs/rudder-pos-norm",
    "fcs/throttle-pos-norm",
)
#: JSBSim's native integration rate [Hz] (its default time step, 1/120 s).
NATIVE_RATE_HZ = 120.0
#: Landing configuration of the 737 copy: flap and gear commands (0..1).
FLAPS = 1.0
GEAR = 1.0
#: Angle of attack range [deg] in which the shear coefficients are applied; a flight
#: that leaves it stops (aero.solver.ALPHA_LINEAR_RANGE_DEG).
ALPHA_RANGE_DEG = (-5.0, 15.0)
#: Accepted values of ``fly_approach(trim_reference=...)``.
TRIM_REFERENCES: tuple[str, ...] = ("ground", "air")


def _read_only(value, shape, name) -> np.ndarray:
    return frozen_array(value, shape, name, StudyError, finite=False)


@dataclass(frozen=True)
class JSBSimTrim:
    """The trimmed approach of JSBSim's 737 (air-relative, in the wind at the start).

    Attributes
    ----------
    airspeed : float [m/s], true airspeed
    alpha, theta, psi : float [rad], angle of attack, pitch angle, heading
    gamma_air : float [rad], air-relative flight-path angle (positive climbing)
    throttle : float [-], throttle position (0..1)
    elevator : float [-], elevator position as a fraction of its travel
    wind_e : (3,) array [m/s], the wind at the start point (NED)
    """

    airspeed: float
    alpha: float
    theta: float
    psi: float
    gamma_air: float
    throttle: float
    elevator: float
    wind_e: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "wind_e", _read_only(self.wind_e, (3,), "wind_e"))


@dataclass(frozen=True)
class JSBSimRun:
    """Time histories of JSBSim's 737 on the approach (SI, radians; n samples).

    Sample k is the state at ``time[k]`` with the wind, the loads and the controls set
    for the step that follows it; ``external_force_b`` and ``external_moment_b`` are what
    JSBSim reports after that step (the moment about the c.g., including that of the
    forces at AERORP, ``arm_b`` from the c.g. to AERORP).

    Attributes
    ----------
    time : (n,) [s]
    position_e : (n, 3) [m], c.g. in the wind field's NED axes
    velocity_e : (n, 3) [m/s], ground velocity, NED
    wind_e : (n, 3) [m/s], wind set at the c.g., NED
    gradient_b : (n, 3, 3) [1/s], body-axis wind gradient at the c.g.
    airspeed, alpha, beta : (n,) [m/s, rad, rad]
    dynamic_pressure : (n,) [Pa], JSBSim's ``aero/qbar-psf``
    phi, theta, psi : (n,) [rad], bank, pitch and heading
    rates_b : (n, 3) [rad/s], body rates p, q, r
    controls : (n, 4) [-], travel fractions in the order of CONTROL_NAMES
    glide_path_deviation : (n,) [m], height above the glide path
    lateral_deviation : (n,) [m], distance right of the track
    shear_force_b, shear_moment_b : (n, 3) [N, N m], gradient loads set (zero when
        ``gradient_terms`` is False), moments about the coefficients' reference point
    external_force_b, external_moment_b : (n, 3) [N, N m], as JSBSim reports them
    arm_b : (n, 3) [m], body-axis vector from the c.g. to AERORP
    gradient_terms : bool
    rate_hz : float [Hz]
    trim : JSBSimTrim
    """

    time: np.ndarray
    position_e: np.ndarray
    velocity_e: np.ndarray
    wind_e: np.ndarray
    gradient_b: np.ndarray
    airspeed: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    dynamic_pressure: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    psi: np.ndarray
    rates_b: np.ndarray
    controls: np.ndarray
    glide_path_deviation: np.ndarray
    lateral_deviation: np.ndarray
    shear_force_b: np.ndarray
    shear_moment_b: np.ndarray
    external_force_b: np.ndarray
    external_moment_b: np.ndarray
    arm_b: np.ndarray
    gradient_terms: bool
    rate_hz: float
    trim: JSBSimTrim

    def __post_init__(self):
        n = np.shape(self.time)[0]
        shapes = {
            "time": (n,),
            "position_e": (n, 3),
            "velocity_e": (n, 3),
            "wind_e": (n, 3),
            "gradient_b": (n, 3, 3),
            "airspeed": (n,),
            "alpha": (n,),
            "beta": (n,),
            "dynamic_pressure": (n,),
            "phi": (n,),
            "theta": (n,),
            "psi": (n,),
            "rates_b": (n, 3),
            "controls": (n, len(CONTROL_NAMES)),
            "glide_path_deviation": (n,),
            "lateral_deviation": (n,),
            "shear_force_b": (n, 3),
            "shear_moment_b": (n, 3),
            "external_force_b": (n, 3),
            "external_moment_b": (n, 3),
            "arm_b": (n, 3),
        }
        for name, shape in shapes.items():
            object.__setattr__(self, name, _read_only(getattr(self, name), shape, name))
        object.__setattr__(self, "gradient_terms", bool(self.gradient_terms))
        object.__setattr__(self, "rate_hz", float(self.rate_hz))

    def control_fraction(self, name: str) -> np.ndarray:
        """(n,) travel fraction of one control by name (one of CONTROL_NAMES)."""
        if name not in CONTROL_NAMES:
            raise StudyError(f"control must be one of {', '.join(CONTROL_NAMES)}, got {name!r}")
        return self.controls[:, CONTROL_NAMES.index(name)]


class JSBSimFlightError(StudyError):
    """A JSBSim flight left what the model covers; ``run`` keeps the histories so far."""

    def __init__(self, message: str, run: JSBSimRun):
        super().__init__(message)
        self.run = run


_STATE = (
    (
        "position/from-start-neu-n-ft",
        "position/from-start-neu-e-ft",
        "position/h-agl-ft",
        "attitude/phi-rad",
        "attitude/theta-rad",
        "attitude/psi-rad",
        "velocities/vt-fps",
        "aero/alpha-rad",
        "aero/beta-rad",
        "velocities/p-rad_sec",
        "velocities/q-rad_sec",
        "velocities/r-rad_sec",
        "velocities/v-north-fps",
        "velocities/v-east-fps",
        "velocities/v-down-fps",
        "aero/qbar-psf",
    )
    + _CONTROL_POSITIONS
    + ("gear/wow",)
)
_REPORTED = (
    "forces/fbx-external-lbs",
    "forces/fby-external-lbs",
    "forces/fbz-external-lbs",
    "moments/l-external-lbsft",
    "moments/m-external-lbsft",
    "moments/n-external-lbsft",
    "inertia/cg-x-in",
    "inertia/cg-y-in",
    "inertia/cg-z-in",
)
_WIND = ("atmosphere/wind-north-fps", "atmosphere/wind-east-fps", "atmosphere/wind-down-fps")
_MAGNITUDES = tuple(f"external_reactions/{n}/magnitude" for n in REACTION_FORCES) + tuple(
    f"external_reactions/{n}/magnitude-lbsft" for n in REACTION_MOMENTS
)
_COMMANDS = ("fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/throttle-cmd-norm")


def _nodes(fdm, names):
    pm = fdm.get_property_manager()
    return [pm.get_node(n) for n in names]


def _path_geometry(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Start point (NED), unit track vector and unit right vector (horizontal)."""
    chi = path.heading
    along = np.array([math.cos(chi), math.sin(chi), 0.0])
    right = np.array([-math.sin(chi), math.cos(chi), 0.0])
    centre = np.array([path.center[0], path.center[1], 0.0])
    start = centre + path.start * along + path.lateral_offset * right
    start[2] = -float(path.height_at(path.start))
    return start, along, right


def _trim(fdm, jsbsim, path, wind_e: np.ndarray, airspeed: float, reference: str) -> JSBSimTrim:
    """Trim JSBSim's 737 at ``airspeed`` in the uniform wind ``wind_e``.

    ``reference="ground"``: on the ground-fixed glide path (the air path is the one the
    wind turns into it); ``"air"``: on the glide path's angle and heading relative to the
    air (the airplane then drifts with the wind). JSBSim's trim re-initialises its winds
    to zero, so the air-relative equilibrium is trimmed in still air and the initial
    condition is then re-set with the ground velocity ``v_air + wind`` and the trimmed
    attitude before the wind is switched on.
    """
    start, along, _ = _path_geometry(path)
    g = path.gamma
    d_g = np.array([along[0] * math.cos(g), along[1] * math.cos(g), math.sin(g)])
    if reference == "air":
        v_air = airspeed * d_g
    else:
        dw = float(d_g @ wind_e)
        disc = dw * dw - float(wind_e @ wind_e) + airspeed * airspeed
        if disc <= 0.0:
            raise StudyError(
                f"the wind at the start, {np.round(wind_e, 2).tolist()} m/s, is too strong "
                f"to fly the glide path at {airspeed / KT:.1f} kt"
            )
        v_air = (dw + math.sqrt(disc)) * d_g - wind_e
    gamma_air = -math.asin(v_air[2] / airspeed)
    psi_air = math.atan2(v_air[1], v_air[0])
    fdm["ic/terrain-elevation-ft"] = 0.0
    fdm["ic/h-agl-ft"] = -start[2] / FT
    fdm["ic/vt-fps"] = airspeed / FT
    fdm["ic/gamma-deg"] = math.degrees(gamma_air)
    fdm["ic/psi-true-deg"] = math.degrees(psi_air)
    fdm["gear/gear-cmd-norm"] = GEAR
    fdm["fcs/flap-cmd-norm"] = FLAPS
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    try:
        fdm["simulation/do_simple_trim"] = 1
    except jsbsim.TrimFailureError as exc:
        raise StudyError(
            f"JSBSim could not trim the {AIRCRAFT} at {airspeed / KT:.1f} kt on a "
            f"{math.degrees(gamma_air):.2f} deg air path"
        ) from exc
    attitude = [fdm[f"attitude/{a}-deg"] for a in ("theta", "phi", "psi")]
    alpha = fdm["aero/alpha-rad"]
    fdm["ic/theta-deg"], fdm["ic/phi-deg"], fdm["ic/psi-true-deg"] = attitude
    for rate in ("p", "q", "r"):
        fdm[f"ic/{rate}-rad_sec"] = 0.0
    ground = (v_air + wind_e) / FT
    fdm["ic/vn-fps"], fdm["ic/ve-fps"], fdm["ic/vd-fps"] = ground
    # The horizontal wind goes into the initial condition (ground velocity kept), so that
    # run_ic() starts JSBSim's multistep integrators with the air data in the wind; the
    # IC has no vertical wind (see fly_approach).
    horizontal = math.hypot(wind_e[0], wind_e[1])
    if horizontal > 0.0:
        fdm["ic/vw-mag-fps"] = horizontal / FT
        # the direction the wind blows towards, clockwise from north (checked: JSBSim's
        # atmosphere/total-wind-*-fps after run_ic() equal the wind)
        fdm["ic/vw-dir-deg"] = math.degrees(math.atan2(wind_e[1], wind_e[0]))
    fdm.run_ic()
    return JSBSimTrim(
        airspeed=airspeed,
        alpha=alpha,
        theta=math.radians(attitude[0]),
        psi=math.radians(attitude[2]),
        gamma_air=gamma_air,
        throttle=fdm["fcs/throttle-pos-norm"],
        elevator=fdm["fcs/elevator-pos-norm"],
        wind_e=wind_e,
    )


@functools.cache
def _default_coefficients() -> AeroCoefficients:
    from aero.aircraft import load_aircraft
    from aero.solver import compute_coefficients

    return compute_coefficients(load_aircraft("twin-jet"), alpha=math.radians(3.0))


def _shear_loads(coefficients, G_b, V, alpha, beta, qbar_psf):
    """Body-axis force [lbs] and moment [lbs ft] of the gradient terms (module Notes)."""
    inc = coefficients.increments(G_b, V, alpha)
    ref = coefficients.reference
    qs = qbar_psf * ref.S / FT**2
    lift, drag, side = qs * inc[:3]
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    force = np.array([-drag * ca * cb + lift * sa, -drag * sb + side, -drag * sa * cb - lift * ca])
    moment = qs * inc[3:] * ref.row_lengths[3:] / FT
    return force, moment


class _Autopilot:
    """State of :class:`ApproachAutopilot` during one flight."""

    def __init__(self, gains: ApproachAutopilot, trim: JSBSimTrim, path, dt: float):
        self.g, self.trim, self.path, self.dt = gains, trim, path, dt
        self.integral = 0.0
        self.start, self.along, self.right = _path_geometry(path)
        self.centre = np.array([path.center[0], path.center[1], 0.0])

    def deviations(self, pos, vel):
        rel = pos - self.centre
        s = float(rel @ self.along)
        dh = -pos[2] - float(self.path.height_at(s))
        dy = float(rel @ self.right) - self.path.lateral_offset
        v_along = float(vel @ self.along)
        dh_dot = -vel[2] + v_along * math.tan(self.path.gamma)
        return dh, dy, dh_dot, float(vel @ self.right)

    def commands(self, dh, dy, dh_dot, dy_dot, theta, phi, p, q, V):
        g = self.g
        if g.track_path:
            theta_cmd = self.trim.theta - g.k_h * dh - g.k_hdot * dh_dot
            phi_cmd = min(max(-g.k_y * dy - g.k_ydot * dy_dot, -g.max_bank), g.max_bank)
        else:
            theta_cmd, phi_cmd = self.trim.theta, 0.0
        elevator = g.k_theta * (theta - theta_cmd) + g.k_q * q
        d_v = V - self.trim.airspeed
        self.integral = min(max(self.integral + d_v * self.dt, -50.0), 50.0)
        throttle = self.trim.throttle - g.k_v * d_v - g.k_vi * self.integral
        aileron = g.k_phi * (phi_cmd - phi) - g.k_p * p
        clip = lambda x, lo=-1.0: min(max(x, lo), 1.0)  # noqa: E731
        return clip(elevator), clip(aileron), clip(throttle, 0.0)


def fly_approach(
    wind_field,
    *,
    path,
    coefficients: AeroCoefficients | None = None,
    gradient_terms: bool = True,
    duration: float | None = None,
    rate_hz: float = NATIVE_RATE_HZ,
    autopilot: ApproachAutopilot | None = None,
    trim_reference: str = "ground",
    progress: bool = False,
) -> JSBSimRun:
    """Fly JSBSim's 737 down ``path`` through ``wind_field``.

    Parameters
    ----------
    wind_field : aero.wind.WindField
        Any field (uniform, linear, gridded, a microburst preset's ``field``).
    path : studies.encounter.GlidePath, keyword
        The glide path: start of its window, angle, heading, lateral offset, centre; its
        ``ground_speed`` is used as the trimmed true airspeed (140 kt: equal in still air).
    coefficients : AeroCoefficients or None, keyword
        Shear coefficients of the gradient loads (None: the twin-jet's from the lattice at
        3 deg, computed on first use). Used through ``alpha C + D``.
    gradient_terms : bool, keyword
        Add the gradient loads through ``<external_reactions>`` (False: the 737 with its own
        aerodynamics in the wind only).
    duration : float or None [s], keyword
        Flight time (None: the path window at the trimmed ground speed).
    rate_hz : float [Hz], keyword
        JSBSim's integration rate (default its native 120 Hz).
    autopilot : ApproachAutopilot or None, keyword
        Gains (None: the defaults).
    trim_reference : {"ground", "air"}, keyword
        Trim on the ground-fixed glide path in the wind at its start ("ground") or on the
        same angle and heading relative to the air ("air": the still-air trim, drifting
        with a uniform wind).
    progress : bool, keyword
        Show a progress bar (tqdm).

    Returns
    -------
    JSBSimRun

    Raises
    ------
    aero.errors.StudyError
        JSBSim missing (names the extra), a trim that fails, bad options.
    JSBSimFlightError
        The airplane reached the ground (weight on a wheel or the c.g. below it), left
        the coefficients' alpha range (ALPHA_RANGE_DEG) with gradient terms on, or left
        the wind field (its WindFieldError); the message names the time and position,
        ``.run`` keeps the histories up to then.

    Notes
    -----
    Every step: position from JSBSim's ``position/from-start-neu-*`` and ``h-agl-ft``
    (terrain at sea level) added to the window start; wind and gradient of the field
    there; ``atmosphere/wind-north-fps`` etc. set to the wind; ``G_b = T G_e T^T``; the
    loads of :func:`system_file_text`'s Notes set as magnitudes of the body-axis external
    reactions; the autopilot's commands; one ``run()``.
    """
    from aero.errors import WindFieldError
    from studies.encounter import earth_to_body, rotate_gradient

    jsbsim = require_jsbsim()
    rate_hz = finite_number(rate_hz, "rate_hz", "Hz", StudyError)
    if not 1.0 <= rate_hz <= 10000.0:
        raise StudyError(f"rate_hz must be in [1, 10000] Hz, got {rate_hz} Hz")
    if duration is None:
        duration = (path.end - path.start) / path.ground_speed
    duration = finite_number(duration, "duration", "s", StudyError)
    if duration <= 0.0:
        raise StudyError(f"duration must be > 0 s, got {duration} s")
    if trim_reference not in TRIM_REFERENCES:
        raise StudyError(
            f"trim_reference must be one of {', '.join(TRIM_REFERENCES)}, got {trim_reference!r}"
        )
    gains = ApproachAutopilot() if autopilot is None else autopilot
    if gradient_terms and coefficients is None:
        coefficients = _default_coefficients()
    dt = 1.0 / rate_hz
    n = int(round(duration * rate_hz)) + 1

    with tempfile.TemporaryDirectory(prefix="windshear-jsbsim-") as folder:
        write_aircraft(folder)
        fdm = open_aircraft(folder)
        fdm.set_dt(dt)
        start, _, _ = _path_geometry(path)
        wind0 = wind_field.velocity(start)
        trim = _trim(fdm, jsbsim, path, wind0, float(path.ground_speed), trim_reference)
        aerorp = _location(
            ET.fromstring(aircraft_definition()).find("metrics/location[@name='AERORP']")
        )
        state = _nodes(fdm, _STATE)
        reported = _nodes(fdm, _REPORTED)
        wind_nodes = _nodes(fdm, _WIND)
        magnitudes = _nodes(fdm, _MAGNITUDES)
        commands = _nodes(fdm, _COMMANDS)
        for node, value in zip(wind_nodes, wind0 / FT, strict=True):
            node.set_double_value(float(value))
        # two frames without integration: the air data and the accelerations of sample 0
        # (alpha-dot) then include the vertical wind, which the IC cannot hold
        fdm.suspend_integration()
        fdm.run()
        fdm.run()
        fdm.resume_integration()
        ap = _Autopilot(gains, trim, path, dt)
        rec = _Recorder(n)
        stop = None
        from tqdm import tqdm

        for k in tqdm(range(n), disable=not progress, desc="JSBSim", unit="step"):
            x = [node.get_double_value() for node in state]
            t = fdm.get_sim_time()
            pos = start + np.array([x[0] * FT, x[1] * FT, 0.0])
            pos[2] = -x[2] * FT
            phi, theta, psi, V, alpha, beta = x[3], x[4], x[5], x[6] * FT, x[7], x[8]
            vel = np.array(x[12:15]) * FT
            where = f"at t = {t:.2f} s, position {np.round(pos, 1).tolist()} m (NED)"
            if pos[2] > 0.0 or x[20] > 0.5:
                stop = f"the airplane reached the ground {where}"
                break
            if gradient_terms and not (
                ALPHA_RANGE_DEG[0] <= math.degrees(alpha) <= ALPHA_RANGE_DEG[1]
            ):
                stop = (
                    f"alpha = {math.degrees(alpha):.2f} deg left the coefficients' range "
                    f"{ALPHA_RANGE_DEG[0]:g}..{ALPHA_RANGE_DEG[1]:g} deg {where}"
                )
                break
            try:
                wind, grad = wind_field.evaluate(pos)
            except WindFieldError as exc:
                stop = f"{exc} ({where})"
                break
            for node, value in zip(wind_nodes, wind / FT, strict=True):
                node.set_double_value(float(value))
            G_b = rotate_gradient(grad, earth_to_body(phi, theta, psi))
            if gradient_terms:
                force, moment = _shear_loads(coefficients, G_b, V, alpha, beta, x[15])
            else:
                force, moment = np.zeros(3), np.zeros(3)
            # a body-axis reaction of fixed direction: a signed magnitude is the component
            for node, value in zip(magnitudes, np.concatenate((force, moment)), strict=True):
                node.set_double_value(float(value))
            dh, dy, dh_dot, dy_dot = ap.deviations(pos, vel)
            cmd = ap.commands(dh, dy, dh_dot, dy_dot, theta, phi, x[9], x[10], V)
            for node, value in zip(commands, cmd, strict=True):
                node.set_double_value(value)
            fdm["fcs/throttle-cmd-norm[1]"] = cmd[2]
            fdm.run()
            y = [node.get_double_value() for node in reported]
            arm = np.array([-(aerorp[0] - y[6]), aerorp[1] - y[7], -(aerorp[2] - y[8])]) * INCH
            rec.add(
                k,
                t=t,
                pos=pos,
                vel=vel,
                wind=wind,
                G_b=G_b,
                air=(V, alpha, beta, x[15] * _PSF),
                euler=(phi, theta, psi),
                rates=x[9:12],
                controls=x[16:20],
                dev=(dh, dy),
                loads=(force * LBF, moment * LBF * FT),
                reported=(np.array(y[:3]) * LBF, np.array(y[3:6]) * LBF * FT),
                arm=arm,
            )
        run = rec.result(gradient_terms=gradient_terms, rate_hz=rate_hz, trim=trim)
    if stop is not None:
        raise JSBSimFlightError(f"JSBSim flight stopped: {stop}", run)
    return run


class _Recorder:
    """Preallocated time histories filled step by step."""

    def __init__(self, n: int):
        self.k = 0
        self.a = {
            "time": np.zeros(n),
            "position_e": np.zeros((n, 3)),
            "velocity_e": np.zeros((n, 3)),
            "wind_e": np.zeros((n, 3)),
            "gradient_b": np.zeros((n, 3, 3)),
            "airspeed": np.zeros(n),
            "alpha": np.zeros(n),
            "beta": np.zeros(n),
            "dynamic_pressure": np.zeros(n),
            "phi": np.zeros(n),
            "theta": np.zeros(n),
            "psi": np.zeros(n),
            "rates_b": np.zeros((n, 3)),
            "controls": np.zeros((n, len(CONTROL_NAMES))),
            "glide_path_deviation": np.zeros(n),
            "lateral_deviation": np.zeros(n),
            "shear_force_b": np.zeros((n, 3)),
            "shear_moment_b": np.zeros((n, 3)),
            "external_force_b": np.zeros((n, 3)),
            "external_moment_b": np.zeros((n, 3)),
            "arm_b": np.zeros((n, 3)),
        }

    def add(
        self, k, *, t, pos, vel, wind, G_b, air, euler, rates, controls, dev, loads, reported, arm
    ):
        a = self.a
        a["time"][k] = t
        a["position_e"][k] = pos
        a["velocity_e"][k] = vel
        a["wind_e"][k] = wind
        a["gradient_b"][k] = G_b
        a["airspeed"][k], a["alpha"][k], a["beta"][k], a["dynamic_pressure"][k] = air
        a["phi"][k], a["theta"][k], a["psi"][k] = euler
        a["rates_b"][k] = rates
        a["controls"][k] = controls
        a["glide_path_deviation"][k], a["lateral_deviation"][k] = dev
        a["shear_force_b"][k], a["shear_moment_b"][k] = loads
        a["external_force_b"][k], a["external_moment_b"][k] = reported
        a["arm_b"][k] = arm
        self.k = k + 1

    def result(self, **extra) -> JSBSimRun:
        return JSBSimRun(**{name: v[: self.k] for name, v in self.a.items()}, **extra)


# ----------------------------------------------------------------------------------------
# the exported file, checked in JSBSim

#: Largest relative load error the export check accepts (double-precision rounding of
#: the same sums; observed about 1e-15).
CHECK_TOLERANCE = 1e-12


@dataclass(frozen=True)
class SystemFileCheck:
    """The exported file flown in JSBSim against the project's increments.

    Attributes
    ----------
    n_conditions : int, random (gradient, alpha, beta, airspeed) conditions
    max_relative_error : float, largest |JSBSim - project| / largest load, over all six
        loads and conditions
    """

    n_conditions: int
    max_relative_error: float


def check_system_file(
    text: str, coefficients: AeroCoefficients, *, n_conditions: int = 20, seed: int = 0
) -> SystemFileCheck:
    """Load ``text`` into JSBSim's 737 copy and compare its loads with Eq. 11.

    Random gradient tensors (N(0, 0.05) 1/s per component), alpha in -4..14 deg, beta in
    -8..8 deg and airspeed 120..250 kt; at each, JSBSim's loads (:data:`LOAD_PROPERTIES`)
    are compared with ``q S l`` times :meth:`AeroCoefficients.increments` at JSBSim's own
    alpha, airspeed and dynamic pressure.

    Raises
    ------
    aero.errors.StudyError
        JSBSim missing (names the extra) or the file not loadable.
    """
    require_jsbsim()
    rng = np.random.default_rng(seed)
    ref = coefficients.reference
    lengths = np.r_[np.ones(3), ref.row_lengths[3:] / FT]
    worst = 0.0
    with tempfile.TemporaryDirectory(prefix="windshear-jsbsim-") as folder:
        write_aircraft(folder, system_file="windshear", loads_from_system=True)
        (Path(folder) / "aircraft" / AIRCRAFT / "windshear.xml").write_text(text, "utf-8")
        fdm = open_aircraft(folder)
        for _ in range(n_conditions):
            G = rng.normal(scale=0.05, size=(3, 3))
            fdm["ic/h-agl-ft"] = 1500.0
            fdm["ic/vt-kts"] = rng.uniform(120.0, 250.0)
            fdm["ic/alpha-deg"] = rng.uniform(-4.0, 14.0)
            fdm["ic/beta-deg"] = rng.uniform(-8.0, 8.0)
            fdm.run_ic()
            for name, g in zip(GRADIENT_PROPERTIES, G.reshape(9), strict=True):
                fdm[name] = float(g)
            fdm.suspend_integration()
            fdm.run()
            fdm.run()
            fdm.resume_integration()
            inc = coefficients.increments(G, fdm["velocities/vt-fps"] * FT, fdm["aero/alpha-rad"])
            expected = fdm["aero/qbar-psf"] * ref.S / FT**2 * inc * lengths
            got = np.array([fdm[p] for p in LOAD_PROPERTIES])
            worst = max(worst, float(np.abs(got - expected).max() / np.abs(expected).max()))
    return SystemFileCheck(n_conditions=n_conditions, max_relative_error=worst)
