"""One self-contained HTML file that shows a recorded meshcat scene offline.

The file inlines meshcat's viewer (three.js included) and the scene's packed
commands in base64, decoded in the page and handed to the viewer in order:
nothing is fetched from the network or the disk, so it opens from ``file://``
with no connection.  A small legend names the colours.
"""

from __future__ import annotations

import base64
import html
import textwrap
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

from deplan.viewer.palette import RGB, Palette
from deplan.viewer.windows import RecordingWindow, ViewerError

#: characters per line of the legend's caption (about 420 px of its font)
CAPTION_WIDTH = 60

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="deplan">
<title>{title}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#deplan-legend {{
  position: absolute; left: 8px; top: 8px; padding: 6px 9px; font-size: 12px;
  background: rgba(255, 255, 255, 0.82); border-radius: 4px; color: #222; line-height: 1.5;
  pointer-events: none;
}}
#deplan-legend .swatch {{
  display: inline-block; width: 10px; height: 10px; margin-right: 5px; border-radius: 5px;
  vertical-align: -1px;
}}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="deplan-legend">{legend}</div>
<script>
{viewer_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var k = 0; k < text.length; k++) {{ bytes[k] = text.charCodeAt(k); }}
    viewer.handle_command_bytearray(bytes);
  }}
{seek}}})();
</script>
</body>
</html>
"""


def viewer_script() -> str:
    """meshcat's bundled viewer (``viewer/dist/main.min.js``), three.js included."""
    path = resources.files("meshcat") / "viewer" / "dist" / "main.min.js"
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ViewerError(f"meshcat's viewer script is missing: {path}: {exc}") from None


def _rgb_css(rgb: RGB, opacity: float = 1.0) -> str:
    r, g, b = (round(255 * c) for c in rgb)
    return f"rgb({r}, {g}, {b})" if opacity >= 1.0 else f"rgba({r}, {g}, {b}, {opacity:g})"


def legend_html(
    palette: Palette,
    margin: float,
    caption: str,
    *,
    capsules: bool,
    robot_colored: bool,
    obstacles: bool = True,
    extra: Sequence[tuple[RGB, float, str]] = (),
) -> str:
    """The legend's HTML: the caption (wrapped at ``CAPTION_WIDTH`` characters) and one
    swatch per colour (the robot's only when
    deplan coloured it, as meshes with their own colours need none; the obstacles' only
    when there are some), then ``extra``'s ``(colour, opacity, text)`` after the obstacles'
    (a closed-loop run's reachable sets and predictions)."""
    items: list[tuple[RGB, float, str]] = []
    if robot_colored:
        items.append((palette.robot, 1.0, "robot (collision capsules)" if capsules else "robot"))
    if obstacles:
        items += [
            (palette.obstacle, 1.0, "obstacle"),
            (palette.warning, 1.0, f"obstacle within the {margin * 1000:.0f} mm safety margin"),
        ]
    items += list(extra)
    items += [
        (palette.goal, 1.0, "goal"),
        (palette.path, 1.0, "end-effector path, a dot per waypoint"),
    ]
    # the caption wrapped, so that the legend keeps to the page's corner, clear of the scene
    rows = [f"<b>{html.escape(line)}</b>" for line in textwrap.wrap(caption, CAPTION_WIDTH)]
    rows += [
        f'<span class="swatch" style="background: {_rgb_css(rgb, opacity)}"></span>'
        f"{html.escape(text)}"
        for rgb, opacity, text in items
    ]
    return "<br>".join(rows)


def page(window: RecordingWindow, title: str, legend: str, at_time: float | None = None) -> str:
    """The HTML page replaying ``window``'s scene; with ``at_time`` (s) it opens paused there."""
    blobs = [base64.b64encode(c).decode("ascii") for c in window.commands()]
    seek = ""
    if at_time is not None:
        # Play, move to the time and pause: meshcat applies a seek only to started actions.
        seek = (
            "  viewer.animator.play();\n"
            f"  viewer.animator.seek({float(at_time)!r});\n"
            "  viewer.animator.pause();\n"
            f"  viewer.animator.display_progress({float(at_time)!r});\n"
        )
    return _PAGE.format(
        title=html.escape(title),
        legend=legend,
        viewer_js=viewer_script(),
        commands="[\n" + ",\n".join(f'"{b}"' for b in blobs) + "\n]",
        seek=seek,
    )


def write_page(text: str, path: str | Path) -> Path:
    path = Path(path)
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise ViewerError(f"cannot write {path}: {exc.strerror}") from None
    return path
