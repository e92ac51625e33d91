"""The obstacle shapes' codes and names (from :mod:`deplan.shape_kinds.registry`, the one
list of shapes) and the orientation helpers (:mod:`deplan.shape_kinds.orientation`), in one place
for callers that want both.

========  ====  =========================================  ===============================
shape     code  solid (local frame)                        ``dims`` (m)
========  ====  =========================================  ===============================
sphere    0     ``|p| <= R``                               ``(R, 0, 0)``
box       1     ``|p_i| <= h_i``                           ``(hx, hy, hz)``, half edges
capsule   2     points within ``r`` of the segment         ``(r, L/2, 0)``, axis local z
              ``z in [-L/2, L/2]`` on the local z axis
cylinder  3     ``x² + y² <= r²`` and ``|z| <= L/2``       ``(r, L/2, 0)``, axis local z
plane     4     the half-space ``z <= 0``                  ``(0, 0, 0)``
points    5     balls of radius ``R`` about each point     ``(R, 0, 0)``; the points (local)
              ``p_k`` (a point cloud)                      in ``ObstacleSet.points``
========  ====  =========================================  ===============================

A plane's outward normal is ``n = R[:, 2]``; its solid is ``n · (x - c) <= 0``.
"""

from __future__ import annotations

from deplan.shape_kinds.orientation import (
    QUATERNION_TOLERANCE,
    ROTATION_TOLERANCE,
    UNIT_TOLERANCE,
    normal_matrix,
    quaternion_matrix,
    rotation_problem,
    rpy_matrix,
    unit_normal,
)
from deplan.shape_kinds.registry import (
    BOX,
    CAPSULE,
    CYLINDER,
    PLANE,
    POINTS,
    SHAPE_CODES,
    SHAPE_NAMES,
    SPHERE,
)

__all__ = [
    "BOX",
    "CAPSULE",
    "CYLINDER",
    "PLANE",
    "POINTS",
    "QUATERNION_TOLERANCE",
    "ROTATION_TOLERANCE",
    "SHAPE_CODES",
    "SHAPE_NAMES",
    "SPHERE",
    "UNIT_TOLERANCE",
    "normal_matrix",
    "quaternion_matrix",
    "rotation_problem",
    "rpy_matrix",
    "unit_normal",
]
