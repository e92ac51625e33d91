"""The ``[robot.drive]`` table of a scenario: the drives behind the electrical energy
(:mod:`deplan.robot.drive`).

``preset`` names the known arm whose drive defaults to start from (default: the arm's
own name, when it is a known arm); any per-joint parameter given replaces the default, in
SI units (one number per joint, or one number for every joint); ``regeneration`` is
``bus`` (the default), ``none`` or ``full``; ``idle_power`` (W) the controller's
constant draw.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from deplan.config.table_reader import TableReader
from deplan.errors import shown
from deplan.robot.drive import PARAMETERS, REGENERATION, DriveOverrides
from deplan.schema import is_finite

DRIVE_KEYS = {"preset", "regeneration", "idle_power", *PARAMETERS}


def read_drive(source: str, data: Any) -> DriveOverrides | None:
    """The overrides of a ``[robot.drive]`` table (None when there is none)."""
    if data is None:
        return None
    table = TableReader(source, "robot.drive", data, DRIVE_KEYS)
    values = {}
    for key, (unit, _) in PARAMETERS.items():
        if table.has(key):
            values[key] = _per_joint(table, key, unit)
    return DriveOverrides(
        preset=table.string("preset") if table.has("preset") else None,
        values=values,
        regeneration=(
            table.choice("regeneration", "bus", REGENERATION) if table.has("regeneration") else None
        ),
        idle_power=(
            table.number("idle_power", nonnegative=True, unit="W")
            if table.has("idle_power")
            else None
        ),
    )


def _per_joint(table: TableReader, key: str, unit: str) -> np.ndarray:
    value = table.data[key]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
    ):
        table.fail(
            f"[robot.drive] {key} = {shown(value)}: expected a number or a list of numbers "
            f"(one per joint{', ' + unit if unit else ''})"
        )
    if not all(is_finite(v) for v in value):  # an int beyond a float too
        table.fail(
            f"[robot.drive] {key} = {shown(value)}: expected finite numbers "
            f"(one per joint{', ' + unit if unit else ''})"
        )
    return np.asarray(value, dtype=float)
