"""The engine's collision checker: the compiled checks of :mod:`.edges` for one scenario.

Built once per search from the scenario's kernel backend (its compiled kinematics, shape
table with the floor's exemptions, self pairs) and its world's courses; counts the
states it checks.  ``margin`` (m) is the clearance every sampled state keeps and
``resolution`` (m) the sample spacing, :data:`SPACING` margins (below 2), so that every
checked edge keeps at least ``margin - resolution / 2 > 0`` all along (:mod:`.edges`).
"""

from __future__ import annotations

import numpy as np

from deplan.backends.kernel_backend import KernelBackend
from deplan.planning.feasible import edges
from deplan.planning.feasible.course import Course
from deplan.world.obstacle_set import ObstacleSet

#: the sample spacing of the edge checks, in margins: a free edge keeps at least
#: ``(1 - SPACING / 2)`` of the margin all along
SPACING = 1.8


class Checker:
    """Collision checks of states and edges among ``obstacles`` (module docstring)."""

    def __init__(self, backend: KernelBackend, obstacles: ObstacleSet, margin: float) -> None:
        kernel = backend.kernel
        self.course = Course.of(obstacles)
        self._kin, self._caps = kernel.tree.kin, kernel.caps
        self._shapes = backend.shape_table.args
        self._pairs = np.ascontiguousarray(kernel.pairs, dtype=np.int64)
        self._args = self.course.args
        self.rho = np.ascontiguousarray(backend.robot.motion_radius(), dtype=float)
        self.speed = float(self.course.speed)
        self.samples = 0
        self.keep(margin)

    def keep(self, margin: float) -> None:
        """Check for ``margin`` (m) from now on, samples :data:`SPACING` margins apart."""
        self.margin = float(margin)
        self.resolution = SPACING * self.margin

    @property
    def moving(self) -> bool:
        """Whether any obstacle moves (then time matters)."""
        return self.course.moving

    def clearance(self, Q: np.ndarray, T: np.ndarray) -> np.ndarray:
        """Smallest signed clearance (m) of each configuration ``Q[m]`` at time ``T[m]``."""
        Q = np.ascontiguousarray(np.atleast_2d(Q), dtype=float)
        T = np.ascontiguousarray(np.broadcast_to(np.asarray(T, dtype=float), (len(Q),)))
        out = np.empty(len(Q))
        edges.states_clearance(
            self._kin, self._caps, self._shapes, self._pairs, self._args, Q, T, out
        )
        self.samples += len(Q)
        return out

    def free(self, Q: np.ndarray, T: np.ndarray) -> np.ndarray:
        """Whether each state keeps the margin, ``(M,)`` bool."""
        return self.clearance(Q, T) >= self.margin

    def edge(self, qa: np.ndarray, qb: np.ndarray, ta: float, tb: float) -> bool:
        """Whether the edge ``(qa, ta) -> (qb, tb)`` is free (its start taken as checked)."""
        free, used = edges.edge_free(
            self._kin, self._caps, self._shapes, self._pairs, self._args,
            qa, qb, float(ta), float(tb), self.rho, self.speed, self.resolution, self.margin,
        )  # fmt: skip
        self.samples += used
        return bool(free)

    def path(self, Q: np.ndarray, T: np.ndarray) -> bool:
        """Whether the polyline of edges through ``Q`` at times ``T`` is free (start included)."""
        Q = np.ascontiguousarray(Q, dtype=float)
        T = np.ascontiguousarray(T, dtype=float)
        free, used = edges.path_free(
            self._kin, self._caps, self._shapes, self._pairs, self._args,
            Q, T, self.rho, self.speed, self.resolution, self.margin,
        )  # fmt: skip
        self.samples += used
        return bool(free)
