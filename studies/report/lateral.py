"""Figs. 9-10: the lateral model, its eigenvalue sweeps, root locus and mode map."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from aero.coefficients import ROWS
from studies.report.common import coefficients_for
from studies.report.content import (
    Comparison,
    ReportFigure,
    ReportOptions,
    Series,
    StudyOutput,
    format_tables,
)
from studies.report.parallel import Background

if TYPE_CHECKING:
    from lateral.sweep import EigenSweep

# --------------------------------------------------------------------------- Figs. 9-10

#: The paper's baseline eigenvalues [1/s] (Vicroy 1989, text of the lateral analysis).
PAPER_BASELINE = {
    "Dutch roll, real": -0.07964,
    "Dutch roll, imaginary": 1.139,
    "roll": -2.017,
    "spiral": 0.001681,
}
#: The paper's sweep: dW/dZ from -0.3 to 0.3 1/s in steps of 0.05; our fine step.
SWEEP_RANGE = (-0.3, 0.3)
SWEEP_STEPS = (0.05, 0.002, 0.01)  # paper, fine (full report), fine (--fast)
#: Closure of the report's sweeps: 2-D continuity (dU/dX = -dW/dZ), one that produces
#: spiral-yaw coupling (with dW/dZ alone, C_l_psi = 0 and only the spiral root moves).
CLOSURE = "2d"
#: Representative shear range for the damping changes [1/s]: the paper's body-axis shears.
REPRESENTATIVE = (-0.12, 0.15)
#: Mode map grid (full, fast): points per axis over dW/dZ and dW/dX in -0.3..0.3 1/s.
MAP_POINTS = (401, 41)


def _lateral_model(options, shared):
    from lateral.calibrate import default_calibration, default_model

    cal = default_calibration()
    model = default_model()
    coeffs = coefficients_for("twin-jet", options, shared, alpha=model.condition.alpha0)
    return cal, model, coeffs


@dataclass(frozen=True)
class LateralSweeps:
    """The study's dW/dZ sweeps and the root locus of the rank-one shear loop.

    ``paper`` in the paper's 0.05 1/s steps; ``fine`` in the study's fine step; ``level``
    with the paper's theta = 0 attitude; ``lifted`` with the alpha-slopes scaled to the trim
    lift (``lift_ratio`` = ``C_L_trim`` / ``C_L_lattice``); ``only_wz`` without closure;
    ``full`` with the C_n and C_Y terms too; ``loop``, ``points``, ``loci`` over ``gains``.
    """

    step_fine: float
    paper: EigenSweep
    fine: EigenSweep
    level: EigenSweep
    lifted: EigenSweep
    only_wz: EigenSweep
    full: EigenSweep
    lift_ratio: float
    C_L_trim: float
    C_L_lattice: float
    loop: object
    points: object
    gains: np.ndarray
    loci: object


def _baseline_comparisons(cal) -> list[Comparison]:
    """The calibrated baseline eigenvalues against the paper's (by construction)."""
    comps = []
    ours = {
        "Dutch roll, real": float(cal.achieved[0]),
        "Dutch roll, imaginary": float(cal.achieved[1]),
        "roll": float(cal.achieved[2]),
        "spiral": float(cal.achieved[3]),
    }
    for key, paper in PAPER_BASELINE.items():
        rel = abs(ours[key] - paper) / abs(paper)
        comps.append(
            Comparison(
                f"Baseline eigenvalue: {key} [1/s]",
                f"{paper:g}",
                f"{ours[key]:.5g}",
                ours[key],
                f"{100 * rel:.1e} %",
                "by construction" if rel < 5e-5 else "differs",
                "criterion: 4 significant figures (relative 5e-5). Agreement by "
                "construction: the model is calibrated to these targets (see the lateral "
                "section for the base set, what was freed and the uncalibrated roots)",
            )
        )

    return comps


def _run_sweeps(options, model, coeffs) -> LateralSweeps:
    """Every sweep of the study, its sensitivity variants and the root locus."""
    from lateral.sweep import locus_points, rank_one_loop, root_locus, sweep_gradient, sweep_values

    step_fine = SWEEP_STEPS[2] if options.fast else SWEEP_STEPS[1]

    def sweep(step, *, source=coeffs, closure=CLOSURE, **kw):
        """A dW/dZ sweep over the paper's range with this study's defaults."""
        values = sweep_values(*SWEEP_RANGE, step)
        return sweep_gradient(model, source, gradient="W_Z", values=values, closure=closure, **kw)

    paper_sweep = sweep(SWEEP_STEPS[0])
    fine = sweep(step_fine)
    # The paper's simplification theta = 0 ("level") beside the consistent "trim" default.
    level = sweep(step_fine, reference_attitude="level")
    # Lift-matched sensitivity: the flat-plate lattice at the trim alpha carries a third of
    # the trim lift (flaps are not modelled); the alpha-proportional parts C of the shear
    # coefficients scale with the lift, so scale them to the trim C_L.
    C_L_trim = model.mass.mass * model.condition.g / (model.condition.q * model.geometry.S)
    C_L_lattice = float(coeffs.totals[ROWS.index("C_L")])
    lift_ratio = C_L_trim / C_L_lattice
    lifted = sweep(step_fine, source=replace(coeffs, C=coeffs.C * lift_ratio))
    only_wz = sweep(SWEEP_STEPS[0], closure="none")
    loop = rank_one_loop(model, coeffs, gradient="W_Z", closure=CLOSURE)
    gains = fine.values
    return LateralSweeps(
        step_fine=step_fine,
        paper=paper_sweep,
        fine=fine,
        level=level,
        lifted=lifted,
        only_wz=only_wz,
        full=sweep(SWEEP_STEPS[0], terms="aero"),
        lift_ratio=lift_ratio,
        C_L_trim=C_L_trim,
        C_L_lattice=C_L_lattice,
        loop=loop,
        points=locus_points(loop),
        gains=gains,
        loci=root_locus(loop, gains),
    )


def _fig10_comparison(sweeps: LateralSweeps) -> Comparison:
    """Fig. 10's statement: aperiodic and oscillatory spiral-yaw roots, stable and unstable."""
    fine, points = sweeps.fine, sweeps.points
    comps = []
    slow_names = fine.names == "spiral_yaw"
    slow = np.where(slow_names, fine.eigenvalues, np.nan)
    has_osc = bool(np.any(np.abs(np.nan_to_num(slow.imag)) > 1e-7))
    spiral_like = np.isin(fine.names, ("spiral", "heading", "spiral_yaw"))
    slow_re = np.where(spiral_like, fine.eigenvalues.real, np.nan)
    has_unstable = bool(np.nanmax(slow_re) > 1e-9)
    has_stable_all = bool(np.any(np.nanmax(slow_re, axis=1) < -1e-9))
    has_aper = bool(np.any(fine.oscillatory_pairs == 1))
    comps.append(
        Comparison(
            "Fig. 10: spiral-yaw eigenvalues over -0.3 <= dW/dZ <= 0.3 1/s",
            "both aperiodic and oscillatory, stable or unstable depending on the sign",
            f"oscillatory spiral-yaw pair: {'yes' if has_osc else 'no'}; aperiodic slow roots: "
            f"{'yes' if has_aper else 'no'}; unstable: {'yes' if has_unstable else 'no'}; "
            f"all slow roots stable somewhere: {'yes' if has_stable_all else 'no'}; "
            f"breakaway at dW/dZ = "
            + ", ".join(f"{k:+.4f}" for k in points.breakaway_k if abs(k) <= 0.3)
            + " 1/s",
            float(len(points.breakaway_k)),
            "n/a",
            "reproduced"
            if (has_osc and has_aper and has_unstable and has_stable_all)
            else "differs",
            f"closure {CLOSURE!r} (dU/dX = -dW/dZ): the paper's conditions are lost; with "
            "dW/dZ alone C_l_psi = 0 and no spiral-yaw pair forms (shown in the sweep data)",
        )
    )
    return comps[0]


def _damping_comparisons(fine, model) -> list[Comparison]:
    """Dutch-roll damping and roll-root changes against the paper's 15-25 %."""
    from lateral.sweep import mode_changes

    comps = []
    # Dutch-roll damping and roll-root changes: over the paper's body-shear range and over
    # the Fig. 10 sweep range ("representative ranges" is all the paper says).
    changes = mode_changes(fine, model)
    for lo, hi, what in (
        (*REPRESENTATIVE, "the paper's encounter body-shear range"),
        (*SWEEP_RANGE, "the Fig. 10 sweep range"),
    ):
        sel = (changes.values >= lo - 1e-12) & (changes.values <= hi + 1e-12)
        for label, values in (
            ("Dutch-roll damping ratio", 100 * changes.dutch_roll_damping[sel]),
            ("roll-mode root", 100 * changes.roll_root[sel]),
        ):
            worst = float(np.nanmax(np.abs(values)))
            comps.append(
                Comparison(
                    f"Change in {label}, dW/dZ in {lo:g}..{hi:g} 1/s",
                    "15-25 % for representative ranges",
                    f"{np.nanmin(values):+.1f} to {np.nanmax(values):+.1f} %",
                    worst,
                    f"largest {worst:.1f} % vs 15-25 %",
                    "reproduced" if 15.0 <= worst <= 25.0 else "differs",
                    f"criterion: the largest change inside the paper's 15-25 %, over {what}, "
                    f"closure {CLOSURE!r}; the paper's 'representative' gradients and closure "
                    "are not stated, so a difference here is a difference of inputs",
                )
            )

    return comps


def _slow_summary(sw, model) -> tuple[str, float]:
    """Where the spiral-yaw pair is oscillatory, and the largest Dutch-roll damping change."""
    from lateral.sweep import mode_changes

    osc = sw.names == "spiral_yaw"
    pair = np.abs(np.where(osc, sw.eigenvalues.imag, 0.0)).max(axis=1) > 1e-7
    span = sw.values[pair]
    dz = 100 * np.nanmax(np.abs(mode_changes(sw, model).dutch_roll_damping))
    band = f"{span.min():+.3f} to {span.max():+.3f} 1/s" if span.size else "nowhere"
    return (
        f"oscillatory spiral-yaw pair for dW/dZ {band}; largest Dutch-roll damping "
        f"change {dz:.1f} %",
        float(dz),
    )


def _sensitivity_comparisons(sweeps: LateralSweeps, model) -> list[Comparison]:
    """Figs. 9-10 under the paper's theta = 0 attitude and with lift-matched slopes."""
    level, lifted, lift_ratio = sweeps.level, sweeps.lifted, sweeps.lift_ratio
    C_L_lattice, C_L_trim = sweeps.C_L_lattice, sweeps.C_L_trim
    comps = []
    text_default, _ = _slow_summary(sweeps.fine, model)
    for label, sw, why in (
        (
            "the paper's theta = 0 attitude ('level')",
            level,
            "the body-axis coefficients used as if the body axes were level: an O(alpha0) "
            "mixing of frames that the default ('trim') avoids",
        ),
        (
            f"lift-matched alpha-slopes (C x {lift_ratio:.2f})",
            lifted,
            f"the flat-plate lattice carries C_L = {C_L_lattice:.2f} at the trim alpha, the "
            f"airplane C_L = {C_L_trim:.2f} (flaps down); the lift-proportional parts of the "
            "shear coefficients scaled to the trim lift",
        ),
    ):
        text, value = _slow_summary(sw, model)
        comps.append(
            Comparison(
                f"Sensitivity of Figs. 9-10: {label}",
                "not stated",
                f"{text} (default: {text_default})",
                value,
                "n/a",
                "qualitative",
                why,
            )
        )
    return comps


def _beyond_paper_comparisons(sweeps: LateralSweeps, model) -> list[Comparison]:
    """The 'aero' shear-term set and the MIL-F-8785C levels (not in the paper)."""
    from lateral.modes import HQ_CRITERIA
    from lateral.sweep import mode_changes

    full, paper_sweep, fine = sweeps.full, sweeps.paper, sweeps.fine
    comps = []
    full_changes = mode_changes(full, model)
    paper_changes = mode_changes(paper_sweep, model)
    k_end = int(np.argmax(np.abs(paper_sweep.values)))
    comps.append(
        Comparison(
            "Beyond the paper: the C_n and C_Y shear terms ('aero' set)",
            "not included (rolling-moment terms only)",
            f"Dutch-roll damping change at dW/dZ = {paper_sweep.values[k_end]:+.2f} 1/s: "
            f"{100 * paper_changes.dutch_roll_damping[k_end]:+.1f} % (paper terms), "
            f"{100 * full_changes.dutch_roll_damping[k_end]:+.1f} % (aero set)",
            float(100 * full_changes.dutch_roll_damping[k_end]),
            "n/a",
            "qualitative",
            "the yawing-moment and side-force stiffness terms built the same way as C_l_phi, "
            "C_l_psi (lateral.shear.shear_stiffness; theory notes of the documentation, section 7)",
        )
    )
    level_names = ", ".join(HQ_CRITERIA)
    worst_levels = fine.levels.max(axis=0)
    comps.append(
        Comparison(
            "Beyond the paper: MIL-F-8785C levels (Class III, Category C) over the sweep",
            "not assessed",
            "worst level per criterion ("
            + level_names
            + "): "
            + ", ".join(str(int(v)) for v in worst_levels),
            float(worst_levels.max()),
            "n/a",
            "qualitative",
            "1-3 = MIL-F-8785C levels, 4 = worse than Level 3, 0 = not applicable (mode absent); "
            "every point is in the sweep CSV",
        )
    )
    return comps


def _mode_map(options, model, coeffs):
    from lateral.modemap import mode_map

    nx = MAP_POINTS[1] if options.fast else MAP_POINTS[0]
    grid = np.linspace(-0.3, 0.3, nx)
    return mode_map(model, coeffs, x_name="W_Z", y_name="W_X", x=grid, y=grid, closure=CLOSURE)


def _sweep_series(stem: str, sw) -> Series:
    """One sweep as a CSV table: value, five roots, counts, levels."""
    from lateral.modes import HQ_CRITERIA

    cols = ["value_per_s"]
    data = [sw.values]
    for j in range(5):
        cols += [f"root{j + 1}_re", f"root{j + 1}_im"]
        data += [sw.eigenvalues[:, j].real, sw.eigenvalues[:, j].imag]
    cols += ["oscillatory_pairs", "aperiodic", "unstable"]
    data += [sw.oscillatory_pairs, sw.aperiodic, sw.unstable]
    cols += [f"level_{c}" for c in HQ_CRITERIA]
    data += list(sw.levels.T)
    return Series(stem, tuple(cols), np.column_stack(data))


def _mode_map_series(mm) -> Series:
    return Series(
        "mode_map",
        ("W_Z_per_s", "W_X_per_s", "structure", "unstable", "oscillatory_pairs"),
        np.column_stack(
            [
                np.tile(mm.x, len(mm.y)),
                np.repeat(mm.y, len(mm.x)),
                mm.structure.ravel(),
                mm.unstable.ravel(),
                mm.oscillatory_pairs.ravel(),
            ]
        ),
    )


def _lateral_figures(sweeps: LateralSweeps, mm) -> tuple[ReportFigure, ...]:
    """Figs. 9 and 10, Fig. 10 at the paper's attitude, the root locus and the mode map."""
    from studies.report.figures.lateral import (
        plot_eigenvalue_distribution,
        plot_mode_map,
        plot_root_locus,
        plot_spiral_yaw_responses,
    )

    fine, paper_sweep, full, level = sweeps.fine, sweeps.paper, sweeps.full, sweeps.level
    loci, gains, points, step_fine = sweeps.loci, sweeps.gains, sweeps.points, sweeps.step_fine
    figures = (
        ReportFigure(
            "fig9_responses",
            plot_spiral_yaw_responses(fine),
            "Fig. 9: bank and heading after a 1 deg bank disturbance, at the sweep points with "
            "the most oscillatory and the fastest aperiodic spiral-yaw motion (free responses, "
            f"the same as python-control's initial_response; closure {CLOSURE!r}).",
        ),
        ReportFigure(
            "fig10_eigenvalues",
            plot_eigenvalue_distribution(paper_sweep, fine=fine, compare=full),
            "Fig. 10: spiral-yaw eigenvalues for dW/dZ from -0.3 to 0.3 1/s in the paper's "
            f"0.05 steps (closure {CLOSURE!r}, rolling-moment terms as the paper; lines: fine "
            f"step {step_fine:g} 1/s; hollow markers: with the C_n and C_Y terms too).",
        ),
        ReportFigure(
            "fig10c_paper_attitude",
            plot_eigenvalue_distribution(paper_sweep, fine=level),
            "Fig. 10 with the paper's theta = 0 simplification (lines; markers: the consistent "
            "trim attitude of the other figures, 0.05 steps).",
        ),
        ReportFigure(
            "root_locus",
            plot_root_locus(loci, gains, points),
            "Root locus of the rank-one shear loop over dW/dZ (the roots python-control's "
            "root_locus_map gives), "
            "with the exact breakaway points and imaginary-axis crossings.",
        ),
        ReportFigure(
            "mode_map",
            plot_mode_map(mm),
            f"Spiral-yaw mode map over dW/dZ and dW/dX (closure {CLOSURE!r} on dW/dZ), "
            "coloured by mode structure, with the exact boundaries drawn as curves.",
        ),
    )
    return figures


def prepare_lateral(options: ReportOptions) -> None:
    """The twin-jet's lattice factorised in the report's process before the lateral study
    forks (``aero.solver.linearise`` keeps it per process): the coefficients study needs it
    too, at another alpha, so it is factorised once, not once in each process (about 1 s
    of CPU at full resolution)."""
    from lateral.model import load_airplane

    coefficients_for("twin-jet", options, {}, alpha=load_airplane().condition.alpha0)


def _mode_map_part(options, model, coeffs):
    """The mode map and its table (CSV text made): the lateral study's part that needs
    nothing of its sweeps."""
    mm = _mode_map(options, model, coeffs)
    table = _mode_map_series(mm)
    format_tables([table])  # where the map is made
    return mm, table


def study_lateral(options: ReportOptions, shared: dict) -> StudyOutput:
    """Baseline, sweeps over dW/dZ (Figs. 9-10), root locus, mode map and levels."""
    cal, model, coeffs = _lateral_model(options, shared)
    base = np.sort_complex(cal.base_eigenvalues)
    # the full-resolution map (160,801 systems, about half the study) is made in a process
    # of its own while the sweeps run
    with Background(_mode_map_part, options, model, coeffs, enabled=not options.fast) as part:
        sweeps = _run_sweeps(options, model, coeffs)
        comps = _baseline_comparisons(cal)
        comps.append(_fig10_comparison(sweeps))
        comps += _damping_comparisons(sweeps.fine, model)
        comps += _sensitivity_comparisons(sweeps, model)
        comps += _beyond_paper_comparisons(sweeps, model)
        mm, mode_map_table = part.result()
    figures = _lateral_figures(sweeps, mm)
    step_fine, nx = sweeps.step_fine, len(mm.x)
    return StudyOutput(
        title="Lateral dynamics in wind shear (Figs. 9-10)",
        text=(
            f"The twin-jet at 1500 ft, 125 kt, trimmed level ({model.frame} axes, trim alpha "
            f"{math.degrees(model.condition.alpha0):.1f} deg [A]), {cal.label}; base set "
            f"{cal.base.name!r}, freed derivatives {', '.join(cal.freed)} with log changes "
            + ", ".join(f"{v:+.3f}" for v in cal.log_change)
            + f"; residuals {np.abs(cal.residuals).max():.1e} 1/s. The uncalibrated base set "
            "gives "
            + "; ".join(f"{z.real:+.4f}{z.imag:+.4f}j" for z in base)
            + ". Calibrated roots: "
            + "; ".join(f"{z.real:+.4f}{z.imag:+.4f}j" for z in np.asarray(cal.eigenvalues))
            + ". Shear terms from the lattice's shear coefficients at the "
            "trim alpha through the rotation derivatives (lateral.shear.shear_stiffness; theory "
            "notes of the documentation, section 7)."
        ),
        figures=figures,
        series=(
            _sweep_series("sweep_paper_step", sweeps.paper),
            _sweep_series("sweep_fine", sweeps.fine),
            _sweep_series("sweep_wz_only", sweeps.only_wz),
            _sweep_series("sweep_full_terms", sweeps.full),
            _sweep_series("sweep_level_attitude", sweeps.level),
            _sweep_series("sweep_lift_matched", sweeps.lifted),
            mode_map_table,
        ),
        comparisons=tuple(comps),
        inputs={"closure": CLOSURE, "fine_step_per_s": step_fine, "map_points": nx},
        notes=_lateral_notes()
        + (
            f"roll damping: the calibrated model has C_l_p = {cal.result.C_l_p:.3f} (stability "
            f"axes), the lattice's own C_l_p = {float(coeffs.rates[ROWS.index('C_l'), 0]):.3f} "
            "(body axes); the shear terms use the lattice's shear coefficients unscaled, so "
            "their damping-like parts (C_l_w_y = minus the wing's roll damping) are not "
            "calibrated",
            f"reference attitude of the shear terms: trim (theta = alpha0 = "
            f"{math.degrees(model.condition.alpha0):.1f} deg), consistent with the body-axis "
            "lattice coefficients; the paper's theta = 0 simplification is shown beside it",
        ),
    )


def _lateral_notes() -> tuple[str, ...]:
    from lateral.model import load_airplane

    airplane = load_airplane()
    lines = [f"mass data: {airplane.mass.status}"]
    lines += [
        "status of every input: "
        + ", ".join(f"{k} [{v}]" for k, v in sorted(airplane.status.items()))
    ]
    lines += [f"base set {b.name!r} [{b.status}]: {b.description}" for b in airplane.bases]
    lines.append(
        "status tags: [C] confirmed, [R] recalled, not re-checked, [A] assumed, [J] JSBSim's "
        "stock 737 model, [D] derived"
    )
    return tuple(lines)
