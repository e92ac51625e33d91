"""The whole-path search decodes a population at once: tied to the one-motion reference
(ClampedSpline, mechanical_energy, solve_ik), and it converges past its seeds."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

import deplan
from conftest import EXAMPLES
from deplan.collision.clearance import min_clearance_along
from deplan.kernel import Kernel
from deplan.motion.batch import energies, sample_knot_splines
from deplan.motion.energy import ClampedSpline, mechanical_energy, motion_energy
from deplan.optimize.compass import refine
from deplan.planning.ik import PoseKinematics, solve_ik, solve_ik_batch
from deplan.planning.path_decode import PEAK_MARGIN, PEAK_TO_MEAN, decode_batch
from deplan.planning.scenario_backend import scenario_backend
from deplan.planning.whole_path import PathProblem


def test_batched_energy_matches_the_one_motion_energy(arm):
    rng = np.random.default_rng(0)
    motions = [rng.uniform(arm.lower, arm.upper, (n, arm.nq)) for n in (2, 5, 1, 17)]
    offsets = np.cumsum([0] + [len(m) for m in motions])
    kernel = Kernel.for_robot(arm)
    found = energies(kernel.rnea, np.vstack(motions), offsets, 0.1, 8)
    for motion, energy in zip(motions, found):
        expected = mechanical_energy(arm.model, np.arange(len(motion)) * 0.1, motion, 8).energy
        assert energy == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_batched_knot_splines_match_the_clamped_spline():
    rng = np.random.default_rng(1)
    knots = rng.uniform(-1, 1, (3, 5, 3))
    durations, counts = np.array([1.0, 2.3, 0.7]), np.array([10, 23, 7])
    q = sample_knot_splines(knots, durations, 0.1, counts)
    row = 0
    for c in range(3):
        spline = ClampedSpline(np.linspace(0, durations[c], 5), knots[c])
        expected = spline(np.arange(counts[c] + 1) * 0.1)[0]
        np.testing.assert_allclose(q[row : row + counts[c] + 1], expected, atol=1e-12, rtol=0)
        row += counts[c] + 1


@pytest.mark.parametrize("name", ["arm3dof", "ur5"])
def test_batched_ik_follows_the_one_start_ik(name, arm, known_arms):
    robot = arm if name == "arm3dof" else known_arms(name)
    kernel = Kernel.for_robot(robot)
    rng = np.random.default_rng(2)
    starts = rng.uniform(robot.lower, robot.upper, (12, robot.nq))
    goal = kernel.ee_position(rng.uniform(robot.lower, robot.upper, (1, robot.nq)))[0]
    kinematics = PoseKinematics(kernel, robot)
    Q, errors = solve_ik_batch(kinematics, goal, starts, robot.lower, robot.upper, 30, 1e-4)
    for q0, q, error in zip(starts, Q, errors):
        q_ref, error_ref = solve_ik(robot, goal, q0, iterations=30, tolerance=1e-4)
        np.testing.assert_allclose(q, q_ref, atol=1e-8)
        assert error == pytest.approx(error_ref, abs=1e-9)


def _reference_decode(problem, x):
    """The one-candidate decode the batch replaced (module docstring of the search)."""
    robot, opts = problem.robot, problem.options
    knots = x[:-1].reshape(opts.via_points + 1, robot.nq)
    end, ik_error = solve_ik(
        robot, problem.goal, knots[-1], iterations=30, tolerance=problem.tolerance * 0.1
    )
    points = np.vstack([problem.q0, knots[:-1], end])
    hops = np.abs(np.diff(points, axis=0)) / robot.velocity_limit
    reference = PEAK_TO_MEAN * float(hops.max(axis=1).sum())
    travel = np.abs(np.diff(points, axis=0)).sum(axis=0)
    reference = max(reference, float(np.sqrt(6.0 * travel / robot.acceleration_limit).max()))
    cap = problem.duration_cap(end)
    wanted = reference + x[-1] * max(cap - reference, 0.0)
    steps = min(problem.max_steps, max(1, math.ceil(wanted / problem.dt - 1e-9)))
    spline = ClampedSpline(np.linspace(0.0, steps * problem.dt, len(points)), points)
    q = np.clip(spline(np.arange(steps + 1) * problem.dt)[0], robot.lower, robot.upper)
    q[0], q[-1] = problem.q0, np.clip(end, robot.lower, robot.upper)
    violation = max(0.0, ik_error - problem.tolerance) / problem.length
    violation += max(0.0, reference - cap) / cap
    too_fast = np.abs(np.diff(q, axis=0)) / (robot.velocity_limit * problem.dt) - 1.0
    violation += float(np.clip(too_fast, 0.0, None).sum())
    clearance = min_clearance_along(
        problem.backend, q, problem.t0, problem.dt, problem.obstacles, opts.samples_per_step
    )
    violation += max(0.0, problem.margin - clearance) / problem.length
    if violation > 0:
        return q, math.inf, violation
    t = np.arange(len(q)) * problem.dt
    energy = motion_energy(robot.model, t, q, problem.power, 8).energy
    # the executed motion (the spline through the waypoints) within every limit
    grid = np.linspace(t[0], t[-1], (len(t) - 1) * 8 + 1)
    pos, vel, acc = ClampedSpline(t, q)(grid)
    data = robot.model.createData()
    tau = np.array([pin.rnea(robot.model, data, *x) for x in zip(pos, vel, acc)])
    margin = 1.0 - PEAK_MARGIN  # the search keeps this far below each limit
    limits = (robot.velocity_limit, robot.acceleration_limit, robot.effort_limit)
    limits = tuple(limit * margin for limit in limits)
    excess = sum(
        max(0.0, float((np.abs(v) / lim).max()) - 1.0) for v, lim in zip((vel, acc, tau), limits)
    )
    if excess > 0:
        return q, math.inf, excess
    return q, energy, 0.0


@pytest.mark.parametrize("example", ["paper.toml", "ur5.toml"])
def test_decode_batch_matches_the_one_candidate_decode(example):
    scenario = deplan.load_scenario(EXAMPLES / example)
    backend = scenario_backend(scenario)  # the world's obstacles: the UR5's floor included
    problem = PathProblem.for_scenario(scenario, backend, scenario.start, 0)
    rng = np.random.default_rng(3)
    seeds = np.array(problem.seeds(rng, None))
    random = problem.lower + rng.random((20, len(problem.lower))) * (problem.upper - problem.lower)
    X = np.vstack([seeds, random])
    batch = decode_batch(problem, X, 8)
    assert np.any(batch.violation == 0.0) or example != "paper.toml"
    for n, x in enumerate(X):
        q, energy, violation = _reference_decode(problem, x)
        np.testing.assert_allclose(batch.motion(n), q, atol=1e-9)
        assert batch.violation[n] == pytest.approx(violation, abs=1e-9)
        assert batch.energy[n] == pytest.approx(energy, rel=1e-9)


def test_compass_search_refines_a_quadratic():
    def bowl(X):
        return ((X - 0.3) ** 2).sum(axis=1)

    result = refine(bowl, np.array([0.9, -0.8]), 1.94, -np.ones(2), np.ones(2), min_step=1e-6)
    np.testing.assert_allclose(result.x, [0.3, 0.3], atol=1e-5)
    assert np.all(np.diff(result.history) <= 0)


@pytest.mark.slow
def test_the_paper_search_improves_on_its_best_seed():
    """The search's history is no longer flat on the paper's scenario (without acceleration
    limits, as the paper has it; with them the seed is already within 0.2 %): the compass
    polish of DE's best finds a cheaper valid motion than every seed."""
    from conftest import PAPER_URDF

    plan = deplan.plan(deplan.load_scenario(PAPER_URDF))
    assert plan.reached and plan.method == "path"
    history = plan.search_history
    assert np.isfinite(history[0])
    assert history[-1] < 0.99 * history[0]
    assert np.all(np.diff(history[np.isfinite(history)]) <= 1e-12)


def test_plans_report_the_best_seed_and_the_final_search_energy(paper_scenario):
    from deplan.io.plan_file import plan_to_dict

    plan = deplan.plan(paper_scenario)
    doc = plan_to_dict(plan)
    assert doc["search_seed_energy_J"] == plan.search_history[0]
    assert doc["search_energy_J"] == plan.search_history[-1]
    assert doc["search_energy_J"] < doc["search_seed_energy_J"]


def test_the_straight_rival_replaces_a_dearer_motion_of_the_same_length():
    scenario = deplan.load_scenario(EXAMPLES / "paper.toml")
    scenario = dataclasses.replace(scenario, obstacles=())
    problem = PathProblem.for_scenario(scenario, scenario_backend(scenario), scenario.start, 0)
    rng = np.random.default_rng(1)
    end = problem.goal_branches(rng)[0]
    detour = problem.q0 + np.array([0.9, -0.4, 0.5])  # a way round for nothing
    best = problem.decode(problem.encode(problem.line_knots(end, detour), 0.3), 40)
    assert best.feasible
    rival = problem.straight_rival(best)
    assert rival is not None and rival.energy < best.energy
    assert len(rival.q) == len(best.q)
    np.testing.assert_allclose(rival.q[-1], best.q[-1], atol=1e-6)
    assert problem.straight_rival(rival) is None  # the straight motion has no straighter rival


@pytest.mark.parametrize("example", ["paper.toml", "static.toml"])
def test_rows_that_cannot_beat_their_target_skip_the_sweep_and_still_lose(example):
    """DE passes each trial's target cost (``beat``): a row whose energy already exceeds a
    feasible target, or that is infeasible against one, is not swept for clearance and gets
    a cost above its target, and so is one already more in violation than an infeasible
    target; every other row gets its exact cost."""
    scenario = deplan.load_scenario(EXAMPLES / example)
    problem = PathProblem.for_scenario(scenario, scenario_backend(scenario), scenario.start, 0)
    rng = np.random.default_rng(4)
    seeds = np.array(problem.seeds(rng, None))
    random = problem.lower + rng.random((20, len(problem.lower))) * (problem.upper - problem.lower)
    X = np.vstack([seeds, random])
    exact = problem(X)
    feasible = exact[exact < 1e9]
    assert len(feasible)
    # targets: feasible ones just above, at and below each row's energy, and infeasible ones
    choices = [feasible.min(), np.median(feasible), feasible.max(), 2e9]
    beat = np.array([choices[n % len(choices)] for n in range(len(X))])
    beat[: len(feasible)] = feasible[: len(X)]  # ties: a row equal to its target must win
    lazy = problem(X, beat=beat)
    assert problem.skipped_checks > 0
    wins = exact <= beat
    np.testing.assert_allclose(lazy[wins], exact[wins], rtol=1e-12)
    assert np.all(lazy[~wins] > beat[~wins])
    assert np.array_equal(lazy <= beat, wins)
    batch = decode_batch(problem, X, 8, beat)
    assert not np.any(batch.unchecked & wins)  # only losers skip the sweep
