"""The closed loop's safety certificate: sound bounds, refusals only the worst case makes,
an interceptor at the bound met at rest, and runs outside the assumptions reported."""

from __future__ import annotations

import numpy as np
import pytest

import deplan
from deplan.online import bspline
from deplan.online.certificate import Certificate, branch
from deplan.online.greedy_step import Proposal
from deplan.online import online_options
from deplan.online.loop import Simulation

from conftest import scenario_text

MARGIN = 0.05


def _scenario(tmp_path, obstacles, online=None, goal=None, name="cert"):
    text = scenario_text(
        obstacles=obstacles,
        goal=goal,
        planner={"backend": "analytic", "dt": 0.1, "max_steps": 100, "seed": 3},
        online={"clock": "evaluations", "deadline": 4.0, **(online or {})},
    )
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return deplan.load_scenario(path)


def _options(scenario, **changes):
    return online_options(scenario, changes)


def _elbow(scenario) -> np.ndarray:
    """The far end of the arm's second capsule at the start (m)."""
    backend = Simulation(scenario, _options(scenario), np.random.default_rng(0)).backend
    A, B = backend.segments(scenario.start[None, None])
    return B[0, 0, 1]


def _dense_clearance(cert, prefix, motion, t_next, period, n=400):
    """The reachable clearance of one motion at ``n`` samples a segment (its moving ones)."""
    N, M, nq = motion.shape
    points = np.concatenate([prefix, motion[0]])
    times = t_next + np.arange(M * n + 1) / n * period
    q = bspline.evaluate(points, period, times - t_next + period)[0]
    moving = np.array(
        [np.ptp(points[min(i, len(points) - 1) : i + 4], axis=0).max() > 0 for i in range(M)]
    )
    f = cert.clearance(q[:, None], times)[:, 0]
    segment = np.minimum((np.arange(len(times)) // n), M - 1)
    return f[moving[segment]].min()


def test_bound_is_sound_and_close_to_the_dense_minimum(tmp_path):
    scenario = _scenario(tmp_path, [{"radius": 0.1, "center": [0.3, -0.2, 0.9]}])
    sim = Simulation(scenario, _options(scenario), np.random.default_rng(0))
    cert, T, change = sim.certificate, sim.period, sim.change
    cert.observe(np.array([[0.3, -0.2, 0.9]]), 0.0, np.array([True]))
    rng = np.random.default_rng(7)
    robot = scenario.robot
    for _ in range(12):
        x = scenario.start + rng.uniform(-0.3, 0.3, 3)
        prefix = np.array([x, x, x])
        step = rng.uniform(-1, 1, 3) * robot.velocity_limit * T * 0.5
        motion = branch((x + step)[None, None], x, change)
        dense = _dense_clearance(cert, prefix, motion, T, T)
        fine, coarse = (cert.bound(prefix, motion, T, T, n)[0] for n in (None, 3))
        assert dense >= fine - 1e-12 and dense >= coarse - 1e-12
        assert dense - fine < 0.2 * MARGIN + 1e-9  # the adoption check loses little


def test_the_certificate_refuses_what_only_the_worst_case_catches(tmp_path):
    # a static ball beside the route: the prediction (it stays) is clear, its reachable set
    # (it may come at 0.5 m/s) is not; with a speed bound of 0 the same motion is certified
    scenario = _scenario(tmp_path, [{"radius": 0.08, "center": [0.0, 0.0, 0.0]}])
    elbow = _elbow(scenario)
    center = elbow + np.array([0.0, 0.0, 0.08 + MARGIN + 0.12])
    scenario = _scenario(tmp_path, [{"radius": 0.08, "center": center.tolist()}])
    for speed, expected in ((0.5, "uncertified"), (0.0, "planned")):
        sim = Simulation(scenario, _options(scenario, max_obstacle_speed=speed),
                         np.random.default_rng(0))  # fmt: skip
        x = scenario.start
        step = np.array([0.0, 0.0, 1.0]) * sim.change * 0.9
        new = branch((x + step)[None, None], x, sim.change)[0]
        problem = sim.problem(0)
        predicted = float(problem.clearance(new[None])[0])
        assert predicted >= MARGIN

        class Fixed:
            def __init__(self, sim):
                pass

            def propose(self, k):
                return Proposal(new, predicted, 0.0, 1, 1.0, np.zeros(0))

        sim.planner = Fixed(sim)
        sim.tick(0)
        tick = sim.state.ticks[0]
        assert tick.status == expected
        adopted = np.array_equal(sim.state.points[4], new[0])
        assert adopted == (expected == "planned")
        if expected == "uncertified":
            assert tick.certified < MARGIN
            assert np.array_equal(sim.state.points[4], x)  # the fallback: at rest


def _interceptor(tmp_path, arrival: float, direction, certify: bool, planner: str):
    """A ball at exactly the bound (0.5 m/s) that reaches, at ``arrival`` s, the elbow of the
    motion the arm runs without obstacles (and without the certificate)."""
    free = _scenario(tmp_path, [{"radius": 0.05, "center": [2.0, 2.0, 2.0]}],
                     online={"deadline": 6.0, "certify": False})  # fmt: skip
    motion = deplan.simulate(free).trajectory
    backend = Simulation(free, _options(free), np.random.default_rng(0)).backend
    elbow = backend.segments(motion.q[:, None])[1][np.searchsorted(motion.t, arrival), 0, 1]
    heading = np.asarray(direction, dtype=float)
    obstacle = {"radius": 0.05, "center": (elbow + heading * 0.5 * arrival).tolist(),
                "velocity": (-heading * 0.5).tolist()}  # fmt: skip
    online = {"deadline": 6.0, "certify": certify, "planner": planner}
    return deplan.simulate(_scenario(tmp_path, [obstacle], online=online)).summary


@pytest.mark.parametrize(
    "arrival, direction", [(1.0, [0.0, 0.0, 1.0]), (2.0, [0.0, 0.0, 1.0])]
)
def test_an_interceptor_at_the_bound_meets_the_arm_at_rest(tmp_path, arrival, direction):
    # without the certificate the arm, following the prediction, is hit while it moves
    blind = _interceptor(tmp_path, arrival, direction, False, "greedy")
    assert blind["collisions_moving"] >= 1
    for planner in ("greedy", "rescue"):
        summary = _interceptor(tmp_path, arrival, direction, True, planner)
        assert summary["within_assumptions"]
        assert summary["collisions_moving"] == 0, planner
        assert summary["collisions_at_rest"] >= 1  # the ball does reach the arm: at rest


def test_a_run_beyond_the_bound_says_so(tmp_path):
    obstacle = {"radius": 0.05, "center": [0.8, 0.8, 1.6], "velocity": [0.0, 0.0, 0.9]}
    scenario = _scenario(tmp_path, [obstacle], online={"deadline": 1.0})
    run = deplan.simulate(scenario)
    summary = run.summary
    assert summary["obstacle_top_speed_mps"] == pytest.approx(0.9)
    assert not summary["within_assumptions"]
    assert "above max_obstacle_speed = 0.5 m/s" in run.plan.message
    within = deplan.simulate(
        scenario, _options(scenario, max_obstacle_speed=1.0)
    ).summary
    assert within["within_assumptions"]


def test_noise_beyond_its_bound_is_counted(tmp_path):
    obstacle = {"radius": 0.05, "center": [0.8, 0.8, 1.6]}
    scenario = _scenario(tmp_path, [obstacle], online={"deadline": 0.5, "noise_m": 0.01})
    tight = deplan.simulate(scenario, _options(scenario, noise_bound=0.001)).summary
    assert tight["readings_beyond_noise_bound"] > 0 and not tight["within_assumptions"]
    derived = deplan.simulate(scenario).summary
    assert derived["noise_bound_m"] == pytest.approx(0.05)


def test_the_record_carries_the_certificate(tmp_path):
    scenario = _scenario(tmp_path, [{"radius": 0.05, "center": [0.8, 0.8, 1.6]}],
                         online={"deadline": 0.5})  # fmt: skip
    doc = deplan.simulate(scenario).to_dict(tmp_path)
    online = doc["online"]
    assert online["options"]["max_obstacle_speed"] == 0.5
    assert len(online["ticks"]["certified_lower_bound_m"]) == len(online["ticks"]["t"])
    assert online["summary"]["certified"] is True



def test_the_simulate_command_sets_the_certificate(tmp_path, capsys):
    import json

    from deplan.cli import main

    scenario = tmp_path / "cli.toml"
    scenario.write_text(scenario_text(
        obstacles=[{"radius": 0.05, "center": [0.8, 0.8, 1.6]}],
        planner={"backend": "analytic", "dt": 0.1, "max_steps": 100, "seed": 3},
        online={"clock": "evaluations", "deadline": 0.5},
    ))  # fmt: skip
    out = tmp_path / "run.json"
    args = ["simulate", str(scenario), "--out", str(out), "-q"]
    main([*args, "--max-obstacle-speed", "0.3", "--noise-bound", "0.01"])
    certificate = json.loads(out.read_text())["online"]["certificate"]
    assert certificate == {"max_obstacle_speed": 0.3, "noise_bound": 0.01}
    main([*args, "--no-certify"])
    assert json.loads(out.read_text())["online"]["certificate"] is None
    capsys.readouterr()
    assert main([*args, "--max-obstacle-speed", "-1"]) == 2
    assert "max_obstacle_speed = -1.0: expected a number >= 0" in capsys.readouterr().err
