"""The paper's cost for one waypoint, batched over a DE population.

For candidate q at step i (time ``t_i = t_{i-1} + dt``), with ``q_prev`` the
previous waypoint (the paper's ``F_final``, Sec. II-B):

    F(q) = w_P |P(q) - P(q_prev)| / E + w_K K(q, (q - q_prev)/dt) / E + w_D D(q) / L + A(q)

* ``P`` potential energy, ``K = 1/2 qdot^T M(q) qdot`` kinetic energy (J);
* ``D = ||x_ee(q) - x_goal||`` (m);
* ``A`` the obstacle term of the chosen model (below);
* ``E`` and ``L`` normalise: the paper states its weights (all 1) in
  "relative units".  In SI a 0.1 rad shoulder step of the PUMA-like arm
  changes P by ~4 J while the goal distance changes by ~0.05 m, so raw weights
  let energy drown the goal and the arm stalls.  With ``normalize = true``
  (the default) ``L`` is the arm length (``Robot.arm_length``, the paper's
  ``L2 + L3``) and ``E = m g L`` the potential energy of lifting the arm's
  moving mass by that length, which makes every term dimensionless and
  O(1) per arm length; ``normalize = false`` uses ``E = 1 J`` and ``L = 1 m``
  (the paper's formula literally, in SI).  Both scales can be set.

Obstacle models (``obstacle_model``):

``paper-basic``
    The paper's first model: ``A = sum_ij (n_f + d_ij)`` over segment i and
    obstacle j with ``d_ij < Th_ij``, where ``d_ij`` is the distance from the
    obstacle centre to the *line* through the segment (``|AB x AC| / |AB|``).
    Flaw: false alarms when the foot of the perpendicular lies beyond the
    segment (the paper's Fig. 3).
``paper``
    The paper's refined model, exactly as written: ``n_f + d_ij`` when
    ``d_ij < Th_ij`` and the foot lies on the segment (``L1 + L2 = L``),
    otherwise ``d_ij``.  Flaws: (1) the "otherwise d_ij" term grows with
    distance, so the cost *rewards* moving close to obstacles; (2) a sphere
    near a joint or beyond the tip whose foot falls outside every segment is
    never penalised, however deep it penetrates; (3) both paper models look
    only at the waypoint, so an obstacle can pass through the arm between two
    waypoints unseen.
``clearance`` (default)
    Sound: with ``c`` the smallest signed clearance over every capsule-sphere
    pair and every self-collision capsule pair (``Robot.self_pairs``), at
    every sub-step between ``q_prev`` (at ``t_{i-1}``) and ``q`` (at ``t_i``),
    joints moving linearly and obstacles at the matching times,
    ``A = n_f (1 + (m - c) / L)`` when ``c < m`` (the safety margin), else 0.
    The slope lets DE climb out of a violation.  Samples lie on a time grid
    fine enough that nothing moves more than ``m`` between grid points, and
    points certified safe by an earlier sample are skipped (:mod:`deplan.backends.sweep`),
    so all sampled clearances ``>= m`` prove ``>= m / 2`` over the whole step.
    ``grid`` is :func:`deplan.backends.sweep.grid_size` of the step.

Thresholds of the paper models: ``Th_ij = r_i + R_j + m`` (capsule radius,
obstacle radius, safety margin); the paper leaves them to the user.  The paper's
obstacles are spheres: its models see the spherical obstacles only, leave the floor out
(the paper's arm stands on it; the final check still holds every plan to it), and refuse
any other shape (:class:`~deplan.errors.UnsupportedShapeError`, use ``clearance``).  The
``clearance`` model handles every shape and the floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deplan import geometry
from deplan.backends.base import Backend
from deplan.backends.sweep import SweepStep
from deplan.config.method_options import OBSTACLE_MODELS, CostOptions  # noqa: F401
from deplan.errors import UnsupportedShapeError
from deplan.world import shapes
from deplan.world.obstacle_set import ObstacleSet


def violation_penalty(excess: np.ndarray, penalty: float, scale: float) -> np.ndarray:
    """The paper's penalty of a violated bound, ``n_f (1 + excess / scale)`` where
    ``excess > 0``, else 0 (dimensionless; ``excess`` and ``scale`` in the same unit: the
    clearance short of the margin over the length scale ``L``, m / m).  The slope lets DE
    climb out of a violation."""
    return np.where(excess > 0, penalty * (1.0 + excess / scale), 0.0)


def paper_step_cost(
    options: CostOptions,
    energy_scale: float,
    length_scale: float,
    potential_change: np.ndarray,
    kinetic: np.ndarray,
    distance: np.ndarray,
) -> np.ndarray:
    """The paper's step cost without its obstacle term (module docstring),
    ``w_P |dP| / E + w_K K / E + w_D D / L`` (dimensionless) for ``|dP|`` and ``K`` (J)
    and ``D`` (m): the offline greedy's (:class:`StepCost`) and the online greedy step's
    (:class:`deplan.online.greedy_step.GreedyCost`)."""
    cost = options.w_potential / energy_scale * potential_change
    cost += options.w_kinetic / energy_scale * kinetic
    cost += options.w_distance / length_scale * distance
    return cost


@dataclass(frozen=True, eq=False)
class StepTerms:
    """The cost's terms for each candidate, SI: ``potential_change`` and ``kinetic`` (J),
    ``distance`` (m), ``obstacle`` (the model's A, dimensionless), ``cost`` (F), and
    ``clearance`` (m): the sub-stepped minimum over obstacle and self-collision pairs for
    the clearance model, else NaN (the paper's models know no self-collision)."""

    potential_change: np.ndarray
    kinetic: np.ndarray
    distance: np.ndarray
    obstacle: np.ndarray
    cost: np.ndarray
    clearance: np.ndarray


class StepCost:
    """The batched cost ``F`` of candidates for waypoint i, one call per DE generation."""

    def __init__(
        self,
        backend: Backend,
        obstacles: ObstacleSet,
        goal: np.ndarray,
        q_prev: np.ndarray,
        t_prev: float,
        dt: float,
        options: CostOptions,
        grid: int,
        goal_term=None,
    ) -> None:
        """``goal_term(Q) -> (N,)``, when given, adds what a goal asks beyond its position
        (orientation or joint error, dimensionless) to the distance term, times ``w_D``."""
        self.goal_term = goal_term
        self.backend = backend
        self.options = options
        self.goal = np.asarray(goal, dtype=float)
        self.q_prev = np.asarray(q_prev, dtype=float)
        self.dt = dt
        self.energy_scale, self.length_scale = options.scales(backend.robot)
        self.p_prev = float(backend.potential_energy(self.q_prev[None])[0])
        self.obstacles = obstacles
        self.grid = grid
        self.t_prev = t_prev
        self.has_obstacles = len(obstacles) > 0
        self.has_self_pairs = len(backend.robot.self_pairs) > 0
        self.centers_end = obstacles.at(t_prev + dt)  # (1, J, 3), at t_i
        self.start_clearance = float(
            backend.min_clearance(self.q_prev[None, None], obstacles.at(t_prev))[0, 0]
        )
        margin = options.safety_margin
        self.sweep_step = SweepStep(
            self.q_prev, self.start_clearance, t_prev, dt, obstacles, margin, grid
        )
        if options.obstacle_model != "clearance":
            self.spheres = paper_spheres(obstacles, options.obstacle_model)
            radii = obstacles.dims[self.spheres, 0]
            self.threshold = backend.segment_radius[:, None] + radii[None, :] + margin  # (C, J')
            self.has_obstacles = len(self.spheres) > 0

    def terms(self, Q: np.ndarray) -> StepTerms:
        Q = np.asarray(Q, dtype=float)
        backend = self.backend
        velocity = (Q - self.q_prev) / self.dt
        potential_change = np.abs(backend.potential_energy(Q) - self.p_prev)
        kinetic = backend.kinetic_energy(Q, velocity)
        offset = backend.ee_position(Q) - self.goal
        distance = np.sqrt(np.einsum("ij,ij->i", offset, offset))
        obstacle, clearance = self._obstacle_term(Q)
        cost = paper_step_cost(
            self.options, self.energy_scale, self.length_scale, potential_change, kinetic, distance
        )
        if self.goal_term is not None:
            cost += self.options.w_distance * self.goal_term(Q)
        cost += obstacle
        return StepTerms(potential_change, kinetic, distance, obstacle, cost, clearance)

    def __call__(self, Q: np.ndarray) -> np.ndarray:
        return self.terms(Q).cost

    def _obstacle_term(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = Q.shape[0]
        opt, scale = self.options, self.length_scale
        if opt.obstacle_model == "clearance":
            if not (self.has_obstacles or self.has_self_pairs):
                return np.zeros(n), np.full(n, np.inf)
            clearance = self.backend.sweep_clearance(self.sweep_step, Q)
            term = violation_penalty(opt.safety_margin - clearance, opt.penalty, scale)
            return term, clearance
        if not self.has_obstacles:
            return np.zeros(n), np.full(n, np.nan)
        A, B = self.backend.segments(Q[None])
        centers = np.ascontiguousarray(self.centers_end[:, self.spheres])
        d, on_segment = geometry.perpendicular_distance(A, B, centers)
        d, on_segment = d[0], on_segment[0]  # (N, C, J)
        threat = d < self.threshold
        if opt.obstacle_model == "paper-basic":
            per_pair = np.where(threat, opt.penalty + d / scale, 0.0)
        else:  # "paper"
            per_pair = np.where(threat & on_segment, opt.penalty + d / scale, d / scale)
        return per_pair.sum(axis=(1, 2)), np.full(n, np.nan)


def paper_spheres(obstacles: ObstacleSet, model: str) -> np.ndarray:
    """The obstacles the paper's models see (indices): the spheres; the floor left out.
    Raises UnsupportedShapeError naming the first other shape."""
    other = (obstacles.kinds != shapes.SPHERE) & ~obstacles.is_floor
    if other.any():
        j = int(np.argmax(other))
        raise UnsupportedShapeError(
            f"[planner.cost] obstacle_model = {model!r}: the paper's models handle spherical "
            f"obstacles only, and {obstacles.labels[j]} is a {obstacles.shape_names[j]}; "
            f'expected obstacle_model = "clearance"'
        )
    return np.flatnonzero(obstacles.kinds == shapes.SPHERE)
