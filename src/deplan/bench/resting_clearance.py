"""How close a sphere on a keyframed course comes to an arm at rest: exact, over an interval.

The arm at rest at ``q`` is its capsules, axis ``A_c B_c`` (world, m) and radius ``r_c``
(:func:`arm_at_rest`).  A sphere of radius ``R`` whose centre runs the straight piece
``P Q`` of its course (keyframes are linear between keys) keeps from capsule ``c`` the
clearance

    min_{u in [0, 1]} d(P + u (Q - P), A_c B_c) - r_c - R  =  d(PQ, A_c B_c) - r_c - R,

``d(PQ, A_c B_c)`` the distance between the two segments (:func:`deplan.geometry.
segment_distance`, exact).  The smallest of these over the pieces of the course within
``[t0, t1]`` (the first cut at ``t0``, the last at ``t1``) is the smallest signed clearance
over that whole interval -- no sampling, so no sphere passes through a capsule between
samples however fast it flies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deplan.geometry import segment_distance
from deplan.world.motion import Keyframes


@dataclass(frozen=True, eq=False)
class RestingArm:
    """The capsules of an arm at rest: axis ends ``a``, ``b`` ``(C, 3)`` (world, m) and
    radii ``radius`` ``(C,)`` (m)."""

    a: np.ndarray
    b: np.ndarray
    radius: np.ndarray


def arm_at_rest(backend, q: np.ndarray) -> RestingArm:
    """The capsules of ``backend``'s robot at the configuration ``q`` (rad)."""
    A, B = backend.segments(np.asarray(q, dtype=float)[None, None])
    radius = np.array([c.radius for c in backend.robot.capsules], dtype=float)
    return RestingArm(A[0, 0], B[0, 0], radius)


def course_pieces(keys: Keyframes, t0: float, t1: float) -> np.ndarray:
    """The centres ``(P + 1, 3)`` (m) bounding the ``P`` straight pieces of ``keys`` within
    ``[t0, t1]`` (s): the centre at ``t0``, at every key between, and at ``t1``."""
    inner = keys.t[(keys.t > t0) & (keys.t < t1)]
    return keys.at(np.concatenate([[t0], inner, [t1]]))


def point_clearance(arm: RestingArm, point: np.ndarray, radius: float) -> float:
    """The signed clearance (m) between ``arm`` and a sphere of ``radius`` (m) at ``point``."""
    p = np.asarray(point, dtype=float)
    gaps = [segment_distance(*p, *p, *a, *b) - r for a, b, r in zip(arm.a, arm.b, arm.radius)]
    return float(min(gaps, default=np.inf) - radius)


def course_clearance(
    arm: RestingArm, keys: Keyframes, radius: float, t0: float, t1: float
) -> float:
    """The smallest signed clearance (m) between ``arm`` and a sphere of ``radius`` (m) on
    the course ``keys`` during ``[t0, t1]`` (s; ``t0 = t1``: at that instant)."""
    points = course_pieces(keys, t0, t1)
    best = np.inf
    for p, q in zip(points[:-1], points[1:]):
        for a, b, r in zip(arm.a, arm.b, arm.radius):
            best = min(best, segment_distance(*p, *q, *a, *b) - r)
    return float(best - radius)
