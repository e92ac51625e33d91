"""The executed motion as a ROS 2 ``trajectory_msgs/JointTrajectory``-shaped file.

``joint_names`` and ``points[]``, each with ``positions`` (rad), ``velocities`` (rad/s),
``accelerations`` (rad/s^2), ``effort`` (N m) and ``time_from_start`` ``{sec, nanosec}``;
written as JSON (``.json``) or YAML (``.yaml``/``.yml``, when PyYAML is installed).  The
header (frame, stamp) is left out: a ROS node stamps it when it sends the message.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from deplan.errors import PlanFileError

SUFFIXES = (".json", ".yaml", ".yml")


def yaml_available() -> bool:
    try:
        import yaml  # noqa: F401
    except ImportError:
        return False
    return True


def export_problem(path: Path) -> str | None:
    """Why ``path`` cannot take a trajectory export, or None."""
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        return f"--trajectory {path}: expected a .json, .yaml or .yml file"
    if suffix != ".json" and not yaml_available():
        return f"--trajectory {path}: YAML needs PyYAML (pip install pyyaml); or write .json"
    return None


def joint_trajectory(trajectory, joint_names) -> dict[str, Any]:
    """The JointTrajectory-shaped document of a :class:`~deplan.motion.trajectory.Trajectory`."""
    points = []
    for k, t in enumerate(trajectory.t):
        nanoseconds = int(round(float(t) * 1e9))
        points.append(
            {
                "positions": [float(v) for v in trajectory.q[k]],
                "velocities": [float(v) for v in trajectory.qd[k]],
                "accelerations": [float(v) for v in trajectory.qdd[k]],
                "effort": [float(v) for v in trajectory.tau[k]],
                "time_from_start": {
                    "sec": nanoseconds // 1_000_000_000,
                    "nanosec": nanoseconds % 1_000_000_000,
                },
            }
        )
    return {"joint_names": list(joint_names), "points": points}


def write_joint_trajectory(trajectory, joint_names, path: str | Path) -> Path:
    """Write :func:`joint_trajectory` to ``path`` (``.json`` or ``.yaml``); returns the path."""
    path = Path(path)
    problem = export_problem(path)
    if problem is not None:
        raise PlanFileError(problem)
    doc = joint_trajectory(trajectory, joint_names)
    if path.suffix.lower() == ".json":
        path.write_text(json.dumps(doc, indent=1) + "\n")
    else:
        import yaml

        path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def read_joint_trajectory(path: str | Path) -> dict[str, np.ndarray]:
    """``t``, ``q``, ``qd``, ``qdd``, ``tau`` arrays and ``joint_names`` of an export."""
    path = Path(path)
    if path.suffix.lower() == ".json":
        doc = json.loads(path.read_text())
    else:
        import yaml

        doc = yaml.safe_load(path.read_text())
    points = doc["points"]
    stamp = [p["time_from_start"] for p in points]
    out: dict[str, Any] = {"joint_names": list(doc["joint_names"])}
    out["t"] = np.array([s["sec"] + s["nanosec"] * 1e-9 for s in stamp])
    for key, field in (
        ("q", "positions"),
        ("qd", "velocities"),
        ("qdd", "accelerations"),
        ("tau", "effort"),
    ):
        out[key] = np.array([p[field] for p in points], dtype=float)
    assert all(math.isfinite(v) for v in out["t"])
    return out
