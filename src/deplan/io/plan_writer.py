"""Writing a :class:`~deplan.planning.result.Plan`: the plan JSON (``deplan.plan/2``,
``docs/plan-format.md``) and the CSV files of its waypoints and executed motion.

The contract keys are read by the validator, the viewer and outside tools; other keys
may be added, those never renamed.
"""

from __future__ import annotations

import csv
import json
import math
from importlib.metadata import version
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from deplan.collision.path_check import PathCheck
from deplan.config.scenario import Scenario
from deplan.config.scenario_writer import scenario_to_dict
from deplan.io.plan_obstacles import FORMAT_2, obstacle_entries, rule_floor_contact
from deplan.io.plan_robot import robot_block
from deplan.numbers import finite_or_none
from deplan.world.obstacle_set import ObstacleSet

if TYPE_CHECKING:  # a type only: planning.result imports this module for Plan.to_json
    from deplan.planning.result import Plan

#: the format deplan writes
FORMAT = FORMAT_2


def _floats(array: np.ndarray) -> Any:
    """JSON-safe nested lists: non-finite numbers become None."""
    values = np.asarray(array, dtype=float).tolist()

    def clean(v: Any) -> Any:
        if isinstance(v, list):
            return [clean(x) for x in v]
        return finite_or_none(v)

    return clean(values)


def plan_to_dict(plan: Plan, folder: str | Path = ".") -> dict[str, Any]:
    """The ``deplan.plan/2`` document of ``plan``, as a file in ``folder`` (relative paths in
    its ``robot`` and ``scenario`` blocks are from there)."""
    check = plan.path_check
    doc: dict[str, Any] = {
        "format": FORMAT,
        "robot": robot_block(plan.robot, folder),
        "dt": plan.dt,
        "t": _floats(plan.t),
        "q": _floats(plan.q),
        "goal": _floats(plan.goal),
        "goal_tolerance": plan.goal_tolerance,
        "obstacles": obstacle_entries(_world_obstacles(plan), *_floor_contact(plan)),
        "capsules": [
            {"frame": c.link, "a": _floats(c.a), "b": _floats(c.b), "radius": c.radius}
            for c in plan.capsules
        ],
        "status": plan.status,
        "message": plan.message,
        "goal_error": finite_or_none(plan.goal_error),
        "planning_time_s": plan.planning_time_s,
        "evaluations": plan.evaluations,
        "history": [_floats(h) for h in plan.history],
        "backend": plan.backend,
        "obstacle_model": plan.obstacle_model,
        "seed": plan.seed,
        "ee": _floats(plan.ee),
        "terms": {
            "potential_change_J": _floats(plan.potential_change),
            "kinetic_J": _floats(plan.kinetic),
            "goal_distance_m": _floats(plan.goal_distance),
            "obstacle": _floats(plan.obstacle_term),
            "cost": _floats(plan.cost),
        },
        "energy_proxy_J": plan.energy_proxy,
        "limits": {
            "lower": _floats(plan.robot.lower),
            "upper": _floats(plan.robot.upper),
            "velocity": _floats(plan.robot.velocity_limit),
            "acceleration": _floats(plan.robot.acceleration_limit),
            "effort": _floats(plan.robot.effort_limit),
        },
        "time_scale": plan.time_scale,
    }
    if plan.trajectory is not None:
        doc["trajectory"] = trajectory_block(plan)
    if plan.start is not None:
        doc["start"] = _floats(plan.start)
    if plan.safety_margin is not None:
        doc["safety_margin_m"] = plan.safety_margin
    if plan.metrics is not None:
        doc["metrics"] = plan.metrics.as_dict()
    doc["method"] = plan.method
    doc["time_limit_hit"] = plan.time_limit_hit
    if plan.scenario is not None:
        doc.update(_goal_block(plan))
    if plan.greedy_energy is not None:
        doc["greedy_energy_J"] = plan.greedy_energy
    if plan.rescued_at_step is not None:
        doc["rescued_at_step"] = plan.rescued_at_step
    if plan.first_valid_s is not None:
        doc["first_valid_s"] = plan.first_valid_s
    if plan.energy_over_time is not None:
        doc["energy_over_time"] = [
            {"t_s": float(t), "energy_J": float(e)} for t, e in plan.energy_over_time
        ]
    if plan.search_history is not None:
        doc["search_history_J"] = _floats(plan.search_history)
        doc["search_seed_energy_J"] = finite_or_none(plan.search_seed_energy)
        doc["search_energy_J"] = finite_or_none(plan.search_energy)
    if check is not None:
        doc["collision_check"] = _check_block(check)
    if plan.motion_check is not None:
        doc["trajectory_check"] = _check_block(plan.motion_check)
    if plan.scenario is not None:
        doc.update(provenance_blocks(plan.scenario, folder))
    return doc


def _world_obstacles(plan: Plan) -> ObstacleSet:
    """The plan's obstacles, with the floor plane appended when its scenario has the floor
    on (and the plan's obstacles do not hold it already)."""
    obstacles, scenario = plan.obstacles, plan.scenario
    if scenario is None or not scenario.world.floor or obstacles.is_floor.any():
        return obstacles
    return obstacles.with_floor(scenario.world.floor_height)


def _floor_contact(plan: Plan) -> tuple[tuple[int, ...], tuple[tuple[int, str], ...]]:
    """The plan's capsules exempt from the floor and its resting capsule ends: as planning
    recorded them, else by the rule (:func:`deplan.io.plan_obstacles.rule_floor_contact`)."""
    if plan.floor_exempt is not None:
        return plan.floor_exempt, plan.floor_resting_ends or ()
    return rule_floor_contact(plan.robot, _world_obstacles(plan), plan.safety_margin)


def trajectory_block(plan: Plan) -> dict[str, Any]:
    """The ``trajectory`` block: the executed motion's samples and its peak fractions."""
    trajectory, robot = plan.trajectory, plan.robot
    fractions = trajectory.peak_fractions(
        robot.velocity_limit, robot.acceleration_limit, robot.effort_limit
    )
    block = {key: _floats(value) for key, value in trajectory.as_dict().items()}
    block["peak_fraction"] = {k: finite_or_none(v) for k, v in fractions.items()}
    return block


def _goal_block(plan: Plan) -> dict[str, Any]:
    """The goal's orientation or joint configuration, their tolerances and final errors."""
    spec, out = plan.scenario.goal_spec, {}
    if spec.rotation is not None:
        out["goal_orientation"] = spec.quaternion()
        out["orientation_tolerance_deg"] = math.degrees(spec.orientation_tolerance)
        out["goal_orientation_error_deg"] = math.degrees(plan.goal_orientation_error)
    if spec.q is not None:
        out["goal_q"] = _floats(spec.q)
        out["joint_tolerance_deg"] = math.degrees(spec.joint_tolerance)
        out["goal_joint_error_deg"] = math.degrees(plan.goal_joint_error)
    return out


def _check_block(check: PathCheck) -> dict[str, Any]:
    """The ``collision_check`` block: the final path check's figures."""
    return {
        "min_clearance_m": finite_or_none(check.min_clearance),
        "obstacle_clearance_m": finite_or_none(check.obstacle_clearance),
        "floor_clearance_m": finite_or_none(check.floor_clearance),
        "self_clearance_m": finite_or_none(check.self_clearance),
        "time_of_min_s": check.time_of_min,
        "lower_bound_m": finite_or_none(check.lower_bound),
        "resolution_m": check.resolution,
        "samples": check.samples,
        "collision_free": check.collision_free,
        "step_clearance_m": _floats(check.step_clearance),
    }


def provenance_blocks(scenario: Scenario, folder: str | Path) -> dict[str, Any]:
    """The ``scenario`` block (robot, start, goal, obstacles as a scenario file holds them;
    paths relative to ``folder``) and the ``planner`` block (every option, and the deplan
    version) of a plan made from ``scenario``: what ``deplan plan --replay`` re-plans."""
    tables = scenario_to_dict(scenario, folder)
    planner = tables.pop("planner")
    planner["deplan_version"] = version("deplan")
    return {"scenario": tables, "planner": planner}


def write_plan_json(plan: Plan, path: str | Path) -> Path:
    """Write ``plan`` as a ``deplan.plan/2`` JSON file (``docs/plan-format.md``); paths in
    it are also recorded relative to the file's folder.  Returns the path."""
    path = Path(path)
    path.write_text(json.dumps(plan_to_dict(plan, path.resolve().parent), indent=1) + "\n")
    return path


def write_plan_csv(plan: Plan, path: str | Path) -> Path:
    """The waypoints (not the executed motion): a header ``t_s,<joint>_rad,...`` and one row
    per waypoint."""
    path = Path(path)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t_s"] + [f"{name}_rad" for name in plan.joint_names])
        for t, q in zip(plan.t, plan.q):
            writer.writerow([repr(float(t))] + [repr(float(v)) for v in q])
    return path


def write_trajectory_csv(trajectory, joint_names, path: str | Path) -> Path:
    """The executed motion: ``t_s``, then per joint ``<joint>_rad``, ``<joint>_rad_s``,
    ``<joint>_rad_s2`` and ``<joint>_Nm``, one row per sample."""
    path = Path(path)
    units = (("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2"), ("tau", "Nm"))
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t_s"] + [f"{n}_{u}" for _, u in units for n in joint_names])
        columns = [getattr(trajectory, key) for key, _ in units]
        for k, t in enumerate(trajectory.t):
            row = [repr(float(t))]
            for values in columns:
                row += [repr(float(v)) for v in values[k]]
            writer.writerow(row)
    return path
