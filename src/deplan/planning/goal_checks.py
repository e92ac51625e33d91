"""Goals that cannot be reached, caught before planning (:meth:`planning.run.Run.precheck`).

The planning horizon is ``[0, H]``: ``H = [planner] duration`` when given, else
``max_duration``, else ``max_steps * dt`` (s).  Obstacles are numbered from 1 as in every
other message (``ObstacleSet.labels``); the floor has its own check (below the floor).

**A position goal** ``x_g`` (m) is compared with each obstacle's solid by the signed
distance ``d_j(t)`` of the point ``x_g`` to obstacle ``j`` at time ``t`` (a zero-radius
capsule of :func:`deplan.kernel.shape_distance.clearances`, exact for every shape).  The
times are sampled ``delta`` apart with ``delta * v_j <= SAMPLE_STEP`` (m, ``v_j`` the
obstacle's speed bound); as ``d_j`` changes by at most ``v_j |dt|`` (m) when the obstacle
moves, ``d_j(t_k) + v_j delta / 2 < 0`` at every sample proves it covered throughout:

* covered for the whole horizon -- the end effector cannot be there: ``goal_unreachable``
  (the CLI exits 2), naming the obstacle and its shape;
* covered for a while -- planned, with a warning saying when (the first and last samples
  inside, s: "from t = 0.00 s to 0.19 s, clear after");
* within ``[planner.cost] safety_margin`` of an obstacle for the whole horizon (but not
  inside it) -- planned, with a warning: the end effector's own capsule and the margin
  make it likely unreachable, but not certainly (the tool's radius may be small).

**A joint goal** ``q_g`` is refused when its configuration, at every sampled time of the
horizon, overlaps an obstacle or the floor (signed clearance below 0 by the backend), or
overlaps itself (a self-collision pair below 0, whatever the time): ``goal_unreachable``,
naming the obstacle, the floor or the two capsules.  Overlapping for a while only is
planned, with a warning saying when it clears.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from deplan.backends import Backend
from deplan.config.scenario import Scenario
from deplan.kernel.points_distance import PointClouds
from deplan.kernel.shape_distance import clearances as point_clearances

log = logging.getLogger(__name__)

#: the farthest (m) an obstacle moves between two sampled times of the horizon
SAMPLE_STEP = 0.005
#: at most this many sampled times (the step grows beyond it)
MAX_SAMPLES = 4000


def horizon(scenario: Scenario) -> float:
    """The planning horizon ``H`` (s, module docstring)."""
    opts = scenario.options
    if opts.duration is not None:
        return float(opts.duration)
    if opts.max_duration is not None:
        return float(opts.max_duration)
    return float(opts.max_steps * opts.dt)


def sample_times(scenario: Scenario) -> tuple[np.ndarray, float]:
    """Times (s) covering ``[0, H]`` and their spacing ``delta`` (s; 0 for one sample when
    nothing moves)."""
    H, speed = horizon(scenario), scenario.world_obstacles.max_speed
    if speed == 0.0 or H == 0.0:
        return np.zeros(1), 0.0
    count = min(MAX_SAMPLES, max(2, math.ceil(H * speed / SAMPLE_STEP) + 1))
    times = np.linspace(0.0, H, count)
    return times, float(times[1] - times[0])


@dataclass(frozen=True)
class Covering:
    """What covers a goal: its name (``"obstacle 2 (box)"``, ``"the floor"``, ...), whether
    for the whole horizon, and the first and last sampled times it covers the goal (s)."""

    what: str
    always: bool
    first: float
    last: float

    def when(self, horizon: float) -> str:
        """When it covers the goal, in words: ``"from t = 1.20 s to 2.35 s, clear after"``."""
        until = "the end of the horizon" if self.last >= horizon else f"{self.last:.2f} s"
        after = "" if self.last >= horizon else ", clear after"
        return f"from t = {self.first:.2f} s to {until}{after}"


def _coverings(
    names: list[str], clear: np.ndarray, slack: np.ndarray, times: np.ndarray
) -> list[Covering]:
    """Per column j of ``clear (S, J)`` (signed clearances at ``times``, m) that is ever
    below 0: whether it is certainly below 0 throughout (``clear + slack < 0`` at every
    sample, ``slack (J,)`` the most it can rise between samples) and when it is below 0."""
    found = []
    for j in np.flatnonzero((clear < 0).any(axis=0)):
        inside = np.flatnonzero(clear[:, j] < 0)
        always = bool((clear[:, j] + slack[j] < 0).all())
        found.append(Covering(names[j], always, float(times[inside[0]]), float(times[inside[-1]])))
    return found


def _obstacle_names(scenario: Scenario) -> list[str]:
    world = scenario.world_obstacles
    return [
        "the floor" if f else f"{label} ({shape})"
        for f, label, shape in zip(world.is_floor, world.labels, world.shape_names)
    ]


def position_goal_problem(scenario: Scenario) -> str | None:
    """The reason a position goal cannot be reached (one line), or None; warns about a goal
    covered for a while or within the safety margin (module docstring)."""
    world = scenario.world_obstacles
    keep = ~world.is_floor  # the floor: Run.precheck's own "below the floor" check
    if not keep.any():
        return None
    goal = np.asarray(scenario.goal, dtype=float)
    times, delta = sample_times(scenario)
    centers = world.at(times)[:, keep]  # (S, J, 3)
    S, J = centers.shape[:2]
    # one zero-radius capsule at the goal against every (sample, obstacle): (1, S J)
    clear = point_clearances(
        goal[None],
        goal[None],
        np.zeros(1),
        np.tile(world.kinds[keep], S),
        centers.reshape(-1, 3),
        np.tile(world.rotations[keep], (S, 1, 1)),
        np.tile(world.dims[keep], (S, 1)),
        PointClouds.of(world).select(np.tile(np.flatnonzero(keep), S)),
    ).reshape(S, J)
    names = [n for n, k in zip(_obstacle_names(scenario), keep) if k]
    slack = world.speeds[keep] * delta / 2
    H, goal_text = horizon(scenario), np.round(goal, 4).tolist()
    for cover in _coverings(names, clear, slack, times):
        if cover.always:
            return (
                f"goal {goal_text} m lies inside {cover.what} for the whole planning horizon "
                f"(0 to {H:g} s): no configuration can put the end effector there"
            )
        log.warning(
            "goal %s m lies inside %s %s; planning goes on",
            goal_text,
            cover.what,
            cover.when(H),
        )
    margin = scenario.options.cost.safety_margin
    near = clear - margin
    for cover in _coverings(names, near, slack, times):
        if cover.always and not (clear < 0).any(axis=0)[names.index(cover.what)]:
            log.warning(
                "goal %s m lies within the safety margin (%g m) of %s for the whole planning "
                "horizon: the end effector likely cannot reach it with that clearance",
                goal_text,
                margin,
                cover.what,
            )
    return None


def joint_goal_problem(scenario: Scenario, backend: Backend, q_goal: np.ndarray) -> str | None:
    """The reason the joint goal ``q_goal`` (rad) cannot be reached (one line), or None;
    warns about one in collision for a while (module docstring)."""
    robot, q = scenario.robot, np.asarray(q_goal, dtype=float)
    what = f"the joint goal {np.round(q, 4).tolist()} rad"
    own = backend.self_clearances(q[None, None])[0, 0]
    if own.size and own.min() < 0:
        p = int(np.argmin(own))
        i, j = robot.self_pairs[p]
        names = robot.capsules[i].name, robot.capsules[j].name
        return (
            f"{what} is in collision with itself: capsules {names[0]} and {names[1]} overlap "
            f"by {-own[p]:.4f} m"
        )
    world = scenario.world_obstacles
    if not len(world):
        return None
    times, delta = sample_times(scenario)
    Q = np.broadcast_to(q, (len(times), 1, len(q)))
    clear = backend.clearances(np.ascontiguousarray(Q), world.at(times))[:, 0].min(axis=1)
    H = horizon(scenario)
    for cover in _coverings(_obstacle_names(scenario), clear, world.speeds * delta / 2, times):
        if cover.always:
            return (
                f"{what} is in collision with {cover.what} for the whole planning horizon "
                f"(0 to {H:g} s): the arm cannot rest there"
            )
        log.warning(
            "%s is in collision with %s %s; planning goes on", what, cover.what, cover.when(H)
        )
    return None
