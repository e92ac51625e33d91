"""Arms known by name: the paper's 3-DOF arm (shipped in this package's ``data`` folder)
and arms of the installed example-robot-data package.

example-robot-data 6 from PyPI ships data only (no Python module): its URDFs
lie under ``<site-packages>/cmeel.prefix/share/example-robot-data/robots`` and
``package://example-robot-data/...`` mesh paths resolve against the ``share``
folder above it.  The folder is found through the installed distribution's
metadata.

Nothing here imports Pinocchio: :func:`joint_count` reads a URDF's XML, so that the
arms can be listed without loading them (``deplan robots``).
"""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from deplan.errors import RobotModelError, lookup

DISTRIBUTION = "example-robot-data"
ROBOTS_SUBDIR = "cmeel.prefix/share/example-robot-data/robots"
#: where the files of an arm with ``source = PACKAGE`` live: this package's data folder
PACKAGE_DATA = Path(__file__).resolve().parent / "data"
#: ``KnownArm.source`` values: the robots folder of example-robot-data, or ``PACKAGE_DATA``
EXAMPLE_ROBOT_DATA, PACKAGE = "example-robot-data", "deplan"


@dataclass(frozen=True)
class KnownArm:
    """Where an arm's files are and how to plan for it.

    ``urdf`` and ``srdf`` are relative to the folder of ``source``: example-robot-data's
    robots folder (:func:`robots_dir`), or this package's data folder (``PACKAGE``).
    ``locked_joints`` are held at the given value (rad or m): grippers, whose
    joints are not part of the arm's motion.
    """

    name: str
    urdf: str
    ee_frame: str
    srdf: str | None = None
    locked_joints: dict[str, float] = field(default_factory=dict)
    description: str = ""
    source: str = EXAMPLE_ROBOT_DATA
    acceleration: tuple[float, ...] | None = None
    acceleration_source: str = ""
    #: ``[robot] collision_model`` when the scenario gives none
    collision_model: str = "single"


#: ``[robot] collision_model``: one fitted capsule per link (``single``), or a few whose
#: union covers the link tightly (``tight``, :mod:`deplan.robot.tight_fit`)
COLLISION_MODELS = ("single", "tight")

#: Franka's "Robot and interface specifications" (FCI documentation), joint limits table
PANDA_ACCELERATION = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
#: an estimate, not a published limit: pi rad/s^2 (180 deg/s^2) per joint
ESTIMATE = "estimate: pi rad/s^2 per joint, no published limit used"
UR_ESTIMATE = "estimate: pi rad/s^2 per joint, above UR's default movej acceleration 1.4 rad/s^2"
PAPER_ESTIMATE = "estimate: 2 rad/s^2 per joint (the 1 rad/s limit in 0.5 s)"
PI_EACH = (3.141592653589793,)

KNOWN_ARMS: dict[str, KnownArm] = {
    arm.name: arm
    for arm in (
        KnownArm(
            "arm3dof",
            "arm3dof.urdf",
            "ee",
            description="the paper's 3-DOF arm (shipped with deplan)",
            source=PACKAGE,
            acceleration=(2.0,),
            acceleration_source=PAPER_ESTIMATE,
        ),
        KnownArm(
            "ur3",
            "ur_description/urdf/ur3_robot.urdf",
            "tool0",
            "ur_description/srdf/ur5.srdf",
            description="Universal Robots UR3",
            acceleration=PI_EACH,
            acceleration_source=UR_ESTIMATE,
        ),
        KnownArm(
            "ur5",
            "ur_description/urdf/ur5_robot.urdf",
            "tool0",
            "ur_description/srdf/ur5.srdf",
            description="Universal Robots UR5",
            acceleration=PI_EACH,
            acceleration_source=UR_ESTIMATE,
        ),
        KnownArm(
            "ur10",
            "ur_description/urdf/ur10_robot.urdf",
            "tool0",
            "ur_description/srdf/ur5.srdf",
            description="Universal Robots UR10",
            acceleration=PI_EACH,
            acceleration_source=UR_ESTIMATE,
        ),
        KnownArm(
            "panda",
            "panda_description/urdf/panda.urdf",
            "panda_hand_tcp",
            "panda_description/srdf/panda.srdf",
            {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0},
            description="Franka Emika Panda, fingers closed",
            acceleration=PANDA_ACCELERATION,
            acceleration_source="Franka 'Robot and interface specifications'",
        ),
        KnownArm(
            "so100",
            "so_arm_description/urdf/so100.urdf",
            "gripper",
            locked_joints={"gripper": 0.0},
            description="SO-100, jaw locked",
            acceleration=PI_EACH,
            acceleration_source=ESTIMATE,
        ),
        KnownArm(
            "so101",
            "so_arm_description/urdf/so101.urdf",
            "gripper_frame_link",
            locked_joints={"gripper": 0.0},
            description="SO-101, jaw locked",
            acceleration=PI_EACH,
            acceleration_source=ESTIMATE,
        ),
        KnownArm(
            "z1",
            "z1_description/urdf/z1.urdf",
            "gripperStator",
            "z1_description/srdf/z1.srdf",
            {"jointGripper": 0.0},
            description="Unitree Z1, gripper locked",
            acceleration=PI_EACH,
            acceleration_source=ESTIMATE,
        ),
        KnownArm(
            "xarm7",
            "xarm_description/urdf/xarm7.urdf",
            "link_eef",
            "xarm_description/srdf/xarm7.srdf",
            description="UFACTORY xArm 7",
            acceleration=PI_EACH,
            acceleration_source=ESTIMATE,
        ),
    )
}
# The UR3 and UR10 share the UR5's link names, so the UR5's SRDF applies to them.


def per_joint(values: Sequence[float] | None, nq: int) -> tuple[float, ...] | None:
    """``values`` for ``nq`` joints (one value stands for every joint), or None when there
    are none or they are for another number of joints."""
    if values is None:
        return None
    values = tuple(values) * nq if len(values) == 1 else tuple(values)
    return values if len(values) == nq else None


def default_acceleration(name: str | None, nq: int) -> tuple[float, ...] | None:
    """The known arm ``name``'s acceleration limits (rad/s^2) for ``nq`` joints, or None."""
    arm = KNOWN_ARMS.get(name) if name else None
    return None if arm is None else per_joint(arm.acceleration, nq)


def loading_defaults(arm: KnownArm) -> dict[str, Any]:
    """What ``arm``'s registry entry gives :func:`deplan.robot.loading.load_robot`: its name
    (a label), its acceleration limits, the arm whose drive defaults it has (itself) and its
    collision model."""
    return {
        "name": arm.name,
        "acceleration_default": arm.acceleration,
        "drive_arm": arm.name,
        "collision_model": arm.collision_model,
    }


def default_collision_model(name: str | None) -> str:
    """The collision model the known arm ``name`` loads with (``single`` for any other)."""
    arm = KNOWN_ARMS.get(name) if name else None
    return "single" if arm is None else arm.collision_model


def robots_dir() -> Path:
    """The installed example-robot-data ``robots`` folder; RobotModelError when missing."""
    try:
        dist = importlib.metadata.distribution(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        raise RobotModelError(
            f"{DISTRIBUTION} is not installed (pip install {DISTRIBUTION}); robots by name "
            f"come from it"
        ) from None
    path = Path(str(dist.locate_file(ROBOTS_SUBDIR)))
    if not path.is_dir():
        raise RobotModelError(f"{DISTRIBUTION} is installed but has no folder {path}")
    return path


def package_dir() -> Path:
    """The folder ``package://example-robot-data/...`` paths resolve against."""
    return robots_dir().parents[1]


def known_arm(name: str) -> KnownArm:
    """The known arm called ``name``; RobotModelError listing the known names otherwise."""
    hint = ' (or give [robot] urdf = "path/to/arm.urdf")'
    return lookup(KNOWN_ARMS, name, "robot name", RobotModelError, hint)


def arm_dir(arm: KnownArm) -> Path:
    """The folder ``arm``'s ``urdf`` and ``srdf`` are relative to."""
    return PACKAGE_DATA if arm.source == PACKAGE else robots_dir()


def package_dirs(arm: KnownArm) -> list[Path]:
    """The folders ``package://`` mesh paths of ``arm``'s URDF resolve against."""
    return [] if arm.source == PACKAGE else [package_dir()]


def resolve(name: str) -> tuple[KnownArm, Path, Path | None]:
    """``(arm, urdf path, srdf path or None)`` of a known arm."""
    arm = known_arm(name)
    root = arm_dir(arm)
    return arm, root / arm.urdf, (root / arm.srdf) if arm.srdf else None


def joint_count(name: str) -> int:
    """The joints a known arm plans with: the URDF's movable joints that are neither
    mimic joints nor locked, read from its XML (no Pinocchio, no meshes)."""
    arm, urdf, _ = resolve(name)
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise RobotModelError(f"known arm '{name}': cannot read {urdf}: {exc}") from None
    movable = [
        joint.get("name")
        for joint in root.iter("joint")
        if joint.get("type") in ("revolute", "continuous", "prismatic")
        and joint.find("mimic") is None
    ]
    return sum(1 for joint in movable if joint not in arm.locked_joints)


def known_name_of(robot) -> str | None:
    """``robot``'s name when it is a known arm loaded from the known arm's own URDF (what
    a scenario or a plan may then refer to by name), else None."""
    name = getattr(robot, "name", None)
    if name not in KNOWN_ARMS:
        return None
    try:
        urdf = resolve(name)[1]
    except RobotModelError:
        return None
    return name if Path(robot.urdf_path).resolve() == urdf.resolve() else None
