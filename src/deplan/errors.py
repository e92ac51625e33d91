"""The exceptions deplan raises for bad input.

Every error a user can cause derives from :class:`DeplanError`, so a caller
(and the CLI) can catch one type and show its one-line message.
"""

from __future__ import annotations


class DeplanError(Exception):
    """Base class of every user-facing deplan error; the message is one line."""


class ScenarioError(DeplanError):
    """A scenario file is missing, malformed, or holds an invalid value."""


class RobotModelError(DeplanError):
    """A URDF is missing or malformed, or describes a robot deplan cannot plan for."""


class BackendError(DeplanError):
    """A backend cannot model the given robot (e.g. the analytic backend on a UR5)."""


class PlanFileError(DeplanError):
    """A plan JSON file is missing, malformed, or not a ``deplan.plan/1`` document."""
