"""The closed loop (``deplan simulate``): sensor, predictor, executed motion, overruns,
the brake, the record and its validation.  Runs use the deterministic evaluations clock."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from viewer_helpers import animation_of, decoded_commands

import deplan
from conftest import EXAMPLES
from deplan.cli import main
from deplan.config.scenario import load_scenario
from deplan.errors import OptionError
from deplan.online import OnlineOptions, bspline, online_options, simulate
from deplan.online.loop import Simulation
from deplan.online.sensor import Predictor, Sensor, true_velocities
from deplan.planning import plan

TURNS = EXAMPLES / "paper_turns.toml"
#: examples/paper_turns.toml's period (its [online] table)
PERIOD = 0.05
CLOCKED = OnlineOptions(clock="evaluations", replan_period=PERIOD)


@pytest.fixture(scope="module")
def turns():
    return load_scenario(TURNS)


@pytest.fixture(scope="module")
def turns_run(turns):
    return simulate(turns, CLOCKED)


def test_the_sensor_reads_the_true_motion_latency_seconds_late(turns):
    truth = turns.world_obstacles
    sensor = Sensor(truth, 0.0, 0.0, latency=0.3)
    obs = sensor.observe(2.0, np.random.default_rng(0))
    assert obs.t_obs == pytest.approx(1.7)
    np.testing.assert_allclose(obs.centers, truth.at(1.7)[0])
    # obstacle 4 runs +y from t = 1.2 s to 3.0 s: 0.81 m in 1.8 s
    np.testing.assert_allclose(obs.velocities[3], [0.0, 0.81 / 1.8, 0.0])
    assert sensor.observe(0.1, np.random.default_rng(0)).t_obs == 0.0  # no reading before 0
    np.testing.assert_allclose(true_velocities(truth, 40.0), 0.0)  # all at their last keys


def test_sensor_noise_has_the_asked_spread_and_follows_the_seed(turns):
    sensor = Sensor(turns.world_obstacles, 0.02, 0.1, 0.0)
    rng = np.random.default_rng(5)
    reads = [sensor.observe(1.0, rng) for _ in range(400)]
    error = np.array([r.centers for r in reads]) - turns.world_obstacles.at(1.0)[0]
    assert np.std(error) == pytest.approx(0.02, rel=0.1)
    speed = np.array([r.velocities for r in reads]) - true_velocities(turns.world_obstacles, 1.0)
    assert np.std(speed) == pytest.approx(0.1, rel=0.1)
    again = Sensor(turns.world_obstacles, 0.02, 0.1, 0.0).observe(1.0, np.random.default_rng(5))
    np.testing.assert_array_equal(again.centers, reads[0].centers)


def test_constant_velocity_and_static_predictors(turns):
    truth = turns.world_obstacles
    obs = Sensor(truth, 0.0, 0.0, 0.2).observe(1.0, np.random.default_rng(0))
    moving, still = Predictor(truth, "constant-velocity"), Predictor(truth, "static")
    moving.update(obs)
    still.update(obs)
    expected = obs.centers + (1.5 - 0.8) * obs.velocities
    np.testing.assert_allclose(moving.at(1.5)[0], expected)
    np.testing.assert_allclose(still.at([1.5, 9.0]), np.stack([obs.centers] * 2))


def test_the_brake_stops_along_the_last_step_within_the_acceleration_box():
    change = np.array([0.01, 0.02])
    step = np.array([0.05, -0.03])
    # a motion moving at a constant step (velocity), then braking
    points = np.vstack(
        [-2 * step, -step, [0.0, 0.0], step, bspline.brake_points(step, step, change)]
    )
    steps = np.diff(points, axis=0)
    assert np.all(np.abs(np.diff(steps, axis=0)) <= change + 1e-12)  # |qdd| <= a_max
    np.testing.assert_array_equal(points[-1], points[-2])  # at rest, three equal points
    np.testing.assert_array_equal(points[-2], points[-3])
    direction = steps / np.linalg.norm(steps, axis=1, keepdims=True).clip(1e-300)
    moving = np.linalg.norm(steps, axis=1) > 0
    np.testing.assert_allclose(
        direction[moving], np.tile(step / np.linalg.norm(step), (moving.sum(), 1))
    )
    q, qd, qdd = bspline.evaluate(points, 0.1, np.linspace(0, 0.1 * len(points), 400))
    assert np.all(np.abs(qdd).max(axis=0) <= change / 0.01 * (1 + 1e-9))
    np.testing.assert_allclose(qd[-1], 0.0, atol=1e-12)


def test_the_bspline_is_continuous_in_q_qd_qdd_across_ticks():
    rng = np.random.default_rng(3)
    points = np.cumsum(rng.normal(0, 0.05, (12, 3)), axis=0)
    knots = np.arange(1, 8) * 0.1
    before = bspline.evaluate(points, 0.1, knots - 1e-9)
    after = bspline.evaluate(points, 0.1, knots + 1e-9)
    for a, b in zip(before, after):
        np.testing.assert_allclose(a, b, atol=1e-6)
    state = bspline.state_at_tick(points, 4, 0.1)
    for a, b in zip(state, bspline.evaluate(points, 0.1, [0.4])):
        np.testing.assert_allclose(a, b[0], atol=1e-9)


def test_the_online_run_reaches_the_goal_and_validates_on_the_true_motion(turns_run, tmp_path):
    s = turns_run.summary
    assert turns_run.success and s["arrived"]
    assert s["collisions_moving"] == s["collisions_at_rest"] == 0
    assert s["overruns"] == 0 and s["min_clearance_m"] > 0.04
    path = turns_run.to_json(tmp_path / "run.json")
    plan_file = deplan.read_plan(path)
    assert plan_file.obstacles.key_count.tolist() == [3, 3, 3, 4]  # the true courses
    report = deplan.validate(plan_file)
    assert report.valid, report.problems
    assert report.peak_fractions["velocity"] <= 1.0
    doc = json.loads(path.read_text())
    ticks = doc["online"]["ticks"]
    assert len(ticks["t"]) == s["ticks"] and len(ticks["prediction_error_m"][0]) == 4
    assert doc["online"]["executed"] is True


def test_the_executed_motion_is_continuous_and_within_limits(turns_run):
    traj, robot = turns_run.trajectory, turns_run.scenario.robot
    assert np.abs(traj.qd).max() <= robot.velocity_limit.max() + 1e-9
    h = np.diff(traj.t)[:, None]
    np.testing.assert_allclose(
        np.diff(traj.q, axis=0), h * (traj.qd[1:] + traj.qd[:-1]) / 2, atol=2e-4
    )
    np.testing.assert_allclose(
        np.diff(traj.qd, axis=0),
        h * (traj.qdd[1:] + traj.qdd[:-1]) / 2,
        atol=1e-9 + h.max() * np.abs(np.diff(traj.qdd, axis=0)).max(),
    )
    change = bspline.step_change(robot, PERIOD, CLOCKED.ramp_ticks) / PERIOD**2
    assert np.all(np.abs(traj.qdd) <= change + 1e-9)
    np.testing.assert_allclose(traj.qd[[0, -1]], 0.0)


def test_the_offline_plan_made_at_t0_collides_when_executed_blindly(turns):
    v0 = true_velocities(turns.obstacle_set, 0.0)
    guessed = tuple(
        dataclasses.replace(o, keyframes=None, velocity=v) for o, v in zip(turns.obstacles, v0)
    )
    offline = plan(dataclasses.replace(turns, obstacles=guessed).with_options(method="greedy"))
    assert offline.reached  # on the prediction it is fine
    blind = dataclasses.replace(offline, obstacles=turns.obstacle_set, scenario=turns)
    report = deplan.validate(blind)
    assert not report.valid and report.collisions


def test_runs_are_deterministic_by_seed(turns, turns_run):
    again = simulate(turns, CLOCKED)
    np.testing.assert_array_equal(again.points, turns_run.points)
    other = simulate(turns, CLOCKED, rng=np.random.default_rng(99))
    assert not np.array_equal(other.points, turns_run.points)


def test_an_overrun_follows_the_last_certified_motion(turns):
    sim = Simulation(turns, CLOCKED, np.random.default_rng(1))
    for k in range(5):
        sim.tick(k)
    assert sim.state.ticks[-1].status == "planned"
    before = [p.copy() for p in sim.state.points]
    fallback = [p.copy() for p in sim.fallback]
    sim.options = dataclasses.replace(CLOCKED, evaluation_cost=1.0)  # every replan overruns
    sim.tick(5)
    tick = sim.state.ticks[-1]
    assert tick.overrun and tick.status == "overrun" and tick.target is None
    after = sim.state.points
    for a, b in zip(before[: 5 + 4], after):  # what was executed or committed stays
        np.testing.assert_array_equal(a, b)
    for a, b in zip(fallback[5 + 4 :], after[5 + 4 :]):  # then the certified brake
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(after[-1], after[-2])  # to rest
    uncertified = Simulation(turns, dataclasses.replace(CLOCKED, certify=False),
                             np.random.default_rng(1))  # fmt: skip
    for k in range(5):
        uncertified.tick(k)
    before = [p.copy() for p in uncertified.state.points]
    uncertified.options = dataclasses.replace(
        CLOCKED, certify=False, evaluation_cost=1.0
    )  # without the certificate an overrun keeps the previous motion as it is
    uncertified.tick(5)
    for a, b in zip(before, uncertified.state.points):
        np.testing.assert_array_equal(a, b)


def test_every_tick_overrunning_leaves_the_arm_at_its_start(turns):
    options = dataclasses.replace(CLOCKED, evaluation_cost=1.0, deadline=1.0)
    run = simulate(turns, options)
    assert run.summary["overruns"] == run.summary["ticks"] == 21
    np.testing.assert_allclose(run.trajectory.q, np.tile(turns.start, (len(run.trajectory.t), 1)))
    assert run.plan.status == "not_reached"


def test_options_read_the_online_table_with_one_line_errors(turns):
    assert online_options(turns).replan_period == PERIOD
    with_table = dataclasses.replace(turns)
    object.__setattr__(with_table, "online", {"replan_period": 0.2, "latency": 0.05})
    options = online_options(with_table, {"noise_m": 0.01})
    assert (options.replan_period, options.latency, options.noise_m) == (0.2, 0.05, 0.01)
    with pytest.raises(OptionError, match=r"\[online\] .*replan_perod"):
        OnlineOptions.from_table({"replan_perod": 0.1})
    with pytest.raises(OptionError, match=r"noise_m = -1.0: expected a number >= 0"):
        OnlineOptions.from_table({"noise_m": -1.0})
    assert OnlineOptions(budget=0.05).tick_budget == 0.05


def test_the_simulate_command_writes_a_run_that_validates(turns, tmp_path, capsys):
    out, html = tmp_path / "run.json", tmp_path / "run.html"
    code = main(
        [
            "simulate",
            str(TURNS),
            "--out",
            str(out),
            "--html",
            str(html),
            "--clock",
            "evaluations",
            "-q",
        ]
    )
    assert code == 0
    animated = {a["path"] for a in animation_of(decoded_commands(html.read_text()))["animations"]}
    obstacles = {f"/meshcat/deplan/obstacles/{j}" for j in range(len(turns.obstacles))}
    assert obstacles and obstacles <= animated  # the run's scene, animated
    assert "deplan: reached" in capsys.readouterr().out
    assert main(["validate", str(out), "-q"]) == 0
    assert main(["simulate", str(TURNS), "--planner", "nope"]) == 2


def test_a_run_blind_to_motion_collides_and_fails_validation(turns, tmp_path):
    options = OnlineOptions(
        clock="evaluations", predictor="static", latency=0.5, certify=False
    )  # at the 0.1 s default period
    run = simulate(turns, options)
    assert run.plan.status == "collision" and run.summary["collisions_moving"] >= 1
    assert not deplan.validate(run.to_json(tmp_path / "bad.json")).valid
    assert main(["validate", str(tmp_path / "bad.json"), "-q"]) == 1
    # the certificate assumes no prediction: blind and late, the arm still never moves
    # into an obstacle (the reachable sets grow from each late reading)
    safe = simulate(turns, dataclasses.replace(options, certify=True)).summary
    assert safe["within_assumptions"] and safe["collisions_moving"] == 0


def test_the_loop_adopts_no_proposal_that_breaks_the_box(turns):
    sim = Simulation(turns, CLOCKED, np.random.default_rng(1))
    robot = turns.robot
    at_rest = np.repeat(np.array(sim.state.points[-1:]), 3, axis=0)
    assert sim.within_box(0, at_rest)
    jump = at_rest.copy()
    jump[0] += 0.5 * robot.velocity_limit * sim.period  # within the velocity box ...
    assert not sim.within_box(0, jump)  # ... but a step change from rest beyond a_max T^2
    creep = at_rest.copy()
    creep[:, 0] += 0.5 * sim.change[0] * np.array([1.0, 3.0, 5.0])  # 1/2 a t^2 at a_max / 2
    assert sim.within_box(0, creep)
    beyond = at_rest.copy()
    beyond[:, 0] = robot.upper[0] + 0.01
    assert not sim.within_box(0, beyond)


def test_the_step_box_brakes_before_a_joint_limit(turns):
    from deplan.online.follow import step_box

    robot = turns.robot
    period = 0.1
    change = bspline.step_change(robot, period, 2.0)
    x_prev = robot.upper - 0.05  # 5 cm... of a radian from the upper limit
    low, high = step_box(robot, period, change, x_prev - 0.0, x_prev)
    step = high - x_prev
    # from that step the joint stops within the room left: u (u / c + 1) / 2 <= d
    assert np.all(step * (step / change + 1) / 2 <= 0.05 + 1e-12)
    assert np.all(high <= robot.upper)
