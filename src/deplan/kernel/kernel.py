"""The :class:`Kernel`: one revolute arm's batched kinematics, clearances and dynamics.

It reads a ``pinocchio.Model`` once into plain arrays (:mod:`.tree`) and runs the numba
kernels of :mod:`.fk`, :mod:`.distance` and :mod:`.dynamics` over batches of
configurations ``Q (..., nq)`` (rad), serially or in threaded chunks (the package
docstring, :mod:`deplan.kernel`, says when).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from deplan.errors import BackendError
from deplan.kernel import distance, dynamics, fk
from deplan.kernel.obstacles import ShapeTable, as_table
from deplan.kernel.tree import (
    Tree,
    as_rows,
    chunk_count,
    run_chunks,
    threads_from_env,
    writable,
)

if TYPE_CHECKING:  # no import at run time: deplan.robot may import this package
    from deplan.robot import Robot


class Kernel:
    """Batched kinematics, clearances and dynamics of one revolute arm, compiled by numba.

    Built from ``model`` (a revolute-only ``pinocchio.Model``) and the arm's capsules:
    ``cap_joint (C,)`` the joint moving capsule c, ``cap_a, cap_b (C, 3)`` its segment
    ends in that joint's frame (m), ``cap_radius (C,)`` (m); ``pairs (P, 2)`` the capsule
    index pairs checked for self-collision; ``ee_frame_id`` the frame of
    :meth:`ee_position` and :meth:`ee_jacobian` (default: the last frame).  ``threads``
    (default ``DEPLAN_KERNEL_THREADS``, else 1) above 1 runs large batches in parallel.
    """

    def __init__(
        self,
        model: pin.Model,
        cap_joint: np.ndarray,
        cap_a: np.ndarray,
        cap_b: np.ndarray,
        cap_radius: np.ndarray,
        pairs: np.ndarray | None = None,
        ee_frame_id: int | None = None,
        threads: int | None = None,
    ) -> None:
        self.tree = Tree.from_model(model)
        self.nq = self.tree.nq
        self.njoints = self.tree.njoints
        self.cap_joint = writable(np.reshape(cap_joint, -1), np.int64)
        C = len(self.cap_joint)
        self.cap_a = writable(np.reshape(cap_a, (C, 3)))
        self.cap_b = writable(np.reshape(cap_b, (C, 3)))
        self.cap_radius = writable(np.reshape(cap_radius, C))
        if C and (self.cap_joint.min() < 0 or self.cap_joint.max() >= self.njoints):
            raise BackendError("backend 'kernel': a capsule names a joint the model lacks")
        self.pairs = self._pairs(pairs)
        nframes = len(self.tree.frames)
        self.ee_frame_id = nframes - 1 if ee_frame_id is None else int(ee_frame_id)
        if not 0 <= self.ee_frame_id < nframes:
            raise BackendError(f"backend 'kernel': no frame {self.ee_frame_id}")
        self.threads = threads_from_env() if threads is None else max(1, int(threads))

    @classmethod
    def for_robot(cls, robot: Robot, threads: int | None = None) -> Kernel:
        """The kernel of a deplan ``Robot``: its model, ``capsules`` (in order),
        ``self_pairs`` and end-effector frame ``ee_frame_id``."""
        caps = robot.capsules
        return cls(
            robot.model,
            np.array([c.joint_id for c in caps], dtype=np.int64),
            np.array([c.a_joint for c in caps], dtype=float).reshape(-1, 3),
            np.array([c.b_joint for c in caps], dtype=float).reshape(-1, 3),
            np.array([c.radius for c in caps], dtype=float),
            np.array(robot.self_pairs, dtype=np.int64).reshape(-1, 2),
            robot.ee_frame_id,
            threads,
        )

    # -- helpers -----------------------------------------------------------------------

    @property
    def caps(self) -> tuple:
        """What the compiled clearances take: ``(cap_joint, cap_a, cap_b, cap_radius)``."""
        return (self.cap_joint, self.cap_a, self.cap_b, self.cap_radius)

    def _pairs(self, pairs: np.ndarray | None) -> np.ndarray:
        if pairs is None:
            return np.zeros((0, 2), dtype=np.int64)
        if pairs is getattr(self, "pairs", None):
            return pairs
        pairs = writable(np.reshape(pairs, (-1, 2)), np.int64)
        if len(pairs) and (pairs.min() < 0 or pairs.max() >= len(self.cap_joint)):
            raise ValueError("pairs index a capsule that does not exist")
        return pairs

    def _run(self, rows: int, serial, *args) -> None:
        """``serial(0, rows, *args)``, or its parallel driver on ``nchunks`` threads."""
        nchunks = chunk_count(rows, self.threads)
        if nchunks == 1:
            serial(0, rows, *args)
            return
        run_chunks(serial, nchunks, rows, *args)

    def _samples(self, Q: np.ndarray, centers: np.ndarray) -> tuple:
        """Rows of ``Q`` ((N, nq) or (S, N, nq)), their leading shape, rows per time
        sample, and the centres as ``(S, J, 3)``."""
        Q2, lead = as_rows(Q, self.nq, "Q")
        centers = np.asarray(centers, dtype=np.float64)
        if centers.ndim == 2:
            centers = centers[None]
        if centers.ndim != 3 or centers.shape[-1] != 3:
            raise ValueError(f"centers has shape {centers.shape}; expected (S, J, 3) or (J, 3)")
        if len(lead) == 1:
            if centers.shape[0] != 1:
                raise ValueError("Q (N, nq) takes centers (J, 3) or (1, J, 3)")
            per_sample = max(lead[0], 1)
        elif len(lead) == 2:
            S, N = lead
            if centers.shape[0] == 1 and S != 1:
                centers = np.broadcast_to(centers, (S,) + centers.shape[1:])
            if centers.shape[0] != S:
                raise ValueError(f"Q has {S} time samples, centers {centers.shape[0]}")
            per_sample = max(N, 1)
        else:
            raise ValueError(f"Q has shape {np.shape(Q)}; expected (N, nq) or (S, N, nq)")
        return Q2, lead, per_sample, writable(centers)

    def _table(self, centers: np.ndarray, obstacles: ShapeTable | np.ndarray) -> ShapeTable:
        table = as_table(obstacles, len(self.cap_joint))
        if centers.shape[1] != len(table):
            raise ValueError("centers and the obstacles disagree on the number of obstacles")
        return table

    def _frame(self, frame_id: int | None) -> tuple[int, np.ndarray]:
        return self.tree.frames[self.ee_frame_id if frame_id is None else int(frame_id)]

    # -- kinematics ----------------------------------------------------------------------

    def joint_placements(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World placement of every joint (``data.oMi``): ``R (..., njoints, 3, 3)`` and
        ``p (..., njoints, 3)`` (m)."""
        Q2, lead = as_rows(Q, self.nq, "Q")
        M, nj = Q2.shape[0], self.njoints
        R, p = np.empty((M, nj, 3, 3)), np.empty((M, nj, 3))
        self._run(M, fk.placements_rows, self.tree.kin, Q2, R, p)
        return R.reshape(lead + (nj, 3, 3)), p.reshape(lead + (nj, 3))

    def frame_position(self, Q: np.ndarray, frame_id: int | None = None) -> np.ndarray:
        """World position of frame ``frame_id`` (default the end effector), ``(..., 3)`` (m)."""
        joint, offset = self._frame(frame_id)
        Q2, lead = as_rows(Q, self.nq, "Q")
        out = np.empty((Q2.shape[0], 3))
        self._run(len(Q2), fk.frame_rows, self.tree.kin, Q2, joint, offset, out)
        return out.reshape(lead + (3,))

    def ee_position(self, Q: np.ndarray) -> np.ndarray:
        """World position of the end-effector frame, ``(..., 3)`` (m)."""
        return self.frame_position(Q, self.ee_frame_id)

    def ee_jacobian(self, Q: np.ndarray, frame_id: int | None = None) -> np.ndarray:
        """``d x / d q`` of the end effector (or frame ``frame_id``) in world axes,
        ``(..., 3, nq)`` (m/rad): Pinocchio's ``computeFrameJacobian(...,
        LOCAL_WORLD_ALIGNED)[:3]``."""
        joint, offset = self._frame(frame_id)
        Q2, lead = as_rows(Q, self.nq, "Q")
        out = np.empty((Q2.shape[0], 3, self.nq))
        self._run(len(Q2), fk.jacobian_rows, self.tree.kin, Q2, joint, offset, out)
        return out.reshape(lead + (3, self.nq))

    def segments(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World capsule segment ends ``A, B (..., C, 3)`` (m)."""
        Q2, lead = as_rows(Q, self.nq, "Q")
        M, C = Q2.shape[0], len(self.cap_joint)
        A, B = np.empty((M, C, 3)), np.empty((M, C, 3))
        self._run(M, fk.segments_rows, self.tree.kin, self.caps, Q2, A, B)
        return A.reshape(lead + (C, 3)), B.reshape(lead + (C, 3))

    # -- clearances ----------------------------------------------------------------------

    def obstacle_clearance(
        self, Q: np.ndarray, centers: np.ndarray, obstacles: ShapeTable | np.ndarray
    ) -> np.ndarray:
        """Signed capsule-obstacle clearance of every pair (m; ``+inf`` where the pair is not
        checked), :func:`deplan.kernel.distance.pair_clearance`.

        ``obstacles`` is a :class:`~deplan.kernel.obstacles.ShapeTable`, or sphere radii
        ``(J,)`` (m).  ``Q (N, nq)`` with ``centers (J, 3)`` gives ``(N, C, J)``;
        ``Q (S, N, nq)`` with ``centers (S, J, 3)`` (the obstacles at each time sample)
        gives ``(S, N, C, J)``.
        """
        Q2, lead, per_sample, centers = self._samples(Q, centers)
        table = self._table(centers, obstacles)
        M, C, J = Q2.shape[0], len(self.cap_joint), len(table)
        out = np.empty((M, C, J))
        args = (self.tree.kin, self.caps, Q2, per_sample, centers, table.args, out)
        self._run(M, distance.obstacle_rows, *args)
        return out.reshape(lead + (C, J))

    #: the name of :meth:`obstacle_clearance` from when obstacles were spheres
    sphere_clearance = obstacle_clearance

    def self_clearance(self, Q: np.ndarray, pairs: np.ndarray | None = None) -> np.ndarray:
        """Signed capsule-capsule clearance ``d(seg_i, seg_k) - r_i - r_k`` of each pair
        (default the kernel's self pairs), ``(..., P)`` (m)."""
        pairs = self.pairs if pairs is None else self._pairs(pairs)
        Q2, lead = as_rows(Q, self.nq, "Q")
        M = Q2.shape[0]
        out = np.empty((M, len(pairs)))
        args = (self.tree.kin, self.caps, Q2, pairs, out)
        self._run(M, distance.self_rows, *args)
        return out.reshape(lead + (len(pairs),))

    def min_clearance(
        self,
        Q: np.ndarray,
        centers: np.ndarray,
        obstacles: ShapeTable | np.ndarray,
        pairs: np.ndarray | None = None,
    ) -> np.ndarray:
        """Smallest signed clearance over every checked capsule-obstacle pair (``obstacles``
        a :class:`~deplan.kernel.obstacles.ShapeTable` or sphere radii, m) and every self
        pair (default the kernel's), ``(N,)`` or ``(S, N)`` (m); ``+inf`` when there is none.

        One fused pass, equal bit for bit to the minimum of :meth:`obstacle_clearance` and
        :meth:`self_clearance`.
        """
        pairs = self.pairs if pairs is None else self._pairs(pairs)
        Q2, lead, per_sample, centers = self._samples(Q, centers)
        table = self._table(centers, obstacles)
        return self.min_clearance_rows(Q2, centers, table, pairs, per_sample).reshape(lead)

    def min_clearance_rows(
        self,
        Q: np.ndarray,
        centers: np.ndarray,
        table: ShapeTable,
        pairs: np.ndarray,
        per_sample: int = 0,
    ) -> np.ndarray:
        """:meth:`min_clearance` of rows ``Q (M, nq)`` with ``centers (S, J, 3)`` (row n
        sees ``centers[n // per_sample]``; default all rows ``centers[0]``), ``(M,)`` (m).

        The hot path, without checks or copies: every array must be C-contiguous and
        writable, float64 (``pairs``: int64 ``(P, 2)`` of valid capsule indices).
        """
        out = np.empty(Q.shape[0])
        per_sample = per_sample if per_sample > 0 else max(Q.shape[0], 1)
        args = (self.tree.kin, self.caps, Q, per_sample, centers, table.args, pairs, out)
        self._run(len(Q), distance.min_rows, *args)
        return out

    # -- dynamics ------------------------------------------------------------------------

    def _energies(self, Q: np.ndarray, V: np.ndarray | None) -> tuple:
        Q2, lead = as_rows(Q, self.nq, "Q")
        want = V is not None
        V2 = as_rows(V, self.nq, "V")[0] if want else Q2
        if V2.shape != Q2.shape:
            raise ValueError(f"Q and V differ in shape: {np.shape(Q)} and {np.shape(V)}")
        M = Q2.shape[0]
        T, U = np.zeros(M), np.empty(M)
        args = (self.tree.kin, self.tree.dyn, Q2, V2, T, U, want)
        self._run(M, dynamics.energy_rows, *args)
        return T.reshape(lead), U.reshape(lead)

    def kinetic_energy(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        """``1/2 v^T M(q) v`` (J), ``(...,)``: ``pin.computeKineticEnergy``."""
        return self._energies(Q, V)[0]

    def potential_energy(self, Q: np.ndarray) -> np.ndarray:
        """``-sum_j m_j g . com_j`` (J), ``(...,)``: ``pin.computePotentialEnergy``."""
        return self._energies(Q, None)[1]

    def energies(self, Q: np.ndarray, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kinetic and potential energy in one pass (J), each ``(...,)``."""
        return self._energies(Q, V)

    def rnea(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        """Inverse dynamics ``tau = M(q) a + C(q, v) v + g(q)`` (N m), ``(..., nq)``:
        ``pin.rnea``."""
        Q2, lead = as_rows(Q, self.nq, "Q")
        V2, A2 = as_rows(V, self.nq, "V")[0], as_rows(A, self.nq, "A")[0]
        if not (Q2.shape == V2.shape == A2.shape):
            raise ValueError("Q, V and A differ in shape")
        M = Q2.shape[0]
        tau = np.empty((M, self.nq))
        args = (self.tree.kin, self.tree.dyn, Q2, V2, A2, tau)
        self._run(M, dynamics.rnea_rows, *args)
        return tau.reshape(lead + (self.nq,))
