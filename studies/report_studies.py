"""The studies of the report, in pipeline order: coefficients -> encounter -> lateral.

Each study is a function ``study(options, shared) -> StudyOutput`` that computes with the
public API of ``aero``, ``lateral`` and ``studies`` and states its comparisons with the paper.
The paper's numbers are quoted as the paper prints them (READING-NOTES section 8); every
"this project" number and every verdict is computed here from the run. A verdict is
"reproduced" when a stated criterion holds, "differs" (with the reason) when it does not,
and "qualitative" when the paper gives no number to compare with.

``shared`` carries results between studies (the lattice coefficients are computed once).
"""

from __future__ import annotations

import math

import numpy as np

from aero.coefficients import COLUMNS, ROWS, AeroCoefficients
from studies.report import Comparison, ReportFigure, ReportOptions, Series, StudyOutput

#: Angle of attack of the coefficient study [rad]: the still-air angle of the paper's
#: encounter (3 deg glide slope at zero pitch attitude). C and D do not depend on it.
ALPHA_COEFFICIENTS = math.radians(3.0)
#: Lattice of ``--fast`` (per surface: chordwise panels, spanwise panels per half surface).
FAST_LATTICE = {"n_chord": 4, "n_span": 10}
#: Lattice of the full report: the panel counts of the shipped files.
FULL_LATTICE: dict = {}

PITCH_GROUP = ("u_x", "u_z", "v_y", "w_x", "w_z")
#: Sideslip angles of the sideslip-dependent shear matrix [deg].
SIDESLIP_DEG = (0.0, 2.5, 5.0, 7.5, 10.0)
LATERAL_GROUP = ("u_y", "v_x", "v_z", "w_y")


def _lattice(options: ReportOptions) -> dict:
    return FAST_LATTICE if options.fast else FULL_LATTICE


def coefficients_for(
    name: str, options: ReportOptions, shared: dict, *, alpha: float, beta: float = 0.0
):
    """Coefficients of configuration ``name`` at ``alpha, beta``, computed once per report."""
    from aero.aircraft import load_aircraft
    from aero.solver import compute_coefficients

    key = ("coefficients", name, round(alpha, 12), round(beta, 12))
    if key not in shared:
        shared[key] = compute_coefficients(
            load_aircraft(name), alpha=alpha, beta=beta, **_lattice(options)
        )
    return shared[key]


def _pct(a: float, b: float) -> float:
    return 100.0 * (a - b) / b


def _entries(coeffs: AeroCoefficients, rows, cols) -> np.ndarray:
    i = [ROWS.index(r) for r in rows]
    j = [COLUMNS.index(c) for c in cols]
    return np.concatenate([coeffs.C[np.ix_(i, j)].ravel(), coeffs.D[np.ix_(i, j)].ravel()])


def _aircraft_notes(name: str, *, only_new: bool = False) -> tuple[str, ...]:
    """The status lines of a shipped aircraft file (``#!`` comments), one per statement."""
    from aero.aircraft import load_aircraft

    notes = load_aircraft(name).notes
    if only_new:
        known = set(load_aircraft("twin-jet").notes)
        notes = tuple(n for n in notes if n not in known)
    return tuple(f"{name}: {n}" for n in notes)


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


# --------------------------------------------------------------------------- Fig. 3


def study_coefficients(options: ReportOptions, shared: dict) -> StudyOutput:
    """Fig. 3: shear moment coefficients, wing alone vs wing + stabilizer (+ fin)."""
    from studies.figures_coefficients import (
        CAPTION,
        plot_shear_moment_bars,
        plot_shear_moments,
        shear_moment_table,
    )

    wing = coefficients_for("twin-jet-wing", options, shared, alpha=ALPHA_COEFFICIENTS)
    tail = coefficients_for("twin-jet", options, shared, alpha=ALPHA_COEFFICIENTS)
    fin = coefficients_for("twin-jet-fin", options, shared, alpha=ALPHA_COEFFICIENTS)

    table = shear_moment_table([wing, tail, fin], ["wing", "wing_stab", "wing_stab_fin"])
    series = Series(
        "fig3_shear_moment_coefficients",
        ("gradient_index", *table.columns),
        np.column_stack([np.arange(len(table.gradients)), table.values]),
    )

    comparisons = []
    # Symmetry pattern (Fig. 3 text): zero cross-group coefficients on the symmetric airplane.
    scale = max(np.abs(tail.C).max(), np.abs(tail.D).max())
    cross = max(
        np.abs(_entries(c, ("C_Y", "C_l", "C_n"), PITCH_GROUP)).max(initial=0.0)
        for c in (wing, tail)
    )
    cross = max(
        cross,
        max(
            np.abs(_entries(c, ("C_L", "C_D", "C_m"), LATERAL_GROUP)).max(initial=0.0)
            for c in (wing, tail)
        ),
    )
    rel = cross / scale
    comparisons.append(
        Comparison(
            item="Fig. 3: C_m nonzero only for u_x, u_z, v_y, w_x, w_z; C_l, C_n only for "
            "u_y, v_x, v_z, w_y",
            paper="exact zeros outside these groups",
            ours=f"largest cross-group coefficient / largest coefficient = {rel:.1e}",
            value=rel,
            difference=f"{rel:.1e}",
            verdict="reproduced" if rel < 1e-9 else "differs",
            reason="symmetry of a symmetric airplane at beta = 0 (criterion: below 1e-9, "
            "round-off of the lattice solve)",
        )
    )
    # The stabilizer raises pitching-moment x/z-gradient coefficients much more than lateral.
    xz = ("u_x", "u_z", "w_x", "w_z")
    m_ratio = (
        np.abs(_entries(tail, ("C_m",), xz)).sum() / np.abs(_entries(wing, ("C_m",), xz)).sum()
    )
    lat_ratio = (
        np.abs(_entries(tail, ("C_l", "C_n"), LATERAL_GROUP)).sum()
        / np.abs(_entries(wing, ("C_l", "C_n"), LATERAL_GROUP)).sum()
    )
    comparisons.append(
        Comparison(
            item="Fig. 3: adding the stabilizer raises the pitching-moment coefficients (x, z "
            "gradients) much more than the lateral ones",
            paper="qualitative statement",
            ours=f"sum |C_m| (u_x, u_z, w_x, w_z) grows x{m_ratio:.1f}; sum |C_l|, |C_n| "
            f"(lateral group) x{lat_ratio:.2f}",
            value=float(m_ratio),
            difference=f"ratio of growths {m_ratio / lat_ratio:.1f}",
            verdict="reproduced" if m_ratio > 2.0 * lat_ratio and m_ratio > 1.0 else "differs",
            reason="criterion: the pitching growth at least twice the lateral growth; the tail "
            "sits far aft and above the wing, so x and z gradients act on a long arm",
        )
    )
    fin_change = (
        np.abs(
            _entries(fin, ("C_l", "C_n"), LATERAL_GROUP)
            - _entries(tail, ("C_l", "C_n"), LATERAL_GROUP)
        ).sum()
        / np.abs(_entries(tail, ("C_l", "C_n"), LATERAL_GROUP)).sum()
    )
    comparisons.append(
        Comparison(
            item="Beyond the paper: the fin's effect on the lateral shear coefficients",
            paper='not computed ("the greatest limitation"; the fin should affect them)',
            ours=f"sum |change| of C_l, C_n (lateral group) = {100 * fin_change:.0f} % of "
            "wing + stabilizer",
            value=float(fin_change),
            difference="n/a",
            verdict="qualitative",
            reason="the paper's lattice had no vertical surfaces",
        )
    )
    # Beyond the paper: the sideslip-dependent shear matrix (the paper asks for it).
    sided = [
        coefficients_for("twin-jet", options, shared, alpha=ALPHA_COEFFICIENTS, beta=b)
        for b in np.radians(SIDESLIP_DEG)
    ]
    i_l, i_m = ROWS.index("C_l"), ROWS.index("C_m")
    cross_l = np.array([[c.shear[i_l, COLUMNS.index(g)] for g in PITCH_GROUP] for c in sided])
    cross_m = np.array([[c.shear[i_m, COLUMNS.index(g)] for g in LATERAL_GROUP] for c in sided])
    worst_l = float(np.abs(cross_l[-1]).max() / np.abs(tail.shear[i_l]).max())
    worst_m = float(np.abs(cross_m[-1]).max() / np.abs(tail.shear[i_m]).max())
    comparisons.append(
        Comparison(
            item=f"Beyond the paper: sideslip-dependent shear matrix (beta = "
            f"{SIDESLIP_DEG[-1]:g} deg)",
            paper="not addressed (asks for a sideslip-dependent matrix)",
            ours=f"largest C_l from a pitch-group gradient = {100 * worst_l:.1f} % of the "
            f"largest C_l shear coefficient; largest C_m from a lateral gradient = "
            f"{100 * worst_m:.1f} % of the largest C_m one",
            value=worst_l,
            difference="n/a",
            verdict="qualitative",
            reason="sideslip breaks the left-right symmetry, so the two gradient groups couple",
        )
    )
    from matplotlib.figure import Figure

    fig_beta = Figure(figsize=(10, 4), layout="constrained")
    ax_l, ax_m = fig_beta.subplots(1, 2)
    for k, g in enumerate(PITCH_GROUP):
        ax_l.plot(SIDESLIP_DEG, cross_l[:, k], "o-", ms=3, label=f"C_l_{g}")
    for k, g in enumerate(LATERAL_GROUP):
        ax_m.plot(SIDESLIP_DEG, cross_m[:, k], "o-", ms=3, label=f"C_m_{g}")
    for ax, title in (
        (ax_l, "rolling moment, pitch-group gradients"),
        (ax_m, "pitching moment, lateral-group gradients"),
    ):
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("sideslip beta [deg]")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7)
    ax_l.set_ylabel("shear coefficient at alpha = 3 deg")
    beta_series = Series(
        "fig3c_sideslip",
        ("beta_deg", *(f"C_l_{g}" for g in PITCH_GROUP), *(f"C_m_{g}" for g in LATERAL_GROUP)),
        np.column_stack([SIDESLIP_DEG, cross_l, cross_m]),
    )
    figures = (
        ReportFigure("fig3_shear_moments", plot_shear_moments(wing, tail), CAPTION),
        ReportFigure(
            "fig3b_with_fin",
            plot_shear_moment_bars(
                [wing, tail, fin], ["wing", "wing + stabilizer", "wing + stabilizer + fin"]
            ),
            "Beyond Fig. 3: the same coefficients with the vertical fin added (twin-jet-fin), "
            "the paper's stated greatest limitation. Fin geometry is assumed [A].",
        ),
        ReportFigure(
            "fig3c_sideslip",
            fig_beta,
            "Beyond the paper: the cross-group shear coefficients that sideslip creates (wing "
            "+ stabilizer); they vanish at beta = 0 by symmetry.",
        ),
    )
    return StudyOutput(
        title="Wind-shear coefficients (Fig. 3)",
        text=(
            "Vortex-lattice shear coefficients C_X_s = C alpha + D (Eq. 10) of the twin-jet, "
            f"computed at alpha = {math.degrees(ALPHA_COEFFICIENTS):.0f} deg and fitted over "
            "0-10 deg. Wing alone about its aerodynamic centre, wing + stabilizer about the "
            f"wing MAC quarter chord. Panels: wing {wing.n_panels}, wing + stabilizer "
            f"{tail.n_panels}, with fin {fin.n_panels}. Largest deviation of the exact "
            f"alpha-dependence from the line (wing + stabilizer): {tail.linearity.max():.2e}. "
            "Geometry status: see the data files ([C] confirmed, [R] recalled, [A] assumed)."
        ),
        figures=figures,
        series=(series, beta_series),
        comparisons=tuple(comparisons),
        inputs={"alpha_deg": math.degrees(ALPHA_COEFFICIENTS), **_lattice(options)},
        notes=_aircraft_notes("twin-jet") + _aircraft_notes("twin-jet-fin", only_new=True),
    )


# --------------------------------------------------------------------------- Fig. 8


def study_lifting_line(options: ReportOptions, shared: dict) -> StudyOutput:
    """Fig. 8: the wing's rolling-moment shear coefficients against lifting-line theory."""
    from matplotlib.figure import Figure

    from lateral.shear import TWIN_JET_TAPER, lifting_line_k

    wing = coefficients_for("twin-jet-wing", options, shared, alpha=ALPHA_COEFFICIENTS)
    i = ROWS.index("C_l")
    C_L_alpha = float(wing.alpha_beta[ROWS.index("C_L"), 0])
    k = lifting_line_k(C_L_alpha, TWIN_JET_TAPER)
    slope_uy = float(wing.C[i, COLUMNS.index("u_y")])
    icpt_wy = float(wing.D[i, COLUMNS.index("w_y")])
    ll_C = np.zeros(9)
    ll_D = np.zeros(9)
    ll_C[COLUMNS.index("u_y")] = k
    ll_D[COLUMNS.index("w_y")] = k

    fig = Figure(figsize=(10, 4))
    axes = fig.subplots(1, 2)
    x = np.arange(9)
    for ax, lattice, theory, title in (
        (axes[0], wing.C[i], ll_C, "slopes C_l_alpha_s [per rad]"),
        (axes[1], wing.D[i], ll_D, "intercepts C_l_o_s"),
    ):
        ax.bar(x - 0.2, lattice, 0.4, label="vortex lattice")
        ax.bar(x + 0.2, theory, 0.4, label="lifting line (Eqs. 16-17)")
        ax.set_xticks(x, COLUMNS)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(title, fontsize=9)
    axes[0].legend(fontsize=8)
    fig.suptitle("Rolling-moment shear coefficients of the wing alone (Fig. 8)", fontsize=10)

    comps = []
    for label, ours in (("C_l_alpha_u_y", slope_uy), ("C_l_o_w_y", icpt_wy)):
        d = _pct(ours, k)
        comps.append(
            Comparison(
                item=f"Fig. 8: {label} of the wing, lattice vs lifting line k",
                paper='quantitative agreement "considered good"',
                ours=f"{ours:.4f} vs k = {k:.4f}",
                value=ours,
                difference=f"{d:+.0f} %",
                verdict="reproduced" if abs(d) <= 25.0 else "differs",
                reason="criterion |difference| <= 25 %; strip theory ignores the induced "
                "downwash of the antisymmetric loading and the wing's sweep and dihedral, "
                "which the lattice includes",
            )
        )
    series = Series(
        "fig8_lifting_line",
        ("gradient_index", "lattice_C", "lattice_D", "lifting_line_C", "lifting_line_D"),
        np.column_stack([x, wing.C[i], wing.D[i], ll_C, ll_D]),
    )
    return StudyOutput(
        title="Lifting-line check (Fig. 8)",
        text=(
            "Strip theory predicts only two rolling-moment shear coefficients for a wing "
            f"alone, both k = (C_L_alpha/12)(1 + 3 lambda)/(1 + lambda) = {k:.4f} with the "
            f"lattice's own C_L_alpha = {C_L_alpha:.3f} per rad and taper {TWIN_JET_TAPER} "
            "[A]. The lattice gives all nine."
        ),
        figures=(
            ReportFigure(
                "fig8_lifting_line",
                fig,
                "C_l shear coefficients of the twin-jet wing alone: lattice (all gradients) vs "
                "lifting line (u_y slope and w_y intercept only).",
            ),
        ),
        series=(series,),
        comparisons=tuple(comps),
        inputs={"taper": TWIN_JET_TAPER, "C_L_alpha_per_rad": C_L_alpha},
    )


# --------------------------------------------------------------------------- Figs. 4-7

#: Lateral offsets of the track from the microburst axis scanned by the encounter study
#: [m] (full report; ``--fast`` takes every other one).
OFFSETS_M = tuple(float(v) for v in np.arange(0.0, 1201.0, 50.0))
#: Output spacing along the path [m] (full report, ``--fast``).
SPACING_M = (10.0, 40.0)


def _range_verdict(ours, paper, tol) -> tuple[str, str]:
    d = (ours[0] - paper[0], ours[1] - paper[1])
    ok = abs(d[0]) <= tol and abs(d[1]) <= tol
    # The presets were fitted to these very ranges (reference notes): agreement is by
    # construction, not an independent reproduction.
    return ("by construction" if ok else "differs"), f"{d[0]:+.3g} / {d[1]:+.3g}"


def _encounter_paths(options, shared, aircraft):
    """The on-axis encounter (the paper's path) and the offset scan of peak authorities."""
    from aero.wind import get_preset
    from studies.allocation import control_set, moment_increments, paper_authority
    from studies.encounter import GlidePath, compute_encounter, run_encounter

    coeffs = coefficients_for(aircraft, options, shared, alpha=ALPHA_COEFFICIENTS)
    preset = get_preset(options.preset)
    spacing = SPACING_M[1] if options.fast else SPACING_M[0]
    offsets = OFFSETS_M[::2] if options.fast else OFFSETS_M
    controls = control_set(coeffs)
    peaks = []
    for off in offsets:
        path = GlidePath(
            crossing_height=preset.crossing_height, spacing=spacing, lateral_offset=off
        )
        res = compute_encounter(preset.field, coeffs, path=path)
        auth = paper_authority(moment_increments(res.increments), controls)
        peaks.append((off, auth.peak_roll_pct, auth.peak_elevator_pct))
    peaks = np.array(peaks)
    # The offset track is the one with the largest roll demand: a stated criterion, never a
    # fit to the paper's 9 %.
    worst = float(peaks[int(np.argmax(peaks[:, 1])), 0])
    on_axis = run_encounter(
        preset=options.preset, aircraft=aircraft, spacing=spacing, coefficients=coeffs
    )
    offset = run_encounter(
        preset=options.preset,
        aircraft=aircraft,
        spacing=spacing,
        lateral_offset=worst,
        coefficients=coeffs,
    )
    return preset, on_axis, offset, peaks, worst


def _offset_figure(peaks, worst):
    from matplotlib.figure import Figure

    from studies.encounter import PAPER_PEAK_ELEVATOR_PCT, PAPER_PEAK_ROLL_PCT

    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    ax.plot(peaks[:, 0], peaks[:, 1], "o-", ms=3, label="peak roll authority")
    ax.plot(peaks[:, 0], peaks[:, 2], "s-", ms=3, label="peak elevator authority")
    ax.axhline(PAPER_PEAK_ROLL_PCT, ls="--", color="C0", lw=0.8, label="paper: roll 9 %")
    ax.axhline(PAPER_PEAK_ELEVATOR_PCT, ls="--", color="C1", lw=0.8, label="paper: elevator 21 %")
    ax.axvline(worst, color="0.5", lw=0.8)
    ax.set_xlabel("lateral offset of the track from the microburst axis [m]")
    ax.set_ylabel("% of control authority")
    ax.legend(fontsize=8)
    return fig


def _control_notes(controls) -> tuple[str, ...]:
    """One line per control surface: limits, powers and where each number came from."""
    lines = []
    for rec in controls.describe():
        unit = rec["unit"]
        powers = ", ".join(
            f"{row} {rec[f'{row}_per_{unit}']:+.4g} per {unit} ({rec[f'{row}_source']})"
            for row in ("C_l", "C_m", "C_n")
        )
        lines.append(
            f"{rec['name']}: travel {rec['lower']:g} to {rec['upper']:g} {rec['limit_unit']} "
            f"({rec['limit_source']}); {powers}"
        )
    return tuple(lines)


def _preset_notes(preset) -> tuple[str, ...]:
    params = ", ".join(
        f"{k} = {v[0]:g} {v[1]} [{v[2]}]" if isinstance(v, tuple) and len(v) == 3 else f"{k} = {v}"
        for k, v in preset.parameters.items()
    )
    return (f"preset {preset.name!r}: {params}; crossing height {preset.crossing_height:g} m",)


def _encounter_output(options, shared, aircraft: str, label: str, stem: str) -> StudyOutput:
    from studies.encounter import PAPER_PEAK_ELEVATOR_PCT, PAPER_PEAK_ROLL_PCT, PAPER_RANGES
    from studies.figures_encounter import (
        figure_air_data,
        figure_allocation,
        figure_authority,
        figure_increments,
        figure_path,
    )

    preset, on_axis, offset, peaks, worst = _encounter_paths(options, shared, aircraft)
    shared[("encounter", aircraft)] = (on_axis, offset)
    r0, r1 = on_axis.result, offset.result
    rng = r0.ranges()
    comps = []
    if not stem:  # the ranges depend on the field and path only: report them once
        verdict, diff = _range_verdict(rng.tas_kt, PAPER_RANGES.tas_kt, 5.0)
        comps.append(
            Comparison(
                "Encounter: true airspeed range [kt]",
                f"{PAPER_RANGES.tas_kt[0]:g} to {PAPER_RANGES.tas_kt[1]:g}",
                f"{rng.tas_kt[0]:.1f} to {rng.tas_kt[1]:.1f}",
                rng.tas_kt[1],
                diff,
                verdict,
                f"criterion: each end within 5 kt; preset {preset.name!r} is a surrogate "
                "field fitted to the paper's ranges, not the paper's cloud-model field",
            )
        )
        verdict, diff = _range_verdict(rng.shear_per_s, PAPER_RANGES.shear_per_s, 0.03)
        comps.append(
            Comparison(
                "Encounter: body-axis shears [1/s]",
                f"{PAPER_RANGES.shear_per_s[0]:g} to {PAPER_RANGES.shear_per_s[1]:g}",
                f"{rng.shear_per_s[0]:.3f} to {rng.shear_per_s[1]:.3f}",
                rng.shear_per_s[1],
                diff,
                verdict,
                "criterion: each end within 0.03 1/s; surrogate field",
            )
        )
        flipped = (-rng.alpha_change_deg[1], -rng.alpha_change_deg[0])
        verdict, diff = _range_verdict(flipped, PAPER_RANGES.alpha_change_deg, 2.0)
        comps.append(
            Comparison(
                "Encounter: change in angle of attack [deg]",
                f"{PAPER_RANGES.alpha_change_deg[0]:g} to {PAPER_RANGES.alpha_change_deg[1]:g}"
                " (sign unstated)",
                f"{rng.alpha_change_deg[0]:.1f} to {rng.alpha_change_deg[1]:.1f} "
                "(aerodynamic sign: a downdraft lowers alpha)",
                rng.alpha_change_deg[0],
                diff + " (ours with the sign flipped)",
                verdict,
                "criterion: each end within 2 deg after flipping our sign, which the paper "
                "most likely used; surrogate field",
            )
        )
    preset_rows = []
    if not stem:
        from aero.wind import PRESETS, get_preset
        from studies.encounter import GlidePath, compute_encounter

        for number, name in enumerate(PRESETS):
            other = get_preset(name)
            path = GlidePath(crossing_height=other.crossing_height, spacing=r0.path.spacing)
            rr = compute_encounter(other.field, on_axis.coefficients, path=path).ranges()
            preset_rows.append([number, *rr.tas_kt, *rr.shear_per_s, *rr.alpha_change_deg])
            if name == "paper-ranges" and name != preset.name:
                verdicts = [
                    _range_verdict(rr.tas_kt, PAPER_RANGES.tas_kt, 5.0),
                    _range_verdict(rr.shear_per_s, PAPER_RANGES.shear_per_s, 0.03),
                    _range_verdict(
                        (-rr.alpha_change_deg[1], -rr.alpha_change_deg[0]),
                        PAPER_RANGES.alpha_change_deg,
                        2.0,
                    ),
                ]
                ok = all(v == "by construction" for v, _ in verdicts)
                comps.append(
                    Comparison(
                        "Encounter ranges with the 'paper-ranges' preset (TAS kt; shears "
                        "1/s; alpha change deg)",
                        "130 to 148; -0.12 to 0.15; -3 to 13",
                        f"{rr.tas_kt[0]:.1f} to {rr.tas_kt[1]:.1f}; {rr.shear_per_s[0]:.3f} "
                        f"to {rr.shear_per_s[1]:.3f}; {rr.alpha_change_deg[0]:.1f} to "
                        f"{rr.alpha_change_deg[1]:.1f}",
                        rr.shear_per_s[1],
                        "; ".join(d for _, d in verdicts),
                        "by construction" if ok else "differs",
                        "the ring preset was fitted to these ranges (same criteria as above: "
                        "5 kt, 0.03 1/s, 2 deg after flipping our alpha sign)",
                    )
                )
    roll0 = on_axis.authority.peak_roll_pct
    roll1 = offset.authority.peak_roll_pct
    elev0 = on_axis.authority.peak_elevator_pct
    ratio_roll = roll1 / PAPER_PEAK_ROLL_PCT
    comps.append(
        Comparison(
            f"{label}: peak roll authority [%]",
            f"up to {PAPER_PEAK_ROLL_PCT:g} %",
            f"{roll0:.2g} % on the paper's track; upper envelope over offsets 0-"
            f"{max(peaks[:, 0]):.0f} m: {roll1:.1f} % (at {worst:.0f} m)",
            roll1,
            f"x{ratio_roll:.2f}",
            "reproduced" if 1 / 1.5 <= ratio_roll <= 1.5 else "differs",
            "in a vertical plane through the axis of an axisymmetric field (the paper's "
            "track) every lateral gradient vanishes, so the symmetric airplane at zero bank, "
            "sideslip and crab feels no rolling moment at all; the paper's cloud-model field "
            "was not exactly axisymmetric along its path. The envelope is the largest peak over "
            "the offset scan (its value depends on the scan); criterion: within a factor 1.5",
        )
    )
    ratio_e = elev0 / PAPER_PEAK_ELEVATOR_PCT
    from studies.allocation import control_set, moment_increments, paper_authority

    table_auth = paper_authority(moment_increments(r0.increments), control_set(None))
    elev_table = table_auth.peak_elevator_pct
    comps.append(
        Comparison(
            f"{label}: peak elevator authority [%]",
            f"up to {PAPER_PEAK_ELEVATOR_PCT:g} %",
            f"{elev0:.1f} % on the paper's track",
            elev0,
            f"x{ratio_e:.2f}",
            "reproduced" if 1 / 1.5 <= ratio_e <= 1.5 else "differs",
            "criterion: within a factor 1.5; surrogate field, and the elevator power is the "
            f"lattice's own (elevator geometry [A]); with the reference table's JSBSim "
            f"elevator power [J] the same path needs {elev_table:.1f} %",
        )
    )
    peak_m = [float(np.abs(r1.increments[:, ROWS.index(n)]).max()) for n in ("C_l", "C_m", "C_n")]
    order_ok = peak_m[1] > peak_m[0] > peak_m[2]
    comps.append(
        Comparison(
            f"{label}: Fig. 5 ordering (offset track)",
            "pitching moment most affected, yawing moment least",
            f"peak |dC_l| {peak_m[0]:.2e}, |dC_m| {peak_m[1]:.2e}, |dC_n| {peak_m[2]:.2e}",
            peak_m[1],
            "n/a",
            "reproduced" if order_ok else "differs",
            "criterion: |dC_m| > |dC_l| > |dC_n| at the peaks",
        )
    )
    t_peak = offset.allocation.peak_fraction
    comps.append(
        Comparison(
            f"{label}: allocation, smallest uniform travel fraction (offset track)",
            "not computed (beyond the paper)",
            f"peak t = {t_peak:.3f}; {offset.allocation.n_infeasible} points beyond full travel",
            float(t_peak) if math.isfinite(t_peak) else float("nan"),
            "n/a",
            "qualitative",
            "all three moments cancelled together by aileron, spoiler, rudder and elevator "
            "(CasADi LP); t > 1 would mean no deflection within full travel suffices",
        )
    )
    figs = [
        ReportFigure(
            f"{stem}fig4_path",
            figure_path(r0, preset.field),
            f"Fig. 4: the 3 deg glide path through the {preset.name} microburst (surrogate "
            f"field, crossing height {r0.path.crossing_height:.0f} m over the centre).",
        ),
        ReportFigure(
            f"{stem}air_data",
            figure_air_data(r0),
            "Air data and body-axis gradients along the paper's path (through the axis).",
        ),
        ReportFigure(
            f"{stem}fig5_moments_axis",
            figure_increments(r0),
            "Fig. 5a-c on the paper's track through the axis: the rolling and yawing changes "
            "vanish to round-off (no lateral gradients in a vertical plane through the axis of "
            "an axisymmetric field).",
        ),
        ReportFigure(
            f"{stem}fig5_moments_offset",
            figure_increments(r1),
            f"Fig. 5a-c on the track offset {worst:.0f} m from the axis (largest roll demand).",
        ),
        ReportFigure(
            f"{stem}fig67_authority",
            figure_authority(offset.authority, r1),
            "Figs. 6-7: percent of roll authority (aileron + spoilers + rudder) and of elevator "
            f"authority, offset track ({worst:.0f} m). Spoiler and rudder powers are "
            "assumptions [A]/[J], see the control-power data file.",
        ),
        ReportFigure(
            f"{stem}allocation",
            figure_allocation(offset.allocation, r1),
            "Beyond the paper: the smallest uniform fraction of every surface's travel that "
            "cancels dC_l, dC_m and dC_n together (CasADi), offset track.",
        ),
        ReportFigure(
            f"{stem}offset_scan",
            _offset_figure(peaks, worst),
            "Peak control authority against the lateral offset of the track (the paper's "
            "path is at 0); the grey line marks the offset used for Figs. 5-7.",
        ),
    ]
    cols, rows = offset.table()
    cols0, rows0 = on_axis.table()
    series = (
        Series(f"{stem}encounter_axis", cols0, rows0),
        Series(f"{stem}encounter_offset", cols, rows),
        Series(f"{stem}offset_scan", ("offset_m", "peak_roll_pct", "peak_elevator_pct"), peaks),
    )
    if preset_rows:
        from aero.wind import PRESETS

        series += (
            Series(
                "preset_ranges",
                (
                    "preset_index (" + ", ".join(f"{i} {n}" for i, n in enumerate(PRESETS)) + ")",
                    "tas_min_kt",
                    "tas_max_kt",
                    "shear_min_per_s",
                    "shear_max_per_s",
                    "alpha_change_min_deg",
                    "alpha_change_max_deg",
                ),
                np.array(preset_rows),
            ),
        )
    return StudyOutput(
        title=f"{label} (Figs. 4-7)",
        text=(
            f"Configuration {aircraft}; preset {preset.name}: {preset.description} "
            f"Path: 3 deg glide slope, 140 kt ground speed, zero Euler angles, "
            f"{r0.n_points} points. Coefficients from the lattice at the still-air "
            f"alpha {math.degrees(r0.alpha0):.1f} deg, applied through alpha C + D."
        ),
        figures=tuple(figs),
        series=series,
        comparisons=tuple(comps),
        notes=_control_notes(offset.authority.controls) + _preset_notes(preset),
        inputs={
            "aircraft": aircraft,
            "preset": preset.name,
            "crossing_height_m": r0.path.crossing_height,
            "offset_m": worst,
            "spacing_m": r0.path.spacing,
        },
    )


def study_encounter(options: ReportOptions, shared: dict) -> StudyOutput:
    """Figs. 4-7 for the chosen configuration (default: wing + stabilizer, the paper's)."""
    return _encounter_output(options, shared, options.aircraft, "Microburst encounter", "")


def study_encounter_fin(options: ReportOptions, shared: dict) -> StudyOutput:
    """Beyond the paper: the same encounter with the vertical fin (twin-jet-fin)."""
    return _encounter_output(
        options, shared, "twin-jet-fin", "Encounter with the fin (beyond the paper)", "fin_"
    )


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


def study_lateral(options: ReportOptions, shared: dict) -> StudyOutput:
    """Baseline, sweeps over dW/dZ (Figs. 9-10), root locus, mode map and levels."""
    from lateral.modemap import mode_map
    from lateral.modes import HQ_CRITERIA
    from lateral.sweep import (
        locus_points,
        mode_changes,
        rank_one_loop,
        root_locus,
        sweep_gradient,
        sweep_values,
    )
    from studies.figures_lateral import (
        plot_eigenvalue_distribution,
        plot_mode_map,
        plot_root_locus,
        plot_spiral_yaw_responses,
    )

    cal, model, coeffs = _lateral_model(options, shared)
    comps = []
    ours = {
        "Dutch roll, real": float(cal.achieved[0]),
        "Dutch roll, imaginary": float(cal.achieved[1]),
        "roll": float(cal.achieved[2]),
        "spiral": float(cal.achieved[3]),
    }
    base = np.sort_complex(cal.base_eigenvalues)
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
    from dataclasses import replace

    C_L_trim = model.mass.mass * model.condition.g / (model.condition.q * model.geometry.S)
    C_L_lattice = float(coeffs.totals[ROWS.index("C_L")])
    lift_ratio = C_L_trim / C_L_lattice
    lifted = sweep(step_fine, source=replace(coeffs, C=coeffs.C * lift_ratio))
    only_wz = sweep(SWEEP_STEPS[0], closure="none")
    loop = rank_one_loop(model, coeffs, gradient="W_Z", closure=CLOSURE)
    points = locus_points(loop)
    gains = fine.values
    loci = root_locus(loop, gains)

    # Fig. 10 statement: aperiodic and oscillatory spiral-yaw roots, stable and unstable.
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

    def _slow_summary(sw):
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

    text_default, _ = _slow_summary(fine)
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
        text, value = _slow_summary(sw)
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
    full = sweep(SWEEP_STEPS[0], terms="aero")
    full_changes = mode_changes(full, model)
    paper_changes = mode_changes(paper_sweep, model)
    k_end = int(np.argmax(np.abs(paper_sweep.values)))
    comps.append(
        Comparison(
            "Beyond the paper: the C_n and C_Y shear terms ('full' set)",
            "not included (rolling-moment terms only)",
            f"Dutch-roll damping change at dW/dZ = {paper_sweep.values[k_end]:+.2f} 1/s: "
            f"{100 * paper_changes.dutch_roll_damping[k_end]:+.1f} % (paper terms), "
            f"{100 * full_changes.dutch_roll_damping[k_end]:+.1f} % (full set)",
            float(100 * full_changes.dutch_roll_damping[k_end]),
            "n/a",
            "qualitative",
            "the yawing-moment and side-force stiffness terms built the same way as C_l_phi, "
            "C_l_psi (docs/theory.md, section 7)",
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
    nx = MAP_POINTS[1] if options.fast else MAP_POINTS[0]
    grid = np.linspace(-0.3, 0.3, nx)
    mm = mode_map(model, coeffs, x_name="W_Z", y_name="W_X", x=grid, y=grid, closure=CLOSURE)

    def sweep_series(stem, sw):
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

    figures = (
        ReportFigure(
            "fig9_responses",
            plot_spiral_yaw_responses(fine),
            "Fig. 9: bank and heading after a 1 deg bank disturbance, at the sweep points with "
            "the most oscillatory and the fastest aperiodic spiral-yaw motion (python-control "
            f"initial responses; closure {CLOSURE!r}).",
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
            "Root locus of the rank-one shear loop over dW/dZ (python-control root_locus_map), "
            "with the exact breakaway points and imaginary-axis crossings.",
        ),
        ReportFigure(
            "mode_map",
            plot_mode_map(mm),
            f"Spiral-yaw mode map over dW/dZ and dW/dX (closure {CLOSURE!r} on dW/dZ), "
            "coloured by mode structure, with the exact boundaries drawn as curves.",
        ),
    )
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
            "trim alpha through the rotation derivatives (docs/theory.md, section 7)."
        ),
        figures=figures,
        series=(
            sweep_series("sweep_paper_step", paper_sweep),
            sweep_series("sweep_fine", fine),
            sweep_series("sweep_wz_only", only_wz),
            sweep_series("sweep_full_terms", full),
            sweep_series("sweep_level_attitude", level),
            sweep_series("sweep_lift_matched", lifted),
            Series(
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
            ),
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


STUDIES = (
    ("coefficients", study_coefficients),
    ("lifting_line", study_lifting_line),
    ("encounter", study_encounter),
    ("encounter_fin", study_encounter_fin),
    ("lateral", study_lateral),
)
