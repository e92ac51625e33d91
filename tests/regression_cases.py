"""The regression guard's cases: scenario + options that must always give the same plan.

Each case is a scenario file (an example, or one written by the seeded generator) and
option changes that keep it quick.  Shared by ``scripts/record_regression.py`` (records
the waypoints) and ``test_regression.py`` (re-plans and compares bit for bit).
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import deplan

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
QUICK_PATH = {"population": 16, "generations": 12, "restarts": 0}
QUICK_DE = {"population": 40, "generations": 30}


GENERATED = Path(__file__).resolve().parent / "data" / "regression"


def records_path() -> Path:
    """The records for this process's numerical configuration: OpenBLAS's kernel decides
    the last bits of numpy's products, which the seeded searches amplify.  With
    ``OPENBLAS_CORETYPE`` set (as on some machines, for older OpenBLAS builds), that
    kernel's records; else those of OpenBLAS's own choice (``plans.json``)."""
    core = os.environ.get("OPENBLAS_CORETYPE", "").strip().lower()
    return GENERATED / (f"plans-openblas-{core}.json" if core else "plans.json")


def _scenario(source: str):
    """An example by file name, or ``generated/<file>``: a scenario written by
    ``deplan bench generate tests/data/regression --robots arm3dof --families
    paper,blocker,crowded --count 1 --seed 2026``."""
    if source == "paper-pinocchio":
        return deplan.load_scenario(EXAMPLES / "paper.toml").with_options(backend="pinocchio")
    if source.startswith("generated/"):
        return deplan.load_scenario(GENERATED / source.removeprefix("generated/"))
    return deplan.load_scenario(EXAMPLES / source)


#: name -> (scenario source, method (None: the scenario's), max_steps or None, quick budgets)
CASES: dict[str, tuple[str, str | None, int | None, bool]] = {
    "paper-default": ("paper.toml", None, None, False),
    "paper-greedy": ("paper.toml", "greedy", None, False),
    "paper-pinocchio-greedy": ("paper-pinocchio", "greedy", 6, True),
    "paper-path": ("paper.toml", "path", None, True),
    "paper-rescue": ("paper.toml", "rescue", None, True),
    "static-path": ("static.toml", "path", None, True),
    "ur5-greedy": ("ur5.toml", "greedy", 4, True),
    "panda-greedy": ("panda.toml", "greedy", 3, True),
    "gen-paper-path": ("generated/arm3dof-paper-000.toml", "path", 40, True),
    "gen-blocker-rescue": ("generated/arm3dof-blocker-000.toml", "rescue", 60, True),
    "gen-crowded-greedy": ("generated/arm3dof-crowded-000.toml", "greedy", 40, False),
}


def case_scenario(name: str):
    source, method, max_steps, quick = CASES[name]
    scenario = _scenario(source)
    options = scenario.options
    # no wall-clock stop: a first run compiles the kernels inside the time limit, and under
    # load that once cut ur5-greedy to 0 steps
    changes: dict = {"time_limit": 3600.0}
    if method is not None:
        changes["method"] = method
    if max_steps is not None:
        changes["max_steps"] = max_steps
    if quick:
        changes["path"] = dataclasses.replace(options.path, **QUICK_PATH)
        changes["de"] = dataclasses.replace(options.de, **QUICK_DE)
    return scenario.with_options(**changes)


def plan_case(name: str):
    return deplan.plan(case_scenario(name))
