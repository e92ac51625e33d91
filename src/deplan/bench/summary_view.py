"""The offline benchmark summary narrow enough for a terminal (at most 100 columns).

:func:`deplan.bench.runner.markdown` is the wide table (18 columns, for files and
``deplan bench report --wide``); :func:`narrow` keeps what a reader compares first: how
often each planner succeeded, how long it took, and its energy against the straight joint
motion lasting as long (a same-duration comparison; energies of motions of different
durations are never put side by side).
"""

from __future__ import annotations

#: the widest line :func:`narrow` writes (characters)
WIDTH = 100


def _cell(value, spec: str, unit: str = "") -> str:
    return "–" if value is None else f"{value:{spec}}{unit}"


def narrow(summary: list[dict]) -> str:
    """The summary as a markdown table of at most :data:`WIDTH` columns: robot, family,
    planner, runs, success, collisions, median planning time (s), median energy (J, its
    energy model, ``e`` electrical / ``m`` mechanical) with the median duration (s), and
    the median energy against the straight motion of the same duration."""
    lines = [
        "| robot | family | planner | runs | ok | coll. | time s | energy J (dur. s) "
        "| vs straight |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for s in summary:
        model = s.get("energy_model") or "mechanical"
        energy = s.get("median_electrical_J") if model == "electrical" else None
        if energy is None:
            energy = s.get("median_mechanical_J", s.get("median_energy_J"))
        tag = {"electrical": "e", "mechanical": "m"}.get(model, "?")
        duration = _cell(s.get("median_duration_s"), ".2f")
        straight = s.get("energy_vs_straight")
        line = (
            f"| {s['robot'][:10]} | {s['family'][:10]} | {s['planner'][:14]} | {s['runs']} | "
            f"{s['success_pct']:.0f}% | {s['collisions']} | {_cell(s['median_time_s'], '.1f')} | "
            f"{_cell(energy, '.1f')} {tag} ({duration}) | "
            f"{'–' if straight is None else f'{100 * straight:+.0f}%'} |"
        )
        lines.append(line)
    return "\n".join(lines) + "\n"
