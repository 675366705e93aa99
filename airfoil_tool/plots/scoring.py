"""Figures of the score stage (paper: "Optimal operating-point performance score as a function of
Reynolds number" and "Airfoil characteristics comparison").

The format follows the file extension (:data:`airfoil_tool.plots.figures.FIGURE_SUFFIXES`), checked
before drawing. Files are written atomically and never overwrite without ``force``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from airfoil_tool.plots.layout import Margins

#: margins of the J* sweep figure (the right one is set by the legend beside the upper panel): y tick
#: labels of up to 5 characters beside the y labels, the tick labels and the Re label below
SWEEP_MARGINS = Margins(left_in=0.75, right_in=2.8, bottom_in=0.55, top_in=0.3, hspace_in=0.18)
#: the legend begins this fraction of the panel width right of the upper panel
LEGEND_GAP = 0.01


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _colors(names: Sequence[str]) -> dict:
    """One colour per foil id, the same in every figure of the toolkit."""
    from airfoil_tool.plots.palette import foil_colors

    return foil_colors(list(names))


def _save(fig, path, force: bool) -> Path:
    from airfoil_tool.plots.figures import save_figure

    return save_figure(fig, path, force=force)


def plot_sweep(results, path, force: bool = False, title: str | None = None) -> Path:
    """J* (top) and alpha* (bottom) against Re for every scored foil; the winner per Re is ringed."""
    import dataclasses

    from airfoil_tool.plots.figures import check_figure_path
    from airfoil_tool.plots.layout import fixed_subplots, hung_legend_margin_in, legend_size_in, set_margins
    from airfoil_tool.scoring import sweep_table

    check_figure_path(path, force)

    _pyplot()
    t = sweep_table(results)
    names = list(dict.fromkeys(t["foil"]))
    col = _colors(names)
    fig, (ax1, ax2) = fixed_subplots(2, 1, figsize=(11, 7.5), sharex=True, margins=SWEEP_MARGINS)
    for n in names:
        g = t[t["foil"] == n].sort_by("re")
        ax1.plot(g["re"], g["J"], "o-", ms=4, color=col[n], label=n)
        ax2.plot(g["re"], g["alpha_deg"], "o-", ms=4, color=col[n], label=n)
    win = t[t["rank"] == 1]
    ax1.plot(win["re"], win["J"], "o", ms=11, mfc="none", mec="k", mew=1.2, label="winner")
    opts = results[0].options
    ax1.set_ylabel("J* (optimal operating-point score) [-]")
    ax2.set_ylabel("alpha* [deg]")
    ax2.set_xlabel("Reynolds number Re [-]")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    legend = ax1.legend(ncol=3, fontsize=8, loc="upper left", bbox_to_anchor=(1.0 + LEGEND_GAP, 1.0),
                        frameon=False)
    ax1.set_title(title or f"J* vs Re, per-Re normalization ({opts.header()})", fontsize=8)
    right = hung_legend_margin_in(fig, SWEEP_MARGINS, "right", LEGEND_GAP, legend_size_in(fig, legend)[0])
    set_margins(fig, dataclasses.replace(SWEEP_MARGINS, right_in=right))
    return _save(fig, path, force)


def plot_comparison(ps, result, path, force: bool = False) -> Path:
    """Four panels at one Re: Cl-alpha, Cl/Cd-alpha, Cpmin-alpha and Cl-Cd, alpha* marked (star).

    The curves are the scored points of ``result.points`` (the polars at ``result.re`` inside the
    alpha window).
    """
    from airfoil_tool.plots.figures import check_figure_path

    check_figure_path(path, force)
    plt = _pyplot()
    pts = result.points
    best = result.best.by("foil")
    names = list(best)
    col = _colors(names)
    fig, axs = plt.subplots(2, 2, figsize=(11, 8.5), constrained_layout=True)
    (a_cl, a_e), (a_cp, a_pol) = axs
    for n in names:
        from airfoil_tool.plots.polars import _break_gaps

        g = pts[pts["foil"] == n].sort_by("alpha_deg")
        b = best[n]
        c = col[n]
        lab = f"{n} (alpha*={b['alpha_deg']:g}, J*={b['J']:.3f})"
        a, cl_, cd_, ld, cp = _break_gaps(g["alpha_deg"], g["cl"], g["cd"], g["cl_cd"],
                                          g["cpmin"])   # never bridge a gap
        a_cl.plot(a, cl_, "-", color=c, label=lab)
        a_cl.plot([b["alpha_deg"]], [b["cl"]], "*", ms=12, color=c, mec="k")
        a_e.plot(a, ld, "-", color=c)
        a_e.plot([b["alpha_deg"]], [b["cl_cd"]], "*", ms=12, color=c, mec="k")
        if np.isfinite(g["cpmin"]).any():
            a_cp.plot(a, cp, "-", color=c)
            a_cp.plot([b["alpha_deg"]], [b["cpmin"]], "*", ms=12, color=c, mec="k")
        a_pol.plot(cd_, cl_, "-", color=c)
        a_pol.plot([b["cd"]], [b["cl"]], "*", ms=12, color=c, mec="k")
    a_cl.set(xlabel="alpha [deg]", ylabel="Cl [-]")
    a_e.set(xlabel="alpha [deg]", ylabel="Cl/Cd [-]")
    a_cp.set(xlabel="alpha [deg]", ylabel="Cp,min [-]")
    a_cp.invert_yaxis()
    a_pol.set(xlabel="Cd [-]", ylabel="Cl [-]")
    for ax in axs.flat:
        ax.grid(True, alpha=0.3)
    fig.legend(*a_cl.get_legend_handles_labels(), fontsize=7, loc="outside lower center",
               ncol=min(3, max(1, len(names))), frameon=False)
    from airfoil_tool.numfmt import format_re

    fig.suptitle(f"Airfoil comparison at Re = {format_re(result.re)} (star = alpha*; {result.options.header()})",
                 fontsize=9)
    return _save(fig, path, force)
