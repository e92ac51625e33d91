"""The result of planning: :class:`Plan`, a path and how it was found (its files are
:mod:`deplan.io.plan_writer`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from deplan.collision.path_check import PathCheck
from deplan.config.scenario import Scenario
from deplan.motion.metrics import MotionMetrics
from deplan.motion.trajectory import Trajectory
from deplan.robot import Capsule, Robot
from deplan.world import ObstacleSet

STATUSES = ("reached", "not_reached", "collision", "start_in_collision", "goal_unreachable")


@dataclass(frozen=True, eq=False)
class Plan:
    """A planned path and how it was found; SI units (rad, m, s, J).

    ``q[i]`` is waypoint i at ``t[i] = i dt s`` (``q[0]`` the start), ``s = time_scale``
    (>= 1) the uniform slow-down that keeps the executed motion (``trajectory``, the
    clamped spline through the waypoints at those times) within the robot's velocity,
    acceleration and effort limits (:mod:`deplan.motion.trajectory`).  Per-step
    arrays (``potential_change``, ``kinetic``, ``obstacle_term``, ``cost``,
    ``history``) have one entry per step i >= 1; ``goal_distance`` and
    ``ee`` have one per waypoint.
    """

    status: str
    message: str
    robot: Robot
    dt: float
    q: np.ndarray
    ee: np.ndarray
    goal: np.ndarray
    goal_tolerance: float
    obstacles: ObstacleSet
    goal_error: float
    planning_time_s: float
    evaluations: int
    backend: str
    obstacle_model: str
    seed: int
    potential_change: np.ndarray
    kinetic: np.ndarray
    goal_distance: np.ndarray
    obstacle_term: np.ndarray
    cost: np.ndarray
    history: tuple[np.ndarray, ...]
    path_check: PathCheck | None
    start: np.ndarray | None = None
    safety_margin: float | None = None
    metrics: MotionMetrics | None = None
    method: str = "greedy"
    greedy_energy: float | None = None
    rescued_at_step: int | None = None
    #: best energy (J) after each generation of the whole-path search whose motion the plan
    #: uses (NaN while nothing feasible was found); None when no such search was used
    search_history: np.ndarray | None = None
    #: planning stopped at the time limit ([planner] time_limit) with its best so far
    time_limit_hit: bool = False
    #: orientation and joint errors at the end (rad), for goals that ask them
    goal_orientation_error: float | None = None
    goal_joint_error: float | None = None
    #: the scenario that was planned (options included): what the plan file records
    scenario: Scenario | None = None
    #: the executed motion, sampled (None when no time scale keeps it within the limits)
    trajectory: Trajectory | None = None
    time_scale: float = 1.0
    #: the collision check of the executed motion on its own time law (None: not made)
    motion_check: PathCheck | None = None
    #: the capsules (indices into ``capsules``) exempt from the floor, whose floor pair no
    #: check looked at, and the resting capsule ends ``(capsule, "a" or "b")`` left out of
    #: their floor pair (:mod:`deplan.robot.floor_contact`); None when the plan was not
    #: checked against a floor (the plan file then applies the rule itself)
    floor_exempt: tuple[int, ...] | None = None
    floor_resting_ends: tuple[tuple[int, str], ...] | None = None
    #: seconds from the start of planning to the first valid motion (the feasibility
    #: engine's, :mod:`deplan.planning.first_motion`); None when no method measured it
    first_valid_s: float | None = None
    #: the best valid motion's energy over planning time, ``(k, 2)``: rows ``(s, J)``, one per
    #: improvement (the energy of the plan's model); None when not measured
    energy_over_time: np.ndarray | None = None

    @property
    def t(self) -> np.ndarray:
        return np.arange(len(self.q)) * self.dt * self.time_scale

    @property
    def urdf(self) -> Path:
        return self.robot.urdf_path

    @property
    def ee_frame(self) -> str:
        return self.robot.ee_frame

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot.joint_names

    @property
    def capsules(self) -> tuple[Capsule, ...]:
        return self.robot.capsules

    @property
    def steps(self) -> int:
        return len(self.q) - 1

    @property
    def search_seed_energy(self) -> float | None:
        """The whole-path search's best seed (J, its own energy samples), NaN when no seed
        was feasible; None without a search."""
        return None if self.search_history is None else float(self.search_history[0])

    @property
    def search_energy(self) -> float | None:
        """What the whole-path search ended with (J, its own energy samples); None without
        a search."""
        return None if self.search_history is None else float(self.search_history[-1])

    @property
    def energy_proxy(self) -> float:
        """The paper's energy proxy (J): ``sum |dP| + sum K`` over the steps (potential-energy
        change and kinetic energy at each waypoint, the greedy cost's terms)."""
        return float(self.potential_change.sum() + self.kinetic.sum())

    @property
    def reached(self) -> bool:
        return self.status == "reached"

    @property
    def evaluations_per_second(self) -> float:
        return self.evaluations / self.planning_time_s if self.planning_time_s > 0 else math.nan

    def to_json(self, path: str | Path) -> Path:
        """Write this plan as a ``deplan.plan/2`` JSON file (:func:`deplan.write_plan_json`);
        returns the path."""
        from deplan.io.plan_writer import write_plan_json

        return write_plan_json(self, path)

    def to_csv(self, path: str | Path) -> Path:
        """Write the waypoints as CSV, ``t_s`` (s) and one column per joint (rad), one row per
        waypoint (the executed motion is ``trajectory``; ``deplan plan --trajectory-csv``)
        (:func:`deplan.write_plan_csv`); returns the path."""
        from deplan.io.plan_writer import write_plan_csv

        return write_plan_csv(self, path)
