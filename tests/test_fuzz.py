"""Fuzzing the scenario reader: malformed scenario dicts either give a Scenario or raise a
DeplanError whose message is one line -- never any other exception.

The dicts start from the paper's scenario (``scenario_to_dict`` of ``examples/paper.toml``)
and are mutated: values replaced with wrong types, NaN, inf, huge and negative numbers,
empty and wrong-length lists, unicode strings; keys deleted or added; lists cut or grown.
The planner's and the loop's options are fuzzed too, and planned (or simulated) end to end:
every numeric option has physical bounds (:mod:`deplan.schema`), so that no value reaches
the arithmetic as an overflow or an allocation beyond memory.
The suite runs a fixed, derandomized subset; set ``DEPLAN_FUZZ_EXAMPLES=5000`` for more.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import deplan
from conftest import EXAMPLES
from deplan import schema
from deplan.config import scenario as reader
from deplan.config.online_options import OnlineOptions
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario_writer import scenario_to_dict

EXAMPLES_TO_RUN = int(os.environ.get("DEPLAN_FUZZ_EXAMPLES", "200"))
#: every fuzz test: the same cases on every run, no time limit per case
FUZZ = settings(
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
PAPER_SCENARIO = deplan.load_scenario(EXAMPLES / "paper.toml")
BASE = scenario_to_dict(PAPER_SCENARIO, EXAMPLES)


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


@settings(FUZZ, max_examples=EXAMPLES_TO_RUN)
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


@settings(FUZZ, max_examples=max(20, EXAMPLES_TO_RUN // 2))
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
        (("robot", "drive", "torque_constant"), [-(10**400)], "torque_constant = [-1000"),
        (("robot", "drive", "resistance"), 10**5000, "expected finite numbers"),
    ],
    ids=lambda v: ".".join(map(str, v)) if isinstance(v, tuple) else "-",
)
def test_the_finds_of_the_fuzzer_stay_fixed(path, value, words):
    data = copy.deepcopy(BASE)
    _at(data, path[:-1])[path[-1]] = value
    assert words in check_from_dict(data)


# --- options as well as tables, planned end to end --------------------------------------

#: the planner table the end-to-end cases start from: the greedy loop of two steps, with
#: DE budgets small enough that a case plans in milliseconds
QUICK_PLANNER = {
    "method": "greedy", "max_steps": 2, "de": {"population": 8, "generations": 3},
    "path": {"population": 6, "generations": 2, "via_points": 2, "restarts": 0},
}  # fmt: skip
#: options whose every valid value must be tried, but whose large valid values make a
#: case slow (a DE budget, a sample count): a drawn value within bounds above CHEAP is
#: folded back into the small ones
COSTLY = {"population", "generations", "via_points", "samples_per_step", "energy_samples",
          "restarts"}  # fmt: skip
CHEAP = 12


def _option_specs(cls: type, prefix: tuple = ()) -> list[tuple[tuple, schema.Spec]]:
    """``(path, spec)`` of every value option of ``cls`` and its sub-tables."""
    out = []
    for name, spec in schema.specs(cls).items():
        if spec.kind == "table":
            out += _option_specs(schema._table_class(cls, name), (*prefix, name))
        else:
            out.append(((*prefix, name), spec))
    return out


PLANNER_SPECS = [
    (path, spec)
    for path, spec in _option_specs(PlannerOptions)
    if path not in (("method",), ("max_steps",))  # fixed: method greedy or path, 2 steps
]


def _edges(spec: schema.Spec) -> list:
    """The bounds of ``spec`` and the numbers either side of each."""
    out = []
    for bound in (spec.minimum, spec.maximum, spec.above):
        if bound is None:
            continue
        if spec.kind == "integer":
            out += [int(bound) - 1, int(bound), int(bound) + 1]
        else:
            out += [bound, math.nextafter(bound, -math.inf), math.nextafter(bound, math.inf)]
    return out


def option_values(spec: schema.Spec) -> st.SearchStrategy:
    """Values for one option: anything (``values``), its kind's special numbers, its
    bounds' edges and values within them."""
    if spec.kind == "choice":
        return st.one_of(st.sampled_from(spec.choices), scalars)
    if spec.kind in ("boolean", "string"):
        return st.one_of(st.booleans(), scalars)
    low = spec.minimum if spec.minimum is not None else spec.above
    inside: st.SearchStrategy
    if spec.kind == "integer":
        low = 0 if low is None else int(low)
        high = low + 1000 if spec.maximum is None else int(spec.maximum)
        inside = st.integers(low, high)
    else:
        low = -1e6 if low is None else low
        high = 1e6 if spec.maximum is None else spec.maximum
        inside = st.floats(low, high, exclude_min=spec.above is not None)
    edges = _edges(spec)
    return st.one_of(inside, st.sampled_from(edges) if edges else inside, numbers, scalars)


def _cheap(path: tuple, spec: schema.Spec, value: Any) -> Any:
    if path[-1] not in COSTLY or spec.problem(value) is not None or value <= CHEAP:
        return value
    return int(spec.minimum or 0) + value % CHEAP


def _set_option(planner: dict, path: tuple, value: Any) -> None:
    table = planner
    for key in path[:-1]:
        table = table.setdefault(key, {})
    table[path[-1]] = value


def _with_options(scenario: Any, changes: dict) -> Any:
    """``scenario.with_options``: nested tables through ``replace`` of their objects."""
    top = {k: v for k, v in changes.items() if not isinstance(v, dict)}
    for name, sub in changes.items():
        if isinstance(sub, dict):
            top[name] = dataclasses.replace(getattr(scenario.options, name), **sub)
    return scenario.with_options(**top)


def check_plan(data: dict, api_changes: dict | None = None) -> str:
    """Read ``data`` (then apply ``api_changes`` through ``with_options``) and plan it:
    "ok" (or the plan's status), or the one-line message of its DeplanError."""
    try:
        scenario = deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
        if api_changes:
            scenario = _with_options(scenario, api_changes)
        return deplan.plan(scenario).status
    except deplan.DeplanError as exc:
        message = str(exc)
        assert message and "\n" not in message and "\r" not in message, repr(message)
        return message


def quick_base(method: str = "greedy") -> dict:
    data = copy.deepcopy(BASE)
    planner = data.setdefault("planner", {})
    for key, value in QUICK_PLANNER.items():
        planner[key] = {**planner.get(key, {}), **value} if isinstance(value, dict) else value
    planner["method"] = method
    return data


@settings(FUZZ, max_examples=EXAMPLES_TO_RUN)
@given(st.data())
def test_fuzzed_options_and_tables_plan_or_give_one_line_errors(data):
    """1 to 4 planner options set to anything (bounds' edges, values within them, wrong
    kinds), through the scenario dict or ``with_options``, and up to 2 mutations of the
    other tables: the scenario plans (greedy or path, two steps) or says in one line what
    is wrong."""
    method = data.draw(st.sampled_from(["greedy", "greedy", "greedy", "path"]), label="method")
    scenario = quick_base(method)
    changes: dict = {}
    for _ in range(data.draw(st.integers(1, 4))):
        path, spec = data.draw(st.sampled_from(PLANNER_SPECS), label="option")
        _set_option(changes, path, _cheap(path, spec, data.draw(option_values(spec))))
    through_api = data.draw(st.booleans(), label="with_options")
    if not through_api:
        for key, value in changes.items():
            _set_option(scenario["planner"], (key,), value) if not isinstance(value, dict) \
                else scenario["planner"].setdefault(key, {}).update(value)
    tables = {k: v for k, v in scenario.items() if k != "planner"}
    for _ in range(data.draw(st.integers(0, 2), label="table mutations")):
        _mutate(tables, data.draw)
    scenario = {**tables, "planner": scenario["planner"]}
    check_plan(scenario, changes if through_api else None)


ONLINE_SPECS = _option_specs(OnlineOptions)
#: simulated time a case may take, in ticks and seconds of horizon: longer valid values are
#: folded back (a case stays well under a second)
ONLINE_TICKS, ONLINE_HORIZON = 4, 0.3


def _quick_online(table: dict) -> dict:
    """``table`` with the evaluations clock and, where valid, a short run: a deadline of at
    most ONLINE_TICKS ticks, a horizon of at most ONLINE_HORIZON s, small DE budgets."""
    out = {"clock": "evaluations", "population": 6, "generations": 2, "path_population": 4,
           "path_generations": 1, **table}  # fmt: skip
    period = out.get("replan_period", OnlineOptions.replan_period)
    if schema.specs(OnlineOptions)["replan_period"].problem(period) is None:
        for key, most in (("deadline", ONLINE_TICKS * period), ("horizon", ONLINE_HORIZON)):
            value = out.get(key, getattr(OnlineOptions, key))
            if schema.specs(OnlineOptions)[key].problem(value) is None and value > most:
                out[key] = most
    return out


@settings(FUZZ, max_examples=max(10, EXAMPLES_TO_RUN // 10))
@given(st.data())
def test_fuzzed_online_options_simulate_or_give_one_line_errors(data):
    """1 to 3 ``[online]`` options set to anything: ``deplan.simulate`` runs the paper's
    scenario a few ticks, or says in one line what is wrong."""
    table: dict = {}
    for _ in range(data.draw(st.integers(1, 3))):
        path, spec = data.draw(st.sampled_from(ONLINE_SPECS), label="option")
        table[path[-1]] = _cheap(path, spec, data.draw(option_values(spec)))
    try:
        options = OnlineOptions.from_table(_quick_online(table))
        deplan.simulate(PAPER_SCENARIO, options)
    except deplan.DeplanError as exc:
        assert str(exc) and "\n" not in str(exc), repr(str(exc))


@pytest.mark.parametrize(
    "changes, words",
    [
        ({("cost", "safety_margin"): 5e-324}, "safety_margin = 5e-324: expected a number >="),
        ({("dt",): 1e308}, "dt = 1e+308: expected a number >= 0.0001, <= 10 (s)"),
        ({("dt",): 10**30}, "dt = 1000000000000000000000000000000: expected a number >= 0.0001"),
        ({("check_resolution",): 5e-324}, "check_resolution = 5e-324"),
        # the retry of a search that found nothing (twice the stretch, one more restart)
        # stays within the bounds
        ({("path", "max_stretch"): 1000.0}, "ok"),
    ],
    ids=lambda v: ".".join(".".join(p) for p in v) if isinstance(v, dict) else "-",
)
def test_the_finds_of_the_options_fuzzer_stay_fixed(changes, words):
    for through_api in (False, True):
        data = quick_base("path")
        planner = {}
        for path, value in changes.items():
            _set_option(planner, path, value)
        if not through_api:
            for key, value in planner.items():
                data["planner"][key] = {**data["planner"].get(key, {}), **value} \
                    if isinstance(value, dict) else value
        result = check_plan(data, planner if through_api else None)
        assert (result in ("reached", "not_reached")) if words == "ok" else (words in result)


def test_robot_joint_rates_are_bounded():
    data = quick_base()
    data["robot"]["limits"] = {"velocity": [1e300] * 3}
    assert "[robot.limits] velocity = [1e+300, 1e+300, 1e+300]: expected > 0, <= 1000" in (
        check_plan(data)
    )
    with pytest.raises(deplan.DeplanError, match="horizon = 30.0: expected at most 1000 ticks"):
        OnlineOptions(replan_period=0.001, horizon=30.0)
