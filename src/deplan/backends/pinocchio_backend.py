"""The Pinocchio backend: any URDF arm, energies from Pinocchio, clearances from Coal.

Positions come from ``pin.forwardKinematics``, energies from
``pin.computeKineticEnergy`` / ``pin.computePotentialEnergy``, and clearances
from Coal's signed capsule-sphere distances (``pin.computeDistances``), with
the obstacle spheres moved by mutating cached placements.  All Pinocchio and
Coal workspaces are created once, in the constructor.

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
from deplan.collision.sweep import StepFilter, SweepStep, next_samples, sweep_start
from deplan.robot import Capsule, Robot


def capsule_geometry(cap: Capsule) -> tuple[coal.CollisionGeometry, pin.SE3]:
    """The Coal shape of ``cap`` and its placement in its joint frame (capsule axis = local z)."""
    axis = cap.b_joint - cap.a_joint
    length = float(np.linalg.norm(axis))
    centre = 0.5 * (cap.a_joint + cap.b_joint)
    if length == 0.0:
        return coal.Sphere(cap.radius), pin.SE3(np.eye(3), centre)
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis / length).matrix()
    return coal.Capsule(cap.radius, length), pin.SE3(rotation, centre)


class PinocchioBackend:
    """Batched quantities for any :class:`Robot`, computed by Pinocchio and Coal."""

    name = "pinocchio"

    def __init__(self, robot: Robot, obstacle_radius: np.ndarray) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        self.segment_radius = np.array([c.radius for c in robot.capsules])
        self.obstacle_radius = np.asarray(obstacle_radius, dtype=float).reshape(-1)

        geom = pin.GeometryModel()
        for cap in robot.capsules:
            shape, placement = capsule_geometry(cap)
            geom.addGeometryObject(pin.GeometryObject(cap.name, cap.joint_id, placement, shape))
        n_caps = len(robot.capsules)
        sphere_ids = []
        for j, radius in enumerate(self.obstacle_radius):
            obj = pin.GeometryObject(f"obstacle_{j}", 0, pin.SE3.Identity(), coal.Sphere(radius))
            sphere_ids.append(geom.addGeometryObject(obj))
        # Pair order: capsule i x obstacle j at i * J + j, then the self-collision pairs.
        for i in range(n_caps):
            for sid in sphere_ids:
                geom.addCollisionPair(pin.CollisionPair(i, sid))
        for i, j in robot.self_pairs:
            geom.addCollisionPair(pin.CollisionPair(i, j))
        self.n_obstacle_pairs = n_caps * len(sphere_ids)
        self.geometry_model = geom
        self.geometry_data = pin.GeometryData(geom)
        # Cached references: mutating these arrays moves the spheres (no new SE3 per call).
        self._sphere_translation = [
            geom.geometryObjects[s].placement.translation for s in sphere_ids
        ]
        self._results = self.geometry_data.distanceResults
        self._ends = [(c.joint_id, c.a_joint, c.b_joint) for c in robot.capsules]
        self._step_filter = StepFilter(robot, len(self.obstacle_radius))

    def _place_obstacles(self, centers: np.ndarray) -> None:
        for translation, centre in zip(self._sphere_translation, centers):
            translation[:] = centre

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
        C, J = len(self._ends), len(self.obstacle_radius)
        out = np.empty((S, N, C, J))
        results = self._results
        pairs = range(self.n_obstacle_pairs)

        def read(s, n, _):
            out[s, n] = np.array([results[k].min_distance for k in pairs]).reshape(C, J)

        self._for_each(Q, centers, read)
        return out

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
        for k in np.flatnonzero(~active):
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
            for k in np.flatnonzero(~active):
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
