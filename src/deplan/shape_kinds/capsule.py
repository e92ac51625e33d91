"""The capsule: every point within ``r`` of the segment ``z in [-L/2, L/2]`` on its local z
axis; ``radius`` and ``length`` (the full axis length, m), ``dims = (r, L/2, 0)``.  Also
the triangles the viewer draws a capsule with (:func:`capsule_triangles`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from deplan.shape_kinds.base import AxisShape


class Capsule(AxisShape):
    name, code = "capsule", 2

    def bounding_radius(self, dims, points) -> float:
        return float(dims[0] + dims[1])

    def coal_geometry(self, dims):
        import coal

        return coal.Capsule(float(dims[0]), 2.0 * float(dims[1]))

    def viewer_geometry(self, mg, dims, points, plane_offset):
        vertices, faces = capsule_triangles(2.0 * float(dims[1]), float(dims[0]))
        return mg.TriangularMeshGeometry(vertices, faces), np.eye(4)

    def grown(self, dims, points, g):
        """The capsule's mesh scaled to radius ``r + g`` across and to half length
        ``L/2 + r + g`` along its axis: it holds the grown capsule (of radius ``r + g``, as
        long; its straight part is drawn a little longer, its caps as flatter half
        ellipsoids), an outer approximation."""
        r, half = float(dims[0]), float(dims[1])
        across = (r + g) / r
        return np.array([across, across, (half + r + g) / (half + r)]), np.zeros(3)


def capsule_triangles(length: float, radius: float, segments: int = 24) -> tuple[Any, Any]:
    """A capsule along z, centred on the origin: a cylinder of ``length`` capped by half
    spheres of ``radius`` (m), as triangles ``(vertices (V, 3) float32, faces (F, 3)
    uint32)`` (``segments`` around, ``segments / 4`` per cap)."""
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
    return vertices.astype(np.float32), np.array(faces, dtype=np.uint32)


KIND = Capsule()
