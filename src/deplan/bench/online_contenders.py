"""Contenders of the online benchmark, and the row of one run (``deplan bench run`` with
``--planners online-greedy,offline-path``; ``docs/random-obstacles.md``).

* ``online-<planner>``, one for every planner of the closed loop
  (:data:`deplan.config.online_options.PLANNERS`): ``deplan.simulate`` with that planner and the
  scenario's ``[online]`` table; the obstacles' future is unknown to it, it sees them tick
  by tick.  With ``[online] clock = "wall"`` (the default) its compute is measured, so
  its rows depend on the machine's load (``clock = "evaluations"`` makes them
  bit-reproducible).  Before its first run in a process, the loop runs two ticks of the
  scenario unrecorded, so that compiling the kernels is not charged to a tick;
* ``offline-path``: deplan's offline ``path`` method planned once, on what the loop's
  sensor and predictor give at t = 0 (``[online]`` noise and predictor; by default every
  obstacle at its t = 0 velocity, the slope of its first keyframe segment, forever), and
  executed blindly.

Every contender's executed motion (``plan.trajectory``) is checked by the validator
(:mod:`deplan.validate`) against the obstacles' **true** motion (the scenario's
keyframes).  **Success**: the goal reached at rest (the validator's goal check, and the
contender claims it) by the scenario's ``[online] deadline``, with no collision.

A new contender is a function ``(scenario, folder) -> Execution`` and one entry in
:data:`CONTENDERS`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from deplan.bench.jobs import Job, family_of, job_scenario
from deplan.config.online_options import PLANNERS, OnlineOptions
from deplan.config.scenario import Scenario
from deplan.errors import DeplanError
from deplan.io.plan_file import parse_plan, plan_to_dict
from deplan.motion.energy import mechanical_power, sampled_energy
from deplan.motion.trajectory import Trajectory
from deplan.planning.ik import solve_ik
from deplan.registry import Entry, Registry
from deplan.validate import ValidationReport, validate_plan

log = logging.getLogger(__name__)

#: a row's ``kind`` when an online contender made it (offline rows have none)
KIND = "online"
#: |qd| (rad/s) above which the arm counts as moving (as ``deplan simulate`` counts it)
MOVING = 1e-6
#: the row fields that measure compute time (the runner's TIMING_FIELDS holds them too)
TIMING_FIELDS = ("compute_p50_ms", "compute_p95_ms", "compute_max_ms")


@dataclass(frozen=True, eq=False)
class Execution:
    """What a contender made of a scenario: the plan document of the motion the arm
    executed (``document``, its obstacles the true ones), that motion (``trajectory``),
    the contender's own status and whether it claims the goal, its compute (s) and
    evaluations; for the closed loop its ticks, overruns and per-tick compute (s: p50,
    p95, max over the ticks that planned)."""

    document: dict
    trajectory: Trajectory
    planner_status: str
    claims_goal: bool
    planning_time_s: float
    evaluations: int
    ticks: int | None = None
    overruns: int | None = None
    compute_s: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class OnlineContender(Entry):
    """A named way to run a scenario (``target``: ``(scenario, folder) -> Execution``);
    ``deterministic``: the same rows on every run."""

    deterministic: bool = True


def online_options(scenario: Scenario, planner: str | None = None) -> OnlineOptions:
    """The scenario's ``[online]`` options, with ``planner`` when given."""
    from deplan.online import online_options as options_of

    return options_of(scenario, {"planner": planner})


_WARM: set[tuple] = set()


def _warm_up(scenario: Scenario, options: OnlineOptions) -> None:
    """Two unrecorded ticks of the loop, once per process, robot, backend and planner."""
    from deplan.online import simulate

    key = (scenario.robot.name, scenario.options.backend, options.planner)
    if key in _WARM or options.clock != "wall":
        return
    _WARM.add(key)
    short = options.with_overrides(deadline=options.replan_period)
    simulate(scenario, short, np.random.default_rng(0))
    log.debug("warmed up the %s loop for %s", options.planner, key[:2])


def closed_loop(planner: str) -> Callable[[Scenario, Path], Execution]:
    """The contender ``online-<planner>``: ``deplan.simulate`` with that planner."""

    def run(scenario: Scenario, folder: Path) -> Execution:
        from deplan.online import simulate

        options = online_options(scenario, planner)
        _warm_up(scenario, options)
        result = simulate(scenario, options)
        s = result.summary
        return Execution(
            document=result.to_dict(folder),
            trajectory=result.trajectory,
            planner_status=result.plan.status,
            claims_goal=bool(s["arrived"]),
            planning_time_s=float(s["simulation_time_s"]),
            evaluations=int(result.plan.evaluations),
            ticks=int(s["ticks"]),
            overruns=int(s["overruns"]),
            compute_s=(s["compute_p50_s"], s["compute_p95_s"], s["compute_max_s"]),
        )

    return run


def predicted_scenario(scenario: Scenario, options: OnlineOptions) -> Scenario:
    """``scenario`` with each obstacle replaced by what the loop predicts at t = 0: the
    sensor's reading at t = 0 (with ``[online]`` noise, drawn from ``default_rng(seed)``)
    carried forward by the predictor (constant velocity: the reading's velocity, the
    slope of the first keyframe segment; static: none), for ever."""
    from deplan.online.sensor import Sensor

    own = scenario.obstacle_set
    sensor = Sensor(own, options.noise_m, options.noise_mps, options.latency)
    reading = sensor.observe(0.0, np.random.default_rng(scenario.options.seed))
    moving = options.predictor == "constant-velocity"
    obstacles = tuple(
        replace(o, center=c, velocity=v if moving else np.zeros(3), keyframes=None)
        for o, c, v in zip(scenario.obstacles, reading.centers, reading.velocities)
    )
    return replace(scenario, obstacles=obstacles)


def blind_path(scenario: Scenario, folder: Path) -> Execution:
    """The contender ``offline-path``: the ``path`` method planned once on
    :func:`predicted_scenario`, its motion recorded against the true obstacles."""
    from deplan.planning import plan

    truth = scenario.with_options(method="path")
    planned = plan(predicted_scenario(truth, online_options(scenario)))
    executed = replace(planned, obstacles=truth.obstacle_set, scenario=truth)
    if planned.trajectory is None:
        raise DeplanError(f"offline-path: the {planned.method} plan has no executed motion")
    return Execution(
        document=plan_to_dict(executed, folder),
        trajectory=planned.trajectory,
        planner_status=planned.status,
        claims_goal=planned.status == "reached",
        planning_time_s=float(planned.planning_time_s),
        evaluations=int(planned.evaluations),
    )


CONTENDERS = Registry(
    "online contender",
    (
        *(
            OnlineContender(
                f"online-{name}",
                closed_loop(name),
                f"the closed loop with its {name} planner (obstacles seen tick by tick)",
                deterministic=False,
            )
            for name in PLANNERS
        ),
        OnlineContender(
            "offline-path",
            blind_path,
            "the path method planned once on the t = 0 prediction, executed blindly",
        ),
    ),
)


def is_online(name: str) -> bool:
    return name in CONTENDERS


def contender(name: str) -> OnlineContender:
    return CONTENDERS.entry(name)


def check_overrides(planners: list[str], max_steps: int | None, duration: float | None) -> None:
    """Refuse what the online contenders cannot use: a ``max_steps`` override for the
    closed-loop ones (they run to the deadline, not to a step count) and a ``duration``
    override for any of them (the loop runs until it arrives; ``offline-path`` plans on
    the prediction as the scenario asks)."""
    loops = [p for p in planners if is_online(p) and contender(p).target is not blind_path]
    if max_steps is not None and loops:
        raise DeplanError(
            f"--max-steps {max_steps}: {', '.join(loops)} run to the scenario's [online] "
            f"deadline, not to a number of steps; leave --max-steps out or run them apart"
        )
    online = [p for p in planners if is_online(p)]
    if duration is not None and online:
        raise DeplanError(
            f"--duration {duration:g}: {', '.join(online)} run in the closed loop until they "
            f"arrive, not for a fixed duration; leave --duration out or run them apart"
        )


def first_turn(scenario: Scenario) -> float | None:
    """When the first obstacle leaves its first keyframe segment (s: it turns, or stops at
    its last key); None when none does (no keyframes: the prediction at t = 0 holds)."""
    obstacles = scenario.obstacle_set
    times = [float(obstacles.key_t[j, 1]) for j in np.flatnonzero(obstacles.key_count >= 2)]
    return min(times) if times else None


def energies(robot, trajectory: Trajectory) -> tuple[float | None, float]:
    """``(electrical, mechanical)`` energy (J) of the executed motion: the trapezoidal
    integral of the drives' supply power (None without drive parameters) and of
    ``sum |tau qd|``."""
    t, qd, qdd, tau = trajectory.t, trajectory.qd, trajectory.qdd, trajectory.tau
    mechanical = sampled_energy(t, qd, qdd, tau, mechanical_power).energy
    drive = getattr(robot, "drive", None)
    electrical = None if drive is None else sampled_energy(t, qd, qdd, tau, drive.power).energy
    return electrical, mechanical


def collision_split(report: ValidationReport, trajectory: Trajectory) -> dict[str, int]:
    """The validator's collision intervals, split by whether the arm was moving (some
    ``|qd| > MOVING`` rad/s, joint speeds interpolated in time) when each began."""
    moving = 0
    for c in report.collisions:
        speed = [
            np.interp(c.start_s, trajectory.t, trajectory.qd[:, j])
            for j in range(trajectory.qd.shape[1])
        ]
        moving += bool(np.max(np.abs(speed)) > MOVING)
    return {"collisions_moving": moving, "collisions_at_rest": len(report.collisions) - moving}


def progress(scenario: Scenario, q_end: np.ndarray) -> float | None:
    """``1 - |q_goal - q_end| / |q_goal - q_start|`` (joint space): ``q_goal`` is the goal's
    joint configuration, or for a position goal the IK solution damped least squares
    reaches from ``q_end`` (the closest to where the arm ended).  None when start and
    ``q_goal`` coincide."""
    spec = scenario.goal_spec
    if spec.q is not None:
        q_goal = np.asarray(spec.q, dtype=float)
    else:
        q_goal = solve_ik(scenario.robot, scenario.goal, q_end)[0]
    span = float(np.linalg.norm(q_goal - scenario.start))
    return None if span == 0 else 1.0 - float(np.linalg.norm(q_goal - q_end)) / span


def _ms(value: float | None) -> float | None:
    return None if value is None else 1000.0 * float(value)


def _outcome(scenario: Scenario, run: Execution, report: ValidationReport) -> dict:
    """Status, success and what decides them."""
    deadline = online_options(scenario).deadline
    duration = float(run.trajectory.t[-1])
    goal = all(report.checks.get(k, True) for k in ("goal", "goal_orientation", "goal_joints"))
    reached = run.claims_goal and goal and duration <= deadline + 1e-9
    clear = bool(report.checks["collision_free"])
    status = "collision" if not clear else ("reached" if reached else "not_reached")
    return {
        "status": status,
        "planner_status": run.planner_status,
        "success": reached and clear,
        "reached": reached,
        "collision_free": clear,
        "valid": report.valid,
        "problems": list(report.problems),
        "deadline_s": deadline,
        "duration_s": duration,
    }


def online_row(path: Path, name: str, scenario: Scenario, run: Execution) -> dict:
    """The row of ``run`` (contender ``name`` on the scenario file ``path``)."""

    report = validate_plan(parse_plan(run.document, path))
    outcome = _outcome(scenario, run, report)
    electrical, mechanical = energies(scenario.robot, run.trajectory)
    turn = first_turn(scenario)
    compute = run.compute_s or (None, None, None)
    return {
        "kind": KIND,
        "scenario": path.name,
        "family": family_of(scenario.name, path),
        "robot": scenario.robot.name,
        "planner": name,
        "seed": scenario.options.seed,
        "obstacles": len(scenario.obstacles),
        **outcome,
        "progress": progress(scenario, run.trajectory.q[-1]),
        **collision_split(report, run.trajectory),
        "min_clearance_m": None
        if math.isinf(report.min_clearance_m)
        else float(report.min_clearance_m),
        "goal_error_m": report.goal_error_m,
        "first_turn_s": turn,
        "turn_free": turn is None or outcome["duration_s"] <= turn,
        "energy_electrical_J": electrical,
        "energy_mechanical_J": mechanical,
        "ticks": run.ticks,
        "overruns": run.overruns,
        **dict(zip(TIMING_FIELDS, map(_ms, compute))),
        "planning_time_s": run.planning_time_s,
        "evaluations": run.evaluations,
    }


def run_one(job: Job) -> dict:
    """The row of one job (:data:`deplan.bench.jobs.Job`; its duration override is refused
    before any job runs: :func:`check_overrides`)."""
    name = job.planner
    path, scenario = job_scenario(job)
    return online_row(path, name, scenario, contender(name).load()(scenario, path.parent))
