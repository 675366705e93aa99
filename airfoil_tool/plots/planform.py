"""Planform figures: the dimensioned top view of one wing and pitch/alpha against radius.

Paper Fig. "Wing planform (all dimensions in mm)". The top view is drawn in the wing frame of
:mod:`airfoil_tool.loft`: radius along the horizontal axis, the quarter-chord line straight,
leading edge up (the direction of motion). Also :func:`render_mesh` (a shaded PNG of a
:class:`~airfoil_tool.loft.WingMesh`). Files are written atomically, format by extension.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path, force: bool) -> Path:
    from airfoil_tool.errors import InputError
    from airfoil_tool.fileio import atomic_path

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in ("png", "svg", "pdf"):
        raise InputError(f"'{path}' must end in .png, .svg or .pdf")
    plt = _pyplot()
    try:
        with atomic_path(path, force) as tmp:
            fig.savefig(tmp, format=fmt, dpi=150)
    finally:
        plt.close(fig)
    return path


def plot_planform(pf, path, force: bool = False, transition_m=None) -> Path:
    """Top view (LE/TE, stations with foil and chord, the transition region shaded, dimensions
    in mm) above a panel of pitch, alpha* and phi [deg] against r [mm]."""
    from airfoil_tool.planform import TRANSITION_REGION_M

    plt = _pyplot()
    t = pf.table
    r = t["r_m"].to_numpy() * 1000.0
    c = t["chord_m"].to_numpy() * 1000.0
    inp = pf.inputs
    r0, r1 = inp["r_root_m"] * 1000.0, inp["r_tip_m"] * 1000.0
    # the chord law between the stations (its nodes inside the wing too)
    law = inp["chord_law"]
    rn = np.unique(np.concatenate([r, [x * 1000.0 for x in law["r_m"] if r0 - 1e-6 <= x * 1000 <= r1 + 1e-6]]))
    cn = np.interp(rn, np.asarray(law["r_m"]) * 1000.0, np.asarray(law["chord_m"]) * 1000.0)
    le, te = 0.25 * cn, -0.75 * cn

    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(9.0, 8.0), gridspec_kw={"height_ratios": [3, 2]})
    tr = transition_m if transition_m is not None else TRANSITION_REGION_M
    if tr is not None and tr[1] * 1000 > r0 and tr[0] * 1000 < r1:
        a, b = max(tr[0] * 1000, r0), min(tr[1] * 1000, r1)
        ax.axvspan(a, b, color="0.88", zorder=0)
        ax.text(0.5 * (a + b), -0.75 * cn.max() - 22, "transition", ha="center", va="bottom", fontsize=7,
                color="0.35")
    ax.fill_between(rn, te, le, color="#cfe2f3", zorder=1)
    ax.plot(rn, le, color="#1f4e79", lw=1.8, label="leading edge")
    ax.plot(rn, te, color="#a61c00", lw=1.8, label="trailing edge")
    ax.plot([rn[0], rn[-1]], [0, 0], color="0.4", lw=0.8, ls="--", label="quarter chord")
    ax.plot([rn[0], rn[0]], [te[0], le[0]], color="k", lw=1.2)
    ax.plot([rn[-1], rn[-1]], [te[-1], le[-1]], color="k", lw=1.2)
    foils = list(t["foil"])
    for ri, ci, f in zip(r, c, foils):
        ax.plot([ri, ri], [-0.75 * ci, 0.25 * ci], color="0.3", lw=0.7, ls=":")
        ax.annotate(f"{ci:.0f}", (ri, -0.75 * ci), xytext=(0, -11), textcoords="offset points",
                    ha="center", fontsize=7)
    # foil labels once per run of equal foils
    start = 0
    for i in range(1, len(foils) + 1):
        if i == len(foils) or foils[i] != foils[start]:
            mid = 0.5 * (r[start] + r[i - 1])
            ax.text(mid, -0.2 * c.max(), foils[start], ha="center", fontsize=8, color="#1f4e79")
            start = i
    # overall dimensions
    ytop = 0.25 * cn.max() + 40
    ax.annotate("", (r0, ytop), (r1, ytop), arrowprops=dict(arrowstyle="<->", lw=0.8))
    ax.text(0.5 * (r0 + r1), ytop + 4, f"span {r1 - r0:.0f}", ha="center", va="bottom", fontsize=8)
    ax.text(r0, ytop - 4, f"r = {r0:.0f}", ha="left", va="top", fontsize=7)
    ax.text(r1, ytop - 4, f"r = {r1:.0f}", ha="right", va="top", fontsize=7)
    ax.set_xlabel("radius r [mm]")
    ax.set_ylabel("chordwise position [mm] (LE up)")
    ax.set_title(f"Wing planform at omega = {inp['omega_rad_s']:g} rad/s (all dimensions in mm; "
                 f"chord at each station)", fontsize=10)
    ax.set_ylim(-0.75 * cn.max() - 30, ytop + 25)
    ax.set_xlim(r0 - 15, r1 + 15)
    ax.set_aspect("equal", adjustable="box")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)

    ax2.plot(r, t["pitch_deg"], "o-", label="pitch (alpha* + phi)", color="#1f4e79")
    ax2.plot(r, t["alpha_deg"], "s-", label="alpha*", color="#a61c00")
    ax2.plot(r, t["phi_deg"], "^--", label="inflow angle phi", color="0.45")
    ax2.set_xlabel("radius r [mm]")
    ax2.set_ylabel("angle [deg]")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    tot = pf.totals
    ax2.set_title(f"{tot['n_wings']} wings: BEM thrust {tot['thrust_N']:.3g} N, power {tot['power_W']:.3g} W, "
                  f"mean v_i {tot['mean_v_i_m_s']:.2g} m/s", fontsize=9)
    fig.tight_layout()
    return _save(fig, path, force)


def render_mesh(mesh, path, force: bool = False, elev: float = 25.0, azim: float = -60.0,
                title: str | None = None) -> Path:
    """Shaded 3-D render of a :class:`~airfoil_tool.loft.WingMesh` (matplotlib, Lambert shading)."""
    plt = _pyplot()
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    v = mesh.vertices
    tri = v[mesh.faces]
    n = mesh.face_normals()
    light = np.array([0.3, -0.5, 0.8])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.clip(n @ light, 0, 1)
    base = np.array([0.55, 0.7, 0.9])
    colors = np.clip(shade[:, None] * base[None, :], 0, 1)
    fig = plt.figure(figsize=(8, 6))
    ax = fig.add_subplot(111, projection="3d")
    pc = Poly3DCollection(tri, facecolors=colors, edgecolors="none", linewidths=0)
    ax.add_collection3d(pc)
    lo, hi = v.min(axis=0), v.max(axis=0)
    mid = 0.5 * (lo + hi)
    half = 0.5 * float((hi - lo).max())
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    u = mesh.units
    ax.set_xlabel(f"x [{u}] (LE -x)")
    ax.set_ylabel(f"y = r [{u}]")
    ax.set_zlabel(f"z [{u}]")
    ax.view_init(elev=elev, azim=azim)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path, force)
