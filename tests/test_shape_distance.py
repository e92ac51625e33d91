"""Capsule-obstacle signed clearances (deplan.kernel.shape_distance) against Coal, hand-made
answers, independent brute-force references, and the Lipschitz property.

What Coal's reference (deplan.world.coal_shapes.coal_clearance) is worth, measured over
8000 seeded cases per shape from :func:`random_case` (dims 0.02-0.6 m, gaps from GAPS;
"contact" is ``|clearance| < CONTACT_BAND``), max |ours - Coal|:

=========  ================  =========  ===========  ========
shape      Coal settings     separated  penetrating  contact
=========  ================  =========  ===========  ========
sphere     defaults          3.3e-15    3.2e-15      5.6e-16
capsule    defaults          2.6e-15    2.5e-15      1.1e-16
plane      defaults          4.1e-15    1.5e-14      6.9e-16
box        defaults          1.1e-6     7.8e-7       6.9e-7
box        tolerance 1e-12   1.4e-9     9.4e-15      1.3e-6
cylinder   defaults          3.6e-6     6.9e-4       1.1e-6
cylinder   tolerance 1e-12   2.7e-10 *  (fails) *    6.8e-7
=========  ================  =========  ===========  ========

"tolerance 1e-12" (COAL_TIGHT) sets gjk_tolerance = epa_tolerance = 1e-12 and 1000
iterations each.  * With it Coal fails on 0.05 % of separated cylinders (a distance 0.03 m
short, or -DBL_MAX; 2.7e-10 is the 99th percentile) and on 6 % of penetrating ones
(depths up to 1 m too deep).  With its defaults Coal's GJK stops early on boxes and
cylinders: it overstates distances by up to 3.6e-6, never understates them (beyond
1e-13); near contact its
GJK/EPA hand-over is off by up to 1.3e-6 whatever the tolerance, and a few box contacts
come back as -DBL_MAX.  Coal's EPA on cylinders (a polytope inscribed in the Minkowski
difference) understates the depth, by 1e-6 at the 99th percentile and 6.9e-4 at worst.
On all 530 box and cylinder cases of those where Coal (tolerance 1e-12) and ours differ
by more than 1e-9, ours agrees with the brute-force references below to 3.3e-16 (a
2e5-direction search for one point inside a cylinder); those references are also the
exactness tests of the box and cylinder penetration depths.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from deplan.kernel.distance import point_segment_distance
from deplan.kernel.shape_distance import (
    BOX,
    CAPSULE,
    CYLINDER,
    PLANE,
    SHAPES,
    SPHERE,
    capsule_obstacle_clearance,
    clearances,
)
from deplan.world.coal_shapes import coal_clearance, coal_geometry, rotation_z_to

#: Agreement with Coal where Coal is exact (sphere, capsule, plane): measured 1.5e-14.
EXACT_TOL = 1e-9
#: Boxes against Coal with COAL_TIGHT away from contact: measured 1.4e-9 (GJK on nearly
#: parallel segments 1e-4 off a face).
BOX_TOL = 1e-8
#: Separated cylinders against Coal with COAL_TIGHT (bar its failures): 2.7e-10 at the 99th
#: percentile; with Coal's defaults: 3.6e-6 at most (CYLINDER_GJK_TOL).
CYLINDER_SEPARATED_TOL = 1e-8
CYLINDER_GJK_TOL = 1e-5
#: The GJK / EPA tolerance of the tight Coal reference.
COAL_TIGHT = 1e-12
NAMES = {SPHERE: "sphere", BOX: "box", CAPSULE: "capsule", CYLINDER: "cylinder", PLANE: "plane"}
#: Offsets (m) of the segment's middle from the obstacle's surface, beyond the capsule radius.
GAPS = (-0.4, -0.1, -0.01, -1e-4, -1e-7, 0.0, 1e-7, 1e-4, 0.01, 0.1, 0.5, 3.0)
I3 = np.eye(3)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (from a normalised Gaussian quaternion)."""
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_dims(rng: np.random.Generator, kind: int) -> np.ndarray:
    """Random dimensions (m) of a shape of code ``kind``, in the encoding's layout."""
    if kind == SPHERE:
        return np.array([rng.uniform(0.02, 0.6), 0.0, 0.0])
    if kind == BOX:
        return rng.uniform(0.02, 0.6, 3)
    if kind in (CAPSULE, CYLINDER):
        return np.array([rng.uniform(0.02, 0.6), rng.uniform(0.02, 0.6), 0.0])
    return np.zeros(3)


def surface_point(rng: np.random.Generator, kind: int, dims: np.ndarray) -> tuple:
    """A random point on the obstacle's surface and an outward unit normal there (local
    frame), faces, edges, corners, rims and caps all drawn."""
    if kind == SPHERE:
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        return dims[0] * n, n
    if kind == PLANE:
        return np.array([*rng.uniform(-1, 1, 2), 0.0]), np.array([0.0, 0.0, 1.0])
    if kind == CAPSULE:
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        axis = np.array([0.0, 0.0, rng.uniform(-1, 1) * dims[1]])
        return axis + dims[0] * n, n
    if kind == BOX:
        p = rng.uniform(-1, 1, 3) * dims
        n = np.zeros(3)
        for i in rng.choice(3, size=rng.integers(1, 4), replace=False):  # face, edge, corner
            side = rng.choice([-1.0, 1.0])
            p[i], n[i] = side * dims[i], side * rng.uniform(0.2, 1.0)
        return p, n / np.linalg.norm(n)
    R, h = dims[0], dims[1]  # cylinder: lateral, cap or rim
    phi = rng.uniform(0, 2 * np.pi)
    radial = np.array([np.cos(phi), np.sin(phi), 0.0])
    where = rng.integers(3)
    if where == 0:
        return R * radial + np.array([0, 0, rng.uniform(-h, h)]), radial
    side = rng.choice([-1.0, 1.0])
    if where == 1:
        return rng.uniform(0, R) * radial + np.array([0, 0, side * h]), np.array([0, 0, side])
    n = rng.uniform(0.1, 1) * radial + np.array([0, 0, side * rng.uniform(0.1, 1)])
    return R * radial + np.array([0, 0, side * h]), n / np.linalg.norm(n)


def random_case(rng: np.random.Generator, kind: int) -> tuple:
    """One capsule-obstacle pair ``(A, B, r, center, rot, dims)`` (world, m): the segment's
    middle lies ``r + gap`` off a surface point (``gap`` from GAPS, or anywhere within
    1.5 m), along a random direction, a face-parallel one, or a slightly tilted one."""
    dims, rot = random_dims(rng, kind), random_rotation(rng)
    center = rng.normal(size=3) * 0.5
    r = rng.choice([0.0, rng.uniform(0.005, 0.3)])
    p, n = surface_point(rng, kind, dims)
    gap = rng.choice(GAPS) if rng.random() < 0.8 else rng.uniform(-0.5, 1.5)
    mid = p + (r + gap) * n
    u = rng.normal(size=3)
    style = rng.integers(3)
    if style > 0:  # parallel to the tangent plane, or tilted off it by 1e-8 .. 1e-2 rad
        u -= (u @ n) * n
        if style == 2:
            u /= np.linalg.norm(u)
            u += 10.0 ** rng.uniform(-8, -2) * n
    u /= np.linalg.norm(u)
    length = rng.choice([0.0, rng.uniform(0.01, 1.5)])
    t = rng.uniform(0, 1)
    a, b = mid - t * length * u, mid + (1 - t) * length * u
    return rot @ a + center, rot @ b + center, float(r), center, rot, dims


def ours(A, B, r, kind, center, rot, dims) -> float:
    """:func:`clearances` of one pair."""
    table = clearances(A[None], B[None], [r], [kind], center[None], rot[None], dims[None])
    return float(table[0, 0])


def cases(kind: int, n: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    return [random_case(rng, kind) for _ in range(n)]


def pose(seed: int = 7) -> tuple:
    """A fixed random rigid placement ``(rot, t)``: the hand-made cases are posed by it."""
    rng = np.random.default_rng(seed)
    return random_rotation(rng), rng.normal(size=3)


# ------------------------------------------------------------------ brute-force references


def fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` nearly uniform unit vectors ``(n, 3)``."""
    i = np.arange(n) + 0.5
    polar, azimuth = np.arccos(1 - 2 * i / n), np.pi * (1 + 5**0.5) * i
    return np.stack(
        [np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)], -1
    )


#: The search grid of :func:`brute_depth`, with the six axis directions (the face and cap
#: normals, where the depth often sits at a kink that Nelder-Mead only creeps towards).
DIRECTIONS = np.vstack([fibonacci_sphere(20000), np.eye(3), -np.eye(3)])


def box_support(n: np.ndarray, dims: np.ndarray) -> np.ndarray:
    return np.abs(n) @ dims


def cylinder_support(n: np.ndarray, dims: np.ndarray) -> np.ndarray:
    return dims[0] * np.hypot(n[..., 0], n[..., 1]) + dims[1] * np.abs(n[..., 2])


def brute_depth(support, dims: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """``min_{|n| = 1} h_shape(n) - min(n.a, n.b)``: the penetration depth of the segment
    ``a``-``b`` (local frame), by a 20000-direction grid refined by Nelder-Mead from its
    8 best directions.  Every value is an upper bound of the depth."""
    from scipy.optimize import minimize

    def f(n):
        n = n / np.linalg.norm(n, axis=-1, keepdims=True)
        return support(n, dims) - np.minimum(n @ a, n @ b)

    values = f(DIRECTIONS)
    best = values.min()
    for k in np.argsort(values)[:8]:
        options = dict(xatol=1e-14, fatol=1e-16, maxiter=4000)
        res = minimize(
            lambda x: f(x[None])[0], DIRECTIONS[k], method="Nelder-Mead", options=options
        )
        best = min(best, res.fun)
    return float(best)


def box_gap(p: np.ndarray, dims: np.ndarray) -> float:
    return float(np.linalg.norm(p - np.clip(p, -dims, dims)))


def cylinder_gap(p: np.ndarray, dims: np.ndarray) -> float:
    er = max(math.hypot(p[0], p[1]) - dims[0], 0.0)
    return math.hypot(er, max(abs(p[2]) - dims[1], 0.0))


def brute_distance(gap, dims: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """``min_u gap(a + u (b - a))``: a 2001-point grid, then golden-section search between
    the best point's neighbours (``gap`` is convex along the segment) down to a bracket of
    1e-16 (SciPy's bounded Brent stops at a relative 1.5e-8 in ``u``)."""
    us = np.linspace(0, 1, 2001)
    values = [gap(a + u * (b - a), dims) for u in us]
    k = int(np.argmin(values))
    lo, hi = us[max(k - 1, 0)], us[min(k + 1, 2000)]
    best = min(values)
    ratio = (math.sqrt(5) - 1) / 2
    while hi - lo > 1e-16:
        u1, u2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        g1, g2 = gap(a + u1 * (b - a), dims), gap(a + u2 * (b - a), dims)
        best = min(best, g1, g2)
        if g1 <= g2:
            hi = u2
        else:
            lo = u1
        if u1 >= u2:
            break
    return float(best)


# ------------------------------------------------------------------ against Coal

#: Within this of contact (m) Coal's GJK/EPA hand-over is off by up to 1.3e-6 (measured on
#: boxes and cylinders, even with tolerance 1e-12; our values there agree with the
#: brute-force references to 1e-13), so there the tolerance is CONTACT_TOL.
CONTACT_BAND = 1e-5
CONTACT_TOL = 3e-6
#: Coal's EPA on cylinders with its default tolerance understates the depth by up to
#: 6.9e-4 (measured), by 1e-6 at the 99th percentile.
CYLINDER_EPA_TOL = 2e-3
#: Coal's GJK distances are never below ours beyond rounding, nor its EPA depths above.
ONE_SIDED_SLACK = 1e-10
#: Coal reports a failed query as -DBL_MAX (seen only within CONTACT_BAND, boxes).
COAL_FAILED = -1e300
N_COAL = 600


def coal_pair(case: tuple, kind: int, tight: bool) -> float:
    A, B, r, center, rot, dims = case
    return coal_clearance(A, B, r, kind, center, rot, dims, COAL_TIGHT if tight else None)


@pytest.mark.parametrize("kind", [SPHERE, CAPSULE, PLANE, BOX], ids=NAMES.get)
def test_exact_shapes_match_coal(kind):
    """Sphere, capsule and plane against Coal's defaults, box against Coal with COAL_TIGHT
    (its defaults stop GJK 1.1e-6 short on boxes)."""
    checked = 0
    for case in cases(kind, N_COAL, seed=100 + kind):
        mine = ours(*case[:3], kind, *case[3:])
        ref = coal_pair(case, kind, tight=kind == BOX)
        near = abs(mine) < CONTACT_BAND
        if ref < COAL_FAILED:
            assert near, (case, mine, ref)
            continue
        tol = EXACT_TOL if kind != BOX else CONTACT_TOL if near else BOX_TOL
        assert abs(mine - ref) <= tol, (case, mine, ref)
        checked += 1
    assert checked > 0.95 * N_COAL


def test_separated_cylinders_match_coal():
    """Coal's defaults: never below ours, at most CYLINDER_GJK_TOL above; COAL_TIGHT:
    within CYLINDER_SEPARATED_TOL but for its rare failures (at most 1 %)."""
    checked = off = 0
    for case in cases(CYLINDER, N_COAL, seed=103):
        mine = ours(*case[:3], CYLINDER, *case[3:])
        if mine < CONTACT_BAND:
            continue
        ref = coal_pair(case, CYLINDER, tight=False)
        assert -ONE_SIDED_SLACK <= ref - mine <= CYLINDER_GJK_TOL, (case, mine, ref)
        off += abs(mine - coal_pair(case, CYLINDER, tight=True)) > CYLINDER_SEPARATED_TOL
        checked += 1
    assert checked > 0.3 * N_COAL and off <= 0.01 * checked


def test_penetrating_cylinders_are_at_least_as_deep_as_coal():
    """Coal's EPA polytope is inscribed in the Minkowski difference, so its depth is a lower
    bound: ours (exact) is at least as deep, to rounding, and within CYLINDER_EPA_TOL; in
    99 % of cases within 1e-5."""
    checked = loose = 0
    for case in cases(CYLINDER, N_COAL, seed=103):
        mine = ours(*case[:3], CYLINDER, *case[3:])
        if mine > -CONTACT_BAND:
            continue
        ref = coal_pair(case, CYLINDER, tight=False)
        assert -ONE_SIDED_SLACK <= ref - mine <= CYLINDER_EPA_TOL, (case, mine, ref)
        loose += ref - mine > 1e-5
        checked += 1
    assert checked > 0.3 * N_COAL and loose <= 0.01 * checked


@pytest.mark.parametrize("kind", [BOX, CYLINDER], ids=NAMES.get)
def test_near_contact_within_coal_contact_tolerance(kind):
    for case in cases(kind, N_COAL, seed=200 + kind):
        mine = ours(*case[:3], kind, *case[3:])
        if abs(mine) >= CONTACT_BAND:
            continue
        ref = coal_pair(case, kind, tight=kind == BOX)
        assert ref < COAL_FAILED or abs(mine - ref) <= CONTACT_TOL, (case, mine, ref)


# ------------------------------------------------------------------ brute-force references


def local_segment(case: tuple) -> tuple:
    A, B, r, center, rot, dims = case
    return rot.T @ (A - center), rot.T @ (B - center), r, dims


@pytest.mark.parametrize("kind", [BOX, CYLINDER], ids=NAMES.get)
@pytest.mark.slow
def test_matches_brute_force_references(kind):
    """Separated: a dense 1-D search; penetrating: a dense search over directions (an
    independent check of the separating-axis and rim candidates, where Coal is loose)."""
    support, gap = (box_support, box_gap) if kind == BOX else (cylinder_support, cylinder_gap)
    for case in cases(kind, 60, seed=300 + kind):
        a, b, r, dims = local_segment(case)
        mine = ours(*case[:3], kind, *case[3:])
        dist = brute_distance(gap, dims, a, b)
        ref = dist - r if dist > 0 else -brute_depth(support, dims, a, b) - r
        assert abs(mine - ref) <= 1e-10, (case, mine, ref)


def rim_cases(n: int, seed: int) -> list:
    """Segments through a cylinder at a shallow angle near a cap, where the shortest push is
    perpendicular to the segment, past the rim (the half-ellipse candidates)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        R, h = rng.uniform(0.05, 0.5, 2)
        p = np.array(
            [*rng.uniform(-0.7, 0.7, 2) * R, rng.choice([-1, 1]) * rng.uniform(0.5, 1) * h]
        )
        d = np.array([*rng.normal(size=2), rng.normal() * rng.uniform(0, 0.5)])
        d /= np.linalg.norm(d)
        length, t = rng.uniform(0.1, 3) * R, rng.uniform(0, 1)
        out.append((p - t * length * d, p + (1 - t) * length * d, np.array([R, h, 0.0])))
    return out


@pytest.mark.slow
def test_cylinder_rim_depth_matches_brute_force():
    from deplan.kernel.cylinder_distance import segment_cylinder_depth

    for a, b, dims in rim_cases(80, seed=11):
        mine = segment_cylinder_depth(tuple(a), tuple(b), dims[0], dims[1])
        assert abs(mine - brute_depth(cylinder_support, dims, a, b)) <= 1e-10, (a, b, dims)


# ------------------------------------------------------------------ known answers

THETA = 0.2
# fmt: off
KNOWN = [
    # (name, kind, dims, A, B, r, expected) in the obstacle's frame
    ("box face", BOX, (1, 2, 3), (2, -0.5, 0.3), (2, 0.5, -0.3), 0.1, 0.9),
    ("box edge", BOX, (1, 2, 3), (2, 3, -1), (2, 3, 1), 0.1, math.sqrt(2) - 0.1),
    ("box corner", BOX, (1, 2, 3), (2, 3, 4), (3, 5, 7), 0.1, math.sqrt(3) - 0.1),
    ("box parallel to a face", BOX, (1, 2, 3), (-3, 2.5, 0), (3, 2.5, 0), 0.2, 0.3),
    ("box through the centre, x", BOX, (1, 2, 3), (-5, 0, 0), (5, 0, 0), 0.1, -2.1),
    ("box through the centre, z", BOX, (1, 2, 3), (0, 0, -5), (0, 0, 5), 0.1, -1.1),
    # the cross axis e_z x d = (1, 1, 0) / sqrt 2 wins: overlap (2 - 1.8) / sqrt 2
    ("box cut across an edge", BOX, (1, 1, 1), (-4.1, 5.9, 0), (5.9, -4.1, 0), 0.05,
     -0.2 / math.sqrt(2) - 0.05),
    ("box point inside", BOX, (1, 2, 3), (0.9, 0, 0), (0.9, 0, 0), 0.05, -0.15),
    ("box touching", BOX, (1, 2, 3), (1, 0, 0), (4, 0.5, 0), 0.05, -0.05),
    ("cylinder side", CYLINDER, (1, 1, 0), (3, 0, -0.5), (3, 0, 0.5), 0.1, 1.9),
    ("cylinder cap", CYLINDER, (1, 1, 0), (0.2, 0, 1.5), (-0.2, 0.1, 1.5), 0.1, 0.4),
    ("cylinder rim", CYLINDER, (1, 1, 0), (2, -1, 2), (2, 1, 2), 0.1, math.sqrt(2) - 0.1),
    ("cylinder along the axis", CYLINDER, (1, 2, 0), (0, 0, -5), (0, 0, 5), 0.1, -1.1),
    ("cylinder across the middle", CYLINDER, (1, 0.5, 0), (-5, 0, 0), (5, 0, 0), 0.1, -0.6),
    ("cylinder point inside", CYLINDER, (1, 1, 0), (0.5, 0, 0.3), (0.5, 0, 0.3), 0.05, -0.55),
    # a shallow segment under the top cap: pushed along (-sin t, 0, cos t), past the rim
    ("cylinder rim push", CYLINDER, (1, 1, 0),
     (-3 * math.cos(THETA), 0, 0.9 - 3 * math.sin(THETA)),
     (3 * math.cos(THETA), 0, 0.9 + 3 * math.sin(THETA)), 0.05,
     -(math.sin(THETA) + 0.1 * math.cos(THETA)) - 0.05),
    ("plane parallel", PLANE, (0, 0, 0), (-1, 0, 0.5), (1, 0, 0.5), 0.2, 0.3),
    ("plane parallel, below", PLANE, (0, 0, 0), (-1, 0, -0.3), (1, 0, -0.3), 0.2, -0.5),
    ("plane tilted", PLANE, (0, 0, 0), (0, 0, 1), (1, 0, -1), 0.1, -1.1),
    ("sphere beside", SPHERE, (0.5, 0, 0), (-1, 1, 0), (1, 1, 0), 0.1, 0.4),
    ("sphere through", SPHERE, (0.5, 0, 0), (-1, 0, 0), (1, 0, 0), 0.1, -0.6),
    ("capsule parallel", CAPSULE, (0.2, 1, 0), (1, 0, -0.5), (1, 0, 0.5), 0.1, 0.7),
    ("capsule crossing", CAPSULE, (0.2, 1, 0), (-1, 0, 0), (1, 0, 0), 0.1, -0.3),
]
# fmt: on


@pytest.mark.parametrize("name, kind, dims, A, B, r, expected", KNOWN, ids=[k[0] for k in KNOWN])
def test_known_answers(name, kind, dims, A, B, r, expected):
    """Each case in its own frame and posed anywhere (the clearance is rigid-invariant)."""
    dims, A, B = np.array(dims, float), np.array(A, float), np.array(B, float)
    assert ours(A, B, r, kind, np.zeros(3), I3, dims) == pytest.approx(expected, abs=1e-12)
    rot, t = pose()
    posed = ours(rot @ A + t, rot @ B + t, r, kind, t, rot, dims)
    assert posed == pytest.approx(expected, abs=1e-12)


def point_clearance(p: np.ndarray, r: float, kind: int, dims: np.ndarray) -> float:
    """The signed clearance of the ball of radius ``r`` at ``p`` (local frame): the signed
    distance function of each solid, minus ``r``."""
    if kind == SPHERE:
        return float(np.linalg.norm(p)) - dims[0] - r
    if kind == CAPSULE:
        axis = np.array([0.0, 0.0, np.clip(p[2], -dims[1], dims[1])])
        return float(np.linalg.norm(p - axis)) - dims[0] - r
    if kind == PLANE:
        return p[2] - r
    if kind == BOX:
        gap = box_gap(p, dims)
        return (gap if gap > 0 else -np.min(dims - np.abs(p))) - r
    gap = cylinder_gap(p, dims)
    inside = min(dims[0] - math.hypot(p[0], p[1]), dims[1] - abs(p[2]))
    return (gap if gap > 0 else -inside) - r


@pytest.mark.parametrize("kind", SHAPES, ids=NAMES.get)
def test_zero_length_segments_are_balls(kind):
    rng = np.random.default_rng(400 + kind)
    for _ in range(300):
        dims = random_dims(rng, kind)
        p = rng.uniform(-1, 1, 3) * (np.max(dims) + 0.5)
        r = rng.uniform(0, 0.2)
        mine = ours(p, p.copy(), r, kind, np.zeros(3), I3, dims)
        assert mine == pytest.approx(point_clearance(p, r, kind, dims), abs=1e-12)


@pytest.mark.parametrize(
    "kind, dims",
    [
        (BOX, (1, 1, 0)),
        (BOX, (1, 0, 0)),
        (CYLINDER, (1, 0, 0)),
        (CYLINDER, (0, 1, 0)),
        (CAPSULE, (0, 1, 0)),
        (SPHERE, (0, 0, 0)),
    ],
    ids=["plate", "stick", "disc", "needle", "bare segment", "point"],
)
def test_zero_thickness_obstacles_match_coal(kind, dims):
    dims = np.array(dims, float)
    rng = np.random.default_rng(500)
    for _ in range(100):
        A, B = rng.uniform(-1.5, 1.5, (2, 3))
        r = rng.uniform(0.01, 0.2)
        mine = ours(A, B, r, kind, np.zeros(3), I3, dims)
        ref = coal_clearance(A, B, r, kind, np.zeros(3), I3, dims, COAL_TIGHT)
        if abs(mine) >= CONTACT_BAND and ref > COAL_FAILED and (kind != CYLINDER or mine > 0):
            assert mine == pytest.approx(ref, abs=1e-8), (A, B, r)
        assert (mine < 0) == (ref < 0) or abs(mine) < CONTACT_BAND


def test_sphere_is_point_segment_distance_bit_for_bit():
    rng = np.random.default_rng(600)
    for _ in range(200):
        A, B, c = rng.normal(size=(3, 3))
        r, R = rng.uniform(0, 0.3, 2)
        expected = point_segment_distance(A, B, c) - r - R
        assert ours(A, B, r, SPHERE, c, random_rotation(rng), np.array([R, 0, 0])) == expected


# ------------------------------------------------------------------ properties

#: Slack (m) of the Lipschitz bounds: rounding of clearances of a few metres.
LIPSCHITZ_SLACK = 1e-12
STEPS = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)
SCALES = st.sampled_from([1e-9, 1e-6, 1e-3, 0.1, 1.0])
LIPSCHITZ = settings(max_examples=400, derandomize=True, deadline=None, database=None)


@LIPSCHITZ
@given(kind=st.sampled_from(SHAPES), seed=st.integers(0, 2**32 - 1), step=STEPS, scale=SCALES)
def test_translating_the_obstacle_moves_the_clearance_by_at_most_the_translation(
    kind, seed, step, scale
):
    """``|f(center + delta) - f(center)| <= |delta|``, penetration included: the certified
    sweep's bound on how fast an obstacle's motion can eat a clearance."""
    A, B, r, center, rot, dims = random_case(np.random.default_rng(seed), kind)
    delta = np.array(step) * scale
    before = ours(A, B, r, kind, center, rot, dims)
    after = ours(A, B, r, kind, center + delta, rot, dims)
    assert abs(after - before) <= np.linalg.norm(delta) + LIPSCHITZ_SLACK


@LIPSCHITZ
@given(
    kind=st.sampled_from(SHAPES),
    seed=st.integers(0, 2**32 - 1),
    step_a=STEPS,
    step_b=STEPS,
    scale=SCALES,
)
def test_moving_the_link_ends_moves_the_clearance_by_at_most_the_larger_move(
    kind, seed, step_a, step_b, scale
):
    """Moving ``A`` by ``da`` and ``B`` by ``db`` moves every point of the segment by at most
    ``max(|da|, |db|)``, so the clearance changes by at most that."""
    A, B, r, center, rot, dims = random_case(np.random.default_rng(seed), kind)
    da, db = np.array(step_a) * scale, np.array(step_b) * scale
    before = ours(A, B, r, kind, center, rot, dims)
    after = ours(A + da, B + db, r, kind, center, rot, dims)
    bound = max(np.linalg.norm(da), np.linalg.norm(db))
    assert abs(after - before) <= bound + LIPSCHITZ_SLACK


@settings(max_examples=200, derandomize=True, deadline=None, database=None)
@given(kind=st.sampled_from(SHAPES), seed=st.integers(0, 2**32 - 1))
def test_clearance_is_rigid_invariant_and_symmetric_in_the_segment_ends(kind, seed):
    rng = np.random.default_rng(seed)
    A, B, r, center, rot, dims = random_case(rng, kind)
    value = ours(A, B, r, kind, center, rot, dims)
    assert ours(B, A, r, kind, center, rot, dims) == pytest.approx(value, abs=1e-12)
    turn, shift = random_rotation(rng), rng.normal(size=3)
    moved = ours(
        turn @ A + shift, turn @ B + shift, r, kind, turn @ center + shift, turn @ rot, dims
    )
    assert moved == pytest.approx(value, abs=1e-11)


# ------------------------------------------------------------------ API


def test_clearances_is_the_table_of_pairs():
    rng = np.random.default_rng(700)
    links = [random_case(rng, int(k)) for k in rng.integers(0, 5, 4)]
    A = np.array([c[0] for c in links])
    B = np.array([c[1] for c in links])
    r = np.array([c[2] for c in links])
    kinds = np.array(SHAPES * 2)
    obstacles = [random_case(rng, int(k)) for k in kinds]
    centers = np.array([o[3] for o in obstacles])
    rots = np.array([o[4] for o in obstacles])
    dims = np.array([o[5] for o in obstacles])
    table = clearances(A, B, r, kinds, centers, rots, dims)
    assert table.shape == (4, 10)
    for c in range(4):
        for j in range(10):
            args = (A[c], B[c], r[c], int(kinds[j]), centers[j], rots[j], dims[j])
            assert table[c, j] == ours(*args)
            assert table[c, j] == pytest.approx(coal_clearance(*args), abs=CYLINDER_EPA_TOL)


def test_the_pair_function_is_callable_from_compiled_code():
    import numba

    @numba.njit
    def first(A, B, r, kinds, centers, rots, dims):
        return capsule_obstacle_clearance(A[0], B[0], r[0], kinds[0], centers[0], rots[0], dims[0])

    A, B = np.array([[0.0, 0.0, 2.0]]), np.array([[0.0, 1.0, 2.0]])
    args = (A, B, np.array([0.1]), np.array([BOX]), np.zeros((1, 3)), I3[None], np.ones((1, 3)))
    assert first(*args) == pytest.approx(0.9, abs=1e-15)


def test_unknown_shape_codes_give_nan():
    table = clearances(
        np.zeros((1, 3)), np.ones((1, 3)), [0.1], [9], np.zeros((1, 3)), I3[None], np.ones((1, 3))
    )
    assert np.isnan(table[0, 0])
    with pytest.raises(ValueError):
        coal_geometry(9, np.ones(3))


def test_mismatched_link_arrays_are_refused():
    with pytest.raises(ValueError):
        clearances(
            np.zeros((2, 3)),
            np.zeros((3, 3)),
            [0.1, 0.1],
            [BOX],
            np.zeros((1, 3)),
            I3[None],
            np.ones((1, 3)),
        )


def test_coal_shapes_take_full_lengths():
    box = coal_geometry(BOX, np.array([0.1, 0.2, 0.3]))
    assert np.allclose(box.halfSide, [0.1, 0.2, 0.3])
    capsule = coal_geometry(CAPSULE, np.array([0.1, 0.4, 0.0]))
    assert (capsule.radius, capsule.halfLength) == pytest.approx((0.1, 0.4))
    cylinder = coal_geometry(CYLINDER, np.array([0.1, 0.4, 0.0]))
    assert (cylinder.radius, cylinder.halfLength) == pytest.approx((0.1, 0.4))
    plane = coal_geometry(PLANE, np.zeros(3))
    assert np.allclose(plane.n, [0, 0, 1]) and plane.d == 0.0


DIRECTIONS_TO_TURN_TO = [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0.3, -0.2, -0.9), (1e-13, 0, -1)]


@pytest.mark.parametrize("v", DIRECTIONS_TO_TURN_TO)
def test_rotation_z_to_takes_z_to_v(v):
    v = np.array(v, float)
    rot = rotation_z_to(v)
    assert rot @ rot.T == pytest.approx(I3, abs=1e-12)
    assert np.linalg.det(rot) == pytest.approx(1.0)
    assert rot[:, 2] == pytest.approx(v / np.linalg.norm(v), abs=1e-12)


def test_shape_codes_match_the_world_model():
    from deplan.world import shapes
    assert (shapes.SPHERE, shapes.BOX, shapes.CAPSULE, shapes.CYLINDER, shapes.PLANE) == SHAPES
