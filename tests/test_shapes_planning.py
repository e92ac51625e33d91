"""Planning among every shape and motion, the floor included: a goal below the floor, a start
in it, a UR5 round a wall (a thin box) on its route, a keyframed sphere crossing the paper
arm's route at one moment, and a box plan that replays bit for bit."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import deplan
from conftest import ARM_URDF, EXAMPLES
from deplan import cli
from deplan.collision.path_check import check_path
from deplan.io.plan_file import read_plan, write_plan_json
from deplan.planning.detours import detour_configurations
from deplan.planning.scenario_backend import scenario_backend
from deplan.planning.whole_path import PathProblem
from deplan.world import shapes
from deplan.world.motion import Keyframes
from deplan.world.obstacles import Obstacle

#: A wall where the UR5's obstacle-free plan of examples/ur5.toml passes halfway (m).
WALL = Obstacle(
    center=[0.10, 0.53, 0.38],
    shape="box",
    size=[0.02, 0.25, 0.30],
    rotation=shapes.rpy_matrix(0.0, 0.0, math.radians(-15.0)),
)


@pytest.fixture(scope="module")
def ur5():
    return deplan.load_scenario(EXAMPLES / "ur5.toml")


def test_a_goal_below_the_floor_is_unreachable(ur5):
    assert ur5.world.floor  # an arm known by name stands on the floor
    plan = deplan.plan(dataclasses.replace(ur5, goal=np.array([0.4, 0.2, -0.05])))
    assert plan.status == "goal_unreachable"
    assert "below the floor" in plan.message and "\n" not in plan.message


def test_a_start_in_the_floor_is_in_collision(ur5):
    """At q = 0 the UR5 lies stretched out at its shoulder's height: its wrist dips into
    the floor (the base and the shoulder, which stand on it, are exempt)."""
    plan = deplan.plan(dataclasses.replace(ur5, start=np.zeros(6)))
    assert plan.status == "start_in_collision" and "floor" in plan.message
    backend = scenario_backend(ur5)
    floor = backend.clearances(np.zeros((1, 1, 6)), ur5.world_obstacles.at(0.0))[0, 0, :, -1]
    assert floor.min() < 0 and np.isinf(floor[:2]).all()


@pytest.fixture(scope="module")
def wall_scenario(ur5):
    return dataclasses.replace(ur5, obstacles=(WALL,))


@pytest.fixture(scope="module")
def wall_plan(wall_scenario):
    return deplan.plan(wall_scenario)


@pytest.mark.slow
def test_the_wall_stands_on_the_obstacle_free_route(ur5, wall_scenario):
    free = deplan.plan(dataclasses.replace(ur5, obstacles=()))
    assert free.reached
    check = check_path(
        scenario_backend(wall_scenario), free.q, free.dt, wall_scenario.world_obstacles
    )
    assert not check.collision_free  # the box is really in the way


@pytest.mark.slow
def test_the_ur5_plans_round_a_wall(wall_scenario, wall_plan):
    assert wall_plan.status == "reached", wall_plan.message
    assert wall_plan.method == "path" and wall_plan.path_check.collision_free
    assert wall_plan.motion_check.collision_free  # the executed motion, on its own time law
    backend = scenario_backend(wall_scenario)
    trajectory = wall_plan.trajectory
    at_samples = backend.min_clearance(
        trajectory.q[:, None], wall_scenario.world_obstacles.at(trajectory.t)
    )
    assert at_samples.min() > 0.0
    assert wall_plan.floor_exempt == (0, 1) and wall_plan.floor_resting_ends == ((2, "a"),)


def test_the_wall_plan_file_records_the_box_and_the_floor_exemption(wall_plan, tmp_path):
    path = write_plan_json(wall_plan, tmp_path / "wall.json")
    doc = json.loads(path.read_text())
    box, floor = doc["obstacles"]
    assert box["shape"] == "box" and box["size"] == [0.02, 0.25, 0.30]
    assert floor["floor"] and floor["exempt_capsules"] == [0, 1]
    assert floor["resting_ends"] == [[2, "a"]]
    back = read_plan(path)
    assert back.floor_exempt == (0, 1) and back.floor_resting_ends == ((2, "a"),)


def test_whole_path_detours_go_round_a_box(wall_scenario):
    backend = scenario_backend(wall_scenario)
    problem = PathProblem.for_scenario(wall_scenario, backend, wall_scenario.start, 0)
    detours = detour_configurations(problem, np.random.default_rng(0))
    assert detours, "no detour around the box"
    reach = wall_scenario.world_obstacles.bounding_radii[0]
    ends = backend.ee_position(np.array(detours))
    assert np.all(np.linalg.norm(ends - WALL.center, axis=1) > reach)


@pytest.mark.slow
def test_a_keyframed_sphere_is_avoided_where_and_when_it_is():
    """The sphere waits 0.8 m above the obstacle-free route, drops onto it for the second
    around the moment the arm passes, and leaves.  Planned with its keyframes the arm
    avoids it; the obstacle-free plan, which knows nothing of it, meets it then."""
    scenario = deplan.load_scenario(EXAMPLES / "paper.toml")
    free = deplan.plan(dataclasses.replace(scenario, obstacles=()))
    k = len(free.ee) // 2
    t_pass, point = float(free.t[k]), free.ee[k]
    above = point + np.array([0.0, 0.0, 0.8])
    course = Keyframes(
        [0.0, t_pass - 0.5, t_pass + 0.5, t_pass + 1.5], [above, point, point, above]
    )
    keyed = dataclasses.replace(
        scenario, obstacles=(Obstacle(center=above, radius=0.1, keyframes=course),)
    )
    plan = deplan.plan(keyed)
    assert plan.status == "reached", plan.message
    backend = scenario_backend(keyed)
    spacing = float(plan.t[1] - plan.t[0])  # the executed time law's waypoint spacing
    assert check_path(backend, plan.q, spacing, keyed.world_obstacles).collision_free
    check = check_path(backend, free.q, float(free.t[1] - free.t[0]), keyed.world_obstacles)
    assert not check.collision_free
    assert t_pass - 0.5 <= check.time_of_min <= t_pass + 0.5


BOX_SCENARIO = """
[robot]
urdf = "{urdf}"
ee_frame = "ee"

[start]
q_deg = [-60.0, 30.0, 60.0]

[goal]
position = [0.70, 0.40, 0.88]

[[obstacle]]
shape = "box"
center = [0.35, 0.55, 1.0]
size = [0.1, 0.3, 0.2]
rotation_deg = [0, 10, 30]

[[obstacle]]
shape = "cylinder"
center = [0.6, 0.1, 0.6]
radius = 0.08
length = 0.3
velocity = [0.0, 0.1, 0.0]

[planner]
backend = "kernel"
method = "greedy"
max_steps = 12
seed = 3
"""


def test_a_box_plan_replays_bit_for_bit(tmp_path):
    scenario = tmp_path / "box.toml"
    scenario.write_text(BOX_SCENARIO.format(urdf=ARM_URDF.as_posix()))
    first, again = tmp_path / "first.json", tmp_path / "again.json"
    code = cli.main(["plan", str(scenario), "--out", str(first), "--quiet"])
    assert code in (0, 1)
    assert cli.main(["plan", "--replay", str(first), "--out", str(again), "--quiet"]) == code
    one, two = json.loads(first.read_text()), json.loads(again.read_text())
    assert [o["shape"] for o in one["obstacles"]] == ["box", "cylinder"]
    assert np.array_equal(np.array(one["q"]), np.array(two["q"]))
    assert one["obstacles"] == two["obstacles"]


def test_the_paper_models_see_spheres_and_refuse_other_shapes(ur5):
    """The paper's obstacle models know spheres only: they leave the floor to the final
    check, and refuse a box with a one-line message naming it."""
    cost = dataclasses.replace(ur5.options.cost, obstacle_model="paper")
    quick = ur5.with_options(cost=cost, method="greedy", max_steps=2)
    assert deplan.plan(quick).steps == 2  # the floor is on: left out of the paper's terms
    with pytest.raises(deplan.DeplanError) as caught:
        deplan.plan(dataclasses.replace(quick, obstacles=(WALL,)))
    message = str(caught.value)
    assert "obstacle 1 is a box" in message and 'obstacle_model = "clearance"' in message
