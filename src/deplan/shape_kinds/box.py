"""The box: ``|p_i| <= h_i`` in its rotated frame; ``size`` its full edge lengths (m),
``dims = size / 2`` (the half edges)."""

from __future__ import annotations

from typing import Any

import numpy as np

from deplan.shape_kinds.base import ShapeKind
from deplan.shape_kinds.values import shown_value, vector3


class Box(ShapeKind):
    name, code = "box", 1
    keys, rotated = ("size",), True
    needs = "'size' (3 full edge lengths, m)"
    takes = "size (and rotation_deg, quaternion or rotation)"

    def read(self, entry: Any) -> dict[str, Any]:
        if not entry.has("size"):
            entry.refuse(f"a box needs {self.needs}")
        size = entry.vector("size", 3, "m, full edge lengths")
        if isinstance(size, np.ndarray) and not np.all(size > 0):
            entry.refuse(
                f"size = {shown_value(entry.data['size'])}: expected 3 numbers > 0 (m, full "
                f"edge lengths)"
            )
        return {"size": size}

    def unpack(self, dims, rotation, points) -> dict[str, Any]:
        return {"size": (2.0 * np.asarray(dims, dtype=float)).tolist()}

    def problem(self, o) -> str | None:
        size = vector3(o.size)
        if size is None or not np.all(np.isfinite(size)) or not np.all(size > 0):
            return (
                f"size = {shown_value(o.size)}: expected 3 finite numbers > 0 (m, full edge "
                f"lengths)"
            )
        return None

    def dims(self, o) -> np.ndarray:
        return np.asarray(o.size, dtype=float) / 2.0

    def bounding_radius(self, dims, points) -> float:
        return float(np.linalg.norm(dims))

    def coal_geometry(self, dims):
        import coal

        return coal.Box(2.0 * float(dims[0]), 2.0 * float(dims[1]), 2.0 * float(dims[2]))

    def viewer_geometry(self, mg, dims, points, plane_offset):
        return mg.Box([float(2.0 * d) for d in dims]), np.eye(4)

    def reach_geometry(self, mg, dims, points, plane_offset):
        return self.viewer_geometry(mg, dims, points, plane_offset)

    def grown(self, dims, points, g):
        """Each half edge ``h`` grown to ``h + g``: the box that holds the grown box (whose
        edges and corners are rounded), an outer approximation."""
        half = np.asarray(dims, dtype=float)
        return (half + g) / half, np.zeros(3)


KIND = Box()
