"""The colours every figure and recording shares, so a category, a cluster or a link reads the same
everywhere (RGB 0-255)."""

from __future__ import annotations

LINK_COLORS = {"trunk": (90, 110, 160), "thigh": (70, 150, 200), "shank": (70, 180, 160), "foot": (200, 170, 60)}
TAUT, SLACK = (255, 120, 20), (150, 150, 150)
CATEGORY_COLORS = {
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
CLUSTER_COLORS = ((230, 25, 75), (60, 180, 75), (0, 130, 200), (245, 130, 48), (145, 30, 180),
                  (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212), (0, 128, 128))
CLUSTER_COLOR_NAMES = ("crimson", "green", "blue", "orange", "purple", "cyan", "magenta", "lime", "pink", "teal")
