"""Robots: the arm's model data, its loading from a URDF, collision capsules, known arms.

* :mod:`~deplan.robot.model` -- :class:`Robot`, :class:`Capsule` (immutable data);
* :mod:`~deplan.robot.loading` -- :func:`load_robot` (URDF checks, locks, limits);
* :mod:`~deplan.robot.capsules`, :mod:`~deplan.robot.capsule_fit`,
  :mod:`~deplan.robot.capsule_cache` -- collision capsules and self-collision pairs;
* :mod:`~deplan.robot.urdf_checks` -- what Pinocchio's URDF parser lets through;
* :mod:`~deplan.robot.known` -- arms known by name (example-robot-data and the package's
  own ``data`` folder).

The names below load on first use (Pinocchio with them), so that listing the known arms
(:mod:`deplan.robot.known`) does not import Pinocchio.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_PUBLIC = {
    "GRAVITY": "deplan.robot.model",
    "Capsule": "deplan.robot.model",
    "CapsuleSpec": "deplan.robot.model",
    "LimitOverrides": "deplan.robot.model",
    "Robot": "deplan.robot.model",
    "frame_id": "deplan.robot.model",
    "load_robot": "deplan.robot.loading",
}

__all__ = ["GRAVITY", "Capsule", "CapsuleSpec", "LimitOverrides", "Robot", "frame_id", "load_robot"]

if TYPE_CHECKING:
    from deplan.robot.loading import load_robot
    from deplan.robot.model import GRAVITY, Capsule, CapsuleSpec, LimitOverrides, Robot, frame_id


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562); submodules are found as usual."""
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'deplan.robot' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
