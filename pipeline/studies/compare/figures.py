"""Where two engines' outcomes disagree over the design space."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from pipeline.outputs.figures.canvas import save


def disagreement_plot(path: Path, tables: dict, reference: str, dt: float) -> None:
    """Per pulley plane, how many designs' outcome differs between `reference` and each other engine."""
    others = [e for (e, d) in tables if d == dt and e != reference]
    fig = Figure(figsize=(11, 4.5 * max(1, len(others))))
    axes = fig.subplots(max(1, len(others)), 2, squeeze=False)
    base = tables[(reference, dt)]
    for row, other in enumerate(others):
        m = base.merge(tables[(other, dt)], on="design_id", suffixes=("", "_o"))
        differ = m[m["category"] != m["category_o"]]
        for ax, (x, y) in zip(axes[row], [("x_h", "y_h"), ("x_k", "y_k")], strict=True):
            counts = differ.groupby([x, y]).size().reset_index(name="n")
            sc = ax.scatter(counts[x], counts[y], c=counts["n"], s=25, cmap="magma_r")
            fig.colorbar(sc, ax=ax, label="designs whose outcome differs")
            ax.set(xlabel=f"{x} [mm]", ylabel=f"{y} [mm]", title=f"{reference} vs {other}, dt {dt * 1e3:g} ms")
    save(fig, path, dpi=100)
