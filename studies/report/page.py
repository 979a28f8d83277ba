"""The report: every study on the built-in defaults, one self-contained HTML page.

``build_report`` runs the studies of :mod:`studies.report.sections` in order, each of which
returns a :class:`StudyOutput` (figures, CSV series, paper-vs-project comparisons). The page,
the PNG and CSV files and ``manifest.json`` are written into a temporary folder beside the
target and moved into place only when everything succeeded, so a failed run never leaves a
half-written report that looks complete.
"""

from __future__ import annotations

import base64
import csv
import hashlib
import html
import io
import json
import os
import platform
import shutil
import tempfile
import time
from collections.abc import Sequence
from importlib import metadata, resources
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from aero.errors import StudyError
from studies.report.content import (
    ReportOptions,
    ReportResult,
    Series,
    Study,
    StudyOutput,
)

#: Data files whose hashes go into the manifest: (package, file name pattern).
DATA_PACKAGES = ("aero", "lateral", "studies")


def _png_bytes(fig: Figure) -> bytes:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    return buf.getvalue()


def _write_csv(path: Path, series: Series) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(series.columns)
        for row in series.rows:
            writer.writerow([repr(float(v)) for v in row])


def data_file_hashes() -> dict[str, str]:
    """sha256 of every shipped input data file, keyed by package/file."""
    out: dict[str, str] = {}
    for pkg in DATA_PACKAGES:
        root = resources.files(pkg) / "data"
        if not root.is_dir():
            continue
        for entry in sorted(root.iterdir(), key=lambda e: e.name):
            if entry.is_file():
                out[f"{pkg}/data/{entry.name}"] = hashlib.sha256(entry.read_bytes()).hexdigest()
    return out


def versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for dist in ("windshear", "numpy", "scipy", "control", "casadi", "matplotlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def _show(value) -> str:
    """An input value for the page: floats to 6 significant figures."""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def render_html(studies: Sequence[StudyOutput], figures_png: dict[str, bytes], opts) -> str:
    """The self-contained page: figures inlined as base64 PNG, the comparison table."""
    esc = html.escape
    fast_note = " (fast: coarse lattice and sweeps)" if opts.fast else ""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>windshear report: Vicroy (1989) reproduced</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
        "line-height:1.45}table{border-collapse:collapse;font-size:0.9em}"
        "td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top}"
        "th{background:#eee}figure{margin:1.5em 0}img{max-width:100%;height:auto}"
        "figcaption{font-size:0.9em;color:#333}.reproduced{color:#060}"
        ".differs{color:#a40}.qualitative{color:#045}.by-construction{color:#555}"
        "</style></head><body>",
        "<h1>Effect of spatial wind gradients on airplane aerodynamics: reproduction</h1>",
        "<p>D. D. Vicroy, J. Aircraft, 1989, reproduced by the <code>windshear</code> toolkit. "
        f"Aircraft <code>{esc(opts.aircraft)}</code>, microburst preset "
        f"<code>{esc(opts.preset)}</code>{fast_note}."
        " Every number below was computed by this run; the paper's are quoted beside them.</p>",
        "<h2>Paper vs this project</h2>",
        "<p>Sections: "
        + " | ".join(
            f'<a href="#study-{i}">{esc(study.title)}</a>' for i, study in enumerate(studies)
        )
        + "</p>",
        '<table id="comparison"><tr><th>item</th><th>paper</th><th>this project</th>'
        "<th>difference</th><th>verdict</th><th>reason</th></tr>",
    ]
    for study in studies:
        for c in study.comparisons:
            parts.append(
                f"<tr><td>{esc(c.item)}</td><td>{esc(c.paper)}</td>"
                f'<td data-value="{c.value!r}">{esc(c.ours)}</td><td>{esc(c.difference)}</td>'
                f'<td class="{c.verdict.replace(" ", "-")}">{c.verdict}</td>'
                f"<td>{esc(c.reason)}</td></tr>"
            )
    parts.append("</table>")
    for i, study in enumerate(studies):
        parts.append(f'<h2 id="study-{i}">{esc(study.title)}</h2><p>{esc(study.text)}</p>')
        if study.notes:
            items = "".join(f"<li>{esc(n)}</li>" for n in study.notes)
            parts.append(
                f"<p><small>Assumptions and data status:</small></p><ul><small>{items}</small></ul>"
            )
        if study.inputs:
            items = "; ".join(f"{esc(str(k))} = {esc(_show(v))}" for k, v in study.inputs.items())
            parts.append(f"<p><small>Inputs: {items}</small></p>")
        for fig in study.figures:
            data = base64.b64encode(figures_png[fig.stem]).decode("ascii")
            parts.append(
                f'<figure id="{esc(fig.stem)}"><img alt="{esc(fig.stem)}" '
                f'src="data:image/png;base64,{data}"><figcaption>{esc(fig.caption)} '
                f'(<a href="{esc(fig.stem)}.png">PNG</a>)</figcaption></figure>'
            )
        if study.series:
            links = ", ".join(
                f'<a href="{esc(s.stem)}.csv">{esc(s.stem)}.csv</a>' for s in study.series
            )
            parts.append(f"<p><small>Data: {links}</small></p>")
    parts.append("</body></html>")
    return "\n".join(parts)


#: Key written into every manifest, so that a later run knows the folder is a report it may
#: replace (and refuses to replace any other folder).
MANIFEST_MARKER = "windshear_report"


def _is_replaceable(folder: Path) -> bool:
    """True if ``folder`` is empty or holds a report written by this module."""
    entries = list(folder.iterdir())
    if not entries:
        return True
    manifest = folder / "manifest.json"
    if not manifest.is_file():
        return False
    try:
        return bool(json.loads(manifest.read_text(encoding="utf-8")).get(MANIFEST_MARKER))
    except (OSError, ValueError, AttributeError):
        return False


def _prepare_target(out_dir: Path) -> Path:
    out_dir = Path(out_dir).absolute()
    parent = out_dir.parent
    if out_dir.exists() and not out_dir.is_dir():
        raise StudyError(f"--out {out_dir} exists and is not a folder")
    if out_dir.is_dir() and not _is_replaceable(out_dir):
        raise StudyError(
            f"--out {out_dir} exists and is not a windshear report (no manifest.json from an "
            "earlier run): choose a new or empty folder, nothing was written"
        )
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise StudyError(f"cannot create the parent folder of --out {out_dir}: {exc}") from exc
    if not os.access(parent, os.W_OK):
        raise StudyError(f"--out {out_dir}: the folder {parent} is not writable")
    return out_dir


def build_report(
    out_dir,
    *,
    options: ReportOptions | None = None,
    studies: Sequence[tuple[str, Study]] | None = None,
    progress: bool = True,
) -> ReportResult:
    """Run the studies and write the report to ``out_dir`` (atomically).

    Parameters
    ----------
    out_dir : path
        Target folder; replaced as a whole when the new report is complete.
    options : ReportOptions
    studies : sequence of (name, callable), optional
        Defaults to :data:`studies.report.sections.STUDIES`. Each callable takes the
        options and a shared dict (results of earlier studies, keyed by study name) and
        returns a StudyOutput.
    progress : bool
        Show a progress bar on the terminal (stderr).

    Returns
    -------
    ReportResult
    """
    from tqdm import tqdm

    if options is None:
        options = ReportOptions()
    if studies is None:
        from studies.report.sections import STUDIES

        studies = STUDIES
    target = _prepare_target(Path(out_dir))
    try:
        # Made first, so that an unwritable target fails before any study runs.
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
    except OSError as exc:
        raise StudyError(f"--out {target}: cannot write beside it ({exc})") from exc
    shared: dict = {}
    outputs: list[StudyOutput] = []
    wall: dict[str, float] = {}
    try:
        started = time.perf_counter()
        bar = tqdm(studies, desc="windshear report", unit="study", disable=not progress)
        for name, study in bar:
            bar.set_postfix_str(name)
            t0 = time.perf_counter()
            outputs.append(study(options, shared))
            wall[name] = time.perf_counter() - t0
        bar.close()
        wall["total"] = time.perf_counter() - started
        pngs: dict[str, bytes] = {}
        for study in outputs:
            for fig in study.figures:
                if fig.stem in pngs:
                    raise StudyError(f"two figures share the file name {fig.stem!r}")
                pngs[fig.stem] = _png_bytes(fig.figure)
                (tmp / f"{fig.stem}.png").write_bytes(pngs[fig.stem])
            for series in study.series:
                _write_csv(tmp / f"{series.stem}.csv", series)
        (tmp / "index.html").write_text(render_html(outputs, pngs, options), encoding="utf-8")
        wall["writing"] = time.perf_counter() - started - wall["total"]
        wall["total"] += wall["writing"]
        manifest = {
            MANIFEST_MARKER: True,
            "versions": versions(),
            "inputs": {
                "aircraft": options.aircraft,
                "preset": options.preset,
                "fast": options.fast,
                **{s.title: s.inputs for s in outputs if s.inputs},
            },
            "wall_time_s": wall,
            "data_files_sha256": data_file_hashes(),
            "comparisons": [c.__dict__ for s in outputs for c in s.comparisons],
        }
        (tmp / "manifest.json").write_text(
            json.dumps(manifest, indent=2, default=float), encoding="utf-8"
        )
        old = None
        if target.exists():
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            target.rename(old)
        try:
            tmp.rename(target)
        except OSError:
            if old is not None:
                old.rename(target)  # put the previous report back, untouched
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ReportResult(path=target / "index.html", studies=tuple(outputs), wall_times=wall)
