"""The paper's 3-DOF arm as parameters: read off a robot, and proved to be that arm.

:class:`PaperArm` holds the lengths, masses and inertias the closed forms of
:mod:`deplan.backends.analytic` need; :meth:`PaperArm.from_robot` refuses any robot
whose structure or kinematics differ from the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from deplan.backends.analytic_dynamics import joint_positions, mass_matrix_terms
from deplan.backends.base import as_samples
from deplan.errors import BackendError
from deplan.robot import Robot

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
                    f"closed form at q = {q.round(3).tolist()}): use backend = "
                    f'"kernel" (any URDF arm)'
                )
        return arm

    def joint_positions(self, Q: np.ndarray) -> np.ndarray:
        """Base, shoulder, elbow and end-effector positions (m): ``(S, N, 3) -> (S, N, 4, 3)``."""
        return joint_positions(as_samples(Q, 3), self.L1, self.L2, self.L3)

    def mass_matrix(self, Q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix ``M(q)`` (kg m^2): ``(N, 3) -> (N, 3, 3)``."""
        Q = np.asarray(Q, dtype=float)
        out = np.zeros((Q.shape[0], 3, 3))
        mass_matrix_terms(Q, self._params(), out)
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
