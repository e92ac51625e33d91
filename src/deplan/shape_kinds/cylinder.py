"""The cylinder: ``x² + y² <= r²`` and ``|z| <= L/2`` in its local frame (flat caps);
``radius`` and ``length`` (m), ``dims = (r, L/2, 0)``."""

from __future__ import annotations

import math

import numpy as np

from deplan.shape_kinds.base import AxisShape

#: meshcat's ``Cylinder`` is along its local y: this turns it onto local z (about x, +90 deg).
Y_TO_Z = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0, 0, 0, 1.0]]
)


class Cylinder(AxisShape):
    name, code = "cylinder", 3

    def bounding_radius(self, dims, points) -> float:
        return float(math.hypot(dims[0], dims[1]))

    def coal_geometry(self, dims):
        import coal

        return coal.Cylinder(float(dims[0]), 2.0 * float(dims[1]))

    def viewer_geometry(self, mg, dims, points, plane_offset):
        return mg.Cylinder(2.0 * float(dims[1]), float(dims[0])), Y_TO_Z.copy()

    def grown(self, dims, points, g):
        """Radius ``r + g`` and half length ``L/2 + g``: the cylinder that holds the grown
        one (whose rims are rounded), an outer approximation."""
        across = (float(dims[0]) + g) / float(dims[0])
        return np.array([across, across, (float(dims[1]) + g) / float(dims[1])]), np.zeros(3)


KIND = Cylinder()
