"""The validator among every obstacle shape and motion, and the floor: hand-made plans of
the paper's arm (and the UR5 by name), and its clearances tied to Coal and to the kernel.

The paper's arm (urdf/arm3dof.urdf): joint 1 turns about -z at the origin, link 1 rises
0.66 m (capsule radius 0.08, so it reaches 8 cm below its base), joints 2 and 3 turn
about -x.  At q = (yaw, pi/2, 0) links 2 and 3 lie horizontal at z = 0.66 m, pointing
along (sin yaw, cos yaw, 0) out to 0.865 m.
"""

from __future__ import annotations

import json

import coal
import numpy as np
import pinocchio as pin
import pytest

import deplan
from conftest import EXAMPLES
from deplan.errors import PlanFileError
from deplan.io.plan_file import read_plan
from deplan.io.plan_robot import robot_block
from deplan.motion.trajectory import executed_motion
from deplan.validate import validate_plan
from deplan.validate.world import WorldScene, vertical_motion
from deplan.world.coal_shapes import coal_geometry

SWEEP = [[-0.5, np.pi / 2, 0.0], [0.5, np.pi / 2, 0.0]]  # 1 rad/s, the velocity limit
LEVEL = [0.0, np.pi / 2, 0.0]  # links 2 and 3 along +y at z = 0.66
STATIC = [0.0, 0.0, 0.0]
FLOOR = {"shape": "plane", "center": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0],
         "velocity": STATIC, "floor": True}  # fmt: skip


def rot_x(angle):
    c, s = np.cos(angle), np.sin(angle)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def capsule_list(robot):
    return [
        {"frame": c.link, "a": c.a.tolist(), "b": c.b.tolist(), "radius": c.radius}
        for c in robot.capsules
    ]


def plan_doc(robot, folder, q, dt, obstacles, trajectory_rate=None):
    """A hand-made ``deplan.plan/2`` document: waypoints ``q`` every ``dt`` s, the goal
    at the last one's end effector, and (``trajectory_rate`` Hz) its executed motion."""
    q = np.asarray(q, dtype=float)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q[-1])
    doc = {
        "format": "deplan.plan/2",
        "robot": robot_block(robot, folder),
        "dt": dt,
        "t": (np.arange(len(q)) * dt).tolist(),
        "q": q.tolist(),
        "goal": data.oMf[robot.ee_frame_id].translation.tolist(),
        "goal_tolerance": 0.01,
        "obstacles": obstacles,
        "capsules": capsule_list(robot),
        "status": "reached",
    }
    if trajectory_rate is not None:
        motion = executed_motion(robot, q, dt, rate_hz=trajectory_rate, scale=1.0)
        doc["trajectory"] = motion.as_dict()
    return doc


def write(doc, tmp_path, name="plan.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return read_plan(path)


def pairs_of(report):
    return [pair for c in report.collisions for pair in c.pairs]


# ------------------------------------------------------------------ static shapes

AT_ARM = [0.0, 0.6, 0.66]
SHAPES = {
    "box": {"shape": "box", "size": [0.1, 0.12, 0.08], "rotation": rot_z(0.5)},
    "capsule": {"shape": "capsule", "radius": 0.03, "length": 0.2, "rotation": rot_x(1.2)},
    "cylinder": {"shape": "cylinder", "radius": 0.04, "length": 0.3, "rotation": rot_x(0.4)},
}


@pytest.mark.parametrize("shape", SHAPES)
def test_an_arm_through_a_static_shape_is_refused_and_valid_when_it_is_moved(arm, tmp_path, shape):
    hit = dict(SHAPES[shape], center=AT_ARM, velocity=STATIC)
    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [hit]), tmp_path))
    assert not report.valid and not report.checks["collision_free"]
    assert report.min_clearance_m < -0.01
    (interval,) = report.collisions
    assert 0.25 < interval.start_s < 0.5 < interval.end_s < 0.75  # the arm sweeps past y
    label = f"link3_0 / {shape} obstacle 1"  # the shape sits over link 3 (y = 0.43 to 0.86)
    assert label in interval.pairs
    assert report.problems[0].startswith("collision from t = 0.") and label in report.problems[0]

    away = dict(hit, center=[0.0, 0.6, 1.3])
    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [away]), tmp_path))
    assert report.valid, report.problems
    assert 0.3 < report.min_clearance_m < 0.6


def test_a_plane_is_a_half_space(arm, tmp_path):
    # the solid above z = 0.7: links 2 and 3 (radius 6 and 4.5 cm) at z = 0.66 reach into it
    ceiling = {"shape": "plane", "center": [0.0, 0.0, 0.7], "normal": [0.0, 0.0, -1.0],
               "velocity": STATIC}  # fmt: skip
    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [ceiling]), tmp_path))
    assert not report.valid
    assert report.min_clearance_m == pytest.approx(0.7 - (0.66 + 0.08), abs=1e-9)  # link 1
    assert report.collisions[0].start_s == 0.0 and report.collisions[0].end_s == 1.0
    assert "link1_0 / plane obstacle 1" in pairs_of(report)
    raised = dict(ceiling, center=[0.0, 0.0, 0.8])
    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [raised]), tmp_path))
    assert report.valid, report.problems
    assert report.min_clearance_m == pytest.approx(0.8 - 0.74, abs=1e-9)


# ------------------------------------------------------------------ motions


def dropping_ball(low):
    """A ball (radius 5 cm) waiting at z = 1.6 m above the level arm, that drops to z =
    ``low`` by t = 1.25 s and rises again by t = 1.5 s (3.76 m/s when low = 0.66)."""
    high = [0.0, 0.6, 1.6]
    return {
        "shape": "sphere",
        "center": high,
        "radius": 0.05,
        "keyframes": {
            "t": [0.0, 1.0, 1.25, 1.5],
            "center": [high, high, [0.0, 0.6, low], high],
        },
    }


@pytest.mark.parametrize("motion", ["waypoints", "trajectory"])
def test_a_keyframed_ball_is_caught_when_it_reaches_the_arm(arm, tmp_path, motion):
    """The arm stands still: only the obstacle's own speed bound (its fastest keyframe
    segment) makes the validator sample between the waypoints or trajectory samples,
    which are 0.5 s apart and miss the 0.06 s the ball is at the arm."""
    rate = 2.0 if motion == "trajectory" else None
    doc = plan_doc(arm, tmp_path, [LEVEL] * 5, 0.5, [dropping_ball(0.66)], rate)
    plan = write(doc, tmp_path)
    assert (plan.trajectory is not None) == (motion == "trajectory")
    report = validate_plan(plan)
    assert not report.valid and not report.checks["collision_free"]
    (interval,) = report.collisions
    # over link 3 (y = 0.43 to 0.86, radius 4.5 cm): the ball's bottom is below its top
    # (z = 0.705) while its centre is below 0.755, on the way down and up
    enter = 1.0 + (1.6 - 0.755) / 3.76
    assert interval.start_s == pytest.approx(enter, abs=2e-3)
    assert interval.end_s == pytest.approx(2.5 - enter, abs=2e-3)
    assert interval.depth_m == pytest.approx(-0.095, abs=1e-3)  # centred on link 3's axis
    assert report.min_clearance_time_s == pytest.approx(1.25, abs=2e-3)
    assert interval.pairs == ("link3_0 / sphere obstacle 1",)
    assert report.samples > 700  # 3.76 m/s over 0.5 s every 5 mm, in two segments

    doc["obstacles"] = [dropping_ball(1.0)]  # stops 28 cm above the arm
    report = validate_plan(write(doc, tmp_path))
    assert report.valid, report.problems
    # sampled: never below the true smallest clearance, at most a spacing above it
    assert 0.245 - 1e-12 <= report.min_clearance_m <= 0.245 + report.spacing_m
    assert report.min_clearance_time_s == pytest.approx(1.25, abs=2e-3)


def test_a_moving_box_is_followed(arm, tmp_path):
    # a box (10 cm) crossing the level arm's link 3 (radius 4.5 cm) at 1 m/s along x
    box = {"shape": "box", "center": [-1.0, 0.6, 0.66], "size": [0.1, 0.1, 0.1],
           "velocity": [1.0, 0.0, 0.0]}  # fmt: skip
    report = validate_plan(write(plan_doc(arm, tmp_path, [LEVEL] * 3, 1.0, [box]), tmp_path))
    (interval,) = report.collisions
    assert interval.start_s == pytest.approx(1.0 - 0.05 - 0.045, abs=6e-3)
    assert interval.end_s == pytest.approx(1.0 + 0.05 + 0.045, abs=6e-3)
    assert interval.depth_m == pytest.approx(-0.095, abs=6e-3)
    assert interval.pairs == ("link3_0 / box obstacle 1",)


def test_a_format_1_plan_validates_as_before(arm, tmp_path):
    ball = {"center": [0.0, 0.6, 0.66], "radius": 0.05, "velocity": STATIC}
    two = plan_doc(arm, tmp_path, SWEEP, 1.0, [dict(ball, shape="sphere")])
    one = dict(two, format="deplan.plan/1", obstacles=[ball])
    reports = [validate_plan(write(d, tmp_path, f"{n}.json")) for n, d in (("1", one), ("2", two))]
    assert reports[0].min_clearance_m == reports[1].min_clearance_m < 0
    assert reports[0].collisions == reports[1].collisions
    assert reports[0].samples == reports[1].samples
    assert reports[0].problems == reports[1].problems


# ------------------------------------------------------------------ the floor


def test_an_exempt_base_touching_the_floor_is_valid_and_without_the_key_refused(arm, tmp_path):
    # link 1's capsule reaches 8 cm below the base, into the floor, whatever the arm does
    floor = dict(FLOOR, exempt_capsules=[0])
    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [floor]), tmp_path))
    assert report.valid, report.problems
    assert report.checks["floor_exemptions"] and report.checks["goal_above_floor"]
    assert report.exempt_pairs == ("link1_0 / floor",)
    assert report.min_clearance_m > 0.3

    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [FLOOR]), tmp_path))
    assert not report.valid and "floor_exemptions" not in report.checks
    assert report.exempt_pairs == ()
    assert report.min_clearance_m == pytest.approx(-0.08, abs=1e-9)
    assert report.collisions[0].pairs == ("link1_0 / floor",)
    assert "(link1_0 / floor)" in report.problems[0]


def test_an_arm_under_the_floor_is_refused(arm, tmp_path):
    # reaching down: link 3 points nearly straight down, its end 9 cm above the base
    down = [[0.0, np.pi / 2, 0.0], [0.0, 1.9, 1.2]]
    floor = dict(FLOOR, center=[0.0, 0.0, 0.2], exempt_capsules=[0])
    report = validate_plan(write(plan_doc(arm, tmp_path, down, 2.0, [floor]), tmp_path))
    assert not report.valid and not report.checks["collision_free"]
    (interval,) = report.collisions
    assert interval.end_s == 2.0 and interval.pairs == ("link3_0 / floor",)
    assert report.min_clearance_m < -0.1
    # the goal is the end effector's final position: under the floor too
    assert not report.checks["goal_above_floor"]
    assert any("below the floor (z = 0.2000 m)" in p for p in report.problems), report.problems


def test_a_goal_below_the_floor_is_a_problem(arm, tmp_path):
    doc = plan_doc(arm, tmp_path, SWEEP, 1.0, [dict(FLOOR, exempt_capsules=[0])])
    doc.update(goal=[0.4, 0.3, -0.05], goal_tolerance=10.0)
    report = validate_plan(write(doc, tmp_path))
    assert not report.valid and not report.checks["goal_above_floor"]
    assert report.problems == (
        "the goal [0.4, 0.3, -0.05] is 50.0 mm below the floor (z = 0.0000 m)",
    )
    doc["obstacles"] = []  # without a floor nothing is below it
    assert validate_plan(write(doc, tmp_path)).valid


def test_exempting_a_capsule_that_can_move_vertically_is_refused(arm, tmp_path):
    floor = dict(FLOOR, exempt_capsules=[0, 1])  # link 2 hangs on joint 2, about -x
    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [floor]), tmp_path))
    assert not report.valid and not report.checks["floor_exemptions"]
    assert report.checks["collision_free"]  # link 2 stays clear of the floor here anyway
    assert report.exempt_pairs == ("link1_0 / floor",)
    assert report.problems == (
        "the floor (obstacles[0]) exempts capsule 1 'link2_0' (link 'link2'), but it can "
        "change height: joint 'joint2' turns about [-1.0, 0.0, 0.0] (world, at q = 0), not "
        "the vertical [0.0, 0.0, 1.0]; checked against the floor anyway",
    )
    # a floor that moves exempts nothing
    moving = dict(FLOOR, velocity=[0.0, 0.0, -0.01], exempt_capsules=[0])
    report = validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [moving]), tmp_path))
    assert not report.checks["floor_exemptions"] and not report.checks["collision_free"]
    assert "can change height: the floor moves" in report.problems[0]


@pytest.mark.parametrize("listed", [[3], [-1], [True], "0", [0.0]])
def test_malformed_exemptions_are_bad_input(arm, tmp_path, listed):
    floor = dict(FLOOR, exempt_capsules=listed)
    with pytest.raises(PlanFileError, match=r"obstacles\[0\] exempt_capsules = .*expected a list"):
        validate_plan(write(plan_doc(arm, tmp_path, SWEEP, 1.0, [floor]), tmp_path))


@pytest.fixture(scope="module")
def ur5():
    return deplan.load_scenario(EXAMPLES / "ur5.toml").robot


def test_ur5_base_and_shoulder_may_be_exempt_not_the_upper_arm(ur5, tmp_path):
    names = [c.name for c in ur5.capsules]
    assert names[:3] == ["base_link_0", "shoulder_link_0", "upper_arm_link_0"]
    up = np.array([0.0, 0.0, 1.0])
    assert vertical_motion(ur5.model, ur5.capsules[0].joint_id, up) is None  # on the root
    assert vertical_motion(ur5.model, ur5.capsules[1].joint_id, up) is None  # the pan joint
    joint, why = vertical_motion(ur5.model, ur5.capsules[2].joint_id, up)
    assert joint == "shoulder_lift_joint" and "not the vertical" in why

    start = np.radians([0.0, -90.0, 90.0, -90.0, -90.0, 0.0])
    q = [start, start + [0.6, 0, 0, 0, 0, 0]]  # the pan joint turns at 0.6 rad/s
    doc = plan_doc(ur5, tmp_path, q, 1.0, [dict(FLOOR, exempt_capsules=[0, 1])])
    report = validate_plan(write(doc, tmp_path))
    assert report.valid, report.problems
    assert report.exempt_pairs == ("base_link_0 / floor", "shoulder_link_0 / floor")
    doc["obstacles"] = [dict(FLOOR, exempt_capsules=[0, 1, 2])]
    report = validate_plan(write(doc, tmp_path))
    assert not report.checks["floor_exemptions"]
    assert "'upper_arm_link_0'" in report.problems[0]
    assert "joint 'shoulder_lift_joint'" in report.problems[0]
    doc["obstacles"] = [FLOOR]
    report = validate_plan(write(doc, tmp_path))
    assert "base_link_0 / floor" in pairs_of(report)


# ------------------------------------------------------------------ tied to Coal and the kernel

#: Where Coal is exact (spheres, capsules, half-spaces; boxes with tolerance 1e-12).
EXACT_TOL = 1e-9
#: Cylinders (tests/test_shape_distance.py): separated, Coal's GJK at 1e-12 agrees to
#: 1e-8 (measured 3.1e-9); penetrating, Coal's EPA at its default tolerance understates
#: the depth, by up to CYLINDER_EPA_TOL, and the kernel (exact) is never shallower.
CYLINDER_SEPARATED_TOL = 1e-8
CYLINDER_EPA_TOL = 5e-4
#: Coal's EPA on a penetrating cylinder from two placements of the same capsule (turned
#: about its axis): measured 3e-7 apart (tests/test_shape_distance.py: 5e-6).
CYLINDER_PENETRATING_TOL = 5e-6
MIXED = [
    {"shape": "sphere", "center": [0.2, 0.5, 0.7], "radius": 0.1, "velocity": STATIC},
    {"shape": "box", "center": [-0.3, 0.4, 0.5], "size": [0.3, 0.2, 0.4],
     "rotation": rot_z(0.7), "velocity": STATIC},
    {"shape": "capsule", "center": [0.4, -0.2, 0.9], "radius": 0.07, "length": 0.4,
     "rotation": rot_x(0.9), "velocity": STATIC},
    {"shape": "cylinder", "center": [-0.2, -0.4, 0.8], "radius": 0.12, "length": 0.3,
     "rotation": np.dot(rot_z(-0.4), rot_x(1.1)).tolist(), "velocity": STATIC},
    {"shape": "plane", "center": [0.0, 0.0, 1.3], "normal": [0.3, 0.0, -1.0],
     "velocity": STATIC},
    {"shape": "box", "center": [0.0, 0.7, 0.2], "size": [0.8, 0.2, 0.3], "velocity": STATIC},
    dict(FLOOR, center=[0.0, 0.0, -0.05]),
]  # fmt: skip


def configurations(robot, count, seed=11):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(count, robot.nq))


def coal_direct(A, B, r, kind, center, rot, dims):
    """Coal's signed distance of one capsule and one obstacle, from scratch: a fresh
    request (GJK at 1e-12 for boxes and cylinders, EPA too for boxes) and result."""
    axis = B - A
    length = float(np.linalg.norm(axis))
    turn = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis / length).matrix()
    link = coal.Capsule(r, length)
    request = coal.DistanceRequest()
    if kind in (1, 3):
        request.gjk_tolerance, request.gjk_max_iterations = 1e-12, 1000
    if kind == 1:
        request.epa_tolerance, request.epa_max_iterations = 1e-12, 1000
    result = coal.DistanceResult()
    coal.distance(
        link,
        coal.Transform3s(turn, 0.5 * (A + B)),
        coal_geometry(kind, dims),
        coal.Transform3s(np.asarray(rot, dtype=float), np.asarray(center, dtype=float)),
        request,
        result,
    )
    return float(result.min_distance)


def test_clearances_are_coals_and_the_kernels(arm, tmp_path):
    from deplan.kernel.shape_distance import CYLINDER, clearances  # test-only: the planner's

    plan = write(plan_doc(arm, tmp_path, [LEVEL, LEVEL], 1.0, MIXED), tmp_path)
    world = plan.world_obstacles
    scene = WorldScene(arm, world)
    data = arm.model.createData()
    radii = np.array([c.radius for c in arm.capsules])
    seen_negative = seen_positive = 0
    for q in configurations(arm, 12):
        table = scene.clearance_table(q, world.centers)
        pin.forwardKinematics(arm.model, data, q)
        A = np.array([data.oMi[c.joint_id].act(c.a_joint) for c in arm.capsules])
        B = np.array([data.oMi[c.joint_id].act(c.b_joint) for c in arm.capsules])
        kernel = clearances(A, B, radii, world.kinds, world.centers, world.rotations, world.dims)
        for c in range(len(arm.capsules)):
            for j in range(len(world)):
                kind = int(world.kinds[j])
                args = (world.centers[j], world.rotations[j], world.dims[j])
                ref = coal_direct(A[c], B[c], radii[c], kind, *args)
                mine = table[c, j]
                assert abs(mine) > 1e-5, "keep the cases away from contact"
                seen_negative += mine < 0
                seen_positive += mine > 0
                to_coal = CYLINDER_PENETRATING_TOL if kind == CYLINDER and mine < 0 else EXACT_TOL
                assert mine == pytest.approx(ref, abs=to_coal), (q, c, j)
                if kind != CYLINDER:
                    assert mine == pytest.approx(kernel[c, j], abs=EXACT_TOL), (q, c, j)
                elif mine > 0:
                    assert mine == pytest.approx(kernel[c, j], abs=CYLINDER_SEPARATED_TOL)
                else:
                    assert kernel[c, j] <= mine + 1e-12
                    assert mine - kernel[c, j] <= CYLINDER_EPA_TOL
    assert seen_negative > 10 and seen_positive > 100

    # the validator's verdict on a plan standing at q is the smallest of them (and self)
    q = configurations(arm, 1, seed=3)[0]
    doc = plan_doc(arm, tmp_path, [q, q], 1.0, MIXED)
    doc["goal_tolerance"] = 10.0
    report = validate_plan(write(doc, tmp_path))
    every = scene.pair_clearances(q, world.centers)
    assert report.samples == 2
    assert report.min_clearance_m == every.min()
    assert report.min_clearance_pair == scene.labels[int(np.argmin(every))]
