"""Any URDF arm: example-robot-data arms by name, fitted capsules, self-collision, limits."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import ConvexHull

import deplan
from conftest import EXAMPLES, scenario_text
from deplan.backends import make_backend
from deplan.backends.pinocchio_backend import PinocchioBackend
from deplan.errors import BackendError, RobotModelError
from deplan.robot import known as robots
from deplan.robot import load_robot
from deplan.robot.capsule_fit import fit_capsule

TOL = 1e-9


def link_vertices(robot) -> dict[str, np.ndarray]:
    """Every collision vertex (mesh vertices, box corners) in its link's frame, read from Coal."""
    import coal

    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    geom = pin.buildGeomFromUrdf(
        model,
        str(robot.urdf_path),
        pin.GeometryType.COLLISION,
        package_dirs=[str(d) for d in robot.package_dirs],
    )
    out: dict[str, list] = {}
    for obj in geom.geometryObjects:
        frame = model.frames[obj.parentFrame]
        shape = obj.geometry
        if isinstance(shape, coal.Box):
            signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
            local = signs * np.asarray(shape.halfSide)
        else:
            local = np.asarray(shape.vertices())
        to_link = frame.placement.inverse() * obj.placement
        out.setdefault(frame.name, []).append(local @ to_link.rotation.T + to_link.translation)
    return {link: np.vstack(v) for link, v in out.items()}


def point_segment(points, a, b):
    ab = b - a
    u = np.clip((points - a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
    return np.linalg.norm(points - (a + u[:, None] * ab), axis=1)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_fitted_capsules_contain_every_vertex_and_are_tight(known_arms, name):
    robot = known_arms(name)
    vertices = link_vertices(robot)
    for cap in robot.capsules:
        assert cap.source == "fitted-collision"
        points = vertices[cap.link]
        gap = point_segment(points, cap.a, cap.b) - cap.radius
        assert gap.max() <= TOL, f"{cap.link}: a vertex sticks out by {gap.max()}"
        assert gap.max() >= -1e-6, f"{cap.link}: the capsule touches no vertex"
        volume = (
            np.pi * cap.radius**2 * np.linalg.norm(cap.b - cap.a) + 4 / 3 * np.pi * cap.radius**3
        )
        ratio = volume / ConvexHull(points).volume
        # Bound: 3x the convex hull for links with some length; flat or tiny pieces (the UR5
        # base disc, its 1 cm flange box) are spheres at best, so 6x.
        flat = cap.link in ("base_link", "ee_link")
        assert ratio <= (6.0 if flat else 3.0), f"{cap.link}: capsule/hull volume {ratio:.2f}"


def test_fit_of_known_shapes():
    # a sphere's balls: one ball -> that sphere
    a, b, r = fit_capsule(np.array([[1.0, 2.0, 3.0]]), np.array([0.5]))
    np.testing.assert_allclose(a, [1, 2, 3])
    np.testing.assert_allclose(b, [1, 2, 3])
    assert r == pytest.approx(0.5)
    # two balls of equal radius -> exactly their capsule
    a, b, r = fit_capsule(np.array([[0, 0, 0.0], [0, 0, 1.0]]), np.array([0.2, 0.2]))
    assert r == pytest.approx(0.2, abs=1e-6)
    assert sorted([a[2], b[2]]) == pytest.approx([0.0, 1.0], abs=1e-5)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_coal_clearances_match_independent_segment_point(known_arms, name):
    robot = known_arms(name)
    rng = np.random.default_rng(3)
    Q = rng.uniform(robot.lower, robot.upper, (40, robot.nq))
    model, data = robot.model, robot.model.createData()
    ends = []
    for q in Q:
        pin.forwardKinematics(model, data, q)
        ends.append(
            [
                (data.oMi[c.joint_id].act(c.a_joint), data.oMi[c.joint_id].act(c.b_joint))
                for c in robot.capsules
            ]
        )
    ends = np.array(ends)  # (N, C, 2, 3)
    # spheres centred on points of the arm (certain penetrations) and elsewhere
    centres = np.vstack([ends[0, 2, 1], ends[5, 4, 0], rng.uniform(-0.8, 0.8, (3, 3))])
    radii = np.array([0.05, 0.1, 0.1, 0.2, 0.3])
    backend = PinocchioBackend(robot, radii)
    got = backend.clearances(Q[None], centres[None])[0]  # (N, C, J)
    expected = np.empty_like(got)
    for n in range(len(Q)):
        for c, cap in enumerate(robot.capsules):
            a, b = ends[n, c]
            expected[n, c] = point_segment(centres, a, b) - cap.radius - radii
    assert (expected < 0).mean() > 0.02
    np.testing.assert_allclose(got, expected, atol=TOL, rtol=0)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_energies_match_crba_and_sum_m_g_z(known_arms, name):
    robot = known_arms(name)
    rng = np.random.default_rng(4)
    Q = rng.uniform(robot.lower, robot.upper, (20, robot.nq))
    V = rng.normal(size=(20, robot.nq))
    backend = PinocchioBackend(robot, np.zeros(0))
    kinetic, potential = backend.kinetic_energy(Q, V), backend.potential_energy(Q)
    model, data = robot.model, robot.model.createData()
    for q, v, K, P in zip(Q, V, kinetic, potential):
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        assert abs(K - 0.5 * v @ M @ v) < TOL * max(1.0, abs(K))
        pin.forwardKinematics(model, data, q)
        mgz = sum(
            model.inertias[j].mass * 9.81 * data.oMi[j].act(model.inertias[j].lever)[2]
            for j in range(1, model.njoints)
        )
        assert abs(P - mgz) < TOL


def test_analytic_backend_refuses_a_ur5(known_arms):
    with pytest.raises(BackendError, match="has 6 joints, not 3"):
        make_backend("analytic", known_arms("ur5"), np.zeros(0))


# --- plans -----------------------------------------------------------------------------------


@pytest.mark.parametrize("example", ["ur5.toml", "panda.toml"])
@pytest.mark.slow
def test_example_arms_reach_around_a_moving_obstacle(example):
    scenario = deplan.load_scenario(EXAMPLES / example)
    # no wall-clock stop: under load (or with the other test files beside it) a first run
    # compiling its kernels once ran out of the default 120 s
    plan = deplan.plan(scenario.with_options(time_limit=3600.0))
    assert plan.status == "reached", plan.message
    assert plan.path_check.collision_free
    assert plan.path_check.min_clearance < 0.1, "an obstacle came close: the arm had to avoid it"


@pytest.mark.slow
def test_so100_reaches_a_goal(write_scenario):
    """A small arm: 1 cm margin (its fitted capsules sit ~1.5 cm apart near the joints)."""
    text = scenario_text(
        robot={"name": "so100"},
        start={"q_deg": [52.3, 107.2, -117.6, 17.8, -63.8]},
        goal={"position": [0.018, 0.060, 0.354]},
        obstacles=[
            {"center": [0.074, -0.052, 0.345], "velocity": [0.012, 0.009, -0.024],
             "radius": 0.034},
        ],
        planner={"max_steps": 100, "seed": 0, "cost": {"safety_margin": 0.01}},
    )  # fmt: skip
    plan = deplan.plan(deplan.load_scenario(write_scenario(text)))
    assert plan.status == "reached", plan.message
    assert plan.path_check.collision_free


# --- loading by name, and bad input ----------------------------------------------------------


def test_unknown_robot_name_lists_the_known_ones(write_scenario):
    path = write_scenario(ur5_scenario(name="kinova"))
    with pytest.raises(RobotModelError) as info:
        deplan.load_scenario(path)
    for name in robots.KNOWN_ARMS:
        assert name in str(info.value)


def test_name_and_urdf_together_are_refused(write_scenario):
    text = ur5_scenario(urdf="x.urdf")
    with pytest.raises(deplan.ScenarioError, match="exactly one of 'name'"):
        deplan.load_scenario(write_scenario(text))


UR5_START = [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]


def ur5_scenario(start: list[float] = UR5_START, **robot_keys) -> str:
    """The UR5 (by name, or as ``robot_keys`` say) from ``start`` (degrees) to a goal."""
    return scenario_text(
        robot={"name": "ur5", **robot_keys},
        start={"q_deg": start},
        goal={"position": [0.3, 0.3, 0.4]},
    )


def test_start_length_must_match_the_arm(write_scenario):
    text = ur5_scenario(start=[0.0, -90.0, 90.0])
    with pytest.raises(deplan.ScenarioError, match="has 3 values; expected 6"):
        deplan.load_scenario(write_scenario(text))


def test_limits_can_be_overridden(write_scenario):
    limits = {"velocity_deg": [90, 90, 90, 120, 120, 120], "upper_deg": [180] * 6}
    robot = deplan.load_scenario(write_scenario(ur5_scenario(limits=limits))).robot
    np.testing.assert_allclose(np.degrees(robot.velocity_limit), [90, 90, 90, 120, 120, 120])
    np.testing.assert_allclose(np.degrees(robot.upper), 180.0)
    np.testing.assert_allclose(np.degrees(robot.lower), [-360, -360, -180, -360, -360, -360])


def test_limits_of_the_wrong_length_are_refused(write_scenario):
    text = ur5_scenario(limits={"velocity": [1.0, 1.0]})
    with pytest.raises(RobotModelError, match=r"\[robot.limits\] velocity has 2 values"):
        deplan.load_scenario(write_scenario(text))


def test_capsules_can_be_overridden(write_scenario):
    capsule = {"link": "forearm_link", "a": [0.0, 0.0, 0.0], "b": [0.0, 0.0, 0.39], "radius": 0.05}
    text = ur5_scenario(capsule=[capsule])
    robot = deplan.load_scenario(write_scenario(text)).robot
    forearm = [c for c in robot.capsules if c.link == "forearm_link"]
    assert len(forearm) == 1 and forearm[0].source == "scenario" and forearm[0].radius == 0.05


def test_capsule_for_an_unknown_link_is_refused(write_scenario):
    capsule = {"link": "tentacle", "a": [0.0, 0.0, 0.0], "b": [0.0, 0.0, 0.1], "radius": 0.05}
    text = ur5_scenario(capsule=[capsule])
    with pytest.raises(RobotModelError, match="capsule for unknown link 'tentacle'"):
        deplan.load_scenario(write_scenario(text))


def test_prismatic_joints_must_be_locked(known_arms):
    urdf = robots.robots_dir() / "panda_description/urdf/panda.urdf"
    with pytest.raises(RobotModelError, match="panda_finger_joint1.*lock it"):
        load_robot(urdf, "panda_hand_tcp", [robots.package_dir()])
    assert known_arms("panda").nq == 7


def test_locked_joint_errors():
    urdf = robots.robots_dir() / "panda_description/urdf/panda.urdf"
    dirs = [robots.package_dir()]
    with pytest.raises(RobotModelError, match="locked joint 'nope' does not exist"):
        load_robot(urdf, "panda_hand_tcp", dirs, locked_joints={"nope": 0.0})
    with pytest.raises(RobotModelError, match="outside its limits"):
        load_robot(
            urdf,
            "panda_hand_tcp",
            dirs,
            locked_joints={"panda_finger_joint1": 0.5, "panda_finger_joint2": 0.0},
        )


def test_same_named_link_and_joint_can_be_locked(known_arms):
    """The SO-100's gripper joint and link share a name (Pinocchio's reducer trips on it)."""
    robot = known_arms("so100")
    assert robot.nq == 5 and "gripper" not in robot.joint_names
    assert robot.ee_frame == "gripper"


# --- self-collision --------------------------------------------------------------------------


def test_self_pairs_skip_adjacent_and_srdf_disabled_links(known_arms):
    robot = known_arms("ur5")
    names = {
        frozenset((robot.capsules[i].link, robot.capsules[j].link)) for i, j in robot.self_pairs
    }
    assert frozenset(("upper_arm_link", "forearm_link")) not in names  # adjacent
    assert frozenset(("forearm_link", "wrist_2_link")) not in names  # SRDF
    # ee_link is bolted to wrist_3_link, so it inherits wrist_1-wrist_3 from the SRDF
    assert frozenset(("wrist_1_link", "ee_link")) not in names
    assert frozenset(("upper_arm_link", "wrist_2_link")) in names


def test_self_collision_counts(known_arms, write_scenario):
    robot = known_arms("ur5")
    backend = make_backend("pinocchio", robot, np.zeros(0))
    folded = np.radians([0.0, -90.0, 160.0, 0.0, 0.0, 0.0])  # wrist folded onto the upper arm
    clearance = backend.min_clearance(folded[None, None], np.zeros((1, 0, 3)))[0, 0]
    assert clearance < 0
    text = ur5_scenario(start=[0.0, -90.0, 160.0, 0.0, 0.0, 0.0])
    plan = deplan.plan(deplan.load_scenario(write_scenario(text)))
    assert plan.status == "start_in_collision"
    off = deplan.load_scenario(write_scenario(ur5_scenario(self_collision=False))).robot
    assert off.self_pairs == ()


# --- the capsule cache -----------------------------------------------------------------------


def test_fitted_capsules_are_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("DEPLAN_CACHE_DIR", str(tmp_path))
    urdf = robots.robots_dir() / "ur_description/urdf/ur5_robot.urdf"
    first = load_robot(urdf, "tool0", [robots.package_dir()])
    assert len(list((tmp_path / "capsules").glob("*.json"))) == 1

    def no_fitting(*args, **kwargs):
        raise AssertionError("fitted again despite the cache")

    monkeypatch.setattr("deplan.robot.capsules.fit_capsule", no_fitting)
    second = load_robot(urdf, "tool0", [robots.package_dir()])
    for a, b in zip(first.capsules, second.capsules):
        np.testing.assert_array_equal(a.a, b.a)
        assert a.radius == b.radius and a.source == b.source


def test_plan_file_of_a_named_arm(tmp_path):
    plan = deplan.plan(deplan.load_scenario(EXAMPLES / "ur5.toml").with_options(max_steps=2))
    back = deplan.read_plan(deplan.write_plan_json(plan, tmp_path / "p.json"))
    assert len(back.capsules) == 8 and back.capsules[0]["frame"] == "base_link"
    assert back.urdf.name == "ur5_robot.urdf" and back.urdf.is_file()
    assert back.joint_names[0] == "shoulder_pan_joint"


def test_a_name_is_a_label_that_looks_nothing_up():
    """``load_robot(..., name="panda")`` of another URDF gets none of the Panda's
    acceleration limits or drives: those come from the known-arm registry explicitly."""
    from conftest import ARM_URDF
    from deplan.robot.loading import load_known

    impostor = load_robot(ARM_URDF, "ee", name="panda")
    assert impostor.name == "panda"
    assert np.all(np.isinf(impostor.acceleration_limit))
    assert impostor.drive is None
    arm, panda = load_known("panda")
    assert np.array_equal(panda.acceleration_limit, robots.PANDA_ACCELERATION)
    assert panda.drive is not None
    given = load_robot(ARM_URDF, "ee", **robots.loading_defaults(robots.known_arm("arm3dof")))
    assert np.allclose(given.acceleration_limit, robots.default_acceleration("arm3dof", 3))
    assert given.drive is not None
