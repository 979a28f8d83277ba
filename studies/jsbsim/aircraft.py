"""JSBSim's 737, copied with its sockets stripped and the shear loads added.

See :mod:`studies.jsbsim` for the axes, units and loads."""

from __future__ import annotations

import logging
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from aero.errors import StudyError
from aero.units import INCH
from studies.jsbsim.names import (
    BODY_FORCE_PROPERTIES,
    LOAD_PROPERTIES,
    _num,
    _sub,
    require_jsbsim,
)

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


_LOG = logging.getLogger("studies.jsbsim")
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
