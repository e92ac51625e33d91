"""The Pinocchio backend: any URDF arm, energies from Pinocchio, clearances from Coal.

Positions come from ``pin.forwardKinematics``, energies from
``pin.computeKineticEnergy`` / ``pin.computePotentialEnergy``, and clearances
from Coal's signed capsule-obstacle distances (``pin.computeDistances``; each obstacle
its Coal shape, :func:`deplan.world.coal_shapes.coal_parts` -- one, or a ball per point of
a cloud -- placed by its rotation and centre), with the obstacles moved by mutating
cached placements (Pinocchio clears each pair's result before it computes it).  All
Pinocchio and Coal workspaces are created once, in the constructor.  Only the checked
pairs (:mod:`deplan.backends.obstacles`) are in the geometry model; the others read
``+inf``; a pair (capsule, obstacle of several parts) is the smallest over its parts.  A
pair checked by one capsule end pairs the obstacle with a ``coal.Sphere`` of
the capsule's radius at that end, on the capsule's joint.  Cylinder pairs ask GJK for
``CYLINDER_GJK_TOLERANCE`` (Coal's default, 1e-6, leaves micrometre errors on curved
shapes; ``tests/test_shape_distance.py``).

Where the time goes (measured, 3-DOF arm): one ``computeDistances`` over all
pairs plus reading back the closest pair costs ~2 us per configuration;
reading every pair's result costs ~1.3 us more per pair, so the hot path
(:meth:`min_clearance`) reads only the closest.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from deplan.backends.base import as_samples
from deplan.backends.obstacles import HeldObstacles
from deplan.backends.sweep import StepFilter, SweepStep, next_samples, sweep_start
from deplan.kernel.obstacles import END_A, SEGMENT
from deplan.robot import Capsule, Robot
from deplan.shape_kinds.registry import CYLINDER
from deplan.world.coal_shapes import coal_parts
from deplan.world.obstacle_set import ObstacleSet

#: GJK tolerance and iteration cap of the capsule-cylinder pairs (Coal: 1e-6, 128)
CYLINDER_GJK_TOLERANCE = 1e-12
CYLINDER_GJK_ITERATIONS = 1000


def capsule_geometry(cap: Capsule) -> tuple[coal.CollisionGeometry, pin.SE3]:
    """The Coal shape of ``cap`` and its placement in its joint frame (capsule axis = local z)."""
    axis = cap.b_joint - cap.a_joint
    length = float(np.linalg.norm(axis))
    centre = 0.5 * (cap.a_joint + cap.b_joint)
    if length == 0.0:
        return coal.Sphere(cap.radius), pin.SE3(np.eye(3), centre)
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis / length).matrix()
    return coal.Capsule(cap.radius, length), pin.SE3(rotation, centre)


class PinocchioBackend(HeldObstacles):
    """Batched quantities for any :class:`Robot`, computed by Pinocchio and Coal, among
    ``obstacles`` (:class:`ObstacleSet` or sphere radii; the floor exemption at
    ``floor_margin``, m: :mod:`deplan.backends.obstacles`)."""

    name = "pinocchio"

    def __init__(
        self,
        robot: Robot,
        obstacles: ObstacleSet | np.ndarray,
        floor_margin: float | None = None,
    ) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        self.segment_radius = np.array([c.radius for c in robot.capsules])
        self._hold_obstacles(robot, obstacles, floor_margin)
        geom = pin.GeometryModel()
        for cap in robot.capsules:
            shape, placement = capsule_geometry(cap)
            geom.addGeometryObject(pin.GeometryObject(cap.name, cap.joint_id, placement, shape))
        objects, owners, self._part_shift = self._obstacle_objects()
        part_ids = [geom.addGeometryObject(obj) for obj in objects]
        parts_of = [[] for _ in range(self.obstacle_count)]
        for gid, j in zip(part_ids, owners):
            parts_of[j].append(gid)
        # Pair order: the checked pairs capsule i x obstacle j (i * J + j increasing; one
        # model pair per part of j, in a run), then the self-collision pairs; a logical
        # pair k is the model pairs first[k] : first[k] + count[k].
        checked = np.flatnonzero(self.checked.ravel())
        J = self.obstacle_count
        balls = self._end_balls(geom)
        first = np.zeros(self.checked.size + len(robot.self_pairs), dtype=np.int64)
        count = np.zeros_like(first)
        model_pairs = 0
        for k in checked:
            c, j = int(k // J), int(k % J)
            link = c if self.ends[c, j] == SEGMENT else balls[(c, int(self.ends[c, j]))]
            first[k], count[k] = model_pairs, len(parts_of[j])
            for gid in parts_of[j]:
                geom.addCollisionPair(pin.CollisionPair(link, gid))
            model_pairs += len(parts_of[j])
        for i, j in robot.self_pairs:
            geom.addCollisionPair(pin.CollisionPair(i, j))
        self._checked_flat = checked
        self.n_obstacle_pairs = model_pairs
        first[self.checked.size :] = model_pairs + np.arange(len(robot.self_pairs))
        count[self.checked.size :] = 1
        self._pair_first, self._pair_count = first, count
        self._single = bool(np.all(count[checked] == 1))
        self.geometry_model = geom
        self.geometry_data = pin.GeometryData(geom)
        for k in checked[self.kinds[checked % J] == CYLINDER] if J else checked:
            for m in range(first[k], first[k] + count[k]):
                request = self.geometry_data.distanceRequests[int(m)]
                request.gjk_tolerance = CYLINDER_GJK_TOLERANCE
                request.gjk_max_iterations = CYLINDER_GJK_ITERATIONS
        # Cached references: mutating these arrays moves the obstacles (no new SE3 per call).
        objects = geom.geometryObjects
        self._obstacle_translation = [objects[g].placement.translation for g in part_ids]
        self._part_owner = np.array(owners, dtype=np.int64)
        self._results = self.geometry_data.distanceResults
        self._ends = [(c.joint_id, c.a_joint, c.b_joint) for c in robot.capsules]
        self._step_filter = StepFilter(robot, J)

    def _model_pairs(self, logical: np.ndarray) -> np.ndarray:
        """The model's pair indices of the logical pairs ``logical`` (the checked capsule x
        obstacle pairs at ``c * J + j``, then the self pairs); none for unchecked ones."""
        first, count = self._pair_first[logical], self._pair_count[logical]
        if not len(logical):
            return np.zeros(0, dtype=np.int64)
        return np.concatenate([np.arange(f, f + n) for f, n in zip(first, count)]).astype(np.int64)

    def _end_balls(self, geom: pin.GeometryModel) -> dict[tuple[int, int], int]:
        """Adds a ball of the capsule's radius at each capsule end that a pair is checked by
        (``ends``); ``{(capsule, END_A or END_B): geometry id}``."""
        out = {}
        used = {(int(c), int(self.ends[c, j])) for c, j in zip(*np.nonzero(self.ends))}
        for c, end in sorted(used):
            cap = self.robot.capsules[c]
            point = cap.a_joint if end == END_A else cap.b_joint
            obj = pin.GeometryObject(
                f"{cap.name}_end_{'a' if end == END_A else 'b'}",
                cap.joint_id,
                pin.SE3(np.eye(3), np.asarray(point, dtype=float).copy()),
                coal.Sphere(cap.radius),
            )
            out[(c, end)] = geom.addGeometryObject(obj)
        return out

    def _obstacle_objects(self) -> tuple[list[pin.GeometryObject], list[int], list[np.ndarray]]:
        """One geometry object per part of each obstacle (one part but for a cloud): its
        Coal shape, placed by its rotation and its centre at t = 0 plus its rotated offset
        (the translation is overwritten by every call); each part's obstacle and offset."""
        obstacles = self.obstacles
        objects, owners, shifts = [], [], []
        for j in range(len(obstacles)):
            rotation = obstacles.rotations[j]
            parts = coal_parts(int(obstacles.kinds[j]), obstacles.dims[j], obstacles.cloud(j))
            for k, (shape, offset) in enumerate(parts):
                shift = rotation @ offset
                name = f"obstacle_{j}" if k == 0 else f"obstacle_{j}_{k}"
                placement = pin.SE3(rotation.copy(), obstacles.centers[j] + shift)
                objects.append(pin.GeometryObject(name, 0, placement, shape))
                owners.append(j)
                shifts.append(shift)
        return objects, owners, shifts

    def _place_obstacles(self, centers: np.ndarray) -> None:
        for translation, j, shift in zip(
            self._obstacle_translation, self._part_owner, self._part_shift
        ):
            translation[:] = centers[j] + shift

    def ee_position(self, Q: np.ndarray) -> np.ndarray:
        model, data, fid = self.model, self.data, self.robot.ee_frame_id
        Q = np.asarray(Q, dtype=float)
        out = np.empty((Q.shape[0], 3))
        for n, q in enumerate(Q):
            pin.forwardKinematics(model, data, q)
            out[n] = pin.updateFramePlacement(model, data, fid).translation
        return out

    def kinetic_energy(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        model, data = self.model, self.data
        Q, V = np.asarray(Q, dtype=float), np.asarray(V, dtype=float)
        return np.array([pin.computeKineticEnergy(model, data, q, v) for q, v in zip(Q, V)])

    def potential_energy(self, Q: np.ndarray) -> np.ndarray:
        model, data = self.model, self.data
        Q = np.asarray(Q, dtype=float)
        return np.array([pin.computePotentialEnergy(model, data, q) for q in Q])

    def segments(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Q = as_samples(Q, self.model.nq)
        S, N = Q.shape[:2]
        C = len(self._ends)
        A, B = np.empty((S, N, C, 3)), np.empty((S, N, C, 3))
        model, data = self.model, self.data
        for s in range(S):
            for n in range(N):
                pin.forwardKinematics(model, data, Q[s, n])
                for c, (joint, a, b) in enumerate(self._ends):
                    placement = data.oMi[joint]
                    A[s, n, c] = placement.act(a)
                    B[s, n, c] = placement.act(b)
        return A, B

    def _for_each(self, Q: np.ndarray, centers: np.ndarray | None, read) -> None:
        """``computeDistances`` on each sample (obstacles placed); results go to ``read``."""
        model, data, gm, gd = self.model, self.data, self.geometry_model, self.geometry_data
        compute = pin.computeDistances
        for s in range(Q.shape[0]):
            if centers is not None:
                self._place_obstacles(centers[s])
            for n, q in enumerate(Q[s]):
                read(s, n, compute(model, data, gm, gd, q))

    def clearances(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        Q = as_samples(Q, self.model.nq)
        S, N = Q.shape[:2]
        C, J = len(self._ends), self.obstacle_count
        out = np.full((S, N, C * J), np.inf)
        results, checked = self._results, self._checked_flat
        pairs = range(self.n_obstacle_pairs)
        starts = self._pair_first[checked]

        def read(s, n, _):
            values = np.array([results[k].min_distance for k in pairs])
            if self._single:
                out[s, n, checked] = values
            elif len(values):
                out[s, n, checked] = np.minimum.reduceat(values, starts)

        self._for_each(Q, centers, read)
        return out.reshape(S, N, C, J)

    def self_clearances(self, Q: np.ndarray) -> np.ndarray:
        Q = as_samples(Q, self.model.nq)
        S, N = Q.shape[:2]
        out = np.empty((S, N, len(self.robot.self_pairs)))
        results = self._results
        pairs = range(self.n_obstacle_pairs, len(results))

        def read(s, n, _):
            out[s, n] = [results[k].min_distance for k in pairs]

        self._for_each(Q, None, read)
        return out

    def sweep_clearance(self, step: SweepStep, Q: np.ndarray) -> np.ndarray:
        q_prev, start, t_prev, dt = step.q_prev, step.start, step.t_prev, step.dt
        obstacles, margin, grid = step.obstacles, step.margin, step.grid
        Q = np.asarray(Q, dtype=float)
        pairs, out = sweep_start(self._step_filter, self, step, len(Q), len(self._results) > 0)
        if pairs is None:
            return out
        active, floor = pairs.active, pairs.floor
        model, data, gm, gd = self.model, self.data, self.geometry_model, self.geometry_data
        compute, results = pin.computeDistances, self._results
        dQ = Q - q_prev
        lipschitz = pairs.lipschitz(dQ)
        due = next_samples(0, grid, np.full(len(Q), start), margin, lipschitz)
        skipped = self._model_pairs(np.flatnonzero(~active))
        for k in skipped:
            gd.deactivateCollisionPair(int(k))
        try:
            for k in range(1, grid + 1):  # one obstacle placement per grid time, for all due
                hit = np.flatnonzero(due == k)
                if len(hit) == 0:
                    continue
                tau = k / grid
                self._place_obstacles(obstacles.at(t_prev + tau * dt)[0])
                samples = q_prev + tau * dQ[hit]
                found = np.array(
                    [results[compute(model, data, gm, gd, q)].min_distance for q in samples]
                )
                found = np.minimum(found, floor)
                np.minimum.at(out, hit, found)
                due[hit] = next_samples(k, grid, found, margin, lipschitz[hit])
        finally:
            for k in skipped:
                gd.activateCollisionPair(int(k))
        return out

    def min_clearance(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        Q = as_samples(Q, self.model.nq)
        S, N = Q.shape[:2]
        out = np.full((S, N), np.inf)
        if len(self._results) == 0:
            return out
        # The hot path: the loop of _for_each written out, without a callback per candidate.
        model, data, gm, gd = self.model, self.data, self.geometry_model, self.geometry_data
        compute, results = pin.computeDistances, self._results
        for s in range(S):
            self._place_obstacles(centers[s])
            row = out[s]
            for n, q in enumerate(Q[s]):
                row[n] = results[compute(model, data, gm, gd, q)].min_distance
        return out
