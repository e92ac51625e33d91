"""The viewer's colours: the scene's palette and its ``0xRRGGBB`` form for meshcat."""

from __future__ import annotations

from dataclasses import dataclass

RGB = tuple[float, float, float]


@dataclass(frozen=True)
class Palette:
    """Colours of the scene (RGB in [0, 1])."""

    robot: RGB = (0.30, 0.42, 0.62)
    obstacle: RGB = (0.96, 0.58, 0.10)
    warning: RGB = (0.86, 0.06, 0.06)
    #: an online run's predicted obstacles (wireframes): a darker obstacle colour
    predicted: RGB = (0.55, 0.30, 0.02)
    goal: RGB = (0.10, 0.72, 0.25)
    path: RGB = (0.55, 0.12, 0.70)
    floor: RGB = (0.62, 0.64, 0.68)
    background_top: RGB = (0.99, 0.99, 0.99)
    background_bottom: RGB = (0.76, 0.79, 0.84)


PALETTE = Palette()


def hex_color(rgb: RGB) -> int:
    """``0xRRGGBB`` of an RGB triple in [0, 1]."""
    r, g, b = (max(0, min(255, round(255 * c))) for c in rgb)
    return (r << 16) | (g << 8) | b
