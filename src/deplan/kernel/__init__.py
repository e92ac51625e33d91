"""Compiled batched kinematics, capsule clearances and rigid-body dynamics of a revolute arm.

:class:`Kernel` reads a ``pinocchio.Model`` once into plain arrays (:mod:`.tree`) and
evaluates numba kernels over batches of configurations ``Q (..., nq)`` (rad):

* :mod:`.fk` -- joint placements (``data.oMi``), frame positions, capsule segments, the
  end effector's position Jacobian (m, m/rad);
* :mod:`.distance` -- signed capsule-obstacle (sphere, box, capsule, cylinder, plane:
  :mod:`.shape_distance`, the table of :mod:`.obstacles`) and capsule-capsule clearances
  and their fused minimum (m);
* :mod:`.dynamics` -- kinetic and potential energy (J) and inverse dynamics (N m).

Each module's docstring states its formulas.  Results equal Pinocchio's and Coal's to
rounding (``tests/test_kernel.py``).  This package imports only numpy, numba, pinocchio,
:mod:`deplan.errors` and the shape codes of :mod:`deplan.shape_kinds.registry`, so any
layer above those may use it.

Threads: rows run serially unless the environment variable ``DEPLAN_KERNEL_THREADS`` is
an integer above 1 when the :class:`Kernel` is built; then batches of at least
``2 * MIN_ROWS_PER_CHUNK`` rows are split into chunks that run on that many Python
threads at once (the kernels release the GIL).  Parallel is opt-in because it paid only
1.3-1.9x on 2 cores and stalled when another process held a core.

Compilation: every kernel is ``numba.njit(cache=True, nogil=True)``: the first call in a
fresh environment compiles (about 18 s on 2 cores), later processes load the cache from
``deplan/kernel/__pycache__`` (or ``NUMBA_CACHE_DIR``) in well under a second.  numba keys each
cached function on its own file only: after editing ``fk.py`` delete that folder, as the
kernels of ``distance.py`` and ``dynamics.py`` inline its functions.
"""

from deplan.kernel.distance import point_segment_distance, segment_segment_distance
from deplan.kernel.kernel import Kernel
from deplan.kernel.obstacles import ShapeTable
from deplan.kernel.tree import MIN_ROWS_PER_CHUNK, THREADS_ENV, Tree

__all__ = [
    "MIN_ROWS_PER_CHUNK",
    "THREADS_ENV",
    "Kernel",
    "ShapeTable",
    "Tree",
    "point_segment_distance",
    "segment_segment_distance",
]
