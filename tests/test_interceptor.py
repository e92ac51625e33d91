"""The interceptor family: spheres at exactly the speed bound, re-aimed at the arm, inside
the random-obstacles workspace; the start clear for react_time; seeded files; the flags; a
generated scenario runs in the closed loop."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

import deplan
from deplan.backends import make_backend
from deplan.bench import courses, suites
from deplan.bench import interceptor as ic
from deplan.bench import random_obstacles as ro
from deplan.cli import main
from deplan.config.online_options import OnlineOptions
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import tomllib
from deplan.config.scenario_writer import write_scenario
from deplan.errors import DeplanError
from deplan.online import simulate
from deplan.world.motion import segment_speeds

SPEED, RADIUS = 1.6, 0.05
SPACE = courses.Workspace(center=[0.0, 0.0, 0.5], radius=1.0, keepout=0.15, floor=0.02)


def fine_samples(keys, step: float = 1e-3) -> np.ndarray:
    """Centres every ``step`` s through the whole course, keys included."""
    times = np.union1d(np.arange(0.0, keys.duration + step, step), keys.t)
    return keys.at(times)


@pytest.fixture(scope="module")
def drawn():
    """Three arm3dof and two ur5 scenarios of 4 interceptors at 1.6 m/s, radius 5 cm, each
    with its goal configuration."""
    fam = ic.InterceptorFamily(obstacles=4, max_speed=SPEED, radius=RADIUS)
    out = []
    for name, seeds in (("arm3dof", range(3)), ("ur5", range(2))):
        robot, backend = suites.suite_robot(name)
        options = PlannerOptions(backend=backend)
        for seed in seeds:
            out.append(
                fam.draw_with_goal_configuration(robot, np.random.default_rng(seed), options)
            )
    return fam, out


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    """The command line's files: arm3dof, N = 2, one scenario, 1.6 m/s, radius 5 cm."""
    out = tmp_path_factory.mktemp("interceptor")
    args = ["--families", "interceptor", "--obstacles", "2", "--max-speed", "1.6"]
    assert main(["bench", "generate", str(out), "--count", "1", *args, "--radius", "0.05"]) == 0
    return out, sorted(out.glob("*.toml"))


def test_the_family_is_registered_but_not_a_default():
    assert isinstance(suites.FAMILIES["interceptor"], ic.InterceptorFamily)
    assert "interceptor" not in suites.DEFAULT_FAMILIES
    assert list(suites.FAMILIES)[-2:] == ["random-obstacles", "interceptor"]  # seeds kept
    assert suites.obstacle_families() == ("random-obstacles", "interceptor")
    labels = [label for label, _, _ in suites.variants("interceptor")]
    assert labels == [f"interceptor-n{n}" for n in (1, 2, 5, 10)]
    (_, key, fam), *_ = suites.variants("interceptor", [7], 1.6, 0.05)
    assert key == (7,) and (fam.obstacles, fam.max_speed, fam.radius) == (7, 1.6, 0.05)
    assert fam.label() == "interceptor-n7"


def test_family_options_are_checked():
    with pytest.raises(DeplanError, match=re.escape("interceptor: radius = 0.6: expected a")):
        ic.InterceptorFamily(radius=0.6)
    with pytest.raises(DeplanError, match="interceptor: retarget = 0.0: expected a finite"):
        ic.InterceptorFamily(retarget=0.0)
    with pytest.raises(DeplanError, match="interceptor: approach = -1.0"):
        ic.InterceptorFamily(approach=-1.0)
    with pytest.raises(DeplanError, match="interceptor: max_speed = 0.0"):
        ic.InterceptorFamily(max_speed=0.0)


def test_a_chase_heads_for_its_aim_at_every_re_aim_and_flies_at_the_speed():
    target = np.array([0.0, 0.6, 0.5])  # in SPACE, off the keep-out
    chase = ic.Chase(SPACE, [0.6, -0.5, 0.6], 0.7, 0.4, 10.0, lambda t: target)
    chase.fly_past(10.0, np.random.default_rng(0))
    keys = chase.keyframes()
    assert keys.t[-1] == 10.0 and keys.t[0] == 0.0
    speeds = segment_speeds(keys.t, keys.center)
    assert speeds.max() <= 0.7 * (1 + 1e-9) and speeds.min() >= 0.7 * (1 - 1e-9)
    assert SPACE.contains(fine_samples(keys), tol=1e-9).all()
    for k in np.flatnonzero(np.isclose(keys.t / 0.4, np.round(keys.t / 0.4)))[:-1]:
        step = keys.center[k + 1] - keys.center[k]
        aim = target - keys.center[k]
        if np.linalg.norm(aim) > 1e-6:
            cos = step @ aim / np.linalg.norm(step) / np.linalg.norm(aim)
            assert cos == pytest.approx(1.0, abs=1e-9)  # straight at the target
    # it reaches the target, passes it and comes back: within 5 cm at least once
    assert np.linalg.norm(fine_samples(keys) - target, axis=1).min() < 0.05


def test_an_aim_that_leads_out_keeps_the_previous_direction_or_takes_a_random_one():
    rng = np.random.default_rng(1)
    on_wall = np.array([0.15, 0.0, 0.5])  # on the keep-out cylinder
    into_wall = np.array([-1.0, 0.0, 0.0])
    along = np.array([0.0, 1.0, 0.0])
    assert np.allclose(ic.aimed(SPACE, on_wall, [0.0, 0.0, 0.5], along, rng), along)
    d = ic.aimed(SPACE, on_wall, [0.0, 0.0, 0.5], into_wall, rng)
    assert SPACE.free_flight(on_wall, d) >= courses.MIN_FLIGHT
    assert np.allclose(ic.aimed(SPACE, on_wall, [0.5, 0.0, 0.5], None, rng), [1.0, 0.0, 0.0])


def test_the_straight_motion_lasts_twice_the_synchronised_move():
    robot, _ = suites.suite_robot("arm3dof")
    pair = np.array([[0.0, 0.5, 0.2], [1.0, -0.5, 0.2]])
    q = ic.straight_configuration(robot, pair, 2.0)
    T_sync = 1.0 / 1.0 + 1.0 / 2.0  # 1 rad at 1 rad/s, 2 rad/s^2: cruise + v/a
    np.testing.assert_allclose(q(0.0), pair[0])
    np.testing.assert_allclose(q(T_sync), pair.mean(axis=0))
    np.testing.assert_allclose(q(2 * T_sync), pair[1])
    np.testing.assert_allclose(q(100.0), pair[1])
    assert list(ic.aimable_capsules(robot)) == [1, 2]  # link2, link3; not the column


def test_every_course_flies_at_the_speed_bound(drawn):
    fam, scenarios = drawn
    for s, _ in scenarios:
        assert len(s.obstacles) == 4
        for obstacle in s.obstacles:
            speeds = segment_speeds(obstacle.keyframes.t, obstacle.keyframes.center)
            assert speeds.max() <= SPEED * (1 + 1e-9)
            assert speeds.max() == pytest.approx(SPEED, rel=1e-9)
            assert np.all(speeds[:-1] >= SPEED * (1 - 1e-9))  # the last may be a hold
            assert obstacle.keyframes.t[-1] == fam.horizon


def test_the_radius_and_the_workspace_are_kept_and_the_spheres_stay_above_the_floor(drawn):
    fam, scenarios = drawn
    for s, _ in scenarios:
        space = fam.workspace(s.robot, s.options)
        assert space.floor == pytest.approx(s.world.floor_height + RADIUS)
        for obstacle in s.obstacles:
            assert obstacle.shape == "sphere" and obstacle.radius == RADIUS
            centres = fine_samples(obstacle.keyframes, 2e-3)
            assert space.contains(centres, tol=1e-9).all()
            assert (centres[:, 2] - RADIUS >= s.world.floor_height - 1e-9).all()


def test_the_start_is_clear_for_react_time_and_the_goal_at_t0(drawn):
    """Coal's distances, every millisecond of react_time: at least the margin, less what
    a sphere at 1.6 m/s covers in half a millisecond."""
    fam, scenarios = drawn
    times = np.arange(0.0, fam.react_time + 1e-9, 1e-3)
    for s, q_goal in scenarios:
        margin = s.options.cost.safety_margin
        backend = make_backend("pinocchio", s.robot, s.obstacle_set.radii)
        Q = np.broadcast_to(s.start, (len(times), 1, s.robot.nq))
        clear = backend.clearances(Q, s.obstacle_set.at(times)).min()
        assert clear >= margin - SPEED * 0.5e-3
        at0 = backend.clearances(q_goal[None, None], s.obstacle_set.at(0.0)).min()
        assert at0 >= margin
        start_ee = backend.ee_position(s.start[None])[0]
        assert np.linalg.norm(s.goal - start_ee) >= 0.3 * s.robot.arm_length


def test_obstacles_start_away_from_the_arm_and_then_close_in(drawn):
    fam, scenarios = drawn
    closest = []
    for s, _ in scenarios:
        backend = make_backend("pinocchio", s.robot, s.obstacle_set.radii)
        at0 = backend.clearances(s.start[None, None], s.obstacle_set.at(0.0))[0, 0]
        assert at0.min() >= fam.approach * s.robot.arm_length
        times = np.arange(0.0, 5.0, 0.01)  # the resting arm is met soon after react_time
        Q = np.broadcast_to(s.start, (len(times), 1, s.robot.nq))
        closest.append(backend.clearances(Q, s.obstacle_set.at(times)).min())
    assert min(closest) < 0.0 and np.median(closest) < 0.0


def test_draws_are_seeded():
    fam = ic.InterceptorFamily(obstacles=2, max_speed=SPEED, radius=RADIUS)
    robot, backend = suites.suite_robot("arm3dof")
    options = PlannerOptions(backend=backend)
    a, b, c = (fam.draw(robot, np.random.default_rng(s), options) for s in (5, 5, 6))
    for x, y in zip(a.obstacles, b.obstacles):
        assert np.array_equal(x.keyframes.t, y.keyframes.t)
        assert np.array_equal(x.keyframes.center, y.keyframes.center)
    assert np.array_equal(a.start, b.start) and not np.array_equal(a.start, c.start)


def test_an_impossible_family_is_a_one_line_error_after_bounded_draws():
    """Interceptors aimed at the resting start for seconds (the straight motion slowed a
    millionfold) cannot keep clear of it for 5 s."""
    fam = ic.InterceptorFamily(
        obstacles=2, max_speed=SPEED, radius=RADIUS, react_time=5.0, stretch=1e6
    )
    robot, backend = suites.suite_robot("arm3dof")
    with pytest.raises(DeplanError) as error:
        fam.draw(robot, np.random.default_rng(0), PlannerOptions(backend=backend), tries=3)
    message = str(error.value)
    assert "\n" not in message and message.startswith("interceptor-n2: no scenario")
    assert "react_time = 5 s" in message and "expected a smaller radius" in message
    with pytest.raises(DeplanError, match=r"approach = 5 \(x R = .*in 10000 draws"):
        ic.InterceptorFamily(obstacles=1, approach=5.0).draw(
            robot, np.random.default_rng(0), PlannerOptions(backend=backend), tries=3
        )


def test_the_files_carry_the_online_table_and_write_back(suite):
    _, paths = suite
    assert [p.name for p in paths] == ["arm3dof-interceptor-n2-000.toml"]
    s = deplan.load_scenario(paths[0])
    assert s.online == {"deadline": 30.0, "max_obstacle_speed": SPEED}
    assert OnlineOptions.from_table(s.online).max_obstacle_speed == SPEED
    assert s.name == "interceptor-n2-000" and len(s.obstacles) == 2
    assert {o.radius for o in s.obstacles} == {RADIUS}
    assert max(o.keyframes.max_speed for o in s.obstacles) == pytest.approx(SPEED, rel=1e-9)
    description = tomllib.loads(paths[0].read_text())["description"]
    assert "exactly 1.6 m/s" in description and "unknown to online planners" in description


def test_a_generated_scenario_runs_in_the_closed_loop(suite, tmp_path):
    _, paths = suite
    s = deplan.load_scenario(paths[0])
    short = dataclasses.replace(s, online={**s.online, "deadline": 0.5, "clock": "evaluations"})
    path = tmp_path / "short.toml"
    write_scenario(short, path, "a short interceptor run")
    run = simulate(deplan.load_scenario(path))
    assert run.summary["ticks"] <= 6
    code = main(["simulate", str(path), "--clock", "evaluations", "-q"])
    assert code in (0, 1)  # reached or not within half a second; it ran


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--families", "interceptor", "--radius", "0"], "--radius 0.0: expected a radius >= "),
        (["--families", "interceptor", "--radius", "0.6"], "--radius 0.6: expected a radius"),
        (["--families", "paper", "--radius", "0.05"], "--radius 0.05: only the random-obst"),
        (["--families", "interceptor", "--max-speed", "0"], "--max-speed 0.0: expected"),
    ],
)
def test_bad_flags_exit_2_with_one_line(tmp_path, capsys, flags, message):
    assert main(["bench", "generate", str(tmp_path / "out"), *flags]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_the_course_module_is_the_one_random_obstacles_uses():
    assert ro.Workspace is courses.Workspace and ro.course is courses.course
