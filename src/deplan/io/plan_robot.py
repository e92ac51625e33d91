"""Finding the robot of a plan file wherever the file was copied: by name when it is a
known arm, by the URDF path relative to the plan file, by the absolute path.

A plan's ``robot`` block (:func:`robot_block`) records all three; :func:`robot_refs`
reads them back as :class:`RobotRef` in that order and :func:`load_plan_robot` loads the
first that works, saying what it tried when none does.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from deplan.errors import DeplanError, PlanFileError
from deplan.robot import CapsuleSpec, Robot, load_robot
from deplan.robot import known as robots
from deplan.robot.drive import DriveModel

if TYPE_CHECKING:
    from deplan.io.plan_record import PlanFile


@dataclass(frozen=True)
class RobotRef:
    """One way to find a plan's robot: a known arm by ``name``, or a URDF with its package
    folders and SRDF (absolute paths); ``how`` says which, in words."""

    how: str
    name: str | None = None
    urdf: Path | None = None
    package_dirs: tuple[Path, ...] = ()
    srdf: Path | None = None


def _relative(target: Path, folder: Path) -> str | None:
    """``target`` relative to ``folder``, or None (another drive)."""
    try:
        return os.path.relpath(target, folder)
    except ValueError:
        return None


def robot_block(robot: Robot, folder: str | Path = ".") -> dict[str, Any]:
    """The plan's ``robot`` block: the contract keys (``urdf`` absolute, ``ee_frame``,
    ``joint_names``), and what makes the plan portable: ``known_arm`` (the name of a known
    arm loaded from its own files, else None) and ``relative`` (the URDF, package folders
    and SRDF relative to ``folder``, the plan file's)."""
    folder = Path(folder).expanduser().resolve()
    srdf = robot.srdf_path
    return {
        "urdf": str(robot.urdf_path),
        "ee_frame": robot.ee_frame,
        "joint_names": list(robot.joint_names),
        "name": robot.name,
        "known_arm": robots.known_name_of(robot),
        "package_dirs": [str(d) for d in robot.package_dirs],
        "srdf": None if srdf is None else str(srdf),
        "relative": {
            "urdf": _relative(robot.urdf_path, folder),
            "package_dirs": [_relative(d, folder) for d in robot.package_dirs],
            "srdf": None if srdf is None else _relative(srdf, folder),
        },
        "locked_joints": dict(robot.locked_joints),
        "self_pairs": [list(pair) for pair in robot.self_pairs],
        "drive": None if robot.drive is None else robot.drive.as_dict(),
    }


def robot_refs(
    robot: dict[str, Any],
    path: Path,
    urdf: Path,
    package_dirs: tuple[Path, ...],
    srdf: Path | None,
) -> tuple[RobotRef, ...]:
    """How to find the robot of the plan at ``path`` whose ``robot`` block is ``robot``: by
    name (``known_arm``; in plans written before it, a ``name`` of a known arm whose
    ``urdf`` is that arm's file), by the paths relative to the plan file, by ``urdf``."""
    refs = []
    name = robot.get("known_arm")
    if "known_arm" not in robot:  # older plans: a known arm's name and its file's path
        arm = robots.KNOWN_ARMS.get(robot.get("name"))  # type: ignore[arg-type]
        name = arm.name if arm is not None and urdf.as_posix().endswith(arm.urdf) else None
    if isinstance(name, str) and name in robots.KNOWN_ARMS:
        refs.append(RobotRef(f"known arm '{name}'", name=name))
    relative = robot.get("relative")
    if isinstance(relative, dict) and isinstance(relative.get("urdf"), str):
        rel_dirs = relative.get("package_dirs")
        rel_srdf = relative.get("srdf")
        if (
            isinstance(rel_dirs, list)
            and len(rel_dirs) == len(package_dirs)
            and all(d is None or isinstance(d, str) for d in rel_dirs)
            and (rel_srdf is None or isinstance(rel_srdf, str))
        ):
            here = path.parent
            candidate = (here / relative["urdf"]).resolve()
            if candidate != urdf:
                dirs = tuple(
                    absolute if d is None else (here / d).resolve()
                    for d, absolute in zip(rel_dirs, package_dirs)
                )
                refs.append(
                    RobotRef(
                        f"URDF {relative['urdf']} relative to the plan",
                        urdf=candidate,
                        package_dirs=dirs,
                        srdf=srdf if rel_srdf is None else (here / rel_srdf).resolve(),
                    )
                )
    refs.append(RobotRef(f"URDF {urdf}", urdf=urdf, package_dirs=package_dirs, srdf=srdf))
    return tuple(refs)


def load_plan_robot(plan: PlanFile) -> Robot:
    """The robot of ``plan`` (``PlanFile.load_robot``), with exactly the plan's capsules:
    the first of its ``robot_refs`` that loads with the plan's joints; PlanFileError
    saying what was tried (one line) when none does."""
    refs = plan.robot_refs or (
        RobotRef(f"URDF {plan.urdf}", None, plan.urdf, plan.package_dirs, plan.srdf),
    )
    failures = []
    for ref in refs:
        try:
            return _load(plan, ref)
        except DeplanError as exc:
            failures.append(f"{ref.how}: {' '.join(str(exc).split())}")
    raise PlanFileError(f"{plan.path}: the plan's robot does not load; tried {'; '.join(failures)}")


def _load(plan: PlanFile, ref: RobotRef) -> Robot:
    """The robot that ``ref`` points to, with the plan's capsules, checked against the
    plan's joints."""
    if ref.name is not None:
        arm, urdf, srdf = robots.resolve(ref.name)
        dirs: tuple[Path, ...] | list[Path] = robots.package_dirs(arm)
        defaults = robots.loading_defaults(arm)
    else:
        assert ref.urdf is not None
        urdf, srdf, dirs = ref.urdf, ref.srdf, ref.package_dirs
        defaults = {}
    specs = [
        CapsuleSpec(
            c["frame"],
            np.asarray(c["a"], dtype=float),
            np.asarray(c["b"], dtype=float),
            float(c["radius"]),
            "plan",
        )
        for c in plan.capsules
    ]
    robot = load_robot(
        urdf,
        plan.ee_frame,
        dirs,
        srdf=srdf,
        locked_joints=plan.locked_joints or {},
        capsules=specs,
        self_collision=plan.self_pairs is None or bool(plan.self_pairs),
        **defaults,
    )
    if robot.joint_names != plan.joint_names:
        raise PlanFileError(
            f"the URDF's joints {list(robot.joint_names)} are not the plan's "
            f"{list(plan.joint_names)}"
        )
    return robot


def plan_drive(document: dict[str, Any]) -> tuple[DriveModel | None, str]:
    """The drives a plan recorded (``robot.drive``; None when it has none) and its energy
    model (``metrics.energy_model``, ``mechanical`` in plans written before it);
    PlanFileError when the drive block is malformed."""
    robot = document.get("robot") if isinstance(document.get("robot"), dict) else {}
    block = robot.get("drive")
    metrics = document.get("metrics") if isinstance(document.get("metrics"), dict) else {}
    model = metrics.get("energy_model", "mechanical")
    if model not in ("electrical", "mechanical"):
        raise PlanFileError(
            f"metrics.energy_model = {model!r}: expected 'electrical' or 'mechanical'"
        )
    if block is None:
        if model == "electrical":
            raise PlanFileError("metrics.energy_model is 'electrical' but robot.drive is missing")
        return None, model
    try:
        return DriveModel.from_dict(block), model
    except (KeyError, TypeError, ValueError, DeplanError) as exc:
        raise PlanFileError(f"robot.drive is malformed: {exc}") from None
