"""Figures of the geometry stage: airfoil outlines overlaid at equal axis scale."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

#: height of one legend row below the outlines [inch]; the figure grows with the legend
LEGEND_ROW_IN = 0.18


def plot_outlines(foils: Sequence, path, labels: Sequence[str] | None = None, camber: bool = True,
                  title: str | None = None, dpi: int = 150, force: bool = False) -> Path:
    """Draw the outlines of ``foils`` (chord frame, x/c and y/c) on one equal-scale axis.

    Camber lines (mean of upper and lower surface at the same x) are dashed in the same
    colour. The format follows the extension of ``path`` (png/svg/pdf; otherwise an
    InputError naming the field ``path``, raised before drawing); the file is written
    atomically and an existing one is replaced only with ``force``. Returns ``path``.
    """
    from airfoil_tool.plots.figures import check_figure_path, save_figure

    check_figure_path(path, force)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    labels = list(labels) if labels is not None else [f.name for f in foils]
    ncol = 1 if len(foils) <= 8 else 2
    rows = -(-len(foils) // ncol)
    fig, ax = plt.subplots(figsize=(10, 3.0 + LEGEND_ROW_IN * rows), layout="constrained")
    xs = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, 201)))
    for i, (f, lab) in enumerate(zip(foils, labels)):
        color = f"C{i % 10}"
        cf = f._chord_frame
        xy = cf._spline.eval(np.linspace(cf._spline.s[0], cf._spline.s[-1], 1200))
        t, xt = f.max_thickness
        c, xc = f.max_camber
        ax.plot(xy[:, 0], xy[:, 1], color=color, lw=1.4,
                label=f"{lab} (t/c {100 * t:.1f}% at {100 * xt:.0f}%, camber {100 * c:.1f}% at {100 * xc:.0f}%)")
        if camber:
            ax.plot(xs, f.camber(xs), color=color, lw=0.9, ls="--")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x/c [-]")
    ax.set_ylabel("y/c [-]")
    ax.grid(True, lw=0.3, alpha=0.6)
    fig.legend(loc="outside lower center", fontsize=8, ncol=ncol, frameon=False)
    if title:
        ax.set_title(title)
    return save_figure(fig, path, force=force, dpi=dpi)
