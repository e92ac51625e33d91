"""MoveIt scenes and requests read into deplan scenarios, and the ``mbm`` bench family.

The fixtures are hand-written YAML in MoveIt's format (``tests/data/moveit``); the MBM
archive is packed from ``tests/data/moveit/mbm`` in a temporary folder, as VAMP ships it
(``problems/<family>_<arm>/sceneNNNN.yaml``, ``requestNNNN.yaml``)."""

from __future__ import annotations

import json
import math
import tarfile
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest
import yaml

from deplan.bench import mbm
from deplan.cli import main
from deplan.config.moveit_reader import read_moveit, scenario_from_moveit
from deplan.config.scenario import load_scenario
from deplan.errors import ScenarioError

DATA = Path(__file__).parent / "data" / "moveit"
SCENE, REQUEST, POSE_REQUEST = (
    DATA / "scene.yaml",
    DATA / "request.yaml",
    DATA / "request_pose.yaml",
)


def _yaml(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def _placement(pose: dict) -> pin.SE3:
    """A ``geometry_msgs/Pose`` (list or mapping form) as a Pinocchio SE3."""
    p, q = pose["position"], pose["orientation"]
    if isinstance(p, dict):
        p, q = [p[k] for k in "xyz"], [q[k] for k in "xyzw"]
    x, y, z, w = q
    return pin.SE3(pin.Quaternion(w, x, y, z).matrix(), np.array(p, dtype=float))


def _expected(index: int) -> pin.SE3:
    """Where MoveIt puts collision object ``index``'s primitive: object pose x primitive pose."""
    obj = _yaml(SCENE)["world"]["collision_objects"][index]
    base = _placement(obj["pose"]) if "pose" in obj else pin.SE3.Identity()
    return base * _placement(obj["primitive_poses"][0])


def _coal_distance(obstacle, point: np.ndarray) -> float:
    """Coal's distance from ``point`` to the obstacle as deplan placed it."""
    shape = obstacle.description.coal_geometry(obstacle.dims)
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    placed = coal.Transform3s(obstacle.rotation, obstacle.center)
    probe = coal.Transform3s(np.eye(3), np.asarray(point, dtype=float))
    return coal.distance(shape, placed, coal.Sphere(1e-9), probe, request, result)


@pytest.fixture(scope="module")
def problem():
    return read_moveit(SCENE, REQUEST, "panda")


def test_box_is_placed_by_object_and_primitive_pose(problem):
    box = problem.scenario.obstacles[0]
    expected = _expected(0)
    assert box.shape == "box" and problem.labels[0] == "crate"
    np.testing.assert_allclose(box.size, [0.3, 0.2, 0.1])
    np.testing.assert_allclose(box.center, expected.translation, atol=1e-12)
    np.testing.assert_allclose(box.rotation, expected.rotation, atol=1e-12)
    for signs in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3):
        corner = expected.act(signs * np.array([0.15, 0.1, 0.05]))
        beyond = expected.act(signs * (np.array([0.15, 0.1, 0.05]) + 0.01))
        assert abs(_coal_distance(box, corner)) < 1e-8
        assert _coal_distance(box, beyond) == pytest.approx(0.01 * math.sqrt(3), abs=1e-8)


def test_cylinder_is_height_then_radius_along_local_z(problem):
    cylinder = problem.scenario.obstacles[1]
    expected = _expected(1)
    assert cylinder.shape == "cylinder"
    assert (cylinder.length, cylinder.radius) == (0.4, 0.05)
    above_cap = expected.act(np.array([0.0, 0.0, 0.2 + 0.01]))
    beside = expected.act(np.array([0.05 + 0.02, 0.0, 0.0]))
    assert _coal_distance(cylinder, above_cap) == pytest.approx(0.01, abs=1e-8)
    assert _coal_distance(cylinder, beside) == pytest.approx(0.02, abs=1e-8)


def test_sphere_by_type_code(problem):
    ball = problem.scenario.obstacles[2]
    assert ball.shape == "sphere" and ball.radius == 0.08
    np.testing.assert_allclose(ball.center, [0.0, -0.9, 0.6])


def test_start_goal_and_dropped_fingers(problem):
    scenario = problem.scenario
    np.testing.assert_allclose(scenario.start, [0, -0.785, 0, -2.356, 0, 1.571, 0.785])
    np.testing.assert_allclose(scenario.goal_spec.q, [0.5, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    assert not scenario.world.floor
    assert [(d.name, d.position, d.held_at) for d in problem.dropped] == [
        ("panda_finger_joint1", 0.065, 0.04),
        ("panda_finger_joint2", 0.065, 0.04),
    ]
    assert "panda_finger_joint1 = 0.065 (held at 0.04)" in problem.dropped_text()
    assert scenario.robot.locked_joints["panda_finger_joint1"] == 0.04


def test_fingers_can_keep_the_arms_own_lock():
    read = read_moveit(SCENE, REQUEST, "panda", hold_yaml_locks=False)
    assert [d.held_at for d in read.dropped] == [0.0, 0.0]
    assert read.scenario.robot.locked_joints["panda_finger_joint1"] == 0.0


def test_dropped_joints_are_logged(caplog):
    with caplog.at_level("INFO", logger="deplan.config.moveit_reader"):
        read_moveit(SCENE, REQUEST, "panda", hold_yaml_locks=False)
    assert "panda_finger_joint2 = 0.065" in caplog.text


def test_pose_goal_sets_the_end_effector_and_tolerances():
    scenario = scenario_from_moveit(SCENE, POSE_REQUEST, "panda", time_limit=2.0)
    assert scenario.robot.ee_frame == "panda_hand"
    np.testing.assert_allclose(scenario.goal, [0.4, 0.2, 0.5])
    np.testing.assert_allclose(scenario.goal_spec.rotation, np.diag([1.0, -1.0, -1.0]), atol=1e-12)
    assert scenario.goal_spec.orientation_tolerance == 0.05
    assert scenario.options.goal_tolerance == 0.005
    assert scenario.options.time_limit == 2.0


def test_base_pose_maps_the_world_into_the_base_frame(problem):
    turned = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # 90 deg about z
    moved = read_moveit(SCENE, REQUEST, "panda", base_pose=((0.0, 0.0, 0.5), turned))
    ball = problem.scenario.obstacles[2].center
    np.testing.assert_allclose(
        moved.scenario.obstacles[2].center, [ball[1], -ball[0], 0.1], atol=1e-12
    )


def test_written_back_scenario_reads_the_same(problem, tmp_path):
    from deplan.config.scenario_writer import write_scenario

    path = write_scenario(problem.scenario, tmp_path / "s.toml")
    again = load_scenario(path)
    assert again.robot.locked_joints["panda_finger_joint1"] == 0.04
    for a, b in zip(again.obstacles, problem.scenario.obstacles):
        np.testing.assert_allclose(a.center, b.center)
        np.testing.assert_allclose(a.rotation, b.rotation)


def _broken(tmp_path: Path, change) -> Path:
    data = _yaml(SCENE)
    change(data)
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    "change, words",
    [
        (
            lambda d: d["world"]["collision_objects"][1]["primitives"][0].update(dimensions=[0.4]),
            "world.collision_objects[1].primitives[0].dimensions = [0.4]: expected [height, "
            "radius]",
        ),
        (
            lambda d: d["world"]["collision_objects"][0]["primitives"][0].update(type="cone"),
            "world.collision_objects[0] (id 'crate') world.collision_objects[0].primitives[0]"
            ".type = cone",
        ),
        (
            lambda d: d["world"]["collision_objects"][2].update(
                meshes=[{"vertices": [], "triangles": []}]
            ),
            "world.collision_objects[2] (id 'ball') has meshes",
        ),
        (
            lambda d: d["world"]["collision_objects"][0]["pose"].update(orientation=[0, 0, 0, 2]),
            "world.collision_objects[0].pose.orientation = [0, 0, 0, 2]: expected a quaternion",
        ),
        (
            lambda d: d["world"]["collision_objects"][0]["header"].update(frame_id="table"),
            "header.frame_id = 'table': expected the world or the robot's base frame",
        ),
        (
            lambda d: d["world"]["collision_objects"][0].update(primitve_poses=[]),
            "has unknown key(s) 'primitve_poses'",
        ),
    ],
)
def test_bad_scene_names_the_field(tmp_path, change, words):
    path = _broken(tmp_path, change)
    with pytest.raises(ScenarioError) as error:
        read_moveit(path, REQUEST, "panda")
    message = str(error.value)
    assert words in message and "\n" not in message


def test_bad_request_names_the_field(tmp_path):
    data = _yaml(REQUEST)
    data["start_state"]["joint_state"]["name"][3] = "elbow"
    path = tmp_path / "request.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(
        ScenarioError, match=r"start_state.joint_state lacks joint\(s\) 'panda_joint4'"
    ):
        read_moveit(SCENE, path, "panda")
    data = _yaml(REQUEST)
    data["goal_constraints"][0]["joint_constraints"][3]["position"] = 0.05
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError, match=r"joint_constraints: joint 'panda_joint4' = 2.865 deg"):
        read_moveit(SCENE, path, "panda")


def test_malformed_yaml_is_one_line(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text("world: [unclosed\n  collision_objects: {\n")
    with pytest.raises(ScenarioError) as error:
        read_moveit(path, REQUEST, "panda")
    assert "malformed YAML" in str(error.value) and "\n" not in str(error.value)


def test_robot_comes_from_the_scene_or_is_asked_for(tmp_path):
    assert scenario_from_moveit(SCENE, REQUEST).robot.name == "panda"
    data = _yaml(SCENE)
    data["robot_model_name"] = "ur5_robotiq85"
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError, match="robot_model_name = 'ur5_robotiq85': expected a known"):
        scenario_from_moveit(path, REQUEST)


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0, err
    return err


def test_cli_bad_moveit_input_is_one_line(tmp_path, capsys):
    assert main(["plan", "--moveit-scene", str(SCENE)]) == 2
    assert "--moveit-scene needs --moveit-request" in _one_line_error(capsys)
    bad = tmp_path / "request.yaml"
    bad.write_text("start_state: {joint_state: {name: [a], position: [1, 2]}}\n")
    assert main(["plan", "--moveit-scene", str(SCENE), "--moveit-request", str(bad)]) == 2
    assert "start_state.joint_state.position has 2 values for 1 names" in _one_line_error(capsys)
    assert main(["plan", str(SCENE), "--robot", "panda"]) == 2
    assert "--robot goes with --moveit-scene" in _one_line_error(capsys)


def _archive(tmp_path: Path) -> Path:
    path = tmp_path / "problems.tar.bz2"
    with tarfile.open(path, "w:bz2") as tar:
        tar.add(DATA / "mbm" / "problems", arcname="problems")
    return path


def test_mbm_family_converts_and_records_refusals(tmp_path):
    out = tmp_path / "suite"
    paths, refusals = mbm.generate(out, ["panda"], _archive(tmp_path), mbm.MbmOptions())
    assert [p.name for p in paths] == ["panda-mbm-box-0001.toml"]
    scenario = load_scenario(paths[0])
    assert scenario.options.cost.safety_margin == 0.002
    assert len(scenario.obstacles) == 3 and not scenario.world.floor
    assert [(r.label, r.kind) for r in refusals] == [("box-0002", "goal outside limits")]
    written = json.loads((out / mbm.REFUSALS_FILE).read_text())
    assert written["converted"] == 1 and written["refused_by_kind"] == {"goal outside limits": 1}
    assert "panda_joint4" in written["refusals"][0]["reason"]
    assert "dropped joints" in paths[0].read_text()


def test_mbm_refuses_a_start_in_collision(tmp_path):
    scene = _yaml(SCENE)
    ball = scene["world"]["collision_objects"][2]
    ball["primitive_poses"][0]["position"] = [0.3, 0.0, 0.5]  # on the ready pose's hand
    ball["primitives"][0]["dimensions"] = [0.15]
    problem = mbm.Problem("box", "panda", 7, scene, _yaml(REQUEST))
    refusal = mbm.convert(problem, mbm.MbmOptions())
    assert isinstance(refusal, mbm.Refusal) and refusal.kind == "start in collision"
    assert "'ball'" in refusal.reason


def test_cli_generates_mbm(tmp_path, capsys):
    out = tmp_path / "suite"
    archive = _archive(tmp_path)
    code = main(
        ["bench", "generate", str(out), "--families", "mbm", "--robots", "panda",
         "--mbm-archive", str(archive), "--mbm-margin", "0.003"]
    )  # fmt: skip
    printed = capsys.readouterr().out
    assert code == 0
    assert "mbm: 1 converted, 1 refused (1 goal outside limits)" in printed
    assert "refused panda box-0002: goal outside limits" in printed
    assert load_scenario(out / "panda-mbm-box-0001.toml").options.cost.safety_margin == 0.003
    assert main(["bench", "generate", str(out), "--families", "mbm", "--robots", "panda"]) == 2
    assert "needs --mbm-archive" in _one_line_error(capsys)
