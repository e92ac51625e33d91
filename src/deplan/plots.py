"""Figures of a plan as PNG files: the paper's Fig. 5 and Fig. 6, joints, clearance, energy.

Each ``*_figure`` function takes a plan (a :class:`~deplan.io.plan_file.Plan` or a
:class:`~deplan.io.plan_file.PlanFile`) and returns a matplotlib ``Figure`` drawn from
the plan's data only; :func:`write_plots` saves them all.  No pyplot: figures
are plain ``matplotlib.figure.Figure`` objects rendered with Agg, so nothing
global changes and no display is needed.

* ``fig5_convergence.png`` (paper Fig. 5): best cost against DE generation, for the
  first, a middle and the last waypoint, every waypoint faint behind;
* ``fig6_goal_distance.png`` (paper Fig. 6): end-effector distance to the goal
  against waypoint, with the tolerance;
* ``joints.png``: joint angles against time, with the joint limits;
* ``clearance.png``: smallest clearance against time (arm to each obstacle, and to
  itself, sampled between waypoints), with the safety margin;
* ``energy.png``: potential-energy change and kinetic energy per step, and their
  running sum.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from deplan.errors import DeplanError
from deplan.io.plan_file import PlanFile
from deplan.planning.result import Plan
from deplan.viewer.source import PlanSource, plan_source

log = logging.getLogger(__name__)

#: Clearance samples per step for the clearance figure (between the waypoints).
CLEARANCE_SAMPLES_PER_STEP = 20
DPI = 110
HIGHLIGHT = ("#1f77b4", "#2ca02c", "#d62728")
MARGIN_COLOR = "#ff7f0e"


class PlotError(DeplanError):
    """A figure cannot be drawn or written."""


PlanLike = Plan | PlanFile | PlanSource


def _figure(width: float = 7.0, height: float = 4.2) -> Figure:
    return Figure(figsize=(width, height), dpi=DPI, layout="constrained")


def _empty(fig: Figure, title: str, message: str) -> Figure:
    ax = fig.add_subplot()
    ax.set_title(title)
    ax.text(0.5, 0.5, message, ha="center", va="center", transform=ax.transAxes)
    ax.set_axis_off()
    return fig


def _caption(source: PlanSource) -> str:
    return f"{source.name}: {source.status}, {source.steps} steps ({source.duration:.2f} s)"


def _middle(n: int) -> int:
    """The middle one of waypoints 1..n."""
    return (n + 1) // 2


def _numbers(values) -> np.ndarray:
    try:
        return np.array([np.nan if v is None else v for v in values], dtype=float)
    except (TypeError, ValueError):
        return np.array([])


def convergence_figure(plan: PlanLike) -> Figure:
    """The paper's Fig. 5: best cost after each DE generation, per waypoint.

    Left, the best cost itself (log scale when every cost is > 0); middle, the same
    rescaled from 1 (first generation) to 0 (last), which shows how fast each
    solve converged whatever its cost.  The first, a middle and the last waypoint
    are drawn in colour; every waypoint is drawn faint behind them.  A plan whose
    motion comes from the whole-path search (methods ``path`` and ``rescue``) gets a
    panel with that search's best energy (J) per generation.
    """
    source = plan_source(plan)
    title = "Best cost against DE generation (paper Fig. 5)"
    history = source.document.get("history")
    rows = [_numbers(h) for h in history] if isinstance(history, list) else []
    if all(len(r) == 0 for r in rows):
        rows = []
    search = source.document.get("search_history_J")
    search = _numbers(search) if isinstance(search, list) else np.array([])
    panels = (2 if rows else 0) + (1 if np.isfinite(search).any() else 0)
    fig = _figure(4.5 * max(panels, 2), 4.2)
    if panels == 0:
        return _empty(fig, title, "no DE history in this plan (no waypoint was planned)")
    axes = list(np.atleast_1d(fig.subplots(1, panels)))
    if rows:
        _waypoint_panels(source, rows, axes[0], axes[1])
    if np.isfinite(search).any():
        ax = axes[-1]
        ax.plot(np.arange(len(search)), search, color=HIGHLIGHT[2], lw=2.0)
        ax.set_xlabel("DE generation (whole-path search)")
        ax.set_ylabel("best feasible motion: mechanical energy (J)")
        ax.set_title("whole-path search", fontsize="medium")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{title}\n{_caption(source)}", fontsize="medium")
    return fig


def _waypoint_panels(source: PlanSource, rows: list[np.ndarray], raw, scaled) -> None:
    n = len(rows)
    chosen = sorted({1, _middle(n), n})

    def rescale(r: np.ndarray) -> np.ndarray:
        span = r[0] - r[-1] if len(r) else 0.0
        if not np.isfinite(span) or span <= 0:
            return np.zeros_like(r)
        return (r - r[-1]) / span

    for ax, transform in ((raw, lambda r: r), (scaled, rescale)):
        for r in rows:
            ax.plot(np.arange(len(r)), transform(r), color="0.6", alpha=0.35, lw=0.8)
        for color, i in zip(HIGHLIGHT, chosen):
            r = rows[i - 1]
            label = f"waypoint {i} (t = {i * source.dt:.2f} s)"
            ax.plot(np.arange(len(r)), transform(r), color=color, lw=2.0, label=label)
        ax.set_xlabel("DE generation")
        ax.grid(True, which="both", alpha=0.3)
    finite = np.concatenate([r[np.isfinite(r)] for r in rows])
    if finite.size and finite.min() > 0:
        raw.set_yscale("log")
    raw.plot([], [], color="0.6", alpha=0.6, lw=0.8, label=f"all {n} greedy waypoints")
    raw.set_ylabel("best cost F (dimensionless)")
    raw.legend(loc="best", fontsize="small")
    scaled.set_ylabel("(F - F_last) / (F_first - F_last)")
    scaled.set_ylim(-0.05, 1.05)


def goal_distance_figure(plan: PlanLike) -> Figure:
    """The paper's Fig. 6: distance from the end effector to the goal at each waypoint (m)."""
    source = plan_source(plan)
    fig = _figure()
    distance = source.series("terms", "goal_distance_m")
    if distance is None or len(distance) != len(source.q):
        distance = np.linalg.norm(source.ee() - source.goal, axis=1)
    ax = fig.add_subplot()
    index = np.arange(len(distance))
    ax.plot(index, distance, marker="o", ms=3.5, lw=1.6, color=HIGHLIGHT[0], label="distance")
    ax.axhline(
        source.goal_tolerance,
        color=HIGHLIGHT[1],
        ls="--",
        lw=1.2,
        label=f"tolerance {source.goal_tolerance * 1000:.0f} mm",
    )
    final = float(distance[-1])
    ax.annotate(
        f"final {final * 1000:.1f} mm",
        xy=(index[-1], final),
        xytext=(-10, 25),
        textcoords="offset points",
        ha="right",
        arrowprops={"arrowstyle": "->", "color": "0.3"},
    )
    ax.set_xlabel("waypoint i")
    ax.set_ylabel("end-effector distance to the goal (m)")
    ax.set_ylim(bottom=0)
    ax.set_xlim(-0.5, max(len(distance) - 0.5, 1))
    dt = source.dt
    top = ax.secondary_xaxis("top", functions=(lambda i: i * dt, lambda t: t / dt))
    top.set_xlabel("time t (s)")
    ax.set_title("Distance to the goal against waypoint (paper Fig. 6)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return fig


def _limits(source: PlanSource) -> tuple[np.ndarray, np.ndarray] | None:
    stored = source.document.get("limits")
    if isinstance(stored, dict):
        lower = source.series("limits", "lower")
        upper = source.series("limits", "upper")
        nq = source.q.shape[1]
        if lower is not None and upper is not None and len(lower) == len(upper) == nq:
            return lower, upper
    robot = source.robot_or_none()
    return None if robot is None else (robot.lower, robot.upper)


def joints_figure(plan: PlanLike) -> Figure:
    """Joint angles against time (deg), one panel per joint, with its limits dashed."""
    source = plan_source(plan)
    nq = source.q.shape[1]
    fig = _figure(7.0, 1.0 + 1.25 * nq)
    names = list(source.document.get("robot", {}).get("joint_names", [])) or [
        f"joint {j + 1}" for j in range(nq)
    ]
    limits = _limits(source)
    axes = fig.subplots(nq, 1, sharex=True, squeeze=False)[:, 0]
    for j, ax in enumerate(axes):
        angle = np.degrees(source.q[:, j])
        ax.plot(source.t, angle, marker="o", ms=2.5, lw=1.4, color=HIGHLIGHT[0])
        if limits is not None:
            lo, hi = np.degrees(limits[0][j]), np.degrees(limits[1][j])
            for value in (lo, hi):
                ax.axhline(value, color=HIGHLIGHT[2], ls="--", lw=1.0)
            pad = 0.06 * (hi - lo)
            ax.set_ylim(min(lo, angle.min()) - pad, max(hi, angle.max()) + pad)
        ax.set_ylabel(f"{names[j] if j < len(names) else j}\n(deg)", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time t (s)")
    note = "limits dashed" if limits is not None else "limits unknown (robot not loaded)"
    axes[0].set_title(f"Joint angles against time ({note})")
    return fig


def clearance_series(
    source: PlanSource, samples_per_step: int = CLEARANCE_SAMPLES_PER_STEP
) -> dict[str, np.ndarray] | None:
    """Clearances (m) sampled along the path, joints moving linearly between waypoints.

    Returns ``{"t": (S,), "min": (S,), "obstacles": (S, J), "self": (S,)}`` (``self``
    is +inf without self-collision pairs), or None when the robot cannot be loaded.
    """
    from deplan.backends.pinocchio_backend import PinocchioBackend
    from deplan.viewer.scene import interpolate_path

    robot = source.robot_or_none()
    if robot is None:
        return None
    t = source.t
    steps = max(len(t) - 1, 0)
    times = np.linspace(t[0], t[-1], steps * samples_per_step + 1) if steps else np.array([t[0]])
    Q = interpolate_path(t, source.q, times)[:, None, :]
    backend = PinocchioBackend(robot, source.obstacles.radii)
    if len(source.obstacles) and len(robot.capsules):
        pairs = backend.clearances(Q, source.obstacles.at(times))[:, 0]
        obstacles = pairs.min(axis=1)
    else:
        obstacles = np.full((len(times), len(source.obstacles)), np.inf)
    own = backend.self_clearances(Q)[:, 0]
    self_ = own.min(axis=1) if own.shape[1] else np.full(len(times), np.inf)
    lowest = np.minimum(obstacles.min(axis=1, initial=np.inf), self_)
    return {"t": times, "min": lowest, "obstacles": obstacles, "self": self_}


def clearance_figure(plan: PlanLike, *, margin: float | None = None) -> Figure:
    """Smallest clearance against time (mm), with the safety margin and contact lines.

    The curves are sampled between waypoints (:data:`CLEARANCE_SAMPLES_PER_STEP` a
    step): the smallest over everything (wide grey), to each obstacle and to the
    arm itself.  The plan's own collision check gives the per-step minima (a bar over
    each step; a dot for the start) and the smallest clearance it found (a cross).
    """
    source = plan_source(plan)
    margin = source.margin if margin is None else margin
    fig = _figure()
    title = "Clearance against time"
    series = clearance_series(source)
    check = source.document.get("collision_check")
    check = check if isinstance(check, dict) else {}
    step_min = source.series("collision_check", "step_clearance_m")
    has_pairs = series is not None and np.isfinite(series["min"]).any()
    has_steps = step_min is not None and np.isfinite(step_min).any()
    if not has_pairs and not has_steps:
        return _empty(
            fig, title, "nothing to be clear of: no obstacles and no self-collision pairs"
        )
    ax = fig.add_subplot()
    if series is not None:
        mm = 1000.0
        marker = "o" if len(series["t"]) == 1 else None  # a lone sample shows as a dot
        ax.plot(
            series["t"],
            series["min"] * mm,
            lw=6,
            marker=marker,
            color="0.2",
            alpha=0.25,
            label="smallest",
        )
        for j in range(series["obstacles"].shape[1]):
            ax.plot(
                series["t"],
                series["obstacles"][:, j] * mm,
                lw=1.0,
                marker=marker,
                label=f"to obstacle {j + 1}",
            )
        if np.isfinite(series["self"]).any():
            ax.plot(
                series["t"],
                series["self"] * mm,
                lw=1.0,
                ls=":",
                marker=marker,
                color="0.4",
                label="to itself",
            )
    if has_steps:
        t = source.t
        ax.plot([t[0]], [step_min[0] * 1000.0], marker="o", ms=3.5, color="black", ls="none")
        if len(t) > 1:
            ax.hlines(step_min[1:] * 1000.0, t[:-1], t[1:], color="black", lw=1.0, alpha=0.6)
        ax.plot([], [], color="black", lw=1.0, alpha=0.6, label="per-step minimum (plan's check)")
    lowest, when = check.get("min_clearance_m"), check.get("time_of_min_s")
    if isinstance(lowest, (int, float)) and isinstance(when, (int, float)):
        ax.plot([when], [lowest * 1000.0], marker="x", ms=9, mew=2, color=HIGHLIGHT[2], ls="none")
        ax.annotate(
            f"min {lowest * 1000:.1f} mm at t = {when:.2f} s",
            xy=(when, lowest * 1000.0),
            xytext=(12, -16),
            textcoords="offset points",
            fontsize="small",
        )
    ax.axhline(
        margin * 1000.0,
        color=MARGIN_COLOR,
        ls="--",
        lw=1.4,
        label=f"safety margin {margin * 1000:.0f} mm",
    )
    ax.axhline(0.0, color=HIGHLIGHT[2], lw=1.0, label="contact")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("clearance (mm)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="x-small", ncol=2)
    return fig


def energy_figure(plan: PlanLike) -> Figure:
    """Potential-energy change |dP| and kinetic energy K per step (J), and their running sum."""
    source = plan_source(plan)
    fig = _figure(7.0, 5.2)
    title = "Energy terms per step"
    dP = source.series("terms", "potential_change_J")
    K = source.series("terms", "kinetic_J")
    if dP is None or K is None or len(dP) == 0 or len(dP) != len(K):
        return _empty(fig, title, "no energy terms in this plan (no step was planned)")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    step = np.arange(1, len(dP) + 1)
    width = 0.4
    top.bar(
        step - width / 2, dP, width, color=HIGHLIGHT[0], label=f"|dP|, sum {np.nansum(dP):.2f} J"
    )
    top.bar(step + width / 2, K, width, color=HIGHLIGHT[1], label=f"K, sum {np.nansum(K):.2f} J")
    top.set_ylabel("energy per step (J)")
    top.set_title(title)
    top.grid(True, axis="y", alpha=0.3)
    top.legend(loc="upper right", fontsize="small")
    total = np.nancumsum(dP + K)
    bottom.plot(step, total, marker="o", ms=3, color="black", label="sum |dP| + sum K")
    metrics = source.document.get("metrics")
    energy = metrics.get("energy_J") if isinstance(metrics, dict) else None
    if isinstance(energy, (int, float)):
        bottom.axhline(
            energy, color="0.5", ls="--", lw=1.0, label=f"mechanical energy (spline) {energy:.2f} J"
        )
    bottom.set_xlabel("step i (from waypoint i-1 to i)")
    bottom.set_ylabel("running sum (J)")
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="lower right", fontsize="small")
    return fig


#: File name and figure function of each figure :func:`write_plots` writes.
FIGURES: dict[str, Callable[..., Figure]] = {
    "fig5_convergence.png": convergence_figure,
    "fig6_goal_distance.png": goal_distance_figure,
    "joints.png": joints_figure,
    "clearance.png": clearance_figure,
    "energy.png": energy_figure,
}


def write_plots(
    plan: PlanLike, directory: str | Path, *, margin: float | None = None
) -> dict[str, Path]:
    """Write every figure of :data:`FIGURES` into ``directory`` (made if missing).

    ``margin`` (m) overrides the plan's safety margin.  Returns name -> path.
    """
    source = plan_source(plan)
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PlotError(f"cannot make the figure folder {directory}: {exc.strerror}") from None
    if not directory.is_dir():
        raise PlotError(f"{directory} is not a folder")
    written = {}
    for name, make in FIGURES.items():
        fig = make(source, margin=margin) if make is clearance_figure else make(source)
        path = directory / name
        try:
            fig.savefig(path, format="png", metadata={"Software": None})
        except OSError as exc:
            raise PlotError(f"cannot write {path}: {exc.strerror}") from None
        written[name] = path
        log.debug("wrote %s", path)
    return written
