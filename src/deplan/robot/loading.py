"""Loading a URDF into a :class:`~deplan.robot.model.Robot`, refusing what deplan cannot plan for.

Checks the file (XML, dropped geometry, masses and inertias), locks the joints a
scenario holds fixed (Pinocchio's reduced model), keeps revolute joints with
limits only, applies limit overrides, builds the collision capsules
(:mod:`deplan.robot.capsules`, cached on disk by :mod:`deplan.robot.capsule_cache`)
and the self-collision pairs.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from deplan.errors import RobotModelError, path_of, shown
from deplan.robot import capsule_cache
from deplan.robot import known as robots
from deplan.robot.capsules import (
    ALWAYS_TOUCHING,
    always_touching,
    candidate_self_pairs,
    link_capsules,
    place_capsules,
)
from deplan.robot.drive import DriveOverrides, resolve_drive
from deplan.robot.model import REVOLUTE_JOINTS, CapsuleSpec, LimitOverrides, Robot, frame_id
from deplan.robot.urdf_checks import (
    check_inertials,
    collision_counts,
    disabled_collision_pairs,
    link_masses,
    mesh_files,
    parse_urdf_xml,
    visual_counts,
)
from deplan.schema import is_finite

log = logging.getLogger(__name__)


def _lock_joints(model: pin.Model, locked: Mapping[str, float], path: Path) -> pin.Model:
    """The model with ``locked`` joints held at their values (rad or m)."""
    if not locked:
        return model
    reference = pin.neutral(model)
    ids = []
    for name, value in locked.items():
        if not model.existJointName(name):
            raise RobotModelError(
                f"URDF {path}: locked joint '{name}' does not exist; joints: "
                f"{', '.join(model.names[1:])}"
            )
        jid = model.getJointId(name)
        joint = model.joints[jid]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value):
            raise RobotModelError(
                f"locked joint '{name}' = {shown(value)}: expected a finite number"
            )
        if joint.nq == 1:
            lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
            if np.isfinite(lo) and not lo - 1e-12 <= value <= hi + 1e-12:
                raise RobotModelError(
                    f"locked joint '{name}' = {value} is outside its limits [{lo}, {hi}]"
                )
            reference[joint.idx_q] = value
        elif joint.nq == 2 and joint.nv == 1:  # continuous joint: (cos, sin)
            reference[joint.idx_q : joint.idx_q + 2] = [math.cos(value), math.sin(value)]
        else:
            raise RobotModelError(f"locked joint '{name}' is a {joint.shortname()}; cannot lock")
        ids.append(jid)
    # buildReducedModel looks frames up by the locked joint's name and fails when a link shares
    # it (the SO-100's "gripper" link and joint): hide such frames while reducing.
    model = model.copy()
    hidden = []
    for k, frame in enumerate(model.frames):
        if frame.name in locked and frame.type != pin.FrameType.JOINT:
            hidden.append((k, frame.name))
            model.frames[k].name = f"{frame.name}\0deplan-hidden"
    reduced = pin.buildReducedModel(model, ids, reference)
    for _, name in hidden:
        for k, frame in enumerate(reduced.frames):
            if frame.name == f"{name}\0deplan-hidden":
                reduced.frames[k].name = name
    return reduced


def _check_joints(model: pin.Model, path: Path) -> None:
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        name = model.names[j]
        if kind.startswith("JointModelRUB") or "Unbounded" in kind:
            raise RobotModelError(
                f"URDF {path}: joint '{name}' is continuous (Pinocchio gives it nq = 2); deplan "
                f'plans for revolute joints with limits: make it type="revolute" with a <limit>, '
                f"or lock it ([robot] locked_joints)"
            )
        if kind not in REVOLUTE_JOINTS:
            raise RobotModelError(
                f"URDF {path}: joint '{name}' is a {kind}; deplan plans for revolute joints only "
                f"(lock it with [robot] locked_joints = {{ {name} = value }})"
            )
    for j in range(1, model.njoints):
        name = model.names[j]
        mass = model.inertias[j].mass
        if not mass > 0.0:
            raise RobotModelError(
                f"URDF {path}: joint '{name}' carries a total mass of {mass} kg; expected > 0 "
                f"(give the link it moves a positive <mass>)"
            )


def _checked_limits(model: pin.Model, overrides: LimitOverrides | None, path: Path):
    lower = model.lowerPositionLimit.copy()
    upper = model.upperPositionLimit.copy()
    velocity = model.velocityLimit.copy()
    if overrides is not None:
        for name, given, target in (
            ("lower", overrides.lower, lower),
            ("upper", overrides.upper, upper),
            ("velocity", overrides.velocity, velocity),
        ):
            if given is None:
                continue
            given = np.asarray(given, dtype=float)
            if given.shape != target.shape:
                raise RobotModelError(
                    f"[robot.limits] {name} has {given.size} values; the arm has {target.size} "
                    f"joints ({', '.join(model.names[1:])})"
                )
            target[:] = given
    for i, name in enumerate(model.names[1:]):
        if not (np.isfinite(lower[i]) and np.isfinite(upper[i]) and lower[i] < upper[i]):
            raise RobotModelError(
                f"URDF {path}: joint '{name}' limits [{lower[i]}, {upper[i]}] rad; expected "
                f"finite lower < upper"
            )
        if not (np.isfinite(velocity[i]) and velocity[i] > 0):
            raise RobotModelError(
                f"URDF {path}: joint '{name}' velocity limit {velocity[i]} rad/s; expected "
                f"finite > 0"
            )
    return lower, upper, velocity


def _dynamic_limits(
    model: pin.Model, overrides: LimitOverrides | None, default: Sequence[float] | None
) -> tuple[np.ndarray, np.ndarray]:
    """``(acceleration, effort)`` limits: the scenario's acceleration, else ``default`` (a
    known arm's, given by its caller: :func:`deplan.robot.known.loading_defaults`; one
    value stands for every joint), else unknown (inf); the URDF's effort, unknown (inf)
    where it is 0 or missing."""
    given = None if overrides is None else overrides.acceleration
    if given is None:
        given = robots.per_joint(default, model.nq)
    acceleration = np.full(model.nq, np.inf) if given is None else np.asarray(given, float)
    if acceleration.shape != (model.nq,):
        raise RobotModelError(
            f"[robot.limits] acceleration has {acceleration.size} values; the arm has "
            f"{model.nq} joints ({', '.join(model.names[1:])})"
        )
    effort = np.asarray(model.effortLimit, dtype=float).copy()
    effort[~(np.isfinite(effort) & (effort > 0))] = np.inf
    return acceleration, effort


def load_robot(
    urdf: str | Path,
    ee_frame: str,
    package_dirs: Sequence[str | Path] = (),
    *,
    srdf: str | Path | None = None,
    locked_joints: Mapping[str, float] | None = None,
    capsules: Sequence[CapsuleSpec] = (),
    limits: LimitOverrides | None = None,
    self_collision: bool = True,
    name: str | None = None,
    use_cache: bool = True,
    drive: DriveOverrides | None = None,
    acceleration_default: Sequence[float] | None = None,
    drive_arm: str | None = None,
    collision_model: str = "single",
) -> Robot:
    """Load a URDF into a :class:`Robot`, refusing what deplan cannot plan for.

    Raises RobotModelError for a missing or malformed file, silently dropped
    collision geometry, negative masses, unphysical inertias, joints that are
    not limited revolute joints (lock others with ``locked_joints``), a robot
    without collision or visual geometry, and an unknown ``ee_frame``.
    ``capsules`` replace the capsules of the links they name.  ``name`` is a label: nothing
    is looked up by it.  Acceleration limits: ``limits.acceleration``, else
    ``acceleration_default``; drives: ``drive_arm``'s defaults (or ``drive.preset``'s) with
    ``drive``'s overrides; ``collision_model``: ``single`` or ``tight`` (a few capsules
    per link, :mod:`deplan.robot.tight_fit`).  A known arm's values come from
    :func:`known.loading_defaults`."""
    path = path_of(urdf, "URDF", RobotModelError)
    root = parse_urdf_xml(path)
    check_inertials(root, path)
    dirs = tuple(path_of(p, "package folder", RobotModelError) for p in package_dirs)
    try:
        full_model = pin.buildModelFromUrdf(str(path))
    except (ValueError, RuntimeError) as exc:
        raise RobotModelError(f"URDF {path} could not be loaded by Pinocchio: {exc}") from None
    locked = dict(locked_joints or {})
    model = _lock_joints(full_model, locked, path)
    _check_joints(model, path)
    lower, upper, velocity = _checked_limits(model, limits, path)
    acceleration, effort = _dynamic_limits(model, limits, acceleration_default)
    specs, bare = _capsule_specs(full_model, root, path, dirs, capsules, use_cache, collision_model)
    placed = place_capsules(model, specs, path)

    ee_id = _ee_frame_id(model, ee_frame, path)
    srdf_path = path_of(srdf, "SRDF", RobotModelError) if srdf is not None else None
    pairs = _checked_self_pairs(model, placed, srdf_path, lower, upper) if self_collision else ()
    robot = Robot(
        name=name or model.name,
        urdf_path=path,
        model=model,
        capsules=placed,
        ee_frame=ee_frame,
        ee_frame_id=ee_id,
        joint_names=tuple(model.names[1:]),
        lower=lower,
        upper=upper,
        velocity_limit=velocity,
        acceleration_limit=acceleration,
        effort_limit=effort,
        package_dirs=dirs,
        self_pairs=pairs,
        srdf_path=srdf_path,
        locked_joints=locked,
        bare_links=tuple(bare),
        self_collision=self_collision,
        drive=resolve_drive(drive_arm, model.nq, drive),
        collision_model=collision_model,
    )
    log.debug(
        "loaded %s: %d joints, %d capsules, %d self-collision pairs",
        robot.name,
        robot.nq,
        len(placed),
        len(robot.self_pairs),
    )
    return robot


def _ee_frame_id(model: pin.Model, ee_frame: str, path: Path) -> int:
    """The frame id of ``ee_frame``; RobotModelError naming the links when there is none."""
    ee_id = frame_id(model, ee_frame)
    if ee_id is None:
        known = ", ".join(f.name for f in model.frames if f.type == pin.FrameType.BODY)
        raise RobotModelError(
            f"URDF {path}: unknown ee_frame '{ee_frame}'; the robot's links are: {known}"
        )
    return ee_id


def _capsule_specs(
    full_model: pin.Model,
    root,
    path: Path,
    dirs: tuple[Path, ...],
    overrides: Sequence[CapsuleSpec],
    use_cache: bool,
    collision_model: str = "single",
) -> tuple[list[CapsuleSpec], list[str]]:
    """Every link's capsules (cached fit of ``collision_model`` or URDF, then the scenario's
    ``overrides``), and the links with no geometry at all."""
    if collision_model not in robots.COLLISION_MODELS:
        raise RobotModelError(
            f"collision_model = {shown(collision_model)}: expected one of "
            f"{', '.join(repr(m) for m in robots.COLLISION_MODELS)}"
        )
    key = capsule_cache.key(path, mesh_files(root, path, dirs), collision_model)
    cached = capsule_cache.load(key) if use_cache else None
    if cached is None:
        specs, bare = link_capsules(
            full_model,
            path,
            dirs,
            collision_counts(root, path),
            visual_counts(root),
            collision_model,
        )
        if use_cache:
            capsule_cache.store(key, specs, bare)
    else:
        specs, bare = cached
    if overrides:
        replaced = {c.link for c in overrides}
        specs = [s for s in specs if s.link not in replaced] + list(overrides)
    if not specs:
        raise RobotModelError(
            f"URDF {path} has no collision or visual geometry; deplan needs a shape per link "
            f"(or [[robot.capsule]] entries in the scenario)"
        )
    masses = link_masses(root)
    unchecked = [link for link in bare if masses.get(link, 0.0) > 0.0]
    if unchecked:
        log.warning(
            "links with mass but no collision or visual geometry (not collision-checked): %s",
            ", ".join(unchecked),
        )
    return specs, bare


def _checked_self_pairs(
    model: pin.Model,
    placed: tuple,
    srdf_path: Path | None,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[tuple[int, int], ...]:
    """Self-collision pairs: non-adjacent, not disabled by the SRDF, not always touching."""
    disabled = disabled_collision_pairs(srdf_path) if srdf_path is not None else set()
    candidates = candidate_self_pairs(model, placed, disabled)
    touching = always_touching(model, placed, candidates, lower, upper)
    if touching:
        log.info(
            "not checked, touching in >= %d %% of configurations: %s",
            round(100 * ALWAYS_TOUCHING),
            ", ".join(f"{placed[i].link}-{placed[j].link}" for i, j in sorted(touching)),
        )
    return tuple(p for p in candidates if p not in touching)


def load_known(name: str, **overrides) -> tuple[robots.KnownArm, Robot]:
    """``(KnownArm, Robot)``: the known arm ``name`` loaded with its registry's defaults,
    ``overrides`` (keywords of :func:`load_robot`, e.g. ``collision_model``) replacing them."""
    arm, urdf, srdf = robots.resolve(name)
    robot = load_robot(
        urdf,
        arm.ee_frame,
        robots.package_dirs(arm),
        srdf=srdf,
        locked_joints=arm.locked_joints,
        **{**robots.loading_defaults(arm), **overrides},
    )
    return arm, robot
