"""Objects built directly in Python are checked as the scenario reader checks them:
obstacles, scenarios, and the bounds of the planner options."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import deplan
from conftest import BASE_SCENARIO, EXAMPLES
from deplan.config.scenario_writer import scenario_to_dict
from deplan.errors import ScenarioError
from deplan.world.obstacles import MAX_SPEED, Obstacle


def one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


# --- obstacles ------------------------------------------------------------------------------


@pytest.mark.parametrize("radius", [-0.1, 0.0, math.nan, math.inf, "0.1", True, None])
def test_obstacle_with_a_bad_radius_is_refused(radius):
    with pytest.raises(ScenarioError) as info:
        Obstacle(np.zeros(3), radius)
    assert one_line(info) == f"Obstacle radius = {radius!r}: expected a finite number > 0 (m)"
    assert isinstance(info.value, deplan.DeplanError)


@pytest.mark.parametrize(
    "center", [[0.0, 1.0], [0.0, 1.0, 2.0, 3.0], [], "abc", None, [[0, 0, 0]], ["a", 1, 2]]
)
def test_obstacle_center_not_of_length_3_is_refused(center):
    with pytest.raises(ScenarioError) as info:
        Obstacle(center, 0.1)
    text = one_line(info)
    assert text.startswith(f"Obstacle center = {center!r}: expected a list of 3 numbers (m)")


@pytest.mark.parametrize("velocity", [[0.0, 1.0], np.zeros(4), [0.0, math.nan, 0.0]])
def test_obstacle_velocity_not_3_finite_numbers_is_refused(velocity):
    with pytest.raises(ScenarioError, match=r"^Obstacle velocity = .*: expected .*3.*\(m/s\)$"):
        Obstacle(np.zeros(3), 0.1, velocity)


def test_obstacle_faster_than_the_bound_is_refused():
    Obstacle(np.zeros(3), 0.1, [MAX_SPEED, 0.0, 0.0])  # at the bound: accepted
    with pytest.raises(ScenarioError) as info:
        Obstacle(np.zeros(3), 0.1, [1e9, 0.0, 0.0])
    assert one_line(info) == (
        "Obstacle velocity = [1000000000.0, 0.0, 0.0]: a speed of 1e+09 m/s; "
        "expected at most 100 m/s"
    )


def test_obstacle_stores_float_arrays():
    o = Obstacle([0, 1, 2], 1, [0, 0, 1])
    assert o.center.dtype == float and o.velocity.dtype == float and o.radius == 1.0
    np.testing.assert_array_equal(o.center_at(2.0), [0.0, 1.0, 4.0])


def test_scenario_file_refuses_a_fast_obstacle_naming_it(write_scenario):
    text = BASE_SCENARIO.replace("velocity = [0.0, -0.30, 0.0]", "velocity = [0.0, -1e9, 0.0]")
    with pytest.raises(ScenarioError) as info:
        deplan.load_scenario(write_scenario(text))
    assert "[obstacle 1] velocity = [0.0, -1000000000.0, 0.0]" in one_line(info)
    assert "expected at most 100 m/s" in str(info.value)


# --- scenarios ------------------------------------------------------------------------------


def test_scenario_with_a_start_of_the_wrong_length_is_refused(paper_scenario):
    with pytest.raises(ScenarioError) as info:
        dataclasses.replace(paper_scenario, start=np.zeros(2))
    assert one_line(info) == "scenario 'paper': [start] q has 2 values; expected 3 (rad)"


def test_scenario_start_outside_the_limits_has_the_readers_message(paper_scenario, tmp_path):
    start = np.array([0.0, 0.0, math.radians(170.0)])
    with pytest.raises(ScenarioError) as direct:
        dataclasses.replace(paper_scenario, start=start)
    data = scenario_to_dict(paper_scenario, EXAMPLES)
    data["start"] = {"q": start.tolist()}
    with pytest.raises(ScenarioError) as read:
        deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
    reason = "[start] joint 'joint3' = 170.000 deg is outside its limits [-135.000, 135.000] deg"
    assert one_line(direct) == f"scenario 'paper': {reason}"
    assert one_line(read) == f"scenario: {reason}"


@pytest.mark.parametrize(
    "changes, words",
    [
        ({"start": [0.0, math.nan, 0.0]}, "[start] q = [0.0, nan, 0.0]: expected finite numbers"),
        ({"start": "abc"}, "[start] q = 'abc': expected a list of 3 numbers"),
        ({"goal": [0.0, 1.0]}, "[goal] position = [0.0, 1.0]: expected 3 finite numbers (m)"),
        ({"goal": [0.0, math.inf, 1.0]}, "[goal] position"),
        ({"obstacles": ("ball",)}, "obstacle 1 = 'ball': expected an Obstacle"),
        ({"options": {"seed": 1}}, "options = {'seed': 1}: expected PlannerOptions"),
    ],
)
def test_scenario_built_directly_is_checked(paper_scenario, changes, words):
    with pytest.raises(ScenarioError) as info:
        dataclasses.replace(paper_scenario, **changes)
    assert words in one_line(info)


def test_scenario_built_directly_stores_arrays(paper_scenario):
    built = deplan.Scenario(
        paper_scenario.robot,
        [0.0, 0.1, 0.2],
        (0.7, 0.4, 0.88),
        [Obstacle([0.0, 1.0, 1.0], 0.1)],
        paper_scenario.options,
    )
    assert built.start.dtype == float and built.goal.dtype == float
    assert isinstance(built.obstacles, tuple) and len(built.obstacle_set) == 1


# --- bounds of the options ------------------------------------------------------------------


def _paper_dict() -> dict:
    return scenario_to_dict(deplan.load_scenario(EXAMPLES / "paper.toml"), EXAMPLES)


@pytest.mark.parametrize(
    "table, key, value, bound",
    [
        ("de", "population", 10**30, "<= 100000"),
        ("de", "generations", 100_001, "<= 100000"),
        ("path", "population", 10**6, "<= 100000"),
        ("path", "via_points", 51, "<= 50"),
        ("path", "samples_per_step", 1001, "<= 1000"),
        ("path", "energy_samples", 10**9, "<= 1000"),
        (None, "max_steps", 10**6, "<= 100000"),
    ],
)
def test_huge_option_values_are_refused_clearly(table, key, value, bound):
    data = _paper_dict()
    where = data["planner"] if table is None else data["planner"].setdefault(table, {})
    where[key] = value
    with pytest.raises(ScenarioError) as info:
        deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
    name = "[planner]" if table is None else f"[planner.{table}]"
    assert f"{name} {key} = {value}: expected an integer" in one_line(info)
    assert bound in str(info.value)


def test_huge_integers_for_numbers_are_refused_not_overflowing():
    data = _paper_dict()
    data["planner"]["dt"] = 10**400
    with pytest.raises(ScenarioError, match=r"\[planner\] dt = .*: expected a number >= 0.0001"):
        deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
    data = _paper_dict()
    data["obstacle"][0]["radius"] = 10**400
    with pytest.raises(ScenarioError, match=r"\[obstacle 1\] radius = .*: expected"):
        deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
