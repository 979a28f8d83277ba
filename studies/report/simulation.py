"""Flying the encounter (issue "fly it"): the six-degree-of-freedom simulation with its
autopilot, with and without the gradient terms, on the paper's track and off it."""

from __future__ import annotations

import math

import numpy as np

from studies.report.content import Comparison, ReportFigure, Series, StudyOutput

#: Tracks flown: the paper's (through the axis) and one off it, where lateral gradients act.
OFFSETS_M = (0.0, 300.0)
#: Term sets flown (in a simulation 'full' is the same run as 'aero': see TERMS_NOTE).
TERMS = ("none", "paper", "aero")
#: Peak figures shown (JSON name, label).
FIGURES = (
    ("peak_bank_deg", "peak bank [deg]"),
    ("peak_sideslip_deg", "peak sideslip [deg]"),
    ("peak_glide_path_deviation_m", "peak glide-path deviation [m]"),
    ("min_airspeed_kt", "minimum airspeed [kt]"),
)


def _fmt(run: dict) -> str:
    fr = run["peak_control_fraction"]
    return (
        f"bank {run['peak_bank_deg']:.2f} deg, sideslip {run['peak_sideslip_deg']:.2f} deg, "
        f"glide path {run['peak_glide_path_deviation_m']:.1f} m, min airspeed "
        f"{run['min_airspeed_kt']:.1f} kt, aileron {fr.get('aileron', math.nan):.3f}, "
        f"elevator {fr.get('elevator', math.nan):.3f}, rudder {fr.get('rudder', math.nan):.3f}"
        f" of travel" + ("" if run["completed"] else " (stopped early)")
    )


def study_simulation(options, shared: dict) -> StudyOutput:
    """The closed-loop encounter for each term set on two tracks (see module docstring)."""
    from studies.report.figures.simulation import figure_controls, figure_path
    from studies.simulation.study import TERMS_NOTE, run_simulation

    comps, rows, figures = [], [], []
    dt = 0.02 if options.fast else 0.01
    for offset in OFFSETS_M:
        study = run_simulation(preset=options.preset, lateral_offset=offset, terms=TERMS, dt=dt)
        doc = study.summary()
        runs = {r["terms"]: r for r in doc["runs"]}
        where = "the paper's track" if offset == 0.0 else f"a track {offset:.0f} m off the axis"
        comps.append(
            Comparison(
                f"Simulation ({options.preset}, {where}): do the gradient terms change what the "
                "autopilot must do?",
                "the question of the paper's conclusion (not answered there)",
                "; ".join(f"{t}: {_fmt(runs[t])}" for t in TERMS),
                runs["aero"]["peak_control_fraction"].get("aileron", math.nan),
                "; ".join(
                    f"{d['terms']} - none: bank {d['peak_bank_deg']:+.2f} deg, aileron "
                    f"{d['peak_control_fraction'].get('aileron', math.nan):+.3f}"
                    for d in doc["differences_from_none"]
                ),
                "qualitative",
                f"LQR autopilot (one design for every term set), RK4 at {dt:g} s, consistent "
                f"airplane trimmed on the 3 deg, 140 kt path (trim residual "
                f"{doc['trim']['residual']:.1e}); servo lag, rate limits and thrust model [A]; "
                + TERMS_NOTE,
            )
        )
        for t in TERMS:
            r = runs[t]
            rows.append(
                [offset, TERMS.index(t), *(r[k] for k, _ in FIGURES)]
                + [
                    r["peak_control_fraction"].get(c, math.nan)
                    for c in ("aileron", "elevator", "rudder", "throttle")
                ]
            )
        stem = f"simulation_{int(offset)}m"
        figures.append(
            ReportFigure(
                f"{stem}_path",
                figure_path(study),
                f"Simulated approach ({options.preset}, {where}): glide-path and "
                "cross-track deviation for each term set.",
            )
        )
        figures.append(
            ReportFigure(
                f"{stem}_controls",
                figure_controls(study),
                f"Simulated approach ({options.preset}, {where}): each control as a "
                "fraction of its travel for each term set.",
            )
        )
    return StudyOutput(
        title="Flying the encounter (six degrees of freedom, autopilot)",
        text=(
            "The consistent airplane (twin-jet-landing on its lattice) trimmed on the paper's "
            "approach and flown through the wind field by a python-control LQR autopilot "
            "(glide path and localizer), with the shear aerodynamic increments of each term "
            "set at the c.g. at every step; the wind's rate along the path is in every run. "
            "Rows of the table: offset [m], term set (0 none, 1 paper, 2 aero), then the peak "
            "figures. The JSBSim 737 flown through the same field and the control authority "
            "of an optimal flight are in the user guide (windshear simulate --simulator "
            "jsbsim, --optimal)."
        ),
        figures=tuple(figures),
        series=(
            Series(
                "simulation_peaks",
                (
                    "offset_m",
                    "terms",
                    *(k for k, _ in FIGURES),
                    "aileron_fraction",
                    "elevator_fraction",
                    "rudder_fraction",
                    "throttle_fraction",
                ),
                np.array(rows, dtype=float),
            ),
        ),
        comparisons=tuple(comps),
        inputs={"offsets_m": list(OFFSETS_M), "terms": list(TERMS), "dt_s": dt},
        notes=(
            "actuator rate limits, servo and engine lags, the largest thrust: assumptions [A] "
            "or recalled [R] (the simulation's documentation lists each)",
            "regression numbers of a model, not validation: the checks are in the tests "
            "(linearisation, linear response, uniform-wind drift, step halving)",
        ),
    )
