"""Figure of a trim sweep: spin rate, lift share, motor thrust and the power budget against the
swept quantity (``airfoil trim --sweep ... --plot FILE``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_sweep(rows, name: str, unit: str, path, *, force: bool = False, title: str = "",
               thrust_max_N: float | None = None) -> Path:
    """Four panels against the swept value: spin rate [rad/s]; wing lift / weight [%]; the largest
    motor thrust [N] (with the motor limit); wing, motor and total power [W] with the reduction
    [%] on a second axis. Infeasible points (no equilibrium) are left out, never bridged."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.figures import check_figure_path, save_figure

    check_figure_path(path, force)
    x = np.array([r["value"] for r in rows], float)
    ok = np.array([bool(r["ok"]) for r in rows])

    def col(k):
        return np.where(ok, np.array([r[k] for r in rows], float), np.nan)

    fig, axs = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    label = f"{name} [{unit}]"
    ax = axs[0, 0]
    ax.plot(x, col("omega_rad_s"), "o-", color="#1f4e79")
    ax.set_ylabel("spin rate [rad/s]")
    ax = axs[0, 1]
    ax.plot(x, 100 * col("wing_lift_fraction"), "o-", color="#38761d")
    ax.set_ylabel("wing lift / weight [%]")
    ax = axs[1, 0]
    ax.plot(x, col("thrust_max_motor_N"), "o-", color="#a61c00", label="largest motor thrust")
    if thrust_max_N is not None:
        ax.axhline(thrust_max_N, color="0.4", ls="--", lw=1, label=f"motor limit {thrust_max_N:g} N")
    ax.set_ylabel("thrust [N]")
    ax.legend(fontsize=8, frameon=False)
    ax = axs[1, 1]
    for k, c, lab in (("wing_W", "#38761d", "wing (aero)"), ("yaw_W", "#bf9000", "motor yaw"),
                      ("thrust_W", "#a61c00", "motor thrust"), ("total_W", "#1f4e79", "total")):
        ax.plot(x, col(k), "o-", color=c, label=lab, ms=3)
    ax.set_ylabel("power [W]")
    ax2 = ax.twinx()
    ax2.plot(x, 100 * col("reduction"), "s--", color="0.3", ms=3, label="reduction")
    ax2.set_ylabel("reduction vs motor-only [%]")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, frameon=False, loc="best")
    for a in axs[1]:
        a.set_xlabel(label)
    for a in axs.flat:
        a.grid(alpha=0.3)
    if (~ok).any():
        for a in axs.flat:
            for xi in x[~ok]:
                a.axvline(xi, color="#cc0000", alpha=0.15, lw=4)
        axs[0, 0].text(0.01, 0.02, "shaded: no equilibrium", transform=axs[0, 0].transAxes, fontsize=7,
                       color="#cc0000")
    fig.suptitle(title or f"Trim against {name}", fontsize=11)
    fig.tight_layout()
    return save_figure(fig, path, force=force)
