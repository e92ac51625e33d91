"""The feasibility engine (:mod:`deplan.planning.feasible`): its compiled courses and edge
checks tied to the reference ones, and scenarios a DE search alone could not solve -- a
wall, a shelf, a window (a narrow gap), a moving gate -- each solved, checked by the
independent validator; determinism per seed; the path method valid from the engine's
first motion on; a short time limit."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import deplan
from deplan import Scenario
from deplan.planning.feasible.checker import Checker
from deplan.planning.feasible.course import Course, centers_at
from deplan.planning.feasible.limits import EdgeLimits
from deplan.planning.feasible.timing import positions, waypoints
from deplan.planning.scenario_backend import scenario_backend
from deplan.world.motion import Keyframes
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
UR5 = {"name": "ur5"}
UR5_START = {"q_deg": [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]}


def ur5(goal: dict, obstacles: list[dict], **planner) -> Scenario:
    return Scenario.from_dict(
        {
            "robot": UR5,
            "start": UR5_START,
            "goal": goal,
            "obstacle": obstacles,
            "planner": {"method": "feasible", **planner},
        }
    )


def box(center, size, **more) -> dict:
    return {"shape": "box", "center": center, "size": size, **more}


#: a thin wall between the start and the goal
WALL = ur5({"position": [-0.35, 0.45, 0.35]}, [box([0.0, 0.45, 0.35], [0.04, 0.30, 0.50])])
#: the goal 13 cm under a floating board
SHELF = ur5({"position": [0.45, -0.25, 0.20]}, [box([0.45, -0.25, 0.33], [0.30, 0.30, 0.02])])
#: the goal behind a wall with a 35 x 35 cm window, the only way through
WINDOW = ur5(
    {"position": [0.35, -0.55, 0.45]},
    [
        box([0.15, -0.35, 0.14], [1.5, 0.04, 0.28]),
        box([0.15, -0.35, 0.965], [1.5, 0.04, 0.67]),
        box([-0.21, -0.35, 0.455], [0.78, 0.04, 0.35]),
        box([0.715, -0.35, 0.455], [0.37, 0.04, 0.35]),
    ],
)
#: a gate on the straight route that stays 1.5 s, then rises out of the way
GATE = ur5(
    {"position": [-0.35, 0.45, 0.35]},
    [
        box(
            [0.0, 0.45, 0.35],
            [0.6, 0.08, 0.6],
            keyframes={
                "t": [0.0, 1.5, 2.5],
                "center": [[0.0, 0.45, 0.35], [0.0, 0.45, 0.35], [0.0, 0.45, 1.6]],
            },
        )
    ],
)


def test_compiled_centres_follow_the_obstacles_courses():
    obstacles = ObstacleSet.of(
        [
            Obstacle(
                center=np.array([0.1, 0.2, 0.3]), radius=0.1, velocity=np.array([0.3, -0.1, 0.0])
            ),
            Obstacle(
                center=np.array([0.0, 0.0, 0.5]),
                radius=0.05,
                keyframes=Keyframes(
                    np.array([0.0, 1.0, 2.5]),
                    np.array([[0, 0, 0.5], [0.2, 0, 0.5], [0.2, 0.3, 0.9]]),
                ),
            ),
        ]
    )
    course = Course.of(obstacles)
    times = np.array([0.0, 0.3, 0.5, 0.75, 1.0, 1.7, 2.5, 4.0])
    expected = obstacles.at(times)
    out = np.empty((2, 3))
    for t, want in zip(times, expected):
        centers_at(float(t), out, *course.args)
        np.testing.assert_allclose(out, want, atol=1e-15)
    assert course.moving and course.speed == pytest.approx(obstacles.max_speed)


def _checker(scenario: Scenario, margin: float = 0.05) -> tuple[Checker, object]:
    backend = scenario_backend(scenario, "kernel")
    return Checker(backend, scenario.world_obstacles, margin), backend


def test_a_free_edge_keeps_half_the_margin_all_along_and_a_blocked_one_is_caught():
    checker, backend = _checker(GATE)
    rng = np.random.default_rng(3)
    robot = GATE.robot
    free = blocked = 0
    for _ in range(60):
        qa = GATE.start
        qb = np.clip(qa + rng.uniform(-1.0, 1.0, robot.nq), robot.lower, robot.upper)
        ta, tb = rng.uniform(0.0, 2.0), 0.0
        tb = ta + rng.uniform(0.3, 1.5)
        dense = np.linspace(0.0, 1.0, 2001)
        sigma = dense * dense * (3 - 2 * dense)
        Q = qa + (qb - qa) * sigma[:, None]
        T = ta + (tb - ta) * dense
        truth = backend.min_clearance(Q[:, None, :], GATE.world_obstacles.at(T))[:, 0]
        if checker.edge(qa, qb, ta, tb):
            free += 1
            assert truth.min() >= checker.margin - checker.resolution / 2 - 1e-9
        else:
            blocked += 1
            assert truth.min() < checker.margin + 1e-12  # it found a sample inside the margin
    assert free and blocked


def test_edge_limits_bound_the_cubics_speed_and_acceleration():
    limits = EdgeLimits.of(WALL.robot, 0.9, 0.2)
    d = np.array([0.8, -0.3, 0.1, 0.0, 0.0, 0.05])
    tau = float(limits.shortest(d))
    Q = np.vstack([np.zeros(6), d])
    times = np.linspace(0.0, tau, 4001)
    q = positions(Q, np.array([0.0, tau]), times)
    qd = np.gradient(q, times, axis=0)
    qdd = np.gradient(qd, times, axis=0)
    assert (np.abs(qd).max(axis=0) <= limits.speed * (1 + 1e-3)).all()
    assert (np.abs(qdd[5:-5]).max(axis=0) <= limits.accel * (1 + 1e-2)).all()
    W = waypoints(Q, np.array([0.0, tau]), 0.1)
    assert np.array_equal(W[0], Q[0]) and np.array_equal(W[-1], Q[-1])


@pytest.mark.parametrize("name", ["wall", "shelf", "window", "gate"])
def test_the_engine_solves_what_blocks_the_straight_route(name):
    scenario = {"wall": WALL, "shelf": SHELF, "window": WINDOW, "gate": GATE}[name]
    plan = deplan.plan(scenario)
    assert plan.reached, plan.message
    assert plan.method == "feasible" and plan.first_valid_s is not None
    report = deplan.validate(plan)
    assert report.valid, report.problems
    if name == "gate":  # the gate is on the straight route until it rises
        straight = np.linspace(WALL.start, plan.q[-1], 50)
        backend = scenario_backend(GATE)
        blocked = backend.min_clearance(straight[:, None, :], GATE.world_obstacles.at([0.0]))
        assert blocked.min() < 0


def test_the_engine_is_deterministic_per_seed():
    a = deplan.plan(WINDOW.with_options(seed=4))
    b = deplan.plan(WINDOW.with_options(seed=4))
    c = deplan.plan(WINDOW.with_options(seed=5))
    assert a.reached and b.reached
    assert np.array_equal(a.q, b.q)
    assert not np.array_equal(a.q, c.q)


def test_the_path_method_is_valid_from_the_engines_motion_on_and_improves_it(tmp_path):
    plan = deplan.plan(WALL.with_options(method="path"))
    assert plan.reached, plan.message
    assert 0 < plan.first_valid_s <= plan.planning_time_s
    history = plan.energy_over_time
    assert history[0, 0] == pytest.approx(plan.first_valid_s)
    assert np.all(np.diff(history[:, 1]) < 0) and np.all(np.diff(history[:, 0]) > 0)
    assert history[-1, 1] == pytest.approx(plan.metrics.planned_energy)
    doc = deplan.validate(plan)
    assert doc.valid, doc.problems
    import json

    saved = json.loads(plan.to_json(tmp_path / "plan.json").read_text())
    assert saved["first_valid_s"] == pytest.approx(plan.first_valid_s)
    assert saved["energy_over_time"][-1]["energy_J"] == pytest.approx(history[-1, 1])


def test_an_enclosed_goal_is_not_reached_and_the_engine_says_why():
    cage = ur5(
        {"position": [0.45, -0.25, 0.30]},
        [box([0.45, -0.25, 0.30], [0.30, 0.30, 0.30])],
        time_limit=1.0,
    )
    plan = deplan.plan(cage)
    assert not plan.reached
    assert plan.status in ("not_reached", "goal_unreachable")
    assert "no motion exists" not in plan.message


@pytest.mark.parametrize("example", ["paper.toml", "static.toml"])
def test_a_short_time_limit_still_gives_a_valid_plan(example):
    scenario = deplan.load_scenario(EXAMPLES / example)
    deplan.plan(scenario.with_options(method="feasible"))  # compiled once, outside the limit
    plan = deplan.plan(scenario.with_options(time_limit=0.2))
    assert plan.reached, plan.message
    assert deplan.validate(plan).valid


def test_the_engine_keeps_a_fixed_duration():
    plan = deplan.plan(WALL.with_options(duration=9.0))
    assert plan.reached, plan.message
    assert plan.trajectory.t[-1] == pytest.approx(9.0, abs=1e-9)
    assert dataclasses.replace(plan).metrics.duration_s == pytest.approx(9.0, abs=1e-9)
