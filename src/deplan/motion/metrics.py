"""Figures of merit of a planned motion (SI units), shared by the planner, validator and bench."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from deplan.motion.energy import EnergyReport, mechanical_energy, motion_energy
from deplan.numbers import finite_or_none


@dataclass(frozen=True, eq=False)
class MotionMetrics:
    """``steps`` waypoint intervals over ``duration_s``; path lengths in joint space
    (sum of ``||dq||``, rad) and of the end effector (sum of ``||dx||``, m, waypoint to
    waypoint); each joint's travel ``sum_i |q_ij - q_(i-1)j|`` (rad, ``joint_travel_rad``)
    and their total (``joint_travel_total_rad``, what ``[planner] max_joint_travel``
    bounds); the end effector's highest point (m, world z); final goal error (m); the
    mechanical energy of the clamped-spline time law (``energy``,
    :mod:`deplan.motion.energy`) and, for an arm with drive parameters, its electrical
    energy (``electrical``, :mod:`deplan.robot.drive`); ``energy_model`` is the one the
    plan was costed with and minimised (``electrical`` or ``mechanical``; also
    ``minimised``), ``planned_energy`` its value (J); ``mechanical`` is ``energy``."""

    steps: int
    duration_s: float
    goal_error_m: float
    joint_path_length_rad: float
    ee_path_length_m: float
    energy: EnergyReport
    electrical: EnergyReport | None = None
    energy_model: str = "mechanical"
    joint_travel_rad: tuple[float, ...] = ()
    ee_max_height_m: float = float("nan")

    @property
    def joint_travel_total_rad(self) -> float:
        """The joints' total travel (rad): the sum of :attr:`joint_travel_rad`."""
        return float(sum(self.joint_travel_rad))

    @property
    def mechanical(self) -> EnergyReport:
        """The mechanical energy's report (the same as ``energy``): ``mechanical.energy`` J."""
        return self.energy

    @property
    def minimised(self) -> str:
        """The energy the plan minimised: ``electrical`` or ``mechanical`` (``energy_model``)."""
        return self.energy_model

    @property
    def planned_energy(self) -> float:
        """The energy of the plan's own energy model (J): the one it minimised."""
        if self.energy_model == "electrical" and self.electrical is not None:
            return self.electrical.energy
        return self.energy.energy

    def as_dict(self) -> dict:
        electrical = None if self.electrical is None else self.electrical.energy
        return {
            "steps": self.steps,
            "duration_s": self.duration_s,
            "goal_error_m": self.goal_error_m,
            "joint_path_length_rad": self.joint_path_length_rad,
            "ee_path_length_m": self.ee_path_length_m,
            "energy_minimised": self.energy_model,
            "energy_minimised_J": self.planned_energy,
            "ee_max_height_m": finite_or_none(self.ee_max_height_m),
            "joint_travel_rad": list(self.joint_travel_rad),
            "joint_travel_total_rad": self.joint_travel_total_rad,
            "energy_electrical_J": electrical,
            "energy_mechanical_J": self.energy.energy,
            "energy_J": self.energy.energy,  # the mechanical energy, the key of plans /1
            "energy_model": self.energy_model,
            "peak_torque_Nm": self.energy.peak_torque.tolist(),
            "peak_speed_rad_s": self.energy.peak_speed.tolist(),
            "time_law": (
                "clamped cubic spline through the waypoints at their times t_i = i dt s, "
                "zero end velocities"
            ),
        }


def end_effector_path(model: pin.Model, frame_id: int, Q: np.ndarray) -> np.ndarray:
    """World positions of frame ``frame_id`` at each configuration, ``(M, 3)`` (m)."""
    data = model.createData()
    out = np.empty((len(Q), 3))
    for i, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        out[i] = data.oMf[frame_id].translation
    return out


def motion_metrics(
    model: pin.Model,
    frame_id: int,
    Q: np.ndarray,
    dt: float,
    goal: np.ndarray,
    time_scale: float = 1.0,
    drive=None,
    energy_model: str = "mechanical",
) -> MotionMetrics:
    """:class:`MotionMetrics` of waypoints ``Q`` at ``t_i = i dt time_scale`` (the executed
    motion's times, :mod:`deplan.motion.trajectory`); the electrical energy too when
    ``drive`` (a :class:`~deplan.robot.drive.DriveModel`) is given."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    t = np.arange(len(Q)) * dt * time_scale
    ee = end_effector_path(model, frame_id, Q)
    return MotionMetrics(
        steps=len(Q) - 1,
        duration_s=float(t[-1]),
        goal_error_m=float(np.linalg.norm(ee[-1] - np.asarray(goal, dtype=float))),
        joint_path_length_rad=float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum()),
        ee_path_length_m=float(np.linalg.norm(np.diff(ee, axis=0), axis=1).sum()),
        energy=mechanical_energy(model, t, Q),
        electrical=None if drive is None else motion_energy(model, t, Q, drive.power),
        energy_model=energy_model,
        joint_travel_rad=tuple(float(v) for v in joint_travel(Q)),
        ee_max_height_m=float(ee[:, 2].max()),
    )


def joint_travel(Q: np.ndarray) -> np.ndarray:
    """Each joint's travel along waypoints ``Q (M, nq)``: ``sum_i |q_ij - q_(i-1)j|`` (rad),
    ``(nq,)``."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    return np.abs(np.diff(Q, axis=0)).sum(axis=0)
