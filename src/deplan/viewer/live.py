"""A live meshcat viewer in the browser: a plan, or a plan being made, waypoint by waypoint.

The server listens on 127.0.0.1 unless another host is asked for
(:mod:`deplan.viewer.server`); a browser that connects later gets the whole
scene, animation included.
"""

from __future__ import annotations

import logging
import os
import sys
import time
import webbrowser
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from deplan.io.plan_record import PlanFile
from deplan.io.plan_view import PlanSource, plan_source
from deplan.planning.result import Plan
from deplan.viewer.offline import make_scene
from deplan.viewer.scene import PlanScene, visualizer
from deplan.viewer.server import ServerProcess
from deplan.viewer.windows import ViewerError, ZmqWindow

if TYPE_CHECKING:
    from deplan.config.scenario import Scenario
    from deplan.planning.greedy import Waypoint

log = logging.getLogger(__name__)


def can_open_browser() -> bool:
    """Whether a graphical browser is likely to open (not a text browser in this terminal)."""
    if os.environ.get("BROWSER"):
        return True
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class LiveViewer:
    """A meshcat server (on ``host``, 127.0.0.1 by default) and the scene it shows.

    Use :meth:`show_plan` for a finished plan, or :meth:`watch` before planning to
    see each waypoint as the planner chooses it (then :meth:`show_plan` with the
    result adds the animation).  :meth:`close` (or leaving a ``with`` block)
    stops the server.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int | None = None,
        *,
        collision: bool = False,
    ) -> None:
        self.collision = collision
        self.server = ServerProcess.start(host, port)
        try:
            self.window = ZmqWindow(self.server.zmq_url)
        except Exception:
            self.server.stop()
            raise
        self.vis = visualizer(self.window)
        self.scene: PlanScene | None = None
        self._ee: list[np.ndarray] = []
        self._dt = 0.0

    @property
    def url(self) -> str:
        """The page to open (``http://127.0.0.1:PORT/static/`` by default)."""
        return self.server.web_url

    def open_browser(self) -> bool:
        """Open :attr:`url` in the user's browser, when there is a graphical one."""
        if not can_open_browser():
            return False
        try:
            return webbrowser.open(self.url, new=2)
        except webbrowser.Error:
            return False

    def show_plan(
        self, plan: Plan | PlanFile | PlanSource, *, margin: float | None = None
    ) -> PlanScene:
        """Show a whole plan, animated (after :meth:`watch`, on the scene already shown)."""
        source = plan_source(plan)
        live = self.scene is not None
        if self.scene is None:
            self.scene = make_scene(source, collision=self.collision, margin=margin)
        t, q = source.motion()
        self.scene.draw_plan(self.vis, t, q, source.ee(), static=not live)
        return self.scene

    def watch(self, scenario: Scenario) -> Callable[[Waypoint], None]:
        """Draw ``scenario`` (a :class:`~deplan.config.scenario.Scenario`) at its start, and return
        the ``on_waypoint`` callback for :func:`deplan.plan` that shows each new waypoint."""
        opts = scenario.options
        self.scene = PlanScene(
            scenario.robot,
            scenario.world_obstacles,
            scenario.goal,
            opts.goal_tolerance,
            opts.cost.safety_margin,
            collision=self.collision,
            goal_rotation=scenario.goal_spec.rotation,
        )
        self._dt = float(opts.dt)
        self.vis["deplan"].delete()
        self.scene.draw(self.vis, scenario.start)
        robot = scenario.robot
        data = robot.model.createData()

        def ee_of(q: np.ndarray) -> np.ndarray:
            pin.forwardKinematics(robot.model, data, q)
            return pin.updateFramePlacement(robot.model, data, robot.ee_frame_id).translation.copy()

        self._ee = [ee_of(scenario.start)]

        def on_waypoint(waypoint: Waypoint) -> None:
            assert self.scene is not None
            t = waypoint.index * self._dt
            self._ee.append(ee_of(waypoint.q))
            try:
                self.scene.show(self.vis, waypoint.q, t)
                self.scene.draw_path(self.vis, np.array(self._ee))
            except ViewerError as exc:
                log.warning("live view not updated: %s", exc)

        return on_waypoint

    def wait(self, poll_s: float = 0.5) -> None:
        """Block until Ctrl-C (KeyboardInterrupt is raised to the caller) or the server ends."""
        while self.server.running:
            time.sleep(poll_s)
        raise ViewerError("the meshcat server stopped")

    def close(self) -> None:
        """Stop the server (idempotent)."""
        try:
            self.window.close()
        finally:
            self.server.stop()

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
