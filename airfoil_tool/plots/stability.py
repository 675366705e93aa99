"""Root locus of the spinning vehicle's attitude loop against the spin rate."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_root_locus(points, report, path, *, force: bool = False) -> Path:
    """Left: real part of every attitude eigenvalue [1/s] against the spin rate [rad/s], the trim and
    the spin limit marked. Right: the eigenvalues in the complex plane, coloured by spin rate."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.figures import check_figure_path, save_figure

    check_figure_path(path, force)
    w = np.array([p.omega_rad_s for p in points])
    re = np.array([[m.re for m in p.modes] for p in points])
    im = np.array([[m.im for m in p.modes] for p in points])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.6))
    for k in range(re.shape[1]):
        a1.plot(w, re[:, k], ".", ms=2.5, color="#1f4e79")
    a1.axhline(0.0, color="k", lw=0.8)
    slow = np.sort(re, axis=1)[:, -4:]               # the four slowest modes: the ones that matter
    a1.set_ylim(max(float(slow.min()) * 1.1, -60.0), max(2.0, float(re.max()) + 1.0))
    a1.axvline(report.omega_rad_s, color="#38761d", ls="--", lw=1, label=f"trim {report.omega_rad_s:.3g} rad/s")
    if np.isfinite(report.spin_limit_rad_s) and report.spin_limit_rad_s <= w[-1]:
        a1.axvline(report.spin_limit_rad_s, color="#cc0000", lw=1.2,
                   label=f"spin limit {report.spin_limit_rad_s:.3g} rad/s")
    a1.set_xlabel("spin rate [rad/s]")
    a1.set_ylabel("Re(lambda) [1/s]")
    a1.legend(fontsize=8, frameon=False)
    a1.grid(alpha=0.3)
    sc = a2.scatter(re.ravel(), im.ravel(), c=np.repeat(w, re.shape[1]), s=5, cmap="viridis")
    a2.axvline(0.0, color="k", lw=0.8)
    a2.set_xlabel("Re(lambda) [1/s]")
    a2.set_ylabel("Im(lambda) [rad/s]")
    a2.grid(alpha=0.3)
    fig.colorbar(sc, ax=a2, label="spin rate [rad/s]")
    L = report.loop
    fig.suptitle(f"{report.vehicle}: attitude modes against the spin rate (motor lag {L.tau_m_s:g} s, "
                 f"delay {L.delay_s:g} s)", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path, force=force)
