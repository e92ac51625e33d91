"""Orientation helpers of the obstacle shapes: roll-pitch-yaw, quaternion and plane normal
to a rotation matrix, and the check of a given rotation matrix.

Every shape is placed by a centre ``c`` (m) and a rotation ``R`` (world from local, 3×3):
a point ``x`` of the world is ``c + R p`` for ``p`` in the shape's local frame.  The
shapes themselves are described in :mod:`deplan.shape_kinds`.
"""

from __future__ import annotations

import math

import numpy as np

#: largest |R^T R - I| (entrywise) and | |q| - 1 | accepted for rotations and quaternions
ROTATION_TOLERANCE = 1e-9
QUATERNION_TOLERANCE = 1e-6
#: a normal within this of unit length is kept as given (so a written unit normal reads
#: back bit for bit); longer or shorter ones are divided by their length
UNIT_TOLERANCE = 1e-12


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` (rad): rotations about the fixed x, y, z axes in
    that order (extrinsic XYZ, the URDF ``rpy`` convention)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def quaternion_matrix(quaternion: np.ndarray) -> np.ndarray:
    """The rotation of the quaternion ``(x, y, z, w)`` (divided by its length first):
    ``R = I + 2 w [v]x + 2 [v]x²`` with ``v = (x, y, z)``."""
    x, y, z, w = np.asarray(quaternion, dtype=float) / float(np.linalg.norm(quaternion))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def unit_normal(normal: np.ndarray) -> np.ndarray:
    """``normal / |normal|``; a normal already of unit length (within
    :data:`UNIT_TOLERANCE`) is returned as given, so that unit normals are a fixed point."""
    normal = np.asarray(normal, dtype=float)
    length = float(np.linalg.norm(normal))
    return normal.copy() if abs(length - 1.0) <= UNIT_TOLERANCE else normal / length


def normal_matrix(normal: np.ndarray) -> np.ndarray:
    """A rotation whose third column is the unit ``normal`` (given of unit length): the
    first column is the world axis least aligned with it (x first on ties) made
    orthogonal to it, the second ``n × e1``.  For ``n = +z`` it is the identity."""
    n = np.asarray(normal, dtype=float)
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(n)))] = 1.0
    e1 = axis - float(axis @ n) * n
    e1 /= float(np.linalg.norm(e1))
    return np.column_stack([e1, np.cross(n, e1), n])


def rotation_problem(rotation: np.ndarray) -> str | None:
    """What is wrong with ``rotation`` as a rotation matrix (orthonormal within
    :data:`ROTATION_TOLERANCE`, determinant +1), or None."""
    if rotation.shape != (3, 3) or not np.all(np.isfinite(rotation)):
        return "expected a 3x3 rotation matrix of finite numbers (rows)"
    error = float(np.abs(rotation.T @ rotation - np.eye(3)).max())
    if error > ROTATION_TOLERANCE:
        return (
            f"expected an orthonormal matrix (|R^T R - I| = {error:.3g} > {ROTATION_TOLERANCE:g})"
        )
    if np.linalg.det(rotation) < 0:
        return "expected a rotation (determinant +1), not a reflection"
    return None
