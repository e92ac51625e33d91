"""Cost of point-cloud obstacles in the compiled kernel: a UR5 among spheres and clouds.

Prints a markdown table: the time per batch of ``--batch`` configurations of the kernel
backend's ``min_clearance`` (the planner's fused check: every capsule against every
obstacle and the self pairs, the minimum) and ``clearances`` (every capsule-obstacle
pair's exact clearance) among 1, 5 and 25 spheres, and point clouds of 100, 1,000 and
10,000 points; and, for the clouds, ``min_clearance`` with the tree's culling off (one
leaf: every point visited), the brute-force cost the tree saves.  Medians of
``--repeats`` runs after a warm-up.  Usage::

    python scripts/bench_points.py [--batch 150] [--repeats 7]

The configurations are uniform within the UR5's joint limits (seeded); the cloud is a
depth camera's view of a curved surface patch 0.6 m x 0.6 m in front of the arm, with
noise, each point a ball of radius 1 cm; the spheres (radius 0.1 m) sit on the same patch.
"""

from __future__ import annotations

import argparse
import datetime
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import deplan
from deplan.backends.kernel_backend import KernelBackend
from deplan.kernel.obstacles import ShapeTable
from deplan.kernel.points_distance import PointClouds
from deplan.shape_kinds.registry import POINTS
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

ROOT = Path(__file__).resolve().parents[1]
#: where the surface patch is (m) and the balls' radii (m)
PATCH_CENTER = np.array([0.35, 0.35, 0.45])
POINT_RADIUS = 0.01
SPHERE_RADIUS = 0.1


def surface_points(count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` points of a curved 0.6 m square patch (local frame, m), with 2 mm noise."""
    u, v = rng.uniform(-0.3, 0.3, (2, count))
    w = 0.4 * (u * u + v * v) + rng.normal(0.0, 0.002, count)
    return np.column_stack([u, w, v])


def worlds(rng: np.random.Generator) -> list[tuple[str, list[Obstacle]]]:
    spots = PATCH_CENTER + surface_points(25, rng)
    out = [
        ("1 sphere", [Obstacle(spots[0], SPHERE_RADIUS)]),
        ("5 spheres", [Obstacle(c, SPHERE_RADIUS) for c in spots[:5]]),
        ("25 spheres", [Obstacle(c, SPHERE_RADIUS) for c in spots]),
    ]
    for count in (100, 1_000, 10_000):
        cloud = Obstacle(
            PATCH_CENTER, shape="points", radius=POINT_RADIUS, points=surface_points(count, rng)
        )
        out.append((f"cloud of {count:,} points", [cloud]))
    return out


def timed(call, repeats: int) -> float:
    """Median wall time (s) of ``call()`` over ``repeats`` runs after one warm-up."""
    call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=150, help="configurations per batch")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    rng = np.random.default_rng(7)
    robot = deplan.load_scenario(ROOT / "examples" / "ur5.toml").robot
    lower, upper = robot.lower, robot.upper
    Q = rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi), (args.batch, robot.nq))
    rows = []
    for name, obstacles in worlds(rng):
        world = ObstacleSet.of(obstacles)
        backend = KernelBackend(robot, world)
        centers = world.at(0.0)
        fused = timed(lambda: backend.min_clearance(Q[None], centers), args.repeats)
        table = timed(lambda: backend.clearances(Q[None], centers), args.repeats)
        brute = "-"
        if np.any(world.kinds == POINTS):
            held = backend.shape_table
            one_leaf = PointClouds.build(world.kinds == POINTS, world.points, world.point_start,
                                         leaf=len(world.points))  # fmt: skip
            flat = ShapeTable(held.kinds, held.rots, held.dims, held.checked, held.ends, one_leaf)
            kernel = backend.kernel
            seconds = timed(lambda: kernel.min_clearance(Q, centers, flat), args.repeats)
            brute = f"{seconds * 1e3:.2f}"
            same = np.array_equal(kernel.min_clearance(Q, centers, flat),
                                  backend.min_clearance(Q[None], centers)[0])  # fmt: skip
            assert same, "the culled minimum differs from the brute-force one"
        rows.append((name, world.points.shape[0], fused * 1e3, table * 1e3, brute))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=ROOT).stdout.strip()  # fmt: skip
    print(f"UR5, kernel backend, batches of {args.batch} configurations, medians of "
          f"{args.repeats}; commit {commit}, {datetime.date.today()}, {platform.node()}, "
          f"{platform.processor() or platform.machine()}\n")  # fmt: skip
    print("| obstacles | points | min_clearance (ms / batch) | clearances (ms / batch) "
          "| min_clearance, no culling (ms / batch) |")  # fmt: skip
    print("|---|---:|---:|---:|---:|")
    for name, points, fused, table, brute in rows:
        print(f"| {name} | {points:,} | {fused:.2f} | {table:.2f} | {brute} |")


if __name__ == "__main__":
    main()
