"""See a plan: an animated meshcat scene, live in the browser or as one offline HTML file.

* :func:`write_html` / :func:`plan_html`: a self-contained page (no network needed);
* :class:`LiveViewer`: a meshcat server on 127.0.0.1 showing a plan, or a plan as it
  is made (:meth:`LiveViewer.watch`);
* :class:`PlanScene`: what is drawn, for any ``meshcat.Visualizer``.

Names are imported on first use, so importing this package does not load meshcat.
The plan view (:class:`~deplan.io.plan_view.PlanSource`) lives in
:mod:`deplan.io.plan_view`, shared with the figures.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_EXPORTS = {
    "LiveViewer": "deplan.viewer.live",
    "PlanScene": "deplan.viewer.scene",
    "Palette": "deplan.viewer.palette",
    "PlanSource": "deplan.io.plan_view",
    "plan_source": "deplan.io.plan_view",
    "ViewerError": "deplan.viewer.windows",
    "plan_html": "deplan.viewer.offline",
    "write_html": "deplan.viewer.offline",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'deplan.viewer' has no attribute {name!r}")
