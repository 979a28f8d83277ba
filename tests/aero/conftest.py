"""Simple wings built directly from aero.geometry (independent of the AVL data files)."""

from __future__ import annotations

import numpy as np
import pytest

from aero.geometry import Aircraft, Control, Section, Surface


def tapered_wing(
    aspect_ratio=8.0,
    taper=1.0,
    *,
    n_chord=4,
    n_span=16,
    sweep_le=0.0,
    dihedral=0.0,
    s_space=1.0,
    c_space=1.0,
    r_ref=(0.0, 0.0, 0.0),
    aileron=False,
    name="wing",
):
    """Straight-tapered half wing (mirrored), mean chord 1 m, span = aspect_ratio [m].

    Sweep of the leading edge and dihedral in rad. With ``aileron`` the outer 60-100 %
    of the semispan carries an antisymmetric aileron aft of 75 % chord.
    """
    b = float(aspect_ratio)
    c_root = 2.0 / (1.0 + taper)
    tip_le = [0.5 * b * np.tan(sweep_le), 0.5 * b, 0.5 * b * np.tan(dihedral)]
    ail = (Control("aileron", x_hinge=0.75, sign_duplicate=-1.0),) if aileron else ()
    if aileron:
        f = 0.6
        mid_le = [f * tip_le[0], f * tip_le[1], f * tip_le[2]]
        sections = (
            Section([0.0, 0.0, 0.0], c_root),
            Section(mid_le, c_root + f * (c_root * taper - c_root), controls=ail),
            Section(tip_le, c_root * taper, controls=ail),
        )
    else:
        sections = (Section([0.0, 0.0, 0.0], c_root), Section(tip_le, c_root * taper))
    surf = Surface(
        name=name,
        sections=sections,
        n_chord=n_chord,
        n_span=n_span,
        s_space=s_space,
        c_space=c_space,
        y_duplicate=0.0,
    )
    S = b * 1.0  # mean chord 1 m (planform area of the projected trapezoid)
    return Aircraft(name, (surf,), S_ref=S, c_ref=1.0, b_ref=b, r_ref=r_ref)


def wing_tail(*, n_chord=4, n_span=12, r_ref=(0.3, 0.0, 0.0), fin=False):
    """Swept, tapered wing with dihedral plus a horizontal tail with an elevator, displaced
    aft and up (geometry axes x aft, z up); optionally a vertical fin with a rudder."""
    wing = Surface(
        name="wing",
        sections=(
            Section([0.0, 0.0, 0.0], 1.4, incidence=0.02, naca="2412"),
            Section([0.8, 3.0, 0.25], 0.8, controls=(Control("aileron", sign_duplicate=-1.0),)),
            Section([1.3, 5.0, 0.42], 0.5, controls=(Control("aileron", sign_duplicate=-1.0),)),
        ),
        n_chord=n_chord,
        n_span=n_span,
        s_space=1.0,
        y_duplicate=0.0,
    )
    tail = Surface(
        name="stabilizer",
        sections=(
            Section([4.0, 0.0, 0.6], 0.7, controls=(Control("elevator", x_hinge=0.7),)),
            Section([4.5, 1.8, 0.8], 0.35, controls=(Control("elevator", x_hinge=0.7),)),
        ),
        n_chord=n_chord,
        n_span=max(2, n_span // 2),
        y_duplicate=0.0,
    )
    surfaces = [wing, tail]
    if fin:
        surfaces.append(
            Surface(
                name="fin",
                sections=(
                    Section([3.8, 0.0, 0.0], 1.0, controls=(Control("rudder", x_hinge=0.7),)),
                    Section([4.6, 0.0, 1.5], 0.5, controls=(Control("rudder", x_hinge=0.7),)),
                ),
                n_chord=n_chord,
                n_span=max(2, n_span // 2),
            )
        )
    return Aircraft("wing-tail", tuple(surfaces), S_ref=9.0, c_ref=0.95, b_ref=10.0, r_ref=r_ref)


@pytest.fixture
def make_wing():
    """Factory of straight-tapered mirrored wings (see :func:`tapered_wing`)."""
    return tapered_wing


@pytest.fixture
def make_wing_tail():
    """Factory of the wing + tail (+ fin) configuration (see :func:`wing_tail`)."""
    return wing_tail


# Property-based tests (hypothesis): a fixed, fast, deterministic profile by default (CI),
# a long randomised one for maintainers: pytest tests/aero --hypothesis-profile=long
# (see docs/validation notes in tests/aero/test_avl_fuzz.py).
from hypothesis import HealthCheck, settings  # noqa: E402

settings.register_profile(
    "ci",
    max_examples=150,
    derandomize=True,  # the same examples on every run
    deadline=None,  # timings are not tests (the machine is shared)
    database=None,  # nothing written to the checkout
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("long", max_examples=20_000, deadline=None)
if settings.get_current_profile_name() == "default":  # not chosen on the command line
    settings.load_profile("ci")
