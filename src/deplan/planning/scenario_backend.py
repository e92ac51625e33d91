"""A scenario's backend: built for its world (:func:`scenario_backend`), checked against it
(:func:`check_backend`), and what a plan reads from it -- each step's energies
(:func:`step_energies`) and the floor contact it checked (:func:`floor_contact_of`).

Shared by a planning run (:mod:`deplan.planning.run`) and the online loop
(:mod:`deplan.online.loop`, :mod:`deplan.online.record`).
"""

from __future__ import annotations

import numpy as np

from deplan.backends import Backend, make_backend
from deplan.config.scenario import Scenario
from deplan.errors import BackendError
from deplan.kernel.obstacles import END_B


def step_energies(backend: Backend, Q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Per step i >= 1: ``|P(q_i) - P(q_{i-1})|`` and ``K(q_i, (q_i - q_{i-1}) / dt)`` (J)."""
    Q = np.atleast_2d(Q)
    if len(Q) < 2:
        return np.zeros(0), np.zeros(0)
    potential = backend.potential_energy(Q)
    kinetic = backend.kinetic_energy(Q[1:], np.diff(Q, axis=0) / dt)
    return np.abs(np.diff(potential)), kinetic


def scenario_backend(scenario: Scenario, name: str | None = None) -> Backend:
    """The backend ``name`` (default ``[planner] backend``) for ``scenario``'s robot among
    its world obstacles (the floor included when it is on), the floor exemption at its
    safety margin."""
    opts = scenario.options
    return make_backend(
        name or opts.backend, scenario.robot, scenario.world_obstacles, opts.cost.safety_margin
    )


def check_backend(scenario: Scenario, backend: Backend) -> None:
    """BackendError unless ``backend`` was built for as many obstacles as ``scenario``'s
    world has (the floor counts when it is on: :func:`scenario_backend` builds one)."""
    kinds = getattr(backend, "kinds", None)
    expected = len(scenario.world_obstacles)
    if kinds is not None and len(kinds) != expected:
        floor = " and the floor" if scenario.world.floor else ""
        raise BackendError(
            f"backend '{backend.name}' was built for {len(kinds)} obstacles; the scenario has "
            f"{expected} (its obstacles{floor}); build it with "
            f"make_backend(name, robot, scenario.world_obstacles)"
        )


def floor_contact_of(backend: Backend) -> dict[str, tuple | None]:
    """``floor_exempt`` and ``floor_resting_ends`` of a plan checked by ``backend``: the
    capsules whose floor pair it does not check, and the capsule ends ``(c, "a" or "b")``
    its floor pairs leave out (:mod:`deplan.robot.floor_contact`); None without a floor."""
    obstacles, checked = getattr(backend, "obstacles", None), getattr(backend, "checked", None)
    if obstacles is None or checked is None or not obstacles.is_floor.any():
        return {"floor_exempt": None, "floor_resting_ends": None}
    floor = int(np.flatnonzero(obstacles.is_floor)[0])
    ends = getattr(backend, "ends", np.zeros_like(checked, dtype=np.int8))[:, floor]
    # a capsule checked by its end B rests on its end A, and the other way round
    resting = [(int(c), "a" if ends[c] == END_B else "b") for c in np.flatnonzero(ends)]
    return {
        "floor_exempt": tuple(int(c) for c in np.flatnonzero(~checked[:, floor])),
        "floor_resting_ends": tuple(resting),
    }
