"""The random-obstacles family: courses that turn at the workspace's walls, scenarios clear
at the start, files that read and write back identically, the [online] table, the flags."""

from __future__ import annotations

import argparse
import math
import re

import numpy as np
import pytest
from rich.console import Console

import deplan
from deplan.backends import make_backend
from deplan.bench import jobs, resting_clearance, suites
from deplan.bench import random_obstacles as ro
from deplan.cli import bench as bench_command
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import Scenario, tomllib
from deplan.config.scenario_writer import scenario_to_dict, scenario_to_toml
from deplan.errors import DeplanError, ScenarioError
from deplan.validate.world import WorldScene
from deplan.world.motion import Keyframes, segment_speeds

SPACE = ro.Workspace(center=[0.0, 0.0, 0.5], radius=1.0, keepout=0.15, floor=0.02)
HORIZON = 35.0


def run_command(*argv: str) -> int:
    parser = argparse.ArgumentParser()
    bench_command.add_arguments(parser)
    return bench_command.run(parser.parse_args(list(argv)), Console(width=250))


def fine_samples(keys, step: float = 1e-3) -> np.ndarray:
    """Centres every ``step`` s through the whole course, keys included."""
    times = np.union1d(np.arange(0.0, keys.duration + step, step), keys.t)
    return keys.at(times)


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    """arm3dof and ur5, N = 1 and 5, 2 scenarios each (8 files)."""
    out = tmp_path_factory.mktemp("random-obstacles")
    paths = suites.generate(
        out, ["arm3dof", "ur5"], ["random-obstacles"], 2, seed=4, obstacle_counts=[1, 5]
    )
    return out, paths


def test_free_flight_meets_the_sphere_the_cylinder_and_the_floor():
    p = np.array([0.5, 0.0, 0.5])
    assert SPACE.free_flight(p, [1.0, 0.0, 0.0]) == pytest.approx(0.5)  # the sphere, x = 1
    assert SPACE.free_flight(p, [-1.0, 0.0, 0.0]) == pytest.approx(0.35)  # the cylinder, x = 0.15
    assert SPACE.free_flight(p, [0.0, 0.0, -1.0]) == pytest.approx(0.48)  # the floor, z = 0.02
    assert SPACE.free_flight(p, [0.0, 0.0, 1.0]) == pytest.approx(math.sqrt(0.75))
    # passing beside the cylinder (|y| > 0.15) misses it: the sphere ends the run
    assert SPACE.free_flight([0.5, 0.2, 0.5], [-1.0, 0.0, 0.0]) == pytest.approx(
        0.5 + math.sqrt(1.0 - 0.04)
    )
    # on a wall heading out: no way on
    assert SPACE.free_flight([1.0, 0.0, 0.5], [1.0, 0.0, 0.0]) == 0.0
    assert SPACE.free_flight([0.15, 0.0, 0.5], [-1.0, 0.0, 0.0]) == 0.0


@pytest.mark.parametrize("seed", range(6))
def test_a_course_stays_in_the_workspace_at_its_speed_and_turns_at_the_walls(seed):
    rng = np.random.default_rng(seed)
    speed = [0.05, 0.5, 2.0][seed % 3]
    start = SPACE.sample(rng)
    keys = ro.course(SPACE, start, speed, HORIZON, rng)
    assert keys.t[0] == 0.0 and keys.t[-1] == HORIZON
    assert np.array_equal(keys.center[0], start)
    assert np.allclose(segment_speeds(keys.t, keys.center), speed, rtol=1e-9, atol=0.0)
    # sampled every millisecond: never outside the sphere or inside the cylinder by 1 mm
    assert SPACE.contains(fine_samples(keys), tol=1e-3).all()
    offset = fine_samples(keys) - SPACE.center
    assert np.linalg.norm(offset, axis=1).max() <= SPACE.radius + 1e-9
    assert np.linalg.norm(offset[:, :2], axis=1).min() >= SPACE.keepout - 1e-9
    # every key between the first and the last is a turn on a wall: going on would leave
    for k in range(1, keys.count - 1):
        assert SPACE.boundary_gap(keys.center[k]) < 1e-9
        incoming = keys.center[k] - keys.center[k - 1]
        incoming /= np.linalg.norm(incoming)
        assert SPACE.free_flight(keys.center[k], incoming) < 1e-9
        outgoing = keys.center[k + 1] - keys.center[k]
        assert not np.allclose(outgoing / np.linalg.norm(outgoing), incoming)
    if speed >= 0.5:
        assert keys.count > 5  # 17.5 m or more in a 2 m ball: it turns


def test_courses_are_seeded():
    def one(seed):
        rng = np.random.default_rng(seed)
        return ro.course(SPACE, SPACE.sample(rng), 0.5, HORIZON, rng)

    a, b, c = one(3), one(3), one(4)
    assert np.array_equal(a.t, b.t) and np.array_equal(a.center, b.center)
    assert a.count != c.count or not np.array_equal(a.center, c.center)


def test_course_refuses_a_speed_that_is_not_positive():
    with pytest.raises(DeplanError, match="course speed = 0.0"):
        ro.course(SPACE, [0.5, 0.0, 0.5], 0.0, HORIZON, np.random.default_rng(0))


def test_the_family_is_registered_but_not_a_default():
    assert isinstance(suites.FAMILIES["random-obstacles"], ro.RandomObstaclesFamily)
    assert "random-obstacles" not in suites.DEFAULT_FAMILIES
    labels = [label for label, _, _ in suites.variants("random-obstacles")]
    assert labels == [f"random-obstacles-n{n}" for n in (1, 2, 5, 10, 20, 50)]
    assert {fam.max_speed for _, _, fam in suites.variants("random-obstacles")} == {0.5}
    (_, key, fam), *_ = suites.variants("random-obstacles", [7], 0.2)
    assert key == (7,) and fam.obstacles == 7 and fam.max_speed == 0.2
    assert suites.variants("paper") == [("paper", (), suites.FAMILIES["paper"])]


def test_family_options_are_checked():
    with pytest.raises(DeplanError, match="max_speed = 0.0: expected a finite number > 0"):
        ro.RandomObstaclesFamily(max_speed=0.0)
    with pytest.raises(DeplanError, match="horizon = 20.0"):
        ro.RandomObstaclesFamily(horizon=20.0)
    with pytest.raises(DeplanError, match="obstacles = 0: expected an integer >= 1"):
        ro.RandomObstaclesFamily(obstacles=0)
    with pytest.raises(DeplanError, match="keepout"):
        ro.Workspace([0, 0, 0], radius=0.1, keepout=0.2)


def test_the_workspace_of_the_suite_arms():
    """Centre at the shoulder on the base axis, radius R + r, the keep-out round the base's
    capsules, the floor lifted by r; r after RPMPLv2's 1 cm cube beside its 0.7 m arm."""
    fam, options = ro.RandomObstaclesFamily(), PlannerOptions()
    robot, _ = suites.suite_robot("arm3dof")
    r = fam.sphere_radius(robot)
    assert r == pytest.approx(math.sqrt(3) / 2 * 0.01 / 0.7 * robot.arm_length)
    space = fam.workspace(robot, options)
    assert np.allclose(space.center, [0.0, 0.0, 0.66])
    assert space.radius == pytest.approx(robot.arm_length + r)
    assert space.keepout == pytest.approx(0.08 + r + 0.05)  # link1's capsule, r, the margin
    assert space.floor == pytest.approx(r)
    assert fam.planner_options(options).max_steps == 300


def test_suite_files_are_named_by_n_and_group_by_n(suite):
    _, paths = suite
    names = [p.name for p in paths]
    assert names[:4] == [
        "arm3dof-random-obstacles-n1-000.toml",
        "arm3dof-random-obstacles-n1-001.toml",
        "arm3dof-random-obstacles-n5-000.toml",
        "arm3dof-random-obstacles-n5-001.toml",
    ]
    for path in paths:
        scenario = deplan.load_scenario(path)
        n = int(re.search(r"-n(\d+)-", path.name).group(1))
        assert jobs.family_of(scenario.name, path) == f"random-obstacles-n{n}"
        assert len(scenario.obstacles) == n


def test_suite_scenarios_follow_the_rules(suite):
    _, paths = suite
    fam = suites.FAMILIES["random-obstacles"]
    for path in paths:
        s = deplan.load_scenario(path)
        space = fam.workspace(s.robot, s.options)
        margin = s.options.cost.safety_margin
        assert s.online == {"deadline": 30.0, "max_obstacle_speed": fam.max_speed}
        assert s.options.max_steps >= 300 and s.options.dt == 0.1
        assert s.world.floor
        start_ee = make_backend("pinocchio", s.robot, np.zeros(0)).ee_position(s.start[None])[0]
        assert np.linalg.norm(s.goal - start_ee) >= 0.3 * s.robot.arm_length
        backend = make_backend("pinocchio", s.robot, s.obstacle_set.radii)
        at0 = s.obstacle_set.at(0.0)
        assert backend.min_clearance(s.start[None, None], at0)[0, 0] >= margin
        for obstacle in s.obstacles:
            keys = obstacle.keyframes
            assert obstacle.shape == "sphere"
            assert obstacle.radius == pytest.approx(fam.sphere_radius(s.robot))
            assert keys.t[-1] == 35.0
            speeds = segment_speeds(keys.t, keys.center)
            assert np.allclose(speeds, speeds[0], rtol=1e-9) and 0.0 < speeds[0] <= 0.5
            assert space.contains(fine_samples(keys, 2e-3), tol=1e-3).all()
            assert np.linalg.norm(keys.center[0, :2]) >= space.keepout  # outside at t = 0


def test_the_goal_configuration_is_clear_at_t0():
    robot, backend_name = suites.suite_robot("ur5")
    fam = ro.RandomObstaclesFamily(obstacles=20)
    options = PlannerOptions(backend=backend_name)
    for seed in range(3):
        s, q_goal = fam.draw_with_goal_configuration(robot, np.random.default_rng(seed), options)
        backend = make_backend("pinocchio", robot, s.obstacle_set.radii)
        assert np.allclose(backend.ee_position(q_goal[None])[0], s.goal, atol=1e-12)
        clear = backend.min_clearance(np.array([[s.start, q_goal]]), s.obstacle_set.at(0.0))
        assert clear.min() >= options.cost.safety_margin
        assert np.all((q_goal >= robot.lower) & (q_goal <= robot.upper))


def test_files_write_back_identically_and_are_seeded(suite, tmp_path):
    out, paths = suite
    for path in paths:
        text = path.read_text()
        description = tomllib.loads(text)["description"]
        assert "unknown to online planners" in description and "turns" in description
        assert scenario_to_toml(deplan.load_scenario(path), path, description) == text
    again = suites.generate(
        tmp_path, ["ur5"], ["random-obstacles"], 1, seed=4, obstacle_counts=[5]
    )  # one N alone gives the same file as among others
    assert again[0].read_text() == (out / again[0].name).read_text()
    other = suites.generate(
        tmp_path / "b", ["ur5"], ["random-obstacles"], 1, seed=5, obstacle_counts=[5]
    )
    assert other[0].read_text() != again[0].read_text()


def test_the_validators_world_takes_these_obstacles(suite):
    _, paths = suite
    s = deplan.load_scenario(paths[-1])  # ur5, 5 spheres, the floor
    world = s.world_obstacles
    assert len(world) == 6 and world.is_floor.sum() == 1
    scene = WorldScene(s.robot, world)
    table = scene.clearance_table(s.start, world.at(0.0)[0])  # Coal's own distances
    assert np.nanmin(table[:, ~world.is_floor]) >= s.options.cost.safety_margin - 1e-9
    assert world.at(np.linspace(0.0, 40.0, 9)).shape == (9, 6, 3)


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--families", "paper", "--obstacles", "5"], "--obstacles 5: only the random-obstacles"),
        (["--families", "paper", "--max-speed", "1"], "--max-speed 1.0: only the random-obst"),
        (["--obstacles", "5"], "--families is static,paper,fast,crowded,blocker"),
        (["--families", "random-obstacles", "--obstacles", "0,2"], "counts >= 1"),
        (["--families", "random-obstacles", "--obstacles", "two"], "counts >= 1"),
        (["--families", "random-obstacles", "--obstacles", "2,2"], "2 is given twice"),
        (["--families", "random-obstacles", "--max-speed", "0"], "--max-speed 0.0: expected"),
        (["--families", "random-obstacles", "--max-speed", "nan"], "--max-speed nan: expected"),
        (["--families", "random-obstacles", "--radius", "0"], "--radius 0.0: expected a radius"),
        (["--families", "random-obstacles", "--radius", "nan"], "--radius nan: expected a"),
        (["--families", "paper", "--radius", "0.05"], "--radius 0.05: only the random-obstacles"),
    ],
)
def test_generate_flags_are_refused_where_they_mean_nothing(tmp_path, flags, message):
    with pytest.raises(DeplanError, match=re.escape(message)):
        run_command("generate", str(tmp_path / "out"), *flags)
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_generate_refuses_counts_and_speed_without_the_family(tmp_path):
    with pytest.raises(DeplanError, match="obstacle_counts = \\[1\\]: only the random-obst"):
        suites.generate(tmp_path, ["arm3dof"], ["paper"], 1, 0, obstacle_counts=[1])
    with pytest.raises(DeplanError, match="max_speed = 0.3: only the random-obstacles"):
        suites.generate(tmp_path, ["arm3dof"], ["paper"], 1, 0, max_speed=0.3)
    with pytest.raises(DeplanError, match="radius = 0.05: only the random-obstacles and int"):
        suites.generate(tmp_path, ["arm3dof"], ["paper"], 1, 0, radius=0.05)
    with pytest.raises(DeplanError, match=re.escape("radius = 0.7: expected a number >= 0.001")):
        suites.generate(tmp_path, ["arm3dof"], ["random-obstacles"], 1, 0, radius=0.7)


def test_the_radius_is_checked():
    for bad in (0.0005, 0.51, -1.0, True, math.nan, "0.1"):
        with pytest.raises(DeplanError, match=re.escape(f"random-obstacles: radius = {bad!r}")):
            ro.RandomObstaclesFamily(radius=bad)
    for good in (0.001, 0.5):
        assert ro.RandomObstaclesFamily(radius=good).sphere_radius(None) == good


def test_large_fast_spheres_keep_the_start_clear_for_react_time(tmp_path):
    """--radius 0.05 --max-speed 1.6: the start keeps the margin from every sphere for
    react_time, by Coal's distances every half millisecond (less what a sphere at 1.6 m/s
    covers in a quarter of one)."""
    flags = ["--obstacles", "10", "--max-speed", "1.6", "--radius", "0.05", "--count", "2"]
    robots = ["--robots", "arm3dof,ur5", "--families", "random-obstacles"]
    assert run_command("generate", str(tmp_path), *robots, *flags) == 0
    paths = sorted(tmp_path.glob("*.toml"))
    assert len(paths) == 4
    times = np.arange(0.0, 0.5 + 1e-9, 5e-4)
    for path in paths:
        s = deplan.load_scenario(path)
        assert {o.radius for o in s.obstacles} == {0.05} and len(s.obstacles) == 10
        assert max(o.keyframes.max_speed for o in s.obstacles) <= 1.6 * (1 + 1e-9)
        backend = make_backend("pinocchio", s.robot, s.obstacle_set.radii)
        Q = np.broadcast_to(s.start, (len(times), 1, s.robot.nq))
        clear = backend.clearances(Q, s.obstacle_set.at(times)).min()
        assert clear >= s.options.cost.safety_margin - 1.6 * 2.5e-4
        space = ro.RandomObstaclesFamily(radius=0.05).workspace(s.robot, s.options)
        assert space.floor == pytest.approx(0.05)  # centres 5 cm up: the spheres above it
        for obstacle in s.obstacles:
            assert space.contains(fine_samples(obstacle.keyframes, 2e-3), tol=1e-9).all()


def test_the_resting_clearance_is_exact_between_samples():
    """A sphere flying through a capsule between two samples 0.1 s apart: samples see it
    clear, the exact clearance does not; on a slower, turning course the exact clearance
    agrees with Coal's distance every 0.1 ms."""
    robot, _ = suites.suite_robot("arm3dof")
    ball = make_backend("pinocchio", robot, np.array([0.01]))
    q = np.array([0.0, 0.5, 0.3])
    arm = resting_clearance.arm_at_rest(ball, q)
    A, B = ball.segments(q[None, None])
    middle = (A[0, 0, 1] + B[0, 0, 1]) / 2  # the upper arm's mid-axis (radius 6 cm)
    normal = np.cross(B[0, 0, 1] - A[0, 0, 1], [0.0, 0.0, 1.0])
    normal /= np.linalg.norm(normal)
    fast = Keyframes([0.0, 1.0], [middle - 2.2 * normal, middle + 1.8 * normal])  # 4 m/s
    times = np.linspace(0.0, 1.0, 11)  # through the axis at t = 0.55
    sampled = ball.clearances(np.broadcast_to(q, (11, 1, 3)), fast.at(times)[:, None]).min()
    exact = resting_clearance.course_clearance(arm, fast, 0.01, 0.0, 1.0)
    assert sampled > 0.1 and exact == pytest.approx(-0.06 - 0.01, abs=1e-12)
    slow = Keyframes([0.0, 0.2, 0.5], [middle + 0.3 * normal, middle + [0, 0, 0.4], middle])
    times = np.arange(0.0, 0.4 + 1e-9, 1e-4)
    Q = np.broadcast_to(q, (len(times), 1, 3))
    dense = ball.clearances(Q, slow.at(times)[:, None]).min()
    exact = resting_clearance.course_clearance(arm, slow, 0.01, 0.0, 0.4)
    assert dense - 1e-4 <= exact <= dense + 1e-9  # 1 m/s between samples 0.1 ms apart
    at0 = ball.clearances(q[None, None], slow.at(0.0)[:, None]).min()
    assert resting_clearance.course_clearance(arm, slow, 0.01, 0.0, 0.0) == pytest.approx(at0)


def test_an_impossible_family_is_refused_after_a_bounded_number_of_draws(monkeypatch):
    robot, backend = suites.suite_robot("arm3dof")
    options = PlannerOptions(backend=backend)
    fam = ro.RandomObstaclesFamily(obstacles=3, radius=0.5, react_time=35.0, max_speed=10.0)
    monkeypatch.setattr(ro, "COURSE_BUDGET", 30)
    with pytest.raises(DeplanError) as error:
        fam.draw(robot, np.random.default_rng(0), options)
    message = str(error.value)
    assert "\n" not in message and "30 obstacle courses drawn" in message
    assert "radius = 0.5 m at up to max_speed = 10 m/s" in message
    with pytest.raises(DeplanError, match="none kept clearance = 2 m from the floor"):
        ro.RandomObstaclesFamily(clearance=2.0).draw(robot, np.random.default_rng(0), options)


def test_generate_from_the_command_line(tmp_path):
    args = ["--families", "random-obstacles", "--obstacles", "2", "--max-speed", "0.2"]
    assert run_command("generate", str(tmp_path), "--count", "1", *args) == 0
    (path,) = tmp_path.glob("*.toml")
    assert path.name == "arm3dof-random-obstacles-n2-000.toml"
    s = deplan.load_scenario(path)
    assert max(o.keyframes.max_speed for o in s.obstacles) <= 0.2


# the [online] table ---------------------------------------------------------------------


def online_dict(paper_scenario, online):
    data = scenario_to_dict(paper_scenario, ".")
    data["online"] = online
    return data


def test_the_online_table_is_read_kept_raw_and_written_back(paper_scenario, tmp_path):
    table = {"deadline": 30, "replan_period": 0.1, "noise_m": 0.0, "latency": 0.0}
    table |= {"predictor": "constant-velocity", "planner": "path", "horizon": 2.0}
    s = Scenario.from_dict(online_dict(paper_scenario, table))
    assert s.online == table and s.online is not table
    path = tmp_path / "s.toml"
    path.write_text(scenario_to_toml(s, path))
    assert tomllib.loads(path.read_text())["online"] == table
    assert deplan.load_scenario(path).online == table
    assert paper_scenario.online == {}
    assert "online" not in scenario_to_dict(paper_scenario, tmp_path)
    assert "[online]" not in scenario_to_toml(paper_scenario, path)


@pytest.mark.parametrize(
    ("online", "message"),
    [
        ({"deadlin": 3.0}, "[online] has unknown key(s) 'deadlin'; expected some of: budget"),
        ({"deadline": 0.0}, "[online] deadline = 0.0: expected a number > 0, <= 3600 (s)"),
        ({"deadline": "30"}, "[online] deadline = '30': expected a number > 0, <= 3600 (s)"),
        ({"replan_period": True}, "[online] replan_period = True: expected a number >= 0.001"),
        ({"noise_m": -0.1}, "[online] noise_m = -0.1: expected a number >= 0, <= 10 (m)"),
        ({"noise_mps": math.inf}, "[online] noise_mps = inf: expected a number >= 0, <= 100 (m/s)"),
        ({"horizon": -1}, "[online] horizon = -1: expected a number >= 0.001, <= 3600 (s)"),
        ({"predictor": ""}, "[online] predictor = '': expected one of 'constant-velocity'"),
        ({"planner": 3}, "[online] planner = 3: expected one of 'greedy', 'path'"),
        (5, "[online] must be a table, got int"),
    ],
)
def test_a_bad_online_table_is_one_line_naming_the_key(paper_scenario, online, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        Scenario.from_dict(online_dict(paper_scenario, online))
    if isinstance(online, dict):  # and the same when the Scenario is built directly
        with pytest.raises(ScenarioError, match=re.escape(message)):
            Scenario(
                paper_scenario.robot,
                paper_scenario.start,
                paper_scenario.goal,
                paper_scenario.obstacles,
                paper_scenario.options,
                online=online,
            )
