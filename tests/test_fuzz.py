"""Fuzzing the scenario reader: malformed scenario dicts either give a Scenario or raise a
DeplanError whose message is one line -- never any other exception.

The dicts start from the paper's scenario (``scenario_to_dict`` of ``tests/data/paper_urdf.toml``)
and are mutated: values replaced with wrong types, NaN, inf, huge and negative numbers,
empty and wrong-length lists, unicode strings; keys deleted or added; lists cut or grown.
The suite runs a fixed, derandomized subset; set ``DEPLAN_FUZZ_EXAMPLES=5000`` for more.
"""

from __future__ import annotations

import copy
import math
import os
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import deplan
from conftest import EXAMPLES, PAPER_URDF
from deplan import schema
from deplan.config import scenario as reader
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario_writer import scenario_to_dict

EXAMPLES_TO_RUN = int(os.environ.get("DEPLAN_FUZZ_EXAMPLES", "200"))
# the paper's scenario with its arm from the URDF file (the reader's file paths are fuzzed)
BASE = scenario_to_dict(deplan.load_scenario(PAPER_URDF), EXAMPLES)


def _option_names(cls: type) -> set[str]:
    names = set()
    for name, spec in schema.specs(cls).items():
        names.add(name)
        if spec.kind == "table":
            names |= _option_names(schema._table_class(cls, name))
    return names


#: keys the reader knows, so that added keys often reach real parsing (not only "unknown key")
KNOWN_KEYS = sorted(
    reader.TOP_KEYS
    | reader.ROBOT_KEYS
    | reader.LIMIT_KEYS
    | reader.CAPSULE_KEYS
    | reader.START_KEYS
    | reader.GOAL_KEYS
    | reader.OBSTACLE_KEYS
    | _option_names(PlannerOptions)
)
SPECIAL_NUMBERS = [
    0, -1, 1, 2**31, 2**63, -(2**63), 10**9, 10**30, -(10**30), 10**400, -(10**400),
    1e9, -1e9, 1e300, -1e300, 5e-324, -0.0, math.nan, math.inf, -math.inf,
]  # fmt: skip
SPECIAL_STRINGS = [
    "", " ", "arm3dof", "ur5", "ee", "joint1", "../urdf/arm3dof.urdf", "analytic",
    "pinocchio", "greedy", "path", "clearance", "nan", "1e9", "\n", "a\nb", "é∑😀", "\x00",
    "/", ".", "..",
]  # fmt: skip

numbers = st.one_of(
    st.integers(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(SPECIAL_NUMBERS),
)
scalars = st.one_of(
    st.none(),
    st.booleans(),
    numbers,
    st.text(max_size=12),
    st.sampled_from(SPECIAL_STRINGS),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=7),
        st.dictionaries(
            st.one_of(st.sampled_from(KNOWN_KEYS), st.text(max_size=8)), inner, max_size=4
        ),
    ),
    max_leaves=12,
)
keys = st.one_of(st.sampled_from(KNOWN_KEYS), st.text(max_size=10))


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every place in ``node`` (dict keys and list indices), the root included."""
    out = [prefix]
    if isinstance(node, dict):
        for key, value in node.items():
            out += _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            out += _paths(value, (*prefix, index))
    return out


def _at(node: Any, path: tuple) -> Any:
    for step in path:
        node = node[step]
    return node


def _mutate(data: dict, draw: Any) -> None:
    """One random change to ``data``, in place."""
    path = draw(st.sampled_from(_paths(data)))
    target = _at(data, path)
    parent = _at(data, path[:-1]) if path else None
    kind = draw(st.sampled_from(["replace", "delete", "add", "resize", "scale"]))
    if kind == "replace" and path:
        parent[path[-1]] = draw(values)
    elif kind == "delete" and path:
        del parent[path[-1]]
    elif kind == "add" and isinstance(target, dict):
        target[draw(keys)] = draw(values)
    elif kind == "resize" and isinstance(target, list):
        if target and draw(st.booleans()):
            del target[draw(st.integers(0, len(target) - 1)) :]
        else:
            target.extend(draw(st.lists(values, min_size=1, max_size=3)))
    elif kind == "scale" and path and isinstance(target, (int, float)):
        factor = draw(st.sampled_from([-1, 0, 1e-9, 1e9, 10**30, math.inf, math.nan]))
        try:
            parent[path[-1]] = target * factor
        except OverflowError:
            parent[path[-1]] = math.inf
    elif path:  # the change drawn does not fit the place: replace the value instead
        parent[path[-1]] = draw(values)


def check_from_dict(data: dict) -> str:
    """``Scenario.from_dict(data)``: "ok", or the one-line message of its DeplanError."""
    try:
        scenario = deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
    except deplan.DeplanError as exc:
        message = str(exc)
        assert message and "\n" not in message and "\r" not in message, repr(message)
        return message
    assert isinstance(scenario, deplan.Scenario)
    return "ok"


@settings(
    max_examples=EXAMPLES_TO_RUN,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(st.data())
def test_malformed_scenario_dicts_give_a_scenario_or_one_line_errors(data):
    scenario = copy.deepcopy(BASE)
    for _ in range(data.draw(st.integers(1, 3))):
        _mutate(scenario, data.draw)
    check_from_dict(scenario)


LINKS = st.sampled_from(["base_link", "link1", "link2", "link3", "ee", "world", "nope", ""])
SMALL = st.floats(-4.0, 4.0)
PATHS = st.sampled_from([".", "..", "/", "/dev/null", "paper.toml", "nope", "\x00", "a\nb"])
ROBOT_KEYS = st.fixed_dictionaries(
    {},
    optional={
        "limits": st.dictionaries(
            st.sampled_from(sorted(reader.LIMIT_KEYS)),
            st.one_of(st.lists(SMALL, min_size=3, max_size=3), st.lists(numbers, max_size=4)),
            max_size=3,
        ),
        "capsule": st.lists(
            st.fixed_dictionaries(
                {
                    "link": LINKS,
                    "a": st.lists(SMALL, min_size=3, max_size=3),
                    "b": st.one_of(st.lists(SMALL, min_size=3, max_size=3), st.lists(numbers)),
                    "radius": st.one_of(st.floats(0.0, 2.0), numbers),
                }
            ),
            max_size=3,
        ),
        "locked_joints": st.dictionaries(
            st.sampled_from(["joint1", "joint2", "joint3", "nope", ""]),
            st.one_of(SMALL, numbers, scalars),
            max_size=3,
        ),
        "package_dirs": st.one_of(
            st.lists(st.one_of(PATHS, st.text(max_size=5)), max_size=3), values
        ),
        "srdf": st.one_of(PATHS, st.sampled_from(["../urdf/arm3dof.urdf"]), values),
        "self_collision": st.one_of(st.booleans(), values),
        "ee_frame": st.one_of(LINKS, values),
    },
)


@settings(
    max_examples=max(20, EXAMPLES_TO_RUN // 2),
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(ROBOT_KEYS, st.sampled_from(["urdf", "name", "both", "none"]))
def test_robot_tables_give_a_scenario_or_one_line_errors(extras, how):
    """The robot table's optional keys, with values of about the right shape, reach the
    URDF loader, the capsules, the limits and the SRDF."""
    scenario = copy.deepcopy(BASE)
    if how in ("name", "none"):
        del scenario["robot"]["urdf"], scenario["robot"]["ee_frame"]
    if how in ("name", "both"):
        scenario["robot"]["name"] = "arm3dof"
    scenario["robot"].update(extras)
    check_from_dict(scenario)


def test_the_unmutated_dict_is_a_scenario():
    assert check_from_dict(copy.deepcopy(BASE)) == "ok"


@pytest.mark.parametrize(
    "path, value, words",
    [
        (("planner", "de", "population"), 10**30, "[planner.de] population = 10000000000"),
        (("obstacle", 0, "velocity"), [1e9, 0.0, 0.0], "[obstacle 1] velocity"),
        (("planner", "dt"), 10**400, "[planner] dt"),
        (("start", "q"), [10**400, 0, 0], "[start] q"),
        (("goal", "position"), [0.0, "x", 0.0], "[goal] position"),
        (("robot", "urdf"), "a\nb.urdf", "URDF"),
        (("name",), 10**5000, "name = <a int too large to print>"),
        (("robot", "limits"), {"velocity": [1e-300, -1, 10**400]}, "[robot.limits]"),
        (("robot", "urdf"), "\x00", "[robot] urdf = '\\x00': a path may not hold a NUL"),
        (("robot", "srdf"), "a\x00", "[robot] srdf = 'a\\x00': a path may not hold a NUL"),
        (("robot", "package_dirs"), ["\x00"], "[robot] package_dirs = ['\\x00']: expected"),
        (("robot", "locked_joints"), {"joint1": 10**400}, "[robot] locked_joints = {'joint1'"),
    ],
    ids=lambda v: ".".join(map(str, v)) if isinstance(v, tuple) else "-",
)
def test_the_finds_of_the_fuzzer_stay_fixed(path, value, words):
    data = copy.deepcopy(BASE)
    _at(data, path[:-1])[path[-1]] = value
    assert words in check_from_dict(data)
