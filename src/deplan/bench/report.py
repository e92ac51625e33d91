"""Benchmark figures: energy against success, and planning-time box plots (PNG)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def energy_vs_success(summary: list[dict], path: str | Path) -> Path:
    """Median energy against the straight joint motion of the same duration (%, each run
    in its energy model, successful runs) against success rate (%), one point per planner
    and family.  A same-duration ratio: energies of motions of different durations are
    not put on one axis."""
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    families = sorted({s["family"] for s in summary})
    markers = dict(zip(families, "osD^v<>p"))
    for s in summary:
        ratio = s.get("energy_vs_straight")
        if ratio is None:
            continue
        ax.scatter(s["success_pct"], 100.0 * ratio, marker=markers[s["family"]], s=40)
        ax.annotate(
            s["planner"],
            (s["success_pct"], 100.0 * ratio),
            fontsize=7,
            xytext=(4, 2),
            textcoords="offset points",
        )
    for family, marker in markers.items():
        ax.scatter([], [], marker=marker, color="gray", label=family)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("success (reached and valid), %")
    models = {s.get("energy_model") or "mechanical" for s in summary}
    ax.set_ylabel(
        f"median {' / '.join(sorted(models))} energy vs the straight\n"
        "joint motion of the same duration, %"
    )
    ax.set_title("energy against success (each run against its own duration's straight motion)")
    ax.grid(alpha=0.3)
    ax.legend(title="family", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def planning_time_boxes(rows: list[dict], path: str | Path) -> Path:
    """Planning time (s, log scale) per planner, all runs."""
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    data = [[r["planning_time_s"] for r in rows if r["planner"] == p] for p in planners]
    fig, ax = plt.subplots(figsize=(max(6, 0.8 * len(planners) + 2), 4.5), dpi=110)
    ax.boxplot(data, tick_labels=planners, showfliers=True)
    ax.set_yscale("log")
    ax.set_ylabel("planning time per plan, s")
    ax.set_title("planning time")
    ax.tick_params(axis="x", rotation=30)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)
