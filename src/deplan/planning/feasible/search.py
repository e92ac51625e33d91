"""Bidirectional RRT-Connect in space-time: the engine's search for a first valid motion.

States are ``(q, t)`` (rad, s).  The *start tree* grows forward in time from ``(q_0, 0)``, the
*goal tree* backward in time from goal states ``(q_g, T_g)``: goal configurations (IK branches)
at arrival times drawn over the horizon, a few more added as the search runs.  An edge joins
two states when the later one is reachable from the earlier within the edge limits
(:class:`~deplan.planning.feasible.limits.EdgeLimits`: ``t_b - t_a >= tau_min(q_b - q_a)``)
and is collision-free (:meth:`~deplan.planning.feasible.checker.Checker.edge`).  Each round
samples a state (a configuration uniform in the joint box, a time uniform between the
earliest the start tree could reach it and the horizon), extends the current tree toward
it by at most ``step`` rad per joint, then greedily connects the other tree to the new
state; the trees swap after every round (Kuffner & LaValle 2000, in space-time as ST-RRT*,
Grothe et al. 2022, without its rewiring: the energy search comes after).

In a static world time does not matter: states carry ``t = 0``, every edge is reachable, and
the search is RRT-Connect over configurations; the timing is laid on afterwards
(:mod:`.timing`).  Seeded: the same generator gives the same path.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from deplan.planning.feasible.checker import Checker
from deplan.planning.feasible.limits import EdgeLimits

#: draws of a configuration before a timed sample takes the whole horizon
SAMPLE_TRIES = 8
#: rounds between two new goal states in a timed search
GOAL_EVERY = 40


class Tree:
    """Nodes ``Q (n, nq)`` at ``T (n,)`` with ``parent`` indices (-1 at a root); grows
    ``forward`` (children later) or backward in time."""

    def __init__(self, nq: int, forward: bool, capacity: int = 1024) -> None:
        self.Q = np.empty((capacity, nq))
        self.T = np.empty(capacity)
        self.parent = np.empty(capacity, dtype=np.int64)
        self.n = 0
        self.forward = forward

    def add(self, q: np.ndarray, t: float, parent: int) -> int:
        if self.n == len(self.T):
            self.Q = np.vstack([self.Q, np.empty_like(self.Q)])
            self.T = np.concatenate([self.T, np.empty_like(self.T)])
            self.parent = np.concatenate([self.parent, np.empty_like(self.parent)])
        self.Q[self.n], self.T[self.n], self.parent[self.n] = q, t, parent
        self.n += 1
        return self.n - 1

    def branch(self, k: int) -> list[int]:
        """Node indices from node ``k`` up to its root."""
        out = [k]
        while self.parent[out[-1]] >= 0:
            out.append(int(self.parent[out[-1]]))
        return out


class SpaceTimeSearch:
    """The search (module docstring) over ``limits`` with ``checker``; ``timed`` when
    obstacles move; ``horizon`` the latest arrival (s); ``step`` the largest joint move of
    one extension (rad)."""

    def __init__(
        self,
        checker: Checker,
        limits: EdgeLimits,
        rng: np.random.Generator,
        timed: bool,
        horizon: float,
        step: float,
    ) -> None:
        self.checker, self.limits, self.rng = checker, limits, rng
        self.timed, self.horizon, self.step = timed, float(horizon), float(step)
        self.rounds = 0

    # -- reachability -------------------------------------------------------------------
    def _reachable(self, tree: Tree, q: np.ndarray, t: float) -> np.ndarray:
        """Which nodes of ``tree`` an edge may join to ``(q, t)`` (in the tree's direction)."""
        if not self.timed:
            return np.ones(tree.n, dtype=bool)
        gap = (t - tree.T[: tree.n]) if tree.forward else (tree.T[: tree.n] - t)
        return gap >= self.limits.shortest(q - tree.Q[: tree.n]) - 1e-12

    def _nearest(self, tree: Tree, q: np.ndarray, t: float) -> int:
        """The nearest reachable node (joint distance, plus the time gap at the mean speed
        bound in a timed search), or -1."""
        ok = self._reachable(tree, q, t)
        if not ok.any():
            return -1
        d = np.linalg.norm(tree.Q[: tree.n] - q, axis=1)
        if self.timed:
            d = d + 0.25 * float(np.mean(self.limits.speed)) * np.abs(tree.T[: tree.n] - t)
        d[~ok] = np.inf
        return int(np.argmin(d))

    def _steer(self, tree: Tree, k: int, q: np.ndarray, t: float) -> tuple[np.ndarray, float, bool]:
        """The state one step from node ``k`` toward ``(q, t)``, and whether it is that state."""
        qk, tk = tree.Q[k], tree.T[k]
        d = q - qk
        span = float(np.abs(d).max())
        if span <= self.step:
            return q, t, True
        f = self.step / span
        q_new = qk + f * d
        if not self.timed:
            return q_new, 0.0, False
        gap = max(f * abs(t - tk), float(self.limits.shortest(f * d)))
        return q_new, (tk + gap if tree.forward else tk - gap), False

    def _edge(self, tree: Tree, k: int, q: np.ndarray, t: float) -> bool:
        qk, tk = tree.Q[k], tree.T[k]
        if tree.forward:
            return self.checker.edge(qk, q, tk, t)
        # the new state is the edge's start here, which the edge check takes as checked
        return bool(self.checker.free(q[None], [t])[0]) and self.checker.edge(q, qk, t, tk)

    def _grow(self, tree: Tree, k: int, q: np.ndarray, t: float) -> tuple[int, bool]:
        """One step of ``tree`` from node ``k`` toward ``(q, t)``: the new node (or -1) and
        whether it is that state."""
        q_new, t_new, there = self._steer(tree, k, q, t)
        if self.timed:
            if not 0.0 <= t_new <= self.horizon:
                return -1, False
            if not there:  # the target must stay reachable from the new state
                gap = (t - t_new) if tree.forward else (t_new - t)
                if gap < float(self.limits.shortest(q - q_new)) - 1e-12:
                    return -1, False
        if not self._edge(tree, k, q_new, t_new):
            return -1, False
        return tree.add(q_new, t_new, k), there

    def _extend(self, tree: Tree, q: np.ndarray, t: float) -> tuple[int, bool]:
        """One step of ``tree`` from its nearest reachable node toward ``(q, t)``."""
        k = self._nearest(tree, q, t)
        return (-1, False) if k < 0 else self._grow(tree, k, q, t)

    def _connect(self, tree: Tree, q: np.ndarray, t: float) -> int:
        """Steps of ``tree`` from its nearest reachable node toward ``(q, t)``, each from the
        last, until it gets there (its node) or is stopped (-1)."""
        k = self._nearest(tree, q, t)
        while k >= 0:
            k, there = self._grow(tree, k, q, t)
            if there:
                return k
        return -1

    # -- the search ---------------------------------------------------------------------
    def _sample(self, q0: np.ndarray, goal: Tree) -> tuple[np.ndarray, float]:
        """A configuration uniform in the joint box and, in a timed search, a time uniform
        over the span in which a solution could pass there: after the earliest the start
        could reach it, before the latest from which a goal state (a root of ``goal``) can
        still be reached (conditional sampling, as ST-RRT*'s); a configuration with no
        such span is drawn again (a few times, then the whole horizon is used)."""
        lim = self.limits
        for _ in range(SAMPLE_TRIES):
            q = self.rng.uniform(lim.lower, lim.upper)
            if not self.timed:
                return q, 0.0
            earliest = float(lim.shortest(q - q0))
            roots = goal.parent[: goal.n] < 0
            if roots.any():
                ends = goal.T[: goal.n][roots] - lim.shortest(goal.Q[: goal.n][roots] - q)
                latest = min(float(ends.max()), self.horizon)
            else:
                latest = self.horizon
            if earliest < latest:
                return q, float(self.rng.uniform(earliest, latest))
        earliest = min(float(lim.shortest(q - q0)), self.horizon)
        return q, float(self.rng.uniform(earliest, self.horizon))

    def _goal_state(self, goal: np.ndarray, q0: np.ndarray) -> float | None:
        """An arrival time for ``goal`` (free there then), or None."""
        if not self.timed:
            return 0.0
        earliest = float(self.limits.shortest(goal - q0))
        if earliest > self.horizon:
            return None
        t = float(self.rng.uniform(earliest, self.horizon))
        return t if bool(self.checker.free(goal[None], [t])[0]) else None

    def run(
        self,
        q0: np.ndarray,
        goals: list[np.ndarray],
        expired: Callable[[], bool],
        rounds: int | None = None,
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """A path ``(Q (m, nq), T (m,))`` from ``(q0, 0)`` to a goal, or None after ``rounds``
        rounds (None: no cap) or when ``expired``."""
        nq = len(q0)
        start, goal = Tree(nq, forward=True), Tree(nq, forward=False)
        start.add(q0, 0.0, -1)
        self._add_goals(goal, goals, q0)
        a, b = start, goal
        while not expired() and (rounds is None or self.rounds < rounds):
            self.rounds += 1
            if self.timed and self.rounds % GOAL_EVERY == 0:
                self._add_goals(goal, goals, q0)
            if goal.n == 0:
                continue
            q, t = self._sample(q0, goal)
            k, _ = self._extend(a, q, t)
            if k >= 0:
                j = self._connect(b, a.Q[k], a.T[k])
                if j >= 0:
                    ks, kg = (k, j) if a is start else (j, k)
                    return self._joined(start, goal, ks, kg)
            a, b = b, a
        return None

    def _add_goals(self, tree: Tree, goals: list[np.ndarray], q0: np.ndarray) -> None:
        for g in goals:
            if not self.timed and tree.n >= len(goals):
                return
            t = self._goal_state(g, q0)
            if t is not None:
                tree.add(g, t, -1)

    @staticmethod
    def _joined(start: Tree, goal: Tree, ks: int, kg: int) -> tuple[np.ndarray, np.ndarray]:
        """The path through start node ``ks`` and goal node ``kg`` (the same state)."""
        first = start.branch(ks)[::-1]
        last = goal.branch(kg)[1:]
        Q = np.vstack([start.Q[first], goal.Q[last]])
        T = np.concatenate([start.T[first], goal.T[last]])
        return Q, T
