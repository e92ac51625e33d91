"""The start configuration checked as the scenario reader words it (``[start] ...``), and a
hint for degrees given where radians are expected."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from deplan.errors import shown
from deplan.robot import Robot


def start_problem(robot: Robot, start: Any, key: str = "q") -> str | None:
    """What is wrong with ``start`` (rad) as the start of ``robot``, in the words of the
    scenario reader (``[start] ...``), or None: one finite number per joint, each within
    the joint's limits."""
    try:
        array = np.array(start, dtype=float)
    except OverflowError:
        return f"[start] {key} = {shown(start)}: expected finite numbers (rad)"
    except (TypeError, ValueError):
        return f"[start] {key} = {shown(start)}: expected a list of {robot.nq} numbers (rad)"
    if array.ndim != 1:
        return f"[start] {key} = {shown(start)}: expected a list of {robot.nq} numbers (rad)"
    if len(array) != robot.nq:
        return f"[start] {key} has {len(array)} values; expected {robot.nq} (rad)"
    if not np.all(np.isfinite(array)):
        return f"[start] {key} = {array.tolist()}: expected finite numbers (rad)"
    outside = (array < robot.lower) | (array > robot.upper)
    if outside.any():
        j = int(np.argmax(outside))
        return (
            f"[start] joint '{robot.joint_names[j]}' = {math.degrees(array[j]):.3f} deg is "
            f"outside its limits [{math.degrees(robot.lower[j]):.3f}, "
            f"{math.degrees(robot.upper[j]):.3f}] deg{_degrees_hint(robot, array, key)}"
        )
    return None


def _degrees_hint(robot: Robot, array: np.ndarray, key: str) -> str:
    """``"; these look like degrees: write q_deg = [...]"`` when radians given as ``q``
    are out of range, some beyond a turn (2 pi) and none beyond 360, and read as degrees
    within every limit."""
    largest = float(np.abs(array).max(initial=0.0))
    if key != "q" or largest > 360.0 or largest <= 2.0 * math.pi:  # radians up to a turn
        return ""
    as_radians = np.radians(array)
    if np.any(as_radians < robot.lower) or np.any(as_radians > robot.upper):
        return ""
    values = ", ".join(f"{v:g}" for v in array)
    return f"; these look like degrees: write q_deg = [{values}] (q is in rad)"
