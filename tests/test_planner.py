"""The planner end to end: statuses, determinism, the sound collision check."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import deplan
from conftest import EXAMPLES
from deplan.backends import make_backend
from deplan.backends.sweep import grid_size
from deplan.collision.path_check import check_path
from deplan.planning.cost import CostOptions, StepCost
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle


def with_cost(scenario, **changes):
    """The scenario with cost changes, planned by the paper's greedy loop (whatever the
    default method): these tests are about the greedy cost."""
    cost = dataclasses.replace(scenario.options.cost, **changes)
    return scenario.with_options(cost=cost, method="greedy")


@pytest.mark.parametrize("method", ["path", "greedy"])
def test_paper_example_is_reached(paper_plan, paper_greedy_plan, paper_scenario, method):
    p = paper_plan if method == "path" else paper_greedy_plan
    assert p.method == method and p.status == "reached"
    assert p.goal_error <= paper_scenario.options.goal_tolerance
    assert p.path_check.collision_free and p.path_check.min_clearance > 0
    np.testing.assert_array_equal(p.q[0], paper_scenario.start)
    # every step respects the joint and velocity limits
    robot = paper_scenario.robot
    assert np.all(p.q >= robot.lower) and np.all(p.q <= robot.upper)
    assert np.all(np.abs(np.diff(p.q, axis=0)) <= robot.velocity_limit * p.dt + 1e-12)
    if method == "greedy":  # one DE solve per waypoint, the paper's Fig. 5 for each
        assert len(p.history) == p.steps and all(len(h) == 101 for h in p.history)
        assert all(np.all(np.diff(h) <= 0) for h in p.history)
        assert p.evaluations >= p.steps * 150 * 101


def test_paper_example_has_an_obstacle_crossing_the_direct_route(paper_scenario, paper_plan):
    """An obstacle sweeps over the straight start-goal end-effector segment while the arm moves."""
    start, goal = paper_plan.ee[0], paper_scenario.goal
    times = np.linspace(0.0, paper_plan.t[-1], 500)
    centres = paper_scenario.obstacle_set.at(times)  # (T, J, 3)
    u = np.clip((centres - start) @ (goal - start) / np.dot(goal - start, goal - start), 0, 1)
    nearest = start + u[..., None] * (goal - start)
    gap = np.linalg.norm(centres - nearest, axis=2) - paper_scenario.obstacle_set.radii
    crossing = np.flatnonzero((gap < 0).any(axis=0))
    assert len(crossing) >= 1
    when = times[(gap[:, crossing[0]] < 0)]
    assert 0.0 < when.min() < paper_plan.t[-1]
    # and the planner had to get round it: it came within 15 cm of the arm
    assert paper_plan.path_check.min_clearance < 0.15


def test_same_seed_same_plan_bit_for_bit(paper_scenario, paper_plan):
    again = deplan.plan(paper_scenario)
    assert again.q.tobytes() == paper_plan.q.tobytes()
    other = deplan.plan(paper_scenario.with_options(seed=99))
    assert other.q.tobytes() != paper_plan.q.tobytes()


def test_pinocchio_backend_plans_the_paper_example(paper_scenario, paper_greedy_plan):
    p = deplan.plan(paper_scenario.with_options(backend="pinocchio", method="greedy"))
    assert p.status == "reached" and p.backend == "pinocchio"
    # Same physics, same seed: the two backends make the same choices, bit for bit until
    # the loop brakes near the goal.  Its cost is flat there, so rounding-level differences
    # of the two backends' costs pick other DE members: how far apart the braking steps
    # then lie depends on the machine's BLAS kernel (5 mrad on one, 20 mrad with
    # OPENBLAS_CORETYPE=Haswell), so only their arrival is compared.
    assert p.steps == paper_greedy_plan.steps
    np.testing.assert_allclose(p.q[:30], paper_greedy_plan.q[:30], atol=1e-9)
    tolerance = paper_scenario.options.goal_tolerance
    assert p.goal_error <= tolerance and paper_greedy_plan.goal_error <= tolerance
    np.testing.assert_allclose(p.q[-1], paper_greedy_plan.q[-1], atol=0.05)


def test_static_example_is_reached():
    p = deplan.plan(deplan.load_scenario(EXAMPLES / "static.toml"))
    assert p.status == "reached" and p.path_check.collision_free
    assert p.path_check.min_clearance < 0.1, "the obstacle sits on the unobstructed route"


def test_paper_model_cannot_claim_reached_through_a_collision(paper_scenario):
    """The paper's refined model drives the arm into an obstacle here; the status says so."""
    p = deplan.plan(with_cost(paper_scenario, obstacle_model="paper"))
    assert p.status == "collision"
    assert not p.path_check.collision_free and p.path_check.min_clearance < 0


def test_paper_model_otherwise_term_pulls_towards_obstacles():
    """On the static example the 'otherwise d_i' term outweighs the goal: the arm never arrives."""
    s = deplan.load_scenario(EXAMPLES / "static.toml")
    assert deplan.plan(with_cost(s, obstacle_model="paper")).status != "reached"
    assert deplan.plan(with_cost(s, obstacle_model="paper-basic")).status == "reached"


def test_raw_si_weights_stall_the_arm(paper_scenario):
    """normalize = false: energy in J drowns the distance in m, and the arm stalls."""
    p = deplan.plan(with_cost(paper_scenario, normalize=False).with_options(max_steps=30))
    assert p.status == "not_reached"
    assert p.goal_error > 0.5


def test_max_steps_gives_not_reached(paper_scenario):
    p = deplan.plan(paper_scenario.with_options(max_steps=3))
    assert p.status == "not_reached" and p.steps == 3
    assert "after 3 steps" in p.message


def test_goal_out_of_reach(paper_scenario):
    s = dataclasses.replace(paper_scenario, goal=np.array([2.0, 0.0, 0.66]))
    p = deplan.plan(s)
    assert p.status == "goal_unreachable" and p.steps == 0
    assert "out of reach" in p.message


def test_goal_inside_reach_but_beyond_joint_limits(paper_scenario):
    """Straight below the shoulder is within 0.86 m but needs t2 beyond 110 degrees."""
    s = dataclasses.replace(paper_scenario, goal=np.array([0.0, 0.0, 0.66 - 0.8]))
    assert deplan.plan(s).status == "goal_unreachable"


def test_start_in_collision(paper_scenario):
    backend = make_backend("analytic", paper_scenario.robot, np.zeros(0))
    elbow = backend.joint_positions(paper_scenario.start[None])[0, 0, 2]
    s = dataclasses.replace(paper_scenario, obstacles=(Obstacle(elbow, 0.05),))
    p = deplan.plan(s)
    assert p.status == "start_in_collision" and p.steps == 0
    assert p.path_check.min_clearance < 0


def test_progress_callback_sees_every_waypoint(paper_scenario):
    seen = []
    p = deplan.plan(paper_scenario.with_options(max_steps=5), on_waypoint=seen.append)
    assert [w.index for w in seen] == [1, 2, 3, 4, 5]
    np.testing.assert_array_equal(seen[-1].q, p.q[-1])


# --- collisions between waypoints --------------------------------------------------------------


@pytest.fixture
def sweep(arm):
    """A horizontal arm yawing from -0.5 to +0.5 rad past a small sphere at yaw 0."""
    q0, q1 = np.array([-0.5, np.pi / 2, 0.0]), np.array([0.5, np.pi / 2, 0.0])
    obstacles = ObstacleSet.of([Obstacle(np.array([0.0, 0.6, 0.66]), 0.05)])
    return q0, q1, obstacles


@pytest.mark.parametrize("backend_name", ["analytic", "pinocchio"])
def test_path_check_finds_collision_between_waypoints(arm, sweep, backend_name):
    q0, q1, obstacles = sweep
    backend = make_backend(backend_name, arm, obstacles.radii)
    waypoints_only = backend.min_clearance(np.array([q0, q1])[:, None], obstacles.at([0.0, 1.0]))
    assert np.all(waypoints_only > 0.1), "both waypoints are clear"
    check = check_path(backend, np.array([q0, q1]), 1.0, obstacles)
    assert not check.collision_free and check.min_clearance < 0
    assert 0.4 < check.time_of_min < 0.6


def test_path_check_sees_a_moving_obstacle_cross(arm):
    """A still arm, and a sphere that flies through it between t = 0 and t = 1."""
    backend = make_backend("analytic", arm, np.array([0.05]))
    q = np.array([0.0, 0.0, 0.0])
    obstacles = ObstacleSet.of(
        [Obstacle(np.array([-1.0, 0.0, 1.0]), 0.05, np.array([2.0, 0.0, 0.0]))]
    )
    check = check_path(backend, np.array([q, q]), 1.0, obstacles)
    assert not check.collision_free
    assert check.time_of_min == pytest.approx(0.5, abs=0.01)


def test_path_check_passes_a_graze(arm):
    """Clearance that dips to 5 mm is certified collision-free at 2 mm resolution."""
    backend = make_backend("analytic", arm, np.array([0.05]))
    q0, q1 = np.array([-0.5, np.pi / 2, 0.0]), np.array([0.5, np.pi / 2, 0.0])
    # the upper arm passes at 0.06 (capsule) + 0.05 (sphere) + 0.005 from the sphere centre
    obstacles = ObstacleSet.of([Obstacle(np.array([0.0, 0.3, 0.66 + 0.115]), 0.05)])
    check = check_path(backend, np.array([q0, q1]), 1.0, obstacles, resolution=0.002)
    assert check.collision_free
    assert check.min_clearance == pytest.approx(0.005, abs=1e-3)


def test_clearance_cost_penalises_what_paper_models_miss(arm, sweep):
    q0, q1, obstacles = sweep
    backend = make_backend("analytic", arm, obstacles.radii)
    goal = np.array([0.3, 0.5, 0.66])
    costs = {}
    for model in ("clearance", "paper", "paper-basic"):
        options = CostOptions(obstacle_model=model)
        grid = grid_size(arm, 1.0, obstacles.max_speed, options.safety_margin)
        cost = StepCost(backend, obstacles, goal, q0, 0.0, 1.0, options, grid)
        costs[model] = cost.terms(q1[None])
    assert costs["clearance"].obstacle[0] >= 1e4
    assert costs["clearance"].clearance[0] < 0
    assert costs["paper"].obstacle[0] < 1e4  # looks only at q1, where the arm is clear
    assert costs["paper-basic"].obstacle[0] == 0.0
