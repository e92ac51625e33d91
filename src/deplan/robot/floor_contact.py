"""Which collision capsules stand on the floor, and are exempt from clearing it.

A robot's base and the links turning on it about a vertical axis rest on (or dip into)
the floor by construction: holding them to clear the floor would refuse every plan.
The rule (also in ``docs/scenario-format.md``, ``[world]``), for the floor at height
``h`` (m) and the safety margin ``m`` (m): capsule ``c`` is **exempt** from the floor
(its floor pair is never checked) iff

(a) no joint can change its height: every joint between the root and the capsule's link
    is revolute with its world axis vertical, ``|axis . z| >= 1 - AXIS_TOLERANCE`` at the
    neutral configuration, or there is no joint (the capsule is fixed to the base).  A
    rotation about a vertical axis keeps every height, and a chain of such joints keeps
    its axes vertical in every configuration, so (a) holds everywhere once it holds at
    the neutral configuration; and
(b) it touches the floor: its floor clearance at the neutral configuration,
    ``min(z_A, z_B) - h - r`` (m, ``A``, ``B`` its segment's world ends, ``r`` its
    radius), is below ``m``.

By (a) that clearance is the same in every configuration, so an exempt capsule never
gets closer to the floor than it starts.

**Resting ends.**  A capsule on the link of the first joint of its chain that can change
heights (every joint before it a vertical revolute, as in (a)), that joint ``k``
revolute, has ends whose lowest height is known: an end at distance ``rho`` from ``k``'s
axis (unit ``u``), whose foot on the axis is at height ``z_f``, never goes below
``z_f - rho sqrt(1 - u_z^2)`` (the joints before ``k`` keep heights and the axis' tilt).
An end **rests** when its lowest floor clearance ``G = z_f - rho sqrt(1 - u_z^2) - h - r``
satisfies ``0 <= G < m``: it never touches the floor, but always lies within the margin
(the UR5's upper arm round its shoulder-lift axis, 4 mm above the base's top).  Then

(c) a capsule whose two ends rest is exempt too: its segment's lowest point is an end,
    so it never touches the floor;
(d) of a capsule with one resting end, only the other end (a ball of radius ``r`` there)
    is checked against the floor: that is the capsule's floor clearance whenever the
    capsule is closer than ``G`` (which the resting end never is), never below it, and
    negative exactly when the capsule's is.
"""

from __future__ import annotations

import logging

import numpy as np
import pinocchio as pin

from deplan.kernel.obstacles import END_A, END_B, SEGMENT
from deplan.robot.model import Robot

log = logging.getLogger(__name__)

#: ``|axis . z| >= 1 - AXIS_TOLERANCE`` counts as a vertical axis.
AXIS_TOLERANCE = 1e-9
__all__ = ["END_A", "END_B", "SEGMENT", "floor_ends", "floor_exempt"]


def _neutral(robot: Robot) -> tuple[pin.Data, dict[int, tuple[np.ndarray, np.ndarray]]]:
    """Data at the neutral configuration, and per revolute joint its world axis (unit)
    and origin there (joints that are not revolute are left out)."""
    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    axes = {}
    for j in range(1, model.njoints):
        column = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)[
            :, model.joints[j].idx_v
        ]
        # a revolute joint's twist in WORLD is (p x w, w): w its axis, p its origin
        axis, origin = column[3:], data.oMi[j].translation
        norm = float(np.linalg.norm(axis))
        if model.joints[j].nv == 1 and norm > 0.0:
            if np.allclose(column[:3], np.cross(origin, axis), atol=1e-9):
                axes[j] = (axis / norm, origin.copy())
    return data, axes


def height_fixed_joints(robot: Robot) -> np.ndarray:
    """``(njoints,)`` bool: whether joints 1 .. j of joint j's chain are all revolute about
    a world-vertical axis at the neutral configuration (the root, entry 0, is True)."""
    model = robot.model
    _, axes = _neutral(robot)
    fixed = np.ones(model.njoints, dtype=bool)
    for j in range(1, model.njoints):
        vertical = j in axes and abs(float(axes[j][0][2])) >= 1.0 - AXIS_TOLERANCE
        fixed[j] = bool(vertical and fixed[model.parents[j]])
    return fixed


def floor_clearances(robot: Robot, floor_height: float) -> np.ndarray:
    """``(C,)``: each capsule's floor clearance at the neutral configuration,
    ``min(z_A, z_B) - floor_height - r`` (m)."""
    data, _ = _neutral(robot)
    out = np.empty(len(robot.capsules))
    for c, cap in enumerate(robot.capsules):
        placement = data.oMi[cap.joint_id]
        low = min(placement.act(cap.a_joint)[2], placement.act(cap.b_joint)[2])
        out[c] = low - float(floor_height) - cap.radius
    return out


def lowest_end_clearances(robot: Robot, floor_height: float) -> np.ndarray:
    """``(C, 2)``: the lowest floor clearance (m) each capsule end (A, B) can have, ``G`` of
    the module's notes, for capsules on the link of their chain's first joint that can
    change heights, that joint revolute; ``-inf`` for the others (no bound known)."""
    model = robot.model
    data, axes = _neutral(robot)
    fixed = height_fixed_joints(robot)
    out = np.full((len(robot.capsules), 2), -np.inf)
    for c, cap in enumerate(robot.capsules):
        k = cap.joint_id
        if k == 0 or fixed[k] or not fixed[model.parents[k]] or k not in axes:
            continue
        u, origin = axes[k]
        placement = data.oMi[k]
        for e, end in enumerate((cap.a_joint, cap.b_joint)):
            p = placement.act(end)
            foot = origin + float((p - origin) @ u) * u
            rho = float(np.linalg.norm(p - foot))
            low = foot[2] - rho * np.sqrt(max(0.0, 1.0 - float(u[2]) ** 2))
            out[c, e] = low - float(floor_height) - cap.radius
    return out


def resting_ends(robot: Robot, floor_height: float, margin: float) -> np.ndarray:
    """``(C, 2)`` bool: the capsule ends (A, B) that rest (``0 <= G < margin``)."""
    lowest = lowest_end_clearances(robot, floor_height)
    return (lowest >= 0.0) & (lowest < float(margin))


def floor_exempt(robot: Robot, floor_height: float, margin: float) -> np.ndarray:
    """``(C,)`` bool: the capsules exempt from the floor at ``floor_height`` (m), rules (a)
    and (b), or (c), of the module's notes, with ``margin`` (m) the safety margin.  Logs
    the exempt capsules at INFO."""
    if not robot.capsules:
        return np.zeros(0, dtype=bool)
    fixed = height_fixed_joints(robot)
    joints = np.array([cap.joint_id for cap in robot.capsules], dtype=np.int64)
    touching = floor_clearances(robot, floor_height) < float(margin)
    exempt = (fixed[joints] & touching) | resting_ends(robot, floor_height, margin).all(axis=1)
    if exempt.any():
        names = ", ".join(robot.capsules[c].name for c in np.flatnonzero(exempt))
        log.info(
            "floor at z = %g m: capsules exempt from it (standing on it, within the %g m "
            "margin): %s",
            floor_height,
            margin,
            names,
        )
    return exempt


def floor_ends(robot: Robot, floor_height: float, margin: float) -> np.ndarray:
    """``(C,)`` int8: what of each capsule is checked against the floor, rule (d) of the
    module's notes: :data:`END_B` when only its end A rests, :data:`END_A` when only its
    end B rests, else :data:`SEGMENT` (exempt capsules included: their pair is not
    checked at all).  Logs the capsules checked by one end at INFO."""
    rest = resting_ends(robot, floor_height, margin)
    ends = np.full(len(robot.capsules), SEGMENT, dtype=np.int8)
    ends[rest[:, 0] & ~rest[:, 1]] = END_B
    ends[rest[:, 1] & ~rest[:, 0]] = END_A
    for c in np.flatnonzero(ends != SEGMENT):
        log.info(
            "floor at z = %g m: capsule %s checked by its end %s only (the other rests within "
            "the %g m margin, never touching)",
            floor_height,
            robot.capsules[c].name,
            "A" if ends[c] == END_A else "B",
            margin,
        )
    return ends
