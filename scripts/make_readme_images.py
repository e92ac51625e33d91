"""Remake the README's images: viewer screenshots and the figures of ``examples/paper.toml``.

    python scripts/make_readme_images.py [--out docs/images] [--no-ur5]

Plans the example scenarios (seeded, so the same plan every time), writes the
figures with :func:`deplan.plots.write_plots` and renders the offline viewer page
(:func:`deplan.viewer.write_html`, paused at the closest approach to an obstacle,
so the warning colour shows) with headless Chromium (Debian: ``apt-get install
chromium``).  PNGs are re-encoded to stay well under 300 KB each.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from PIL import Image

import deplan
from deplan.plots import convergence_figure, write_plots
from deplan.viewer import write_html
from deplan.viewer.screenshot import screenshot

ROOT = Path(__file__).resolve().parents[1]
SIZE = (1000, 620)  # px, viewer screenshots
MAX_BYTES = 300_000


def shrink(path: Path) -> int:
    """Re-encode ``path`` as an optimised RGB PNG; its size in bytes."""
    with Image.open(path) as image:
        image = image.convert("RGB")
    image.save(path, format="PNG", optimize=True)
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise SystemExit(f"{path} is {size} bytes, over {MAX_BYTES}")
    return size


def viewer_shot(scenario: deplan.Scenario, plan: deplan.Plan, out: Path, folder: Path) -> None:
    """A screenshot of ``plan``'s offline page, paused at its closest approach."""
    check = plan.path_check
    at = check.time_of_min if check is not None else 0.0
    html = write_html(
        plan,
        folder / f"{out.stem}.html",
        margin=scenario.options.cost.safety_margin,
        at_time=at,
        name=scenario.name or None,
    )
    screenshot(html, out, width=SIZE[0], height=SIZE[1])
    print(f"{out.relative_to(ROOT)}: {shrink(out)} bytes (t = {at:.2f} s)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    parser.add_argument("--no-ur5", action="store_true", help="skip the UR5 screenshot (slow)")
    args = parser.parse_args()
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="deplan-readme-") as tmp:
        folder = Path(tmp)
        scenario = deplan.load_scenario(ROOT / "examples" / "paper.toml")
        margin = scenario.options.cost.safety_margin
        plan = deplan.plan(scenario)
        print(f"paper: {plan.status}, {plan.steps} steps ({plan.method})")
        for name, path in write_plots(plan, folder / "figures", margin=margin).items():
            target = out / f"paper_{name}"
            target.write_bytes(path.read_bytes())
            print(f"{target.relative_to(ROOT)}: {shrink(target)} bytes")
        # the paper's own Fig. 5 (per-waypoint DE convergence) needs its greedy loop
        greedy = deplan.plan(scenario.with_options(method="greedy"))
        target = out / "paper_greedy_fig5_convergence.png"
        convergence_figure(greedy).savefig(target, format="png", metadata={"Software": None})
        print(f"{target.relative_to(ROOT)}: {shrink(target)} bytes")
        viewer_shot(scenario, plan, out / "viewer_paper.png", folder)
        if not args.no_ur5:
            scenario = deplan.load_scenario(ROOT / "examples" / "ur5.toml")
            plan = deplan.plan(scenario)
            print(f"ur5: {plan.status}, {plan.steps} steps")
            viewer_shot(scenario, plan, out / "viewer_ur5.png", folder)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
