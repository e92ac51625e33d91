"""COLLADA text made smaller for the offline page, without a visible change.

A ``.dae`` keeps its vertices, normals and texture coordinates as ``<float_array>`` text,
often to eight significant digits: the UR5's meshes make a 10 MB page, most of it these
numbers.  :func:`compact_dae` writes each array's numbers to a fixed number of decimals,
chosen so that the rounding error is at most :data:`RELATIVE` of the array's largest
magnitude (1e-3: at most 0.2 mm on a 0.2 m link, a fifth of a pixel when a metre spans
1000 pixels; normals to 1e-3 of their unit length), drops the zeros that say nothing
(``0.500`` -> ``0.5``, ``-0.000`` -> ``0``), and collapses runs of whitespace in index
lists (``<p>``, ``<vcount>``).  Everything else of the file is left as it is; the meshes
are drawn only (collisions use the capsules).
"""

from __future__ import annotations

import math
import re

#: the largest rounding error of a number, as a fraction of its array's largest magnitude
RELATIVE = 1e-3

_FLOATS = re.compile(r"(<float_array\b[^>]*>)([^<]*)(</float_array>)")
_INDICES = re.compile(r"(<(p|vcount)>)([^<]*)(</\2>)")


def _number(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _floats(match: re.Match) -> str:
    words = match.group(2).split()
    try:
        values = [float(w) for w in words]
    except ValueError:  # not plain numbers: left alone
        return match.group(0)
    largest = max((abs(v) for v in values if math.isfinite(v)), default=0.0)
    if largest == 0.0 or not all(math.isfinite(v) for v in values):
        return match.group(1) + " ".join(words) + match.group(3)
    # a rounding error of half a unit of the last decimal, at most RELATIVE of the largest
    decimals = max(0, math.ceil(-math.log10(2.0 * RELATIVE * largest)))
    return match.group(1) + " ".join(_number(v, decimals) for v in values) + match.group(3)


def compact_dae(text: str) -> str:
    """``text`` (a COLLADA document) with its float arrays rounded and its index lists'
    whitespace collapsed (the module's notes)."""
    text = _FLOATS.sub(_floats, text)
    return _INDICES.sub(lambda m: m.group(1) + " ".join(m.group(3).split()) + m.group(4), text)
