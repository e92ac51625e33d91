"""The ``random-obstacles`` family: small spheres on straight courses that turn at the
workspace's walls -- the benchmark of online planning (after RPMPLv2's random obstacles).

Sizes scale with the arm's reach ``R = Robot.arm_length`` (m).  A scenario of N obstacles:

* the **workspace** (:class:`Workspace`) is the sphere of radius ``R + r`` round the
  shoulder (the second joint at q = 0, on the base's vertical axis), less a **keep-out**
  vertical cylinder of radius ``k`` round that axis and, with the floor on, less what lies
  below ``z = floor + r``.  An obstacle's centre stays in it, so no obstacle runs through
  the base column (which no motion of the arm can dodge) or the floor;
* each obstacle is a sphere of radius ``r`` (default ``RADIUS_PER_REACH * R``: RPMPLv2's
  1 cm cube next to its 0.7 m arm, as the sphere round the cube; a given one lies within
  :data:`RADIUS_RANGE`), starting at a point drawn uniformly in the workspace, moving in a
  straight line at a speed drawn uniformly in ``(0, max_speed]`` in a random direction
  (uniform on the unit sphere);
* where its course would leave the workspace it turns: a new random direction, the same
  speed, drawn again until it leads at least :data:`MIN_FLIGHT` into the workspace.  The
  point of the turn is computed in closed form (the line meets the sphere, the cylinder or
  the floor plane), so the keys lie on the boundary and the course never leaves it
  (:mod:`deplan.bench.courses`, which the ``interceptor`` family shares);
* the true course is written as keyframes (a key at t = 0, one at every turn, one at the
  ``horizon``, 35 s by default; the obstacle then holds still), which an online planner
  must not be shown: it observes the obstacles tick by tick.  ``[online] deadline`` (30 s)
  is when the run must have reached the goal;
* the start and goal configurations are drawn within the joint limits (shrunk by
  ``limit_margin``); the goal is the goal configuration's end effector, at least
  ``min_travel * R`` from the start's (the end-effector distance is the rule); both
  configurations keep ``clearance`` (default: the planner's safety margin) from the floor
  and from themselves, and from every obstacle at t = 0 -- the start for the first
  ``react_time`` seconds of the obstacles' courses, so that no obstacle hits the resting
  arm before a planner could react.  The clearance over that interval is exact (the course
  is straight between keys: :mod:`deplan.bench.resting_clearance`), so no obstacle,
  however fast or large, passes through the resting arm between two samples.  An obstacle
  failing this is drawn again (up to :data:`COURSE_DRAWS` times, then a new start and
  goal; after ``tries`` of those or :data:`COURSE_BUDGET` courses in all, a one-line
  DeplanError names the radius, speed and count: generation never loops without end).

Planner options: ``max_steps`` at least ``deadline / dt`` (300 at dt = 0.1 s).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from deplan.backends import make_backend
from deplan.bench.courses import MIN_FLIGHT as MIN_FLIGHT  # re-exported, as below
from deplan.bench.courses import TOLERANCE as TOLERANCE
from deplan.bench.courses import Workspace, course
from deplan.bench.courses import unit_vector as unit_vector
from deplan.bench.resting_clearance import arm_at_rest, course_clearance
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import Scenario
from deplan.config.world_reader import default_world
from deplan.errors import DeplanError
from deplan.robot import Robot
from deplan.world.motion import MAX_SPEED, Keyframes
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

NAME = "random-obstacles"
#: Obstacle counts of a suite when none are given.
DEFAULT_COUNTS = (1, 2, 5, 10, 20, 50)
DEFAULT_MAX_SPEED = 0.5  # m/s
#: RPMPLv2's random obstacle, a cube of 1 cm edge, as the sphere round it (m), and the
#: reach of its xArm6 (m): the default radius keeps that ratio.
RPMPL_RADIUS = math.sqrt(3.0) / 2.0 * 0.01
RPMPL_REACH = 0.7
RADIUS_PER_REACH = RPMPL_RADIUS / RPMPL_REACH
#: The radii (m) an obstacle may be given (``radius``, ``--radius``): a millimetre to 0.5 m.
RADIUS_RANGE = (0.001, 0.5)
#: Draws of each obstacle's course before a start and goal are given up (``_obstacles``).
COURSE_DRAWS = 200
#: Obstacle courses drawn for one scenario, over all its starts and goals, before it is
#: given up (a count the families' benchmark scenarios stay far below).
COURSE_BUDGET = 10_000
#: A course drawn from the random generator: ``draw(rng) -> Keyframes``.
CourseDraw = Callable[[np.random.Generator], Keyframes]


def shoulder_and_base(robot: Robot) -> tuple[np.ndarray, float]:
    """The shoulder (the second joint at the neutral configuration, moved onto the first
    joint's vertical axis; m) and the base's radius round that axis (m): the farthest any
    capsule of the base or of the first link reaches from it."""
    model, data = robot.model, robot.model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    axis = data.oMi[min(1, model.njoints - 1)].translation[:2]
    shoulder = np.array([axis[0], axis[1], data.oMi[min(2, model.njoints - 1)].translation[2]])
    reach = [
        np.linalg.norm(data.oMi[c.joint_id].act(end)[:2] - axis) + c.radius
        for c in robot.capsules
        if c.joint_id <= 1
        for end in (c.a_joint, c.b_joint)
    ]
    return shoulder, float(max(reach, default=0.0))


def checked_number(
    family: str, name: str, value: float, low: float, strict: bool, unit: str
) -> None:
    """DeplanError naming ``family``'s field ``name`` unless ``value`` is finite and above
    ``low`` (``strict``) or at least ``low``."""
    if not (value > low if strict else value >= low) or not math.isfinite(value):
        raise DeplanError(
            f"{family}: {name} = {value!r}: expected a finite number {'>' if strict else '>='} "
            f"{low:g} ({unit})"
        )


def checked_radius(radius: float | None, where: str = "") -> None:
    """DeplanError (its message starting with ``where``) unless ``radius`` is None or a
    number within :data:`RADIUS_RANGE` (m)."""
    low, high = RADIUS_RANGE
    if radius is not None and not (
        isinstance(radius, (int, float)) and not isinstance(radius, bool) and low <= radius <= high
    ):
        raise DeplanError(
            f"{where}radius = {radius!r}: expected a number >= {low:g} and <= {high:g} (m)"
        )


@dataclass(frozen=True)
class RandomObstaclesFamily:
    """The random-obstacles family (module notes; SI).  ``obstacles`` is the N of the
    scenarios drawn; ``counts`` the Ns of a suite.  ``radius`` (m, within
    :data:`RADIUS_RANGE`), ``keepout`` (m) and ``clearance`` (m) left None are derived from
    the arm: ``RADIUS_PER_REACH * R``, the base's radius + ``radius`` + the safety margin,
    and the safety margin."""

    name: str = NAME
    obstacles: int = 10
    counts: tuple[int, ...] = DEFAULT_COUNTS
    max_speed: float = DEFAULT_MAX_SPEED
    radius: float | None = None
    keepout: float | None = None
    deadline: float = 30.0
    horizon: float = 35.0
    min_travel: float = 0.3
    limit_margin: float = 0.1
    clearance: float | None = None
    react_time: float = 0.5

    def __post_init__(self) -> None:
        family = self.name
        for name, value in (("obstacles", self.obstacles), *(("counts", n) for n in self.counts)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise DeplanError(f"{family}: {name} = {value!r}: expected an integer >= 1")
        if not self.counts:
            raise DeplanError(f"{family}: counts = (): expected at least one obstacle count")
        checked_number(family, "max_speed", self.max_speed, 0.0, True, "m/s")
        if self.max_speed > MAX_SPEED:
            raise DeplanError(f"{family}: max_speed = {self.max_speed!r}: expected <= 100 (m/s)")
        checked_radius(self.radius, f"{family}: ")
        if self.keepout is not None:
            checked_number(family, "keepout", self.keepout, 0.0, True, "m")
        checked_number(family, "deadline", self.deadline, 0.0, True, "s")
        checked_number(
            family, "horizon", self.horizon, self.deadline, False, "s, at least the deadline"
        )
        checked_number(family, "min_travel", self.min_travel, 0.0, False, "fraction of the reach")
        if not 0.0 <= self.limit_margin < 1.0:
            raise DeplanError(f"{family}: limit_margin = {self.limit_margin!r}: expected in [0, 1)")
        if self.clearance is not None:
            checked_number(family, "clearance", self.clearance, 0.0, False, "m")
        checked_number(family, "react_time", self.react_time, 0.0, False, "s")

    def label(self) -> str:
        """The family of a scenario as the bench reports group it: ``random-obstacles-n10``."""
        return f"{self.name}-n{self.obstacles}"

    def sphere_radius(self, robot: Robot) -> float:
        """The obstacles' radius (m) for ``robot``."""
        return self.radius if self.radius is not None else RADIUS_PER_REACH * robot.arm_length

    def workspace(self, robot: Robot, options: PlannerOptions) -> Workspace:
        """The obstacles' workspace round ``robot`` (module notes)."""
        r = self.sphere_radius(robot)
        shoulder, base = shoulder_and_base(robot)
        keepout = self.keepout
        if keepout is None:
            keepout = base + r + options.cost.safety_margin
        world = default_world(robot)
        floor = world.floor_height + r if world.floor else -math.inf
        return Workspace(shoulder, robot.arm_length + r, keepout, floor)

    def planner_options(self, options: PlannerOptions) -> PlannerOptions:
        """``options`` with ``max_steps`` raised to cover the deadline."""
        steps = math.ceil(self.deadline / options.dt - 1e-9)
        return dataclasses.replace(options, max_steps=max(options.max_steps, steps))

    def online_table(self) -> dict[str, float]:
        """The scenarios' ``[online]`` table: the deadline (s) and the obstacles' speed bound
        (m/s, what the loop's certificate may assume: the family's ``max_speed``)."""
        return {"deadline": self.deadline, "max_obstacle_speed": self.max_speed}

    def description(self, robot: Robot, options: PlannerOptions) -> str:
        """What a scenario's file says about its obstacles (its ``description``)."""
        space = self.workspace(robot, options)
        return (
            f"{self.obstacles} spheres of radius {self.sphere_radius(robot):.4g} m at speeds "
            f"up to {self.max_speed:g} m/s, each on a straight course that turns (a new random "
            f"direction, the same speed) where it would leave the sphere of radius "
            f"{space.radius:.4g} m round the shoulder {np.round(space.center, 4).tolist()} m "
            f"or enter the keep-out cylinder of radius {space.keepout:.4g} m round the base; "
            f"the keyframes are the true course, unknown to online planners (they observe the "
            f"obstacles tick by tick); held still after t = {self.horizon:g} s; success "
            f"deadline {self.deadline:g} s"
        )

    def draw(
        self, robot: Robot, rng: np.random.Generator, options: PlannerOptions, tries: int = 200
    ) -> Scenario:
        """One scenario of this family for ``robot`` (module notes)."""
        return self.draw_with_goal_configuration(robot, rng, options, tries)[0]

    def draw_with_goal_configuration(
        self, robot: Robot, rng: np.random.Generator, options: PlannerOptions, tries: int = 200
    ) -> tuple[Scenario, np.ndarray]:
        """One scenario (:meth:`draw`) and the goal configuration (rad) it was drawn from:
        its end effector is the goal, and it keeps the clearance from every obstacle at
        t = 0.  After ``tries`` start and goal pairs (each obstacle drawn up to
        :data:`COURSE_DRAWS` times for each) or :data:`COURSE_BUDGET` courses, a DeplanError
        says what could not be met."""
        options = self.planner_options(options)
        space = self.workspace(robot, options)
        clearance = options.cost.safety_margin if self.clearance is None else self.clearance
        world = default_world(robot)
        fixed = ObstacleSet.of([])  # the floor, when it is on (and self-collision)
        if world.floor:
            fixed = fixed.with_floor(world.floor_height)
        arm = make_backend("pinocchio", robot, fixed, options.cost.safety_margin)
        ball = make_backend("pinocchio", robot, np.array([self.sphere_radius(robot)]))
        at, pairs, clear_pairs, drawn = fixed.at(0.0), 0, 0, 0
        for _ in range(tries):
            pairs += 1
            pair = self._start_and_goal(robot, rng)
            if arm.min_clearance(pair[None], at).min() < clearance:
                continue
            clear_pairs += 1
            draw_course = self.course_draw(ball, pair, space, clearance)
            left = COURSE_BUDGET - drawn
            obstacles, used = self._obstacles(ball, pair, draw_course, rng, clearance, left)
            drawn += used
            if obstacles is None and drawn >= COURSE_BUDGET:
                break
            if obstacles is None:
                continue
            scenario = Scenario(
                robot=robot,
                start=pair[0],
                goal=arm.ee_position(pair[1:])[0],
                obstacles=tuple(obstacles),
                options=options,
                name=self.label(),
                world=world,
                online=self.online_table(),
            )
            return scenario, pair[1].copy()
        raise DeplanError(self._refusal(robot, (pairs, clear_pairs, drawn), clearance))

    def _refusal(self, robot: Robot, counts: tuple[int, int, int], clearance: float) -> str:
        """Why no scenario was drawn, in one line naming the settings to change; ``counts``
        are the start and goal pairs drawn, those clear of the floor and of themselves, and
        the obstacle courses drawn."""
        pairs, clear_pairs, drawn = counts
        head = f"{self.label()}: no scenario for '{robot.name}' in {pairs} start and goal draws"
        if not clear_pairs:
            return (
                f"{head}: none kept clearance = {clearance:g} m from the floor and from "
                f"itself; expected a smaller clearance"
            )
        return (
            f"{head} ({clear_pairs} clear of the floor and itself; {drawn} obstacle courses "
            f"drawn for them): {self.obstacles} spheres of radius = "
            f"{self.sphere_radius(robot):.4g} m at up to max_speed = {self.max_speed:g} m/s "
            f"did not all keep {clearance:g} m from the resting start for react_time = "
            f"{self.react_time:g} s and from the goal at t = 0; expected a smaller radius, "
            f"max_speed or obstacle count"
        )

    def _start_and_goal(self, robot: Robot, rng: np.random.Generator) -> np.ndarray:
        """``[q_start, q_goal]`` within the shrunk limits, their end effectors at least
        ``min_travel * R`` apart."""
        inset = self.limit_margin * (robot.upper - robot.lower) / 2
        fk = make_backend("pinocchio", robot, np.zeros(0))
        for _ in range(10_000):
            pair = rng.uniform(robot.lower + inset, robot.upper - inset, (2, robot.nq))
            ends = fk.ee_position(pair)
            if np.linalg.norm(ends[1] - ends[0]) >= self.min_travel * robot.arm_length:
                return pair
        raise RuntimeError(f"no start and goal {self.min_travel} R apart in 10000 draws")

    def course_draw(self, ball, pair: np.ndarray, space: Workspace, clearance: float) -> CourseDraw:
        """How one obstacle's course is drawn for the start and goal ``pair`` (rad): a start
        uniform in ``space``, a speed uniform in ``(0, max_speed]``, then :func:`course`.
        (``clearance``, m, what the start keeps during ``react_time``, is for families
        that can tell a course fails before it is whole.)"""

        def draw(rng: np.random.Generator) -> Keyframes:
            start = space.sample(rng)
            speed = self.max_speed * (1.0 - rng.uniform())  # in (0, max_speed]
            return course(space, start, speed, self.horizon, rng)

        return draw

    def _obstacles(
        self,
        ball,
        pair: np.ndarray,
        draw_course: CourseDraw,
        rng: np.random.Generator,
        clearance: float,
        budget: int = COURSE_BUDGET,
    ) -> tuple[list[Obstacle] | None, int]:
        """``obstacles`` spheres, each drawn (``draw_course``) until it keeps ``clearance``
        (m) from the goal configuration at t = 0 and from the start during
        ``[0, react_time]``, exactly (:mod:`deplan.bench.resting_clearance`), and the number
        of courses drawn; None when one does not after :data:`COURSE_DRAWS` draws or when
        ``budget`` courses are drawn."""
        radius = self.sphere_radius(ball.robot)
        start, goal = arm_at_rest(ball, pair[0]), arm_at_rest(ball, pair[1])
        out, drawn = [], 0
        for _ in range(self.obstacles):
            for _ in range(min(COURSE_DRAWS, budget - drawn)):
                keys = draw_course(rng)
                drawn += 1
                if (
                    course_clearance(start, keys, radius, 0.0, self.react_time) >= clearance
                    and course_clearance(goal, keys, radius, 0.0, 0.0) >= clearance
                ):
                    out.append(Obstacle(radius=radius, keyframes=keys))
                    break
            else:
                return None, drawn
        return out, drawn
