"""Energy in joules along the clamped-spline time law."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from deplan.backends.analytic import AnalyticBackend
from deplan.motion.energy import ClampedSpline, mechanical_energy


def test_spline_interpolates_with_zero_end_velocity():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    q = np.array([[0.0, 1.0], [0.1, 0.8], [0.3, 0.7], [0.2, 0.9]])
    spline = ClampedSpline(t, q)
    pos, vel, acc = spline(t)
    np.testing.assert_allclose(pos, q, atol=1e-14)
    np.testing.assert_allclose(vel[[0, -1]], 0.0, atol=1e-12)
    # C1 and C2 at the knots: evaluate just left and right of t = 0.1
    left, right = spline(np.array([0.1 - 1e-9])), spline(np.array([0.1 + 1e-9]))
    np.testing.assert_allclose(left[1], right[1], atol=1e-6)
    np.testing.assert_allclose(left[2], right[2], atol=1e-5)


def test_two_waypoints_give_the_rest_to_rest_cubic():
    T, d = 0.5, 0.3
    pos, vel, acc = ClampedSpline(np.array([0.0, T]), np.array([[0.0], [d]]))(np.array([T / 2]))
    assert pos[0, 0] == pytest.approx(d / 2)
    assert vel[0, 0] == pytest.approx(1.5 * d / T)  # peak speed of 3 s^2 - 2 s^3
    assert acc[0, 0] == pytest.approx(0.0, abs=1e-12)


def test_spinning_the_base_costs_twice_half_i_vmax_squared(arm):
    """Rest to rest about the vertical axis: no gravity work, E = 2 * 1/2 I v_max^2 exactly
    (the integral of |I qdd qd| over the speeding-up half and the slowing-down half)."""
    model = arm.model.copy()
    model.gravity.linear = np.zeros(3)
    T, d = 0.8, 0.6
    q0 = np.array([0.0, 0.7, 0.4])
    q = np.array([q0, q0 + [d, 0.0, 0.0]])
    report = mechanical_energy(model, np.array([0.0, T]), q, samples_per_step=4000)
    inertia = AnalyticBackend(arm, np.zeros(0)).arm.mass_matrix(q0[None])[0, 0, 0]
    v_max = 1.5 * d / T
    assert report.energy == pytest.approx(2 * 0.5 * inertia * v_max**2, rel=1e-5)
    assert report.peak_speed[0] == pytest.approx(v_max, rel=1e-6)


def test_lifting_needs_at_least_m_g_h(arm):
    """Raising the horizontal arm to vertical gains sum m g dz of potential energy."""
    q0, q1 = np.array([0.0, math.pi / 2, 0.0]), np.array([0.0, 0.0, 0.0])
    report = mechanical_energy(arm.model, np.array([0.0, 1.0]), np.array([q0, q1]))
    data = arm.model.createData()
    gained = pin.computePotentialEnergy(arm.model, data, q1) - pin.computePotentialEnergy(
        arm.model, data, q0
    )
    lc2, lc3, L2 = 0.4318 / 2, 0.4331 / 2, 0.4318
    assert gained == pytest.approx(9.81 * (17.4 * lc2 + 4.8 * (L2 + lc3)), rel=1e-9)
    assert report.energy >= gained
    assert report.energy < 3 * gained  # and not wildly more for a slow lift


def test_a_still_arm_costs_only_holding(arm):
    """Holding still needs torque (gravity) but no work: E = 0."""
    q = np.array([[0.0, 1.0, 0.5]] * 3)
    report = mechanical_energy(arm.model, np.array([0.0, 0.1, 0.2]), q)
    assert report.energy == pytest.approx(0.0, abs=1e-12)
    assert report.peak_torque[1] > 10.0
