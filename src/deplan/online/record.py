"""The record of a closed-loop run: :class:`OnlineRun`, written as a ``deplan.plan/2`` file.

The plan file is the one every plan reader reads (:mod:`deplan.io.plan_reader`): ``t``/``q``
are the arm's positions at the ticks (``dt`` the replan period), ``trajectory`` the motion
the arm executed (the B-spline of the committed control points, sampled at 125 Hz and at
rest at both ends), ``obstacles`` the obstacles' *true* motion.  An ``online`` block adds
what the loop saw and did per tick (``docs/online.md``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from deplan.config.online_options import OnlineOptions
from deplan.io.plan_writer import _floats, plan_to_dict
from deplan.motion.energy import EnergyReport, energy_model, mechanical_power, sampled_energy
from deplan.motion.metrics import MotionMetrics, end_effector_path
from deplan.motion.trajectory import DEFAULT_RATE_HZ, Trajectory, rnea
from deplan.online import bspline
from deplan.online.sensor import true_velocities
from deplan.planning.result import Plan
from deplan.planning.scenario_backend import floor_contact_of, step_energies

ONLINE_FORMAT = "deplan.online/1"
TIME_LAW = (
    "uniform cubic B-spline of the committed control points, knots every replan period "
    "(the motion the arm executed)"
)
#: |qd| (rad/s) above which the arm counts as moving
MOVING = 1e-6


def executed_trajectory(robot, points: np.ndarray, period: float, rest: int) -> Trajectory:
    """The B-spline of ``points`` from t = 0 to its rest at tick ``rest``, at 125 Hz (the end
    included), with RNEA torques."""
    end = rest * period
    times = np.arange(int(math.floor(end * DEFAULT_RATE_HZ + 1e-9)) + 1) / DEFAULT_RATE_HZ
    if end - times[-1] > 1e-9:
        times = np.append(times, end)
    q, qd, qdd = bspline.evaluate(points, period, times)
    for k in (0, -1):  # at rest by construction (equal control points): drop the rounding
        qd[k], qdd[k] = 0.0, 0.0
    return Trajectory(DEFAULT_RATE_HZ, times, q, qd, qdd, rnea(robot.model, q, qd, qdd), 1.0)


def collisions(clearance: np.ndarray, moving: np.ndarray) -> dict[str, int]:
    """Intervals of consecutive samples in collision (clearance < 0), split by whether the
    arm was moving when each began."""
    inside = clearance < 0
    starts = np.flatnonzero(inside & ~np.concatenate([[False], inside[:-1]]))
    return {
        "collisions_moving": int(moving[starts].sum()),
        "collisions_at_rest": int((~moving[starts]).sum()),
    }


def _energy(trajectory: Trajectory, power=mechanical_power) -> EnergyReport:
    """The energy of the executed record, integrated over its own samples."""
    return sampled_energy(trajectory.t, trajectory.qd, trajectory.qdd, trajectory.tau, power)


@dataclass(frozen=True, eq=False)
class OnlineRun:
    """A closed-loop run: the scenario and options, every tick, the committed control
    points, the executed motion, its measures (``summary``) and the :class:`Plan` it is
    recorded as."""

    scenario: Any
    options: OnlineOptions
    ticks: tuple
    points: np.ndarray
    plan: Plan
    summary: dict[str, Any]

    @property
    def success(self) -> bool:
        return bool(self.summary["success"])

    @property
    def trajectory(self) -> Trajectory:
        return self.plan.trajectory

    def to_dict(self, folder: str | Path = ".") -> dict[str, Any]:
        """The plan document (``deplan.plan/2``) with its ``online`` block."""
        doc = plan_to_dict(self.plan, folder)
        doc["metrics"]["time_law"] = TIME_LAW
        doc["online"] = online_block(self)
        return doc

    def to_json(self, path: str | Path) -> Path:
        """Write the record as a plan JSON file; returns the path."""
        path = Path(path)
        text = json.dumps(self.to_dict(path.resolve().parent), allow_nan=False)
        path.write_text(text + "\n")
        return path


def compute_stats(ticks) -> dict[str, float]:
    planned = np.array([t.compute_s for t in ticks if t.evaluations > 0])
    if planned.size == 0:
        return {"compute_p50_s": 0.0, "compute_p95_s": 0.0, "compute_max_s": 0.0}
    return {
        "compute_p50_s": float(np.percentile(planned, 50)),
        "compute_p95_s": float(np.percentile(planned, 95)),
        "compute_max_s": float(planned.max()),
    }


def build_run(sim, state, began: float, elapsed: float) -> OnlineRun:
    """The :class:`OnlineRun` of a finished :class:`~deplan.online.loop.Simulation`."""
    scenario, options, backend = sim.scenario, sim.options, sim.backend
    robot, T = scenario.robot, sim.period
    rest = state.rest_tick()
    points = np.array(state.points + [state.points[-1]] * 3)
    trajectory = executed_trajectory(robot, points, T, rest)
    Q = bspline.evaluate(points, T, np.arange(rest + 1) * T)[0]
    clearance = backend.min_clearance(trajectory.q[:, None], sim.truth.at(trajectory.t))[:, 0]
    moving = np.abs(trajectory.qd).max(axis=1) > MOVING
    found = collisions(clearance, moving)
    ee = backend.ee_position(Q)
    error = float(np.linalg.norm(ee[-1] - scenario.goal))
    arrived = bool(np.isfinite(sim.rest_error(Q[-1]))) and (
        sim.rest_error(Q[-1]) <= scenario.options.goal_tolerance
    )
    in_time = rest * T <= options.deadline + 1e-9
    clear = found["collisions_moving"] + found["collisions_at_rest"] == 0
    status = (
        "reached"
        if arrived and in_time and clear
        else ("collision" if not clear else "not_reached")
    )
    energy = _energy(trajectory)
    ticks = tuple(state.ticks)
    summary = {
        "success": status == "reached",
        "arrived": arrived,
        "ticks": len(ticks),
        "overruns": int(sum(t.overrun for t in ticks)),
        **compute_stats(ticks),
        **found,
        "min_clearance_m": float(clearance.min()) if clearance.size else math.inf,
        "energy_J": energy.energy,
        "duration_s": rest * T,
        "goal_error_m": error,
        "statuses": {
            s: sum(t.status == s for t in ticks) for s in sorted({t.status for t in ticks})
        },
        "simulation_time_s": elapsed,
        **assumptions(sim, trajectory.t),
    }
    message = _message(status, summary, options)
    plan = _as_plan(sim, state, Q, trajectory, status, message, energy, elapsed)
    return OnlineRun(scenario, options, ticks, points[: rest + 3], plan, summary)


def assumptions(sim, times: np.ndarray) -> dict[str, Any]:
    """Whether the certificate's assumptions held over the run (``docs/online.md``): the
    speed bound (m/s), the observed obstacles' top true speed at the executed motion's
    sample ``times`` (m/s), and the readings whose centre was off by more than the noise
    bound."""
    options, truth = sim.options, sim.truth
    seen = ~truth.is_floor
    top = 0.0
    if seen.any() and len(times):
        top = max(float(np.linalg.norm(true_velocities(truth, t)[seen], axis=1).max()) for t in times)
    return {
        "certified": options.certify,
        "max_obstacle_speed_mps": options.max_obstacle_speed,
        "obstacle_top_speed_mps": top,
        "noise_bound_m": options.reach_noise,
        "readings_beyond_noise_bound": int(sim.noise_exceeded),
        "within_assumptions": bool(
            top <= options.max_obstacle_speed * (1 + 1e-9) and sim.noise_exceeded == 0
        ),
    }


def _as_plan(sim, state, Q, trajectory, status, message, energy, elapsed) -> Plan:
    """The :class:`Plan` a run is recorded as: tick positions ``Q``, the executed motion."""
    scenario, options, backend = sim.scenario, sim.options, sim.backend
    robot, T, ticks = scenario.robot, sim.period, state.ticks
    ee = backend.ee_position(Q)
    error = float(np.linalg.norm(ee[-1] - scenario.goal))
    rest = len(Q) - 1
    dP, K = step_energies(backend, Q, T)
    steps = len(Q) - 1
    return Plan(
        status=status,
        message=message,
        robot=robot,
        dt=T,
        q=Q,
        ee=ee,
        goal=scenario.goal.copy(),
        goal_tolerance=scenario.options.goal_tolerance,
        obstacles=scenario.obstacle_set,
        goal_error=error,
        planning_time_s=elapsed,
        evaluations=int(sum(t.evaluations for t in ticks)),
        backend=backend.name,
        obstacle_model=scenario.options.cost.obstacle_model,
        seed=scenario.options.seed,
        potential_change=dP,
        kinetic=K,
        goal_distance=np.linalg.norm(ee - scenario.goal, axis=1),
        obstacle_term=np.full(steps, np.nan),
        cost=np.full(steps, np.nan),
        history=tuple(state.histories),
        path_check=None,
        start=scenario.start.copy(),
        safety_margin=scenario.options.cost.safety_margin,
        method=f"online-{options.planner}",
        scenario=scenario,
        trajectory=trajectory,
        time_scale=1.0,
        metrics=MotionMetrics(
            steps=steps,
            duration_s=rest * T,
            goal_error_m=error,
            joint_path_length_rad=float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum()),
            ee_path_length_m=float(
                np.linalg.norm(
                    np.diff(
                        end_effector_path(robot.model, robot.ee_frame_id, trajectory.q), axis=0
                    ),
                    axis=1,
                ).sum()
            ),
            energy=energy,
            electrical=None if robot.drive is None else _energy(trajectory, robot.drive.power),
            energy_model=energy_model(scenario.options.cost.energy, robot.drive),
        ),
        **floor_contact_of(backend),
    )


def _message(status: str, summary: dict, options: OnlineOptions) -> str:
    return _outcome(status, summary, options) + _beyond(summary)


def _outcome(status: str, summary: dict, options: OnlineOptions) -> str:
    moving, resting = summary["collisions_moving"], summary["collisions_at_rest"]
    where = f"{summary['goal_error_m'] * 1000:.2f} mm from the goal"
    if status == "reached":
        return (
            f"goal reached at rest after {summary['duration_s']:.2f} s, {where}, collision-free "
            f"on the obstacles' true motion (min clearance {summary['min_clearance_m']:.4f} m)"
        )
    if status == "collision":
        return f"the executed motion collides ({moving} while moving, {resting} at rest), {where}"
    return f"goal not reached at rest within the deadline ({options.deadline:g} s): {where}"


def _beyond(summary: dict) -> str:
    """What of the certificate's assumptions did not hold ('' when all did, or it was off)."""
    if not summary["certified"] or summary["within_assumptions"]:
        return ""
    parts = []
    top, bound = summary["obstacle_top_speed_mps"], summary["max_obstacle_speed_mps"]
    if top > bound * (1 + 1e-9):
        parts.append(f"an obstacle moved at {top:.3g} m/s, above max_obstacle_speed = {bound:g} m/s")
    if summary["readings_beyond_noise_bound"]:
        parts.append(
            f"{summary['readings_beyond_noise_bound']} readings were off by more than "
            f"noise_bound = {summary['noise_bound_m']:g} m"
        )
    return "; outside the certificate's assumptions: " + " and ".join(parts)


def certificate_block(options: OnlineOptions) -> dict[str, Any] | None:
    """The bounds the certificate assumed (``max_obstacle_speed`` m/s, ``noise_bound`` m,
    the derived one filled in), or None when it was off."""
    if not options.certify:
        return None
    return {"max_obstacle_speed": options.max_obstacle_speed, "noise_bound": options.reach_noise}


def online_block(run: OnlineRun) -> dict[str, Any]:
    """The ``online`` block (``docs/online.md``)."""
    ticks = run.ticks
    seen = ticks[0].observation.seen if ticks else np.zeros(0, bool)

    def per_obstacle(rows) -> Any:
        array = np.array(rows, dtype=float).reshape(len(ticks), len(seen), -1)
        array[:, ~seen] = np.nan
        return _floats(array.squeeze(-1) if array.shape[-1] == 1 else array)

    return {
        "format": ONLINE_FORMAT,
        "executed": True,
        "time_law": TIME_LAW,
        "replan_period_s": run.options.replan_period,
        "budget_s": run.options.tick_budget,
        "planner": run.options.planner,
        "options": run.options.as_table(),
        "certificate": certificate_block(run.options),
        "control_points": _floats(run.points),
        "observed": [bool(s) for s in seen],
        "ticks": {
            "t": [t.t for t in ticks],
            "t_obs": [t.observation.t_obs for t in ticks],
            "compute_s": [t.compute_s for t in ticks],
            "overrun": [t.overrun for t in ticks],
            "status": [t.status for t in ticks],
            "evaluations": [t.evaluations for t in ticks],
            "clearance_predicted_m": _floats([t.clearance for t in ticks]),
            "certified_lower_bound_m": _floats([t.certified for t in ticks]),
            "rest_goal_error_m": _floats([t.rest_error for t in ticks]),
            "target": [None if t.target is None else _floats(t.target) for t in ticks],
            "observed_centers": per_obstacle([t.observation.centers for t in ticks]),
            "observed_velocities": per_obstacle([t.observation.velocities for t in ticks]),
            "predicted_centers": per_obstacle([t.predicted for t in ticks]),
            "true_centers": _floats(np.array([t.true for t in ticks])),
            "prediction_error_m": per_obstacle([t.prediction_error for t in ticks]),
        },
        "summary": {k: (_floats(v) if isinstance(v, float) else v) for k, v in run.summary.items()},
    }
