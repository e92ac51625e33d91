"""The validator's world: Coal geometry for every obstacle of a plan, measured along its
true motion, and the floor's exemptions checked from the URDF.

Like :mod:`deplan.validate` it uses only the plan's arrays, the URDF (Pinocchio) and Coal
(through the thin constructors of :mod:`deplan.world.coal_shapes`), none of the planner's
kernels, backends or collision sweep:

* every obstacle of the plan, the floor included (``PlanFile.world_obstacles``), is the
  Coal shape its description gives (``Sphere``, ``Box`` (full edges), ``Capsule`` and
  ``Cylinder`` (axis along local z), ``Halfspace`` (the solid ``n . (x - center) <= 0``),
  or for a point cloud one ``Sphere`` per point, their union); it keeps its rotation and
  its centre follows the plan's motion (``ObstacleSet.at``: velocity or keyframes),
  written into its placements before each measurement;
* every capsule--obstacle pair and every self pair is measured at every sample by
  ``pin.computeDistances`` (signed: negative in penetration).  Boxes use GJK and EPA
  tolerances of :data:`TIGHT_TOLERANCE`, cylinders that GJK tolerance (Coal's defaults
  stop GJK ~1e-6 short of the distance on them; a tight EPA fails on cylinders).  A query
  Coal reports as failed (``-DBL_MAX``, seen within 1e-5 m of contact) is measured again
  with Coal's defaults, and taken as contact (0) if that fails too, with a warning;
* the floor (the plane flagged ``"floor": true``) is checked against every capsule
  except those its entry lists in ``exempt_capsules`` (indices into ``capsules``).  An
  exemption holds only when the capsule cannot change its height over the floor: every
  joint between the root and its link turns about the floor's normal (world vertical)
  at q = 0 (then at every q: such turns keep each other's axes vertical), or there is no
  joint; and the floor is static.  An exemption that fails this is a problem, and the
  pair is measured anyway;
* the goal below the floor (``n . (goal - center) < 0``) is a problem.

Labels name the shapes: ``link1_0 / box obstacle 2`` (capsule name, then the obstacle's
shape and its number in the plan's ``obstacles`` list, from 1 as in the scenario, errors
and plots), ``link1_0 / floor``, ``upper_arm_link_0 end b / floor`` (a capsule with one
resting end, :mod:`deplan.validate.resting`, measured by the ball at its other end),
``link1_0 / link3_0 (self)``.

The smallest clearance is reported by kind, under the planner's names and definitions
(:mod:`deplan.collision.path_check`): **obstacle clearance** (capsules and the obstacles
other than the floor), **floor clearance** (the floor and the capsules not exempt from it,
resting ends left out), **self clearance** (the self pairs).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from deplan.errors import PlanFileError
from deplan.shape_kinds.registry import BOX, CYLINDER, SHAPE_NAMES
from deplan.validate.resting import lowest_height, vertical_motion
from deplan.world.coal_shapes import coal_parts
from deplan.world.obstacle_set import ObstacleSet

#: GJK (boxes, cylinders) and EPA (boxes) tolerance of the distance queries.
TIGHT_TOLERANCE = 1e-12
TIGHT_ITERATIONS = 1000
#: Coal reports a failed distance query as -DBL_MAX.
COAL_FAILED = -1e300


@dataclass(frozen=True)
class CollisionInterval:
    """Samples in collision from ``start_s`` to ``end_s``; the deepest clearance and its pairs."""

    start_s: float
    end_s: float
    depth_m: float
    pairs: tuple[str, ...]


def obstacle_labels(world: ObstacleSet) -> list[str]:
    """``"box obstacle 2"`` (shape, number from 1 in the plan's ``obstacles``) or ``"floor"``."""
    return [
        "floor" if world.is_floor[j] else f"{SHAPE_NAMES[int(k)]} obstacle {j + 1}"
        for j, k in enumerate(world.kinds)
    ]


def _capsule_geometry(cap) -> tuple[coal.CollisionGeometry, pin.SE3]:
    """The Coal shape of a robot capsule and its placement in its joint's frame."""
    axis = cap.b_joint - cap.a_joint
    length = float(np.linalg.norm(axis))
    centre = 0.5 * (cap.a_joint + cap.b_joint)
    if length == 0.0:
        return coal.Sphere(cap.radius), pin.SE3(np.eye(3), centre)
    rot = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis / length)
    return coal.Capsule(cap.radius, length), pin.SE3(rot.matrix(), centre)


def _tighten(request: coal.DistanceRequest, kind: int) -> None:
    if kind in (BOX, CYLINDER):
        request.gjk_tolerance = TIGHT_TOLERANCE
        request.gjk_max_iterations = TIGHT_ITERATIONS
    if kind == BOX:
        request.epa_tolerance = TIGHT_TOLERANCE
        request.epa_max_iterations = TIGHT_ITERATIONS


class WorldScene:
    """A Coal scene of a robot's capsules, a plan's obstacles and self pairs.

    ``exempt`` holds ``(capsule, obstacle)`` index pairs left unmeasured; ``balls`` maps
    ``(capsule, obstacle)`` pairs measured by one end of the capsule only to that end
    (``"a"`` or ``"b"``: a ball of the capsule's radius there).  Pair ``p``
    (``labels[p]``) is ``pairs[p] = (capsule, obstacle)``, or ``(i, -1 - j)`` for the
    self pair of capsules ``i`` and ``j``; ``kinds[p]`` is ``"obstacle"``, ``"floor"`` or
    ``"self"``; an obstacle of several parts (a point cloud) has a pair per part, all with
    its label.
    """

    def __init__(
        self,
        robot,
        world: ObstacleSet,
        exempt: frozenset[tuple[int, int]] = frozenset(),
        balls: dict[tuple[int, int], str] | None = None,
    ) -> None:
        balls = balls or {}
        self.robot, self.world = robot, world
        geom = pin.GeometryModel()
        capsules = robot.capsules
        for cap in capsules:
            shape, placement = _capsule_geometry(cap)
            geom.addGeometryObject(pin.GeometryObject(cap.name, cap.joint_id, placement, shape))
        names = obstacle_labels(world)
        ids, owners, self._offsets = [], [], []
        for j in range(len(world)):
            rotation = world.rotations[j]
            for k, (shape, offset) in enumerate(
                coal_parts(int(world.kinds[j]), world.dims[j], world.cloud(j))
            ):
                shift = rotation @ offset
                placement = pin.SE3(rotation, world.centers[j] + shift)
                name = names[j] if k == 0 else f"{names[j]} part {k}"
                ids.append(geom.addGeometryObject(pin.GeometryObject(name, 0, placement, shape)))
                owners.append(j)
                self._offsets.append(shift)
        self.labels: list[str] = []
        self.pairs: list[tuple[int, int]] = []
        self.kinds: list[str] = []
        for i, cap in enumerate(capsules):
            balls_of: dict[str, int] = {}  # the capsule's end balls, one object each
            for j, sid in zip(owners, ids):
                if (i, j) in exempt:
                    continue
                first, label = i, f"{cap.name} / {names[j]}"
                if (i, j) in balls:
                    end = balls[i, j]
                    if end not in balls_of:
                        centre = cap.a_joint if end == "a" else cap.b_joint
                        balls_of[end] = geom.addGeometryObject(
                            pin.GeometryObject(
                                f"{cap.name} end {end}",
                                cap.joint_id,
                                pin.SE3(np.eye(3), np.asarray(centre, dtype=float)),
                                coal.Sphere(cap.radius),
                            )
                        )
                    first = balls_of[end]
                    label = f"{cap.name} end {end} / {names[j]}"
                geom.addCollisionPair(pin.CollisionPair(first, sid))
                self.labels.append(label)
                self.pairs.append((i, j))
                self.kinds.append("floor" if world.is_floor[j] else "obstacle")
        for i, j in robot.self_pairs:
            geom.addCollisionPair(pin.CollisionPair(i, j))
            self.labels.append(f"{capsules[i].name} / {capsules[j].name} (self)")
            self.pairs.append((i, -1 - j))
            self.kinds.append("self")
        self.geom, self.gdata = geom, pin.GeometryData(geom)
        for p, (_, j) in enumerate(self.pairs):
            if j >= 0:
                _tighten(self.gdata.distanceRequests[p], int(world.kinds[j]))
        self.model, self.data = robot.model, robot.model.createData()
        self._results = self.gdata.distanceResults  # read once: each access wraps anew
        # references taken once every object is in (adding objects may move the storage)
        self._translations = [geom.geometryObjects[sid].placement.translation for sid in ids]
        self._owners = owners
        self.failures = 0

    def __len__(self) -> int:
        return len(self.labels)

    def place(self, centres: np.ndarray) -> None:
        """Move the obstacles' centres to ``centres (J, 3)`` (m), rotations kept (each part
        at its rotated offset from its obstacle's centre)."""
        for translation, j, shift in zip(self._translations, self._owners, self._offsets):
            translation[:] = centres[j] + shift

    def _retry(self, p: int) -> float:
        """Pair ``p`` measured again with Coal's default tolerances (a fresh result), from
        the placements of the last ``computeDistances``; 0 (contact) when it fails again."""
        pair = self.geom.collisionPairs[p]
        shapes_, placements = [], []
        for g in (pair.first, pair.second):
            shapes_.append(self.geom.geometryObjects[g].geometry)
            oMg = self.gdata.oMg[g]
            placements.append(coal.Transform3s(oMg.rotation, oMg.translation))
        result = coal.DistanceResult()
        coal.distance(
            shapes_[0], placements[0], shapes_[1], placements[1], coal.DistanceRequest(), result
        )
        self.failures += 1
        value = float(result.min_distance)
        return value if value > COAL_FAILED else 0.0

    def pair_clearances(self, q: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """Signed clearance (m) of every pair, ``(P,)``, at configuration ``q`` with the
        obstacles at ``centres (J, 3)``."""
        self.place(centres)
        pin.computeDistances(self.model, self.data, self.geom, self.gdata, q)
        values = np.array([r.min_distance for r in self._results], dtype=float)
        for p in np.flatnonzero(values < COAL_FAILED):
            values[p] = self._retry(int(p))
        return values

    def min_clearance(self, q: np.ndarray, centres: np.ndarray) -> tuple[int, float]:
        """The pair of smallest signed clearance and that clearance (m)."""
        self.place(centres)
        k = pin.computeDistances(self.model, self.data, self.geom, self.gdata, q)
        value = self._results[k].min_distance
        if value > COAL_FAILED:
            return k, value
        values = np.array([r.min_distance for r in self._results], dtype=float)
        for p in np.flatnonzero(values < COAL_FAILED):
            values[p] = self._retry(int(p))
        k = int(np.argmin(values))
        return k, float(values[k])

    def clearance_table(self, q: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """Signed clearances (m) of every capsule and obstacle (the smallest over its
        parts), ``(C, J)``; NaN for the exempt pairs."""
        out = np.full((len(self.robot.capsules), len(self.world)), np.nan)
        for (i, j), value in zip(self.pairs, self.pair_clearances(q, centres)):
            if j >= 0:
                out[i, j] = np.fmin(out[i, j], value)
        return out


def continuous_check(
    scene: WorldScene, times: Sequence[float], configs: Sequence[np.ndarray]
) -> tuple[list[CollisionInterval], float, float, str, int, dict[str, float]]:
    """Collision intervals, smallest clearance (m), its time (s) and pair, the number of
    samples, and the smallest clearance of each kind (``{"obstacle": m, "floor": m,
    "self": m}``, +inf for a kind without pairs), measured at ``times`` and ``configs``
    with the obstacles on their motion."""
    kinds = dict.fromkeys(("obstacle", "floor", "self"), math.inf)
    if not len(scene):
        return [], math.inf, 0.0, "", 0, kinds
    times = [float(t) for t in times]
    centres = scene.world.at(np.array(times))
    values = np.array([scene.pair_clearances(q, centres[n]) for n, q in enumerate(configs)])
    closest = np.argmin(values, axis=1)
    clearance = values[np.arange(len(times)), closest]
    of_kind = np.array(scene.kinds)
    for kind in kinds:
        if (of_kind == kind).any():
            kinds[kind] = float(values[:, of_kind == kind].min())
    collisions = []
    inside = clearance < 0
    n = 0
    while n < len(times):
        if not inside[n]:
            n += 1
            continue
        m = n
        while m + 1 < len(times) and inside[m + 1]:
            m += 1
        run = slice(n, m + 1)
        pairs = tuple(dict.fromkeys(scene.labels[k] for k in closest[run]))
        collisions.append(CollisionInterval(times[n], times[m], float(clearance[run].min()), pairs))
        n = m + 1
    worst = int(np.argmin(clearance))
    low, label = float(clearance[worst]), scene.labels[closest[worst]]
    return collisions, low, times[worst], label, len(times), kinds


# ------------------------------------------------------------------ the floor


def floor_entries(plan) -> list[tuple[int, list[int] | None]]:
    """``(obstacle index, exempt capsule indices or None)`` of each floor entry of the plan
    document; raises PlanFileError on a malformed ``exempt_capsules``."""
    world = plan.world_obstacles if plan.world_obstacles is not None else plan.obstacles
    entries = plan.document.get("obstacles", [])
    count = len(plan.capsules)
    out = []
    for j in np.flatnonzero(world.is_floor):
        j = int(j)
        listed = entries[j].get("exempt_capsules") if j < len(entries) else None
        if listed is not None and not (
            isinstance(listed, list)
            and all(isinstance(i, int) and not isinstance(i, bool) for i in listed)
            and all(0 <= i < count for i in listed)
        ):
            raise PlanFileError(
                f"{plan.path}: obstacles[{j}] exempt_capsules = {listed!r}: expected a list "
                f"of capsule indices, 0 to {count - 1}"
            )
        out.append((j, listed))
    return out


def _ends_rest(robot, cap, normal: np.ndarray, centre: np.ndarray, margin) -> bool:
    """Whether both ends of ``cap`` rest (:mod:`deplan.validate.resting`): each never
    reaches the floor and always lies within the plan's safety ``margin`` (m) of it -- the
    planner's rule for exempting such a capsule; False without a margin."""
    if not isinstance(margin, (int, float)):
        return False
    heights = [lowest_height(robot.model, cap, end, normal, centre) for end in "ab"]
    return all(h is not None and 0.0 <= h < margin for h in heights)


def check_floor(
    robot, plan, problems: list[str], checks: dict[str, bool]
) -> frozenset[tuple[int, int]]:
    """The ``(capsule, floor)`` pairs the plan may leave unmeasured, and the floor's
    checks: ``checks["floor_exemptions"]`` (every exempt capsule keeps its height over a
    static floor; when some are listed) and ``checks["goal_above_floor"]``."""
    world = plan.world_obstacles if plan.world_obstacles is not None else plan.obstacles
    floors = floor_entries(plan)
    exempt, faults = set(), []
    for j, listed in floors:
        normal, centre = world.rotations[j][:, 2], world.centers[j]
        moving = bool(world.key_count[j]) or bool(np.any(world.velocities[j] != 0))
        for i in dict.fromkeys(listed or []):
            cap = robot.capsules[i]
            why = None
            if moving:
                why = "the floor moves"
            else:
                found = vertical_motion(robot.model, cap.joint_id, normal)
                if found is not None:
                    why = f"joint '{found[0]}' {found[1]}"
            margin = plan.document.get("safety_margin_m")
            if why is not None and not moving and _ends_rest(robot, cap, normal, centre, margin):
                why = None  # both its ends rest: it never touches the floor
            if why is None:
                exempt.add((i, j))
            else:
                faults.append(
                    f"the floor (obstacles[{j}]) exempts capsule {i} '{cap.name}' (link "
                    f"'{cap.link}'), but it can change height: {why}; checked against the "
                    f"floor anyway"
                )
        goal_height = float(normal @ (plan.goal - centre))
        below = goal_height < 0
        checks["goal_above_floor"] = checks.get("goal_above_floor", True) and not below
        if below:
            problems.append(
                f"the goal {np.round(plan.goal, 6).tolist()} is {-goal_height * 1000:.1f} mm "
                f"below the floor (z = {float(centre[2]):.4f} m)"
            )
    if any(listed for _, listed in floors):
        checks["floor_exemptions"] = not faults
    problems.extend(faults)
    return frozenset(exempt)
