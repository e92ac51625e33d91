"""Collision checking of one motion step: a shared time grid, skipped where it is safe.

A candidate moves straight in joint space from ``q_prev`` (at ``t_prev``) to
``q`` (at ``t_prev + dt``), ``q(tau) = q_prev + tau (q - q_prev)``, while each
obstacle moves on its line.  The signed clearance ``c(tau)`` between any arm
capsule and any obstacle, or any two arm capsules, is Lipschitz in tau with

    L = sum_j |q_j - q_prev_j| rho_j + v_max dt

(``rho`` = ``Robot.motion_radius``; the relative motion of two arm points is
bounded by the same sum).  Between two samples ``tau_a < tau_b`` the clearance
is at least ``(c_a + c_b - L (tau_b - tau_a)) / 2``.  So with a safety margin
``m``, if both samples are ``>= m`` and ``L (tau_b - tau_a) <= max(c_a, m)``,
the clearance stays ``>= m / 2`` in between: a sample far from everything
lets the next one be far along.

Samples lie on a grid ``tau = k / G`` shared by all candidates (so obstacles
are placed once per grid time), with ``G = ceil(L_max / m)`` for the largest
motion the step's box allows; from a sample each candidate jumps to the last
grid point within ``max(c, m) / L`` (at least the next one), and the last
sample is always the waypoint (``k = G``).  Below the margin the jumps are one
grid step, which finds the deepest violation to within ``m / 2``.  Uniform
sub-steps would evaluate every grid point; a candidate far from everything
here needs a few.

Pairs that cannot come within the margin during the step are not checked at
all (:func:`prefilter`): their lower bound stands in for them.

Both backends implement these rules, so they sample the same times.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from deplan.robot import Robot


def grid_size(robot: Robot, dt: float, obstacle_speed: float, margin: float) -> int:
    """``G``: grid intervals per step so that one interval moves nothing more than ``margin``.

    The largest motion of a step is every joint at its velocity limit, ``L_max =
    sum_j w_max_j dt rho_j + v_max dt``.
    """
    travel = float(np.dot(robot.velocity_limit * dt, robot.motion_radius())) + obstacle_speed * dt
    return max(1, math.ceil(travel / margin))


@numba.njit(cache=True)
def next_sample(k: int, grid: int, clearance: float, margin: float, lipschitz: float) -> int:
    """The grid index of the next sample after one at index ``k`` with ``clearance`` (m)."""
    if k >= grid:
        return grid + 1  # done
    if lipschitz <= 0.0:
        return grid  # nothing moves: the waypoint alone decides
    reach = max(clearance, margin) / lipschitz  # in tau
    if reach >= 1.0:
        return grid
    jump = int(math.floor((k / grid + reach) * grid + 1e-9))
    return min(grid, max(k + 1, jump))


def next_samples(
    k: int, grid: int, clearance: np.ndarray, margin: float, lipschitz: np.ndarray
) -> np.ndarray:
    """:func:`next_sample` for arrays of candidates (the same arithmetic, vectorised)."""
    if k >= grid:
        return np.full(len(clearance), grid + 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = np.maximum(clearance, margin) / lipschitz
        jump = np.floor((k / grid + np.minimum(reach, 2.0)) * grid + 1e-9)
    jump = np.minimum(grid, np.maximum(k + 1, jump)).astype(np.int64)
    jump[(reach >= 1.0) | (lipschitz <= 0.0)] = grid
    return jump


def prefilter(pair_clearance: np.ndarray, margin: float, grid: int) -> tuple[np.ndarray, float]:
    """Which pairs a step must check, and a floor for the others.

    Over one step no pair's clearance changes by more than ``L_max <= grid *
    margin`` (:func:`grid_size`), so a pair with clearance ``c0`` at the step's
    start stays above ``c0 - grid * margin``; when that is at least the margin
    the pair can neither cause nor deepen a penalty and is skipped.  Returns
    ``(active, floor)``: a mask over the pairs, and the smallest such lower
    bound of the skipped ones (``+inf`` if none), which stands in for them.
    """
    bound = pair_clearance - grid * margin
    active = bound < margin
    floor = float(bound[~active].min()) if (~active).any() else np.inf
    return active, floor
