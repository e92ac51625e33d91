"""How tight each collision model is, link by link, and what it costs the kernel.

    python scripts/model_fit.py [ARM ...]        (default: panda ur5)

For each known arm, loads the ``single`` and the ``tight`` collision models and prints per
link: capsules (single -> tight), the convex hull's volume of the link's collision
geometry (cm^3), the capsule union's volume over it (Monte Carlo, 200,000 points), and
the largest and mean distance (mm) from points on the union's boundary to the link's
surface (:mod:`deplan.robot.fit_quality`), with the worst coverage (<= 0: every vertex and
sampled triangle point inside).  Then the kernel backend's ``min_clearance`` on batches of
150 random configurations among 10 static spheres: median time over 50 batches (ms), for
both models, with their capsule and self-pair counts.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from deplan.backends import make_backend
from deplan.robot import known as robots
from deplan.robot.fit_quality import fit_quality, hull_volume
from deplan.robot.link_surface import urdf_surfaces
from deplan.robot.loading import load_known
from deplan.world.obstacle_set import ObstacleSet

BATCH, REPEATS, SPHERES = 150, 50, 10


def load(name: str, model: str):
    return load_known(name, collision_model=model)[1]


def fits(robot, link: str) -> list:
    return [(c.a, c.b, c.radius) for c in robot.capsules if c.link == link]


def link_table(name: str, single, tight) -> None:
    arm, urdf, _ = robots.resolve(name)
    print(f"\n{name}: per link (single -> tight)")
    print(f"{'link':18s} {'caps':>6s} {'hull cm3':>9s} {'union/hull':>12s} "
          f"{'max excess mm':>15s} {'mean excess mm':>16s} {'cover mm':>9s}")  # fmt: skip
    for link, surface in urdf_surfaces(urdf, robots.package_dirs(arm)).items():
        hull = hull_volume(surface)
        one = fit_quality(surface, fits(single, link), hull)
        few = fit_quality(surface, fits(tight, link), hull)
        print(
            f"{link:18s} {one.capsules:>2d} -> {few.capsules:<2d} {hull * 1e6:9.1f} "
            f"{one.volume_ratio:5.2f} -> {few.volume_ratio:4.2f} "
            f"{one.max_excess * 1e3:6.1f} -> {few.max_excess * 1e3:5.1f} "
            f"{one.mean_excess * 1e3:7.1f} -> {few.mean_excess * 1e3:5.1f} "
            f"{few.worst_depth * 1e3:9.1e}"
        )


def kernel_cost(robot) -> float:
    """Median seconds of one ``min_clearance`` call on ``BATCH`` configurations."""
    rng = np.random.default_rng(0)
    centres = rng.uniform([-0.6, -0.6, 0.0], [0.6, 0.6, 1.0], (SPHERES, 3))
    obstacles = ObstacleSet(centres, np.zeros_like(centres), rng.uniform(0.03, 0.1, SPHERES))
    backend = make_backend("kernel", robot, obstacles.radii)
    Q = rng.uniform(robot.lower, robot.upper, (REPEATS, BATCH, robot.nq))
    at = obstacles.at(np.zeros(1))
    backend.min_clearance(Q[0][None], at)  # compile
    times = []
    for batch in Q:
        start = time.perf_counter()
        backend.min_clearance(batch[None], at)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main(names: list[str]) -> None:
    for name in names:
        single, tight = load(name, "single"), load(name, "tight")
        link_table(name, single, tight)
        print(f"kernel min_clearance, {BATCH} configurations, {SPHERES} spheres (median):")
        for label, robot in (("single", single), ("tight", tight)):
            cost = kernel_cost(robot)
            print(
                f"  {label:6s} {len(robot.capsules):3d} capsules {len(robot.self_pairs):4d} "
                f"self pairs: {cost * 1e3:7.3f} ms per batch"
            )


if __name__ == "__main__":
    main(sys.argv[1:] or ["panda", "ur5"])
