"""The API's error contract: every bad argument to ``Scenario.with_options`` and the public
constructors (the scenario, its options, obstacles, keyframes, the world) raises a
``DeplanError`` with a one-line message -- never a bare TypeError or ValueError."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import deplan
from conftest import EXAMPLES
from deplan.config.method_options import CostOptions, PathOptions
from deplan.config.online_options import OnlineOptions
from deplan.config.planner_options import PlannerOptions
from deplan.errors import DeplanError, OptionError
from deplan.optimize.options import DEOptions
from deplan.world import Keyframes, Obstacle, World

SCENARIO = deplan.load_scenario(EXAMPLES / "static.toml")
CLASSES = (PlannerOptions, CostOptions, PathOptions, DEOptions, OnlineOptions, World)
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.lists(st.floats(allow_nan=True), max_size=4),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.sampled_from([object(), b"\x00", np.zeros(3), np.full((2, 2), np.nan), 1j, (1, 2, 3)]),
)
NAMES = st.one_of(
    st.sampled_from(["methd", "sed", "dt", "seed", "method", "max_steps"]),
    st.text(min_size=1, max_size=8),
)


def field_names(cls) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.init]


def one_line(error: DeplanError) -> None:
    text = str(error)
    assert text and "\n" not in text and "\r" not in text


def test_an_unknown_option_name_says_did_you_mean():
    with pytest.raises(OptionError, match=r"'methd'.*\(did you mean 'method'\?\)"):
        SCENARIO.with_options(methd="greedy")
    with pytest.raises(OptionError, match=r"PlannerOptions\(\).*did you mean 'seed'"):
        PlannerOptions(sed=3)
    with pytest.raises(OptionError, match=r"Obstacle\(\).*did you mean 'center'"):
        Obstacle(centre=(0, 0, 0), radius=0.1)
    with pytest.raises(OptionError, match=r"too many positional"):
        World(True, 0.0, 3)


def _calls(call) -> None:
    try:
        call()
    except DeplanError as error:
        one_line(error)


@settings(
    max_examples=150, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck)
)
@given(changes=st.dictionaries(NAMES, JUNK, max_size=3))
def test_with_options_raises_only_deplan_errors(changes):
    _calls(lambda: SCENARIO.with_options(**changes))


@settings(
    max_examples=150, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck)
)
@given(data=st.data())
def test_options_constructors_raise_only_deplan_errors(data):
    cls = data.draw(st.sampled_from(CLASSES))
    names = st.one_of(st.sampled_from(field_names(cls)), NAMES)
    kwargs = data.draw(st.dictionaries(names, JUNK, max_size=3))
    _calls(lambda: cls(**kwargs))


@settings(
    max_examples=150, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck)
)
@given(data=st.data())
def test_obstacle_and_keyframes_raise_only_deplan_errors(data):
    names = st.one_of(st.sampled_from(field_names(Obstacle)), NAMES)
    kwargs = data.draw(st.dictionaries(names, JUNK, max_size=4))
    kwargs.setdefault("center", data.draw(st.one_of(JUNK, st.just((0.0, 0.0, 1.0)))))
    _calls(lambda: Obstacle(**kwargs))
    t, centers = data.draw(JUNK), data.draw(JUNK)
    _calls(lambda: Keyframes(t, centers))


@settings(
    max_examples=100, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck)
)
@given(data=st.data())
def test_scenario_constructor_raises_only_deplan_errors(data):
    base = {f.name: getattr(SCENARIO, f.name) for f in dataclasses.fields(SCENARIO) if f.init}
    names = st.one_of(st.sampled_from(sorted(base)), NAMES)
    junk = data.draw(st.dictionaries(names, JUNK, min_size=1, max_size=2))
    _calls(lambda: deplan.Scenario(**{**base, **junk}))


def test_a_good_call_still_works():
    assert SCENARIO.with_options(method="greedy", seed=3).options.seed == 3
    assert math.isclose(PlannerOptions(dt=0.2).dt, 0.2)


def test_a_keyword_named_self_is_an_unknown_argument():
    """A keyword ``self`` (a newer hypothesis drew it) is an unknown argument, not a
    TypeError about ``self`` given twice."""
    from deplan.errors import OptionError

    with pytest.raises(OptionError, match="self"):
        Obstacle(self=None, center=(0.0, 0.0, 1.0))
    with pytest.raises(OptionError, match="self"):
        deplan.load_scenario(EXAMPLES / "paper.toml").with_options(self=1)
