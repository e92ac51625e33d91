"""Backends: batched physics of one robot (see :mod:`deplan.backends.base`)."""

from __future__ import annotations

import numpy as np

from deplan.backends.analytic import AnalyticBackend, PaperArm
from deplan.backends.base import Backend
from deplan.backends.pinocchio_backend import PinocchioBackend
from deplan.errors import BackendError
from deplan.robot import Robot

BACKENDS = {"analytic": AnalyticBackend, "pinocchio": PinocchioBackend}

__all__ = ["AnalyticBackend", "Backend", "BACKENDS", "PaperArm", "PinocchioBackend", "make_backend"]


def make_backend(name: str, robot: Robot, obstacle_radius: np.ndarray) -> Backend:
    """Build the backend called ``name`` for ``robot`` and obstacle spheres of the given radii."""
    try:
        cls = BACKENDS[name]
    except KeyError:
        raise BackendError(
            f"unknown backend '{name}'; expected one of: {', '.join(BACKENDS)}"
        ) from None
    return cls(robot, obstacle_radius)
