"""The one Registry type: every name-selected choice of deplan is one."""

from __future__ import annotations

import sys
from dataclasses import dataclass

import pytest

from deplan.errors import BackendError, DeplanError
from deplan.registry import Entry, Registry


def test_a_text_target_is_imported_on_first_load_only():
    registry = Registry("thing", [Entry("dumps", "json:dumps", "JSON text")])
    assert registry.names == ("dumps",)
    assert registry["dumps"].summary == "JSON text"
    assert registry.load("dumps")({"a": 1}) == '{"a": 1}'
    direct = Registry("thing", [Entry("len", len)])
    assert direct.load("len") is len


def test_an_unknown_name_is_a_one_line_error_with_a_near_miss():
    registry = Registry("planning method", [Entry("greedy", len), Entry("path", len)])
    with pytest.raises(DeplanError) as caught:
        registry.entry("gredy")
    message = str(caught.value)
    assert "\n" not in message
    assert "unknown planning method 'gredy'" in message
    assert "did you mean 'greedy'" in message and "greedy, path" in message
    with pytest.raises(BackendError):
        Registry("backend", [Entry("kernel", len)], BackendError).load("gpu")


def test_a_name_registered_twice_is_refused():
    with pytest.raises(ValueError, match="registered twice"):
        Registry("thing", [Entry("a", len), Entry("a", str)])


def test_entries_carry_their_own_facts():
    @dataclass(frozen=True)
    class Runner(Entry):
        parallel: bool = False

    registry = Registry("runner", [Runner("one", len), Runner("many", len, parallel=True)])
    assert [registry[n].parallel for n in registry] == [False, True]


def test_every_registry_of_deplan_is_one_and_lists_without_importing():
    before = set(sys.modules)
    from deplan.config.backends import BACKENDS
    from deplan.config.methods import METHODS
    from deplan.config.online_options import PLANNERS

    for registry in (METHODS, BACKENDS, PLANNERS):
        assert isinstance(registry, Registry)
        assert all(isinstance(e.target, str) for e in registry.values())
    loaded = set(sys.modules) - before
    assert not any(m.startswith(("numba", "pinocchio", "deplan.planning")) for m in loaded)
    from deplan.bench.executors import EXECUTORS
    from deplan.bench.online_contenders import CONTENDERS as ONLINE

    assert isinstance(EXECUTORS, Registry) and isinstance(ONLINE, Registry)
    assert EXECUTORS["dask"].takes_scheduler and not EXECUTORS["local"].takes_scheduler
