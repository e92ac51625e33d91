"""A plan as one self-contained, animated HTML file (works offline, from ``file://``)."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from deplan.errors import DeplanError
from deplan.io.plan_obstacles import read_obstacles
from deplan.io.plan_record import PlanFile
from deplan.io.plan_view import PlanSource, plan_source
from deplan.planning.result import Plan
from deplan.viewer.html import legend_html, page, write_page
from deplan.viewer.run_ticks import RunTicks
from deplan.viewer.scene import PlanScene, visualizer
from deplan.viewer.windows import RecordingWindow
from deplan.world.clearance_kinds import describe_recorded
from deplan.world.obstacle_set import ObstacleSet

log = logging.getLogger(__name__)


def plan_caption(source: PlanSource, name: str | None = None) -> str:
    """One line about the plan (called ``name``, default its source's name): status, steps
    and time, goal error, the recorded obstacle, floor and self clearances
    (:mod:`deplan.world.clearance_kinds`)."""
    parts = [
        f"{name or source.name}: {source.status}",
        f"{source.steps} steps ({source.duration:.2f} s)",
    ]
    error = source.document.get("goal_error")
    if isinstance(error, (int, float)):
        parts.append(f"goal error {error * 1000:.1f} mm")
    clearances = describe_recorded(source.document)
    if clearances is not None:
        parts.append(clearances)
    return ", ".join(parts)


def scene_obstacles(source: PlanSource) -> ObstacleSet:
    """The plan's obstacles, and its floor appended (flagged ``is_floor``) when it has one:
    the plan file's ``world_obstacles``, else the floor found in the document's
    ``obstacles`` (``floor: true``).  The obstacles keep their indices."""
    own = source.obstacles
    if own.is_floor.any():
        return own
    plan_file = source.plan_file
    world = getattr(plan_file, "world_obstacles", None) if plan_file is not None else None
    if world is None:
        doc = source.document
        try:
            _, world = read_obstacles(
                doc.get("obstacles", []), Path(source.name), doc.get("format")
            )
        except DeplanError:
            return own
    floors = world.centers[world.is_floor]
    return own.with_floor(float(floors[0, 2])) if len(floors) else own


def make_scene(
    source: PlanSource, *, collision: bool = False, margin: float | None = None
) -> PlanScene:
    """The :class:`PlanScene` of a plan (its robot, goal, obstacles and floor; a closed-loop
    run's ticks: its predictions and reachable sets)."""
    return PlanScene(
        source.robot(),
        scene_obstacles(source),
        source.goal,
        source.goal_tolerance,
        source.margin if margin is None else margin,
        collision=collision,
        goal_rotation=goal_rotation(source.document),
        run_ticks=RunTicks.of(source.document),
    )


def goal_rotation(document: dict) -> np.ndarray | None:
    """The goal's orientation (3x3) of a plan whose ``goal_orientation`` is a quaternion
    ``[x, y, z, w]``, else None."""
    quaternion = document.get("goal_orientation")
    try:
        x, y, z, w = (float(v) for v in quaternion)
    except (TypeError, ValueError):
        return None
    if not all(math.isfinite(v) for v in (x, y, z, w)) or not any((x, y, z, w)):
        return None
    return pin.Quaternion(w, x, y, z).normalized().matrix()


def record_plan(
    plan: Plan | PlanFile | PlanSource,
    *,
    collision: bool = False,
    autoplay: bool = True,
    margin: float | None = None,
) -> tuple[RecordingWindow, PlanScene, PlanSource]:
    """Draw ``plan`` into a :class:`RecordingWindow`: the scene and its animation."""
    source = plan_source(plan)
    scene = make_scene(source, collision=collision, margin=margin)
    window = RecordingWindow()
    t, q = source.motion()
    scene.draw_plan(visualizer(window), t, q, source.ee(), play=autoplay)
    return window, scene, source


def plan_html(
    plan: Plan | PlanFile | PlanSource,
    *,
    collision: bool = False,
    autoplay: bool = True,
    margin: float | None = None,
    at_time: float | None = None,
    name: str | None = None,
) -> str:
    """The HTML page showing ``plan`` animated, with nothing to fetch.

    ``collision`` draws the collision capsules instead of the visual meshes;
    ``autoplay`` starts the animation when the page opens (it can be played,
    paused and scrubbed from meshcat's "Animations" panel either way);
    ``margin`` (m) overrides the plan's safety margin for the warning colour;
    ``at_time`` (s) opens the page paused at that time of the animation;
    ``name`` names the plan in the caption (default: the file's or the robot's name).
    """
    window, scene, source = record_plan(plan, collision=collision, autoplay=autoplay, margin=margin)
    caption = plan_caption(source, name)
    legend = legend_html(
        scene.palette,
        scene.margin,
        caption,
        capsules=scene.shows_capsules,
        robot_colored=scene.robot_colored,
        obstacles=len(scene.drawn) > 0,
        extra=() if scene.run_view is None else scene.run_view.legend(),
    )
    if at_time is None and not autoplay:
        at_time = 0.0  # paused at the start, its time slider live at once
    if at_time is not None:
        at_time = min(max(float(at_time), 0.0), source.duration)
    return page(window, f"deplan: {caption}", legend, at_time=at_time)


def write_html(
    plan: Plan | PlanFile | PlanSource,
    path: str | Path,
    *,
    collision: bool = False,
    autoplay: bool = True,
    margin: float | None = None,
    at_time: float | None = None,
    name: str | None = None,
) -> Path:
    """Write :func:`plan_html` to ``path``; returns the path."""
    text = plan_html(
        plan,
        collision=collision,
        autoplay=autoplay and at_time is None,
        margin=margin,
        at_time=at_time,
        name=name,
    )
    out = write_page(text, path)
    log.debug("wrote %s (%d bytes)", out, out.stat().st_size)
    return out
