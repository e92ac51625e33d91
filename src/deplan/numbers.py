"""Small number helpers shared by every layer (no deplan imports)."""

from __future__ import annotations

import math


def finite_or_none(value: float | None) -> float | None:
    """``float(value)``, or None when ``value`` is None, NaN or infinite: a number fit for
    JSON, where a missing or unbounded figure reads ``null``."""
    return None if value is None or not math.isfinite(value) else float(value)
