"""One view of a plan, in memory (:class:`~deplan.planning.result.Plan`) or a file
(:class:`~deplan.io.plan_record.PlanFile`): the ``deplan.plan/2`` (or ``/1``) document, its
arrays, and the robot.

The viewer (:mod:`deplan.viewer`) and the figures (:mod:`deplan.plots`) read plans only
through :class:`PlanSource`, so both work the same on a plan just computed and on one
read back from disk; it lives here, beside the plan file, so that neither output
depends on the other.  SI units throughout (s, rad, m).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from deplan.errors import DeplanError, PlanFileError
from deplan.io.plan_record import PlanFile
from deplan.io.plan_writer import plan_to_dict
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet

if TYPE_CHECKING:  # a type only: planning sits above io
    from deplan.planning.result import Plan

# The viewer's logger name (this view was the viewer's once), so that log lines and a
# ``deplan.viewer`` log filter read as they always have.
log = logging.getLogger("deplan.viewer.source")

#: Safety margin (m) assumed for plans whose document does not record ``safety_margin_m``.
DEFAULT_SAFETY_MARGIN = 0.05


@dataclass(eq=False)
class PlanSource:
    """A plan's data as arrays, plus its robot (loaded from the URDF on first use for files).

    ``t`` (s) and ``q`` (rad) have one row per waypoint; ``ee`` (m) is the end
    effector per waypoint; ``margin`` (m) is the planner's safety margin.
    """

    document: dict[str, Any]
    name: str
    t: np.ndarray
    q: np.ndarray
    dt: float
    goal: np.ndarray
    goal_tolerance: float
    obstacles: ObstacleSet
    status: str
    plan_file: PlanFile | None = None
    _robot: Robot | None = field(default=None, repr=False)

    def motion(self) -> tuple[np.ndarray, np.ndarray]:
        """``(t, q)`` of the motion the robot runs: the ``trajectory`` block's samples
        (s, rad) when the plan has one, else the waypoints (an older plan, whose joints
        move linearly between waypoints)."""
        block = self.document.get("trajectory")
        if isinstance(block, dict):
            try:
                t = np.asarray(block["t"], dtype=float)
                q = np.asarray(block["q"], dtype=float)
            except (KeyError, TypeError, ValueError):
                t = q = None
            if t is not None and q.ndim == 2 and q.shape == (len(t), self.q.shape[1]) and len(t):
                return t, q
            log.warning("the plan's trajectory block is malformed: showing its waypoints")
        return self.t, self.q

    @property
    def margin(self) -> float:
        """The safety margin (m): the document's ``safety_margin_m``, else 0.05 m."""
        value = self.document.get("safety_margin_m")
        if isinstance(value, (int, float)) and value >= 0:
            return float(value)
        return DEFAULT_SAFETY_MARGIN

    @property
    def steps(self) -> int:
        return len(self.q) - 1

    @property
    def duration(self) -> float:
        """Motion time (s) from the start to the last waypoint."""
        return float(self.t[-1]) if len(self.t) else 0.0

    def robot(self) -> Robot:
        """The plan's robot; for a plan file, rebuilt from its URDF (raises DeplanError)."""
        if self._robot is None:
            assert self.plan_file is not None
            self._robot = self.plan_file.load_robot()
        return self._robot

    def robot_or_none(self) -> Robot | None:
        """:meth:`robot`, or None (with a warning) when the URDF cannot be loaded."""
        try:
            return self.robot()
        except DeplanError as exc:
            log.warning("robot not loaded, figures drawn without it: %s", exc)
            return None

    def ee(self) -> np.ndarray:
        """End-effector position per waypoint (m), ``(M, 3)``: the document's, else by FK."""
        stored = self.document.get("ee")
        if isinstance(stored, list) and len(stored) == len(self.q):
            try:
                ee = np.array(stored, dtype=float)
            except (TypeError, ValueError):
                ee = None
            if ee is not None and ee.shape == (len(self.q), 3) and np.all(np.isfinite(ee)):
                return ee
        robot = self.robot()
        data = robot.model.createData()
        out = np.empty((len(self.q), 3))
        for i, q in enumerate(self.q):
            pin.forwardKinematics(robot.model, data, q)
            out[i] = pin.updateFramePlacement(robot.model, data, robot.ee_frame_id).translation
        return out

    def series(self, *keys: str) -> np.ndarray | None:
        """A numeric array stored under ``document[keys[0]][keys[1]]...``, or None."""
        value: Any = self.document
        for key in keys:
            if not isinstance(value, dict) or key not in value:
                return None
            value = value[key]
        if not isinstance(value, list):
            return None
        try:
            return np.array([np.nan if v is None else v for v in value], dtype=float)
        except (TypeError, ValueError):
            return None


def _is_plan(value: Any) -> bool:
    """Whether ``value`` is a plan in memory (:class:`~deplan.planning.result.Plan`): told
    by the attributes this module reads, so that io imports nothing of planning."""
    return all(hasattr(value, key) for key in ("scenario", "robot", "t", "q", "dt", "status"))


def plan_source(plan: Plan | PlanFile | PlanSource) -> PlanSource:
    """The :class:`PlanSource` of a plan in memory or a plan file (a source is returned as is)."""
    if isinstance(plan, PlanSource):
        return plan
    if isinstance(plan, PlanFile):
        if len(plan.q) == 0:
            raise PlanFileError(f"{plan.path}: 'q' has no waypoint")
        return PlanSource(
            document=plan.document,
            name=plan.path.stem,
            t=plan.t,
            q=plan.q,
            dt=plan.dt,
            goal=plan.goal,
            goal_tolerance=plan.goal_tolerance,
            obstacles=plan.obstacles,
            status=plan.status,
            plan_file=plan,
        )
    if _is_plan(plan):
        doc = plan_to_dict(plan)
        margin = getattr(plan, "safety_margin", None)
        if "safety_margin_m" not in doc and isinstance(margin, (int, float)):
            doc["safety_margin_m"] = float(margin)
        return PlanSource(
            document=doc,
            name=plan.robot.name,
            t=np.asarray(plan.t, dtype=float),
            q=np.asarray(plan.q, dtype=float),
            dt=float(plan.dt),
            goal=np.asarray(plan.goal, dtype=float),
            goal_tolerance=float(plan.goal_tolerance),
            obstacles=plan.obstacles,
            status=plan.status,
            _robot=plan.robot,
        )
    raise TypeError(f"expected a Plan or a PlanFile, got {type(plan).__name__}")
