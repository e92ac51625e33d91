"""Energy against motion duration (``deplan pareto``): deplan's plan, the straight joint
motion and the paper's loop, each at the same durations.

With copper losses (the electrical energy, :mod:`deplan.robot.drive`) holding still
costs, so energy against duration is U-shaped: a fast motion pays for its torques, a slow
one for holding the arm up.  For each duration ``T`` on a grid from the fastest feasible
duration ``T_min`` to ``stretch * T_min`` (at least 8 points):

* **deplan** -- the scenario planned with ``[planner] duration = T`` (its own method,
  every option as given): a motion that lasts exactly ``T``, checked like every plan;
* **straight** -- the straight joint motion (the rest-to-rest cubic, the same time law)
  from the start to the goal configuration deplan's free-duration plan ends at; it
  ignores the obstacles (an energy reference, not a plan);
* **paper loop** -- the paper's greedy loop planned once (``method = "greedy"``) and its
  waypoints retimed uniformly to ``T`` (energy only: the retimed motion is not checked
  against the moving obstacles); only where ``T`` keeps it within the limits.

``T_min`` is the shortest duration at which the straight motion keeps within the robot's
velocity, acceleration and effort limits (:func:`deplan.motion.retime.fastest_duration`),
the fastest any motion to that configuration can be along the straight route.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan.bench.pareto_reasons import why_no_plan
from deplan.config.scenario import Scenario
from deplan.errors import OptionError
from deplan.motion.energy import energy_model
from deplan.motion.retime import energy_at, fastest_duration, straight_motion
from deplan.planning import plan

log = logging.getLogger(__name__)

MOTIONS = ("deplan", "straight", "paper loop")
MIN_POINTS = 8


@dataclass(frozen=True)
class ParetoPoint:
    """One motion at one duration: energies (J; None where there is no such motion:
    deplan's plan not reached, a retimed motion beyond the limits), its status, and where
    there is none, why (one line, :mod:`deplan.bench.pareto_reasons`: the obstacle met and
    when, or the limit broken)."""

    motion: str
    duration_s: float
    energy_J: float | None
    electrical_J: float | None
    mechanical_J: float | None
    status: str
    reason: str = ""


@dataclass(frozen=True)
class ParetoCurve:
    """The points of every motion, the energy model (``electrical`` or ``mechanical``),
    the fastest duration ``T_min`` (s) and deplan's free-duration plan's duration (s)."""

    scenario: str
    robot: str
    energy_model: str
    fastest_s: float
    free_duration_s: float
    free_energy_J: float
    points: tuple[ParetoPoint, ...]

    def of(self, motion: str) -> list[ParetoPoint]:
        return [p for p in self.points if p.motion == motion]

    def optimum(self, motion: str) -> ParetoPoint | None:
        """The motion's cheapest point (its energy-optimal duration on the grid)."""
        found = [p for p in self.of(motion) if p.energy_J is not None]
        return min(found, key=lambda p: p.energy_J) if found else None

    def rows(self) -> list[dict]:
        return [dataclasses.asdict(p) for p in self.points]


def check_grid(points: int, stretch: float) -> None:
    """Refuse a grid of fewer than :data:`MIN_POINTS` durations, or one that does not
    reach beyond the fastest (``stretch > 1``): OptionError naming the value."""
    if points < MIN_POINTS:
        raise OptionError("points", points, f"at least {MIN_POINTS}")
    if not stretch > 1:
        raise OptionError("stretch", stretch, "more than 1 (times the fastest duration)")


def durations(fastest: float, points: int = 10, stretch: float = 4.0) -> np.ndarray:
    """``points`` durations from ``fastest`` to ``stretch * fastest`` (s), evenly spaced."""
    check_grid(points, stretch)
    if not (math.isfinite(fastest) and fastest > 0):
        raise ValueError(f"fastest = {fastest} s: expected a finite duration > 0")
    return fastest * np.linspace(1.0, stretch, points)


def pareto(
    scenario: Scenario,
    points: int = 10,
    stretch: float = 4.0,
    progress: Callable[[str], None] | None = None,
) -> ParetoCurve:
    """The three motions' energy at each duration (module docstring)."""
    check_grid(points, stretch)  # before any planning
    robot, choice = scenario.robot, scenario.options.cost.energy
    model = energy_model(choice, robot.drive)
    say = progress or (lambda text: None)
    say("planning the free-duration motion")
    free = plan(scenario)
    if not free.reached:
        raise RuntimeError(f"the scenario's own plan did not reach the goal: {free.message}")
    end = free.q[-1]
    line = straight_motion(scenario.start, end)
    fastest = fastest_duration(robot, line)
    say("planning the paper's loop")
    greedy = plan(scenario.with_options(method="greedy"))
    out: list[ParetoPoint] = []
    for k, T in enumerate(durations(fastest, points, stretch)):
        say(f"duration {k + 1}/{points}: {T:.2f} s")
        at_T = scenario.with_options(duration=float(T), max_duration=None)
        out.append(_plan_point(plan(at_T), float(T), model, at_T))
        out.append(_retimed_point("straight", robot, line, float(T), choice))
        if greedy.reached:
            out.append(_retimed_point("paper loop", robot, greedy.q, float(T), choice))
        else:
            out.append(
                ParetoPoint("paper loop", float(T), None, None, None, greedy.status, greedy.message)
            )
    return ParetoCurve(
        scenario=scenario.name,
        robot=robot.name,
        energy_model=model,
        fastest_s=float(fastest),
        free_duration_s=float(free.t[-1]),
        free_energy_J=float(free.metrics.planned_energy),
        points=tuple(out),
    )


def _plan_point(result, T: float, model: str, scenario: Scenario) -> ParetoPoint:
    if not result.reached or result.metrics is None:
        why = why_no_plan(result, scenario)
        return ParetoPoint("deplan", T, None, None, None, result.status, why)
    m = result.metrics
    electrical = None if m.electrical is None else m.electrical.energy
    return ParetoPoint("deplan", T, m.planned_energy, electrical, m.energy.energy, "reached")


def _retimed_point(name: str, robot, Q: np.ndarray, T: float, choice: str) -> ParetoPoint:
    timed = energy_at(robot, Q, T, choice)
    if not timed.within_limits:
        return ParetoPoint(
            name, T, None, None, None, "beyond the limits", "retimed, it breaks a limit"
        )
    return ParetoPoint(name, T, timed.energy_J, timed.electrical_J, timed.mechanical_J, "ok")


def markdown(curve: ParetoCurve) -> str:
    """The curve as a markdown table: one row per duration, one energy column per motion,
    the energy-optimal duration of each motion marked with a star."""
    best = {m: curve.optimum(m) for m in MOTIONS}
    grid = sorted({p.duration_s for p in curve.points})
    lines = [
        f"energy ({curve.energy_model}, J) against duration, {curve.robot}, scenario "
        f"{curve.scenario}; fastest duration {curve.fastest_s:.2f} s; deplan's own plan "
        f"{curve.free_energy_J:.1f} J over {curve.free_duration_s:.2f} s",
        "",
        "| duration (s) | " + " | ".join(MOTIONS) + " |",
        "|---:|" + "---:|" * len(MOTIONS),
    ]
    for T in grid:
        cells = []
        for m in MOTIONS:
            point = next(p for p in curve.of(m) if p.duration_s == T)
            star = " *" if best[m] is point else ""
            cells.append("–" if point.energy_J is None else f"{point.energy_J:.1f}{star}")
        lines.append(f"| {T:.2f} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("`*` the motion's energy-optimal duration on the grid; `–` no such motion")
    missing = missing_plans(curve)
    if missing:
        lines += ["", "no deplan plan at:", ""]
        lines += [f"- {p.duration_s:.2f} s: {p.reason or p.status}" for p in missing]
    return "\n".join(lines) + "\n"


def missing_plans(curve: ParetoCurve) -> list[ParetoPoint]:
    """deplan's points without a plan, shortest duration first (each with its reason)."""
    return sorted((p for p in curve.of("deplan") if p.energy_J is None), key=lambda p: p.duration_s)
