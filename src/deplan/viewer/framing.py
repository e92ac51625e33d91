"""Framing the scene: the initial camera that sees everything, and the floor grid under it.

Pure geometry in the plan's world frame (m); :class:`~deplan.viewer.scene.PlanScene`
sends the result to meshcat.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Vertical field of view of the camera (deg); meshcat's default 75 deg distorts the edges.
CAMERA_FOV_DEG = 45.0
#: Viewing direction of the initial camera: elevation above the horizon (deg).
CAMERA_ELEVATION_DEG = 22.0


@dataclass(frozen=True)
class Camera:
    """The initial camera, in the plan's world frame (m): looks from ``position`` at ``target``."""

    position: np.ndarray
    target: np.ndarray
    fov_deg: float = CAMERA_FOV_DEG
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)


def frame_camera(points: np.ndarray, radii: np.ndarray) -> Camera:
    """A camera that sees every ball (``points`` (N, 3), ``radii`` (N,), m) whole.

    It looks at the centre of their bounding box, horizontally across the
    scene's widest horizontal spread (so a reach from left to right is seen
    side-on), from :data:`CAMERA_ELEVATION_DEG` above, far enough that the
    bounding sphere fits the vertical field of view.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    lo = (points - radii[:, None]).min(axis=0)
    hi = (points + radii[:, None]).max(axis=0)
    centre = 0.5 * (lo + hi)
    radius = float(np.max(np.linalg.norm(points - centre, axis=1) + radii))
    radius = max(radius, 0.1)
    xy = points[:, :2] - centre[:2]
    spread = xy.T @ xy
    if np.allclose(spread, 0.0):
        side = np.array([1.0, -1.0]) / math.sqrt(2.0)
    else:
        _, vectors = np.linalg.eigh(spread)
        major = vectors[:, -1]
        side = np.array([major[1], -major[0]])  # horizontal, across the widest spread
        # Look from the side of the world origin (the robot's base), so the arm reaches
        # across the picture rather than away from the viewer; ties towards -y.
        if side @ (-centre[:2]) < -1e-9 or (abs(side @ centre[:2]) <= 1e-9 and side[1] > 0):
            side = -side
    elevation = math.radians(CAMERA_ELEVATION_DEG)
    direction = np.array(
        [side[0] * math.cos(elevation), side[1] * math.cos(elevation), math.sin(elevation)]
    )
    distance = 1.0 * radius / math.sin(math.radians(CAMERA_FOV_DEG) / 2.0)
    return Camera(position=centre + distance * direction, target=centre)


def floor_grid(
    points: np.ndarray, radii: np.ndarray, spacing: float = 0.1, height: float = 0.0
) -> np.ndarray:
    """Segment ends ``(2 L, 3)`` of a square grid on z = ``height`` (m, the floor's; 0 when
    the plan has no floor) under the balls and the origin (m).

    The grid covers their horizontal extent plus one square, in ``spacing`` squares
    (made coarser, by factors of 5, while it would need more than 60 lines a side).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    lo = np.minimum((points[:, :2] - radii[:, None]).min(axis=0), 0.0)
    hi = np.maximum((points[:, :2] + radii[:, None]).max(axis=0), 0.0)
    while (hi - lo).max() / spacing > 60:
        spacing *= 5
    lo = (np.floor(lo / spacing) - 1) * spacing
    hi = (np.ceil(hi / spacing) + 1) * spacing
    xs = np.arange(round((hi[0] - lo[0]) / spacing) + 1) * spacing + lo[0]
    ys = np.arange(round((hi[1] - lo[1]) / spacing) + 1) * spacing + lo[1]
    z = float(height)
    ends = [((x, lo[1], z), (x, hi[1], z)) for x in xs]
    ends += [((lo[0], y, z), (hi[0], y, z)) for y in ys]
    return np.array(ends, dtype=float).reshape(-1, 3)
