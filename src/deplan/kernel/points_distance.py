"""Signed clearance between a link capsule and a point cloud, compiled, with a bounding-sphere
tree that skips far points.

A cloud is the union of balls of one radius ``R`` about its points ``p_k`` (the obstacle's
local frame, m).  For the capsule of segment ``ab`` (in that frame) and radius ``r``

    clearance = min_k |p_k - closest point of ab| - r - R

exact (a signed distance between a capsule and a ball is that, in penetration too), the
same per-point expression a brute-force loop would evaluate.

The tree (:class:`PointClouds`, built once per obstacle set): each cloud's points are split
at the median of the longest side of their bounding box until at most :data:`LEAF` remain;
node ``n`` holds the points ``lo[n]:hi[n]`` (reordered), a centre ``c_n`` (its box's
middle) and ``rho_n = max |p - c_n|``.  Every point of a node is at least
``d(c_n, ab) - rho_n`` from the segment (triangle inequality), so a node whose bound,
less ``r + R``, exceeds the best clearance found so far (or the caller's ``bound``) by
:data:`CULL_MARGIN` (far above rounding) cannot hold the minimum and is skipped; the
nearer child is searched first.  The minimum is therefore the brute-force one bit for
bit, and so is any boolean ``clearance < margin`` made from it; with a ``bound`` (the
smallest clearance of the other pairs, :func:`deplan.kernel.distance.shapes_min`) a
cloud farther than it costs one node.

Arrays (:attr:`PointClouds.args`, what the kernels take): ``points (P, 3)``, ``center
(M, 3)``, ``rho (M,)``, ``lo, hi, left, right (M,)`` int64 (``left < 0``: a leaf), and
``root (J,)``: obstacle j's root node, ``-1`` when it is not a cloud.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from deplan.geometry import POINT_EPS2
from deplan.kernel.box_distance import to_local
from deplan.shape_kinds.registry import POINTS

#: Points per leaf of the tree.
LEAF = 8
#: Slack (m) of the node bound before a node is skipped, far above rounding.
CULL_MARGIN = 1e-9
#: Depth of the search stack (the median split keeps the tree within log2(P / LEAF) + 1).
STACK = 64


@dataclass(frozen=True, eq=False)
class PointClouds:
    """The bounding-sphere trees of the clouds of J obstacles (module docstring)."""

    points: np.ndarray
    center: np.ndarray
    rho: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    left: np.ndarray
    right: np.ndarray
    root: np.ndarray

    @classmethod
    def empty(cls, count: int) -> PointClouds:
        """No cloud among ``count`` obstacles."""
        none = np.zeros(0, np.int64)
        return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), none, none, none, none,
                   np.full(count, -1, np.int64))  # fmt: skip

    @classmethod
    def build(
        cls, is_cloud: np.ndarray, points: np.ndarray, start: np.ndarray, leaf: int = LEAF
    ) -> PointClouds:
        """The trees of the obstacles where ``is_cloud`` ``(J,)``, obstacle j's points being
        ``points[start[j]:start[j + 1]]`` (local, m); ``leaf`` points per leaf at most."""
        is_cloud = np.asarray(is_cloud, dtype=bool).reshape(-1)
        J = len(is_cloud)
        if not is_cloud.any():
            return cls.empty(J)
        pts = np.array(points, dtype=np.float64).reshape(-1, 3)
        nodes: list[tuple] = []  # (center, rho, lo, hi, left, right)
        root = np.full(J, -1, np.int64)
        for j in np.flatnonzero(is_cloud):
            root[j] = _split(pts, int(start[j]), int(start[j + 1]), max(1, int(leaf)), nodes, 0)
        table = list(zip(*nodes))
        return cls(
            pts,
            np.array(table[0], dtype=np.float64).reshape(-1, 3),
            np.array(table[1], dtype=np.float64),
            *(np.array(table[k], dtype=np.int64) for k in (2, 3, 4, 5)),
            root,
        )

    @classmethod
    def of(cls, obstacles: Any) -> PointClouds:
        """The trees of an :class:`~deplan.world.obstacle_set.ObstacleSet`'s clouds (its
        ``kinds``, ``points`` and ``point_start``)."""
        return cls.build(obstacles.kinds == POINTS, obstacles.points, obstacles.point_start)

    def select(self, index: np.ndarray) -> PointClouds:
        """The clouds of the obstacles ``index`` (int array), in that order (trees shared)."""
        a = self
        return PointClouds(a.points, a.center, a.rho, a.lo, a.hi, a.left, a.right,
                           np.ascontiguousarray(a.root[index]))  # fmt: skip

    @property
    def args(self) -> tuple:
        """``(points, center, rho, lo, hi, left, right, root)`` for the kernels."""
        a = self
        return (a.points, a.center, a.rho, a.lo, a.hi, a.left, a.right, a.root)


def _split(pts: np.ndarray, lo: int, hi: int, leaf: int, nodes: list, depth: int) -> int:
    """Appends the node of ``pts[lo:hi]`` (reordering them) and its subtree; its index."""
    if depth >= STACK - 2:
        raise ValueError("point cloud tree too deep")  # not reached: median splits halve
    part = pts[lo:hi]
    box_lo, box_hi = part.min(axis=0), part.max(axis=0)
    center = 0.5 * (box_lo + box_hi)
    rho = float(np.sqrt(((part - center) ** 2).sum(axis=1)).max())
    index = len(nodes)
    nodes.append(None)
    left = right = -1
    if hi - lo > leaf:
        axis = int(np.argmax(box_hi - box_lo))
        pts[lo:hi] = part[np.argsort(part[:, axis], kind="stable")]
        mid = (lo + hi) // 2
        left = _split(pts, lo, mid, leaf, nodes, depth + 1)
        right = _split(pts, mid, hi, leaf, nodes, depth + 1)
    nodes[index] = (center.tolist(), rho, lo, hi, left, right)
    return index


@numba.njit(cache=True, inline="always")
def _gap(a: tuple, d: tuple, inv: float, x: float, y: float, z: float) -> float:
    """``|p - closest point of the segment a + u d|`` (m) for the point ``(x, y, z)``;
    ``inv = 1 / |d|^2`` (0 for a point-like segment)."""
    ex, ey, ez = x - a[0], y - a[1], z - a[2]
    u = (ex * d[0] + ey * d[1] + ez * d[2]) * inv
    u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
    ex, ey, ez = ex - u * d[0], ey - u * d[1], ez - u * d[2]
    return np.sqrt(ex * ex + ey * ey + ez * ez)


@numba.njit(cache=True)
def cloud_clearance(
    A: tuple, B: tuple, r: float, center: tuple, rot: tuple, R: float, cloud: tuple, j: int,
    stack: np.ndarray, bound: float, probe: bool = False,
) -> float:  # fmt: skip
    """The smallest ``|p_k - ab| - r - R`` (m) over obstacle ``j``'s points, for the capsule
    ``A``-``B`` (world, radius ``r``) and the cloud placed at ``center`` in ``rot`` (9
    entries row by row): exact whenever it is below ``bound`` (``+inf``: always); at or
    above ``bound`` it may be any value there (``+inf`` when every point was skipped).

    ``probe``: only the leaf reached by always taking the nearer child is searched, which
    gives the clearance of some of its points -- an upper bound of the cloud's, cheap, to
    start the exact searches from (:func:`deplan.kernel.distance.shapes_min`).  ``stack``
    is scratch, ``(STACK,)`` int64 (allocated once by the caller: an allocation per call
    would cost more than a small cloud's search)."""
    points, nc, rho, lo, hi, left, right, root = cloud
    a = to_local(A, center, rot)
    b = to_local(B, center, rot)
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    inv = 1.0 / dd if dd > POINT_EPS2 else 0.0
    reach = r + R
    best = bound
    found = np.inf
    stack[0] = root[j]
    top = 1
    while top:
        top -= 1
        n = stack[top]
        if _gap(a, d, inv, nc[n, 0], nc[n, 1], nc[n, 2]) - rho[n] - reach > best + CULL_MARGIN:
            continue
        if left[n] < 0:
            for k in range(lo[n], hi[n]):
                c = _gap(a, d, inv, points[k, 0], points[k, 1], points[k, 2]) - r - R
                if c < found:
                    found = c
                    if c < best:
                        best = c
            continue
        m, f = left[n], right[n]
        gm = _gap(a, d, inv, nc[m, 0], nc[m, 1], nc[m, 2]) - rho[m]
        gf = _gap(a, d, inv, nc[f, 0], nc[f, 1], nc[f, 2]) - rho[f]
        if gm > gf:
            m, f = f, m
        if probe:
            stack[top] = m
            top += 1
            continue
        stack[top] = f  # the farther child waits, the nearer is searched next
        stack[top + 1] = m
        top += 2
    return found
