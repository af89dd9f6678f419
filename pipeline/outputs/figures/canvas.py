"""Saving a matplotlib figure: `Figure` objects, no pyplot state, so no backend is chosen anywhere; each
file written whole (`pipeline.atomic`)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from pipeline.atomic import atomic_write


def save(fig: Figure, path: Path, dpi: int = 110) -> Path:
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format="png"))
    return path


def pyplot():  # noqa: ANN201 - matplotlib.pyplot, imported on demand
    """matplotlib.pyplot on the Agg backend, for libraries that draw only through it (Optuna's plots):
    figures here are files, never windows."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
