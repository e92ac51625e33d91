"""Compiled kernels of the analytic backend's kinematics and energies (paper, Sec. II-A).

The closed forms -- joint positions, the mass matrix, kinetic and potential energy --
are written out in :mod:`deplan.backends.analytic`; these ``numba`` kernels evaluate
them over batches.  ``p`` is the arm's parameters as one array (see
``PaperArm._params`` in :mod:`deplan.backends.analytic_arm`).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def joint_positions(Q, L1, L2, L3):
    """Base, shoulder, elbow and end-effector positions (m): ``(S, N, 3) -> (S, N, 4, 3)``."""
    S, N = Q.shape[0], Q.shape[1]
    P = np.zeros((S, N, 4, 3))
    for s in range(S):
        for n in range(N):
            t1, t2, t3 = Q[s, n, 0], Q[s, n, 1], Q[s, n, 2]
            s1, c1 = np.sin(t1), np.cos(t1)
            s2, c2 = np.sin(t2), np.cos(t2)
            s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
            P[s, n, 1, 2] = L1
            r2 = L2 * s2
            P[s, n, 2, 0] = s1 * r2
            P[s, n, 2, 1] = c1 * r2
            P[s, n, 2, 2] = L1 + L2 * c2
            r3 = r2 + L3 * s23
            P[s, n, 3, 0] = s1 * r3
            P[s, n, 3, 1] = c1 * r3
            P[s, n, 3, 2] = L1 + L2 * c2 + L3 * c23
    return P


@numba.njit(cache=True)
def mass_matrix_terms(Q, p, out):
    """Write the mass matrix ``M(q)`` (kg m^2) of each row of ``Q`` ``(N, 3)`` into ``out``."""
    L2 = p[1]
    m3, lc2, lc3 = p[4], p[6], p[7]
    m2 = p[3]
    izz1, ixx2, iyy2, izz2, ixx3, iyy3, izz3 = p[8], p[9], p[10], p[11], p[12], p[13], p[14]
    for n in range(Q.shape[0]):
        t2, t3 = Q[n, 1], Q[n, 2]
        s2, c2 = np.sin(t2), np.cos(t2)
        s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
        c3 = np.cos(t3)
        rc3 = L2 * s2 + lc3 * s23
        out[n, 0, 0] = (
            izz1
            + (m2 * lc2 * lc2 + iyy2) * s2 * s2
            + izz2 * c2 * c2
            + m3 * rc3 * rc3
            + iyy3 * s23 * s23
            + izz3 * c23 * c23
        )
        out[n, 1, 1] = m2 * lc2 * lc2 + ixx2 + m3 * (L2 * L2 + lc3 * lc3 + 2 * L2 * lc3 * c3) + ixx3
        m23 = m3 * (lc3 * lc3 + L2 * lc3 * c3) + ixx3
        out[n, 1, 2] = m23
        out[n, 2, 1] = m23
        out[n, 2, 2] = m3 * lc3 * lc3 + ixx3


@numba.njit(cache=True)
def kinetic_energy(Q, V, p):
    """``0.5 v^T M(q) v`` (J) of each row of ``Q`` and ``V`` ``(N, 3)``."""
    N = Q.shape[0]
    M = np.zeros((N, 3, 3))
    mass_matrix_terms(Q, p, M)
    out = np.empty(N)
    for n in range(N):
        v1, v2, v3 = V[n, 0], V[n, 1], V[n, 2]
        out[n] = 0.5 * (
            M[n, 0, 0] * v1 * v1
            + M[n, 1, 1] * v2 * v2
            + 2 * M[n, 1, 2] * v2 * v3
            + M[n, 2, 2] * v3 * v3
        )
    return out


@numba.njit(cache=True)
def potential_energy(Q, p, g):
    """Potential energy ``P(q)`` (J) under gravity ``g`` (m/s^2) of each row of ``Q``."""
    L1, L2 = p[0], p[1]
    m1, m2, m3, lc1, lc2, lc3 = p[2], p[3], p[4], p[5], p[6], p[7]
    N = Q.shape[0]
    out = np.empty(N)
    for n in range(N):
        c2 = np.cos(Q[n, 1])
        c23 = np.cos(Q[n, 1] + Q[n, 2])
        out[n] = g * (m1 * lc1 + m2 * (L1 + lc2 * c2) + m3 * (L1 + L2 * c2 + lc3 * c23))
    return out
