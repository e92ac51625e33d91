"""Backends: batched physics of one robot (the interface is :mod:`deplan.backends.base`).

* ``analytic`` (:mod:`~deplan.backends.analytic`) -- the paper's closed forms, 3-DOF arm
  only: the oracle;
* ``pinocchio`` (:mod:`~deplan.backends.pinocchio_backend`) -- any URDF arm, Pinocchio
  and Coal per call: the reference;
* ``kernel`` (:mod:`~deplan.backends.kernel_backend`) -- any revolute URDF arm, compiled:
  the default.

Each is built for one robot and one set of obstacles of any shape
(:mod:`~deplan.backends.obstacles`: the shapes and the checked pairs it keeps).

The registry (:mod:`~deplan.config.backends`) lists them by name.
"""

from __future__ import annotations

import numpy as np

from deplan.backends.base import Backend
from deplan.config.backends import BACKEND_NAMES, BACKENDS
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet

__all__ = ["BACKENDS", "BACKEND_NAMES", "Backend", "backend_class", "make_backend"]


def backend_class(name: str) -> type:
    """The class of the backend called ``name`` (:data:`deplan.config.backends.BACKENDS`)."""
    return BACKENDS.load(name)


def make_backend(
    name: str,
    robot: Robot,
    obstacles: ObstacleSet | np.ndarray,
    floor_margin: float | None = None,
) -> Backend:
    """Build the backend called ``name`` for ``robot`` among ``obstacles``: an
    :class:`ObstacleSet` (any shape, the floor included), or a 1-D array of sphere radii (m)
    for callers that know only spheres.  ``floor_margin`` (m, default the default safety
    margin) is the margin of the floor exemption
    (:func:`deplan.robot.floor_contact.floor_exempt`); planning passes its safety margin."""
    return backend_class(name)(robot, obstacles, floor_margin)
