"""Segment-sphere distances and the paper's perpendicular-distance test."""

from __future__ import annotations

import numpy as np

from deplan import geometry


def brute_force_clearance(a, b, r, c, R, samples=200001):
    t = np.linspace(0.0, 1.0, samples)[:, None]
    points = a + t * (b - a)
    return np.linalg.norm(points - c, axis=1).min() - r - R


def test_pair_clearance_matches_dense_sampling():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(1, 20, 2, 3))
    B = rng.normal(size=(1, 20, 2, 3))
    C = rng.normal(size=(1, 3, 3))
    seg_r, sph_r = np.array([0.1, 0.05]), np.array([0.2, 0.0, 0.3])
    out = geometry.pair_clearance(A, B, seg_r, C, sph_r)
    for n in range(20):
        for c in range(2):
            for j in range(3):
                expected = brute_force_clearance(
                    A[0, n, c], B[0, n, c], seg_r[c], C[0, j], sph_r[j]
                )
                assert abs(out[0, n, c, j] - expected) < 1e-9 * 1e3  # sampling error ~1e-11 m


def test_clearance_is_signed_when_penetrating():
    A = np.zeros((1, 1, 1, 3))
    B = np.array([[[[1.0, 0.0, 0.0]]]])
    C = np.array([[[0.5, 0.1, 0.0]]])
    out = geometry.pair_clearance(A, B, np.array([0.05]), C, np.array([0.2]))
    assert np.isclose(out[0, 0, 0, 0], 0.1 - 0.25)


def test_degenerate_segment_is_a_sphere():
    A = np.ones((1, 1, 1, 3))
    C = np.array([[[1.0, 1.0, 3.0]]])
    out = geometry.pair_clearance(A, A.copy(), np.array([0.5]), C, np.array([0.5]))
    assert np.isclose(out[0, 0, 0, 0], 1.0)
    d, on = geometry.perpendicular_distance(A, A.copy(), C)
    assert np.isclose(d[0, 0, 0, 0], 2.0) and on[0, 0, 0, 0]


def test_perpendicular_distance_and_foot_test():
    A = np.zeros((1, 1, 1, 3))
    B = np.array([[[[1.0, 0.0, 0.0]]]])
    centers = np.array([[[0.3, 0.4, 0.0], [1.5, 0.2, 0.0], [-0.5, 0.0, 0.3], [1.0, 0.0, 0.7]]])
    d, on = geometry.perpendicular_distance(A, B, centers)
    np.testing.assert_allclose(d[0, 0, 0], [0.4, 0.2, 0.3, 0.7], atol=1e-15)
    # the second and third feet lie beyond the segment; the last is exactly at B.
    assert on[0, 0, 0].tolist() == [True, False, False, True]


def test_obstacle_centers_move_linearly():
    c0 = np.array([[1.0, 2.0, 3.0]])
    v = np.array([[0.1, -0.2, 0.0]])
    out = geometry.obstacle_centers(c0, v, np.array([0.0, 2.0]))
    np.testing.assert_allclose(out, [[[1.0, 2.0, 3.0]], [[1.2, 1.6, 3.0]]])


def brute_force_segments(p, q, r, s, samples=401):
    u = np.linspace(0.0, 1.0, samples)
    a = p + u[:, None] * (q - p)
    b = r + u[:, None] * (s - r)
    return np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)).min()


def test_segment_distance_matches_dense_sampling():
    rng = np.random.default_rng(3)
    for _ in range(100):
        p, q, r, s = rng.normal(size=(4, 3))
        d = geometry.segment_distance(*p, *q, *r, *s)
        sampled = brute_force_segments(p, q, r, s)
        step = (np.linalg.norm(q - p) + np.linalg.norm(s - r)) / 400
        assert sampled - step <= d <= sampled + 1e-12


def test_segment_distance_special_cases():
    z = np.zeros(3)
    ex, ey = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    # parallel, overlapping
    assert np.isclose(geometry.segment_distance(*z, *ex, *(ey * 0.5), *(ex + ey * 0.5)), 0.5)
    # crossing
    assert np.isclose(
        geometry.segment_distance(*(-ex), *ex, *(-ey + [0, 0, 0.3]), *(ey + [0, 0, 0.3])), 0.3
    )
    # both degenerate, one degenerate
    assert np.isclose(geometry.segment_distance(*z, *z, *ey, *ey), 1.0)
    assert np.isclose(geometry.segment_distance(*(ey * 2), *(ey * 2), *z, *ex), 2.0)
    assert np.isclose(geometry.segment_distance(*z, *ex, *(ey * 3), *(ey * 3)), 3.0)
    # collinear, disjoint
    assert np.isclose(geometry.segment_distance(*z, *ex, *(ex * 3), *(ex * 4)), 2.0)
