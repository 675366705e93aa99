"""Polar plots: Cl-alpha, Cl-Cd, Cl/Cd-alpha and Cp,min-alpha at one Reynolds number.

Each foil keeps its colour of every figure (:func:`airfoil_tool.plots.palette.foil_color`); a
line never bridges a gap of non-converged points (:func:`_break_gaps`); the Cp,min axis points
down (suction up), as pressure plots are read.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from airfoil_tool.fileio import atomic_path
from airfoil_tool.plots.layout import Margins

#: margins of the polar figure: y tick labels of up to 6 characters beside the y labels, the upper
#: row's alpha / Cd labels and the lower row's titles between the rows
POLARS_MARGINS = Margins(left_in=0.9, right_in=0.2, bottom_in=0.6, top_in=0.7, wspace_in=0.9, hspace_in=0.85)


def _break_gaps(a: np.ndarray, *ys: np.ndarray):
    """Insert NaN between points whose alpha spacing exceeds 1.5 x the median step, so that
    lines are not drawn across non-converged gaps (the interpolation rule of PolarSet.at)."""
    if len(a) < 3:
        return (a, *ys)
    d = np.diff(a)
    cut = np.nonzero(d > 1.5 * np.median(d) * (1 + 1e-9))[0] + 1
    if not len(cut):
        return (a, *ys)
    return tuple(np.insert(np.asarray(v, float), cut, np.nan) for v in (a, *ys))


def plot_polars(ps, re: float, path: str | Path, foils: Sequence[str] | None = None,
                force: bool = False, title: str | None = None,
                marks: Mapping[str, float] | None = None) -> Path:
    """Write a 2x2 figure of the polars of ``foils`` (default: all) at Reynolds number ``re``.

    Each foil's curve is :meth:`PolarSet.at_re` (linear in Re between the bracketing polars,
    clamped with a warning outside the range). Panels: Cl vs alpha [deg], Cl vs Cd,
    Cl/Cd vs alpha [deg], Cp,min vs alpha [deg] (foils without Cp,min are left out of that
    panel). ``marks``: foil -> alpha [deg] to mark with a star on every panel (e.g. alpha*).
    The format follows the suffix of ``path`` (.png, .pdf, .svg). Atomic write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.figures import write_figure
    from airfoil_tool.plots.layout import fig_y, fixed_subplots
    from airfoil_tool.plots.palette import foil_color

    names = [ps.resolve(f, option="--foils") for f in foils] if foils else list(ps.foils)
    names = [n for n in names if ps.polars_for(n)] if not foils else names
    fig, axs = fixed_subplots(2, 2, figsize=(11, 8.5), margins=POLARS_MARGINS)
    (a_cl, a_polar), (a_ratio, a_cp) = axs
    any_cp = False
    for n in names:
        p = ps.at_re(n, re)
        d = p.data
        a = np.asarray(d["alpha_deg"])
        cl = np.asarray(d["cl"])
        cd = np.asarray(d["cd"])
        ratio = p.values("cl_cd")
        cp = np.asarray(d["cpmin"])
        raw = (a, cl, cd, ratio, cp)
        a, cl, cd, ratio, cp = _break_gaps(a, cl, cd, ratio, cp)
        label = n if p.re == re else f"{n} (Re {p.re:.0f})"
        col = foil_color(n)
        if marks and n in marks:
            label += f", alpha* {marks[n]:g} deg"
        a_cl.plot(a, cl, ".-", ms=3, color=col, label=label)
        a_polar.plot(cd, cl, ".-", ms=3, color=col)
        a_ratio.plot(a, ratio, ".-", ms=3, color=col)
        if np.isfinite(cp).any():
            any_cp = True
            a_cp.plot(a, cp, ".-", ms=3, color=col)
        if marks and n in marks:
            ra, rcl, rcd, rratio, rcp = (np.asarray(v, float) for v in raw)
            j = int(np.argmin(np.abs(ra - marks[n])))
            star = dict(marker="*", ms=12, color=col, mec="k", mew=0.6, ls="none", zorder=5)
            a_cl.plot([ra[j]], [rcl[j]], **star)
            a_polar.plot([rcd[j]], [rcl[j]], **star)
            a_ratio.plot([ra[j]], [rratio[j]], **star)
            if np.isfinite(rcp[j]):
                a_cp.plot([ra[j]], [rcp[j]], **star)
    a_cl.set(xlabel="alpha [deg]", ylabel="Cl [-]", title="Lift")
    a_polar.set(xlabel="Cd [-]", ylabel="Cl [-]", title="Drag polar")
    a_ratio.set(xlabel="alpha [deg]", ylabel="Cl/Cd [-]", title="Efficiency")
    a_cp.set(xlabel="alpha [deg]", ylabel="Cp,min [-] (axis inverted: suction up)",
             title="Minimum pressure coefficient")
    a_cp.invert_yaxis()
    if not any_cp:
        a_cp.text(0.5, 0.5, "no Cp,min in these polars", ha="center", va="center",
                  transform=a_cp.transAxes)
    for ax in axs.flat:
        ax.grid(True, alpha=0.3)
    a_cl.legend(fontsize=7.5, loc="lower right")
    fig.suptitle(title or f"Polars at Re = {re:.0f}", y=fig_y(fig, 0.15), va="top")
    p = Path(path)
    try:
        with atomic_path(p, force) as tmp:
            write_figure(fig, tmp, p.suffix, dpi=120)
    finally:
        plt.close(fig)
    return p
