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
  keyframes and stopping, and a moving sphere (:mod:`deplan.bench.world_gen`).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from deplan.bench.scenario_gen import PAPER, Family, random_scenario
from deplan.bench.world_gen import WorldFamily
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import Scenario
from deplan.config.scenario_writer import write_scenario
from deplan.errors import DeplanError, lookup
from deplan.robot import Robot, load_robot
from deplan.robot import known as robots
from deplan.robot.model import PAPER_ARM_URDF

FAMILIES: dict[str, Family | WorldFamily] = {
    "static": replace(PAPER, name="static", speed=(0.0, 0.0)),
    "paper": PAPER,
    "fast": replace(PAPER, name="fast", speed=(0.3, 0.6)),
    "crowded": replace(PAPER, name="crowded", obstacles=10, radius=(0.04, 0.10)),
    "blocker": replace(PAPER, name="blocker", blocker_radius=(0.10, 0.15)),
    "table": WorldFamily("table"),
    "shelf": WorldFamily("shelf"),
}
#: The families drawn when none are named: the five sphere families of the paper's kind.
DEFAULT_FAMILIES = ("static", "paper", "fast", "crowded", "blocker")
#: Arms of the suites: the paper's (analytic backend) and the known ones (Pinocchio).
SUITE_ROBOTS = ("arm3dof", "ur5", "panda")


def suite_robot(name: str) -> tuple[Robot, str]:
    """``(robot, backend)`` of a suite arm."""
    if name == "arm3dof":
        return load_robot(PAPER_ARM_URDF, "ee", name="arm3dof"), "analytic"
    return robots.load_known(name)[1], "kernel"


def draw(robot: Robot, rng: np.random.Generator, fam: Family | WorldFamily, options) -> Scenario:
    """One scenario of family ``fam``."""
    if isinstance(fam, WorldFamily):
        return fam.draw(robot, rng, options)
    return random_scenario(robot, rng, fam, options)


def family(name: str) -> Family | WorldFamily:
    return lookup(FAMILIES, name, "scenario family")


def generate(
    out_dir: str | Path,
    robot_names: list[str],
    family_names: list[str],
    count: int,
    seed: int,
    max_steps: int = 150,
) -> list[Path]:
    """Write ``count`` scenarios per robot and family into ``out_dir``; returns the files.

    File ``<robot>-<family>-<k>.toml`` is drawn from ``default_rng([seed, r, f, k])``
    (r, f the robot's and the family's positions in :data:`SUITE_ROBOTS` and
    :data:`FAMILIES`), so a file does not depend on which others are generated.
    """
    if count < 1:
        raise DeplanError(f"count = {count}: expected >= 1")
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
        for family_name in family_names:
            fam = family(family_name)
            f = list(FAMILIES).index(family_name)
            for k in range(count):
                rng = np.random.default_rng([seed, r, f, k])
                options = PlannerOptions(backend=backend, max_steps=max_steps, seed=k)
                scenario = replace(draw(robot, rng, fam, options), name=f"{family_name}-{k:03d}")
                path = out / f"{robot_name}-{family_name}-{k:03d}.toml"
                write_scenario(
                    scenario,
                    path,
                    f"{robot_name}, family {family_name}, suite seed {seed}, scenario {k}",
                )
                paths.append(path)
    return paths
