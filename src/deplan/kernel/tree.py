"""The kinematic tree of a revolute arm, read once from a ``pinocchio.Model``, and batching.

Conventions (those of Pinocchio):

* Joint ``0`` is the universe; joints are numbered so that ``parents[j] < j``.
* World placement of joint ``j``: ``oMi[j] = oMi[parents[j]] * jointPlacements[j] *
  exp(axis_j q[idx_q[j]])``, i.e. ``R_j = R_par Xr_j E_j`` and ``p_j = p_par + R_par Xt_j``,
  with ``E_j`` the rotation of angle ``q`` (rad) about the unit axis ``axis_j`` (Rodrigues).
* A frame ``f`` hangs off its parent joint ``i``: its origin is ``p_i + R_i t_f`` (m).
* Body ``j`` (the link moved by joint j): mass ``m_j`` (kg), centre of mass ``c_j`` in the
  joint frame (m), rotational inertia ``I_j`` about the centre of mass in the joint frame
  (kg m^2); gravity ``g`` (m/s^2, Pinocchio's ``model.gravity.linear``).

Batching: configurations ``Q (..., nq)`` are flattened to C-contiguous float64 rows
``(M, nq)``.  A parallel driver splits the rows in ``nchunks`` contiguous chunks, chunk
``i`` being rows ``[i M / nchunks, (i + 1) M / nchunks)`` (:func:`chunk_bounds`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numba
import numpy as np
import pinocchio as pin

from deplan.errors import BackendError, DeplanError

#: The environment variable that turns the parallel drivers on (unset or 1: serial).
THREADS_ENV = "DEPLAN_KERNEL_THREADS"
#: Rows per parallel chunk are at least this many (smaller batches run serially).
MIN_ROWS_PER_CHUNK = 16

_AXES = {
    "JointModelRX": (1.0, 0.0, 0.0),
    "JointModelRY": (0.0, 1.0, 0.0),
    "JointModelRZ": (0.0, 0.0, 1.0),
}


def _unit_axis(model: pin.Model, j: int) -> np.ndarray:
    """The unit axis of revolute joint ``j`` in its own frame; BackendError otherwise."""
    joint = model.joints[j]
    name = joint.shortname()
    if name in _AXES:
        return np.array(_AXES[name])
    if name == "JointModelRevoluteUnaligned":
        axis = np.asarray(joint.extract().axis, dtype=float)
        return axis / np.linalg.norm(axis)
    raise BackendError(
        f"backend 'kernel': joint {j} ('{model.names[j]}') is {name}; expected revolute joints only"
    )


@dataclass(frozen=True, eq=False)
class Tree:
    """The kinematic tree and body inertias of a revolute-only ``pinocchio.Model``.

    ``parents (nj,)``; ``jrot (nj, 3, 3)``, ``jtrans (nj, 3)`` the joint placements in
    their parent joint's frame (m); ``axis (nj, 3)`` unit joint axes in the joint frame;
    ``idx_q (nj,)``; ``mass (nj,)`` (kg); ``lever (nj, 3)`` centre of mass in the joint
    frame (m); ``inertia (nj, 3, 3)`` about the centre of mass (kg m^2); ``gravity (3,)``
    (m/s^2); ``frames``: per frame, its parent joint and its origin in that joint's frame
    (m).  Index 0 is the universe.
    """

    parents: np.ndarray
    jrot: np.ndarray
    jtrans: np.ndarray
    axis: np.ndarray
    idx_q: np.ndarray
    mass: np.ndarray
    lever: np.ndarray
    inertia: np.ndarray
    gravity: np.ndarray
    nq: int
    frames: tuple[tuple[int, np.ndarray], ...]

    @classmethod
    def from_model(cls, model: pin.Model) -> Tree:
        """Read the tree of ``model``; BackendError on a joint that is not revolute."""
        nj = model.njoints
        if model.nq != model.nv:
            raise BackendError("backend 'kernel': expected revolute joints only (nq == nv)")
        jrot, jtrans, axis = np.zeros((nj, 3, 3)), np.zeros((nj, 3)), np.zeros((nj, 3))
        mass, lever, inertia = np.zeros(nj), np.zeros((nj, 3)), np.zeros((nj, 3, 3))
        idx_q = np.zeros(nj, dtype=np.int64)
        jrot[0] = np.eye(3)
        for j in range(1, nj):
            axis[j] = _unit_axis(model, j)
            idx_q[j] = model.joints[j].idx_q
            placement, body = model.jointPlacements[j], model.inertias[j]
            jrot[j], jtrans[j] = placement.rotation, placement.translation
            mass[j], lever[j], inertia[j] = body.mass, body.lever, body.inertia
        frames = tuple(
            (int(f.parentJoint), np.array(f.placement.translation, dtype=np.float64))
            for f in model.frames
        )
        return cls(
            parents=np.array([int(model.parents[j]) for j in range(nj)], dtype=np.int64),
            jrot=jrot,
            jtrans=jtrans,
            axis=axis,
            idx_q=idx_q,
            mass=mass,
            lever=lever,
            inertia=inertia,
            gravity=np.array(model.gravity.linear, dtype=np.float64),
            nq=int(model.nq),
            frames=frames,
        )

    @property
    def njoints(self) -> int:
        return int(self.parents.shape[0])

    @property
    def kin(self) -> tuple:
        """What the compiled kinematics take: ``(parents, jrot, jtrans, axis, idx_q)``."""
        return (self.parents, self.jrot, self.jtrans, self.axis, self.idx_q)

    @property
    def dyn(self) -> tuple:
        """What the compiled dynamics take: ``(mass, lever, inertia, gravity)``."""
        return (self.mass, self.lever, self.inertia, self.gravity)


def as_rows(X: np.ndarray, width: int, name: str) -> tuple[np.ndarray, tuple[int, ...]]:
    """``X (..., width)`` as writable C-contiguous float64 rows ``(M, width)``, and its
    leading shape (one array type for numba, so one compiled version per kernel)."""
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 0 or X.shape[-1] != width:
        raise ValueError(f"{name} has shape {X.shape}; expected (..., {width})")
    lead = X.shape[:-1]
    return writable(X.reshape(-1, width)), lead


def writable(X: np.ndarray, dtype: type = np.float64) -> np.ndarray:
    """``X`` as a writable C-contiguous array of ``dtype`` (a copy only when needed)."""
    X = np.ascontiguousarray(X, dtype=dtype)
    return X if X.flags.writeable else X.copy()


def threads_from_env() -> int:
    """``DEPLAN_KERNEL_THREADS`` as a thread count (1 when unset); DeplanError when bad."""
    text = os.environ.get(THREADS_ENV, "").strip()
    if not text:
        return 1
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise DeplanError(f"{THREADS_ENV} = {text!r}: expected a whole number >= 1")
    return value


def chunk_count(rows: int, threads: int) -> int:
    """Chunks for ``rows`` rows on ``threads`` threads: 1 (serial) unless every chunk gets
    at least ``MIN_ROWS_PER_CHUNK`` rows."""
    if threads <= 1:
        return 1
    return max(1, min(threads, rows // MIN_ROWS_PER_CHUNK))


@numba.njit(cache=True)
def chunk_bounds(i: int, nchunks: int, rows: int) -> tuple:
    """Rows ``[lo, hi)`` of chunk ``i`` of ``nchunks``."""
    return (i * rows) // nchunks, ((i + 1) * rows) // nchunks


_POOLS: dict = {}


def run_chunks(serial, nchunks: int, rows: int, *args) -> None:
    """``serial(lo, hi, *args)`` on ``nchunks`` chunks of rows ``[0, rows)`` at once, on a
    pool of Python threads: the ``*_rows`` kernels are compiled with ``nogil=True``, so the
    chunks run on separate cores (one kernel, cached on disk, for both ways)."""
    from concurrent.futures import ThreadPoolExecutor

    pool = _POOLS.get(nchunks)
    if pool is None:
        pool = _POOLS[nchunks] = ThreadPoolExecutor(max_workers=nchunks)
    bounds = [chunk_bounds(i, nchunks, rows) for i in range(nchunks)]
    for future in [pool.submit(serial, lo, hi, *args) for lo, hi in bounds]:
        future.result()
