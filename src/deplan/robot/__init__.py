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

from typing import TYPE_CHECKING

from deplan.lazy import lazy_getattr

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


__getattr__ = lazy_getattr("deplan.robot", globals(), _PUBLIC)
