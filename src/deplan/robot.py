"""A robot arm loaded from a URDF: Pinocchio model, collision capsules, limits.

The :class:`Robot` is immutable model data.  Mutable Pinocchio/Coal workspaces
(``pin.Data``, ``pin.GeometryData``) belong to the backends that use them.

Collision geometry is one or more capsules per link: the URDF's own capsules
and spheres when a link has only those (a ``<cylinder>`` with Pinocchio's
``<collision_checking><capsule/>`` tag), otherwise one capsule fitted to all
of the link's collision shapes, or to its visual shapes when it has no
collision geometry (:mod:`deplan.capsule_fit`).  Fitted capsules are cached
on disk (:mod:`deplan.capsule_cache`).  A scenario may replace any link's
capsules.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from deplan import capsule_cache, geometry
from deplan.capsule_fit import fit_capsule, shape_balls
from deplan.errors import RobotModelError
from deplan.urdf_checks import (
    check_inertials,
    collision_counts,
    disabled_collision_pairs,
    link_masses,
    mesh_files,
    parse_urdf_xml,
    visual_counts,
)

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
    """Joint limits that replace the URDF's (rad, rad/s); None keeps the URDF's."""

    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    velocity: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Robot:
    """A fixed-base arm of revolute joints with capsule collision geometry.

    Attributes are SI: joint limits in rad, velocity limits in rad/s.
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

    def frame_names(self) -> list[str]:
        return [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]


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
        if not math.isfinite(value):
            raise RobotModelError(f"locked joint '{name}' = {value}: expected a finite number")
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


def _geometry_by_link(model: pin.Model, geom: pin.GeometryModel) -> dict[str, list]:
    out: dict[str, list] = {}
    for obj in geom.geometryObjects:
        frame = model.frames[obj.parentFrame]
        to_link = frame.placement.inverse() * obj.placement  # shape frame -> link frame
        out.setdefault(frame.name, []).append((obj.geometry, to_link))
    return out


def _link_capsules(
    model: pin.Model,
    path: Path,
    dirs: Sequence[Path],
    xml_collisions: dict[str, int],
    xml_visuals: dict[str, int],
) -> tuple[list[CapsuleSpec], list[str]]:
    """Capsules of every link in link frames (URDF ones or fitted), and links without geometry."""
    try:
        collision = pin.buildGeomFromUrdf(
            model, str(path), pin.GeometryType.COLLISION, package_dirs=[str(d) for d in dirs]
        )
        needs_visual = any(xml_visuals.get(link, 0) and not n for link, n in xml_collisions.items())
        visual = (
            pin.buildGeomFromUrdf(
                model, str(path), pin.GeometryType.VISUAL, package_dirs=[str(d) for d in dirs]
            )
            if needs_visual
            else None
        )
    except (ValueError, RuntimeError) as exc:
        raise RobotModelError(f"URDF {path}: geometry could not be loaded: {exc}") from None
    by_link = _geometry_by_link(model, collision)
    for link, count in xml_collisions.items():
        loaded = len(by_link.get(link, []))
        if loaded != count:
            raise RobotModelError(
                f"URDF {path}: link '{link}' declares {count} <collision> element(s) but "
                f"{loaded} were loaded; the parser dropped some geometry"
            )
    visual_by_link = _geometry_by_link(model, visual) if visual is not None else {}
    specs: list[CapsuleSpec] = []
    bare: list[str] = []
    for link in xml_collisions:
        shapes, source = by_link.get(link), "fitted-collision"
        if not shapes:
            shapes, source = visual_by_link.get(link), "fitted-visual"
        if not shapes:
            bare.append(link)
            continue
        if source == "fitted-collision" and all(
            isinstance(s, (coal.Capsule, coal.Sphere)) for s, _ in shapes
        ):
            for shape, to_link in shapes:
                half = getattr(shape, "halfLength", 0.0)
                specs.append(
                    CapsuleSpec(
                        link,
                        to_link.act(np.array([0.0, 0.0, -half])),
                        to_link.act(np.array([0.0, 0.0, half])),
                        float(shape.radius),
                        "urdf",
                    )
                )
            continue
        centres, radii = [], []
        for shape, to_link in shapes:
            c, r = shape_balls(shape)
            centres.append(c @ to_link.rotation.T + to_link.translation)
            radii.append(r)
        a, b, radius = fit_capsule(np.vstack(centres), np.concatenate(radii))
        specs.append(CapsuleSpec(link, a, b, radius, source))
    return specs, bare


def _place_capsules(
    model: pin.Model, specs: Sequence[CapsuleSpec], path: Path
) -> tuple[Capsule, ...]:
    capsules = []
    counts: dict[str, int] = {}
    for spec in specs:
        fid = frame_id(model, spec.link)
        if fid is None:
            raise RobotModelError(
                f"URDF {path}: capsule for unknown link '{spec.link}'; links: "
                f"{', '.join(f.name for f in model.frames if f.type == pin.FrameType.BODY)}"
            )
        frame = model.frames[fid]
        k = counts.get(spec.link, 0)
        counts[spec.link] = k + 1
        capsules.append(
            Capsule(
                name=f"{spec.link}_{k}",
                link=spec.link,
                joint_id=int(frame.parentJoint),
                a=np.asarray(spec.a, dtype=float),
                b=np.asarray(spec.b, dtype=float),
                a_joint=frame.placement.act(np.asarray(spec.a, dtype=float)),
                b_joint=frame.placement.act(np.asarray(spec.b, dtype=float)),
                radius=float(spec.radius),
                source=spec.source,
            )
        )
    return tuple(capsules)


def _self_pairs(
    model: pin.Model, capsules: Sequence[Capsule], disabled: set[frozenset[str]]
) -> tuple[tuple[int, int], ...]:
    """Capsule pairs on links that are not adjacent and not disabled by the SRDF.

    Links joined by fixed joints form one rigid body (one Pinocchio joint): an
    SRDF pair disables every pair of capsules on the two bodies it names, so
    a flange link the SRDF does not mention (the UR5's ``ee_link``) inherits the
    disables of the link it is bolted to.
    """
    link_joint = {f.name: f.parentJoint for f in model.frames if f.type == pin.FrameType.BODY}
    disabled_bodies = {
        frozenset((link_joint[a], link_joint[b]))
        for a, b in (tuple(pair) for pair in disabled if len(pair) == 2)
        if a in link_joint and b in link_joint
    }
    pairs = []
    for i, ci in enumerate(capsules):
        for j in range(i + 1, len(capsules)):
            cj = capsules[j]
            ji, jj = ci.joint_id, cj.joint_id
            if ji == jj or model.parents[ji] == jj or model.parents[jj] == ji:
                continue
            if frozenset((ji, jj)) in disabled_bodies:
                continue
            pairs.append((i, j))
    return tuple(pairs)


#: A self-collision pair overlapping in at least this share of random configurations is taken
#: to be touching by construction (fat capsules on short links), like MoveIt's "always in
#: collision" pairs, and is not checked.
ALWAYS_TOUCHING = 0.95
TOUCH_SAMPLES = 256


def _always_touching(
    model: pin.Model,
    capsules: Sequence[Capsule],
    pairs: Sequence[tuple[int, int]],
    lower: np.ndarray,
    upper: np.ndarray,
) -> set[tuple[int, int]]:
    if not pairs:
        return set()
    rng = np.random.default_rng(0)
    data = model.createData()
    Q = rng.uniform(lower, upper, (TOUCH_SAMPLES, model.nq))
    A = np.empty((1, TOUCH_SAMPLES, len(capsules), 3))
    B = np.empty_like(A)
    for n, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        for c, cap in enumerate(capsules):
            A[0, n, c] = data.oMi[cap.joint_id].act(cap.a_joint)
            B[0, n, c] = data.oMi[cap.joint_id].act(cap.b_joint)
    radii = np.array([c.radius for c in capsules])
    clearance = geometry.self_clearance(A, B, radii, np.array(pairs, dtype=np.int64))[0]
    share = (clearance < 0).mean(axis=0)
    return {pair for pair, f in zip(pairs, share) if f >= ALWAYS_TOUCHING}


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
) -> Robot:
    """Load a URDF into a :class:`Robot`, refusing what deplan cannot plan for.

    Raises RobotModelError for a missing or malformed file, silently dropped
    collision geometry, negative masses, unphysical inertias, joints that are
    not limited revolute joints (lock others with ``locked_joints``), a robot
    without collision or visual geometry, and an unknown ``ee_frame``.
    ``capsules`` replace the capsules of the links they name.
    """
    path = Path(urdf).expanduser().resolve()
    root = parse_urdf_xml(path)
    xml_collisions = collision_counts(root, path)
    xml_visuals = visual_counts(root)
    check_inertials(root, path)
    dirs = tuple(Path(p).expanduser().resolve() for p in package_dirs)
    try:
        full_model = pin.buildModelFromUrdf(str(path))
    except (ValueError, RuntimeError) as exc:
        raise RobotModelError(f"URDF {path} could not be loaded by Pinocchio: {exc}") from None
    locked = dict(locked_joints or {})
    model = _lock_joints(full_model, locked, path)
    _check_joints(model, path)
    lower, upper, velocity = _checked_limits(model, limits, path)

    key = capsule_cache.key(path, mesh_files(root, path, dirs))
    cached = capsule_cache.load(key) if use_cache else None
    if cached is None:
        specs, bare = _link_capsules(full_model, path, dirs, xml_collisions, xml_visuals)
        if use_cache:
            capsule_cache.store(key, specs, bare)
    else:
        specs, bare = cached
    if capsules:
        replaced = {c.link for c in capsules}
        specs = [s for s in specs if s.link not in replaced] + list(capsules)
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
    placed = _place_capsules(model, specs, path)

    ee_id = frame_id(model, ee_frame)
    if ee_id is None:
        known = ", ".join(f.name for f in model.frames if f.type == pin.FrameType.BODY)
        raise RobotModelError(
            f"URDF {path}: unknown ee_frame '{ee_frame}'; the robot's links are: {known}"
        )
    srdf_path = Path(srdf).expanduser().resolve() if srdf is not None else None
    disabled = disabled_collision_pairs(srdf_path) if srdf_path is not None else set()
    self_pairs: tuple[tuple[int, int], ...] = ()
    if self_collision:
        candidates = _self_pairs(model, placed, disabled)
        touching = _always_touching(model, placed, candidates, lower, upper)
        if touching:
            log.info(
                "not checked, touching in >= %d %% of configurations: %s",
                round(100 * ALWAYS_TOUCHING),
                ", ".join(f"{placed[i].link}-{placed[j].link}" for i, j in sorted(touching)),
            )
        self_pairs = tuple(p for p in candidates if p not in touching)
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
        package_dirs=dirs,
        self_pairs=self_pairs,
        srdf_path=srdf_path,
        locked_joints=locked,
        bare_links=tuple(bare),
    )
    log.debug(
        "loaded %s: %d joints, %d capsules, %d self-collision pairs",
        robot.name,
        robot.nq,
        len(placed),
        len(robot.self_pairs),
    )
    return robot
