"""`windshear simulate`: the interface other tools read, bad input, nothing lost."""

from __future__ import annotations

import csv
import json
import sys
import types

import pytest

from studies.cli import main


def _run(capsys, *argv):
    code = main(["simulate", "--no-progress", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_json_interface(capsys):
    code, out, err = _run(capsys, "--duration", "5", "--terms", "none", "full", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert [r["terms"] for r in doc["runs"]] == ["none", "full"]
    for r in doc["runs"]:
        for key in (
            "peak_bank_deg",
            "peak_sideslip_deg",
            "peak_glide_path_deviation_m",
            "min_airspeed_kt",
            "trim_residual",
        ):
            assert isinstance(r[key], float)
        assert set(r["peak_control_fraction"]) == {"aileron", "elevator", "rudder", "throttle"}
        assert r["trim_residual"] < 1e-9
        assert r["duration_s"] == pytest.approx(5.0)
    assert doc["differences_from_none"][0]["terms"] == "full"
    assert any("'aero' and 'full' are the same run" in n for n in doc["notes"])


def test_text_output_has_every_term_set(capsys):
    code, out, _ = _run(capsys, "--duration", "2")
    assert code == 0
    header = next(line for line in out.splitlines() if line.startswith("terms"))
    assert header.split()[1:] == ["none", "paper", "aero", "full"]
    assert "gradient terms minus none" in out


def test_stop_keeps_the_histories_and_exits_2(capsys, tmp_path):
    out_dir = tmp_path / "run"
    code, out, err = _run(
        capsys, "--preset", "elliptical", "--terms", "none", "--out", str(out_dir), "--json"
    )
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("windshear: error: the angle of attack")
    assert "at t = " in lines[0] and "position X = " in lines[0]
    doc = json.loads(out)
    assert doc["runs"][0]["completed"] is False
    with open(out_dir / "simulation_none.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    # header + one row per sample flown, up to the sample that left the range
    flown = doc["runs"][0]["duration_s"]
    assert len(rows) - 1 == round(flown / 0.01) + 1
    assert (out_dir / "simulation_path.png").stat().st_size > 1000


def test_out_refuses_a_folder_of_the_user(capsys, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    code, _, err = _run(capsys, "--duration", "1", "--out", str(tmp_path))
    assert code == 2 and "not empty" in err
    assert (tmp_path / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--dt", "0"], "--dt must be > 0"),
        (["--duration", "-3"], "--duration must be > 0"),
        (["--preset", "nope"], "unknown wind preset"),
        (["--simulator", "jsbsim", "--terms", "paper"], "all or none"),
        (["--wind", "x.npz"], "needs --crossing-height"),
    ],
)
def test_bad_input_one_line(capsys, argv, message):
    code, _, err = _run(capsys, *argv)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and message in err


def test_optimal_hook_calls_studies_ocp(capsys, monkeypatch):
    fake = types.ModuleType("studies.ocp")
    seen = {}

    def optimal_section(study, args):
        seen["terms"] = study.terms
        return {"peak_fraction": {"none": 0.5}, "solver": "test", "iterations": 1}

    fake.optimal_section = optimal_section
    monkeypatch.setitem(sys.modules, "studies.ocp", fake)
    monkeypatch.setattr("importlib.util.find_spec", lambda name: object())
    code, out, err = _run(capsys, "--duration", "1", "--terms", "none", "--optimal", "--json")
    assert code == 0, err
    assert json.loads(out)["ocp"]["solver"] == "test" and seen["terms"] == ("none",)


def test_optimal_without_studies_ocp(capsys, monkeypatch):
    monkeypatch.setattr("importlib.util.find_spec", lambda name: None)
    monkeypatch.delitem(sys.modules, "studies.ocp", raising=False)
    code, _, err = _run(capsys, "--duration", "1", "--terms", "none", "--optimal")
    assert code == 2 and "studies.ocp" in err
