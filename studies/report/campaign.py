"""Appendix: a worked campaign (issue "campaigns"), small enough for the report's budget.

A Latin hypercube over the crossing height and the track offset, for two microbursts (the
axisymmetric vicroy surrogate and the elliptical cell) and the paper's configuration, run
serially into a Zarr store in a temporary folder (the full campaign machinery: spec,
design, chunks, store, summary). The user guide and ``docs/campaigns.md`` document the
command and a larger campaign with its run time.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from studies.report.content import Comparison, ReportFigure, Series, StudyOutput

#: The appendix campaign (the same form as docs/examples/campaign-small.toml).
SPEC = {
    "campaign": {
        "design": "lhs",
        "samples": 24,
        "seed": 20261216,
        "spacing_m": 50.0,
        "chunk_size": 6,
    },
    "lattice": {"n_chord": 4, "n_span": 12},
    "parameters": {
        "aircraft": {"value": "twin-jet"},
        "preset": {"values": ["vicroy", "elliptical"]},
        "crossing_height_m": {"range": [250.0, 650.0]},
        "lateral_offset_m": {"range": [0.0, 800.0]},
    },
}
#: Authority shares the exceedance rows report [%].
THRESHOLDS = (9.0, 21.0)


def _missing_extra() -> str | None:
    """The first package of the optional campaign extra that is not installed, or None."""
    import importlib.util

    for name in ("xarray", "zarr", "threadpoolctl"):
        if importlib.util.find_spec(name) is None:
            return name
    return None


def study_campaign(options, shared: dict) -> StudyOutput:
    """The appendix campaign: distributions, exceedance and the worst case's replay."""
    missing = _missing_extra()
    if missing is not None:
        return StudyOutput(
            title="Appendix: a worked campaign",
            text=(
                f"Not run: the campaign engine needs the optional campaign extra ({missing} "
                "is not installed): pip install 'windshear[campaign]' and run the report again."
            ),
            comparisons=(
                Comparison(
                    "Campaign appendix",
                    "(beyond the paper: one encounter only)",
                    f"not run ({missing} not installed)",
                    float("nan"),
                    "n/a",
                    "qualitative",
                    "optional extra: pip install 'windshear[campaign]'",
                ),
            ),
        )
    from studies.campaign import open_results, parse_spec, run_campaign
    from studies.campaign.analysis import summarise, worst_cases
    from studies.campaign.figures import figure_exceedance, figure_f_factor_authority

    spec_data = {k: dict(v) for k, v in SPEC.items()}
    if options.fast:
        spec_data["campaign"] = {**spec_data["campaign"], "samples": 12}
    spec = parse_spec(spec_data, source="report appendix")
    with tempfile.TemporaryDirectory() as tmp:
        store = Path(tmp) / "appendix.zarr"
        run = run_campaign(spec, store, serial=True, progress=False)
        ds = open_results(store).load()
    stats = {s.name: s for s in summarise(ds)}
    roll = np.asarray(ds["peak_roll_authority_pct"].values, dtype=float)
    elev = np.asarray(ds["peak_elevator_authority_pct"].values, dtype=float)
    worst = worst_cases(ds, spec, "peak_allocation_fraction", n=1)
    comps = [
        Comparison(
            f"Campaign appendix: share of {run.n_cases} cases whose shear moments need more "
            f"than {THRESHOLDS[0]:g} % of roll / {THRESHOLDS[1]:g} % of elevator authority",
            "(beyond the paper: one encounter only)",
            f"roll {100 * np.mean(roll > THRESHOLDS[0]):.0f} %, elevator "
            f"{100 * np.mean(elev > THRESHOLDS[1]):.0f} %; peak roll {np.nanmax(roll):.1f} %, "
            f"peak elevator {np.nanmax(elev):.1f} %",
            float(np.nanmax(roll)),
            "n/a",
            "qualitative",
            "Latin hypercube over the crossing height 250-650 m and the track offset 0-800 m, "
            "for the vicroy surrogate and the elliptical (non-axisymmetric) cell, twin-jet, "
            "coarse lattice "
            f"(4 x 12); serial run of {run.elapsed:.1f} s; worst case replayed by: "
            + (worst[0].command if worst else "none"),
        )
    ]
    names = [
        n
        for n in (
            "peak_roll_authority_pct",
            "peak_elevator_authority_pct",
            "peak_f_factor_1km",
            "peak_allocation_fraction",
        )
        if n in stats
    ]
    table = np.array(
        [
            [i, stats[n].min, stats[n].mean, stats[n].max, *stats[n].quantiles]
            for i, n in enumerate(names)
        ]
    )
    quantile_cols = tuple(f"q{j}" for j in range(len(stats[names[0]].quantiles)))
    return StudyOutput(
        title="Appendix: a worked campaign",
        text=(
            f"{run.n_cases} encounters of a Latin-hypercube design (seed "
            f"{spec_data['campaign']['seed']}), computed with the campaign engine "
            "(windshear campaign), serially, into a Zarr store; summary rows in order: "
            + ", ".join(f"{i}: {n}" for i, n in enumerate(names))
            + ". The command line runs the same on Dask (see the campaign documentation)."
        ),
        figures=(
            ReportFigure(
                "campaign_exceedance",
                figure_exceedance(ds),
                "Appendix campaign: exceedance of the authority measures over the "
                "cases (share of cases above each value).",
            ),
            ReportFigure(
                "campaign_f_factor",
                figure_f_factor_authority(ds),
                "Appendix campaign: authority against the 1-km F-factor of each case, "
                "with the 0.105 alert level.",
            ),
        ),
        series=(
            Series("campaign_summary", ("metric", "min", "mean", "max", *quantile_cols), table),
        ),
        comparisons=tuple(comps),
        inputs={"samples": spec_data["campaign"]["samples"], "seed": spec_data["campaign"]["seed"]},
        notes=(
            "the campaign's spec, design and store: studies.campaign; a larger campaign "
            "and its run time: the campaign documentation",
        ),
    )
