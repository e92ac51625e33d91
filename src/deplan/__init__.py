"""deplan: energy-optimal robot-arm path planning among moving obstacles with DE.

Typical use::

    import deplan
    scenario = deplan.Scenario.from_toml("examples/paper.toml")
    plan = deplan.plan(scenario)
    plan.to_json("plan.json")
    report = deplan.validate("plan.json")
    print(plan.status, report.valid)

The public names (``__all__``, documented in ``docs/api.md``) are imported on first use,
so that ``import deplan`` -- and the command line's ``deplan --help`` -- stays quick: the
planner's numba kernels, Pinocchio and matplotlib load only when something needs them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from deplan.lazy import lazy_getattr

__version__ = "0.2.0"

#: public name -> the module that defines it
_PUBLIC: dict[str, str] = {
    "DeplanError": "deplan.errors",
    "OptionError": "deplan.errors",
    "PlanFileError": "deplan.errors",
    "RobotModelError": "deplan.errors",
    "ScenarioError": "deplan.errors",
    "Scenario": "deplan.config.scenario",
    "load_scenario": "deplan.config.scenario",
    "read_moveit": "deplan.config.moveit_reader",
    "scenario_from_moveit": "deplan.config.moveit_reader",
    "plan": "deplan.planning",
    "Plan": "deplan.planning.result",
    "PlanFile": "deplan.io.plan_file",
    "read_plan": "deplan.io.plan_file",
    "write_plan_csv": "deplan.io.plan_file",
    "write_plan_json": "deplan.io.plan_file",
    "ValidationReport": "deplan.validate",
    "Robot": "deplan.robot.model",
    "load_robot": "deplan.robot.loading",
    "simulate": "deplan.online",
    "OnlineOptions": "deplan.config.online_options",
    "OnlineRun": "deplan.online.record",
}

__all__ = [  # every name of _PUBLIC, and validate
    "DeplanError",
    "OnlineOptions",
    "OnlineRun",
    "OptionError",
    "Plan",
    "PlanFile",
    "PlanFileError",
    "Robot",
    "RobotModelError",
    "Scenario",
    "ScenarioError",
    "ValidationReport",
    "load_robot",
    "load_scenario",
    "plan",
    "read_moveit",
    "read_plan",
    "scenario_from_moveit",
    "simulate",
    "validate",
    "write_plan_csv",
    "write_plan_json",
]

if TYPE_CHECKING:  # what static tools see; at run time these load on first use
    from deplan import validate
    from deplan.config.moveit_reader import read_moveit, scenario_from_moveit
    from deplan.config.online_options import OnlineOptions
    from deplan.config.scenario import Scenario, load_scenario
    from deplan.errors import (
        DeplanError,
        OptionError,
        PlanFileError,
        RobotModelError,
        ScenarioError,
    )
    from deplan.io.plan_file import PlanFile, read_plan, write_plan_csv, write_plan_json
    from deplan.online import simulate
    from deplan.online.record import OnlineRun
    from deplan.planning import plan
    from deplan.planning.result import Plan
    from deplan.robot.loading import load_robot
    from deplan.robot.model import Robot
    from deplan.validate import ValidationReport


_lazy = lazy_getattr("deplan", globals(), _PUBLIC)


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562); other names are not attributes, so
    that ``from deplan import schema`` still finds the submodule."""
    if name == "validate":
        # ``deplan.validate`` is the validator module, and calling it validates a plan
        # (``deplan.validate(plan_or_path)``): a function of that name would be replaced
        # by the module as soon as anything imported ``deplan.validate``.
        return importlib.import_module("deplan.validate")
    return _lazy(name)


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
