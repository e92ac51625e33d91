"""``deplan pareto`` says why a duration has no deplan plan: the obstacle met and when, or
the limit, in the table, the files and on the figure (bench/pareto_reasons.py)."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np

import deplan
from deplan.bench.pareto import ParetoCurve, ParetoPoint, markdown, missing_plans
from deplan.bench.pareto_reasons import why_no_plan
from deplan.planning.run import scenario_backend
from deplan.plots.pareto import pareto_figure

SCENARIO = {
    "robot": {"name": "arm3dof"},
    "start": {"q_deg": [-60.0, 30.0, 60.0]},
    "goal": {"position": [0.55, 0.35, 0.95]},
    "obstacle": [
        {"center": [-0.3, 0.6, 1.6], "radius": 0.05},
        {"center": [0.0, 0.0, 0.0], "velocity": [0.0, 0.0, 0.1], "radius": 0.08},
    ],
}


def _ee_at_start(scenario):
    return scenario_backend(scenario).ee_position(scenario.start[None])[0]


def test_a_collision_is_explained_by_the_obstacle_met_and_when():
    scenario = deplan.Scenario.from_dict(SCENARIO)
    # obstacle 2 moves up at 0.1 m/s: put it on the end effector at t = 0.5 s
    ee = _ee_at_start(scenario)
    moved = dataclasses.replace(scenario.obstacles[1], center=ee - [0.0, 0.0, 0.05])
    scenario = dataclasses.replace(scenario, obstacles=(scenario.obstacles[0], moved))
    result = SimpleNamespace(
        status="collision",
        message="the path collides: clearance -0.0800 m at t = 0.500 s",
        motion_check=None,
        path_check=SimpleNamespace(time_of_min=0.5),
        trajectory=None,
        q=np.vstack([scenario.start] * 11),
        dt=0.1,
    )
    reason = why_no_plan(result, scenario)
    assert reason.startswith("collision with obstacle 2 (sphere) at t = 0.50 s"), reason
    # a limit: the plan's own reason, without its lead-in
    limit = SimpleNamespace(
        status="not_reached",
        message="the executed motion cannot keep within the limits: lasting duration = 1 s it "
        "breaks a limit: within its limits it lasts at least 1.300 s",
    )
    assert why_no_plan(limit, scenario).startswith("lasting duration = 1 s it breaks a limit")


def _curve() -> ParetoCurve:
    points = []
    for T in (1.0, 2.0):
        why = "collision with obstacle 1 (sphere) at t = 0.42 s, clearance -0.0100 m"
        deplan_point = (
            ParetoPoint("deplan", T, None, None, None, "collision", why)
            if T == 1.0
            else ParetoPoint("deplan", T, 5.0, 5.0, 3.0, "reached")
        )
        points += [
            deplan_point,
            ParetoPoint("straight", T, 4.0 + T, 4.0 + T, 2.0, "ok"),
            ParetoPoint("paper loop", T, 6.0 + T, 6.0 + T, 2.0, "ok"),
        ]
    return ParetoCurve("s", "arm3dof", "electrical", 1.0, 1.5, 5.0, tuple(points))


def test_the_table_and_the_figure_say_why_a_duration_has_no_plan():
    curve = _curve()
    assert [p.duration_s for p in missing_plans(curve)] == [1.0]
    table = markdown(curve)
    assert "no deplan plan at:" in table
    assert "- 1.00 s: collision with obstacle 1 (sphere) at t = 0.42 s" in table
    assert curve.rows()[0]["reason"].startswith("collision with obstacle 1")
    fig = pareto_figure(curve)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any("1: 1.00 s, collision with obstacle 1 (sphere)" in t for t in texts), texts
