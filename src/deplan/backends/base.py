"""The batched interface every backend implements.

A backend turns a population of joint configurations into the physical
quantities of the paper's cost.  Populations are ``(S, N, nq)`` arrays: S time
samples (sub-steps of one motion step) of N candidates; a single time sample
is ``S = 1``.  All quantities are SI (m, rad, kg, J).

A backend is built for one robot and one set of J obstacles
(``make_backend(name, robot, obstacles)``): it keeps their shapes and the pairs it checks
(:mod:`deplan.backends.obstacles`) and is given their centres per call, ``(S, J, 3)``
from ``obstacles.at(times)``.  Clearances are signed (negative: minus the penetration
depth, as Coal's) capsule-obstacle distances for every shape: sphere, box, capsule,
cylinder, plane (the analytic backend: spheres and planes).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from deplan.backends.sweep import SweepStep
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet


class Backend(Protocol):
    """Batched kinematics, energies and obstacle clearances of one robot."""

    #: a name of the registry (config/backends.py): "analytic", "pinocchio", "kernel".
    name: str
    robot: Robot
    #: Radius of each collision capsule (m), in the order of ``robot.capsules``.
    segment_radius: np.ndarray
    #: The obstacles the backend was built for (their shapes and motions); a backend built
    #: from radii holds static spheres at the origin (centres come with each call).
    obstacles: ObstacleSet
    #: Shape codes ``(J,)``, dimensions ``(J, 3)`` (m) and rotations ``(J, 3, 3)`` of the
    #: obstacles (:mod:`deplan.world.shapes`), fixed when the backend is built.
    kinds: np.ndarray
    dims: np.ndarray
    rotations: np.ndarray
    #: ``(C, J)``: whether the pair (capsule c, obstacle j) is checked; an unchecked pair
    #: (a capsule exempt from the floor) has clearance ``+inf`` in every call.
    checked: np.ndarray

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
        """Signed capsule-obstacle clearance per pair (m), every shape:
        ``(S, N, nq), (S, J, 3) -> (S, N, C, J)``; ``+inf`` where the pair is not ``checked``.

        ``centers[s]`` are the obstacle centres at the time of sample s.
        """
        ...

    def self_clearances(self, Q: np.ndarray) -> np.ndarray:
        """Signed clearance of each self-collision pair ``robot.self_pairs`` (m): ``(S, N, P)``."""
        ...

    def min_clearance(self, Q: np.ndarray, centers: np.ndarray) -> np.ndarray:
        """Smallest signed clearance over all checked obstacle pairs and self-collision pairs
        (m), ``(S, N)``.

        ``+inf`` when there is no pair at all.
        """
        ...

    def sweep_clearance(self, step: SweepStep, Q: np.ndarray) -> np.ndarray:
        """Smallest sampled clearance along the straight motion from ``q_prev`` to each ``Q[n]``.

        Samples on a ``grid``-interval time grid, skipping what is certified safe
        (:mod:`deplan.backends.sweep`), from ``start``, the clearance of ``q_prev`` at ``t_prev``;
        the motion lasts ``dt`` while ``obstacles`` move (the step's obstacles: the
        backend's shapes, in the same order, on their own motions, keyframes included).
        Every sample >= ``margin`` proves >= ``margin / 2`` along the whole motion, for
        candidates within the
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
