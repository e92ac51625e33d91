"""Plan files: plan JSON (``deplan.plan/2``; ``/1`` is still read) and CSV, written from a
:class:`~deplan.planning.result.Plan` and read back as a :class:`PlanFile`.

The public face of :mod:`deplan.io.plan_writer` (JSON and CSV out),
:mod:`deplan.io.plan_record` (:class:`PlanFile`) and :mod:`deplan.io.plan_reader`
(JSON in).  The contract keys (``docs/plan-format.md``) are read by the validator, the
viewer and outside tools; other keys may be added, those never renamed.
"""

from deplan.io.plan_reader import FORMATS, parse_plan, read_plan
from deplan.io.plan_record import PlanFile
from deplan.io.plan_writer import (
    FORMAT,
    plan_to_dict,
    write_plan_csv,
    write_plan_json,
    write_trajectory_csv,
)

__all__ = [
    "FORMAT",
    "FORMATS",
    "PlanFile",
    "parse_plan",
    "plan_to_dict",
    "read_plan",
    "write_plan_csv",
    "write_plan_json",
    "write_trajectory_csv",
]
