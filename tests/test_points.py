"""The point-cloud obstacle (``shape = "points"``): its compiled distances against Coal (a
``coal.Sphere`` per point) and against the brute-force minimum (the tree's culling skips
only points that cannot matter), reading it inline, from ``.npy`` and from ``.ply``
(ASCII and binary) and refusing bad clouds in one line, the plan JSON round trip, a
moving cloud seen alike by every backend, and plans round a cloud on the straight route
(greedy and the path method) that the validator passes."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import deplan
from conftest import ARM_URDF
from deplan.backends import make_backend
from deplan.errors import ScenarioError
from deplan.io.plan_file import read_plan, write_plan_json
from deplan.kernel import Kernel
from deplan.kernel.obstacles import ShapeTable
from deplan.kernel.points_distance import LEAF, PointClouds
from deplan.kernel.shape_distance import POINTS, clearances
from deplan.shape_kinds.orientation import rpy_matrix
from deplan.validate import validate
from deplan.world.coal_shapes import coal_clearance
from deplan.world.motion import Keyframes
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

#: the paper arm's blocker of tests/test_methods.py: a ball on the straight route (m)
BLOCK_CENTER = [0.3355604559680512, 0.40040679285728925, 1.2138130892537575]
START = [-1.8871938847563716, -0.7314763926534977, 0.3652608434224307]
GOAL = [0.21459986230515438, 0.7697479709188952, 0.9718516966490304]
POINT_RADIUS = 0.012


def ball_cloud(count: int, radius: float, seed: int) -> np.ndarray:
    """``count`` points on a sphere of ``radius`` (m) about the origin: a depth camera's
    view of a ball, all round."""
    d = np.random.default_rng(seed).normal(size=(count, 3))
    return radius * d / np.linalg.norm(d, axis=1)[:, None]


def scenario_text(obstacle: str, backend: str = "kernel") -> str:
    return f"""
[robot]
urdf = "{ARM_URDF}"
ee_frame = "ee"

[start]
q = {START}

[goal]
position = {GOAL}

[[obstacle]]
{obstacle}

[planner]
backend = "{backend}"
max_steps = 100
seed = 0
"""


def cloud_table(points_key: str) -> str:
    return f'shape = "points"\ncenter = {BLOCK_CENTER}\nradius = {POINT_RADIUS}\n{points_key}'


# --- distances ------------------------------------------------------------------------------


def random_world(seed: int, count: int = 150):
    rng = np.random.default_rng(seed)
    cloud = Obstacle(
        rng.uniform(-0.3, 0.3, 3),
        shape="points",
        radius=float(rng.uniform(0.005, 0.05)),
        points=rng.normal(size=(count, 3)) * 0.2,
        rotation=rpy_matrix(*rng.uniform(-np.pi, np.pi, 3)),
    )
    world = ObstacleSet.of([Obstacle([0.0, 0.0, 1.0], 0.1), cloud])
    # segments round the cloud: far, near and through it; some of zero length
    A = rng.uniform(-0.6, 0.6, (60, 3))
    B = A + rng.normal(size=(60, 3)) * 0.25
    B[::7] = A[::7]
    return world, A, B, rng.uniform(0.01, 0.08, 60)


@pytest.mark.parametrize("seed", range(4))
def test_capsule_cloud_clearances_match_coal_spheres(seed):
    world, A, B, r = random_world(seed)
    table = clearances(A, B, r, world.kinds, world.centers, world.rotations, world.dims,
                       PointClouds.of(world))  # fmt: skip
    coal = [
        coal_clearance(
            A[c],
            B[c],
            r[c],
            POINTS,
            world.centers[1],
            world.rotations[1],
            world.dims[1],
            points=world.cloud(1),
        )  # fmt: skip
        for c in range(len(A))
    ]
    np.testing.assert_allclose(table[:, 1], coal, rtol=0, atol=1e-9)
    assert (table[:, 1] < 0).any() and (table[:, 1] > 0.05).any()  # penetrating and far


def one_leaf(world: ObstacleSet) -> PointClouds:
    """The clouds' trees with every point in one leaf: the brute-force loop."""
    return PointClouds.build(world.kinds == POINTS, world.points, world.point_start,
                             leaf=len(world.points) + 1)  # fmt: skip


@pytest.mark.parametrize("seed", range(3))
def test_the_culled_clearance_is_the_brute_force_one_bit_for_bit(seed):
    world, A, B, r = random_world(seed, count=2_000)
    args = (A, B, r, world.kinds, world.centers, world.rotations, world.dims)
    culled, brute = clearances(*args, PointClouds.of(world)), clearances(*args, one_leaf(world))
    assert np.array_equal(culled, brute)
    tree = PointClouds.of(world)
    assert len(tree.rho) > 2_000 / LEAF  # a real tree


def test_the_fused_minimum_and_its_cull_by_the_other_pairs_are_exact(arm):
    """The kernel's fused minimum (the cloud searched only below the other pairs' best) is
    the brute-force minimum bit for bit, and so is its boolean with a margin."""
    kernel = Kernel.for_robot(arm)
    rng = np.random.default_rng(5)
    cloud = Obstacle(BLOCK_CENTER, shape="points", radius=POINT_RADIUS,
                     points=ball_cloud(3_000, 0.2, 1))  # fmt: skip
    world = ObstacleSet.of([Obstacle([0.3, 0.0, 0.9], 0.1), cloud])
    checked = np.ones((len(arm.capsules), 2), dtype=bool)
    Q = rng.uniform(-np.pi, np.pi, (400, 3))
    base = (world.kinds, world.rotations, world.dims, checked, None)
    fast = kernel.min_clearance(Q, world.centers, ShapeTable(*base, PointClouds.of(world)))
    slow = kernel.min_clearance(Q, world.centers, ShapeTable(*base, one_leaf(world)))
    assert np.array_equal(fast, slow)
    assert (fast < 0.05).any() and (fast > 0.05).any()
    table = kernel.obstacle_clearance(Q, world.centers, ShapeTable(*base, PointClouds.of(world)))
    own = np.minimum(table.min(axis=(1, 2)), kernel.self_clearance(Q).min(axis=1, initial=np.inf))
    assert np.array_equal(fast, own)


# --- reading --------------------------------------------------------------------------------


def write_ply(path, points: np.ndarray, binary: bool) -> None:
    head = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0",
            f"element vertex {len(points)}", "property float x", "property float y",
            "property float z", "property uchar intensity", "element face 0",
            "property list uchar int vertex_indices", "end_header"]  # fmt: skip
    text = "\n".join(head) + "\n"
    if binary:
        rows = np.zeros(len(points), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("i", "u1")])
        rows["x"], rows["y"], rows["z"] = points.T
        path.write_bytes(text.encode() + rows.tobytes())
    else:
        path.write_text(text + "".join(f"{x} {y} {z} 7\n" for x, y, z in points))


def test_inline_npy_and_ply_clouds_read_the_same_points(write_scenario, tmp_path):
    points = ball_cloud(50, 0.075, 2).astype(np.float32).astype(float)  # exact in a PLY float
    np.save(tmp_path / "cloud.npy", points)
    write_ply(tmp_path / "ascii.ply", points, binary=False)
    write_ply(tmp_path / "binary.ply", points, binary=True)
    inline = f"points = {points.tolist()}"
    read = {}
    files = {"npy": "cloud.npy", "ascii": "ascii.ply", "binary": "binary.ply"}
    keys = {"inline": inline, **{k: f'points_file = "{v}"' for k, v in files.items()}}
    for name, key in keys.items():
        scenario = deplan.load_scenario(write_scenario(scenario_text(cloud_table(key))))
        (cloud,) = scenario.obstacles
        assert cloud.shape == "points" and cloud.radius == POINT_RADIUS
        read[name] = cloud.cloud
    for name, cloud in read.items():
        np.testing.assert_array_equal(cloud, points, err_msg=name)


BAD = [
    ("missing file", 'points_file = "nowhere.npy"', "points_file = "),
    ("missing file words", 'points_file = "nowhere.npy"', "no such file"),
    ("wrong shape", 'points_file = "flat.npy"', "an array of shape (4, 2)"),
    (
        "nan in a file",
        'points_file = "nan.npy"',
        "points_file[2] = [nan, 0.0, 0.0]: expected finite",
    ),
    (
        "nan inline",
        "points = [[0, 0, 0], [nan, 1, 2]]",
        "points[1] = [nan, 1.0, 2.0]: expected finite",
    ),
    ("empty", "points = []", "expected a list of [x, y, z] points (m), at least one"),
    ("short point", "points = [[0, 0]]", "expected a list of [x, y, z] points"),
    ("not a ply", 'points_file = "fake.ply"', "is not a PLY file"),
    ("text suffix", 'points_file = "cloud.txt"', "expected .npy or .ply"),
    ("both", 'points = [[0, 0, 0]]\npoints_file = "cloud.npy"', "needs 'radius' (m) and 'points'"),
]


@pytest.mark.parametrize("what, key, message", BAD, ids=[b[0] for b in BAD])
def test_bad_clouds_are_refused_in_one_line_naming_the_obstacle(write_scenario, tmp_path, what,
                                                                 key, message):  # fmt: skip
    np.save(tmp_path / "flat.npy", np.zeros((4, 2)))
    np.save(tmp_path / "nan.npy", np.array([[0, 0, 0], [1, 1, 1], [np.nan, 0, 0]]))
    np.save(tmp_path / "cloud.npy", np.zeros((3, 3)))
    (tmp_path / "fake.ply").write_text("not a ply\n")
    (tmp_path / "cloud.txt").write_text("0 0 0\n")
    with pytest.raises(ScenarioError) as info:
        deplan.load_scenario(write_scenario(scenario_text(cloud_table(key))))
    words = str(info.value)
    assert message in words and "[obstacle 1]" in words and "\n" not in words


@pytest.mark.parametrize("radius", ["0", "-0.01", "nan"])
def test_a_cloud_radius_must_be_positive(write_scenario, radius):
    table = f'shape = "points"\ncenter = [0, 0, 1]\nradius = {radius}\npoints = [[0, 0, 0]]'
    with pytest.raises(ScenarioError, match=r"\[obstacle 1\] radius = .*expected a .*number"):
        deplan.load_scenario(write_scenario(scenario_text(table)))


def test_points_mean_nothing_for_a_sphere(write_scenario):
    with pytest.raises(ScenarioError, match="points does not belong to a sphere"):
        deplan.load_scenario(write_scenario(scenario_text("radius = 0.1\ncenter = [0, 0, 1]\n"
                                                          "points = [[0, 0, 0]]")))  # fmt: skip


# --- moving clouds, every backend -------------------------------------------------------------


def moving_world():
    course = Keyframes([0.0, 1.0, 2.0], [BLOCK_CENTER, [0.3, 0.2, 1.0], [0.0, 0.5, 1.1]])
    cloud = Obstacle(shape="points", radius=POINT_RADIUS, points=ball_cloud(120, 0.08, 3),
                     keyframes=course, rotation=rpy_matrix(0.2, 0.4, -0.3))  # fmt: skip
    drift = Obstacle([0.2, -0.3, 0.8], shape="points", radius=0.02, velocity=[0.0, 0.2, 0.0],
                     points=ball_cloud(40, 0.05, 4))  # fmt: skip
    return ObstacleSet.of([cloud, drift, Obstacle([0.0, 0.4, 0.5], 0.05)])


@pytest.mark.parametrize("backend", ["analytic", "pinocchio"])
def test_every_backend_sees_a_moving_cloud_as_the_kernel_does(arm, backend):
    world = moving_world()
    times = np.array([0.0, 0.5, 1.3, 2.5])
    Q = np.random.default_rng(6).uniform(-np.pi, np.pi, (len(times), 25, 3))
    centers = world.at(times)
    kernel = make_backend("kernel", arm, world)
    other = make_backend(backend, arm, world)
    np.testing.assert_allclose(other.clearances(Q, centers), kernel.clearances(Q, centers),
                               rtol=0, atol=1e-9)  # fmt: skip
    np.testing.assert_allclose(other.min_clearance(Q, centers), kernel.min_clearance(Q, centers),
                               rtol=0, atol=1e-9)  # fmt: skip
    # the cloud moved as a whole: the same as a static cloud where it is at t = 1.3 s
    at = dataclasses.replace(world.subset(np.array([True, False, False])))
    still = ObstacleSet.of([Obstacle(centers[2, 0], shape="points", radius=POINT_RADIUS,
                                     points=at.cloud(0), rotation=at.rotations[0])])  # fmt: skip
    np.testing.assert_array_equal(
        make_backend("kernel", arm, still).clearances(Q[2:3], still.centers)[..., 0],
        kernel.clearances(Q[2:3], centers[2:3])[..., 0],
    )


# --- plans ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def blocked(tmp_path_factory):
    folder = tmp_path_factory.mktemp("points")
    np.save(folder / "ball.npy", ball_cloud(300, 0.075, 0))
    path = folder / "blocked.toml"
    path.write_text(scenario_text(cloud_table('points_file = "ball.npy"')))
    return deplan.load_scenario(path)


def test_the_cloud_stands_on_the_straight_route(blocked):
    (cloud,) = blocked.obstacles
    a = make_backend("kernel", blocked.robot, blocked.obstacle_set).ee_position(np.array([START]))[
        0
    ]
    b = np.asarray(GOAL)
    u = np.clip((cloud.cloud + cloud.center - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    gaps = np.linalg.norm(cloud.cloud + cloud.center - (a + u[:, None] * (b - a)), axis=1)
    assert gaps.min() < POINT_RADIUS


@pytest.mark.slow
def test_greedy_steps_round_a_cloud_and_the_validator_agrees(blocked):
    plan = deplan.plan(blocked.with_options(method="greedy", max_steps=30))
    assert len(plan.q) == 31  # 30 steps taken, none into the cloud
    report = validate(plan)
    assert report.checks["collision_free"] and not report.collisions
    assert report.min_clearance_m > 0


@pytest.mark.slow
def test_the_path_method_gets_round_a_cloud_and_the_validator_agrees(blocked):
    path = dataclasses.replace(blocked.options.path, population=16, generations=10, restarts=0)
    plan = deplan.plan(blocked.with_options(method="path", path=path))
    assert plan.status == "reached" and plan.method == "path", plan.message
    assert plan.motion_check.collision_free
    report = validate(plan)
    assert report.valid, report.problems
    assert report.min_clearance_m > 0


def test_a_cloud_plan_round_trips_through_plan_json(blocked, tmp_path):
    plan = deplan.plan(blocked.with_options(method="greedy", max_steps=3))
    path = write_plan_json(plan, tmp_path / "plan.json")
    (entry,) = json.loads(path.read_text())["obstacles"]
    assert entry["shape"] == "points" and len(entry["points"]) == 300
    back = read_plan(path)
    for key in ("centers", "kinds", "dims", "rotations", "points", "point_start"):
        assert np.array_equal(getattr(back.obstacles, key), getattr(plan.obstacles, key)), key


# --- the viewer -------------------------------------------------------------------------------


def test_the_viewer_draws_a_cloud_as_its_points(blocked, tmp_path):
    from test_viewer_html import decoded_commands
    from test_viewer_shapes import _points

    from deplan.viewer import offline

    plan = deplan.plan(blocked.with_options(method="greedy", max_steps=3))
    plan_file = read_plan(write_plan_json(plan, tmp_path / "plan.json"))
    commands = decoded_commands(offline.plan_html(plan_file))
    drawn = {c["path"]: c["object"] for c in commands if c["type"] == "set_object"}
    (path,) = [p for p in drawn if p.endswith("obstacles/0/normal")]
    obj = drawn[path]
    assert obj["object"]["type"] == "Points"
    assert obj["materials"][0]["type"] == "PointsMaterial"
    assert obj["materials"][0]["size"] == pytest.approx(2 * POINT_RADIUS)
    (cloud,) = blocked.obstacles
    np.testing.assert_allclose(_points(obj["geometries"][0]), cloud.cloud, atol=1e-6)
    assert any(p.endswith("obstacles/0/warning") for p in drawn)


def test_the_validator_finds_a_cloud_a_plan_runs_into(blocked):
    """An obstacle-free plan with a cloud put round where its end effector ends: Coal's
    spheres, not the kernel, find the collision at the end, named by the cloud's label."""
    free = dataclasses.replace(blocked, obstacles=()).with_options(method="greedy", max_steps=10)
    free = deplan.plan(free)
    end = make_backend("kernel", blocked.robot, ObstacleSet.of([])).ee_position(free.q[-1:])[0]
    at_goal = Obstacle(end, shape="points", radius=0.02, points=ball_cloud(200, 0.03, 8))
    into = dataclasses.replace(
        free,
        obstacles=ObstacleSet.of([at_goal]),
        scenario=dataclasses.replace(blocked, obstacles=(at_goal,)),
    )
    report = validate(into)
    assert not report.checks["collision_free"] and report.min_clearance_m < 0
    assert any("points obstacle 1" in pair for c in report.collisions for pair in c.pairs)


def test_greedy_among_a_moving_cloud_is_collision_free_for_the_validator(tmp_path):
    np.save(tmp_path / "ball.npy", ball_cloud(150, 0.06, 9))
    table = (
        f'shape = "points"\ncenter = {BLOCK_CENTER}\nradius = {POINT_RADIUS}\n'
        'points_file = "ball.npy"\nvelocity = [-0.05, -0.1, 0.0]'
    )
    path = tmp_path / "moving.toml"
    path.write_text(scenario_text(table))
    scenario = deplan.load_scenario(path)
    assert scenario.obstacles[0].moves
    plan = deplan.plan(scenario.with_options(method="greedy", max_steps=20))
    report = validate(plan)
    assert report.checks["collision_free"] and report.min_clearance_m > 0
