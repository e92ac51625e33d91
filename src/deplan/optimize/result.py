"""What every optimiser returns: the best point and how it was found (like scipy's
``OptimizeResult``, with only fields each optimiser can fill honestly)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class OptimizeResult:
    """Outcome of one minimisation.

    ``x`` the best point, ``fun`` its cost, ``nfev`` the candidate evaluations spent,
    ``history[k]`` the best cost after the k-th batch of evaluations (for DE: after
    generation k, ``history[0]`` the initial population, as in the paper's Fig. 5),
    ``stopped`` whether the search was ended early by its caller (a time limit).
    """

    x: np.ndarray
    fun: float
    nfev: int
    history: np.ndarray
    stopped: bool = False
