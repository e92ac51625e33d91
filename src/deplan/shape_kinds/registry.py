"""The obstacle shapes: the one list of them.  Each is a description of
:mod:`deplan.shape_kinds.base` in a module of its own; adding a shape is its module,
its compiled distance (:mod:`deplan.kernel`) and a line here."""

from __future__ import annotations

import operator

from deplan.errors import did_you_mean, shown
from deplan.shape_kinds import box, capsule, cylinder, plane, points, sphere
from deplan.shape_kinds.base import ShapeKind

#: every shape, in code order (``KINDS[code].code == code``)
KINDS: tuple[ShapeKind, ...] = (
    sphere.KIND,
    box.KIND,
    capsule.KIND,
    cylinder.KIND,
    plane.KIND,
    points.KIND,
)
assert all(kind.code == code for code, kind in enumerate(KINDS))

#: shape names by code: ``SHAPE_NAMES[BOX] == "box"``
SHAPE_NAMES = tuple(kind.name for kind in KINDS)
#: shape codes by name
SHAPE_CODES = {kind.name: kind.code for kind in KINDS}
SPHERE, BOX, CAPSULE, CYLINDER, PLANE, POINTS = (SHAPE_CODES[k.name] for k in KINDS)
#: the shape of a table that names none (the paper's obstacles are spheres); a scenario
#: writes it without ``shape``, and always with its velocity
DEFAULT_SHAPE = sphere.KIND.name
#: the shapes whose ``dims`` row is the whole shape (all but the point cloud)
FIXED_SIZE = tuple(k.code for k in KINDS if k is not points.KIND)


def kind_of(shape: str | int) -> ShapeKind:
    """The description of a shape, by name or by code; ValueError when there is none."""
    if isinstance(shape, str):
        code = SHAPE_CODES.get(shape, -1)
    else:
        try:
            code = operator.index(shape)
        except TypeError:
            code = -1
    if not 0 <= code < len(KINDS):
        raise ValueError(f"unknown obstacle shape {shown(shape)}")
    return KINDS[code]


def shape_problem(shape: object) -> str | None:
    """``shape = ...: expected one of ...`` (with a near miss), or None."""
    if isinstance(shape, str) and shape in SHAPE_CODES:
        return None
    hint = did_you_mean(shape, list(SHAPE_NAMES)) if isinstance(shape, str) else ""
    names = ", ".join(repr(n) for n in SHAPE_NAMES)
    return f"shape = {shown(shape)}: expected one of {names}{hint}"
