"""Seeded suites of scenario files: families of the paper's kind for several arms.

Families (obstacle count, speeds, radii; all draw a reachable goal, a start clear of
the obstacles, and one obstacle crossing the straight end-effector route while the
arm moves -- see :mod:`deplan.bench.scenario_gen`):

* ``static``  -- 3 static spheres (the crossing one sits on the route);
* ``paper``   -- 3 spheres at 5-25 cm/s, the paper's kind;
* ``fast``    -- 3 spheres at 30-60 cm/s;
* ``crowded`` -- 10 spheres of 4-10 cm at 5-25 cm/s;
* ``blocker`` -- a static sphere of 10-15 cm on the straight end-effector route
  (the crossing obstacle, standing still), plus 2 moving ones of the paper's kind;
* ``table``   -- a floor, a table with legs under the goal, a ball rolling across it and a
  forearm capsule crossing the route (:mod:`deplan.bench.world_gen`);
* ``shelf``   -- a floor, a shelf around the goal, a forearm capsule sweeping in on
  keyframes and stopping, and a moving sphere (:mod:`deplan.bench.world_gen`);
* ``random-obstacles`` -- N small spheres on straight courses that turn at the workspace's
  walls, for online planning; one set per N, named ``random-obstacles-n<N>-<k>``
  (:mod:`deplan.bench.random_obstacles`).  Not a default family;
* ``interceptor`` -- N spheres in the same workspace flying at exactly the speed bound and
  re-aimed at the arm every 0.4 s; named ``interceptor-n<N>-<k>``
  (:mod:`deplan.bench.interceptor`).  Not a default family.

``mbm`` (MotionBenchMaker problems converted from an archive, :mod:`deplan.bench.mbm`) is
not drawn: ``deplan bench generate --families mbm --mbm-archive PATH`` converts it.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from deplan.bench.interceptor import InterceptorFamily
from deplan.bench.random_obstacles import RandomObstaclesFamily, checked_radius
from deplan.bench.scenario_gen import PAPER, Family, random_scenario
from deplan.bench.world_gen import WorldFamily
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import Scenario
from deplan.config.scenario_writer import write_scenario
from deplan.errors import DeplanError, lookup
from deplan.robot import Robot, load_robot
from deplan.robot import known as robots
from deplan.robot.loading import load_known
from deplan.robot.model import PAPER_ARM_URDF

AnyFamily = Family | WorldFamily | RandomObstaclesFamily
FAMILIES: dict[str, AnyFamily] = {
    "static": replace(PAPER, name="static", speed=(0.0, 0.0)),
    "paper": PAPER,
    "fast": replace(PAPER, name="fast", speed=(0.3, 0.6)),
    "crowded": replace(PAPER, name="crowded", obstacles=10, radius=(0.04, 0.10)),
    "blocker": replace(PAPER, name="blocker", blocker_radius=(0.10, 0.15)),
    "table": WorldFamily("table"),
    "shelf": WorldFamily("shelf"),
    "random-obstacles": RandomObstaclesFamily(),
    "interceptor": InterceptorFamily(),
}
#: The families drawn when none are named: the five sphere families of the paper's kind.
DEFAULT_FAMILIES = ("static", "paper", "fast", "crowded", "blocker")
#: Arms of the suites: the paper's (analytic backend) and the known ones (Pinocchio).
SUITE_ROBOTS = ("arm3dof", "ur5", "panda")


def suite_robot(name: str) -> tuple[Robot, str]:
    """``(robot, backend)`` of a suite arm."""
    if name == "arm3dof":
        arm = robots.known_arm("arm3dof")
        return load_robot(PAPER_ARM_URDF, "ee", **robots.loading_defaults(arm)), "analytic"
    return load_known(name)[1], "kernel"


def draw(robot: Robot, rng: np.random.Generator, fam: AnyFamily, options) -> Scenario:
    """One scenario of family ``fam``."""
    if isinstance(fam, (WorldFamily, RandomObstaclesFamily)):
        return fam.draw(robot, rng, options)
    return random_scenario(robot, rng, fam, options)


def family(name: str) -> AnyFamily:
    return lookup(FAMILIES, name, "scenario family")


def obstacle_families() -> tuple[str, ...]:
    """The families that take an obstacle count, a speed bound and a radius
    (``--obstacles``, ``--max-speed``, ``--radius``): ``random-obstacles`` and its kin."""
    return tuple(n for n, f in FAMILIES.items() if isinstance(f, RandomObstaclesFamily))


def variants(
    name: str,
    counts: list[int] | None = None,
    max_speed: float | None = None,
    radius: float | None = None,
) -> list[tuple[str, tuple[int, ...], AnyFamily]]:
    """``(label, seed key, family)`` of each set of scenarios family ``name`` makes: one of
    every obstacle count (``counts``, default the family's) for the
    :func:`obstacle_families`, labelled ``<name>-n<N>`` and keyed ``(N,)`` (at ``max_speed``
    m/s and of ``radius`` m when given); the family itself, keyed ``()``, for the others."""
    fam = family(name)
    if not isinstance(fam, RandomObstaclesFamily):
        return [(name, (), fam)]
    given = {"max_speed": max_speed, "radius": radius}
    fam = replace(fam, **{k: v for k, v in given.items() if v is not None})
    if counts is not None:
        fam = replace(fam, counts=tuple(counts))
    return [(f"{name}-n{n}", (n,), replace(fam, obstacles=n)) for n in fam.counts]


def _description(robot_name: str, label: str, fam: AnyFamily, seed: int, k: int, scenario) -> str:
    text = f"{robot_name}, family {label}, suite seed {seed}, scenario {k}"
    if isinstance(fam, RandomObstaclesFamily):
        text += "; " + fam.description(scenario.robot, scenario.options)
    return text


def generate(
    out_dir: str | Path,
    robot_names: list[str],
    family_names: list[str],
    count: int,
    seed: int,
    max_steps: int = 150,
    obstacle_counts: list[int] | None = None,
    max_speed: float | None = None,
    radius: float | None = None,
) -> list[Path]:
    """Write ``count`` scenarios per robot and family into ``out_dir``; returns the files.

    File ``<robot>-<family>-<k>.toml`` is drawn from ``default_rng([seed, r, f, k])``
    (r, f the robot's and the family's positions in :data:`SUITE_ROBOTS` and
    :data:`FAMILIES`), so a file does not depend on which others are generated.  The
    ``random-obstacles`` family writes ``<robot>-random-obstacles-n<N>-<k>.toml`` for each
    N of ``obstacle_counts`` (default 1, 2, 5, 10, 20, 50), drawn from
    ``default_rng([seed, r, f, N, k])``, its obstacles at up to ``max_speed`` m/s (default
    0.5) and of ``radius`` m (default: the family's, scaled to the arm); ``interceptor``
    likewise (``<robot>-interceptor-n<N>-<k>.toml``, default N 1, 2, 5, 10, every obstacle
    at ``max_speed``); the three are refused without one of these families.
    """
    if count < 1:
        raise DeplanError(f"count = {count}: expected >= 1")
    _check_obstacle_families(family_names, obstacle_counts, max_speed, radius)
    sets = [(f, *v) for f in family_names for v in variants(f, obstacle_counts, max_speed, radius)]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for robot_name in robot_names:
        if robot_name not in SUITE_ROBOTS:
            raise DeplanError(
                f"unknown suite robot '{robot_name}'; expected some of: {', '.join(SUITE_ROBOTS)}"
            )
        robot, backend = suite_robot(robot_name)
        r = SUITE_ROBOTS.index(robot_name)
        for family_name, label, key, fam in sets:
            f = list(FAMILIES).index(family_name)
            for k in range(count):
                rng = np.random.default_rng([seed, r, f, *key, k])
                options = PlannerOptions(backend=backend, max_steps=max_steps, seed=k)
                scenario = replace(draw(robot, rng, fam, options), name=f"{label}-{k:03d}")
                path = out / f"{robot_name}-{label}-{k:03d}.toml"
                text = _description(robot_name, label, fam, seed, k, scenario)
                write_scenario(scenario, path, text)
                paths.append(path)
    return paths


def _check_obstacle_families(
    family_names: list[str],
    obstacle_counts: list[int] | None,
    max_speed: float | None,
    radius: float | None,
) -> None:
    """DeplanError when obstacle counts, a speed or a radius are given without a family
    using them (:func:`obstacle_families`); a radius outside the families' range."""
    takers = obstacle_families()
    if radius is not None:
        checked_radius(radius)
    if any(name in takers for name in family_names):
        return
    for what, value in (
        ("obstacle_counts", obstacle_counts),
        ("max_speed", max_speed),
        ("radius", radius),
    ):
        if value is not None:
            raise DeplanError(
                f"{what} = {value!r}: only the {' and '.join(takers)} families use it; the "
                f"families asked for are {', '.join(family_names)}"
            )
