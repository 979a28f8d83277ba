"""Machine-readable output: numpy arrays and dataclass fields to plain JSON."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np


def to_plain(value: Any) -> Any:
    """Convert numpy arrays and scalars (recursively) to JSON-compatible Python values.

    Non-finite floats become ``None`` so that the output is strict JSON.
    """
    if isinstance(value, dict):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_plain(value.tolist())
    if isinstance(value, np.generic):
        return to_plain(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return value


def dumps(value: Any) -> str:
    """One strict-JSON document (indent 2)."""
    return json.dumps(to_plain(value), indent=2, allow_nan=False)
