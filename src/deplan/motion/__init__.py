"""Motions through waypoints: the time law (clamped cubic spline, :mod:`~deplan.motion.spline`),
its mechanical energy (:mod:`~deplan.motion.energy`) and metrics (:mod:`~deplan.motion.metrics`)."""
