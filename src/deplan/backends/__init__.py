"""Backends: batched physics of one robot (the interface is :mod:`deplan.backends.base`).

* ``analytic`` (:mod:`~deplan.backends.analytic`) -- the paper's closed forms, 3-DOF arm
  only: the oracle;
* ``pinocchio`` (:mod:`~deplan.backends.pinocchio_backend`) -- any URDF arm, Pinocchio
  and Coal per call: the reference.

The registry (:mod:`~deplan.backends.registry`) lists them by name.
"""

from __future__ import annotations

import importlib

import numpy as np

from deplan.backends.base import Backend
from deplan.backends.registry import BACKEND_NAMES, BACKENDS
from deplan.errors import BackendError
from deplan.robot import Robot

__all__ = ["BACKENDS", "BACKEND_NAMES", "Backend", "backend_class", "make_backend"]


def backend_class(name: str) -> type:
    """The class of the backend called ``name``."""
    try:
        module, cls = BACKENDS[name].split(":")
    except KeyError:
        raise BackendError(
            f"unknown backend '{name}'; expected one of: {', '.join(BACKENDS)}"
        ) from None
    return getattr(importlib.import_module(module), cls)


def make_backend(name: str, robot: Robot, obstacle_radius: np.ndarray) -> Backend:
    """Build the backend called ``name`` for ``robot`` and obstacle spheres of the given radii."""
    return backend_class(name)(robot, obstacle_radius)
