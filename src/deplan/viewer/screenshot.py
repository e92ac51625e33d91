"""A PNG of an HTML page rendered by headless Chromium (software WebGL, no display needed).

meshcat draws with WebGL; headless Chromium renders it on the CPU with
SwiftShader (``--enable-unsafe-swiftshader``: ``--use-gl=swiftshader`` gives a
blank page).  Meshes load asynchronously, so the page is given a virtual-time
budget before the shot.  Used by the tests and ``scripts/make_readme_images.py``.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from deplan.viewer.windows import ViewerError

#: Executable names tried, in order (Debian's package is ``chromium``).
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
#: Flags for a quiet, offline, sandbox-free headless run with software WebGL.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
)


def find_chromium() -> str | None:
    """The path of a Chromium (or Chrome) executable on ``PATH``, or None."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(
    html: str | Path,
    png: str | Path,
    *,
    width: int = 1200,
    height: int = 800,
    budget_ms: int = 15000,
    timeout_s: float = 120.0,
    chromium: str | None = None,
) -> Path:
    """Render the page ``html`` at ``width`` x ``height`` px into ``png``; returns its path.

    ``budget_ms`` is the virtual time the page gets to load its meshes.  Render
    pages that hold still (``write_html(..., at_time=...)`` or ``autoplay=False``):
    while an animation plays, Chromium renders frame after frame in software and its
    virtual clock can stall.  Raises ViewerError when no Chromium is found or it fails.
    """
    exe = chromium or find_chromium()
    if exe is None:
        raise ViewerError(
            f"no Chromium found (tried {', '.join(CHROMIUM_NAMES)}); on Debian: "
            f"apt-get install chromium"
        )
    html, png = Path(html).resolve(), Path(png).resolve()
    if png.exists():
        png.unlink()
    with tempfile.TemporaryDirectory(prefix="deplan-chromium-") as profile:
        command = [
            exe,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={width},{height}",
            f"--virtual-time-budget={budget_ms}",
            f"--screenshot={png}",
            html.as_uri(),
        ]
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            raise ViewerError(f"chromium did not finish {html.name} in {timeout_s:.0f} s") from None
    if done.returncode != 0 or not png.is_file():
        lines = [x for x in done.stderr.splitlines() if x.strip()]
        reason = lines[-1] if lines else f"exit status {done.returncode}"
        raise ViewerError(f"chromium could not render {html.name}: {reason}")
    return png
