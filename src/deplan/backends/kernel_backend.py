"""The kernel backend: any revolute URDF arm, everything compiled (:mod:`deplan.kernel`).

The same quantities as the Pinocchio backend, to rounding (``tests/test_kernel_backend.py``),
without a Python loop per configuration: forward kinematics, energies, signed
capsule-obstacle clearances (sphere, box, capsule, cylinder, plane:
:mod:`deplan.kernel.shape_distance`) and capsule-capsule clearances are numba kernels over
the whole population.

:meth:`KernelBackend.sweep_clearance` follows the rules of
:meth:`~deplan.backends.pinocchio_backend.PinocchioBackend.sweep_clearance`
(:mod:`deplan.backends.sweep`: the step's pair prefilter and its floor, the shared grid,
the skip rule) in one compiled loop over the candidates (:mod:`deplan.backends.kernel_sweep`).  It
needs no pair deactivation: a pair the prefilter skips stays at or above its bound, which
is at least the floor, so ``min(all pairs, floor) == min(checked pairs, floor)``.  Obstacles
with no checked pair and self pairs that are not checked are left out of the call anyway,
which only saves work; pairs the backend never checks (``checked``, a link standing on
the floor) stay out.
"""

from __future__ import annotations

import numpy as np

from deplan.backends.base import as_samples
from deplan.backends.kernel_sweep import sweep_rows
from deplan.backends.obstacles import HeldObstacles
from deplan.backends.sweep import StepFilter, SweepStep, sweep_start
from deplan.kernel import Kernel
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet


class KernelBackend(HeldObstacles):
    """Batched quantities for any revolute :class:`Robot`, from :class:`deplan.kernel.Kernel`,
    among ``obstacles`` (:class:`ObstacleSet` or sphere radii; the floor exemption at
    ``floor_margin``, m: :mod:`deplan.backends.obstacles`)."""

    name = "kernel"

    def __init__(
        self,
        robot: Robot,
        obstacles: ObstacleSet | np.ndarray,
        floor_margin: float | None = None,
    ) -> None:
        self.robot = robot
        self.kernel = Kernel.for_robot(robot)
        self.segment_radius = np.array([c.radius for c in robot.capsules], dtype=float)
        self._hold_obstacles(robot, obstacles, floor_margin)
        self._pairs = self.kernel.pairs
        self._n_pairs = int(self.checked.sum()) + len(self._pairs)
        self._step_filter = StepFilter(robot, self.obstacle_count)

    @property
    def nq(self) -> int:
        return self.kernel.nq

    def ee_position(self, Q: np.ndarray) -> np.ndarray:
        return self.kernel.ee_position(Q)

    def ee_jacobian(self, Q: np.ndarray) -> np.ndarray:
        """``d x_ee / d q`` in world axes (m/rad): ``(N, nq) -> (N, 3, nq)``."""
        return self.kernel.ee_jacobian(Q)

    def kinetic_energy(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        return self.kernel.kinetic_energy(Q, V)

    def potential_energy(self, Q: np.ndarray) -> np.ndarray:
        return self.kernel.potential_energy(Q)

    def rnea(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        """Inverse dynamics ``tau = M(q) a + C(q, v) v + g(q)`` (N m): ``(N, nq) -> (N, nq)``."""
        return self.kernel.rnea(Q, V, A)

    def segments(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.kernel.segments(as_samples(Q, self.nq))

    def clearances(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        Q = as_samples(Q, self.nq)
        return self.kernel.obstacle_clearance(Q, centers, self.shape_table)

    def self_clearances(self, Q: np.ndarray) -> np.ndarray:
        return self.kernel.self_clearance(as_samples(Q, self.nq))

    def min_clearance(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        Q = as_samples(Q, self.nq)
        return self.kernel.min_clearance(Q, centers, self.shape_table)

    def sweep_clearance(self, step: SweepStep, Q: np.ndarray) -> np.ndarray:
        q_prev, t_prev, dt = np.asarray(step.q_prev, dtype=float), step.t_prev, step.dt
        obstacles, margin, grid = step.obstacles, step.margin, step.grid
        Q = np.asarray(Q, dtype=float)
        pairs, out = sweep_start(self._step_filter, self, step, len(Q), self._n_pairs > 0)
        if pairs is None:
            return out
        active, floor = pairs.active, pairs.floor
        columns, self_pairs = self._checked(active)
        table = self.shape_table.columns(columns)
        # the obstacles at every grid time k / grid, as obstacles.at(t_prev + k / grid * dt)
        times = t_prev + (np.arange(1, grid + 1) / grid) * dt
        centers = np.ascontiguousarray(obstacles.at(times)[:, columns])  # (grid, J', 3)
        dQ = np.ascontiguousarray(Q - q_prev)
        lipschitz = np.ascontiguousarray(pairs.lipschitz(dQ), dtype=float)
        sweep_rows(
            self.kernel.tree.kin,
            self.kernel.caps,
            q_prev,
            dQ,
            int(grid),
            float(step.start),
            float(margin),
            lipschitz,
            centers,
            table.args,
            self_pairs,
            float(floor),
            out,
        )
        return out

    def _checked(self, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The obstacles with a checked capsule pair, and the checked self pairs (int64,
        C-contiguous), of a step's ``active`` mask (capsule c with obstacle j at ``c * J +
        j``, then the self pairs)."""
        C, J = len(self.segment_radius), self.obstacle_count
        columns = np.flatnonzero(active[: C * J].reshape(C, J).any(axis=0))
        return columns, np.ascontiguousarray(self._pairs[active[C * J :]])
