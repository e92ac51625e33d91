"""The sphere: ``|p| <= R``; ``dims = (R, 0, 0)``.  A scenario may give ``cube_edge`` instead of
``radius``: the paper's circumsphere of a cube, ``R = sqrt(3)/2 edge`` (Sec. V)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from deplan.shape_kinds.base import ShapeKind, radius_problem

#: A cube of edge s is replaced by its circumsphere, R = sqrt(3)/2 s (the paper's Sec. V).
CUBE_TO_SPHERE = math.sqrt(3.0) / 2.0


class Sphere(ShapeKind):
    name, code = "sphere", 0
    keys, scenario_keys = ("radius",), ("cube_edge",)
    needs, takes = "'radius' (m)", "radius or cube_edge"
    unrotated = " means nothing for a sphere (it looks the same from every side); leave it out"

    def read(self, entry: Any) -> dict[str, Any]:
        if entry.has("cube_edge"):
            if entry.has("radius"):
                entry.refuse("needs exactly one of 'radius' (m) or 'cube_edge' (m)")
            return {"radius": CUBE_TO_SPHERE * entry.number("cube_edge", positive=True, unit="m")}
        if not entry.has("radius"):
            entry.refuse("needs exactly one of 'radius' (m) or 'cube_edge' (m)")
        return {"radius": entry.number("radius", positive=True, unit="m")}

    def problem(self, o) -> str | None:
        return radius_problem(o)

    def dims(self, o) -> np.ndarray:
        return np.array([o.radius, 0.0, 0.0])

    def unpack(self, dims, rotation, points) -> dict[str, Any]:
        return {"radius": float(dims[0])}

    def bounding_radius(self, dims, points) -> float:
        return float(dims[0])

    def coal_geometry(self, dims):
        import coal

        return coal.Sphere(float(dims[0]))

    def viewer_geometry(self, mg, dims, points, plane_offset):
        return mg.Sphere(float(dims[0])), np.eye(4)


KIND = Sphere()
