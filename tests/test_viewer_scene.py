"""The viewer's scene geometry: keyframes along a path and the camera that frames it."""

from __future__ import annotations

import math

import numpy as np

from deplan.viewer.framing import frame_camera
from deplan.viewer.timeline import sample_path


def test_sample_path_hits_every_waypoint_at_real_time():
    t = np.arange(5) * 0.1
    q = np.cumsum(np.ones((5, 2)), axis=0)
    frames_t, frames_q = sample_path(t, q, 30.0)
    assert len(frames_t) == 4 * 3 + 1
    np.testing.assert_allclose(frames_t[::3], t)
    np.testing.assert_allclose(frames_q[::3], q)
    np.testing.assert_allclose(frames_q[1], q[0] + (q[1] - q[0]) / 3)
    assert sample_path(t[:1], q[:1], 30.0)[0].tolist() == [0.0]


def test_camera_sees_every_ball():
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, (50, 3)) + [2.0, 1.0, 0.5]
    radii = rng.uniform(0, 0.2, 50)
    cam = frame_camera(points, radii)
    forward = (cam.target - cam.position) / np.linalg.norm(cam.target - cam.position)
    half = math.radians(cam.fov_deg) / 2
    for p, r in zip(points, radii):
        v = p - cam.position
        angle = math.acos(np.clip(v @ forward / np.linalg.norm(v), -1, 1))
        assert angle + math.asin(min(1.0, r / np.linalg.norm(v))) <= half + 1e-9
