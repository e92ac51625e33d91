"""The independent validator: ``deplan.validate(plan_or_path)`` checks a plan.

It checks a :class:`~deplan.planning.result.Plan` just planned, a plan file read with
``deplan.read_plan`` or the path of one, with the plan's data, the URDF (Pinocchio) and
Coal only -- not the planner's cost, backends or collision sweep -- and returns a
:class:`ValidationReport` whose ``valid`` is the verdict and ``problems`` says what is
wrong, one sentence each.

* :mod:`deplan.validate.report` -- the checks of one plan and the report
  (:func:`validate_plan`, :func:`validate`);
* :mod:`deplan.validate.motion` -- the executed motion (``trajectory``): its limits,
  consistency and rest, and its collision samples;
* :mod:`deplan.validate.world` -- the obstacles and the floor in Coal, measured
  continuously in time.

This package is callable: ``deplan.validate`` names it (``from deplan.validate import
validate_plan`` works), and calling it is :func:`validate`.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path
from typing import TYPE_CHECKING

from deplan.validate.report import DEFAULT_SPACING, ValidationReport, validate, validate_plan

if TYPE_CHECKING:
    from deplan.io.plan_record import PlanFile
    from deplan.planning.result import Plan

__all__ = ["DEFAULT_SPACING", "ValidationReport", "validate", "validate_plan"]


class _CallableModule(types.ModuleType):
    """This package, callable: ``deplan.validate(plan_or_path)`` is :func:`validate`."""

    def __call__(
        self, plan_or_path: Plan | PlanFile | str | Path, spacing: float = DEFAULT_SPACING
    ) -> ValidationReport:
        return validate(plan_or_path, spacing)


sys.modules[__name__].__class__ = _CallableModule
