"""The validator's own check of a plan's *resting* capsule ends, and what it then measures.

A plan's floor entry may list ``resting_ends``: ``[capsule, "a" or "b"]`` for capsule ends
that never touch the floor although they always lie within the safety margin of it (the
UR5's upper arm round its shoulder-lift axis).  The planner leaves such an end out of the
floor pair (``docs/scenario-format.md``, ``[world]``): a capsule with one resting end is
measured against the floor by the ball of its radius at its other end, and a capsule
with both ends resting not at all.  This module checks the claim from the URDF alone
(Pinocchio; none of :mod:`deplan.robot.floor_contact`):

* the end's capsule hangs on a revolute joint ``k`` whose parent chain cannot change
  heights over the floor (:func:`vertical_motion` of ``k``'s parent
  is None: every joint before it turns about the floor's normal ``n``);
* then ``k``'s axis keeps its tilt to ``n`` and its points their heights, whatever those
  joints do, and an end at distance ``rho`` from the axis (foot ``f``) never comes below
  the height ``n . (f - c) - rho sqrt(1 - (u . n)^2)`` over the floor's centre ``c``
  (``u`` the axis, at q = 0); the claim holds when that, less the capsule's radius, is
  ``>= 0`` and the floor is static.

A claim that fails is a problem, and the whole capsule is measured against the floor.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

#: How far (rad, m) from vertical a joint axis of an exempt capsule may be.
AXIS_TOLERANCE = 1e-9
#: Pinocchio joint models with one revolute degree of freedom (bounded or continuous).
REVOLUTE = (
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
)


def vertical_motion(model: pin.Model, joint_id: int, normal: np.ndarray) -> tuple[str, str] | None:
    """The first joint between the root and joint ``joint_id`` that can move the joint's
    points along ``normal`` (unit, world), and why, or None when none can: every joint on
    the way is revolute, its axis along ``normal`` at q = 0 (the neutral configuration),
    with no motion along ``normal`` (the world-frame Jacobian column ``(v, w)`` has
    ``w x n = 0`` and ``v . n = 0``)."""
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    n = np.asarray(normal, dtype=float)
    joint = joint_id
    while joint > 0:
        jmodel, name = model.joints[joint], model.names[joint]
        kind = jmodel.shortname()
        if kind not in REVOLUTE:
            return name, f"is a {kind.removeprefix('JointModel')} joint, not a revolute one"
        column = pin.getJointJacobian(model, data, joint, pin.ReferenceFrame.WORLD)[:, jmodel.idx_v]
        v, w = column[:3], column[3:]
        if np.linalg.norm(np.cross(w, n)) > AXIS_TOLERANCE or abs(v @ n) > AXIS_TOLERANCE:
            axis = np.round(w / np.linalg.norm(w), 6).tolist()
            return name, f"turns about {axis} (world, at q = 0), not the vertical {n.tolist()}"
        joint = model.parents[joint]
    return None


def lowest_height(model: pin.Model, cap, end: str, normal: np.ndarray, centre: np.ndarray):
    """The lowest height (m) over the floor that end ``end`` ("a" or "b") of ``cap`` can
    reach, its radius taken off, or None when the module's conditions fail."""
    k = cap.joint_id
    if k == 0 or model.joints[k].shortname() not in REVOLUTE:
        return None
    if vertical_motion(model, int(model.parents[k]), normal) is not None:
        return None
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    w = pin.getJointJacobian(model, data, k, pin.ReferenceFrame.WORLD)[3:, model.joints[k].idx_v]
    u = w / np.linalg.norm(w)
    origin = data.oMi[k].translation
    point = data.oMi[k].act(cap.a_joint if end == "a" else cap.b_joint)
    foot = origin + float((point - origin) @ u) * u
    rho = float(np.linalg.norm(point - foot))
    tilt = math.sqrt(max(0.0, 1.0 - float(u @ normal) ** 2))
    return float(normal @ (foot - centre)) - rho * tilt - cap.radius


def checked_resting_ends(
    robot, plan, floor: int, problems: list[str], checks: dict[str, bool]
) -> dict[int, set[str]]:
    """``{capsule: {ends that rest}}`` of the plan's ``resting_ends`` that hold for the floor
    ``floor`` (its index in the plan's obstacles); each that fails is a problem and sets
    ``checks["resting_ends"]`` False."""
    world = plan.world_obstacles if plan.world_obstacles is not None else plan.obstacles
    normal, centre = world.rotations[floor][:, 2], world.centers[floor]
    moving = bool(world.key_count[floor]) or bool(np.any(world.velocities[floor] != 0))
    held: dict[int, set[str]] = {}
    claims = tuple(getattr(plan, "floor_resting_ends", ()) or ())
    for c, end in claims:
        cap = robot.capsules[c]
        low = None if moving else lowest_height(robot.model, cap, end, normal, centre)
        if low is not None and low >= 0.0:
            held.setdefault(c, set()).add(end)
            continue
        why = (
            "the floor moves"
            if moving
            else (
                "its joint's parents can change its height, or its joint is not revolute"
                if low is None
                else f"it can come {-low * 1000:.1f} mm into the floor"
            )
        )
        checks["resting_ends"] = False
        problems.append(
            f"the floor's resting_ends lists end {end} of capsule {c} '{cap.name}', but {why}: "
            f"the whole capsule is measured against the floor"
        )
    if claims:
        checks.setdefault("resting_ends", True)
    return held


def both_ends_rest(held: dict[int, set[str]], capsule: int) -> bool:
    """Whether both ends of ``capsule`` rest (rule (c): exempt from the floor)."""
    return held.get(capsule, set()) >= {"a", "b"}
