"""Figures of the geometry stage: airfoil outlines overlaid at equal axis scale."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from airfoil_tool.plots.layout import Margins

#: height of one legend row below the outlines [inch]; the figure grows with the legend
LEGEND_ROW_IN = 0.18
#: margins of the outlines figure (the legend's height is added to the bottom one): y tick labels
#: of up to 5 characters and the y label on the left, the x tick labels and label below, the title
OUTLINES_MARGINS = Margins(left_in=0.8, right_in=0.1, bottom_in=0.55, top_in=0.32)


def plot_outlines(foils: Sequence, path, labels: Sequence[str] | None = None, camber: bool = True,
                  title: str | None = None, dpi: int = 150, force: bool = False) -> Path:
    """Draw the outlines of ``foils`` (chord frame, x/c and y/c) on one equal-scale axis.

    Camber lines (mean of upper and lower surface at the same x) are dashed in the same
    colour. The format follows the extension of ``path`` (png/svg/pdf; otherwise an
    InputError naming the field ``path``, raised before drawing); the file is written
    atomically and an existing one is replaced only with ``force``. Returns ``path``.
    """
    import dataclasses

    from airfoil_tool.plots.figures import check_figure_path, save_figure
    from airfoil_tool.plots.layout import fixed_subplots, legend_size_in, set_margins

    check_figure_path(path, force)
    import matplotlib

    matplotlib.use("Agg")
    import numpy as np

    labels = list(labels) if labels is not None else [f.name for f in foils]
    ncol = 1 if len(foils) <= 8 else 2
    rows = -(-len(foils) // ncol)
    m = OUTLINES_MARGINS
    fig, ax = fixed_subplots(figsize=(10, 3.0 + LEGEND_ROW_IN * rows), margins=m)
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
    foot_in = 0.05
    legend = fig.legend(loc="lower center", bbox_to_anchor=(0.5, foot_in / fig.get_size_inches()[1]),
                        fontsize=8, ncol=ncol, frameon=False)
    if title:
        ax.set_title(title)
    else:
        m = dataclasses.replace(m, top_in=0.15)
    set_margins(fig, dataclasses.replace(m, bottom_in=m.bottom_in + foot_in + legend_size_in(fig, legend)[1]))
    return save_figure(fig, path, force=force, dpi=dpi)
