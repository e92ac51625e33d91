"""Arms known by name, from the installed example-robot-data package.

example-robot-data 6 from PyPI ships data only (no Python module): its URDFs
lie under ``<site-packages>/cmeel.prefix/share/example-robot-data/robots`` and
``package://example-robot-data/...`` mesh paths resolve against the ``share``
folder above it.  The folder is found through the installed distribution's
metadata.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass, field
from pathlib import Path

from deplan.errors import RobotModelError, lookup

DISTRIBUTION = "example-robot-data"
ROBOTS_SUBDIR = "cmeel.prefix/share/example-robot-data/robots"


@dataclass(frozen=True)
class KnownArm:
    """Where an arm's files are (relative to the robots folder) and how to plan for it.

    ``locked_joints`` are held at the given value (rad or m): grippers, whose
    joints are not part of the arm's motion.
    """

    name: str
    urdf: str
    ee_frame: str
    srdf: str | None = None
    locked_joints: dict[str, float] = field(default_factory=dict)
    description: str = ""


KNOWN_ARMS: dict[str, KnownArm] = {
    arm.name: arm
    for arm in (
        KnownArm(
            "ur3",
            "ur_description/urdf/ur3_robot.urdf",
            "tool0",
            "ur_description/srdf/ur5.srdf",
            description="Universal Robots UR3",
        ),
        KnownArm(
            "ur5",
            "ur_description/urdf/ur5_robot.urdf",
            "tool0",
            "ur_description/srdf/ur5.srdf",
            description="Universal Robots UR5",
        ),
        KnownArm(
            "ur10",
            "ur_description/urdf/ur10_robot.urdf",
            "tool0",
            "ur_description/srdf/ur5.srdf",
            description="Universal Robots UR10",
        ),
        KnownArm(
            "panda",
            "panda_description/urdf/panda.urdf",
            "panda_hand_tcp",
            "panda_description/srdf/panda.srdf",
            {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0},
            description="Franka Emika Panda, fingers closed",
        ),
        KnownArm(
            "so100",
            "so_arm_description/urdf/so100.urdf",
            "gripper",
            locked_joints={"gripper": 0.0},
            description="SO-100, jaw locked",
        ),
        KnownArm(
            "so101",
            "so_arm_description/urdf/so101.urdf",
            "gripper_frame_link",
            locked_joints={"gripper": 0.0},
            description="SO-101, jaw locked",
        ),
        KnownArm(
            "z1",
            "z1_description/urdf/z1.urdf",
            "gripperStator",
            "z1_description/srdf/z1.srdf",
            {"jointGripper": 0.0},
            description="Unitree Z1, gripper locked",
        ),
        KnownArm(
            "xarm7",
            "xarm_description/urdf/xarm7.urdf",
            "link_eef",
            "xarm_description/srdf/xarm7.srdf",
            description="UFACTORY xArm 7",
        ),
    )
}
# The UR3 and UR10 share the UR5's link names, so the UR5's SRDF applies to them.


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
    hint = ' (or give [robot] urdf = "path/to/arm.urdf")'
    return lookup(KNOWN_ARMS, name, "robot name", RobotModelError, hint)


def resolve(name: str) -> tuple[KnownArm, Path, Path | None]:
    """``(arm, urdf path, srdf path or None)`` of a known arm."""
    arm = known_arm(name)
    root = robots_dir()
    return arm, root / arm.urdf, (root / arm.srdf) if arm.srdf else None


def load_known(name: str):
    """``(KnownArm, Robot)``: a known arm loaded with its registry defaults."""
    from deplan.robot import load_robot

    arm, urdf, srdf = resolve(name)
    robot = load_robot(
        urdf,
        arm.ee_frame,
        [package_dir()],
        srdf=srdf,
        locked_joints=arm.locked_joints,
        name=arm.name,
    )
    return arm, robot
