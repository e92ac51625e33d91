"""Shapes the scene draws with: the obstacles' geometry, a capsule as a triangle mesh, Phong
materials, transforms.

Every obstacle is drawn in its own frame (the node's transform is ``T(c(t)) R``, centre and
world-from-local rotation), as its description says
(:meth:`~deplan.shape_kinds.base.ShapeKind.viewer_geometry`, handed
``meshcat.geometry``): a sphere ``Sphere(R)``; a box ``Box(2 h)``; a capsule one triangle
mesh along local z; a cylinder ``Cylinder(L, r)`` turned from meshcat's local y onto
local z; a plane a :data:`PLANE_SIZE` square slab :data:`PLANE_THICKNESS` thick, its top
face on the plane, translucent, centred on the point of the plane nearest to the scene's
centre; a point cloud its points, each a dot of its balls' diameter.  A ghost (a closed-loop
run's predicted obstacle, :mod:`~deplan.viewer.run_view`) is the same geometry as a wireframe.
"""

from __future__ import annotations

import numpy as np

from deplan.shape_kinds.capsule import capsule_triangles
from deplan.shape_kinds.cylinder import Y_TO_Z
from deplan.shape_kinds.plane import PLANE_OPACITY, PLANE_SIZE, PLANE_THICKNESS
from deplan.shape_kinds.registry import kind_of
from deplan.viewer.meshcat_compat import mg
from deplan.viewer.palette import RGB, hex_color

__all__ = ["PLANE_OPACITY", "PLANE_SIZE", "PLANE_THICKNESS", "Y_TO_Z"]

_NO_POINTS = np.zeros((0, 3))
#: Opacity of an obstacle's ghost's wireframe (where the planner predicted it).
GHOST_OPACITY = 0.8


def bounding_radius(kind: int, dims: np.ndarray, points: np.ndarray | None = None) -> float:
    """Radius (m) of the smallest ball about the centre that holds the shape (``inf`` for a
    plane)."""
    cloud = _NO_POINTS if points is None else np.asarray(points, dtype=float)
    return kind_of(kind).bounding_radius(np.asarray(dims, dtype=float), cloud)


def obstacle_geometry(
    kind: int,
    dims: np.ndarray,
    plane_offset: np.ndarray | None = None,
    points: np.ndarray | None = None,
) -> tuple[mg.Geometry, np.ndarray]:
    """What an obstacle of shape ``kind``, ``dims`` and ``points`` (local, m) is drawn as,
    and where in the obstacle's own frame: ``(geometry, 4x4 transform)``.

    ``plane_offset`` (m, the obstacle's local x and y) is where a plane's square is centred.
    """
    cloud = _NO_POINTS if points is None else np.asarray(points, dtype=float)
    return kind_of(kind).viewer_geometry(mg, np.asarray(dims, dtype=float), cloud, plane_offset)


def obstacle_material(kind: int, rgb: RGB, dims: np.ndarray) -> mg.Material:
    """The material obstacle shape ``kind`` is drawn in, colour ``rgb``: its own (a cloud's
    points) or shaded at its opacity."""
    shape = kind_of(kind)
    own = shape.viewer_material(mg, hex_color(rgb), np.asarray(dims, dtype=float))
    return own if own is not None else phong(rgb, shape.opacity)


def ghost_material(kind: int, rgb: RGB, dims: np.ndarray) -> mg.Material:
    """The material of an obstacle's ghost (where the planner predicted it), colour ``rgb``:
    its own (a cloud's points), else a wireframe."""
    own = kind_of(kind).viewer_material(mg, hex_color(rgb), np.asarray(dims, dtype=float))
    if own is not None:
        return own
    return mg.MeshBasicMaterial(
        color=hex_color(rgb), wireframe=True, opacity=GHOST_OPACITY, transparent=True
    )


def placement(center: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """The 4x4 homogeneous transform ``T(center) R`` (m; world from local)."""
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = center
    return T


def capsule_mesh(length: float, radius: float, segments: int = 24) -> mg.TriangularMeshGeometry:
    """A capsule along z, centred on the origin: a cylinder of ``length`` capped by half
    spheres of ``radius`` (m), as triangles (``segments`` around, ``segments / 4`` per cap)."""
    return mg.TriangularMeshGeometry(*capsule_triangles(length, radius, segments))


def translation(offset: np.ndarray) -> np.ndarray:
    """The 4x4 homogeneous transform that moves by ``offset`` (m)."""
    T = np.eye(4)
    T[:3, 3] = offset
    return T


def phong(rgb: RGB, opacity: float = 1.0) -> mg.MeshPhongMaterial:
    """A shaded material of colour ``rgb``, see-through when ``opacity`` < 1."""
    return mg.MeshPhongMaterial(color=hex_color(rgb), opacity=opacity, transparent=opacity < 1.0)
