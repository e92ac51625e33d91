"""The ``[online]`` table: what the online simulator (``deplan simulate``) reads, kept raw.

The scenario reader checks it against the simulator's own options
(:class:`deplan.config.online_options.OnlineOptions`: every key, its kind, unit and range,
declared once), and keeps the table as written; the simulator builds its options from it.

A scenario without the table has ``Scenario.online == {}``; the writer writes the table
back only when it holds something, so such a scenario's file is unchanged.
"""

from __future__ import annotations

from typing import Any

from deplan.errors import OptionError, ScenarioError


def online_problem(data: Any) -> str | None:
    """What is wrong with ``data`` as the ``[online]`` table, in one line naming the key,
    or None."""
    from deplan.config.online_options import OnlineOptions

    if not isinstance(data, dict):
        return f"[online] must be a table, got {type(data).__name__}"
    try:
        OnlineOptions.from_table(data)
    except OptionError as exc:
        return str(exc)
    return None


def read_online(source: str, data: Any) -> dict[str, Any]:
    """The ``[online]`` table (``data``, None when absent) of the scenario ``source``, as
    written (a copy)."""
    if data is None:
        return {}
    problem = online_problem(data)
    if problem is not None:
        raise ScenarioError(f"{source}: {problem}")
    return dict(data)
