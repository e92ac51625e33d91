"""The analytic backend: the paper's closed forms for its 3-DOF arm (the oracle).

This module holds :class:`AnalyticBackend`; the arm's parameters and the proof that a
robot is that arm are in :mod:`~deplan.backends.analytic_arm`, the compiled kernels in
:mod:`~deplan.backends.analytic_dynamics` (kinematics, energies) and
:mod:`~deplan.backends.analytic_clearance` (capsule clearances).

The arm (paper, Sec. II-A): joint 1 yaws about the vertical, joints 2 and 3
pitch in the vertical plane, ``t2`` and ``t2 + t3`` measured from +z.  With
``r = L2 sin t2 + L3 sin(t2 + t3)`` the end effector is at

    X = sin t1 * r,   Y = cos t1 * r,   Z = L1 + L2 cos t2 + L3 cos(t2 + t3)

(the paper's Z plus the shoulder height L1, since our origin is the base).

Energies treat each link as a rigid body with its centre of mass on the link
axis at ``lc_k`` from its joint and a diagonal inertia ``(Ixx, Iyy, Izz)``
about it (uniform cylinders in ``urdf/arm3dof.urdf``).  The mass matrix is

    M11 = Izz1 + (m2 lc2^2 + Iyy2) s2^2 + Izz2 c2^2 + m3 rc3^2 + Iyy3 s23^2 + Izz3 c23^2
    M22 = m2 lc2^2 + Ixx2 + m3 (L2^2 + lc3^2 + 2 L2 lc3 cos t3) + Ixx3
    M23 = m3 (lc3^2 + L2 lc3 cos t3) + Ixx3,   M33 = m3 lc3^2 + Ixx3,   M12 = M13 = 0

with ``rc3 = L2 s2 + lc3 s23`` and the potential energy is
``P = g (m1 lc1 + m2 (L1 + lc2 c2) + m3 (L1 + L2 c2 + lc3 c23))``.
"""

from __future__ import annotations

import numpy as np

from deplan import geometry
from deplan.backends import analytic_clearance, analytic_dynamics
from deplan.backends.analytic_arm import MODEL_TOLERANCE, PaperArm
from deplan.backends.base import as_samples
from deplan.backends.obstacles import HeldObstacles
from deplan.backends.sweep import StepFilter, SweepStep
from deplan.errors import BackendError
from deplan.kernel.obstacles import END_A, END_B
from deplan.robot import GRAVITY, Robot
from deplan.shape_kinds.registry import PLANE, POINTS, SPHERE
from deplan.world.obstacle_set import ObstacleSet

#: the obstacle shapes the closed forms cover (a point cloud as its balls, spheres)
ANALYTIC_SHAPES = (SPHERE, PLANE, POINTS)

__all__ = ["MODEL_TOLERANCE", "AnalyticBackend", "PaperArm"]


class AnalyticBackend(HeldObstacles):
    """The paper's closed forms, batched and compiled; the oracle for other backends.

    Obstacles (:class:`ObstacleSet` or sphere radii; the floor exemption at
    ``floor_margin``, m: :mod:`deplan.backends.obstacles`) may be spheres, planes (the
    floor among them) and point clouds, each of whose points is a sphere to the closed
    forms (an obstacle's clearance the smallest over its spheres); another shape raises
    :class:`~deplan.errors.BackendError`.
    """

    name = "analytic"

    def __init__(
        self,
        robot: Robot,
        obstacles: ObstacleSet | np.ndarray,
        floor_margin: float | None = None,
    ) -> None:
        self.robot = robot
        self.arm = PaperArm.from_robot(robot)
        self._p = self.arm._params()
        self.segment_radius = np.array([c.radius for c in robot.capsules])
        self._hold_obstacles(robot, obstacles, floor_margin)
        refuse_shapes(self.obstacles)
        # The obstacles as the closed forms see them: each cloud's points as spheres
        # (obstacle _owner[k] shifted by _shift[k]); None when there is no cloud.
        self._owner, self._shift = sphere_parts(self.obstacles)
        own = slice(None) if self._owner is None else self._owner
        kinds, self._checked_x = self.kinds[own], np.ascontiguousarray(self.checked[:, own])
        self._ends_x = np.ascontiguousarray(self.ends[:, own])
        self._radius = np.ascontiguousarray(self.dims[own, 0])
        self._normals = np.ascontiguousarray(self.rotations[own, :, 2])
        self._planes = np.flatnonzero(kinds == PLANE)
        self._is_plane = np.broadcast_to(kinds == PLANE, self._checked_x.shape)
        self._sphere_checked = np.ascontiguousarray(self._checked_x & ~self._is_plane)
        self._plane_checked = np.ascontiguousarray(self._checked_x & self._is_plane)
        self._pairs = np.array(robot.self_pairs, dtype=np.int64).reshape(-1, 2)
        # the only non-adjacent pair of three links in a chain is (link1, link3)
        self._check_self = len(self._pairs) > 0
        self._step_filter = StepFilter(robot, self.obstacle_count)

    def joint_positions(self, Q: np.ndarray) -> np.ndarray:
        return self.arm.joint_positions(Q)

    def ee_position(self, Q: np.ndarray) -> np.ndarray:
        Q = np.asarray(Q, dtype=float)
        return self.arm.joint_positions(Q[None])[0, :, 3, :]

    def kinetic_energy(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        return analytic_dynamics.kinetic_energy(
            np.asarray(Q, dtype=float), np.asarray(V, dtype=float), self._p
        )

    def potential_energy(self, Q: np.ndarray) -> np.ndarray:
        return analytic_dynamics.potential_energy(np.asarray(Q, dtype=float), self._p, GRAVITY)

    def segments(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        P = self.arm.joint_positions(Q)
        return np.ascontiguousarray(P[:, :, :3, :]), np.ascontiguousarray(P[:, :, 1:, :])

    def clearances(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        """Spheres ``d(x, AB) - r - R``, planes ``min(n . (A - x), n . (B - x)) - r`` (m);
        ``+inf`` for the pairs not checked: ``(S, N, 3, J)``."""
        A, B = self.segments(Q)
        centers = self._spheres(np.asarray(centers, dtype=float))
        out = geometry.pair_clearance(A, B, self.segment_radius, centers, self._radius)
        if self._planes.size:
            x = centers[:, None, None, self._planes]  # (S, 1, 1, P, 3)
            n = self._normals[self._planes]  # (P, 3)
            height_a = ((A[:, :, :, None] - x) * n).sum(axis=-1)
            height_b = ((B[:, :, :, None] - x) * n).sum(axis=-1)
            ends = self._ends_x[:, self._planes]  # a link met by its ends, or by one of them
            lowest = np.where(ends == END_A, height_a, np.minimum(height_a, height_b))
            lowest = np.where(ends == END_B, height_b, lowest)
            out[..., self._planes] = lowest - self.segment_radius[:, None]
        out[..., ~self._checked_x] = np.inf
        if self._owner is None:
            return out
        return np.minimum.reduceat(out, np.flatnonzero(np.diff(self._owner, prepend=-1)), axis=-1)

    def sweep_clearance(self, step: SweepStep, Q: np.ndarray) -> np.ndarray:
        q_prev, start, t_prev, dt = step.q_prev, step.start, step.t_prev, step.dt
        obstacles, margin, grid = step.obstacles, step.margin, step.grid
        q_prev = np.asarray(q_prev, dtype=float)
        Q = np.asarray(Q, dtype=float)
        C, J = 3, self.obstacle_count
        step = self._step_filter(self, q_prev, t_prev, dt, obstacles, margin)
        active, floor = step.active, step.floor
        if not active.any():
            return np.full(len(Q), floor)
        obstacle_active = active[: C * J].reshape(C, J) & self.checked
        if self._owner is not None:
            obstacle_active = obstacle_active[:, self._owner]
        self_active = bool(self._check_self and active[C * J :].any())
        # the obstacles at every grid time k / grid, as obstacles.at(t_prev + k / grid * dt)
        times = t_prev + (np.arange(1, grid + 1) / grid) * dt
        arm = self.arm
        return analytic_clearance.sweep_clearance(
            q_prev,
            Q,
            float(start),
            np.ascontiguousarray(self._spheres(obstacles.at(times))),
            step.lipschitz(Q - q_prev),
            float(margin),
            int(grid),
            (arm.L1, arm.L2, arm.L3, self.segment_radius),
            self._radius,
            obstacle_active & ~self._is_plane,
            self_active,
            obstacle_active & self._is_plane,
            self._normals,
            self._ends_x,
            floor,
        )

    def self_clearances(self, Q: np.ndarray) -> np.ndarray:
        A, B = self.segments(Q)
        return geometry.self_clearance(A, B, self.segment_radius, self._pairs)

    def min_clearance(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        arm = self.arm
        return analytic_clearance.min_clearance(
            as_samples(Q, 3),
            self._spheres(np.asarray(centers, dtype=float)),
            arm.L1,
            arm.L2,
            arm.L3,
            self.segment_radius,
            self._radius,
            self._sphere_checked,
            self._check_self,
            self._plane_checked,
            self._normals,
            self._ends_x,
        )

    def _spheres(self, centers: np.ndarray) -> np.ndarray:
        """The obstacles' centres ``(..., J, 3)`` (m) as the closed forms' ``(..., J', 3)``:
        each cloud's points placed about its centre; as they are without clouds."""
        if self._owner is None:
            return centers
        return centers[..., self._owner, :] + self._shift


def sphere_parts(obstacles: ObstacleSet) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``(owner (J',), shift (J', 3))``: the obstacles with each point cloud replaced by its
    points (obstacle ``owner[k]``, at ``shift[k]`` from its centre, m, world axes), or
    ``(None, None)`` when there is no cloud."""
    if not np.any(obstacles.kinds == POINTS):
        return None, None
    counts = np.where(obstacles.kinds == POINTS, np.diff(obstacles.point_start), 1)
    owner = np.repeat(np.arange(len(obstacles)), counts)
    shift = np.zeros((len(owner), 3))
    starts = np.concatenate([[0], np.cumsum(counts)])
    for j in np.flatnonzero(obstacles.kinds == POINTS):
        shift[starts[j] : starts[j + 1]] = obstacles.cloud(j) @ obstacles.rotations[j].T
    return owner, shift


def refuse_shapes(obstacles: ObstacleSet) -> None:
    """BackendError naming the first obstacle the closed forms do not cover (anything but
    a sphere, a plane or a point cloud), and the backends that do."""
    other = ~np.isin(obstacles.kinds, ANALYTIC_SHAPES)
    if other.any():
        j = int(np.argmax(other))
        raise BackendError(
            f"backend 'analytic': {obstacles.labels[j]} is a {obstacles.shape_names[j]}; the "
            f"paper's closed forms cover spheres and planes only (and point clouds, as "
            f'spheres); use backend = "kernel" or "pinocchio"'
        )
