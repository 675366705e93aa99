"""Figures of an optimization: the Pareto front of lift share against total power, the convergence."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_pareto(result, path, *, force: bool = False) -> Path:
    """Every feasible sample and the front (wing lift / weight [%] against total power [W]), with the
    optimized design and the paper's wing marked."""
    from airfoil_tool.plots.figures import check_figure_path, save_figure

    check_figure_path(path, force)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5))
    feas = [e for e in result.evaluations if e.feasible]
    if feas:
        ax.scatter([e.total_W for e in feas], [100 * e.wing_lift_fraction for e in feas], s=10, color="0.7",
                   label="feasible samples")
    front = result.pareto()
    if front:
        ax.plot([e.total_W for e in front], [100 * e.wing_lift_fraction for e in front], "o-", color="#1f4e79",
                ms=4, label="Pareto front")
    for e, c, lab in ((result.reference, "#a61c00", "paper wing"), (result.best, "#38761d", "optimized")):
        if np.isfinite(e.total_W):
            ax.plot(e.total_W, 100 * e.wing_lift_fraction, "*", ms=14, color=c,
                    label=f"{lab}: {100 * e.reduction:.1f} % reduction")
    ax.set_xlabel("total power [W]")
    ax.set_ylabel("wing lift / weight [%]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, frameon=False)
    ax.set_title(f"{result.spec.aero} model: lift share against power at the trim", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path, force=force)


def plot_convergence(result, path, *, force: bool = False) -> Path:
    """The best score per generation (objective plus penalty; lower is better)."""
    from airfoil_tool.plots.figures import check_figure_path, save_figure

    check_figure_path(path, force)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    if result.history:
        g = [h[0] for h in result.history]
        ax.plot(g, [h[1] for h in result.history], "o-", color="#1f4e79", ms=3)
    ax.set_xlabel("generation")
    ax.set_ylabel(f"best score (-{result.spec.objective} + penalty)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path, force=force)
