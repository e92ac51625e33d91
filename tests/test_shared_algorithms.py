"""The algorithms deplan keeps one copy of: the energy integral, the paper's step cost and
penalty, the finite-or-None number, the OMPL RRT-Connect set-up."""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest

import deplan
from conftest import EXAMPLES
from deplan.backends import make_backend
from deplan.config.method_options import CostOptions
from deplan.motion.energy import mechanical_power, sampled_energy, trapezoid, trapezoids
from deplan.numbers import finite_or_none
from deplan.planning.cost import paper_step_cost, violation_penalty


def test_constant_power_over_a_time_integrates_to_power_times_time():
    t = np.sort(np.random.default_rng(3).uniform(0.0, 2.5, 17))
    assert trapezoid(np.full(17, 40.0), t) == pytest.approx(40.0 * (t[-1] - t[0]), rel=1e-14)
    assert trapezoid(np.array([5.0]), np.array([1.0])) == 0.0


def test_a_linear_power_is_integrated_exactly_and_piecewise():
    t = np.array([0.0, 0.5, 1.25, 2.0])
    watts = 3.0 + 4.0 * t  # integral 3 T + 2 T^2 = 14 over [0, 2]
    assert trapezoid(watts, t) == pytest.approx(14.0, rel=1e-15)
    np.testing.assert_allclose(trapezoids(watts, t), [2.0, 4.875, 7.125], rtol=1e-15)


def test_sampled_energy_is_the_integral_of_the_power_of_its_samples():
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 11)
    qd, qdd, tau = rng.normal(size=(3, 11, 3))
    report = sampled_energy(t, qd, qdd, tau, mechanical_power)
    assert report.energy == trapezoid(np.abs(tau * qd).sum(axis=1), t)
    np.testing.assert_array_equal(report.peak_torque, np.abs(tau).max(axis=0))


def test_violation_penalty_by_hand():
    excess = np.array([-0.1, 0.0, 0.05, 0.5])
    # n_f (1 + excess / L) with n_f = 10, L = 0.25: 10 (1 + 0.2) = 12, 10 (1 + 2) = 30
    np.testing.assert_allclose(violation_penalty(excess, 10.0, 0.25), [0, 0, 12.0, 30.0])


def test_paper_step_cost_by_hand():
    options = CostOptions(w_potential=2.0, w_kinetic=0.5, w_distance=3.0)
    # 2 * 4 / 8 + 0.5 * 2 / 8 + 3 * 0.1 / 0.5 = 1 + 0.125 + 0.6
    cost = paper_step_cost(options, 8.0, 0.5, np.array([4.0]), np.array([2.0]), np.array([0.1]))
    assert cost[0] == pytest.approx(1.725, rel=1e-15)


@pytest.mark.parametrize(
    "value, expected",
    [(None, None), (math.nan, None), (math.inf, None), (-math.inf, None), (2, 2.0),
     (np.float64(0.25), 0.25)],
)
def test_finite_or_none(value, expected):
    out = finite_or_none(value)
    assert out == expected and (out is None or type(out) is float)


@pytest.mark.skipif(importlib.util.find_spec("ompl") is None, reason="needs OMPL")
def test_ompl_helper_finds_a_valid_path_among_static_obstacles():
    from deplan.planning import ompl_rrt
    from deplan.planning.ik import ik_solutions

    scenario = deplan.load_scenario(EXAMPLES / "static.toml")
    robot, obstacles = scenario.robot, scenario.world_obstacles
    backend = make_backend("analytic", robot, obstacles)
    margin = scenario.options.cost.safety_margin
    valid = ompl_rrt.clearance_check(backend, obstacles.at(0.0), 0.0, margin)
    goal = ik_solutions(robot, scenario.goal, scenario.start, np.random.default_rng(0))[0]
    assert valid(scenario.start) and valid(goal)
    blocked = np.array([0.0, 0.0, 0.0])
    assert not ompl_rrt.clearance_check(backend, obstacles.at(0.0), 10.0, margin)(blocked)
    ompl_rrt.seed(7)
    space = ompl_rrt.JointSpace(robot.lower, robot.upper)
    path = space.search(scenario.start, goal, valid, 5.0)
    assert path is not None and space.checks > 0
    np.testing.assert_allclose(path[0], scenario.start, atol=1e-12)
    np.testing.assert_allclose(path[-1], goal, atol=1e-12)
    assert np.all(path >= robot.lower - 1e-12) and np.all(path <= robot.upper + 1e-12)
    for a, b in zip(path[:-1], path[1:]):  # every segment, finely sampled, stays valid
        for s in np.linspace(0.0, 1.0, 50):
            assert valid(a + s * (b - a))
