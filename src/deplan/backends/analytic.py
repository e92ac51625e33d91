"""The analytic backend: the paper's closed forms for its 3-DOF arm (the oracle).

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

from dataclasses import dataclass

import numba
import numpy as np
import pinocchio as pin

from deplan import geometry
from deplan.backends.base import as_samples
from deplan.collision.sweep import StepFilter, next_sample
from deplan.errors import BackendError
from deplan.robot import GRAVITY, Robot
from deplan.world.obstacles import ObstacleSet

#: Agreement required between the closed forms and Pinocchio before the oracle is used.
MODEL_TOLERANCE = 1e-12


@dataclass(frozen=True)
class PaperArm:
    """Parameters of the paper's arm: lengths (m), masses (kg), inertias (kg m^2)."""

    L1: float
    L2: float
    L3: float
    mass: tuple[float, float, float]
    com: tuple[float, float, float]  # lc_k: centre of mass along link k from its joint (m)
    inertia: tuple[tuple[float, float, float], ...]  # (Ixx, Iyy, Izz) of each link about its COM

    @classmethod
    def from_robot(cls, robot: Robot) -> PaperArm:
        """Read the parameters off ``robot`` and prove it is the paper's arm.

        Raises BackendError unless the robot has three joints, links whose
        centres of mass lie on their axes with diagonal inertias, one capsule
        per link around the joint-to-joint segment, and forward kinematics
        equal to the paper's closed form at probe configurations.
        """
        model = robot.model
        why = _paper_arm_mismatch(robot)
        if why:
            raise BackendError(
                f"the analytic backend models only the paper's 3-DOF arm (urdf/arm3dof.urdf); "
                f"robot '{robot.name}' {why}: use backend = \"pinocchio\""
            )
        lengths = [float(model.jointPlacements[j].translation[2]) for j in (2, 3)]
        L3 = float(model.frames[robot.ee_frame_id].placement.translation[2])
        mass = tuple(float(model.inertias[j].mass) for j in (1, 2, 3))
        com = tuple(float(model.inertias[j].lever[2]) for j in (1, 2, 3))
        inertia = tuple(tuple(np.diag(model.inertias[j].inertia).tolist()) for j in (1, 2, 3))
        arm = cls(lengths[0], lengths[1], L3, mass, com, inertia)  # type: ignore[arg-type]
        probe = np.random.default_rng(0).uniform(robot.lower, robot.upper, (8, 3))
        data = model.createData()
        for q in probe:
            pin.framesForwardKinematics(model, data, q)
            exact = arm.joint_positions(q[None])[0, 0]
            frames = [data.oMi[j].translation for j in (1, 2, 3)]
            frames.append(data.oMf[robot.ee_frame_id].translation)
            if not np.allclose(exact, np.array(frames), atol=MODEL_TOLERANCE, rtol=0):
                raise BackendError(
                    f"the analytic backend models only the paper's 3-DOF arm; robot "
                    f"'{robot.name}' has other joint axes (its kinematics differ from the paper's "
                    f'closed form at q = {q.round(3).tolist()}): use backend = "pinocchio"'
                )
        return arm

    def joint_positions(self, Q: np.ndarray) -> np.ndarray:
        """Base, shoulder, elbow and end-effector positions (m): ``(S, N, 3) -> (S, N, 4, 3)``."""
        return _joint_positions(as_samples(Q, 3), self.L1, self.L2, self.L3)

    def mass_matrix(self, Q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix ``M(q)`` (kg m^2): ``(N, 3) -> (N, 3, 3)``."""
        Q = np.asarray(Q, dtype=float)
        out = np.zeros((Q.shape[0], 3, 3))
        _mass_matrix_terms(Q, self._params(), out)
        return out

    def _params(self) -> np.ndarray:
        (m1, m2, m3), (lc1, lc2, lc3) = self.mass, self.com
        (_, _, izz1), (ixx2, iyy2, izz2), (ixx3, iyy3, izz3) = self.inertia
        return np.array(
            [self.L1, self.L2, m1, m2, m3, lc1, lc2, lc3, izz1, ixx2, iyy2, izz2, ixx3, iyy3, izz3]
        )


def _paper_arm_mismatch(robot: Robot) -> str:
    """Why ``robot`` is not the paper's arm, or '' when its structure matches."""
    model = robot.model
    if model.njoints != 4 or model.nq != 3:
        return f"has {model.nq} joints, not 3"
    ee = model.frames[robot.ee_frame_id]
    if ee.parentJoint != 3:
        return "has its end-effector frame off the third link"
    for j in (1, 2, 3):
        inertia = model.inertias[j]
        if np.abs(inertia.lever[:2]).max() > MODEL_TOLERANCE:
            return f"has link {j}'s centre of mass off its axis"
        matrix = inertia.inertia
        if np.abs(matrix - np.diag(np.diag(matrix))).max() > MODEL_TOLERANCE:
            return f"has a non-diagonal inertia on link {j}"
        if not np.allclose(model.jointPlacements[j].rotation, np.eye(3), atol=MODEL_TOLERANCE):
            return f"has a rotated joint placement at joint {j}"
    if len(robot.capsules) != 3:
        return f"has {len(robot.capsules)} collision capsules, not one per link"
    ends = [
        np.zeros(3),
        model.jointPlacements[2].translation,
        model.jointPlacements[3].translation,
        ee.placement.translation,
    ]
    for k, cap in enumerate(robot.capsules):
        if cap.joint_id != k + 1:
            return f"has capsule '{cap.name}' on joint {cap.joint_id}, expected {k + 1}"
        if not (
            np.allclose(cap.a_joint, 0.0, atol=MODEL_TOLERANCE)
            and np.allclose(cap.b_joint, ends[k + 1], atol=MODEL_TOLERANCE)
        ):
            return f"has capsule '{cap.name}' off its joint-to-joint segment"
    return ""


@numba.njit(cache=True)
def _joint_positions(Q, L1, L2, L3):
    S, N = Q.shape[0], Q.shape[1]
    P = np.zeros((S, N, 4, 3))
    for s in range(S):
        for n in range(N):
            t1, t2, t3 = Q[s, n, 0], Q[s, n, 1], Q[s, n, 2]
            s1, c1 = np.sin(t1), np.cos(t1)
            s2, c2 = np.sin(t2), np.cos(t2)
            s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
            P[s, n, 1, 2] = L1
            r2 = L2 * s2
            P[s, n, 2, 0] = s1 * r2
            P[s, n, 2, 1] = c1 * r2
            P[s, n, 2, 2] = L1 + L2 * c2
            r3 = r2 + L3 * s23
            P[s, n, 3, 0] = s1 * r3
            P[s, n, 3, 1] = c1 * r3
            P[s, n, 3, 2] = L1 + L2 * c2 + L3 * c23
    return P


@numba.njit(cache=True)
def _config_clearance(
    t1,
    t2,
    t3,
    cx,
    cy,
    cz,
    L1,
    L2,
    L3,
    seg_radius,
    sphere_radius,
    obstacle_active,
    self_active,
    floor,
):
    """Smallest clearance of one configuration over the active pairs, and ``floor``.

    Pairs: capsule c with sphere j (centre ``cx[j], cy[j], cz[j]``) where
    ``obstacle_active[c, j]``, and the column-forearm pair, the arm's only
    non-adjacent one, when ``self_active``.
    """
    s1, c1 = np.sin(t1), np.cos(t1)
    s2, c2 = np.sin(t2), np.cos(t2)
    s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
    ex, ey, ez = L2 * s1 * s2, L2 * c1 * s2, L1 + L2 * c2  # elbow
    fx, fy, fz = L3 * s1 * s23, L3 * c1 * s23, L3 * c23  # elbow -> end effector
    best = floor
    if self_active:
        d = geometry.segment_distance(
            0.0, 0.0, 0.0, 0.0, 0.0, L1, ex, ey, ez, ex + fx, ey + fy, ez + fz
        )
        best = min(best, d - seg_radius[0] - seg_radius[2])
    inv1, inv2, inv3 = 1.0 / (L1 * L1), 1.0 / (L2 * L2), 1.0 / (L3 * L3)
    for j in range(cx.shape[0]):
        x, y, z = cx[j], cy[j], cz[j]
        if obstacle_active[0, j]:
            d = geometry.segment_offset(0.0, 0.0, 0.0, 0.0, 0.0, L1, inv1, x, y, z)
            best = min(best, d - seg_radius[0] - sphere_radius[j])
        if obstacle_active[1, j]:
            d = geometry.segment_offset(0.0, 0.0, L1, ex, ey, ez - L1, inv2, x, y, z)
            best = min(best, d - seg_radius[1] - sphere_radius[j])
        if obstacle_active[2, j]:
            d = geometry.segment_offset(ex, ey, ez, fx, fy, fz, inv3, x, y, z)
            best = min(best, d - seg_radius[2] - sphere_radius[j])
    return best


@numba.njit(cache=True)
def _min_clearance(Q, centers, L1, L2, L3, seg_radius, sphere_radius, check_self):
    """:func:`_config_clearance` of every sample over all pairs, obstacles at ``centers[s]``."""
    S, N, J = Q.shape[0], Q.shape[1], centers.shape[1]
    out = np.empty((S, N))
    everything = np.ones((3, J), dtype=np.bool_)
    for s in range(S):
        cx, cy, cz = centers[s, :, 0].copy(), centers[s, :, 1].copy(), centers[s, :, 2].copy()
        for n in range(N):
            out[s, n] = _config_clearance(
                Q[s, n, 0],
                Q[s, n, 1],
                Q[s, n, 2],
                cx,
                cy,
                cz,
                L1,
                L2,
                L3,
                seg_radius,
                sphere_radius,
                everything,
                check_self,
                np.inf,
            )
    return out


@numba.njit(cache=True)
def _sweep_clearance(
    q_prev,
    Q,
    start,
    t_prev,
    dt,
    centers0,
    velocities,
    lipschitz_of,
    margin,
    grid,
    L1,
    L2,
    L3,
    seg_radius,
    sphere_radius,
    obstacle_active,
    self_active,
    floor,
):
    """Smallest sampled clearance of each straight motion, sampled as :mod:`deplan.collision.sweep` says."""
    N, J = Q.shape[0], centers0.shape[0]
    out = np.empty(N)
    cx, cy, cz = np.empty(J), np.empty(J), np.empty(J)
    for n in range(N):
        d1, d2, d3 = Q[n, 0] - q_prev[0], Q[n, 1] - q_prev[1], Q[n, 2] - q_prev[2]
        lipschitz = lipschitz_of[n]
        k = next_sample(0, grid, start, margin, lipschitz)
        best = np.inf
        while k <= grid:
            tau = k / grid
            t = t_prev + tau * dt
            for j in range(J):
                cx[j] = centers0[j, 0] + t * velocities[j, 0]
                cy[j] = centers0[j, 1] + t * velocities[j, 1]
                cz[j] = centers0[j, 2] + t * velocities[j, 2]
            c = _config_clearance(
                q_prev[0] + tau * d1,
                q_prev[1] + tau * d2,
                q_prev[2] + tau * d3,
                cx,
                cy,
                cz,
                L1,
                L2,
                L3,
                seg_radius,
                sphere_radius,
                obstacle_active,
                self_active,
                floor,
            )
            best = min(best, c)
            k = next_sample(k, grid, c, margin, lipschitz)
        out[n] = best
    return out


@numba.njit(cache=True)
def _mass_matrix_terms(Q, p, out):
    L2 = p[1]
    m3, lc2, lc3 = p[4], p[6], p[7]
    m2 = p[3]
    izz1, ixx2, iyy2, izz2, ixx3, iyy3, izz3 = p[8], p[9], p[10], p[11], p[12], p[13], p[14]
    for n in range(Q.shape[0]):
        t2, t3 = Q[n, 1], Q[n, 2]
        s2, c2 = np.sin(t2), np.cos(t2)
        s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
        c3 = np.cos(t3)
        rc3 = L2 * s2 + lc3 * s23
        out[n, 0, 0] = (
            izz1
            + (m2 * lc2 * lc2 + iyy2) * s2 * s2
            + izz2 * c2 * c2
            + m3 * rc3 * rc3
            + iyy3 * s23 * s23
            + izz3 * c23 * c23
        )
        out[n, 1, 1] = m2 * lc2 * lc2 + ixx2 + m3 * (L2 * L2 + lc3 * lc3 + 2 * L2 * lc3 * c3) + ixx3
        m23 = m3 * (lc3 * lc3 + L2 * lc3 * c3) + ixx3
        out[n, 1, 2] = m23
        out[n, 2, 1] = m23
        out[n, 2, 2] = m3 * lc3 * lc3 + ixx3


@numba.njit(cache=True)
def _kinetic_energy(Q, V, p):
    N = Q.shape[0]
    M = np.zeros((N, 3, 3))
    _mass_matrix_terms(Q, p, M)
    out = np.empty(N)
    for n in range(N):
        v1, v2, v3 = V[n, 0], V[n, 1], V[n, 2]
        out[n] = 0.5 * (
            M[n, 0, 0] * v1 * v1
            + M[n, 1, 1] * v2 * v2
            + 2 * M[n, 1, 2] * v2 * v3
            + M[n, 2, 2] * v3 * v3
        )
    return out


@numba.njit(cache=True)
def _potential_energy(Q, p, g):
    L1, L2 = p[0], p[1]
    m1, m2, m3, lc1, lc2, lc3 = p[2], p[3], p[4], p[5], p[6], p[7]
    N = Q.shape[0]
    out = np.empty(N)
    for n in range(N):
        c2 = np.cos(Q[n, 1])
        c23 = np.cos(Q[n, 1] + Q[n, 2])
        out[n] = g * (m1 * lc1 + m2 * (L1 + lc2 * c2) + m3 * (L1 + L2 * c2 + lc3 * c23))
    return out


class AnalyticBackend:
    """The paper's closed forms, batched and compiled; the oracle for other backends."""

    name = "analytic"

    def __init__(self, robot: Robot, obstacle_radius: np.ndarray) -> None:
        self.robot = robot
        self.arm = PaperArm.from_robot(robot)
        self._p = self.arm._params()
        self.segment_radius = np.array([c.radius for c in robot.capsules])
        self.obstacle_radius = np.asarray(obstacle_radius, dtype=float).reshape(-1)
        self._pairs = np.array(robot.self_pairs, dtype=np.int64).reshape(-1, 2)
        # the only non-adjacent pair of three links in a chain is (link1, link3)
        self._check_self = len(self._pairs) > 0
        self._step_filter = StepFilter(robot, len(self.obstacle_radius))

    def joint_positions(self, Q: np.ndarray) -> np.ndarray:
        return self.arm.joint_positions(Q)

    def ee_position(self, Q: np.ndarray) -> np.ndarray:
        Q = np.asarray(Q, dtype=float)
        return self.arm.joint_positions(Q[None])[0, :, 3, :]

    def kinetic_energy(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        return _kinetic_energy(np.asarray(Q, dtype=float), np.asarray(V, dtype=float), self._p)

    def potential_energy(self, Q: np.ndarray) -> np.ndarray:
        return _potential_energy(np.asarray(Q, dtype=float), self._p, GRAVITY)

    def segments(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        P = self.arm.joint_positions(Q)
        return np.ascontiguousarray(P[:, :, :3, :]), np.ascontiguousarray(P[:, :, 1:, :])

    def clearances(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        A, B = self.segments(Q)
        return geometry.pair_clearance(A, B, self.segment_radius, centers, self.obstacle_radius)

    def sweep_clearance(
        self,
        q_prev: np.ndarray,
        Q: np.ndarray,
        start: float,
        t_prev: float,
        dt: float,
        obstacles: ObstacleSet,
        margin: float,
        grid: int,
    ) -> np.ndarray:
        q_prev = np.asarray(q_prev, dtype=float)
        Q = np.asarray(Q, dtype=float)
        C, J = 3, len(self.obstacle_radius)
        step = self._step_filter(self, q_prev, t_prev, dt, obstacles, margin)
        active, floor = step.active, step.floor
        if not active.any():
            return np.full(len(Q), floor)
        obstacle_active = active[: C * J].reshape(C, J)
        self_active = bool(self._check_self and active[C * J :].any())
        arm = self.arm
        return _sweep_clearance(
            q_prev,
            Q,
            float(start),
            float(t_prev),
            float(dt),
            obstacles.centers,
            obstacles.velocities,
            step.lipschitz(Q - q_prev),
            float(margin),
            int(grid),
            arm.L1,
            arm.L2,
            arm.L3,
            self.segment_radius,
            self.obstacle_radius,
            obstacle_active,
            self_active,
            floor,
        )

    def self_clearances(self, Q: np.ndarray) -> np.ndarray:
        A, B = self.segments(Q)
        return geometry.self_clearance(A, B, self.segment_radius, self._pairs)

    def min_clearance(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        arm = self.arm
        return _min_clearance(
            as_samples(Q, 3),
            np.asarray(centers, dtype=float),
            arm.L1,
            arm.L2,
            arm.L3,
            self.segment_radius,
            self.obstacle_radius,
            self._check_self,
        )
