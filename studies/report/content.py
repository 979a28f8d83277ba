"""What a study hands to the report: figures, CSV series, comparisons with the paper.

The data types of the report, shared by the study modules (``studies.report.<study>``) and
the page (:mod:`studies.report.page`). This module imports neither, so the imports of the
report point one way: content <- studies <- page.
"""

from __future__ import annotations

import csv
import functools
import io
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from aero.errors import StudyError

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(frozen=True)
class ReportFigure:
    """One figure of the report: a matplotlib Figure, its file stem and caption."""

    stem: str
    figure: Figure
    caption: str


@dataclass(frozen=True)
class Series:
    """A table of numbers written as ``<stem>.csv``: column names and rows."""

    stem: str
    columns: tuple[str, ...]
    rows: np.ndarray

    def __post_init__(self):
        rows = np.atleast_2d(np.asarray(self.rows, dtype=np.float64))
        if rows.shape[1] != len(self.columns):
            raise StudyError(
                f"series {self.stem!r}: {rows.shape[1]} columns of data, {len(self.columns)} names"
            )
        rows.setflags(write=False)
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "columns", tuple(self.columns))

    @functools.cached_property
    def csv(self) -> str:
        """The series as CSV text: a header row, then ``repr`` of every float (round-trip
        exact), rows ended as :mod:`csv` ends them. Kept once made, so that a study's process
        can format its tables while the others still compute (the text travels with the
        series)."""
        buf = io.StringIO(newline="")
        csv.writer(buf).writerow(self.columns)
        # numbers need no quoting; tolist converts all floats in one call (the mode map's
        # 160k rows: 0.35 s instead of 0.5 s)
        buf.write("".join(",".join(map(repr, row)) + "\r\n" for row in self.rows.tolist()))
        return buf.getvalue()


def format_tables(series) -> None:
    """Make (and keep) the CSV text of each series now (:attr:`Series.csv`): in the process
    that made them, while the others still compute, not in the report's last step."""
    for s in series:
        _ = s.csv


#: Verdicts of the comparison table.
VERDICTS: tuple[str, ...] = (
    "reproduced",
    "by construction",
    "differs",
    "qualitative",
    "not applicable",  # a row about the paper's airplane in the report of another airplane
)


@dataclass(frozen=True)
class Comparison:
    """One row of the "paper vs this project" table.

    ``paper`` is the paper's statement as text (it may be a range or a sentence), ``ours``
    the computed value(s) as text, ``value`` the main computed number (for parsing back),
    ``difference`` text, ``verdict`` one of :data:`VERDICTS` ("by construction": the
    agreement holds because an input was calibrated or fitted to the paper's number), and
    ``reason`` why.
    """

    item: str
    paper: str
    ours: str
    value: float
    difference: str
    verdict: str
    reason: str

    def __post_init__(self):
        object.__setattr__(self, "value", float(self.value))
        if self.verdict not in VERDICTS:
            raise StudyError(f"verdict must be one of {', '.join(VERDICTS)}, got {self.verdict!r}")


@dataclass(frozen=True)
class StudyOutput:
    """What one study contributes to the report."""

    title: str
    text: str
    figures: tuple[ReportFigure, ...] = ()
    series: tuple[Series, ...] = ()
    comparisons: tuple[Comparison, ...] = ()
    inputs: dict = field(default_factory=dict)
    #: Assumptions and data status lines, shown as a list under the study's text.
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class ReportOptions:
    """Inputs of a report run (recorded in the manifest)."""

    aircraft: str = "twin-jet"
    preset: str = "vicroy"
    fast: bool = False


@dataclass(frozen=True)
class ReportResult:
    """Where the report went and what it holds."""

    path: Path
    studies: tuple[StudyOutput, ...]
    wall_times: dict


Study = Callable[[ReportOptions, dict], StudyOutput]
