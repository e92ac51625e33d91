"""The ``mbm`` family: MotionBenchMaker problems (Chamzas et al., 2022) read from an archive
as VAMP ships it (``resources/<arm>/problems.tar.bz2`` of KavrakiLab/vamp), converted into
scenario files.

The archive holds ``problems/<family>_<arm>/sceneNNNN.yaml`` (a MoveIt PlanningScene) and
``requestNNNN.yaml`` (a MotionPlanRequest with a joint goal) per problem; each pair is read
by :func:`deplan.config.moveit_reader.read_moveit` (static boxes and cylinders, no floor)
and written as ``<arm>-mbm-<family>-<NNNN>.toml``.  The safety margin is small (2 mm by
default): the goals are grasps, 4-10 mm from the objects on the arm's collision meshes.

A problem is refused, and said why in ``mbm-refusals.json`` beside the scenarios, when it
cannot be read (a joint goal outside the URDF's limits, say), or when its start or goal
configuration is in collision under deplan's model of the arm (capsules fitted to the
meshes, larger than the meshes: an obstacle pair or a self pair below 0 m).

The scene's world is the arm's base frame for the Panda (``panda_link0``); for the UR5 it
is the pedestal's frame, the base 0.9144 m above it and turned 1.57 rad about z (VAMP's
``resources/ur5/ur5.urdf``, ``offset_joint``), which :data:`BASE_POSES` undoes.
"""

from __future__ import annotations

import json
import logging
import math
import re
import tarfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from deplan.collision.path_check import check_path
from deplan.config.moveit_reader import MoveItProblem, read_moveit
from deplan.config.scenario_writer import write_scenario
from deplan.errors import DeplanError
from deplan.planning.scenario_backend import scenario_backend

log = logging.getLogger(__name__)

#: the refusals file written beside the scenarios
REFUSALS_FILE = "mbm-refusals.json"
#: the archive's problem files: ``problems/<family>_<arm>/<scene|request>NNNN.yaml``
MEMBER = re.compile(r"(?:^|/)([A-Za-z0-9_]+)_([A-Za-z0-9]+)/(scene|request)(\d+)\.ya?ml$")
#: each arm's base pose in MotionBenchMaker's world: (position m, quaternion x, y, z, w)
BASE_POSES: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "ur5": ((0.0, 0.0, 0.9144), (0.0, 0.0, math.sin(0.785), math.cos(0.785))),
}
#: the kinds of refusal, in the order they are checked
KINDS = (
    "unreadable",
    "start outside limits",
    "goal outside limits",
    "start in collision",
    "goal in collision",
)


@dataclass(frozen=True)
class MbmOptions:
    """How the problems become scenarios: ``margin`` (m), the ``[planner.cost]
    safety_margin``; ``max_steps``, the ``[planner] max_steps``; ``time_limit`` (s), the
    ``[planner] time_limit`` (None: deplan's default)."""

    margin: float = 0.002
    max_steps: int = 150
    time_limit: float | None = None


@dataclass(frozen=True)
class Problem:
    """One problem of the archive: its ``family`` (``bookshelf_small``), ``arm``,
    ``index`` and the parsed scene and request YAML."""

    family: str
    arm: str
    index: int
    scene: Any = field(repr=False)
    request: Any = field(repr=False)

    @property
    def label(self) -> str:
        return f"{self.family}-{self.index:04d}"


@dataclass(frozen=True)
class Refusal:
    """A problem not converted: its ``label``, the ``kind`` (one of :data:`KINDS`) and
    the ``reason`` (one line)."""

    arm: str
    label: str
    kind: str
    reason: str

    def __str__(self) -> str:
        return f"{self.arm} {self.label}: {self.kind}: {self.reason}"


def read_archive(path: str | Path) -> list[Problem]:
    """The problems of an MBM archive (any tar compression), sorted by arm, family and
    index; a scene without its request (or the reverse) is an error."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise DeplanError(f"--mbm-archive {path}: no such file")
    found: dict[tuple[str, str, int], dict[str, Any]] = {}
    try:
        with tarfile.open(path, "r:*") as tar:
            for member in tar.getmembers():
                match = MEMBER.search(member.name)
                handle = tar.extractfile(member) if member.isfile() else None
                if match is None or handle is None:
                    continue
                family, arm, what, index = match.groups()
                text = handle.read().decode("utf-8")
                found.setdefault((arm, family, int(index)), {})[what] = _parsed(yaml, text, member)
    except (tarfile.TarError, OSError, EOFError) as exc:
        raise DeplanError(f"--mbm-archive {path}: not a readable tar archive ({exc})") from None
    problems = []
    for (arm, family, index), parts in sorted(found.items()):
        if set(parts) != {"scene", "request"}:
            missing = ({"scene", "request"} - set(parts)).pop()
            raise DeplanError(
                f"--mbm-archive {path}: {family}_{arm} problem {index:04d} has no {missing} file"
            )
        problems.append(Problem(family, arm, index, parts["scene"], parts["request"]))
    if not problems:
        raise DeplanError(
            f"--mbm-archive {path}: holds no problems/<family>_<arm>/sceneNNNN.yaml and "
            f"requestNNNN.yaml files"
        )
    return problems


def _parsed(yaml, text: str, member: tarfile.TarInfo) -> Any:
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise DeplanError(f"{member.name}: malformed YAML: {' '.join(str(exc).split())}") from None


def convert(problem: Problem, options: MbmOptions) -> MoveItProblem | Refusal:
    """The problem read for deplan, or why it is refused (:data:`KINDS`)."""
    try:
        read = read_moveit(
            problem.scene,
            problem.request,
            problem.arm,
            base_pose=BASE_POSES.get(problem.arm),
            name=f"mbm-{problem.label}",
            safety_margin=options.margin,
            **_overrides(options),
        )
    except DeplanError as exc:
        text = str(exc).removeprefix("MoveIt request: ").removeprefix("MoveIt scene: ")
        kind = "unreadable"
        if "outside its limits" in text:
            kind = "goal outside limits" if "goal_constraints" in text else "start outside limits"
        return Refusal(problem.arm, problem.label, kind, text)
    problem_text = collision(read)
    if problem_text is not None:
        kind, reason = problem_text
        return Refusal(problem.arm, problem.label, kind, reason)
    return read


def _overrides(options: MbmOptions) -> dict[str, Any]:
    """The ``[planner]`` options of every scenario."""
    chosen: dict[str, Any] = {"max_steps": options.max_steps}
    if options.time_limit is not None:
        chosen["time_limit"] = options.time_limit
    return chosen


def collision(read: MoveItProblem) -> tuple[str, str] | None:
    """``(kind, reason)`` when the start or the goal configuration overlaps an obstacle
    or the arm itself under deplan's model (signed clearance below 0 m), else None."""
    scenario = read.scenario
    backend = scenario_backend(scenario)
    obstacles = scenario.world_obstacles
    at = obstacles.at(0.0)
    for what, q in (("start", scenario.start), ("goal", scenario.goal_spec.q)):
        if q is None:
            continue
        opts = scenario.options
        check = check_path(backend, q[None], opts.dt, obstacles, opts.check_resolution)
        if check.min_clearance >= 0:
            continue
        if check.self_clearance < 0:
            return (
                f"{what} in collision",
                f"the arm overlaps itself by {-check.self_clearance:.4f} m",
            )
        pairs = backend.clearances(q[None, None], at)[0, 0]
        c, j = np.unravel_index(int(np.argmin(pairs)), pairs.shape)
        link = scenario.robot.capsules[c].link
        return (
            f"{what} in collision",
            f"{link} overlaps {read.labels[j]!r} by {-float(pairs[c, j]):.4f} m",
        )
    return None


def generate(
    out_dir: str | Path, arms: list[str], archive: str | Path, options: MbmOptions
) -> tuple[list[Path], list[Refusal]]:
    """Convert every problem of ``archive`` for ``arms`` into ``out_dir``; write the
    refusals file there.  Returns ``(scenario files, refusals)``."""
    problems = read_archive(archive)
    held = sorted({p.arm for p in problems})
    missing = [a for a in arms if a not in held]
    if missing:
        raise DeplanError(
            f"--mbm-archive {archive}: holds problems for {', '.join(held)}, none for "
            f"{', '.join(missing)} (each arm has its own archive)"
        )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths, refusals = [], []
    for problem in (p for p in problems if p.arm in arms):
        result = convert(problem, options)
        if isinstance(result, Refusal):
            log.info("%s", result)
            refusals.append(result)
            continue
        path = out / f"{problem.arm}-mbm-{problem.label}.toml"
        paths.append(write_scenario(result.scenario, path, _description(problem, result, archive)))
    write_refusals(out / REFUSALS_FILE, archive, options, len(paths), refusals)
    return paths, refusals


def _description(problem: Problem, read: MoveItProblem, archive: str | Path) -> str:
    text = (
        f"{problem.arm}, MotionBenchMaker {problem.family} problem {problem.index:04d} "
        f"(scene{problem.index:04d}.yaml, request{problem.index:04d}.yaml of {Path(archive).name})"
    )
    dropped = read.dropped_text()
    return f"{text}; {dropped}" if dropped else text


def write_refusals(
    path: Path, archive: str | Path, options: MbmOptions, converted: int, refusals: list[Refusal]
) -> Path:
    """The refusals file: the archive, the margin, counts by kind, one entry per refusal."""
    counts = Counter(r.kind for r in refusals)
    doc = {
        "archive": str(archive),
        "margin_m": options.margin,
        "converted": converted,
        "refused": len(refusals),
        "refused_by_kind": {k: counts[k] for k in KINDS if counts[k]},
        "refusals": [
            {"arm": r.arm, "problem": r.label, "kind": r.kind, "reason": r.reason} for r in refusals
        ],
    }
    path.write_text(json.dumps(doc, indent=1) + "\n")
    return path


def summary(paths: list[Path], refusals: list[Refusal]) -> str:
    """One line: converted, refused, and the refusals by kind."""
    counts = Counter(r.kind for r in refusals)
    kinds = ", ".join(f"{counts[k]} {k}" for k in KINDS if counts[k])
    return f"mbm: {len(paths)} converted, {len(refusals)} refused" + (
        f" ({kinds})" if kinds else ""
    )
