"""The batched interface every backend implements.

A backend turns a population of joint configurations into the physical
quantities of the paper's cost.  Populations are ``(S, N, nq)`` arrays: S time
samples (sub-steps of one motion step) of N candidates; a single time sample
is ``S = 1``.  All quantities are SI (m, rad, kg, J).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from deplan.collision.sweep import SweepStep
from deplan.robot import Robot


class Backend(Protocol):
    """Batched kinematics, energies and obstacle clearances of one robot."""

    #: a name of the registry (backends/registry.py): "analytic", "pinocchio", "kernel".
    name: str
    robot: Robot
    #: Radius of each collision capsule (m), in the order of ``robot.capsules``.
    segment_radius: np.ndarray
    #: Radius of each obstacle sphere (m), fixed when the backend is built.
    obstacle_radius: np.ndarray

    def ee_position(self, Q: np.ndarray) -> np.ndarray:
        """End-effector position in the world frame (m): ``(N, nq) -> (N, 3)``."""
        ...

    def kinetic_energy(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Kinetic energy ``1/2 v^T M(q) v`` (J): ``(N, nq), (N, nq) -> (N,)``."""
        ...

    def potential_energy(self, Q: np.ndarray) -> np.ndarray:
        """Potential energy ``sum_k m_k g z_k`` from the world origin (J): ``(N,)``."""
        ...

    def segments(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World ends ``(A, B)`` of each capsule axis (m): ``(S, N, nq) -> 2 x (S, N, C, 3)``."""
        ...

    def clearances(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        """Signed capsule-sphere clearance per pair (m): ``(S, N, nq), (S, J, 3) -> (S, N, C, J)``.

        ``centers[s]`` are the obstacle centres at the time of sample s.
        """
        ...

    def self_clearances(self, Q: np.ndarray) -> np.ndarray:
        """Signed clearance of each self-collision pair ``robot.self_pairs`` (m): ``(S, N, P)``."""
        ...

    def min_clearance(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        """Smallest signed clearance over all obstacle and self-collision pairs (m), ``(S, N)``.

        ``+inf`` when there is no pair at all.
        """
        ...

    def sweep_clearance(self, step: SweepStep, Q: np.ndarray) -> np.ndarray:
        """Smallest sampled clearance along the straight motion from ``q_prev`` to each ``Q[n]``.

        Samples on a ``grid``-interval time grid, skipping what is certified safe
        (:mod:`deplan.collision.sweep`), from ``start``, the clearance of ``q_prev`` at ``t_prev``;
        the motion lasts ``dt`` while ``obstacles`` move.  Every sample >= ``margin``
        proves >= ``margin / 2`` along the whole motion, for candidates within the
        step's box (``|Q - q_prev| <= velocity_limit * dt``), which the grid and the
        pair prefilter are sized for.  Returns ``(N,)``.
        """
        ...


def as_samples(Q: np.ndarray, nq: int) -> np.ndarray:
    """View ``Q`` as ``(S, N, nq)`` float64, accepting ``(N, nq)`` as one sample."""
    Q = np.asarray(Q, dtype=float)
    if Q.ndim == 2:
        Q = Q[None]
    if Q.ndim != 3 or Q.shape[-1] != nq:
        raise ValueError(
            f"expected configurations of shape (S, N, {nq}) or (N, {nq}), got {Q.shape}"
        )
    return Q
