"""Scenario files with boxes, capsules, cylinders, planes, keyframes and the floor; their
round trip through TOML and the plan JSON (``deplan.plan/2``, and ``/1`` still read)."""

from __future__ import annotations

import copy
import dataclasses
import json
import math

import numpy as np
import pytest
import tomllib
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fuzz import _mutate, check_from_dict

import deplan
from conftest import EXAMPLES
from deplan.config.scenario import scenario_of_plan
from deplan.config.scenario_writer import scenario_to_dict, write_scenario
from deplan.errors import PlanFileError, ScenarioError, UnsupportedShapeError
from deplan.io.plan_file import FORMAT, read_plan, write_plan_json
from deplan.world import shapes
from deplan.world.obstacles import CUBE_TO_SPHERE

HEAD = """
[robot]
{robot}

[start]
q_deg = [-60.0, 30.0, 60.0]

[goal]
position = [0.70, 0.40, 0.88]
"""
BY_FILE = 'urdf = "{urdf}"\nee_frame = "ee"'
BY_NAME = 'name = "arm3dof"'
WORLD = """
[world]
floor = true
floor_height = -0.01

[[obstacle]]                       # a table top, static
shape = "box"
center = [0.5, 0.0, -0.02]
size = [0.8, 1.2, 0.04]
rotation_deg = [0, 0, 15]

[[obstacle]]                       # a forearm sweeping in, then stopping
shape = "capsule"
radius = 0.05
length = 0.30
keyframes = { t = [0.0, 1.0, 2.5], center = [[0.9, 0.6, 0.4], [0.6, 0.2, 0.4], [0.6, 0.2, 0.4]] }

[[obstacle]]                       # the paper's kind, unchanged syntax
center = [0.4, -0.3, 0.7]
radius = 0.08
velocity = [0.0, 0.15, 0.0]

[[obstacle]]
shape = "plane"
center = [0, 0, -1]
normal = [0, 0, 1]

[[obstacle]]
shape = "cylinder"
center = [1.0, 1.0, 0.5]
radius = 0.1
length = 0.4
quaternion = [0.5, 0.5, 0.5, 0.5]
velocity = [0.0, 0.0, 0.1]

[[obstacle]]
center = [0.0, 1.0, 1.2]
cube_edge = 0.2
"""
ARRAYS = (
    "centers", "velocities", "kinds", "dims", "rotations", "key_t", "key_centers",
    "key_count", "is_floor",
)  # fmt: skip


def text(obstacles: str = "", robot: str = BY_FILE) -> str:
    return HEAD.replace("{robot}", robot) + obstacles


def assert_same_arrays(a, b):
    for key in ARRAYS:
        assert np.array_equal(getattr(a, key), getattr(b, key)), key


@pytest.fixture
def shapes_scenario(write_scenario):
    return deplan.load_scenario(write_scenario(text(WORLD, BY_NAME), name="shapes.toml"))


# --- reading --------------------------------------------------------------------------------


def test_every_shape_and_motion_is_read(shapes_scenario):
    box, capsule, sphere, plane, cylinder, cube = shapes_scenario.obstacles
    assert [o.shape for o in shapes_scenario.obstacles] == [
        "box", "capsule", "sphere", "plane", "cylinder", "sphere"
    ]  # fmt: skip
    np.testing.assert_array_equal(box.size, [0.8, 1.2, 0.04])
    np.testing.assert_allclose(box.rotation, shapes.rpy_matrix(0, 0, math.radians(15)))
    assert not box.moves
    assert (capsule.radius, capsule.length) == (0.05, 0.3)
    np.testing.assert_array_equal(capsule.center, [0.9, 0.6, 0.4])
    np.testing.assert_array_equal(capsule.keyframes.t, [0.0, 1.0, 2.5])
    np.testing.assert_array_equal(sphere.velocity, [0.0, 0.15, 0.0])
    np.testing.assert_array_equal(plane.normal, [0, 0, 1])
    np.testing.assert_allclose(cylinder.rotation, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15)
    assert cube.radius == CUBE_TO_SPHERE * 0.2  # the paper's circumsphere
    assert shapes_scenario.world == deplan.world.World(floor=True, floor_height=-0.01)


def test_world_obstacles_append_the_floor(shapes_scenario):
    own, world = shapes_scenario.obstacle_set, shapes_scenario.world_obstacles
    assert len(own) == 6 and not own.is_floor.any()
    assert len(world) == 7 and world.is_floor.tolist() == [False] * 6 + [True]
    np.testing.assert_array_equal(world.centers[-1], [0, 0, -0.01])
    with pytest.raises(UnsupportedShapeError, match="obstacle 1 is a box"):
        _ = own.radii


def test_center_may_be_given_with_keyframes_when_it_is_the_first_key(write_scenario):
    obstacle = """
[[obstacle]]
radius = 0.1
center = [0.0, 0.0, 1.0]
keyframes = { t = [0, 2], center = [[0.0, 0.0, 1.0], [0.0, 1.0, 1.0]] }
"""
    scenario = deplan.load_scenario(write_scenario(text(obstacle)))
    np.testing.assert_allclose(scenario.obstacle_set.at(1.0)[0, 0], [0.0, 0.5, 1.0])


@pytest.mark.parametrize(
    "robot, world, floor",
    [
        (BY_FILE, "", False),  # a user's URDF: its mounting is unknown
        (BY_NAME, "", True),  # a known arm stands on the floor
        (BY_NAME, "[world]\nfloor = false", False),
        (BY_FILE, "[world]\nfloor = true", True),
    ],
)
def test_the_floor_defaults_by_how_the_robot_is_loaded(write_scenario, robot, world, floor):
    scenario = deplan.load_scenario(write_scenario(text(world, robot)))
    assert scenario.world.floor is floor and scenario.world.floor_height == 0.0
    assert len(scenario.world_obstacles) == int(floor)


def test_a_scenario_built_directly_gets_the_default_world(paper_scenario, known_arms):
    assert paper_scenario.world.floor is False  # examples/paper.toml loads a URDF file
    built = dataclasses.replace(paper_scenario, robot=known_arms("arm3dof"), world=None)
    assert built.world.floor is True
    with pytest.raises(ScenarioError, match=r"\[world\] floor_height = 0\.5: the floor would"):
        dataclasses.replace(built, world=deplan.world.World(True, 0.5))


BOX = '[[obstacle]]\nshape = "box"\ncenter = [0, 0, 0]\nsize = [1, 1, 1]\n'
SPHERE = "[[obstacle]]\ncenter = [0, 0, 0]\nradius = 0.1\n"
KEYED = "[[obstacle]]\nradius = 0.1\nkeyframes = { t = %s, center = %s }\n"
BAD = [
    # (what, obstacles / world, message fragment)
    ("unknown shape", BOX.replace('"box"', '"boxx"'), "shape = 'boxx': expected one of 'sphere'"),
    ("did you mean", BOX.replace('"box"', '"cylindre"'), "(did you mean 'cylinder'?)"),
    ("shape not a string", BOX.replace('"box"', "3"), "shape = 3: expected one of"),
    ("box without size", BOX.replace("size = [1, 1, 1]", ""), "a box needs 'size'"),
    (
        "zero edge",
        BOX.replace("[1, 1, 1]", "[1, 0, 1]"),
        "size = [1, 0, 1]: expected 3 numbers > 0",
    ),
    ("short size", BOX.replace("[1, 1, 1]", "[1, 1]"), "size has 2 values; expected 3"),
    (
        "capsule without length",
        '[[obstacle]]\nshape = "capsule"\ncenter = [0, 0, 0]\nradius = 0.1',
        "a capsule needs 'radius' (m) and 'length'",
    ),
    (
        "negative length",
        '[[obstacle]]\nshape = "cylinder"\ncenter = [0, 0, 0]\nradius = 0.1\nlength = -1',
        "length = -1: expected a number > 0 (m)",
    ),
    (
        "zero radius",
        '[[obstacle]]\nshape = "capsule"\ncenter = [0, 0, 0]\nradius = 0\nlength = 1',
        "radius = 0: expected a number > 0 (m)",
    ),
    (
        "zero normal",
        '[[obstacle]]\nshape = "plane"\ncenter = [0, 0, 0]\nnormal = [0, 0, 0]',
        "normal = [0.0, 0.0, 0.0]: expected a non-zero vector",
    ),
    ("plane without normal", '[[obstacle]]\nshape = "plane"\ncenter = [0, 0, 0]', "needs 'normal'"),
    (
        "rotated plane",
        '[[obstacle]]\nshape = "plane"\ncenter = [0, 0, 0]\nnormal = [0, 0, 1]\n'
        "rotation_deg = [1, 0, 0]",
        "rotation_deg: a plane takes no rotation",
    ),
    (
        "non-unit quaternion",
        BOX + "quaternion = [0, 0, 0.1, 0.9]",
        "quaternion = [0, 0, 0.1, 0.9]: its length is 0.905538514; expected a unit quaternion",
    ),
    ("zero quaternion", BOX + "quaternion = [0, 0, 0, 0]", "its length is 0; expected a unit"),
    (
        "both rotation keys",
        BOX + "quaternion = [0, 0, 0, 1]\nrotation_deg = [0, 0, 10]",
        "gives 'rotation_deg' and 'quaternion'; expected at most one of",
    ),
    (
        "short rpy",
        BOX + "rotation_deg = [0, 10]",
        "rotation_deg has 2 values; expected 3 (degrees)",
    ),
    (
        "not a rotation",
        BOX + "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 2]]",
        "expected an orthonormal matrix",
    ),
    (
        "a reflection",
        BOX + "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]",
        "not a reflection",
    ),
    (
        "rotated sphere",
        SPHERE + "rotation_deg = [0, 0, 10]",
        "rotation_deg means nothing for a sphere",
    ),
    ("size on a sphere", SPHERE + "size = [1, 1, 1]", "size does not belong to a sphere"),
    ("normal on a box", BOX + "normal = [0, 0, 1]", "normal does not belong to a box"),
    ("cube_edge on a box", BOX + "cube_edge = 0.1", "cube_edge is the paper's sphere round a cube"),
    (
        "keys not from 0",
        KEYED % ("[0.5, 1]", "[[0, 0, 0], [1, 0, 0]]"),
        "first time to be exactly 0",
    ),
    (
        "keys not increasing",
        KEYED % ("[0, 2, 1]", "[[0, 0, 0], [1, 0, 0], [1, 0, 0]]"),
        "keyframes.t = [0, 2, 1]: expected strictly increasing times (s); t[2] = 1",
    ),
    ("one key", KEYED % ("[0]", "[[0, 0, 0]]"), "keyframes.t = [0]: expected at least 2 keys"),
    (
        "too few centres",
        KEYED % ("[0, 1, 2]", "[[0, 0, 0], [1, 0, 0]]"),
        "keyframes.center has 2 entries; expected 3",
    ),
    (
        "short centre",
        KEYED % ("[0, 1]", "[[0, 0, 0], [1, 0]]"),
        "keyframes.center[1] = [1, 0]: expected a list of 3 numbers (m)",
    ),
    (
        "too fast a segment",
        KEYED % ("[0, 0.01]", "[[0, 0, 0], [2, 0, 0]]"),
        "keyframes: a speed of 200 m/s between t = 0 and 0.01 s; expected at most 100 m/s",
    ),
    (
        "keyframes and velocity",
        KEYED % ("[0, 1]", "[[0, 0, 0], [1, 0, 0]]") + "velocity = [0, 0, 0]",
        "gives both 'velocity' and 'keyframes'; expected one motion",
    ),
    (
        "centre not the first key",
        KEYED % ("[0, 1]", "[[0, 0, 0], [1, 0, 0]]") + "center = [0, 0, 1]",
        "center = [0.0, 0.0, 1.0]: expected keyframes.center[0] = [0.0, 0.0, 0.0]",
    ),
    ("keyframes not a table", "[[obstacle]]\nradius = 0.1\nkeyframes = [0, 1]", "must be a table"),
    (
        "keyframes without centres",
        "[[obstacle]]\nradius = 0.1\nkeyframes = { t = [0, 1] }",
        "[obstacle 1.keyframes] is missing 'center'",
    ),
    ("no centre, no keyframes", "[[obstacle]]\nradius = 0.1", "[obstacle 1] is missing 'center'"),
    (
        "floor above the base",
        "[world]\nfloor = true\nfloor_height = 0.2",
        "[world] floor_height = 0.2: the floor would be above the robot's base (its root "
        "frame, at z = 0 m); expected at most 0 (m)",
    ),
    (
        "floor height without a floor",
        "[world]\nfloor = false\nfloor_height = -0.2",
        "[world] floor_height = -0.2 with floor = false: expected floor = true",
    ),
    ("floor not a boolean", "[world]\nfloor = 1", "[world] floor = 1: expected true or false"),
    ("unknown world key", "[world]\nground = true", "[world] has unknown key(s) 'ground'"),
]


@pytest.mark.parametrize("what, extra, message", BAD, ids=[b[0] for b in BAD])
def test_bad_shapes_motions_and_worlds_are_refused_clearly(write_scenario, what, extra, message):
    with pytest.raises(ScenarioError) as info:
        deplan.load_scenario(write_scenario(text(extra)))
    words = str(info.value)
    assert message in words and "\n" not in words
    if "[[obstacle]]" in extra:
        assert "[obstacle 1]" in words or "[obstacle 1." in words


# --- writing back ---------------------------------------------------------------------------


def test_scenario_toml_scenario_round_trips_bit_for_bit(shapes_scenario, tmp_path):
    again = deplan.load_scenario(write_scenario(shapes_scenario, tmp_path / "again.toml"))
    assert again.world == shapes_scenario.world
    assert_same_arrays(again.world_obstacles, shapes_scenario.world_obstacles)
    for a, b in zip(again.obstacles, shapes_scenario.obstacles):
        assert a.shape == b.shape and a.radius == b.radius and a.length == b.length
        assert (a.keyframes is None) == (b.keyframes is None)


def test_the_written_tables_keep_the_paper_form_for_spheres(shapes_scenario, tmp_path):
    tables = scenario_to_dict(shapes_scenario, tmp_path)
    assert tables["world"] == {"floor": True, "floor_height": -0.01}
    box, capsule, sphere, plane, cylinder, _ = tables["obstacle"]
    assert sphere == {"center": [0.4, -0.3, 0.7], "velocity": [0.0, 0.15, 0.0], "radius": 0.08}
    assert set(box) == {"shape", "center", "size", "rotation"}  # static: no velocity
    assert set(capsule) == {"shape", "radius", "length", "keyframes"}  # centre: the first key
    assert plane == {"shape": "plane", "center": [0.0, 0.0, -1.0], "normal": [0.0, 0.0, 1.0]}
    assert cylinder["velocity"] == [0.0, 0.0, 0.1]


def test_a_world_without_a_floor_is_written_without_a_height(paper_scenario, tmp_path):
    assert scenario_to_dict(paper_scenario, tmp_path)["world"] == {"floor": False}


# --- the plan JSON --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sphere_plan():
    scenario = deplan.load_scenario(EXAMPLES / "paper.toml")
    return deplan.plan(scenario.with_options(method="greedy", max_steps=1))


def shapes_plan(sphere_plan, scenario):
    """A plan whose scenario and obstacles are ``scenario``'s (the path is the sphere plan's:
    the planner does not take other shapes yet)."""
    return dataclasses.replace(sphere_plan, obstacles=scenario.obstacle_set, scenario=scenario)


def test_plan_json_2_writes_shapes_motions_and_the_floor(sphere_plan, shapes_scenario, tmp_path):
    path = write_plan_json(shapes_plan(sphere_plan, shapes_scenario), tmp_path / "plan.json")
    doc = json.loads(path.read_text())
    assert doc["format"] == FORMAT == "deplan.plan/2"
    box, capsule, sphere, plane, cylinder, cube, floor = doc["obstacles"]
    assert box["shape"] == "box" and box["size"] == [0.8, 1.2, 0.04] and "velocity" in box
    assert np.array(box["rotation"]) == pytest.approx(shapes.rpy_matrix(0, 0, math.radians(15)))
    assert capsule["keyframes"]["t"] == [0.0, 1.0, 2.5] and "velocity" not in capsule
    assert capsule["center"] == [0.9, 0.6, 0.4] and capsule["length"] == 0.3
    assert sphere == {
        "shape": "sphere", "center": [0.4, -0.3, 0.7], "radius": 0.08, "velocity": [0.0, 0.15, 0.0]
    }  # fmt: skip
    assert plane["normal"] == [0.0, 0.0, 1.0] and "rotation" not in plane
    assert "rotation" in cylinder and "rotation" not in cube
    assert floor == {
        "shape": "plane", "center": [0.0, 0.0, -0.01], "normal": [0.0, 0.0, 1.0],
        "velocity": [0.0, 0.0, 0.0], "floor": True,
        "exempt_capsules": [0], "resting_ends": [],  # the paper arm's column stands on it
    }  # fmt: skip
    assert doc["scenario"]["world"] == {"floor": True, "floor_height": -0.01}


def test_plan_json_2_reads_back_bit_for_bit(sphere_plan, shapes_scenario, tmp_path):
    path = write_plan_json(shapes_plan(sphere_plan, shapes_scenario), tmp_path / "plan.json")
    back = read_plan(path)
    assert_same_arrays(back.obstacles, shapes_scenario.obstacle_set)
    assert_same_arrays(back.world_obstacles, shapes_scenario.world_obstacles)
    assert back.floor_height == -0.01
    replayed = scenario_of_plan(json.loads(path.read_text()), path)
    assert replayed.world == shapes_scenario.world
    assert_same_arrays(replayed.world_obstacles, shapes_scenario.world_obstacles)


def test_a_sphere_plan_without_a_floor_reads_as_before(sphere_plan, tmp_path):
    back = read_plan(write_plan_json(sphere_plan, tmp_path / "plan.json"))
    assert back.floor_height is None and back.world_obstacles is back.obstacles
    np.testing.assert_array_equal(back.obstacles.radii, sphere_plan.obstacles.radii)


def test_a_plan_1_document_still_reads(sphere_plan, tmp_path):
    doc = json.loads(write_plan_json(sphere_plan, tmp_path / "plan.json").read_text())
    doc["format"] = "deplan.plan/1"
    doc["obstacles"] = [
        {"center": c.tolist(), "radius": float(r), "velocity": v.tolist()}
        for c, r, v in zip(
            sphere_plan.obstacles.centers,
            sphere_plan.obstacles.radii,
            sphere_plan.obstacles.velocities,
        )
    ]
    (tmp_path / "old.json").write_text(json.dumps(doc))
    back = read_plan(tmp_path / "old.json")
    assert_same_arrays(back.obstacles, sphere_plan.obstacles)
    doc["obstacles"][0]["radius"] = "big"
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(PlanFileError, match="'obstacles.radius' is not numeric"):
        read_plan(tmp_path / "bad.json")


@pytest.mark.parametrize(
    "change, words",
    [
        ({"shape": "ball"}, "obstacles[0] shape = 'ball': expected one of"),
        ({"size": [1, 1, 1]}, "obstacles[0] size = [1, 1, 1]: means nothing for a sphere"),
        ({"radius": -1}, "obstacles[0] radius = -1: expected a finite number > 0"),
        ({"keyframes": {"t": [0, 1], "center": [[0, 0, 0]]}}, "obstacles[0] keyframes.center"),
        ({"keyframes": [0, 1]}, "obstacles[0] keyframes = [0, 1]: expected an object"),
        ({"floor": True}, "obstacles[0] has floor = true but is a sphere; expected a plane"),
        ({"floor": "yes"}, "obstacles[0] floor = 'yes': expected true or false"),
    ],
)
def test_bad_plan_2_obstacles_are_refused_naming_them(sphere_plan, tmp_path, change, words):
    doc = json.loads(write_plan_json(sphere_plan, tmp_path / "plan.json").read_text())
    doc["obstacles"][0].update(change)
    if "keyframes" in change:
        del doc["obstacles"][0]["velocity"]
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(PlanFileError) as info:
        read_plan(tmp_path / "bad.json")
    assert words in str(info.value) and "\n" not in str(info.value)


# --- fuzzing the new keys -------------------------------------------------------------------


@settings(
    max_examples=60,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(st.data())
def test_malformed_shape_tables_give_a_scenario_or_one_line_errors(data):
    scenario = copy.deepcopy(FUZZ_BASE)
    for _ in range(data.draw(st.integers(1, 3))):
        _mutate(scenario, data.draw)
    check_from_dict(scenario)


FUZZ_BASE = tomllib.loads(text(WORLD, BY_NAME))
