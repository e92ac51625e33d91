"""The backends deplan knows, by name (``[planner] backend``, ``deplan plan --backend``).

Entries name their class as text, so that configuration can list the backends without
importing them; :func:`deplan.backends.make_backend` builds one.  A new backend is one
module in :mod:`deplan.backends` and one entry here.
"""

from __future__ import annotations

BACKENDS: dict[str, str] = {
    "analytic": "deplan.backends.analytic:AnalyticBackend",
    "pinocchio": "deplan.backends.pinocchio_backend:PinocchioBackend",
    "kernel": "deplan.backends.kernel_backend:KernelBackend",
}
BACKEND_NAMES = tuple(BACKENDS)
