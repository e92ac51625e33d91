"""The obstacle shapes: the one list of them, found in this package.  Each is a
description of :mod:`deplan.shape_kinds.base` in a module of its own that holds it as
``KIND``, with a code of its own (0, 1, 2, ... in order); adding a shape is its module,
its compiled distance (:mod:`deplan.kernel`) and its branch in the kernel's dispatch
(:func:`deplan.kernel.shape_distance.shape_clearance`)."""

from __future__ import annotations

import importlib
import operator
import pkgutil

from deplan import shape_kinds
from deplan.errors import did_you_mean, shown
from deplan.shape_kinds.base import ShapeKind


def discover(package=shape_kinds) -> tuple[ShapeKind, ...]:
    """The shape descriptions of ``package``'s modules (each module's ``KIND``), in code
    order; ValueError when two share a code or the codes leave a gap."""
    found = []
    for module in pkgutil.iter_modules(package.__path__):
        kind = getattr(importlib.import_module(f"{package.__name__}.{module.name}"), "KIND", None)
        if isinstance(kind, ShapeKind):
            found.append(kind)
    found.sort(key=lambda k: k.code)
    codes = [k.code for k in found]
    if codes != list(range(len(found))):
        named = ", ".join(f"{k.name} = {k.code}" for k in found)
        raise ValueError(f"shape codes must be 0, 1, 2, ... each once; found {named}")
    return tuple(found)


#: every shape, in code order (``KINDS[code].code == code``)
KINDS: tuple[ShapeKind, ...] = discover()

#: shape names by code: ``SHAPE_NAMES[BOX] == "box"``
SHAPE_NAMES = tuple(kind.name for kind in KINDS)
#: shape codes by name
SHAPE_CODES = {kind.name: kind.code for kind in KINDS}
#: the codes the kernel's dispatch and the planes' special cases name (a new shape's
#: dispatch branch names its own: ``SHAPE_CODES["mesh"]``)
SPHERE, BOX, CAPSULE, CYLINDER, PLANE, POINTS = (
    SHAPE_CODES[name] for name in ("sphere", "box", "capsule", "cylinder", "plane", "points")
)
#: the shape of a table that names none (the paper's obstacles are spheres); a scenario
#: writes it without ``shape``, and always with its velocity
DEFAULT_SHAPE = "sphere"
#: the shapes whose ``dims`` row is the whole shape (all but the point cloud)
FIXED_SIZE = tuple(k.code for k in KINDS if not k.variable_size)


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
