"""A fixed ``[planner] duration`` near the fastest move the limits allow: planned at exactly
that duration when a motion within the limits exists, refused with the right bound when
none does (the synchronised trapezoid time, :func:`deplan.motion.profile.trapezoid_time`)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import deplan
from deplan.motion.profile import synchronised_knots, trapezoid_time
from deplan.motion.trajectory import rounded_up

#: name -> (start, joint goal (deg), extra [planner] settings at 1.05x the trapezoid)
MOVES = {
    "ur5": ([0.0, -90.0, 90.0, -90.0, -90.0, 0.0], [101.25, -90.0, 90.0, -90.0, -90.0, 0.0], {}),
    "panda": (
        [0.0, -45.0, 0.0, -135.0, 0.0, 90.0, 45.0],
        [20.0, -30.0, 10.0, -120.0, 10.0, 100.0, 60.0],
        {},
    ),
    "arm3dof": ([-60.0, 30.0, 60.0], [-20.0, 50.0, 40.0], {}),
}
QUICK = {"population": 20, "generations": 20, "restarts": 0}


def _scenario(name: str, factor: float, extra: dict | None = None) -> tuple[deplan.Scenario, float]:
    start, goal, settings = MOVES[name]
    robot = deplan.Scenario.from_dict(
        {"robot": {"name": name}, "start": {"q_deg": start}, "goal": {"q_deg": goal}}
    ).robot
    fastest = trapezoid_time(
        np.radians(start), np.radians(goal), robot.velocity_limit, robot.acceleration_limit
    )
    planner = {"duration": float(f"{factor * fastest:.6g}"), "seed": 3}
    planner.update(settings if extra is None else extra)
    planner["path"] = {**QUICK, **planner.get("path", {})}
    data = {"robot": {"name": name}, "start": {"q_deg": start}, "goal": {"q_deg": goal}}
    return deplan.Scenario.from_dict({**data, "planner": planner}), fastest


@pytest.mark.parametrize("factor", [1.3, 1.05])
@pytest.mark.parametrize("name", sorted(MOVES))
def test_a_feasible_duration_is_planned_exactly(name, factor):
    scenario, _ = _scenario(name, factor, None if factor < 1.2 else {})
    plan = deplan.plan(scenario)
    duration = scenario.options.duration
    assert plan.reached, plan.message
    assert plan.trajectory.duration == pytest.approx(duration, abs=1e-12)
    robot = scenario.robot
    limits = (robot.velocity_limit, robot.acceleration_limit, robot.effort_limit)
    assert max(plan.trajectory.peak_fractions(*limits).values()) <= 1.0 + 1e-12


def test_the_rounded_duration_of_steps_is_not_refused():
    """1.95 s in 20 steps of 0.0975 s: ``1.95 / (20 * 0.0975)`` is 1 - 1.1e-16, which
    refused the motion ('lasting 1.95 s it breaks a limit: ... at least 1.950 s')."""
    scenario, fastest = _scenario("ur5", 1.3, {})
    assert scenario.options.duration == 1.95 and fastest == pytest.approx(1.5)
    timed = scenario.options.timed()
    assert 1.95 / (timed.max_steps * timed.dt) < 1.0  # the rounding itself
    plan = deplan.plan(scenario)
    assert plan.reached, plan.message
    assert plan.time_scale == pytest.approx(1.0, abs=1e-12)
    assert plan.trajectory.duration == pytest.approx(1.95, abs=1e-12)


@pytest.mark.parametrize("name", sorted(MOVES))
def test_a_duration_below_the_trapezoid_is_refused_with_its_bound(name):
    scenario, fastest = _scenario(name, 0.97)
    plan = deplan.plan(scenario)
    assert plan.status == "goal_unreachable"
    bound = rounded_up(fastest, scenario.options.duration)
    assert f"no motion takes less than {bound} s" in plan.message
    assert float(bound) >= fastest > scenario.options.duration


def test_rounded_up_never_quotes_the_refused_duration():
    assert rounded_up(1.9504, 1.95) == "1.951"
    assert rounded_up(1.9500001, 1.95) == "1.951"
    assert rounded_up(1.95100004, 1.951) == "1.952"
    assert float(rounded_up(2.0 + 1e-10, 2.0)) > 2.0


def test_the_synchronised_knots_keep_within_the_limits_where_the_cubic_cannot():
    d, v, a = math.radians(101.25), np.array([3.15]), np.array([math.pi])
    fastest = trapezoid_time([0.0], [d], v, a)
    assert fastest == pytest.approx(2 * math.sqrt(d / math.pi))
    duration = 1.05 * fastest
    assert 6 * d / duration**2 > a[0]  # the rest-to-rest cubic is too abrupt
    arm = SimpleNamespace(velocity_limit=v, acceleration_limit=a)
    knots = synchronised_knots(np.zeros(1), np.array([d]), 3, 16, duration / 16, arm)
    # the best 3-via law: flat acceleration over the first quarter (3/22 of the way there)
    assert knots[:, 0] / d == pytest.approx([3 / 22, 0.5, 19 / 22, 1.0], abs=1e-3)
