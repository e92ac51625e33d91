"""The viewer's name for the plan view, which now lives in :mod:`deplan.io.plan_view`.

:class:`PlanSource` and :func:`plan_source` are shared by the viewer and the figures, so
they moved beside the plan file; this module re-exports them for existing imports.
"""

from __future__ import annotations

from deplan.io.plan_view import DEFAULT_SAFETY_MARGIN, PlanSource, plan_source

__all__ = ["DEFAULT_SAFETY_MARGIN", "PlanSource", "plan_source"]
