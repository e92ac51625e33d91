"""Beyond greedy: the whole-path method and greedy-with-rescue."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import deplan
from conftest import PAPER_ARM, scenario_text
from deplan.backends import make_backend
from deplan.io.plan_file import parse_plan, plan_to_dict
from deplan.motion.energy import motion_energy
from deplan.motion.metrics import end_effector_path
from deplan.planning.whole_path import PathOptions, PathProblem
from deplan.validate import validate_plan

BLOCKER = scenario_text(
    start={"q": [-1.8871938847563716, -0.7314763926534977, 0.3652608434224307]},
    goal={"position": [0.21459986230515438, 0.7697479709188952, 0.9718516966490304]},
    # a static sphere on the straight end-effector route
    obstacles=[
        {"center": [0.3355604559680512, 0.40040679285728925, 1.2138130892537575],
         "radius": 0.087},
    ],
    planner={"backend": "analytic", "max_steps": 100, "seed": 0},
)  # fmt: skip

LONG_WAY = scenario_text(
    # no leaning back: the mirror pose (yaw + 180, pitches negated) is ruled out
    robot={**PAPER_ARM, "limits": {"lower_deg": [-160.0, 0.0, 0.0]}},
    start={"q_deg": [150.0, 30.0, 60.0]},
    # the end effector of q = (-150, 30, 60) degrees: reached only the long way round
    goal={"position": [-0.3245, -0.56205049, 1.03394977]},
    planner={"backend": "analytic", "max_steps": 120, "seed": 0},
)

# three moving spheres (a paper-family scenario): the greedy loop is overtaken and collides
OVERTAKEN = scenario_text(
    start={"q": [-0.21874131827309373, -0.03492414060675797, -1.5190449154799948]},
    goal={"position": [0.43702729257195305, 0.6144014822465893, 0.9147723188227318]},
    obstacles=[
        {"center": [0.4159884906400593, 0.37971647645447065, 1.0423668098586651],
         "velocity": [-0.11029946261893715, -0.2049801481934223, -0.03377235852319711],
         "radius": 0.06987875856963013},
        {"center": [-0.3445349603988407, -0.516359646407906, 0.8661428736833955],
         "velocity": [0.14723946176549438, -0.003059447830379719, -0.09086916288376796],
         "radius": 0.09103478311011215},
        {"center": [-0.17741055724146063, 0.5028922902972097, 0.8853355624305599],
         "velocity": [0.0023935527588442, -0.2417995143345882, -0.0069792486093419055],
         "radius": 0.054127925178565184},
    ],
    planner={"backend": "analytic", "max_steps": 100, "seed": 1},
)  # fmt: skip


def valid(plan) -> bool:
    return validate_plan(parse_plan(plan_to_dict(plan), plan.urdf)).valid


def _scenario(tmp_path_factory, name: str, text: str):
    """Write ``text`` as NAME.toml and load it."""
    path = tmp_path_factory.mktemp(name) / f"{name}.toml"
    path.write_text(text)
    return deplan.load_scenario(path)


@pytest.fixture(scope="module")
def blocker(tmp_path_factory):
    return _scenario(tmp_path_factory, "blocker", BLOCKER)


@pytest.fixture(scope="module")
def long_way(tmp_path_factory):
    return _scenario(tmp_path_factory, "long_way", LONG_WAY)


@pytest.fixture(scope="module")
def overtaken(tmp_path_factory):
    return _scenario(tmp_path_factory, "overtaken", OVERTAKEN)


@pytest.fixture(scope="module")
def blocker_path_plan(blocker):
    return deplan.plan(blocker.with_options(method="path"))


def test_greedy_stalls_in_front_of_the_blocker(blocker):
    plan = deplan.plan(blocker.with_options(method="greedy"))
    assert plan.status == "not_reached"
    assert plan.goal_error > 0.03


def test_path_method_gets_round_the_blocker(blocker_path_plan):
    plan = blocker_path_plan
    assert plan.status == "reached" and plan.method == "path"
    assert valid(plan)
    assert plan.greedy_energy is None  # the greedy plan stalled: no saving to show


def test_rescue_gets_round_the_blocker(blocker):
    plan = deplan.plan(blocker.with_options(method="rescue"))
    assert plan.status == "reached" and plan.rescued_at_step is not None
    assert valid(plan)
    doc = plan_to_dict(plan)
    assert doc["method"] == "rescue" and doc["rescued_at_step"] == plan.rescued_at_step


@pytest.mark.slow
def test_rescue_when_an_obstacle_overtakes_the_greedy_loop(overtaken):
    greedy = deplan.plan(overtaken.with_options(method="greedy"))
    assert greedy.status == "collision"  # no greedy step keeps clear of the overtaking ball
    plan = deplan.plan(overtaken.with_options(method="rescue"))
    assert plan.status == "reached" and plan.rescued_at_step is not None
    assert plan.rescued_at_step < len(greedy.q) - 1
    assert valid(plan)
    # the greedy cost's records were cut with the path: one entry per step
    assert len(plan.potential_change) == len(plan.q) - 1 == len(plan.obstacle_term)


@pytest.mark.slow
def test_the_long_way_round_at_a_joint_limit(long_way):
    goal = end_effector_path(
        long_way.robot.model, long_way.robot.ee_frame_id, np.radians([[-150.0, 30.0, 60.0]])
    )[0]
    np.testing.assert_allclose(long_way.goal, goal, atol=1e-6)
    greedy = deplan.plan(long_way.with_options(method="greedy"))
    assert greedy.status == "not_reached"
    assert np.degrees(greedy.q[-1, 0]) == pytest.approx(160.0)  # pinned at the limit
    for method in ("path", "rescue"):
        plan = deplan.plan(long_way.with_options(method=method))
        assert plan.status == "reached", (method, plan.message)
        assert valid(plan)
        assert np.degrees(plan.q[-1, 0]) == pytest.approx(-150.0, abs=1.0)  # 300 degrees of yaw


def test_empty_scene_energy_no_higher_than_the_straight_joint_path(paper_scenario):
    scenario = dataclasses.replace(paper_scenario, obstacles=())
    plan = deplan.plan(scenario.with_options(method="path"))
    assert plan.status == "reached"
    backend = make_backend("analytic", scenario.robot, np.zeros(0))
    opts = scenario.options
    problem = PathProblem(
        scenario.robot,
        backend,
        scenario.obstacle_set,
        scenario.goal,
        scenario.start,
        0.0,
        opts.dt,
        opts.max_steps,
        opts.goal_tolerance,
        opts.cost.safety_margin,
        scenario.robot.arm_length,
        PathOptions(),
        power=scenario.robot.drive.power,  # the plan's energy model: electrical
    )
    rng = np.random.default_rng(5)
    problem.seeds(rng, None)
    from deplan.planning.ik import ik_solutions

    straight = []
    for end in ik_solutions(scenario.robot, scenario.goal, scenario.start, rng):
        for knots in (problem.line_knots(end), problem.cubic_knots(end)):
            for stretch in (0.05, 0.25, 0.5):
                decoded = problem.decode(problem.encode(knots, stretch), 40)
                if decoded.feasible:
                    straight.append(decoded.energy)
    assert straight
    assert plan.metrics.energy_model == "electrical"
    energy = motion_energy(scenario.robot.model, plan.t, plan.q, scenario.robot.drive.power).energy
    assert energy == pytest.approx(plan.metrics.planned_energy)
    assert energy <= min(straight) + 1e-9
    assert energy <= plan.energy_over_time[0, 1] + 1e-9  # no dearer than the engine's motion


def test_path_method_is_deterministic(blocker, blocker_path_plan):
    again = deplan.plan(blocker.with_options(method="path"))
    assert again.q.tobytes() == blocker_path_plan.q.tobytes()


def test_bad_method_is_refused(write_scenario):
    from conftest import BASE_SCENARIO

    with pytest.raises(deplan.ScenarioError, match="method = 'astar'"):
        deplan.load_scenario(write_scenario(BASE_SCENARIO.replace('"greedy"', '"astar"')))
    with pytest.raises(deplan.ScenarioError, match=r"\[planner.path\] via_points = 0"):
        deplan.load_scenario(write_scenario(BASE_SCENARIO + "[planner.path]\nvia_points = 0\n"))
