"""A robot arm loaded from a URDF: Pinocchio model, collision capsules, limits.

The :class:`Robot` is immutable model data.  Mutable Pinocchio/Coal workspaces
(``pin.Data``, ``pin.GeometryData``) belong to the backends that use them.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from deplan.errors import RobotModelError
from deplan.urdf_checks import check_inertials, collision_counts, parse_urdf_xml

log = logging.getLogger(__name__)

#: Pinocchio joint models deplan plans for: one revolute degree of freedom with limits.
REVOLUTE_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
GRAVITY = 9.81  # m/s^2, Pinocchio's default |model.gravity|


@dataclass(frozen=True, eq=False)
class Capsule:
    """A capsule: every point within ``radius`` of the segment ``a``-``b``.

    ``a`` and ``b`` are in the frame of ``link`` (m), as in the plan JSON;
    ``a_joint`` and ``b_joint`` are the same points in the frame of the Pinocchio
    joint ``joint_id`` that moves the link, which is what forward kinematics uses.
    A sphere is a capsule with ``a == b``.
    """

    name: str
    link: str
    joint_id: int
    a: np.ndarray
    b: np.ndarray
    a_joint: np.ndarray
    b_joint: np.ndarray
    radius: float


@dataclass(frozen=True, eq=False)
class Robot:
    """A fixed-base arm of revolute joints with capsule collision geometry.

    Attributes are SI: joint limits in rad, velocity limits in rad/s.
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

    def motion_radius(self) -> np.ndarray:
        """Upper bound, per joint, on the distance from that joint to any collision point (m).

        A joint turning by ``dq`` rad moves no point of a link it carries by more
        than ``motion_radius[j] * |dq|``: the bound adds up the joint-to-joint
        offsets down the chain to each capsule, its far end and its radius.
        Sub-step counts of the collision checks are derived from it.
        """
        model = self.model
        radius = np.zeros(self.nq)
        for cap in self.capsules:
            reach = max(np.linalg.norm(cap.a_joint), np.linalg.norm(cap.b_joint)) + cap.radius
            joint = cap.joint_id
            while joint > 0:
                idx = model.joints[joint].idx_q
                radius[idx] = max(radius[idx], reach)
                reach += float(np.linalg.norm(model.jointPlacements[joint].translation))
                joint = model.parents[joint]
        return radius

    def frame_names(self) -> list[str]:
        return [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]


def _check_joints(model: pin.Model, path: Path) -> None:
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        name = model.names[j]
        if kind.startswith("JointModelRUB") or "Unbounded" in kind:
            raise RobotModelError(
                f"URDF {path}: joint '{name}' is continuous (Pinocchio gives it nq = 2); deplan "
                f'plans for revolute joints with limits: make it type="revolute" with a <limit>'
            )
        if kind not in REVOLUTE_JOINTS:
            raise RobotModelError(
                f"URDF {path}: joint '{name}' is a {kind}; deplan plans for revolute joints only"
            )
    for j in range(1, model.njoints):
        name = model.names[j]
        mass = model.inertias[j].mass
        if not mass > 0.0:
            raise RobotModelError(
                f"URDF {path}: joint '{name}' carries a total mass of {mass} kg; expected > 0 "
                f"(give the link it moves a positive <mass>)"
            )
    lower, upper, vel = model.lowerPositionLimit, model.upperPositionLimit, model.velocityLimit
    for i, name in enumerate(model.names[1:]):
        if not (np.isfinite(lower[i]) and np.isfinite(upper[i]) and lower[i] < upper[i]):
            raise RobotModelError(
                f"URDF {path}: joint '{name}' limits [{lower[i]}, {upper[i]}] rad; expected "
                f"finite lower < upper"
            )
        if not (np.isfinite(vel[i]) and vel[i] > 0):
            raise RobotModelError(
                f"URDF {path}: joint '{name}' velocity limit {vel[i]} rad/s; expected finite > 0"
            )


def _capsules(model: pin.Model, geom: pin.GeometryModel, path: Path) -> tuple[Capsule, ...]:
    capsules = []
    for obj in geom.geometryObjects:
        shape = obj.geometry
        frame = model.frames[obj.parentFrame]
        if isinstance(shape, coal.Capsule):
            half = np.array([0.0, 0.0, shape.halfLength])
            a_joint = obj.placement.act(-half)
            b_joint = obj.placement.act(half)
            radius = float(shape.radius)
        elif isinstance(shape, coal.Sphere):
            a_joint = b_joint = obj.placement.translation.copy()
            radius = float(shape.radius)
        else:
            hint = (
                ' (add <collision_checking><capsule name="..."/></collision_checking> to the link '
                "to make Pinocchio build a capsule from it)"
                if isinstance(shape, coal.Cylinder)
                else ""
            )
            raise RobotModelError(
                f"URDF {path}: link '{frame.name}' has {type(shape).__name__} collision geometry; "
                f"deplan needs capsules or spheres{hint}"
            )
        to_link = frame.placement.inverse()
        capsules.append(
            Capsule(
                name=obj.name,
                link=frame.name,
                joint_id=int(obj.parentJoint),
                a=to_link.act(a_joint),
                b=to_link.act(b_joint),
                a_joint=np.asarray(a_joint, dtype=float),
                b_joint=np.asarray(b_joint, dtype=float),
                radius=radius,
            )
        )
    return tuple(capsules)


def load_robot(urdf: str | Path, ee_frame: str, package_dirs: Sequence[str | Path] = ()) -> Robot:
    """Load a URDF into a :class:`Robot`, refusing what deplan cannot plan for.

    Raises RobotModelError for a missing or malformed file, silently dropped
    collision geometry, negative masses, unphysical inertias, joints that are
    not limited revolute joints, non-capsule collision geometry, a robot
    without collision geometry, and an unknown ``ee_frame``.
    """
    path = Path(urdf).expanduser().resolve()
    root = parse_urdf_xml(path)
    xml_counts = collision_counts(root, path)
    check_inertials(root, path)
    dirs = tuple(Path(p).expanduser().resolve() for p in package_dirs)
    try:
        model = pin.buildModelFromUrdf(str(path))
        geom = pin.buildGeomFromUrdf(
            model, str(path), pin.GeometryType.COLLISION, package_dirs=[str(d) for d in dirs]
        )
    except (ValueError, RuntimeError) as exc:
        raise RobotModelError(f"URDF {path} could not be loaded by Pinocchio: {exc}") from None
    _check_joints(model, path)

    loaded: dict[str, int] = {}
    for obj in geom.geometryObjects:
        link = model.frames[obj.parentFrame].name
        loaded[link] = loaded.get(link, 0) + 1
    for link, count in xml_counts.items():
        if loaded.get(link, 0) != count:
            raise RobotModelError(
                f"URDF {path}: link '{link}' declares {count} <collision> element(s) but "
                f"{loaded.get(link, 0)} were loaded; the parser dropped some geometry"
            )
    capsules = _capsules(model, geom, path)
    if not capsules:
        raise RobotModelError(f"URDF {path} has no collision geometry; deplan needs capsules")

    if not model.existFrame(ee_frame):
        known = ", ".join(f.name for f in model.frames if f.type == pin.FrameType.BODY)
        raise RobotModelError(
            f"URDF {path}: unknown ee_frame '{ee_frame}'; the robot's links are: {known}"
        )
    robot = Robot(
        name=model.name,
        urdf_path=path,
        model=model,
        capsules=capsules,
        ee_frame=ee_frame,
        ee_frame_id=int(model.getFrameId(ee_frame)),
        joint_names=tuple(model.names[1:]),
        lower=model.lowerPositionLimit.copy(),
        upper=model.upperPositionLimit.copy(),
        velocity_limit=model.velocityLimit.copy(),
        package_dirs=dirs,
    )
    log.debug("loaded %s: %d joints, %d capsules", robot.name, robot.nq, len(capsules))
    return robot
