"""The arm's drives: motor, gearbox and friction of each joint, and the electrical power
they draw (W) for a joint motion and its RNEA torques.

Per joint j, with ``qd`` the joint speed (rad/s), ``qdd`` its acceleration (rad/s^2) and
``tau`` the RNEA joint torque (N m, gravity included):

* friction at the joint (N m): ``tau_f = b qd + tau_c sign(qd)
  + phi1 / (1 + exp(-phi2 (qd + phi3))) - phi1 / (1 + exp(-phi2 phi3))`` -- viscous,
  Coulomb, and the sigmoid form Gaz et al. (2019) identified for the Panda (zero at rest;
  ``phi1 = 0`` drops it);
* the load the gearbox carries: ``tau_L = tau + tau_f``;
* the motor: speed ``w_m = N qd``, torque ``tau_m = N J_m qdd + tau_L / (N eta^s)``, where
  ``N`` is the gear ratio, ``J_m`` the rotor inertia (reflected to the joint as
  ``N^2 J_m``), ``eta`` the gear efficiency and ``s = +1`` while the motor drives the
  load (``tau_L qd > 0``), ``-1`` while the load drives the motor (``tau_L qd < 0``:
  the gearbox then passes on ``eta`` of the power) and ``0`` at rest (no power flows,
  the gearbox holds ``tau_L`` as it is; speeds below :data:`AT_REST` are rest, for the
  Coulomb term too);
* electrical power: ``P_j = tau_m w_m + (R / k_t^2) tau_m^2`` -- the motor's mechanical
  power plus its copper loss ``R i^2`` (``i = tau_m / k_t``; ``R / k_t^2 = 1 / K_m^2``,
  ``K_m`` the motor constant), which is paid also while the arm holds still.

What the supply delivers depends on where braking power goes (``regeneration``):

* ``none`` -- each drive burns its own negative power: ``P = sum_j max(P_j, 0)``;
* ``bus`` -- the drives share a DC bus: a braking joint feeds the others, the excess is
  burnt in a brake resistor: ``P = max(sum_j P_j, 0)`` (the default: the UR and Franka
  arms share a DC bus and do not feed the mains);
* ``full`` -- everything goes back to the supply: ``P = sum_j P_j``;

plus the controller's constant ``idle_power`` (W): counted only when a scenario sets
``[robot.drive] idle_power`` (the known arms' typical values, ``deplan robots NAME
--drive``, are estimates, and a constant draw shifts every motion's energy by the same
``P_idle T`` at a given duration).  So ``full <= bus <= none`` at every instant.  An arm
held still for T seconds costs exactly ``(sum_j (R_j / (k_tj N_j)^2) g_j^2 + P_idle) T``
with ``g_j`` the gravity torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from deplan.errors import RobotModelError

REGENERATION = ("bus", "none", "full")
#: joint speeds below this (rad/s) are rest for the friction and the gearbox's direction
AT_REST = 1e-9
#: The per-joint parameters, their units and what they must be.
PARAMETERS = {
    "gear_ratio": ("", "positive"),
    "torque_constant": ("N m/A", "positive"),
    "resistance": ("ohm", "non-negative"),
    "rotor_inertia": ("kg m^2", "non-negative"),
    "viscous": ("N m s/rad", "non-negative"),
    "coulomb": ("N m", "non-negative"),
    "sigmoid_gain": ("N m", "non-negative"),
    "sigmoid_slope": ("s/rad", "non-negative"),
    "sigmoid_offset": ("rad/s", "any"),
    "gear_efficiency": ("", "efficiency"),
}


@dataclass(frozen=True, eq=False)
class DriveModel:
    """The drives of an arm's ``nq`` joints (module docstring): one array of ``nq`` values
    per entry of :data:`PARAMETERS` (SI units), the regeneration policy, the idle power (W),
    and where the values came from (``source``: e.g. "ur5 defaults", "scenario")."""

    gear_ratio: np.ndarray
    torque_constant: np.ndarray
    resistance: np.ndarray
    rotor_inertia: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    sigmoid_gain: np.ndarray
    sigmoid_slope: np.ndarray
    sigmoid_offset: np.ndarray
    gear_efficiency: np.ndarray
    regeneration: str = "bus"
    idle_power: float = 0.0
    source: str = ""

    def __post_init__(self) -> None:
        nq = len(np.atleast_1d(self.gear_ratio))
        for name, (unit, rule) in PARAMETERS.items():
            values = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
            object.__setattr__(self, name, values)
            problem = _parameter_problem(values, nq, rule)
            if problem:
                raise RobotModelError(
                    f"[robot.drive] {name} = {values.tolist()}{' ' + unit if unit else ''}: "
                    f"{problem}"
                )
        if self.regeneration not in REGENERATION:
            raise RobotModelError(
                f"[robot.drive] regeneration = {self.regeneration!r}: expected one of "
                f"{', '.join(REGENERATION)}"
            )
        if not (math.isfinite(self.idle_power) and self.idle_power >= 0):
            raise RobotModelError(
                f"[robot.drive] idle_power = {self.idle_power} W: expected a finite number >= 0"
            )

    @property
    def nq(self) -> int:
        return len(self.gear_ratio)

    @property
    def copper(self) -> np.ndarray:
        """``R / k_t^2`` per joint (W / (N m)^2 at the motor)."""
        return self.resistance / self.torque_constant**2

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """Joint friction torque (N m) at joint speeds ``qd`` (``(S, nq)``, rad/s)."""
        tau = self.viscous * qd + self.coulomb * _moving_sign(qd)
        if np.any(self.sigmoid_gain):
            slope, offset, gain = self.sigmoid_slope, self.sigmoid_offset, self.sigmoid_gain
            tau = tau + gain / (1.0 + np.exp(-slope * (qd + offset)))
            tau = tau - gain / (1.0 + np.exp(-slope * offset))
        return tau

    def joint_power(self, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Electrical power ``P_j`` (W) of each joint's drive, ``(S, nq)``, for joint
        speeds, accelerations and RNEA torques ``(S, nq)`` (module docstring)."""
        load = tau + self.friction(qd)
        flow = load * _moving_sign(qd)
        eta = self.gear_efficiency
        through = np.where(flow > 0.0, 1.0 / eta, np.where(flow < 0.0, eta, 1.0))
        n = self.gear_ratio
        tau_m = n * self.rotor_inertia * qdd + load * through / n
        return tau_m * (n * qd) + self.copper * tau_m**2

    def power(self, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """What the supply delivers (W) at each sample, ``(S,)``: the joints' power under
        the regeneration policy, plus the idle power."""
        joints = self.joint_power(qd, qdd, tau)
        if self.regeneration == "none":
            total = np.clip(joints, 0.0, None).sum(axis=1)
        elif self.regeneration == "bus":
            total = np.clip(joints.sum(axis=1), 0.0, None)
        else:
            total = joints.sum(axis=1)
        return total + self.idle_power

    def as_dict(self) -> dict:
        """The parameters as the plan JSON records them (``robot.drive``, SI units)."""
        out = {name: getattr(self, name).tolist() for name in PARAMETERS}
        out.update(regeneration=self.regeneration, idle_power_W=self.idle_power)
        out["source"] = self.source
        return out

    @classmethod
    def from_dict(cls, data: dict) -> DriveModel:
        """The inverse of :meth:`as_dict`."""
        values = {name: data[name] for name in PARAMETERS}
        return cls(
            **values,
            regeneration=data.get("regeneration", "bus"),
            idle_power=float(data.get("idle_power_W", 0.0)),
            source=str(data.get("source", "")),
        )


def _moving_sign(qd: np.ndarray) -> np.ndarray:
    """``sign(qd)``, 0 within :data:`AT_REST` of rest: a time law's end velocity is zero up
    to rounding, and the Coulomb term and the gearbox's direction must not flip on it."""
    return np.where(np.abs(qd) > AT_REST, np.sign(qd), 0.0)


def _parameter_problem(values: np.ndarray, nq: int, rule: str) -> str | None:
    if values.shape != (nq,):
        return f"expected {nq} values (one per joint)"
    if not np.all(np.isfinite(values)):
        return "expected finite numbers"
    if rule == "positive" and np.any(values <= 0):
        return "expected numbers > 0"
    if rule == "non-negative" and np.any(values < 0):
        return "expected numbers >= 0"
    if rule == "efficiency" and np.any((values <= 0) | (values > 1)):
        return "expected numbers in (0, 1]"
    return None


@dataclass(frozen=True, eq=False)
class DriveOverrides:
    """What a scenario's ``[robot.drive]`` table gives: the known arm whose defaults to start
    from (``preset``; default: the arm's own name), per-joint parameter values that replace
    the defaults (``values``, SI), the regeneration policy and the idle power (W)."""

    preset: str | None = None
    values: dict = None  # type: ignore[assignment]
    regeneration: str | None = None
    idle_power: float | None = None

    def __post_init__(self) -> None:
        if self.values is None:
            object.__setattr__(self, "values", {})


#: Parameters an arm without defaults must be given; the others default to no friction,
#: no rotor inertia and a lossless gearbox.
REQUIRED = ("gear_ratio", "torque_constant", "resistance")


def resolve_drive(name: str | None, nq: int, overrides: DriveOverrides | None) -> DriveModel | None:
    """The drives of an arm called ``name`` with ``nq`` joints: its known defaults
    (:mod:`deplan.robot.drive_defaults`; ``overrides.preset`` names another arm's), with
    ``overrides`` applied; None when the arm has no defaults and nothing was given."""
    from deplan.robot.drive_defaults import DRIVE_DEFAULTS, drive_defaults

    overrides = overrides or DriveOverrides()
    base = overrides.preset or name
    defaults = drive_defaults(base)
    if overrides.preset is not None and defaults is None:
        known = ", ".join(DRIVE_DEFAULTS)
        raise RobotModelError(
            f"[robot.drive] preset = {overrides.preset!r}: expected an arm with drive "
            f"defaults: {known}"
        )
    given = {  # one number stands for every joint
        key: np.full(nq, float(v[0])) if np.size(v) == 1 else np.asarray(v, dtype=float)
        for key, v in overrides.values.items()
    }
    if defaults is None and not given:
        if overrides.regeneration is not None or overrides.idle_power is not None:
            missing = ", ".join(REQUIRED)
            raise RobotModelError(
                f"[robot.drive] the arm has no drive defaults: give {missing} (or a preset)"
            )
        return None
    if defaults is None:
        missing = [key for key in REQUIRED if key not in given]
        if missing:
            raise RobotModelError(
                f"[robot.drive] the arm has no drive defaults: give {', '.join(missing)} too "
                f"(or preset = a known arm)"
            )
        values = {key: np.zeros(nq) for key in PARAMETERS}
        values["gear_efficiency"] = np.ones(nq)
        source, idle = "scenario", 0.0
    else:
        values = {key: np.asarray(getattr(defaults, key), dtype=float) for key in PARAMETERS}
        if len(values["gear_ratio"]) != nq:
            raise RobotModelError(
                f"[robot.drive] the {base} drive defaults are for {len(values['gear_ratio'])} "
                f"joints; this arm has {nq}"
            )
        source = f"{base} defaults" + (", scenario values" if given else "")
        idle = 0.0  # the arm's typical idle power is counted only when asked for
    values.update(given)
    return DriveModel(
        **values,
        regeneration=overrides.regeneration or "bus",
        idle_power=idle if overrides.idle_power is None else float(overrides.idle_power),
        source=source,
    )
