"""Seeded random scenarios of a real cell: a floor, static furniture, a few moving things.

Two families, drawn for any arm (sizes scale with its reach ``R = Robot.arm_length``):

``table``
    A table top (a box, 4 cm thick, ``0.35-0.7 R`` a side, turned about z) with four legs
    down to the floor; the goal 5-20 cm above the top; a ball rolling across the top
    through the goal's neighbourhood while the arm moves, and a capsule (a forearm,
    radius 4-6 cm, 25-35 cm long) crossing the straight end-effector route.
``shelf``
    A shelf facing the arm: two boards (the compartment's floor and ceiling), two side
    walls and a back wall; the goal inside the compartment, 5-15 cm behind its front
    edge; a forearm capsule sweeping in on keyframes (from 40-60 cm aside to beside the
    straight route, in 1-2 s) and stopping there, and a sphere moving at 5-25 cm/s.

A draw starts from a reachable goal configuration (its end effector is the goal) and
puts the furniture around that goal, then is rejected unless: the goal is within reach
of a configuration clear of everything (``goal_pose_clearance`` against the furniture, the
floor and the moving obstacles on arrival), the start (drawn within the limits, at least
``min_travel`` from the goal) is ``start_clearance`` clear at t = 0, and at every instant
of the horizon some configuration (of ``avoid_samples`` random ones and the start) keeps
``avoid_clearance`` from everything -- so a planner can succeed.  The floor is on (as for
every arm by name).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan.backends import make_backend
from deplan.bench.scenario_gen import any_pose_clear, avoidable, goal_poses
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import Scenario
from deplan.robot import Robot
from deplan.world.floor import World
from deplan.world.motion import Keyframes
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle
from deplan.world.shapes import rpy_matrix

BOARD = 0.025  # thickness of shelf boards and walls (m)
TOP = 0.04  # thickness of a table top (m)
LEG = 0.04  # edge of a table leg (m)


@dataclass(frozen=True)
class WorldFamily:
    """A family of furnished scenarios (SI): ``name`` is ``table`` or ``shelf``."""

    name: str
    min_travel: float = 0.3
    limit_margin: float = 0.1
    start_clearance: float = 0.08
    goal_pose_clearance: float = 0.06
    avoid_clearance: float = 0.05
    avoid_samples: int = 64

    def draw(
        self, robot: Robot, rng: np.random.Generator, options: PlannerOptions, tries: int = 2000
    ) -> Scenario:
        """One acceptable scenario of this family (module docstring).  The paper's
        analytic backend knows no boxes: such options get the compiled kernel instead."""
        if options.backend == "analytic":
            options = dataclasses.replace(options, backend="kernel")
        furnish = FURNISH[self.name]
        fk = make_backend("pinocchio", robot, np.zeros(0))
        inset = self.limit_margin * (robot.upper - robot.lower) / 2
        lower, upper = robot.lower + inset, robot.upper - inset
        for _ in range(tries):
            q_start, q_goal = rng.uniform(lower, upper), rng.uniform(lower, upper)
            ee_start, goal = fk.ee_position(np.array([q_start, q_goal]))
            if np.linalg.norm(goal - ee_start) < self.min_travel:
                continue
            duration = max(float(np.max(np.abs(q_goal - q_start) / robot.velocity_limit)), 0.5)
            obstacles = furnish(robot, rng, ee_start, goal, duration)
            if obstacles is None:
                continue
            if self._acceptable(robot, rng, q_start, goal, obstacles, duration, options):
                return Scenario(
                    robot=robot,
                    start=q_start,
                    goal=goal,
                    obstacles=tuple(obstacles),
                    options=options,
                    name=self.name,
                    world=World(floor=True),
                )
        raise RuntimeError(f"no acceptable '{self.name}' scenario in {tries} draws")

    def _acceptable(
        self,
        robot: Robot,
        rng: np.random.Generator,
        q_start: np.ndarray,
        goal: np.ndarray,
        obstacles: list[Obstacle],
        duration: float,
        options: PlannerOptions,
    ) -> bool:
        """Start clear at t = 0, a goal pose clear on arrival, every instant avoidable."""
        world = ObstacleSet.of(obstacles).with_floor(0.0)
        backend = make_backend("pinocchio", robot, world, options.cost.safety_margin)
        if backend.min_clearance(q_start[None, None], world.at(0.0))[0, 0] < self.start_clearance:
            return False
        arrival = world.at(np.linspace(duration, 3.0 * duration, 11))
        poses = goal_poses(backend, robot, goal, q_start, rng)
        if not any_pose_clear(backend, poses, arrival, self.goal_pose_clearance):
            return False
        horizon = options.max_steps * options.dt
        times = np.linspace(0.0, horizon, max(2, int(horizon / 0.2) + 1))
        return avoidable(
            backend, rng, q_start, world, times, self.avoid_samples, self.avoid_clearance
        )


def _box(center, size, yaw: float = 0.0) -> Obstacle:
    rotation = rpy_matrix(0.0, 0.0, yaw)
    return Obstacle(
        shape="box",
        center=np.asarray(center, float),
        size=np.asarray(size, float),
        rotation=rotation,
    )


def _direction(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _crossing_capsule(rng, ee_start, goal, duration, speed=(0.05, 0.25)) -> Obstacle:
    """A forearm capsule through a point of the straight end-effector route, at the time the
    arm would pass it at full speed, turned at random."""
    u = rng.uniform(0.3, 0.7)
    velocity = rng.uniform(*speed) * _direction(rng)
    centre = ee_start + u * (goal - ee_start) - u * duration * velocity
    roll, pitch, yaw = rng.uniform(-math.pi, math.pi, 3)
    return Obstacle(
        shape="capsule",
        center=centre,
        radius=rng.uniform(0.04, 0.06),
        length=rng.uniform(0.25, 0.35),
        velocity=velocity,
        rotation=rpy_matrix(roll, pitch, yaw),
    )


def furnish_table(robot: Robot, rng, ee_start, goal, duration) -> list[Obstacle] | None:
    """A table under the goal (module docstring), or None where it cannot stand."""
    R = robot.arm_length
    top = goal[2] - rng.uniform(0.05, 0.2)
    if top < 0.1 or np.hypot(goal[0], goal[1]) < 0.3 * R:
        return None
    sx, sy = rng.uniform(0.35, 0.7, 2) * R
    yaw = rng.uniform(-math.pi, math.pi)
    axes = rpy_matrix(0.0, 0.0, yaw)[:2, :2]
    offset = axes @ (rng.uniform(-0.3, 0.3, 2) * (sx, sy))
    centre = np.array([goal[0] + offset[0], goal[1] + offset[1], top - TOP / 2])
    local_base = axes.T @ (-centre[:2])  # the base column must stand clear of the table
    if np.all(np.abs(local_base) < np.array([sx, sy]) / 2 + 0.15):
        return None
    obstacles = [_box(centre, (sx, sy, TOP), yaw)]
    for cx, cy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        corner = axes @ (np.array([cx * sx, cy * sy]) / 2 - np.array([cx, cy]) * LEG)
        leg_h = top - TOP
        obstacles.append(
            _box((centre[0] + corner[0], centre[1] + corner[1], leg_h / 2), (LEG, LEG, leg_h), yaw)
        )
    ball = rng.uniform(0.04, 0.07)
    speed = rng.uniform(0.05, 0.25)
    heading = rng.uniform(-math.pi, math.pi)
    velocity = speed * np.array([math.cos(heading), math.sin(heading), 0.0])
    arrive = rng.uniform(0.3, 1.0) * duration
    rolling = np.array([goal[0], goal[1], top + ball]) + rng.uniform(-0.1, 0.1) * np.array(
        [1.0, 1.0, 0.0]
    )
    obstacles.append(Obstacle(center=rolling - arrive * velocity, radius=ball, velocity=velocity))
    obstacles.append(_crossing_capsule(rng, ee_start, goal, duration))
    return obstacles


def furnish_shelf(robot: Robot, rng, ee_start, goal, duration) -> list[Obstacle] | None:
    """A shelf around the goal (module docstring), or None where it cannot stand."""
    R = robot.arm_length
    reach = float(np.hypot(goal[0], goal[1]))
    below, above = rng.uniform(0.06, 0.15), rng.uniform(0.15, 0.3)
    if reach < 0.4 * R or goal[2] - below < 0.05:
        return None
    yaw = math.atan2(goal[1], goal[0])  # the shelf faces the arm
    out, side = (
        np.array([math.cos(yaw), math.sin(yaw), 0.0]),
        np.array([-math.sin(yaw), math.cos(yaw), 0.0]),
    )
    depth, width = rng.uniform(0.25, 0.35), rng.uniform(0.45, 0.8)
    front = rng.uniform(0.05, 0.15)  # the goal's depth behind the front edge
    middle = goal + (depth / 2 - front) * out  # centre of the compartment, at goal height
    height = below + above
    mid_z = goal[2] + (above - below) / 2
    obstacles = [
        _box(
            middle + (mid_z - goal[2] - height / 2 - BOARD / 2) * np.array([0, 0, 1.0]),
            (depth, width, BOARD),
            yaw,
        ),
        _box(
            middle + (mid_z - goal[2] + height / 2 + BOARD / 2) * np.array([0, 0, 1.0]),
            (depth, width, BOARD),
            yaw,
        ),
        _box(
            middle + (depth / 2 + BOARD / 2) * out + (mid_z - goal[2]) * np.array([0, 0, 1.0]),
            (BOARD, width, height + 2 * BOARD),
            yaw,
        ),
    ]
    for s in (1.0, -1.0):
        wall = middle + s * (width / 2 + BOARD / 2) * side + (mid_z - goal[2]) * np.array([0, 0, 1])
        obstacles.append(_box(wall, (depth, BOARD, height + 2 * BOARD), yaw))
    u = rng.uniform(0.3, 0.6)
    beside = ee_start + u * (goal - ee_start) + rng.choice([-1, 1]) * rng.uniform(0.15, 0.25) * side
    start = beside + rng.choice([-1, 1]) * rng.uniform(0.4, 0.6) * side
    sweep = rng.uniform(1.0, 2.0)
    keys = Keyframes(np.array([0.0, sweep]), np.array([start, beside]))
    obstacles.append(
        Obstacle(
            shape="capsule",
            radius=rng.uniform(0.04, 0.06),
            length=rng.uniform(0.25, 0.35),
            keyframes=keys,
            rotation=rpy_matrix(0.0, math.pi / 2, yaw),
        )
    )
    velocity = rng.uniform(0.05, 0.25) * _direction(rng)
    centre = ee_start + rng.uniform(0.2, 0.8) * (goal - ee_start) + 0.3 * _direction(rng)
    obstacles.append(Obstacle(center=centre, radius=rng.uniform(0.04, 0.08), velocity=velocity))
    return obstacles


Furnish = Callable[..., "list[Obstacle] | None"]
FURNISH: dict[str, Furnish] = {"table": furnish_table, "shelf": furnish_shelf}
