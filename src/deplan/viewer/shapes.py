"""Shapes the scene draws with: a capsule as a triangle mesh, Phong materials, translations."""

from __future__ import annotations

import numpy as np

from deplan.viewer.meshcat_compat import mg
from deplan.viewer.palette import RGB, hex_color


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
