"""Campaigns: thousands of encounters over a designed set of cases, on Dask.

Stages: a TOML spec (:mod:`studies.campaign.spec`) -> the design table of cases
(parameters of :mod:`studies.campaign.parameters`) -> per case the metrics of
:mod:`studies.campaign.metrics`, computed serially or on dask.distributed
(:mod:`studies.campaign.runner`) -> an xarray Dataset in a Zarr store written chunk by
chunk (:mod:`studies.campaign.store`) -> statistics, worst cases and figures
(:mod:`studies.campaign.analysis`, :mod:`studies.campaign.figures`).

Dask, xarray and zarr are the optional extra ``windshear[campaign]``; they are imported
only when a campaign runs or a store is opened.
"""

from studies.campaign.metrics import METRICS, PENDING, CaseRun, Metric
from studies.campaign.parameters import PARAMETERS, CaseSetup, Parameter, case_setup
from studies.campaign.runner import CampaignRun, run_campaign
from studies.campaign.spec import CampaignSpec, Design, build_design, load_spec, parse_spec
from studies.campaign.store import open_results

__all__ = [
    "METRICS",
    "PARAMETERS",
    "PENDING",
    "CampaignRun",
    "CampaignSpec",
    "CaseRun",
    "CaseSetup",
    "Design",
    "Metric",
    "Parameter",
    "build_design",
    "case_setup",
    "load_spec",
    "open_results",
    "parse_spec",
    "run_campaign",
]
