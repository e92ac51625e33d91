"""The short-homotopy rule of the whole-path search (:mod:`deplan.planning.whole_path`).

Energies of motions the long way round and the short way can be close (a motion that
swings the arm over its base can cost little more than one that reaches straight); a
person expects the short one.  After the search, the straight joint motions to each
configuration meeting the goal are compared with the best motion found: one that is
feasible, costs at most ``SHORT_ENERGY_SLACK`` (10 %) more and whose joints travel
(``sum_j sum_i |q_ij - q_(i-1)j|``, rad) at most ``SHORT_TRAVEL_SHARE`` (2/3) of the best's
replaces it -- the least travel first, then the least energy.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: the short-homotopy rule (:func:`shorter_rival`): a straight motion whose energy is
#: within this fraction above the best's, and whose joints travel at most this share of
#: the best's, replaces it
SHORT_ENERGY_SLACK = 0.10
SHORT_TRAVEL_SHARE = 2.0 / 3.0


def shorter_rival(problem, best, stretches: Sequence[float]):
    """For ``problem`` (a :class:`~deplan.planning.whole_path.PathProblem`, after its
    ``seeds``) and its search's ``best`` motion (a ``Decoded``): the straight joint motion
    (rest-to-rest cubic) to one of ``problem.branches`` at one of the durations
    ``stretches`` (each candidate's ``lam``) that the rule of the module docstring picks,
    or None when none qualifies."""
    if not best.feasible or len(best.q) < 2:
        return None
    travel = float(np.abs(np.diff(best.q, axis=0)).sum())
    found = []
    for end in problem.branches:
        for stretch in stretches:
            rival = problem.decode(problem.encode(problem.cubic_knots(end), stretch), 40)
            if rival.feasible and rival.energy <= best.energy * (1 + SHORT_ENERGY_SLACK):
                moved = float(np.abs(np.diff(rival.q, axis=0)).sum())
                if moved <= SHORT_TRAVEL_SHARE * travel:
                    found.append((moved, rival.energy, rival))
    return min(found, key=lambda f: f[:2])[2] if found else None
