"""A plan file read back: :class:`PlanFile`, the contract fields of a plan JSON as arrays
(:func:`deplan.io.plan_reader.parse_plan` makes one)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from deplan.io.plan_robot import RobotRef, load_plan_robot
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet


@dataclass(frozen=True, eq=False)
class PlanFile:
    """The contract fields of a plan JSON, as arrays; ``urdf`` resolved to an absolute path.

    ``obstacles`` are the plan's obstacles without the floor; ``world_obstacles`` the same
    with the floor plane (flagged ``is_floor``) when the plan has one, and ``floor_height``
    its height (m, None without a floor).
    """

    path: Path
    urdf: Path
    ee_frame: str
    joint_names: tuple[str, ...]
    dt: float
    t: np.ndarray
    q: np.ndarray
    goal: np.ndarray
    goal_tolerance: float
    obstacles: ObstacleSet
    capsules: tuple[dict[str, Any], ...]
    status: str
    goal_error: float | None
    document: dict[str, Any]
    package_dirs: tuple[Path, ...] = ()
    srdf: Path | None = None
    locked_joints: dict[str, float] | None = None
    self_pairs: tuple[tuple[int, int], ...] | None = None
    #: the ways to find the robot, tried in this order by :meth:`load_robot`
    robot_refs: tuple[RobotRef, ...] = ()
    world_obstacles: ObstacleSet | None = None
    floor_height: float | None = None
    #: the capsules (indices into ``capsules``) exempt from the floor and the resting
    #: capsule ends ``(index, "a" or "b")``: the floor entry's ``exempt_capsules`` and
    #: ``resting_ends`` (empty without a floor, and in plans written before them)
    floor_exempt: tuple[int, ...] = ()
    floor_resting_ends: tuple[tuple[int, str], ...] = ()
    #: the executed motion's arrays (``t``, ``q``, ``qd``, ``qdd``, ``tau``) and ``rate_hz``;
    #: None for plans written before it existed
    trajectory: dict[str, Any] | None = None

    def load_robot(self) -> Robot:
        """The plan's robot, with exactly the plan's capsules.

        Tried in order (:attr:`robot_refs`): the known arm by name, when the plan's robot
        is one; the URDF relative to the plan file; the URDF's absolute path.  The first
        that loads and has the plan's joints is used.  Raises PlanFileError saying what
        was tried (one line) when none does.
        """
        return load_plan_robot(self)
