"""OMPL's RRT-Connect in joint space: the one set-up of the offline contender
(:func:`deplan.bench.contenders.rrt_connect`) and the online planner
(:mod:`deplan.online.rrt_step`).

A state ``q`` (rad) is valid when every obstacle at its given centres, grown by ``grow``
(m, per obstacle), and every self-collision pair clear the safety margin:
``min(clearance(q) - grow, self_clearance(q)) >= margin``.  Motions are checked at
``RESOLUTION`` of the joint box's extent; the path found is simplified (shortcut and
smoothed by OMPL) before it is returned.

Not bit-reproducible by default: OMPL's random generator is seeded once per process
(:func:`seed`, before the first solve), and the solve's budget is wall clock.  A search
given ``seed`` and ``max_checks`` is: the generator is seeded before the planner and its
samplers draw their seeds, and past ``max_checks`` validity checks every state is invalid,
so the search can go no further and what it found does not depend on the machine's speed
(its wall-clock limit, ``WALL_GUARD`` times ``seconds``, only ends a search that found
nothing).  A termination condition written in Python is not used: OMPL calls it without
the GIL (it hung).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from deplan.errors import DeplanError

#: motion validity checking resolution, a fraction of the joint box's extent
RESOLUTION = 0.005
#: with ``max_checks``, the solve's wall-clock limit in multiples of ``seconds``
WALL_GUARD = 20.0


def ompl(what: str = "rrt-connect"):
    """OMPL's ``(base, geometric, util)`` modules, logging off; a one-line error naming
    ``what`` needs it when OMPL is not installed."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        raise DeplanError(f'{what} needs OMPL: pip install -e ".[bench]"') from None
    ou.setLogLevel(ou.LOG_NONE)
    return ob, og, ou


def seed(value: int) -> None:
    """Seed OMPL's random generator (once per process, before its first use)."""
    _, _, ou = ompl()
    ou.RNG.setSeed(int(value))


def clearance_check(backend, centres: np.ndarray, grow, margin: float) -> Callable:
    """``valid(q) -> bool`` of the module docstring for ``q`` ``(nq,)`` (rad), obstacles at
    ``centres`` ``(1, J, 3)`` (m) grown by ``grow`` (m, scalar or ``(J,)``)."""

    def valid(q: np.ndarray) -> bool:
        Q = q[None, None]
        clear = backend.clearances(Q, centres)[0, 0] - grow
        own = backend.self_clearances(Q)[0, 0]
        return bool(min(clear.min(initial=np.inf), own.min(initial=np.inf)) >= margin)

    return valid


class JointSpace:
    """RRT-Connect in the box ``[lower, upper]`` (rad), built once and searched many times;
    ``checks`` counts the validity checks of every search."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray, what: str = "rrt-connect") -> None:
        self.ob, self.og, self.ou = ompl(what)
        self.nq = len(lower)
        self.space = self.ob.RealVectorStateSpace(self.nq)
        bounds = self.ob.RealVectorBounds(self.nq)
        for j in range(self.nq):
            bounds.setLow(j, float(lower[j]))
            bounds.setHigh(j, float(upper[j]))
        self.space.setBounds(bounds)
        self.checks = 0

    def search(
        self,
        start: np.ndarray,
        goal: np.ndarray,
        valid: Callable[[np.ndarray], bool],
        seconds: float,
        budgeted: bool = False,
        seed: int | None = None,
        max_checks: float | None = None,
    ) -> np.ndarray | None:
        """The simplified path ``(P, nq)`` (rad, ``start`` first, ``goal`` last) from an exact
        solution found within ``seconds`` (wall clock), or None.  ``budgeted``: the
        simplification gets what is left of ``seconds`` (at least 1 ms) instead of OMPL's
        default limit.  ``seed`` and ``max_checks``: deterministic (module docstring); the
        simplification then gets the checks left (at least ``max_checks / seconds`` x 1 ms)."""
        nq, made, allowed = self.nq, [0], [np.inf]

        def checker(state) -> bool:
            if made[0] >= allowed[0]:  # the search's checks are spent
                return False
            made[0] += 1
            self.checks += 1
            return valid(np.array([state[j] for j in range(nq)]))

        setup = self.og.SimpleSetup(self.space)
        setup.setStateValidityChecker(checker)
        setup.getSpaceInformation().setStateValidityCheckingResolution(RESOLUTION)
        a, b = self.space.allocState(), self.space.allocState()
        for j in range(nq):
            a[j], b[j] = float(start[j]), float(goal[j])
        setup.setStartAndGoalStates(a, b)
        if seed is not None:  # before the planner and its samplers draw their seeds
            self.ou.RNG.setSeed(int(seed))
        setup.setPlanner(self.og.RRTConnect(setup.getSpaceInformation()))
        if max_checks is not None:
            allowed[0] = max_checks
            wall = WALL_GUARD * seconds
            if not (setup.solve(wall) and setup.haveExactSolutionPath()):
                return None
            allowed[0] = max(max_checks, made[0] + 1e-3 * max_checks / max(seconds, 1e-9))
            setup.simplifySolution(wall)
            return self._path(setup)
        began = time.perf_counter()
        if not (setup.solve(seconds) and setup.haveExactSolutionPath()):
            return None
        if budgeted:
            setup.simplifySolution(max(1e-3, seconds - (time.perf_counter() - began)))
        else:
            setup.simplifySolution()
        return self._path(setup)

    def _path(self, setup) -> np.ndarray:
        """The solution path of ``setup``, ``(P, nq)`` (rad)."""
        nq = self.nq
        found = setup.getSolutionPath()
        path = [[found.getState(i)[j] for j in range(nq)] for i in range(found.getStateCount())]
        return np.array(path, dtype=float)
