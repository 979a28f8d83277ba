"""JSON output: rounding of float noise, integers as integers, strict JSON, readable layout."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from studies.cli.jsonout import SIGNIFICANT_DIGITS, dumps, round_significant, to_plain


def test_float_noise_is_removed_and_negative_zero_is_zero():
    doc = json.loads(dumps({"alpha_deg": 3.0000000000000004, "z": -0.0, "a": np.array([-0.0])}))
    assert doc == {"alpha_deg": 3.0, "z": 0.0, "a": [0.0]}
    assert "-0" not in dumps({"z": -0.0, "a": np.array([-0.0, 0.1 + 0.2])})
    assert json.loads(dumps(np.array([0.1 + 0.2]))) == [0.3]


def test_vectorised_rounding_agrees_with_pythons_decimal_formatting():
    # The reference is Python's own correctly rounded decimal formatting ("%.15g"); the
    # vectorised scaling (x * 10**k is itself rounded, with an error up to a sixteenth of
    # the last kept digit at 15 digits) may differ from it by one unit of that digit.
    rng = np.random.default_rng(20261216)
    x = rng.standard_normal(20_000) * 10.0 ** rng.integers(-30, 30, 20_000)
    ours = round_significant(x)
    ref = np.array([float(f"{v:.{SIGNIFICANT_DIGITS}g}") for v in x])
    unit = 10.0 ** (np.floor(np.log10(np.abs(x))) - (SIGNIFICANT_DIGITS - 1))
    # One unit of the last digit, plus the spacing of the doubles on either side (the two
    # results are each the double nearest to a decimal, not the decimal).
    assert np.all(np.abs(ours - ref) <= unit + 2 * np.spacing(np.abs(x)))
    # Mostly the same double: a near-tie within the scaling error is a fraction ~1/8.
    assert np.mean(ours == ref) > 0.8
    # Never more than 15 significant digits in the shortest form: the noise is gone.
    mantissas = (repr(float(v)).split("e")[0] for v in ours)
    digits = [len(m.replace("-", "").replace(".", "").strip("0")) for m in mantissas]
    assert max(digits) <= SIGNIFICANT_DIGITS


@pytest.mark.parametrize("v", [1e-320, 5e-324, 1.7976931348623157e308, 1e-15, 123456.0])
def test_extreme_magnitudes_round_like_the_decimal_string(v):
    assert round_significant(np.array([v]))[0] == float(f"{v:.{SIGNIFICANT_DIGITS}g}")


def test_integers_stay_integers_and_non_finite_is_null():
    doc = json.loads(
        dumps(
            {
                "count": np.int64(3),
                "counts": np.array([1, 2], dtype=np.int32),
                "flags": np.array([True, False]),
                "x": np.array([1.5, np.nan, np.inf]),
                "y": float("nan"),
                "c": np.array([1 + 2j]),
            }
        )
    )
    assert doc["count"] == 3 and isinstance(doc["count"], int)
    assert doc["counts"] == [1, 2] and all(isinstance(v, int) for v in doc["counts"])
    assert doc["flags"] == [True, False]
    assert doc["x"] == [1.5, None, None] and doc["y"] is None
    assert doc["c"] == [[1.0, 2.0]]


def test_layout_indents_objects_and_keeps_arrays_on_one_line():
    text = dumps({"a": {"b": np.arange(3)}, "m": np.eye(2), "pts": [{"v": 1.0}, {"v": 2.0}]})
    lines = text.splitlines()
    assert '    "b": [0, 1, 2]' in lines
    assert '  "m": [[1.0, 0.0], [0.0, 1.0]],' in lines
    assert json.loads(text)["pts"] == [{"v": 1.0}, {"v": 2.0}]


def test_to_plain_output_is_strict_json():
    plain = to_plain({"x": np.array([np.nan]), "y": math.inf})
    json.dumps(plain, allow_nan=False)  # raises on NaN or inf


@pytest.mark.parametrize(("n", "text"), [(0, "0 points"), (1, "1 point"), (2, "2 points")])
def test_counts_take_the_right_number(n, text):
    from studies.report.common import counted

    assert counted(n, "point") == text
