"""Seeded random scenarios of the paper's kind: reachable goal, moving spheres, one crossing.

A scenario is drawn as follows (all from one ``numpy.random.Generator``):

1. start and goal configurations uniformly within the joint limits (shrunk
   by ``limit_margin`` so the start is not pinned to a limit); the goal
   position is the goal configuration's end effector, so it is reachable by
   construction.  Start and goal ends must be at least ``min_travel`` apart.
2. The motion time is estimated as ``T = max_j |dq_j| / w_max_j`` (the direct
   joint motion at full speed).  The *crossing* obstacle passes through a
   point ``u`` (uniform in [0.3, 0.7]) of the way along the straight
   end-effector route at time ``u T``, moving in a random direction.
3. The other obstacles start at random points of the workspace (within the
   arm's reach of the shoulder) and move in random directions.
4. A draw is rejected if the start is within ``start_clearance`` of an
   obstacle at t = 0, if an obstacle comes within ``goal_clearance`` of the
   goal point during [0, 3T] (the goal must not be occupied on arrival), or
   if the collision is unavoidable: at some time of the planning horizon
   (``max_steps * dt``) none of ``avoid_samples`` random configurations (and
   the start) is at least ``avoid_clearance`` from every obstacle -- an
   obstacle flying through the arm's base column, say, hits whatever the arm
   does.
5. With the floor on (an arm known by name, :func:`~deplan.config.world_reader.default_world`),
   a draw that passed is still rejected if the goal lies within ``goal_clearance`` of
   the floor or below it, if the start is within ``start_clearance`` of it (the capsules
   standing on it exempt, :mod:`deplan.robot.floor_contact`), or if no goal pose of
   step 4 keeps ``goal_pose_clearance`` from it.  These come last, so that a draw they
   pass takes the same random numbers as before the floor existed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deplan.backends import make_backend
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import Scenario
from deplan.config.world_reader import default_world
from deplan.planning.ik import ik_solutions
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle


@dataclass(frozen=True)
class Family:
    """Parameters of a family of random scenarios (SI: m, m/s)."""

    name: str = "paper"
    obstacles: int = 3
    speed: tuple[float, float] = (0.05, 0.25)
    radius: tuple[float, float] = (0.05, 0.15)
    min_travel: float = 0.3
    limit_margin: float = 0.1
    start_clearance: float = 0.1
    goal_clearance: float = 0.1
    avoid_clearance: float = 0.05
    avoid_samples: int = 64
    goal_pose_clearance: float = 0.06
    #: When set, the crossing obstacle is a static sphere of this radius range (m) standing
    #: on the straight end-effector route: a blocker.
    blocker_radius: tuple[float, float] | None = None


PAPER = Family()


def _random_direction(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_scenario(
    robot: Robot,
    rng: np.random.Generator,
    family: Family = PAPER,
    options: PlannerOptions | None = None,
    max_tries: int = 1000,
) -> Scenario:
    """Draw one scenario of ``family`` for ``robot`` (see the module docstring)."""
    options = options or PlannerOptions()
    kinematics = make_backend("pinocchio", robot, np.zeros(0))
    half_span = (robot.upper - robot.lower) / 2
    lower = robot.lower + family.limit_margin * half_span
    upper = robot.upper - family.limit_margin * half_span
    shoulder = np.array([0.0, 0.0, _shoulder_height(robot)])
    for _ in range(max_tries):
        q_start, q_goal = rng.uniform(lower, upper), rng.uniform(lower, upper)
        ee_start, goal = kinematics.ee_position(np.array([q_start, q_goal]))
        if np.linalg.norm(goal - ee_start) < family.min_travel:
            continue
        duration = max(float(np.max(np.abs(q_goal - q_start) / robot.velocity_limit)), options.dt)
        u = rng.uniform(0.3, 0.7)
        velocity = rng.uniform(*family.speed) * _random_direction(rng)
        if family.blocker_radius is not None:
            velocity = np.zeros(3)
        crossing = ee_start + u * (goal - ee_start) - u * duration * velocity
        radius = rng.uniform(*(family.blocker_radius or family.radius))
        obstacles = [Obstacle(crossing, radius, velocity)]
        for _ in range(family.obstacles - 1):
            centre = shoulder + robot.arm_length * rng.uniform() ** (1 / 3) * _random_direction(rng)
            velocity = rng.uniform(*family.speed) * _random_direction(rng)
            obstacles.append(Obstacle(centre, rng.uniform(*family.radius), velocity))
        horizon = options.max_steps * options.dt
        margin = options.cost.safety_margin
        if _acceptable(robot, rng, q_start, goal, obstacles, duration, horizon, family, margin):
            return Scenario(
                robot=robot,
                start=q_start,
                goal=goal,
                obstacles=tuple(obstacles),
                options=options,
                name=family.name,
            )
    raise RuntimeError(f"no acceptable '{family.name}' scenario in {max_tries} draws")


def _shoulder_height(robot: Robot) -> float:
    """Height of the second joint (the paper's shoulder) above the base at q = 0 (m)."""
    model = robot.model
    return float(model.jointPlacements[min(2, model.njoints - 1)].translation[2])


def _acceptable(
    robot: Robot,
    rng: np.random.Generator,
    q_start: np.ndarray,
    goal: np.ndarray,
    obstacles: list[Obstacle],
    duration: float,
    horizon: float,
    family: Family,
    margin: float,
) -> bool:
    """Start clear at t = 0; goal point clear during [0, 3T]; every instant avoidable; clear
    of the floor when it is on (its exemption at ``margin``, m)."""
    obstacle_set = ObstacleSet.of(obstacles)
    backend = make_backend("pinocchio", robot, obstacle_set.radii)
    start = backend.min_clearance(q_start[None, None], obstacle_set.at(0.0))[0, 0]
    if start < family.start_clearance:
        return False
    centres = obstacle_set.at(np.linspace(0.0, 3.0 * duration, 61))  # (T, J, 3)
    gap = np.linalg.norm(centres - goal, axis=2) - obstacle_set.radii
    if gap.min() < family.goal_clearance:
        return False
    arrival = obstacle_set.at(np.linspace(duration, 3.0 * duration, 21))
    poses = goal_poses(backend, robot, goal, q_start, rng)
    if not any_pose_clear(backend, poses, arrival, family.goal_pose_clearance):
        return False
    times = np.linspace(0.0, horizon, max(2, int(horizon / 0.1) + 1))
    if not avoidable(
        backend, rng, q_start, obstacle_set, times, family.avoid_samples, family.avoid_clearance
    ):
        return False
    return _clear_of_floor(robot, q_start, goal, poses, family, margin)


def goal_poses(backend, robot: Robot, goal: np.ndarray, q_start: np.ndarray, rng) -> list:
    """Distinct IK configurations of ``goal`` (nearest ``q_start`` first, 12 restarts)."""
    return ik_solutions(robot, goal, q_start, rng, restarts=12)


def any_pose_clear(backend, poses: list, arrival: np.ndarray, clearance: float) -> bool:
    """Whether some pose keeps ``clearance`` (m) from the obstacles at every arrival time
    (``arrival``: their centres, ``(T, J, 3)``)."""
    nq = backend.robot.nq
    return any(
        backend.min_clearance(np.broadcast_to(q, (len(arrival), 1, nq)), arrival).min() >= clearance
        for q in poses
    )


def avoidable(
    backend, rng, q_start, obstacles: ObstacleSet, times: np.ndarray, samples: int, clearance: float
) -> bool:
    """Whether at every time some configuration (the start, or one of ``samples`` drawn
    within the limits) keeps ``clearance`` (m) from every obstacle."""
    robot = backend.robot
    probes = np.vstack([q_start, rng.uniform(robot.lower, robot.upper, (samples, robot.nq))])
    Q = np.broadcast_to(probes, (len(times),) + probes.shape)
    best = backend.min_clearance(Q, obstacles.at(times)).max(axis=1)  # per time
    return bool(best.min() >= clearance)


def _clear_of_floor(
    robot: Robot,
    q_start: np.ndarray,
    goal: np.ndarray,
    poses: list[np.ndarray],
    family: Family,
    margin: float,
) -> bool:
    """Step 5 of the module's notes: goal, start and a goal pose clear of the floor (true
    without a floor)."""
    world = default_world(robot)
    if not world.floor:
        return True
    if goal[2] - world.floor_height < family.goal_clearance:
        return False
    floor = ObstacleSet.of([]).with_floor(world.floor_height)
    backend = make_backend("pinocchio", robot, floor, margin)
    at = floor.at(0.0)

    def floor_clearance(q: np.ndarray) -> float:
        return float(backend.clearances(q[None, None], at)[0, 0].min(initial=np.inf))

    if floor_clearance(q_start) < family.start_clearance:
        return False
    return any(floor_clearance(q) >= family.goal_pose_clearance for q in poses)
