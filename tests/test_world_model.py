"""The world model: shapes, rotations, motions (keyframes), the obstacle arrays, the floor."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from deplan import geometry
from deplan.errors import ObstacleError, ScenarioError, UnsupportedShapeError
from deplan.world import World, shapes
from deplan.world.motion import MAX_SPEED, Keyframes, keyframe_centers
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

COURSE = Keyframes([0.0, 1.0, 2.5], [[0.9, 0.6, 0.4], [0.6, 0.2, 0.4], [0.6, 0.2, 0.4]])
#: the cyclic permutation x -> y -> z -> x: a turn of 120 degrees about (1, 1, 1)
CYCLE = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def mixed() -> list[Obstacle]:
    """One obstacle of each shape and motion."""
    return [
        Obstacle([0.4, -0.3, 0.7], 0.08, [0.0, 0.15, 0.0]),
        Obstacle([0.5, 0.0, -0.02], shape="box", size=[0.8, 1.2, 0.04]),
        Obstacle(shape="capsule", radius=0.05, length=0.3, keyframes=COURSE),
        Obstacle([0, 0, 1], shape="cylinder", radius=0.1, length=0.4, rotation=CYCLE),
        Obstacle([0, 0, 0.2], shape="plane", normal=[0, 0, 3]),
    ]


# --- keyframes ------------------------------------------------------------------------------


def test_keyframes_give_the_keys_exactly_and_interpolate_linearly_between_them():
    np.testing.assert_array_equal(COURSE.at(COURSE.t), COURSE.center)
    np.testing.assert_allclose(COURSE.at(0.5)[0], [0.75, 0.4, 0.4], atol=1e-15)
    np.testing.assert_allclose(COURSE.at(0.25)[0], [0.825, 0.5, 0.4], atol=1e-15)


def test_keyframes_hold_the_last_key_after_it_and_the_first_before_zero():
    np.testing.assert_array_equal(COURSE.at([2.5, 3.0, 1e6]), np.tile(COURSE.center[-1], (3, 1)))
    np.testing.assert_array_equal(COURSE.at(-1.0)[0], COURSE.center[0])


def test_keyframe_speed_bound_is_the_fastest_segment():
    assert COURSE.max_speed == pytest.approx(0.5)  # |(-0.3, -0.4, 0)| / 1 s
    assert COURSE.duration == 2.5 and COURSE.count == 3
    slow_then_fast = Keyframes([0, 2, 3], [[0, 0, 0], [1, 0, 0], [1, 3, 4]])
    assert slow_then_fast.max_speed == pytest.approx(5.0)


@pytest.mark.parametrize(
    "t, center, words",
    [
        ([0.5, 1.0], [[0, 0, 0], [1, 0, 0]], "keyframes.t = [0.5, 1.0]: expected the first time"),
        ([0, 1, 1], [[0, 0, 0]] * 3, "expected strictly increasing times (s); t[2] = 1"),
        ([0, 2, 1], [[0, 0, 0]] * 3, "t[2] = 1 is not after t[1] = 2"),
        ([0], [[0, 0, 0]], "expected at least 2 keys"),
        ([0, 1], [[0, 0, 0]], "keyframes.center has 1 entries; expected 2"),
        ([0, 1], [[0, 0, 0], [0, 0]], "keyframes.center[1] = [0, 0]: expected a list of 3"),
        ([0, math.nan], [[0, 0, 0]] * 2, "expected finite times"),
        ([0, 1], [[0, 0, 0], [0, math.inf, 0]], "keyframes.center = "),
        ("soon", [[0, 0, 0]] * 2, "keyframes.t = 'soon': expected a list of times"),
        ([0, 1e-3], [[0, 0, 0], [1, 0, 0]], "a speed of 1000 m/s between t = 0 and 0.001 s"),
    ],
)
def test_bad_keyframes_are_refused_naming_the_key(t, center, words):
    with pytest.raises(ObstacleError) as info:
        Keyframes(t, center)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_keyframes_at_the_speed_bound_are_accepted():
    Keyframes([0, 1], [[0, 0, 0], [MAX_SPEED, 0, 0]])


def test_keyframe_centers_of_padded_arrays_match_each_course():
    other = Keyframes([0, 0.5], [[1, 1, 1], [2, 1, 1]])
    key_t = np.array([[0.0, 1.0, 2.5], [0.0, 0.5, 0.5]])
    key_centers = np.stack([COURSE.center, np.vstack([other.center, other.center[-1:]])])
    times = np.linspace(-0.5, 3.0, 29)
    got = keyframe_centers(key_t, key_centers, np.array([3, 2]), times)
    np.testing.assert_array_equal(got[:, 0], COURSE.at(times))
    np.testing.assert_array_equal(got[:, 1], other.at(times))


# --- rotations --------------------------------------------------------------------------------


def test_rpy_is_extrinsic_xyz():
    quarter = math.pi / 2
    np.testing.assert_allclose(shapes.rpy_matrix(0, 0, quarter) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(shapes.rpy_matrix(quarter, 0, 0) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(shapes.rpy_matrix(0, quarter, 0) @ [0, 0, 1], [1, 0, 0], atol=1e-15)
    # R = Rz(yaw) Rx(roll): roll first about the fixed x, then yaw about the fixed z
    np.testing.assert_allclose(shapes.rpy_matrix(quarter, 0, quarter), CYCLE, atol=1e-15)


def test_rpy_of_a_small_yaw_is_a_turn_about_z():
    yaw = math.radians(15)
    c, s = math.cos(yaw), math.sin(yaw)
    np.testing.assert_allclose(
        shapes.rpy_matrix(0, 0, yaw), [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-16
    )


def test_quaternions_give_hand_computed_rotations():
    h = math.sqrt(0.5)
    np.testing.assert_allclose(
        shapes.quaternion_matrix([0, 0, h, h]), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15
    )
    np.testing.assert_allclose(shapes.quaternion_matrix([0.5, 0.5, 0.5, 0.5]), CYCLE, atol=1e-15)
    np.testing.assert_array_equal(shapes.quaternion_matrix([0, 0, 0, 1]), np.eye(3))
    np.testing.assert_allclose(
        shapes.quaternion_matrix([1, 0, 0, 0]), np.diag([1.0, -1.0, -1.0]), atol=1e-15
    )


def test_a_plane_rotation_has_the_normal_as_third_column():
    np.testing.assert_array_equal(shapes.normal_matrix(np.array([0.0, 0.0, 1.0])), np.eye(3))
    for n in ([1, 2, 3], [0, -1, 0], [-1, 0, 0], [1e-3, 0, -1]):
        unit = shapes.unit_normal(np.array(n, dtype=float))
        R = shapes.normal_matrix(unit)
        np.testing.assert_array_equal(R[:, 2], unit)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
        assert np.linalg.det(R) == pytest.approx(1.0)


def test_a_unit_normal_is_a_fixed_point():
    rng = np.random.default_rng(0)
    for n in rng.normal(size=(200, 3)) * 7:
        unit = shapes.unit_normal(n)
        np.testing.assert_array_equal(shapes.unit_normal(unit), unit)


# --- obstacles --------------------------------------------------------------------------------


def test_dims_encoding_per_shape():
    sphere, box, capsule, cylinder, plane = mixed()
    np.testing.assert_array_equal(sphere.dims, [0.08, 0, 0])
    np.testing.assert_array_equal(box.dims, [0.4, 0.6, 0.02])
    np.testing.assert_array_equal(capsule.dims, [0.05, 0.15, 0])
    np.testing.assert_array_equal(cylinder.dims, [0.1, 0.2, 0])
    np.testing.assert_array_equal(plane.dims, [0, 0, 0])
    assert [o.kind for o in mixed()] == [
        shapes.SPHERE, shapes.BOX, shapes.CAPSULE, shapes.CYLINDER, shapes.PLANE
    ]  # fmt: skip
    assert shapes.SHAPE_NAMES == ("sphere", "box", "capsule", "cylinder", "plane", "points")


def test_obstacles_store_rotation_normal_and_centre():
    sphere, box, capsule, cylinder, plane = mixed()
    np.testing.assert_array_equal(sphere.rotation, np.eye(3))
    np.testing.assert_array_equal(cylinder.rotation, CYCLE)
    np.testing.assert_array_equal(plane.normal, [0, 0, 1])  # unit
    np.testing.assert_array_equal(plane.rotation[:, 2], plane.normal)
    np.testing.assert_array_equal(capsule.center, COURSE.center[0])  # the first key
    np.testing.assert_array_equal(capsule.velocity, np.zeros(3))
    assert capsule.max_speed == pytest.approx(0.5) and sphere.max_speed == pytest.approx(0.15)
    np.testing.assert_allclose(capsule.center_at(0.5), [0.75, 0.4, 0.4], atol=1e-15)
    np.testing.assert_allclose(sphere.center_at(2.0), [0.4, 0.0, 0.7], atol=1e-15)
    assert not box.moves and capsule.moves and sphere.moves


def test_replace_keeps_an_obstacle_valid():
    for o in mixed():
        again = dataclasses.replace(o)
        np.testing.assert_array_equal(again.rotation, o.rotation)
        np.testing.assert_array_equal(again.center, o.center)


@pytest.mark.parametrize(
    "fields, words",
    [
        ({"shape": "cube"}, "shape = 'cube': expected one of 'sphere', 'box'"),
        ({"shape": "box", "size": [1, -1, 1]}, "size = [1, -1, 1]: expected 3 finite numbers > 0"),
        ({"shape": "box"}, "size = None: expected 3 finite numbers > 0"),
        (
            {"shape": "box", "size": [1, 1, 1], "radius": 0.1},
            "radius = 0.1: means nothing for a box",
        ),
        ({"shape": "capsule", "radius": 0.1}, "length = None: expected a finite number > 0"),
        ({"shape": "cylinder", "radius": 0.0, "length": 1}, "radius = 0.0: expected a finite"),
        ({"shape": "plane", "normal": [0, 0, 0]}, "normal = [0, 0, 0]: expected a non-zero"),
        ({"radius": 0.1, "rotation": CYCLE}, "means nothing for a sphere"),
        ({"shape": "plane", "normal": [0, 0, 1], "rotation": CYCLE}, "a plane takes no rotation"),
        ({"shape": "box", "size": [1, 1, 1], "rotation": 2 * CYCLE}, "expected an orthonormal"),
        ({"shape": "box", "size": [1, 1, 1], "rotation": -CYCLE}, "not a reflection"),
        ({"radius": 0.1, "keyframes": COURSE, "velocity": [1, 0, 0]}, "expected one motion"),
        ({"radius": 0.1, "keyframes": COURSE, "center": [0, 0, 0]}, "expected keyframes.center[0]"),
        ({"radius": 0.1, "keyframes": {"t": [0, 1]}}, "keyframes = {'t': [0, 1]}: expected a"),
    ],
)
def test_bad_obstacles_are_refused_naming_the_field(fields, words):
    fields = {"center": [0.0, 0.0, 0.5], **fields}
    if fields.get("keyframes") is COURSE and fields["center"] == [0.0, 0.0, 0.5]:
        del fields["center"]
    with pytest.raises(ObstacleError) as info:
        Obstacle(**fields)
    text = str(info.value)
    assert text.startswith("Obstacle ") and words in text and "\n" not in text
    assert isinstance(info.value, ScenarioError)


# --- the arrays -------------------------------------------------------------------------------


def test_obstacle_set_arrays_have_the_contract_shapes():
    s = ObstacleSet.of(mixed())
    J, K = 5, 3
    assert len(s) == J
    expected = {
        "centers": (J, 3), "velocities": (J, 3), "kinds": (J,), "dims": (J, 3),
        "rotations": (J, 3, 3), "key_t": (J, K), "key_centers": (J, K, 3), "key_count": (J,),
        "is_floor": (J,),
    }  # fmt: skip
    assert {k: getattr(s, k).shape for k in expected} == expected
    assert s.kinds.dtype == np.int64 and s.key_count.dtype == np.int64 and s.is_floor.dtype == bool
    np.testing.assert_array_equal(s.kinds, [0, 1, 2, 3, 4])
    np.testing.assert_array_equal(s.key_count, [0, 0, 3, 0, 0])
    np.testing.assert_array_equal(s.key_t[2], COURSE.t)
    np.testing.assert_array_equal(s.velocities[2], np.zeros(3))
    np.testing.assert_array_equal(s.rotations[3], CYCLE)
    np.testing.assert_array_equal(s.rotations[4][:, 2], [0, 0, 1])
    assert s.shape_names == shapes.SHAPE_NAMES[:5] and not s.all_spheres and s.has_keyframes


def test_at_evaluates_every_motion_at_once():
    obstacles = mixed()
    s = ObstacleSet.of(obstacles)
    times = np.linspace(-0.2, 3.0, 17)
    centres = s.at(times)
    assert centres.shape == (17, 5, 3)
    for j, o in enumerate(obstacles):
        for i, t in enumerate(times):
            np.testing.assert_allclose(centres[i, j], o.center_at(t), atol=1e-15, rtol=0)
    assert s.at(0.5).shape == (1, 5, 3)


def test_spheres_at_constant_velocity_are_evaluated_as_before():
    rng = np.random.default_rng(1)
    c, v, r = rng.normal(size=(4, 3)), rng.normal(size=(4, 3)), rng.uniform(0.1, 1, 4)
    s = ObstacleSet(c, v, r)
    times = np.linspace(0.0, 5.0, 11)
    np.testing.assert_array_equal(s.at(times), geometry.obstacle_centers(c, v, times))
    np.testing.assert_array_equal(s.radii, r)
    assert s.max_speed == float(np.linalg.norm(v, axis=1).max())
    assert s.all_spheres and not s.has_keyframes and s.labels[0] == "obstacle 1"


def test_max_speed_covers_velocities_and_keyframe_segments():
    s = ObstacleSet.of(mixed())
    assert s.max_speed == pytest.approx(0.5)
    fast = Obstacle([0, 0, 0], 0.1, [0, 0, 2.0])
    assert ObstacleSet.of([*mixed(), fast]).max_speed == pytest.approx(2.0)
    assert ObstacleSet.of([]).max_speed == 0.0


@pytest.mark.parametrize("index, name", [(1, "box"), (2, "capsule"), (3, "cylinder"), (4, "plane")])
def test_radii_refuse_a_set_that_is_not_all_spheres(index, name):
    obstacles = mixed()
    s = ObstacleSet.of([obstacles[0], obstacles[index]])
    with pytest.raises(UnsupportedShapeError, match=f"obstacle 2 is a {name}; .* spherical"):
        _ = s.radii
    with pytest.raises(NotImplementedError):
        _ = s.radii
    with pytest.raises(ScenarioError):
        _ = s.radii


def test_radii_name_the_floor():
    s = ObstacleSet.of(mixed()[:1]).with_floor(0.0)
    with pytest.raises(UnsupportedShapeError, match=r"^the floor \(a plane\)"):
        _ = s.radii
    np.testing.assert_array_equal(s.without_floor().radii, [0.08])


def test_the_floor_is_a_flagged_static_plane():
    s = ObstacleSet.of(mixed()).with_floor(-0.05)
    assert len(s) == 6 and s.is_floor.tolist() == [False] * 5 + [True]
    assert s.kinds[-1] == shapes.PLANE and s.key_count[-1] == 0
    np.testing.assert_array_equal(s.centers[-1], [0, 0, -0.05])
    np.testing.assert_array_equal(s.rotations[-1], np.eye(3))  # normal +z
    np.testing.assert_array_equal(s.dims[-1], np.zeros(3))
    np.testing.assert_array_equal(s.at([0.0, 9.0])[:, -1], [[0, 0, -0.05]] * 2)
    assert s.labels[-1] == "floor" and s.labels[-2] == "obstacle 5"
    again = s.with_floor(-0.1)  # replaces the floor
    assert len(again) == 6 and again.centers[-1, 2] == -0.1
    assert len(s.without_floor()) == 5 and not s.without_floor().is_floor.any()


def test_an_empty_set_has_empty_arrays():
    s = ObstacleSet.of([])
    assert len(s) == 0 and s.at([0.0, 1.0]).shape == (2, 0, 3)
    assert s.rotations.shape == (0, 3, 3) and s.key_t.shape == (0, 1) and s.radii.shape == (0,)
    floor = s.with_floor(0.0)
    assert len(floor) == 1 and floor.is_floor.all()


def test_malformed_arrays_are_refused():
    with pytest.raises(ObstacleError, match="velocities has shape"):
        ObstacleSet(np.zeros((2, 3)), np.zeros((3, 3)), np.ones(2))
    with pytest.raises(ObstacleError, match="needs radii"):
        ObstacleSet(np.zeros((2, 3)), np.zeros((2, 3)))


# --- the world --------------------------------------------------------------------------------


def test_world_defaults_and_checks():
    assert World() == World(floor=False, floor_height=0.0)
    assert World(True, -0.2).floor_height == -0.2
    with pytest.raises(ScenarioError, match=r"floor_height = 0\.1: the floor would be above"):
        World(True, 0.1)
    World(False, 0.1)  # no floor: nothing is above the base
    World(True, 1e-10)  # rounding
    with pytest.raises(ScenarioError, match="floor = 'yes': expected true or false"):
        World("yes")  # type: ignore[arg-type]
    with pytest.raises(ScenarioError, match="floor_height = nan: expected a finite"):
        World(True, math.nan)
