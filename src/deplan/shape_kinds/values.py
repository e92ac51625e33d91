"""Reading the numbers of an obstacle given in Python or parsed from a file: 3-vectors,
lists of numbers, positive numbers; a failure is ``None`` (the caller says what is wrong)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from deplan.errors import shown
from deplan.schema import is_finite


def vector3(value: object) -> np.ndarray | None:
    """``value`` as a float 3-vector, or None when it is not three numbers (an int too large
    for a float becomes inf, so that the caller reports it as not finite)."""
    array = floats(value)
    return array if array is not None and array.shape == (3,) else None


def floats(value: object) -> np.ndarray | None:
    """``value`` (a list, tuple or array of numbers, nested or not) as a float array, or None
    when it is not numbers (strings, booleans, None and ragged lists are not)."""
    if isinstance(value, (str, bytes, bool)) or value is None:
        return None
    if isinstance(value, np.ndarray):
        if value.dtype == bool or not np.issubdtype(value.dtype, np.number):
            return None
        return value.astype(float)
    if not isinstance(value, Sequence) or not _all_numbers(value):
        return None
    try:
        return np.array(value, dtype=float)
    except OverflowError:  # an int too large for a float: numbers, but not finite
        return _overflowed(value)
    except (TypeError, ValueError):  # ragged
        return None


def _all_numbers(value: Sequence) -> bool:
    for item in value:
        if isinstance(item, (list, tuple, np.ndarray)):
            if not _all_numbers(item):
                return False
        elif isinstance(item, bool) or not isinstance(item, (int, float, np.integer, np.floating)):
            return False
    return True


def _overflowed(value: Sequence) -> np.ndarray | None:
    def clean(v):
        if isinstance(v, (list, tuple, np.ndarray)):
            return [clean(x) for x in v]
        return v if is_finite(v) else np.inf

    try:
        return np.array(clean(value), dtype=float)
    except (TypeError, ValueError):
        return None


def positive(value: object) -> bool:
    """Whether ``value`` is a finite number > 0 (not a boolean)."""
    return (
        not isinstance(value, bool)
        and isinstance(value, (int, float, np.integer, np.floating))
        and is_finite(value)
        and value > 0
    )


def shown_value(value: object) -> str:
    """``value`` for a one-line message (arrays shown as lists)."""
    return shown(value.tolist() if isinstance(value, np.ndarray) else value)
