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

from studies.jsbsim.aircraft import (
    AIRCRAFT,
    REACTION_FORCES,
    REACTION_MOMENTS,
    aircraft_definition,
    open_aircraft,
    write_aircraft,
)
from studies.jsbsim.compare import (
    OPEN_LOOP,
    ModelRun,
    OpenLoopComparison,
    compare_open_loop,
    fly_rigid_body,
)
from studies.jsbsim.flight import (
    ALPHA_RANGE_DEG,
    CONTROL_NAMES,
    FLAPS,
    GEAR,
    NATIVE_RATE_HZ,
    TRIM_REFERENCES,
    ApproachAutopilot,
    JSBSimFlightError,
    JSBSimRun,
    JSBSimTrim,
    default_coefficients,
    fly_approach,
)
from studies.jsbsim.names import (
    ALPHA_BREAKPOINTS_DEG,
    BODY_FORCE_PROPERTIES,
    COEFFICIENT_PROPERTIES,
    GRADIENT_PROPERTIES,
    JSBSIM_EXTRA,
    LOAD_PROPERTIES,
    MARKER,
    MIN_AIRSPEED_FPS,
    REFERENCE_PROPERTIES,
    SYSTEM_NAME,
    require_jsbsim,
    shear_property,
)
from studies.jsbsim.system_file import (
    CHECK_TOLERANCE,
    SystemFileCheck,
    check_system_file,
    is_system_file,
    system_file_text,
    write_system_file,
)

__all__ = [
    "AIRCRAFT", "REACTION_FORCES", "REACTION_MOMENTS", "aircraft_definition", "open_aircraft",
    "write_aircraft", "OPEN_LOOP", "ModelRun", "OpenLoopComparison", "compare_open_loop",
    "fly_rigid_body", "ALPHA_RANGE_DEG", "CONTROL_NAMES", "FLAPS", "GEAR", "NATIVE_RATE_HZ",
    "TRIM_REFERENCES", "ApproachAutopilot", "JSBSimFlightError", "JSBSimRun", "JSBSimTrim",
    "default_coefficients", "fly_approach", "ALPHA_BREAKPOINTS_DEG", "BODY_FORCE_PROPERTIES",
    "COEFFICIENT_PROPERTIES", "GRADIENT_PROPERTIES", "JSBSIM_EXTRA", "LOAD_PROPERTIES", "MARKER",
    "MIN_AIRSPEED_FPS", "REFERENCE_PROPERTIES", "SYSTEM_NAME", "require_jsbsim", "shear_property",
    "CHECK_TOLERANCE", "SystemFileCheck", "check_system_file", "is_system_file",
    "system_file_text", "write_system_file",
]  # fmt: skip
