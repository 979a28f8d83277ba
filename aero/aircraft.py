"""The shipped aircraft: the paper's conventional twin-jet, as AVL files in ``aero/data``.

====================  =========================================================
name                  configuration
====================  =========================================================
``twin-jet``          wing + horizontal stabilizer (the paper's; the default),
                      moment reference at the wing MAC quarter chord
``twin-jet-wing``     wing alone, moment reference at the wing's aerodynamic centre
``twin-jet-fin``      wing + stabilizer + vertical fin (beyond the paper)
``twin-jet-landing``  twin-jet-fin with trailing-edge flaps (``flap_inboard``,
                      ``flap_outboard``): the landing configuration, trimmed by
                      :func:`aero.trim.trim_lattice` (beyond the paper)
====================  =========================================================

The files are in feet (their header says so); every number carries its data status
([C] confirmed, [R] recalled, [A] assumed, [D] derived) in a comment, and the ``#!`` lines
become ``Aircraft.notes`` (see :mod:`aero.avl`).

References
----------
D. D. Vicroy, "Effect of Spatial Wind Gradients on Airplane Aerodynamics", J. Aircraft 26,
1989, Fig. 2.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from aero.avl import parse_avl
from aero.errors import GeometryError
from aero.geometry import Aircraft
from aero.units import FT

#: Names accepted by :func:`load_aircraft`; the first is the default.
AIRCRAFT_NAMES: tuple[str, ...] = ("twin-jet", "twin-jet-wing", "twin-jet-fin", "twin-jet-landing")

#: Metres per length unit of each shipped file (all are in feet).
LENGTH_UNITS: dict[str, float] = dict.fromkeys(AIRCRAFT_NAMES, FT)


def _check_name(name: str) -> None:
    if name not in AIRCRAFT_NAMES:
        raise GeometryError(f"unknown aircraft {name!r}: choose one of {', '.join(AIRCRAFT_NAMES)}")


def aircraft_path(name: str) -> Path:
    """Path of the shipped data file of aircraft ``name`` (e.g. to hash it in a report).

    Raises
    ------
    GeometryError
        ``name`` is not one of :data:`AIRCRAFT_NAMES`.
    """
    _check_name(name)
    return Path(str(resources.files("aero").joinpath("data", f"{name}.avl")))


def load_aircraft(name: str = AIRCRAFT_NAMES[0]) -> Aircraft:
    """Load a shipped aircraft by name, lengths converted to metres.

    Parameters
    ----------
    name : str
        One of :data:`AIRCRAFT_NAMES` (default ``"twin-jet"``).

    Returns
    -------
    Aircraft
        ``Aircraft.name == name``; geometry axes (x aft, y right, z up) [m].

    Raises
    ------
    GeometryError
        Unknown name (the message lists the valid ones).

    Examples
    --------
    >>> ac = load_aircraft("twin-jet")
    >>> [s.name for s in ac.surfaces], round(ac.b_ref / FT, 1)
    (['wing', 'stabilizer'], 93.0)
    """
    _check_name(name)
    resource = resources.files("aero").joinpath("data", f"{name}.avl")
    text = resource.read_text(encoding="utf-8")
    return parse_avl(text, path=str(resource), length_unit=LENGTH_UNITS[name])
