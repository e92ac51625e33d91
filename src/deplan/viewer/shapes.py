"""Shapes the scene draws with: the obstacles' geometry, a capsule as a triangle mesh, Phong
materials, transforms.

Every obstacle is drawn in its own frame (the node's transform is ``T(c(t)) R``, centre and
world-from-local rotation, :mod:`deplan.world.shapes`), as:

========  =====================================================================
sphere    ``Sphere(R)``
box       ``Box(2 h)``: full edge lengths
capsule   :func:`capsule_mesh` (one triangle mesh along local z: the cylinder and
          its two half-sphere caps)
cylinder  ``Cylinder(L, r)``, turned from meshcat's local y onto local z
plane     a :data:`PLANE_SIZE` square slab :data:`PLANE_THICKNESS` thick, its top face
          on the plane and the slab on the solid side, translucent; planes are
          infinite, so the square is centred on the point of the plane nearest to
          the scene's centre
========  =====================================================================
"""

from __future__ import annotations

import math

import numpy as np

from deplan.viewer.meshcat_compat import mg
from deplan.viewer.palette import RGB, hex_color
from deplan.world import shapes

#: Side (m) of the square drawn for a plane obstacle.
PLANE_SIZE = 4.0
#: Thickness (m) of the slab drawn for a plane obstacle (on its solid side).
PLANE_THICKNESS = 0.01
#: Opacity of a plane obstacle's slab (it would hide the scene behind it otherwise).
PLANE_OPACITY = 0.3
#: meshcat's ``Cylinder`` is along its local y: this turns it onto local z (about x, +90 deg).
Y_TO_Z = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0, 0, 0, 1.0]]
)


def bounding_radius(kind: int, dims: np.ndarray) -> float:
    """Radius (m) of the smallest ball about the centre that holds the shape (``inf`` for a
    plane)."""
    dims = np.asarray(dims, dtype=float)
    if kind == shapes.SPHERE:
        return float(dims[0])
    if kind == shapes.BOX:
        return float(np.linalg.norm(dims))
    if kind == shapes.CAPSULE:
        return float(dims[0] + dims[1])
    if kind == shapes.CYLINDER:
        return float(math.hypot(dims[0], dims[1]))
    return math.inf


def obstacle_geometry(
    kind: int, dims: np.ndarray, plane_offset: np.ndarray | None = None
) -> tuple[mg.Geometry, np.ndarray]:
    """What an obstacle of shape ``kind`` and ``dims`` (:mod:`deplan.world.shapes`) is drawn
    as, and where in the obstacle's own frame: ``(geometry, 4x4 transform)``.

    ``plane_offset`` (m, the obstacle's local x and y) is where a plane's square is centred.
    """
    dims = np.asarray(dims, dtype=float)
    if kind == shapes.SPHERE:
        return mg.Sphere(float(dims[0])), np.eye(4)
    if kind == shapes.BOX:
        return mg.Box([float(2.0 * d) for d in dims]), np.eye(4)
    if kind == shapes.CAPSULE:
        return capsule_mesh(2.0 * float(dims[1]), float(dims[0])), np.eye(4)
    if kind == shapes.CYLINDER:
        return mg.Cylinder(2.0 * float(dims[1]), float(dims[0])), Y_TO_Z.copy()
    if kind == shapes.PLANE:
        u, v = (0.0, 0.0) if plane_offset is None else np.asarray(plane_offset, float)[:2]
        slab = mg.Box([PLANE_SIZE, PLANE_SIZE, PLANE_THICKNESS])
        return slab, translation(np.array([u, v, -PLANE_THICKNESS / 2.0]))
    raise ValueError(f"unknown obstacle shape code {kind}")


def placement(center: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """The 4x4 homogeneous transform ``T(center) R`` (m; world from local)."""
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = center
    return T


def capsule_mesh(length: float, radius: float, segments: int = 24) -> mg.TriangularMeshGeometry:
    """A capsule along z, centred on the origin: a cylinder of ``length`` capped by half
    spheres of ``radius`` (m), as triangles (``segments`` around, ``segments / 4`` per cap)."""
    rings = max(2, segments // 4)
    # Latitudes from the bottom pole to the top one; the equator is doubled for the cylinder.
    lat = np.concatenate(
        [
            np.linspace(-np.pi / 2, 0.0, rings + 1),
            np.linspace(0.0, np.pi / 2, rings + 1),
        ]
    )
    shift = np.concatenate([np.full(rings + 1, -length / 2), np.full(rings + 1, length / 2)])
    lon = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring_r = radius * np.cos(lat)[:, None]
    z = np.repeat((radius * np.sin(lat) + shift)[:, None], segments, axis=1)
    vertices = np.stack(
        [ring_r * np.cos(lon)[None, :], ring_r * np.sin(lon)[None, :], z], axis=-1
    ).reshape(-1, 3)
    faces = []
    n = segments
    for i in range(len(lat) - 1):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            c, d = a + n, b + n
            faces += [(a, b, d), (a, d, c)]
    return mg.TriangularMeshGeometry(vertices.astype(np.float32), np.array(faces, dtype=np.uint32))


def translation(offset: np.ndarray) -> np.ndarray:
    """The 4x4 homogeneous transform that moves by ``offset`` (m)."""
    T = np.eye(4)
    T[:3, 3] = offset
    return T


def phong(rgb: RGB, opacity: float = 1.0) -> mg.MeshPhongMaterial:
    """A shaded material of colour ``rgb``, see-through when ``opacity`` < 1."""
    return mg.MeshPhongMaterial(color=hex_color(rgb), opacity=opacity, transparent=opacity < 1.0)
