"""deplan: energy-optimal robot-arm path planning among moving obstacles with DE.

Typical use::

    import deplan
    scenario = deplan.load_scenario("examples/paper.toml")
    plan = deplan.plan(scenario)
    deplan.write_plan_json(plan, "plan.json")
"""

from deplan.config.scenario import Scenario, load_scenario
from deplan.errors import DeplanError, PlanFileError, RobotModelError, ScenarioError
from deplan.io.plan_file import read_plan, write_plan_csv, write_plan_json
from deplan.planning import plan
from deplan.planning.result import Plan
from deplan.robot import Robot, load_robot

__version__ = "0.2.0"

__all__ = [
    "DeplanError",
    "Plan",
    "PlanFileError",
    "Robot",
    "RobotModelError",
    "Scenario",
    "ScenarioError",
    "load_robot",
    "load_scenario",
    "plan",
    "read_plan",
    "write_plan_csv",
    "write_plan_json",
]
