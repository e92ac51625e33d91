"""Robots: the arm's model data, its loading from a URDF, collision capsules, known arms.

* :mod:`~deplan.robot.model` -- :class:`Robot`, :class:`Capsule` (immutable data);
* :mod:`~deplan.robot.loading` -- :func:`load_robot` (URDF checks, locks, limits);
* :mod:`~deplan.robot.capsules`, :mod:`~deplan.robot.capsule_fit`,
  :mod:`~deplan.robot.capsule_cache` -- collision capsules and self-collision pairs;
* :mod:`~deplan.robot.urdf_checks` -- what Pinocchio's URDF parser lets through;
* :mod:`~deplan.robot.known` -- arms known by name (example-robot-data).
"""

from deplan.robot.loading import load_robot  # noqa: E402  (after the data it builds)
from deplan.robot.model import GRAVITY, Capsule, CapsuleSpec, LimitOverrides, Robot, frame_id

__all__ = ["GRAVITY", "Capsule", "CapsuleSpec", "LimitOverrides", "Robot", "frame_id", "load_robot"]
