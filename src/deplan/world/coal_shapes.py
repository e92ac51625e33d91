"""Coal's view of the obstacles: each shape's Coal geometry is its description's
(:meth:`~deplan.shape_kinds.base.ShapeKind.coal_geometry`, ``coal_parts``), placed
by the obstacle's centre and rotation; and the capsule of a link.

An obstacle is ``(kind, center, rot, dims)`` (and its points, for a cloud): its shape
code, the world position of its centre (m; a point on it for a plane), its
world-from-local rotation ``rot (3, 3)`` and ``dims (3,)`` (m)::

    SPHERE   (R, 0, 0)                       coal.Sphere(R)
    BOX      (hx, hy, hz) half extents       coal.Box(2 hx, 2 hy, 2 hz)   (full edges)
    CAPSULE  (radius, half_length, 0), z     coal.Capsule(radius, 2 half_length)
    CYLINDER (radius, half_length, 0), z     coal.Cylinder(radius, 2 half_length)
    PLANE    (0, 0, 0), outward normal z     coal.Halfspace((0, 0, 1), 0): local z <= 0
    POINTS   (R, 0, 0), points p_k (local)   one coal.Sphere(R) at each p_k (the union)

These are the reference the compiled clearances are tested against; nothing here is on
a hot path.
"""

from __future__ import annotations

import coal
import numpy as np

from deplan.shape_kinds.registry import kind_of


def coal_geometry(kind: int, dims: np.ndarray) -> coal.CollisionGeometry:
    """The Coal shape of an obstacle of shape code ``kind`` and dimensions ``dims`` (m),
    in its local frame (a shape of one part); ValueError for an unknown code."""
    try:
        shape = kind_of(kind)
    except ValueError:
        raise ValueError(f"unknown obstacle shape code {kind}") from None
    return shape.coal_geometry(np.asarray(dims, dtype=float))


def coal_parts(
    kind: int, dims: np.ndarray, points: np.ndarray | None = None
) -> list[tuple[coal.CollisionGeometry, np.ndarray]]:
    """The Coal shapes whose union is the obstacle, each with its offset (m, local frame):
    one for every shape but a point cloud, a ball per point for a cloud."""
    cloud = np.zeros((0, 3)) if points is None else np.asarray(points, dtype=float)
    return kind_of(kind).coal_parts(np.asarray(dims, dtype=float), cloud)


def coal_transform(center: np.ndarray, rot: np.ndarray) -> coal.Transform3s:
    """The placement ``x_world = rot @ x_local + center`` as a ``coal.Transform3s``."""
    return coal.Transform3s(np.asarray(rot, dtype=float), np.asarray(center, dtype=float))


def rotation_z_to(v: np.ndarray) -> np.ndarray:
    """A rotation matrix taking the unit z axis to the direction of ``v`` (identity when
    ``v`` is zero): Rodrigues' formula ``I + [k]x + [k]x^2 / (1 + c)`` with ``k = z x v̂``,
    ``c = z . v̂``, and a half turn about x when ``v̂`` is (nearly) ``-z``."""
    n = float(np.linalg.norm(v))
    if n == 0.0:
        return np.eye(3)
    w = np.asarray(v, dtype=float) / n
    c = w[2]
    if c < -1.0 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    k = np.array([-w[1], w[0], 0.0])
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + kx + kx @ kx / (1.0 + c)


def link_geometry(A: np.ndarray, B: np.ndarray, r: float) -> tuple[coal.Capsule, coal.Transform3s]:
    """The Coal capsule of a link (segment ``A``-``B``, radius ``r``, m) and its placement:
    centred at the midpoint, local z along ``B - A``."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    length = float(np.linalg.norm(B - A))
    shape = coal.Capsule(float(r), length)
    return shape, coal.Transform3s(rotation_z_to(B - A), 0.5 * (A + B))


def distance_request(tolerance: float | None = None) -> coal.DistanceRequest:
    """A fresh ``coal.DistanceRequest``; ``tolerance`` (when given) sets both the GJK and
    the EPA tolerance and raises their iteration caps (Coal's defaults: 1e-6, 128 / 64)."""
    request = coal.DistanceRequest()
    if tolerance is not None:
        request.gjk_tolerance = tolerance
        request.epa_tolerance = tolerance
        request.gjk_max_iterations = 1000
        request.epa_max_iterations = 1000
    return request


def coal_clearance(
    A: np.ndarray,
    B: np.ndarray,
    r: float,
    kind: int,
    center: np.ndarray,
    rot: np.ndarray,
    dims: np.ndarray,
    tolerance: float | None = None,
    points: np.ndarray | None = None,
) -> float:
    """Coal's signed distance (m) between the capsule ``A``-``B`` of radius ``r`` and one
    obstacle: the separation when positive, minus the penetration depth when negative.

    Each call uses a fresh ``DistanceRequest`` / ``DistanceResult`` (a reused result keeps
    a stale minimum); ``tolerance`` is passed to :func:`distance_request`.  A cloud
    (``points``, local) is the smallest over its balls.
    """
    link, link_tf = link_geometry(A, B, r)
    rot = np.asarray(rot, dtype=float)
    best = np.inf
    for shape, offset in coal_parts(kind, dims, points):
        shape_tf = coal_transform(np.asarray(center, dtype=float) + rot @ offset, rot)
        result = coal.DistanceResult()
        coal.distance(link, link_tf, shape, shape_tf, distance_request(tolerance), result)
        best = min(best, float(result.min_distance))
    return best
