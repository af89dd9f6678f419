"""The colours every figure and recording shares, so a category, a cluster or a link reads the same
everywhere (RGB 0-255). Cluster colours are hues the categories do not use: a cluster is never mistaken
for an outcome (tests/test_plots.py measures the distance)."""

from __future__ import annotations

RGB = tuple[int, int, int]

LINK_COLORS: dict[str, RGB] = {"trunk": (90, 110, 160), "thigh": (70, 150, 200), "shank": (70, 180, 160),
                               "foot": (200, 170, 60)}
TAUT: RGB = (255, 120, 20)
SLACK: RGB = (150, 150, 150)
CATEGORY_COLORS: dict[str, RGB] = {
    "degenerate_geometry": (60, 60, 60),
    "unstable": (220, 30, 30),
    "no_liftoff": (160, 160, 160),
    "too_low": (60, 110, 220),
    "fell": (240, 140, 30),
    "unfinished": (160, 80, 200),
    "success": (40, 180, 70),
}
CATEGORY_COLOR_NAMES = {"degenerate_geometry": "dark grey", "unstable": "red", "no_liftoff": "light grey",
                        "too_low": "blue", "fell": "orange", "unfinished": "purple", "success": "green"}
CLUSTER_COLORS: tuple[RGB, ...] = ((220, 0, 160), (0, 200, 215), (130, 75, 20), (140, 140, 0), (255, 150, 200),
                                   (20, 30, 110), (120, 0, 40), (170, 240, 0), (120, 200, 255), (0, 120, 120))
CLUSTER_COLOR_NAMES = ("magenta", "cyan", "brown", "olive", "pink", "navy", "maroon", "lime", "sky blue", "teal")
PAPER_MEAN: RGB = (255, 200, 0)  # gold: the paper's Table 2 means, stars in figures, labelled dots in recordings


def cluster_color(label: int) -> RGB:
    """Cluster `label` (1, 2, ...)'s colour; the palette repeats after ten clusters."""
    return CLUSTER_COLORS[(int(label) - 1) % len(CLUSTER_COLORS)]


def cluster_color_name(label: int) -> str:
    return CLUSTER_COLOR_NAMES[(int(label) - 1) % len(CLUSTER_COLORS)]


def unit(rgb: RGB) -> tuple[float, float, float]:
    """matplotlib's 0-1 form of an RGB colour."""
    r, g, b = rgb
    return r / 255, g / 255, b / 255


LINK_SHADES = (0.55, 0.8, 1.0, 1.45)  # trunk, thigh, shank, foot: darker (< 1) or lighter (> 1) than the colour


def shades(rgb: RGB) -> dict[str, RGB]:
    """One colour in a distinguishable shade per link (trunk darkest, foot lightest): a robot drawn in its
    outcome's colour whose links still read apart."""
    def shade(f: float) -> RGB:
        if f <= 1:
            return tuple(round(c * f) for c in rgb)
        return tuple(round(c + (255 - c) * (f - 1)) for c in rgb)
    return {name: shade(f) for name, f in zip(("trunk", "thigh", "shank", "foot"), LINK_SHADES, strict=True)}
