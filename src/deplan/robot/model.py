"""A robot arm: Pinocchio model, collision capsules, limits (the data; loading is in
:mod:`deplan.robot.loading`).

The :class:`Robot` is immutable model data.  Mutable Pinocchio/Coal workspaces
(``pin.Data``, ``pin.GeometryData``) belong to the backends that use them.

Collision geometry is one or more capsules per link: the URDF's own capsules
and spheres when a link has only those (a ``<cylinder>`` with Pinocchio's
``<collision_checking><capsule/>`` tag), otherwise one capsule fitted to all
of the link's collision shapes, or to its visual shapes when it has no
collision geometry (:mod:`deplan.robot.capsule_fit`), or, in the ``tight`` collision
model, a few capsules whose union covers the link (:mod:`deplan.robot.tight_fit`).
Fitted capsules are cached on disk (:mod:`deplan.robot.capsule_cache`).  A scenario may
replace any link's capsules.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from deplan.errors import RobotModelError
from deplan.robot.drive import DriveModel

#: Pinocchio joint models deplan plans for: one revolute degree of freedom with limits.
REVOLUTE_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
GRAVITY = 9.81  # m/s^2, Pinocchio's default |model.gravity|
#: The paper's 3-DOF arm, shipped with the package (a copy of the repository's
#: ``urdf/arm3dof.urdf``, kept identical by a test).
PAPER_ARM_URDF = Path(__file__).resolve().parent / "data" / "arm3dof.urdf"


@dataclass(frozen=True, eq=False)
class Capsule:
    """A capsule: every point within ``radius`` of the segment ``a``-``b``.

    ``a`` and ``b`` are in the frame of ``link`` (m), as in the plan JSON;
    ``a_joint`` and ``b_joint`` are the same points in the frame of the Pinocchio
    joint ``joint_id`` that moves the link, which is what forward kinematics uses.
    A sphere is a capsule with ``a == b``.  ``source`` says where it came from:
    ``urdf``, ``fitted-collision``, ``fitted-visual`` or ``scenario``.
    """

    name: str
    link: str
    joint_id: int
    a: np.ndarray
    b: np.ndarray
    a_joint: np.ndarray
    b_joint: np.ndarray
    radius: float
    source: str = "urdf"


@dataclass(frozen=True, eq=False)
class CapsuleSpec:
    """A capsule in a link's frame (m): what the URDF, the fit, the cache or a scenario give."""

    link: str
    a: np.ndarray
    b: np.ndarray
    radius: float
    source: str = "scenario"


@dataclass(frozen=True, eq=False)
class LimitOverrides:
    """Joint limits that replace the URDF's (rad, rad/s, rad/s^2); None keeps the URDF's
    (for ``acceleration``, which URDFs do not hold: the known arm's default, or unknown)."""

    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    velocity: np.ndarray | None = None
    acceleration: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Robot:
    """A fixed-base arm of revolute joints with capsule collision geometry.

    Attributes are SI: joint limits in rad, velocity limits in rad/s, acceleration
    limits in rad/s^2, effort limits in N m.  An acceleration or effort limit of
    ``inf`` is *unknown* (a URDF effort of 0 or none, an arm without a known
    acceleration limit): the executed motion is not checked against it.
    ``self_pairs`` are the capsule index pairs checked for self-collision: links
    that are not adjacent (not moved by the same joint or by a joint and its
    parent) and whose pair the SRDF does not disable.
    """

    name: str
    urdf_path: Path
    model: pin.Model
    capsules: tuple[Capsule, ...]
    ee_frame: str
    ee_frame_id: int
    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity_limit: np.ndarray
    package_dirs: tuple[Path, ...] = field(default=())
    self_pairs: tuple[tuple[int, int], ...] = field(default=())
    srdf_path: Path | None = None
    locked_joints: Mapping[str, float] = field(default_factory=dict)
    bare_links: tuple[str, ...] = field(default=())
    #: rad/s^2 per joint (inf: unknown); see :mod:`deplan.robot.known` for the defaults
    acceleration_limit: np.ndarray | None = None
    #: N m per joint, from the URDF (inf: unknown)
    effort_limit: np.ndarray | None = None
    #: whether self-collision is checked at all (``[robot] self_collision``)
    self_collision: bool = True
    #: the joints' drives (:class:`deplan.robot.drive.DriveModel`), for the electrical
    #: energy; None: unknown (the mechanical energy only)
    drive: DriveModel | None = None
    #: how fitted capsules were made: ``single`` (one per link) or ``tight`` (a few per
    #: link, :mod:`deplan.robot.tight_fit`)
    collision_model: str = "single"

    def __post_init__(self) -> None:
        unknown = np.full(self.model.nq, np.inf)
        if self.acceleration_limit is None:
            object.__setattr__(self, "acceleration_limit", unknown)
        if self.effort_limit is None:
            object.__setattr__(self, "effort_limit", unknown.copy())

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def moving_mass(self) -> float:
        """Total mass carried by the joints (kg)."""
        return float(sum(self.model.inertias[j].mass for j in range(1, self.model.njoints)))

    @property
    def arm_length(self) -> float:
        """Sum of the joint-to-joint distances from the second joint to the end effector (m).

        This is the paper's ``L2 + L3`` for the 3-DOF arm (the column ``L1``
        below the shoulder is left out); it is the length scale of the cost.
        """
        model = self.model
        frame = model.frames[self.ee_frame_id]
        chain = []  # joints from the end effector up to the base
        joint = frame.parentJoint
        while joint > 0:
            chain.append(joint)
            joint = model.parents[joint]
        beyond_second = chain[:-2]  # joints whose placement hangs off the second joint or later
        total = float(np.linalg.norm(frame.placement.translation)) + sum(
            float(np.linalg.norm(model.jointPlacements[j].translation)) for j in beyond_second
        )
        if total <= 0.0:
            raise RobotModelError(
                f"robot '{self.name}': the end effector sits on its second joint; "
                f"no arm length to scale the cost by"
            )
        return total

    def capsule_reach(self) -> np.ndarray:
        """``R[c, j]``: a bound on the distance from joint j to any point of capsule c (m).

        Adds up the joint-to-joint offsets down the chain from joint j to the
        capsule, its far end and its radius; 0 where joint j does not move
        capsule c.  A joint turning by ``dq`` moves no point of capsule c by
        more than ``R[c, j] |dq|``.
        """
        model = self.model
        reach = np.zeros((len(self.capsules), self.nq))
        for c, cap in enumerate(self.capsules):
            distance = max(np.linalg.norm(cap.a_joint), np.linalg.norm(cap.b_joint)) + cap.radius
            joint = cap.joint_id
            while joint > 0:
                reach[c, model.joints[joint].idx_q] = distance
                distance += float(np.linalg.norm(model.jointPlacements[joint].translation))
                joint = model.parents[joint]
        return reach

    def motion_radius(self) -> np.ndarray:
        """Upper bound, per joint, on the distance from that joint to any collision point (m).

        A joint turning by ``dq`` rad moves no point of a link it carries by more
        than ``motion_radius[j] * |dq|``, and the distance between any two
        capsules of the arm changes by no more than ``sum_j |dq_j| motion_radius[j]``.
        Collision checks derive their sampling from it.
        """
        return self.capsule_reach().max(axis=0, initial=0.0)

    def capsule_reach_near(self, q: np.ndarray, joint_step: np.ndarray) -> np.ndarray:
        """:meth:`capsule_reach` for configurations within ``joint_step`` (rad) of ``q``.

        For a revolute joint what matters is a point's distance from the joint's
        *axis*, which no joint upstream changes.  At ``q`` it is measured exactly
        (the farther capsule end, plus the radius: distance to a line is convex
        along the segment); joints downstream of j can move the capsule by at most
        ``sum_k joint_step_k R[c, k]`` more within the step.  The smaller of this
        and the configuration-free bound is returned.
        """
        model = self.model
        chain = self.capsule_reach()
        step = np.abs(np.asarray(joint_step, dtype=float))
        data = model.createData()
        pin.computeJointJacobians(model, data, np.asarray(q, dtype=float))
        axes = {}
        for j in range(1, model.njoints):
            jac = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)
            axes[j] = (data.oMi[j].translation, jac[3:, model.joints[j].idx_v])
        reach = chain.copy()
        for c, cap in enumerate(self.capsules):
            placement = data.oMi[cap.joint_id]
            ends = np.array([placement.act(cap.a_joint), placement.act(cap.b_joint)])
            downstream = 0.0  # how far joints below j can move the capsule in one step
            joint = cap.joint_id
            while joint > 0:
                idx = model.joints[joint].idx_q
                origin, axis = axes[joint]
                offset = np.cross(ends - origin, axis / np.linalg.norm(axis))
                measured = float(np.linalg.norm(offset, axis=1).max()) + cap.radius + downstream
                reach[c, idx] = min(chain[c, idx], measured)
                downstream += step[idx] * chain[c, idx]
                joint = model.parents[joint]
        return reach

    def self_pair_reach(self, capsule_reach: np.ndarray | None = None) -> np.ndarray:
        """``(P, nq)``: per self-collision pair, how much each joint moves the two capsules
        relative to each other (m per rad), from ``capsule_reach`` (default
        :meth:`capsule_reach`).

        Two capsules move relative to each other only through the joints that move
        one but not the other; the distance between them changes by at most
        ``sum_j |dq_j| row[j]``.
        """
        reach = self.capsule_reach() if capsule_reach is None else capsule_reach
        moving = self.capsule_reach() > 0
        rows = [
            np.where(moving[i] & ~moving[j], reach[i], 0.0)
            + np.where(moving[j] & ~moving[i], reach[j], 0.0)
            for i, j in self.self_pairs
        ]
        return np.array(rows).reshape(len(rows), self.nq)


def frame_id(model: pin.Model, name: str) -> int | None:
    """The id of the frame called ``name`` (a link's frame first), or None."""
    for kind in (
        pin.FrameType.BODY,
        pin.FrameType.OP_FRAME,
        pin.FrameType.FIXED_JOINT,
        pin.FrameType.JOINT,
    ):
        for k, frame in enumerate(model.frames):
            if frame.name == name and frame.type == kind:
                return k
    return None
