"""The backends deplan knows, by name (``[planner] backend``, ``deplan plan --backend``).

Entries name their class as text, so that configuration and the command line list the
backends without importing them (importing :mod:`deplan.backends` compiles numba
kernels); :func:`deplan.backends.make_backend` builds one.  A new backend is one module in
:mod:`deplan.backends` and one entry here.
"""

from __future__ import annotations

from deplan.errors import BackendError
from deplan.registry import Entry, Registry

BACKENDS = Registry(
    "backend",
    (
        Entry(
            "analytic",
            "deplan.backends.analytic:AnalyticBackend",
            "the paper's closed forms (3-DOF arm, spheres and planes): the oracle",
        ),
        Entry(
            "pinocchio",
            "deplan.backends.pinocchio_backend:PinocchioBackend",
            "Pinocchio + Coal per call: the reference",
        ),
        Entry(
            "kernel",
            "deplan.backends.kernel_backend:KernelBackend",
            "numba kernels compiled from the Pinocchio model (the default)",
        ),
    ),
    BackendError,
)
BACKEND_NAMES = BACKENDS.names
