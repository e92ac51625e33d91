"""Scenario files: the contract keys, and a clear error for each kind of bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import deplan
from conftest import ARM_URDF, BASE_SCENARIO
from deplan.errors import RobotModelError, ScenarioError
from deplan.robot import load_robot
from deplan.robot.capsule_fit import capsule_excess


def replace(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def test_base_scenario_loads(write_scenario):
    s = deplan.load_scenario(write_scenario())
    np.testing.assert_allclose(s.start, np.radians([-60, 30, 60]))
    np.testing.assert_allclose(s.goal, [0.7, 0.4, 0.88])
    assert len(s.obstacles) == 1 and s.obstacles[0].radius == 0.1
    assert s.options.backend == "analytic" and s.options.seed == 3
    assert s.options.de.population == 150 and s.options.cost.obstacle_model == "clearance"


def test_urdf_is_relative_to_the_scenario_file(tmp_path):
    path = tmp_path / "sub" / "s.toml"
    path.parent.mkdir()
    (tmp_path / "arm.urdf").write_text(ARM_URDF.read_text())
    path.write_text(BASE_SCENARIO.replace("{urdf}", "../arm.urdf"))
    assert deplan.load_scenario(path).robot.urdf_path == (tmp_path / "arm.urdf").resolve()


def test_q_in_radians_and_cube_edge(write_scenario):
    text = replace(BASE_SCENARIO, "q_deg = [-60.0, 30.0, 60.0]", "q = [0.1, 0.2, 0.3]")
    text = replace(text, "radius = 0.10", "cube_edge = 0.2")
    s = deplan.load_scenario(write_scenario(text))
    np.testing.assert_allclose(s.start, [0.1, 0.2, 0.3])
    assert s.obstacles[0].radius == pytest.approx(math.sqrt(3) / 2 * 0.2)


def test_obstacle_velocity_defaults_to_static(write_scenario):
    text = replace(BASE_SCENARIO, "velocity = [0.0, -0.30, 0.0]\n", "")
    assert np.all(deplan.load_scenario(write_scenario(text)).obstacles[0].velocity == 0)


def test_planner_tables_are_read(write_scenario):
    text = (
        BASE_SCENARIO
        + """
dt = 0.05
max_steps = 7
goal_tolerance = 0.02
check_resolution = 0.001
[planner.de]
population = 20
generations = 10
cr = 0.5
f = 0.7
[planner.cost]
obstacle_model = "paper"
w_potential = 2.0
w_kinetic = 3.0
w_distance = 4.0
normalize = false
penalty = 500.0
safety_margin = 0.01
energy_scale = 10.0
length_scale = 2.0
"""
    )
    o = deplan.load_scenario(write_scenario(text)).options
    assert (o.dt, o.max_steps, o.goal_tolerance, o.check_resolution) == (0.05, 7, 0.02, 0.001)
    assert (o.de.population, o.de.generations, o.de.cr, o.de.f) == (20, 10, 0.5, 0.7)
    c = o.cost
    assert (c.obstacle_model, c.w_potential, c.w_kinetic, c.w_distance) == ("paper", 2, 3, 4)
    assert (c.normalize, c.penalty, c.safety_margin) == (False, 500.0, 0.01)
    assert (c.energy_scale, c.length_scale) == (10.0, 2.0)


BAD_SCENARIOS = [
    # (what, old, new, message fragment)
    ("non-string name", "[robot]", "name = 3\n[robot]", "name = 3: expected a string"),
    ("unknown top-level key", "[robot]", "colour = 1\n[robot]", "unknown key(s) 'colour'"),
    (
        "unknown robot key",
        'ee_frame = "ee"',
        'ee_frame = "ee"\nee = 1',
        "[robot] has unknown key(s) 'ee'",
    ),
    ("unknown planner key", "seed = 3", "seed = 3\nsed = 4", "[planner] has unknown key(s) 'sed'"),
    (
        "unknown obstacle key",
        "radius = 0.10",
        "radius = 0.10\nradios = 1",
        "unknown key(s) 'radios'",
    ),
    (
        "start vector length",
        "q_deg = [-60.0, 30.0, 60.0]",
        "q_deg = [1.0, 2.0]",
        "has 2 values; expected 3",
    ),
    (
        "goal vector length",
        "position = [0.70, 0.40, 0.88]",
        "position = [0.7, 0.4]",
        "has 2 values; expected 3",
    ),
    (
        "center vector length",
        "center = [0.05, 1.00, 0.95]",
        "center = [0.05]",
        "has 1 values; expected 3",
    ),
    (
        "non-numeric vector",
        "position = [0.70, 0.40, 0.88]",
        'position = [0.7, "a", 0.8]',
        "list of 3 numbers",
    ),
    ("NaN in goal", "position = [0.70, 0.40, 0.88]", "position = [0.7, nan, 0.8]", "finite"),
    ("inf in velocity", "velocity = [0.0, -0.30, 0.0]", "velocity = [inf, 0.0, 0.0]", "finite"),
    ("NaN dt", "seed = 3", "seed = 3\ndt = nan", "dt = nan"),
    ("negative radius", "radius = 0.10", "radius = -0.1", "radius = -0.1: expected a number > 0"),
    ("zero radius", "radius = 0.10", "radius = 0.0", "expected a number > 0"),
    (
        "negative cube edge",
        "radius = 0.10",
        "cube_edge = -0.2",
        "cube_edge = -0.2: expected a number > 0",
    ),
    (
        "radius and cube edge",
        "radius = 0.10",
        "radius = 0.1\ncube_edge = 0.2",
        "exactly one of 'radius'",
    ),
    ("no radius", "radius = 0.10", "", "exactly one of 'radius'"),
    ("zero dt", "seed = 3", "seed = 3\ndt = 0.0", "dt = 0.0: expected a number >= 0.0001"),
    ("negative dt", "seed = 3", "seed = 3\ndt = -0.1", "dt = -0.1"),
    ("zero tolerance", "seed = 3", "seed = 3\ngoal_tolerance = 0", "goal_tolerance = 0"),
    ("negative tolerance", "seed = 3", "seed = 3\ngoal_tolerance = -1.0", "goal_tolerance = -1.0"),
    ("zero population", "seed = 3", "seed = 3\n[planner.de]\npopulation = 0", "population = 0"),
    ("population 3", "seed = 3", "seed = 3\n[planner.de]\npopulation = 3", "population = 3"),
    (
        "float population",
        "seed = 3",
        "seed = 3\n[planner.de]\npopulation = 15.5",
        "population = 15.5",
    ),
    (
        "unknown de key",
        "seed = 3",
        "seed = 3\n[planner.de]\nF = 0.5",
        "[planner.de] has unknown key(s) 'F'",
    ),
    (
        "unknown cost key",
        "seed = 3",
        "seed = 3\n[planner.cost]\nweight = 1",
        "[planner.cost] has unknown",
    ),
    (
        "bad obstacle model",
        "seed = 3",
        'seed = 3\n[planner.cost]\nobstacle_model = "bubble"',
        "obstacle_model = 'bubble'",
    ),
    ("bad backend", 'backend = "analytic"', 'backend = "mujoco"', "backend = 'mujoco'"),
    (
        "zero margin",
        "seed = 3",
        "seed = 3\n[planner.cost]\nsafety_margin = 0.0",
        "safety_margin = 0.0",
    ),
    (
        "negative weight",
        "seed = 3",
        "seed = 3\n[planner.cost]\nw_kinetic = -1.0",
        "w_kinetic = -1.0",
    ),
    ("string number", "seed = 3", 'seed = 3\ndt = "0.1"', "dt = '0.1': expected a number"),
    (
        "boolean normalize",
        "seed = 3",
        "seed = 3\n[planner.cost]\nnormalize = 1",
        "normalize = 1: expected true or false",
    ),
    ("negative seed", "seed = 3", "seed = -3", "seed = -3"),
    (
        "start outside limits",
        "q_deg = [-60.0, 30.0, 60.0]",
        "q_deg = [170.0, 30.0, 60.0]",
        "joint 'joint1' = 170.000 deg is outside its limits",
    ),
    (
        "q and q_deg",
        "q_deg = [-60.0, 30.0, 60.0]",
        "q_deg = [0.0, 0.0, 0.0]\nq = [0.0, 0.0, 0.0]",
        "exactly one of 'q'",
    ),
    ("missing goal", "[goal]\nposition = [0.70, 0.40, 0.88]", "", "missing 'goal'"),
    ("unknown ee_frame", 'ee_frame = "ee"', 'ee_frame = "gripper"', "unknown ee_frame 'gripper'"),
]


@pytest.mark.parametrize(
    "what, old, new, message", BAD_SCENARIOS, ids=[b[0] for b in BAD_SCENARIOS]
)
def test_bad_scenario_is_refused_with_a_clear_message(write_scenario, what, old, new, message):
    path = write_scenario(replace(BASE_SCENARIO, old, new))
    with pytest.raises((ScenarioError, RobotModelError)) as info:
        deplan.load_scenario(path)
    text = str(info.value)
    assert message in text
    assert "\n" not in text, "messages are one line"
    assert str(path) in text, "messages name the file"


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="scenario file not found"):
        deplan.load_scenario(tmp_path / "nope.toml")


def test_malformed_toml(write_scenario):
    with pytest.raises(ScenarioError, match="malformed TOML"):
        deplan.load_scenario(write_scenario("[robot\nurdf = 1"))


def test_missing_urdf(write_scenario, tmp_path):
    with pytest.raises(RobotModelError, match="URDF not found"):
        deplan.load_scenario(write_scenario(urdf=tmp_path / "missing.urdf"))


# --- URDF problems -----------------------------------------------------------------------------


def test_malformed_urdf(arm_variant):
    path = arm_variant(("</robot>", "</robt>"))
    with pytest.raises(RobotModelError, match="not valid XML"):
        load_robot(path, "ee")


def test_non_robot_root(tmp_path):
    path = tmp_path / "x.urdf"
    path.write_text("<sdf/>")
    with pytest.raises(RobotModelError, match="expected <robot>"):
        load_robot(path, "ee")


def test_capsule_inside_geometry_is_not_silently_dropped(arm_variant):
    path = arm_variant(
        (
            r'<geometry><cylinder radius="0.06" length="0.4318"/></geometry>\s*</collision>',
            '<geometry><capsule radius="0.06" length="0.4318"/></geometry></collision>',
        )
    )
    with pytest.raises(
        RobotModelError, match=r"link 'link2' has a <collision> whose <geometry> holds <capsule>"
    ):
        load_robot(path, "ee")


def test_plain_cylinder_gets_a_fitted_capsule(arm_variant):
    """Without the capsule tag Pinocchio loads a cylinder: deplan fits a capsule around it."""
    path = arm_variant(
        (r'<collision_checking><capsule name="link3_capsule"/></collision_checking>', "")
    )
    robot = load_robot(path, "ee", use_cache=False)
    cap = robot.capsules[2]
    assert (cap.link, cap.source) == ("link3", "fitted-collision")
    # the cylinder (r = 0.045, 0 <= z <= 0.4331) lies inside, and the capsule is barely larger
    angle = np.linspace(0, 2 * np.pi, 721)
    rim = np.stack([0.045 * np.cos(angle), 0.045 * np.sin(angle)], axis=1)
    for z in (0.0, 0.4331):
        points = np.hstack([rim, np.full((len(rim), 1), z)])
        excess = capsule_excess(cap.a, cap.b, cap.radius, points, np.zeros(len(points)))
        assert excess.max() <= 1e-12
    assert 0.045 <= cap.radius <= 0.046
    assert -1e-9 <= min(cap.a[2], cap.b[2]) and max(cap.a[2], cap.b[2]) <= 0.4331 + 1e-9


def test_negative_mass(arm_variant):
    path = arm_variant(('<mass value="17.4"/>', '<mass value="-17.4"/>'))
    with pytest.raises(RobotModelError, match="link 'link2' has mass -17.4 kg"):
        load_robot(path, "ee")


def test_zero_mass(arm_variant):
    path = arm_variant(('<mass value="4.8"/>', '<mass value="0.0"/>'))
    with pytest.raises(RobotModelError, match="joint 'joint3' carries a total mass of 0.0 kg"):
        load_robot(path, "ee")


def test_unphysical_inertia(arm_variant):
    path = arm_variant(('izz="0.0313', 'izz="0.9313'))
    with pytest.raises(RobotModelError, match="link 'link2' has inertia principal moments"):
        load_robot(path, "ee")


def test_continuous_joint_is_refused(arm_variant):
    path = arm_variant(
        ('<joint name="joint1" type="revolute">', '<joint name="joint1" type="continuous">')
    )
    with pytest.raises(RobotModelError, match="joint 'joint1' is continuous"):
        load_robot(path, "ee")


def _strip(kind: str) -> list[tuple[str, str]]:
    if kind == "collision":
        return [
            (
                rf'<collision name="link{k}_capsule">.*?</collision>\s*'
                r"<collision_checking>.*?</collision_checking>",
                "",
            )
            for k in (1, 2, 3)
        ]
    return [(r"<visual>.*?</visual>", "") for _ in (1, 2, 3)]


def test_visual_geometry_is_used_without_collision_geometry(arm_variant):
    robot = load_robot(arm_variant(*_strip("collision")), "ee", use_cache=False)
    assert [c.source for c in robot.capsules] == ["fitted-visual"] * 3
    assert [c.link for c in robot.capsules] == ["link1", "link2", "link3"]


def test_robot_without_any_geometry(arm_variant):
    path = arm_variant(*_strip("collision"), *_strip("visual"))
    with pytest.raises(RobotModelError, match="has no collision or visual geometry"):
        load_robot(path, "ee", use_cache=False)


def test_the_readme_scenario_example_is_a_valid_scenario():
    """The commented example under "Scenario format" loads, every value as written."""
    from pathlib import Path

    from deplan.config.scenario import parse_scenario, tomllib

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text()
    section = readme[readme.index("## Scenario format") :]
    begin = section.index("```toml\n") + len("```toml\n")
    block = section[begin : section.index("\n```", begin)]
    path = root / "examples" / "readme-example.toml"
    scenario = parse_scenario(tomllib.loads(block), str(path), path.parent)
    opts = scenario.options
    assert opts.method == "path" and opts.path.restarts == 1 and opts.de.population == 150
    assert scenario.robot.nq == 3 and len(scenario.obstacles) >= 1
