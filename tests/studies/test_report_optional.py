"""The report on the README's plain install: sections that need an optional extra say so.

`pip install . && windshear report` must work without the campaign extra (xarray, zarr,
threadpoolctl) and without JSBSim; those sections then state the extra to install instead of
failing (the campaign appendix failed with ModuleNotFoundError before).
"""

from __future__ import annotations

import importlib.util
import math
import sys

from studies.report.content import ReportOptions


def test_campaign_appendix_names_the_missing_extra(monkeypatch):
    from studies.report import campaign

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "zarr" else real(name, *a)
    )
    out = campaign.study_campaign(ReportOptions(fast=True), {})
    assert not out.figures and len(out.comparisons) == 1
    row = out.comparisons[0]
    assert "zarr not installed" in row.ours and "windshear[campaign]" in row.reason
    assert math.isnan(row.value) and row.verdict == "qualitative"


def test_jsbsim_row_names_the_missing_extra(monkeypatch):
    from studies.report import simulation

    monkeypatch.setitem(sys.modules, "jsbsim", None)  # import jsbsim -> ImportError
    flights = simulation._jsbsim_flights("vicroy", 300.0)
    assert flights is None  # nothing flown
    row = simulation._jsbsim_row("vicroy", 300.0, [], flights)
    assert "JSBSim not installed" in row.ours and "windshear[jsbsim]" in row.ours
    assert row.verdict == "qualitative"
