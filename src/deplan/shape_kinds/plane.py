"""The plane: the half-space ``z <= 0`` of its local frame, i.e. ``n · (x - c) <= 0`` with the
outward ``normal`` ``n = R[:, 2]``; its rotation is built from the normal
(:func:`~deplan.shape_kinds.orientation.normal_matrix`), ``dims = (0, 0, 0)``.  Drawn as a
:data:`PLANE_SIZE` square slab :data:`PLANE_THICKNESS` thick on its solid side, see-through."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from deplan.shape_kinds.base import ShapeKind
from deplan.shape_kinds.orientation import normal_matrix, unit_normal
from deplan.shape_kinds.values import floats, shown_value, vector3

#: Side (m) of the square drawn for a plane obstacle.
PLANE_SIZE = 4.0
#: Thickness (m) of the slab drawn for a plane obstacle (on its solid side).
PLANE_THICKNESS = 0.01
#: Opacity of a plane obstacle's slab (it would hide the scene behind it otherwise).
PLANE_OPACITY = 0.3


class Plane(ShapeKind):
    name, code = "plane", 4
    keys = ("normal",)
    needs, takes = "'normal' (3 numbers, out of the solid)", "normal"
    opacity = PLANE_OPACITY
    unrotated = ": a plane takes no rotation; its rotation is built from its normal"

    def read(self, entry: Any) -> dict[str, Any]:
        if not entry.has("normal"):
            entry.refuse(f"a plane needs {self.needs}")
        return {"normal": entry.vector("normal", 3, "a direction out of the solid")}

    def unpack(self, dims, rotation, points) -> dict[str, Any]:
        return {"normal": np.asarray(rotation)[:, 2].tolist()}

    def problem(self, o) -> str | None:
        normal = vector3(o.normal)
        if normal is None:
            return f"normal = {shown_value(o.normal)}: expected a list of 3 numbers (a direction)"
        if not np.all(np.isfinite(normal)):
            return f"normal = {shown_value(o.normal)}: expected 3 finite numbers (a direction)"
        if not np.linalg.norm(normal) > 0:
            return (
                f"normal = {shown_value(o.normal)}: expected a non-zero vector (out of the solid)"
            )
        return None

    def rotation(self, o) -> tuple[np.ndarray | None, str | None]:
        built = normal_matrix(unit_normal(vector3(o.normal)))
        if o.rotation is None or np.array_equal(floats(o.rotation), built):
            return built, None
        return None, "rotation: a plane takes no rotation; its rotation is built from its normal"

    def bounding_radius(self, dims, points) -> float:
        return math.inf

    def coal_geometry(self, dims):
        import coal

        return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)

    def viewer_geometry(self, mg, dims, points, plane_offset):
        u, v = (0.0, 0.0) if plane_offset is None else np.asarray(plane_offset, float)[:2]
        slab = mg.Box([PLANE_SIZE, PLANE_SIZE, PLANE_THICKNESS])
        T = np.eye(4)
        T[:3, 3] = [u, v, -PLANE_THICKNESS / 2.0]
        return slab, T

    def reach_geometry(self, mg, dims, points, plane_offset):
        return self.viewer_geometry(mg, dims, points, plane_offset)

    def grown(self, dims, points, g):
        """The half-space grown by ``g`` is the one whose plane is ``g`` farther out along the
        normal: the slab shifted by ``g`` (exact)."""
        return np.ones(3), np.array([0.0, 0.0, float(g)])


KIND = Plane()
