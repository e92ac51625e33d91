"""The ``interceptor`` family: spheres that steer toward the arm at the speed bound.

The adversary of an online safety guarantee stated for obstacles "at up to ``v`` m/s":
every obstacle flies at exactly ``v = max_speed`` (m/s) all the time, and keeps re-aiming at
the arm.  Everything else is the ``random-obstacles`` family's
(:mod:`deplan.bench.random_obstacles`): the workspace round the shoulder with its keep-out
cylinder and floor, the radius ``r`` (``--radius``), the start and goal configurations, the
``[online]`` deadline, the horizon, and the rule that the start keeps ``clearance`` from
every obstacle for the first ``react_time`` seconds and the goal at t = 0 (checked exactly,
an obstacle failing it drawn again).  An obstacle:

* **starts** at a point drawn uniformly in the workspace at least ``approach * R`` (signed
  sphere-capsule clearance; ``R = Robot.arm_length``, ``approach`` 0.3) from every capsule
  of the arm at the start configuration, and picks its **aim**: one capsule of the arm
  beyond the first joint (every capsule where there is none), uniformly, and a point
  ``a + u (b - a)`` of its axis, ``u`` uniform in [0, 1] -- moved, at each re-aim, to the
  nearest of 21 points ``u_k = k / 20`` of the axis that lie in the workspace (a centre
  can reach them; none: the point itself);
* **re-aims** at ``t_i = i * retarget`` (s; 0.4 s): it heads straight for its aim point on
  the arm at the configuration ``q(t_i)`` of the straight joint motion from start to goal,

      q(t) = q_s + min(t / T, 1) (q_g - q_s),   T = stretch * T_sync,

  ``T_sync`` the synchronised trapezoidal move within the joints' velocity and acceleration
  limits (:func:`deplan.motion.profile.trapezoid_time`) and ``stretch`` 2: linear in time,
  then held at the goal.  Between re-aims it keeps its direction, through the arm's route
  and past the aim point;
* **turns at the walls** as a random-obstacles course does (:func:`deplan.bench.courses.fly`:
  a new random direction leading at least 1 cm inside, in closed form on the wall), and
  re-aims at the next ``t_i``.  An aim that would lead out of the workspace at once (the
  arm's point inside the keep-out or below the floor limit) keeps the previous direction,
  or, when that leads out too, takes a random one.  A wall met less than
  :data:`~deplan.bench.courses.MIN_RUN` before a re-aim is where it re-aims.

Every segment of the keyframes is flown at ``max_speed`` (to rounding) up to the horizon,
when the obstacle holds still.  The planner is not told the aim: it observes the spheres
tick by tick, as in random-obstacles.  ``[online]`` states the bound,
``max_obstacle_speed = max_speed``: the assumption of the loop's safety certificate.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan.bench.courses import MIN_FLIGHT, MIN_RUN, Workspace, fly, heading, held_until
from deplan.bench.random_obstacles import CourseDraw, RandomObstaclesFamily, checked_number
from deplan.bench.resting_clearance import arm_at_rest, course_clearance, point_clearance
from deplan.config.planner_options import PlannerOptions
from deplan.errors import DeplanError
from deplan.motion.profile import trapezoid_time
from deplan.robot import Robot
from deplan.world.motion import Keyframes

NAME = "interceptor"
#: Obstacle counts of a suite when none are given.
DEFAULT_COUNTS = (1, 2, 5, 10)
#: Start points drawn per course before the approach distance is given up.
START_DRAWS = 10_000
#: The points of a capsule's axis an aim may move to (fractions of it from its end ``a``).
AIM_STEPS = np.linspace(0.0, 1.0, 21)


def straight_configuration(robot: Robot, pair: np.ndarray, stretch: float):
    """``q(t)`` (rad) of the straight joint motion from ``pair[0]`` to ``pair[1]`` lasting
    ``stretch`` times the synchronised trapezoidal move (module notes); held at the goal."""
    q0, q1 = np.asarray(pair[0], dtype=float), np.asarray(pair[1], dtype=float)
    T = stretch * trapezoid_time(q0, q1, robot.velocity_limit, robot.acceleration_limit)

    def at(t: float) -> np.ndarray:
        return q1.copy() if t >= T else q0 + (t / T) * (q1 - q0)

    return at


def aimable_capsules(robot: Robot) -> np.ndarray:
    """Indices of the capsules an interceptor aims at: those moved by a joint after the
    first (Pinocchio joint id >= 2), or every capsule where there is none."""
    moving = [c for c, capsule in enumerate(robot.capsules) if capsule.joint_id >= 2]
    return np.array(moving or range(len(robot.capsules)), dtype=np.int64)


class ArmTrack:
    """The arm's capsule axes (world, m) along the straight motion ``q(t)``, computed once
    per time asked (the re-aim times repeat from course to course), and the aim points on
    them that an obstacle's centre can reach in ``space``."""

    def __init__(
        self, backend, configuration: Callable[[float], np.ndarray], space: Workspace
    ) -> None:
        self._backend, self._q, self._space = backend, configuration, space
        self._ends: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    def point(self, t: float, capsule: int, u: float) -> np.ndarray:
        """The aim at time ``t`` (s): of the points ``a + u_k (b - a)``, ``u_k = k / 20``, of
        ``capsule``'s axis that lie in the workspace, the one whose ``u_k`` is nearest ``u``;
        ``a + u (b - a)`` itself where none does (the obstacle then meets a wall)."""
        if t not in self._ends:
            A, B = self._backend.segments(self._q(t)[None, None])
            self._ends[t] = (A[0, 0], B[0, 0])
        a, b = self._ends[t][0][capsule], self._ends[t][1][capsule]
        inside = AIM_STEPS[self._space.contains(a + AIM_STEPS[:, None] * (b - a))]
        if len(inside):
            u = float(inside[np.argmin(np.abs(inside - u))])
        return a + u * (b - a)


def aimed(
    space: Workspace,
    point: np.ndarray,
    target: np.ndarray,
    previous: np.ndarray | None,
    rng: np.random.Generator,
) -> np.ndarray:
    """The unit direction from ``point`` to ``target`` (m) where it leads at least
    :data:`MIN_FLIGHT` into ``space``; else ``previous`` where that does; else a random
    direction that does (:func:`~deplan.bench.courses.heading`)."""
    offset = np.asarray(target, dtype=float) - point
    length = float(np.linalg.norm(offset))
    for direction in (offset / length if length > MIN_RUN else None, previous):
        if direction is not None and space.free_flight(point, direction) >= MIN_FLIGHT:
            return direction
    return heading(space, point, rng)


class Chase:
    """One interceptor's course as it is flown, leg by leg (module notes): keys at t = 0,
    at every re-aim and at every turn."""

    def __init__(
        self,
        space: Workspace,
        start: np.ndarray,
        speed: float,
        retarget: float,
        horizon: float,
        aim: Callable[[float], np.ndarray],
    ) -> None:
        self.space, self.speed, self.retarget, self.horizon = space, speed, retarget, horizon
        self.aim = aim
        self.keys: tuple[list[float], list[np.ndarray]] = ([0.0], [np.asarray(start, float)])
        self.direction: np.ndarray | None = None
        self.legs = 0

    def fly_past(self, until: float, rng: np.random.Generator) -> None:
        """Fly whole legs until the course reaches ``until`` (s, at most the horizon)."""
        times, centers = self.keys
        while times[-1] < until:
            t = times[-1]
            self.direction = aimed(self.space, centers[-1], self.aim(t), self.direction, rng)
            self.legs += 1
            end = min(self.legs * self.retarget, self.horizon)
            self.direction = fly(self.space, self.keys, self.direction, self.speed, end, rng)
            if end >= self.horizon and times[-1] < end:  # a wall just before the horizon
                break

    def keyframes(self) -> Keyframes:
        """The course flown so far, held still from its last key to the horizon."""
        times, centers = self.keys
        return held_until((list(times), list(centers)), self.horizon)


@dataclass(frozen=True)
class InterceptorFamily(RandomObstaclesFamily):
    """The interceptor family (module notes; SI): random-obstacles' fields, plus
    ``retarget`` (s between re-aims), ``approach`` (least start clearance from the arm, a
    fraction of ``R``) and ``stretch`` (the straight motion's duration over the
    synchronised move's).  ``max_speed`` (m/s) is every obstacle's speed."""

    name: str = NAME
    counts: tuple[int, ...] = DEFAULT_COUNTS
    retarget: float = 0.4
    approach: float = 0.3
    stretch: float = 2.0

    def __post_init__(self) -> None:
        super().__post_init__()
        checked_number(self.name, "retarget", self.retarget, 0.0, True, "s")
        if self.retarget < 1e-3:
            raise DeplanError(f"{self.name}: retarget = {self.retarget!r}: expected >= 0.001 (s)")
        checked_number(self.name, "approach", self.approach, 0.0, False, "fraction of the reach")
        checked_number(self.name, "stretch", self.stretch, 0.0, True, "times the fastest move")

    def description(self, robot: Robot, options: PlannerOptions) -> str:
        """What a scenario's file says about its obstacles (its ``description``)."""
        space = self.workspace(robot, options)
        return (
            f"{self.obstacles} spheres of radius {self.sphere_radius(robot):.4g} m, each "
            f"flying at exactly {self.max_speed:g} m/s and re-aimed every {self.retarget:g} s "
            f"at a point of the arm on the straight joint motion from start to goal "
            f"({self.stretch:g} times the synchronised move), starting at least "
            f"{self.approach:g} R from the arm; they turn (a new random direction) where they "
            f"would leave the sphere of radius {space.radius:.4g} m round the shoulder "
            f"{np.round(space.center, 4).tolist()} m or enter the keep-out cylinder of radius "
            f"{space.keepout:.4g} m round the base; the keyframes are the true course, unknown "
            f"to online planners (they observe the obstacles tick by tick); held still after "
            f"t = {self.horizon:g} s; success deadline {self.deadline:g} s"
        )

    def course_draw(self, ball, pair: np.ndarray, space: Workspace, clearance: float) -> CourseDraw:
        """How one interceptor is drawn for the start and goal ``pair`` (rad; module notes).
        A course whose first ``react_time`` seconds already come within ``clearance`` (m) of
        the resting start is returned unfinished (held from there), and is refused."""
        robot = ball.robot
        radius, least = self.sphere_radius(robot), self.approach * robot.arm_length
        resting = arm_at_rest(ball, pair[0])
        track = ArmTrack(ball, straight_configuration(robot, pair, self.stretch), space)
        targets = aimable_capsules(robot)

        def draw(rng: np.random.Generator) -> Keyframes:
            start = self._start_point(space, resting, radius, least, rng)
            capsule, u = int(targets[rng.integers(len(targets))]), float(rng.uniform())
            chase = Chase(
                space,
                start,
                self.max_speed,
                self.retarget,
                self.horizon,
                lambda t: track.point(t, capsule, u),
            )
            chase.fly_past(self.react_time, rng)
            early = chase.keyframes()
            if course_clearance(resting, early, radius, 0.0, self.react_time) < clearance:
                return early
            chase.fly_past(self.horizon, rng)
            return chase.keyframes()

        return draw

    def _start_point(
        self, space: Workspace, resting, radius: float, least: float, rng: np.random.Generator
    ) -> np.ndarray:
        """A point uniform in ``space`` whose sphere keeps ``least`` (m) from the resting
        start; a DeplanError after :data:`START_DRAWS` draws."""
        for _ in range(START_DRAWS):
            point = space.sample(rng)
            if point_clearance(resting, point, radius) >= least:
                return point
        raise DeplanError(
            f"{self.name}: approach = {self.approach:g} (x R = {least:.4g} m): no point of the "
            f"workspace that far from the start configuration in {START_DRAWS} draws; "
            f"expected a smaller approach or radius"
        )
