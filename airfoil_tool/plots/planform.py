"""Planform figures: the dimensioned top view of one wing, its angles against radius, a 3-D render.

Paper Fig. "Wing planform (all dimensions in mm)". The top view is drawn in the wing frame of
:mod:`airfoil_tool.loft`: radius along the horizontal axis, the quarter-chord line straight,
leading edge up (the direction of motion). Each run of stations with one foil is filled in that
foil's colour (:func:`airfoil_tool.plots.palette.foil_color`, the same in every figure) and named
in the legend; the paper's transition region is hatched and named in the legend too. Chord
labels are thinned so that no two overlap (every chord is in ``wing.csv``).

The angle panel shows what each station is built and flies with: the pitch (alpha* + phi where
the station holds alpha*; held at the twist-limited stations, shaded), the design alpha*, the
angle of attack the built wing meets at the design spin rate (``alpha_built_deg``) and the
inflow angle it meets (pitch - alpha as built).

:func:`render_mesh` draws a :class:`~airfoil_tool.loft.WingMesh` as a shaded orthographic view:
faces turned away from the viewer are dropped and every pixel keeps the nearest of the rest
(a z-buffer), so no back face shows through. Files go through
:func:`airfoil_tool.plots.figures.save_figure` (format by extension, atomic, no overwrite without
``force``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from airfoil_tool.plots.layout import Margins, set_margins

#: at most this many chord labels on the top view (more stations are labelled in wing.csv)
MAX_CHORD_LABELS = 9

#: margins of the planform figure (the bottom one is set by the legends: :func:`_fit_legends_below`):
#: tick labels of up to 5 characters and the y label left of each panel, two-line titles above
PLANFORM_MARGINS = Margins(left_in=0.85, right_in=0.25, bottom_in=1.6, top_in=0.62, wspace_in=0.9)
#: margins of the render (axes off): the title above, the root and tip labels below the picture
RENDER_MARGINS = Margins(left_in=0.1, right_in=0.1, bottom_in=0.25, top_in=0.4)
#: width [inch] and resolution [dots per inch] of the render: the picture is rastered at the
#: pixel width its axes take in the file, so it is drawn pixel for pixel (no resampling)
RENDER_WIDTH_IN = 6.5
RENDER_DPI = 150
#: the legends hang this fraction of their panel's height below it (under the two-line x label)
LEGEND_DROP = 0.11


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def label_stations(r_mm: np.ndarray, priority: list[int], min_gap_mm: float,
                   max_labels: int = MAX_CHORD_LABELS) -> list[int]:
    """Indices of the stations to label: taken in ``priority`` order, each at least
    ``min_gap_mm`` from every one taken before, at most ``max_labels``; returned sorted by r."""
    out: list[int] = []
    for i in priority:
        if len(out) >= max_labels:
            break
        if i in out:
            continue
        if all(abs(r_mm[i] - r_mm[j]) >= min_gap_mm for j in out):
            out.append(i)
    return sorted(out, key=lambda i: r_mm[i])


def _chord_label_order(r_mm: np.ndarray, law_r_mm) -> list[int]:
    """Ends first, then the stations nearest the chord law's nodes, then evenly spread ones."""
    n = r_mm.size
    order = [0, n - 1]
    order += [int(np.argmin(np.abs(r_mm - x))) for x in law_r_mm]
    for k in (2, 4, 8, 16):
        order += [int(round(j * (n - 1) / k)) for j in range(1, k)]
    return order


def _runs(foils: list[str]) -> list[tuple[int, int, str]]:
    """(first, last, foil) of every run of equal consecutive foils."""
    out, start = [], 0
    for i in range(1, len(foils) + 1):
        if i == len(foils) or foils[i] != foils[start]:
            out.append((start, i - 1, foils[start]))
            start = i
    return out


def plot_planform(pf, path, force: bool = False, transition_m=None) -> Path:
    """Top view of one wing (foil regions, transition region, thinned chord labels, overall
    dimensions, in mm) above the angles of every station [deg] against r [mm]."""
    from matplotlib.patches import Patch

    from airfoil_tool.planform import TRANSITION_REGION_M
    from airfoil_tool.plots.figures import check_figure_path, save_figure
    from airfoil_tool.plots.layout import fixed_subplots
    from airfoil_tool.plots.palette import foil_color

    check_figure_path(path, force)
    plt = _pyplot()
    t = pf.table
    r = np.asarray(t["r_m"], dtype=float) * 1000.0
    c = np.asarray(t["chord_m"], dtype=float) * 1000.0
    foils = [str(f) for f in t["foil"]]
    inp = pf.inputs
    r0, r1 = inp["r_root_m"] * 1000.0, inp["r_tip_m"] * 1000.0
    law = inp["chord_law"]
    law_r = np.asarray(law["r_m"], float) * 1000.0
    law_c = np.asarray(law["chord_m"], float) * 1000.0
    inside = law_r[(law_r >= r0 - 1e-6) & (law_r <= r1 + 1e-6)]
    rn = np.unique(np.concatenate([r, inside, [r0, r1]]))
    cn = np.interp(rn, law_r, law_c) if law_r.size > 1 else np.interp(rn, r, c)
    le, te = 0.25 * cn, -0.75 * cn
    cmax = float(cn.max())

    fig, (ax, ax2) = fixed_subplots(1, 2, figsize=(14.0, 7.4), gridspec_kw={"width_ratios": [1.0, 1.35]},
                                    margins=PLANFORM_MARGINS)
    handles = []

    # foil regions: each run of equal foils from half-way to its neighbours
    runs = _runs(foils)
    edges = np.concatenate([[r0], 0.5 * (r[1:] + r[:-1]), [r1]])
    seen: dict[str, bool] = {}
    for a, b, f in runs:
        x0, x1 = edges[a], edges[b + 1]
        xs = np.unique(np.concatenate([[x0, x1], rn[(rn > x0) & (rn < x1)]]))
        cs = np.interp(xs, rn, cn)
        ax.fill_between(xs, -0.75 * cs, 0.25 * cs, color=foil_color(f), alpha=0.35, lw=0, zorder=1)
        if f not in seen:
            seen[f] = True
            n_f = sum(1 for x in foils if x == f)
            handles.append(Patch(color=foil_color(f), alpha=0.5, label=f"{f} ({n_f} station{'s' * (n_f > 1)})"))
    tr = transition_m if transition_m is not None else TRANSITION_REGION_M
    if tr is not None and tr[1] * 1000 > r0 and tr[0] * 1000 < r1:
        a, b = max(tr[0] * 1000, r0), min(tr[1] * 1000, r1)
        ax.axvspan(a, b, facecolor="none", edgecolor="0.45", hatch="///", lw=0, zorder=2)
        handles.append(Patch(facecolor="white", edgecolor="0.45", hatch="///",
                             label=f"transition region {a:.0f}-{b:.0f} (paper: not meant to lift)"))
    ax.plot(rn, le, color="#1f2d3d", lw=1.6, zorder=3)
    ax.plot(rn, te, color="#1f2d3d", lw=1.6, zorder=3)
    ax.plot([r0, r0], [te[0], le[0]], color="#1f2d3d", lw=1.6, zorder=3)
    ax.plot([r1, r1], [te[-1], le[-1]], color="#1f2d3d", lw=1.6, zorder=3)
    (qc,) = ax.plot([r0, r1], [0, 0], color="0.35", lw=0.8, ls="--", zorder=3, label="quarter-chord line")
    handles.append(qc)
    if len(r) <= 60:    # one line, broken between the stations
        ax.plot(np.repeat(r, 3), np.column_stack([-0.75 * c, 0.25 * c, np.full(len(r), np.nan)]).ravel(),
                color="0.3", lw=0.5, ls=":", zorder=2)
        handles.append(plt.Line2D([], [], color="0.3", lw=0.5, ls=":", label=f"the {len(r)} stations"))

    # chord labels: thinned so that none overlap
    span = r1 - r0
    pick = label_stations(r, _chord_label_order(r, inside), min_gap_mm=span / (MAX_CHORD_LABELS - 0.5))
    for i in pick:
        y = -0.75 * c[i]
        ax.plot([r[i], r[i]], [y, y - 5], color="k", lw=0.8, zorder=4)
        ax.text(r[i], y - 7, f"{c[i]:.0f}", ha="center", va="top", fontsize=8, zorder=4)
    # overall dimensions
    ytop = 0.25 * cmax + 28
    ax.annotate("", (r0, ytop), (r1, ytop), arrowprops=dict(arrowstyle="<->", lw=0.8))
    ax.text(0.5 * (r0 + r1), ytop + 3, f"span {span:.0f}", ha="center", va="bottom", fontsize=8)
    for x, al in ((r0, "left"), (r1, "right")):
        ax.plot([x, x], [ytop - 4, ytop + 4], color="k", lw=0.8)
        ax.text(x, ytop - 5, f"r = {x:.0f}", ha=al, va="top", fontsize=7.5)
    ax.set_xlabel("radius r [mm]\n" + (f"chord [mm] labelled at {len(pick)} of {len(r)} stations "
                                        "(every station: wing.csv)" if len(pick) < len(r) else
                                        "chord [mm] at every station"), fontsize=9)
    ax.set_ylabel("chordwise x [mm], LE up")
    ax.set_title(f"Wing planform at omega = {inp['omega_rad_s']:.4g} rad/s\n(one of {inp['n_wings']} wings; "
                 "all dimensions in mm)", fontsize=10)
    ax.set_ylim(-0.75 * cmax - 30, ytop + 18)
    ax.set_xlim(r0 - 12, r1 + 12)
    ax.set_aspect("equal", adjustable="box")
    legends = [ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -LEGEND_DROP), fontsize=8,
                         frameon=False, ncol=2, title="foil of each station (J-score choice)", title_fontsize=8)]

    # angles
    lim = np.asarray(t["twist_limited"], dtype=bool) if "twist_limited" in t.columns else np.zeros(len(r), bool)
    a_d = np.asarray(t["alpha_deg"], dtype=float)
    pitch = np.asarray(t["pitch_deg"], dtype=float)
    a_b = np.asarray(t["alpha_built_deg"], dtype=float) if "alpha_built_deg" in t.columns else np.full(len(r), np.nan)
    for a, b, on in _runs([bool(x) for x in lim]):
        if on:
            lo = edges[a] if a > 0 else r0
            hi = edges[b + 1] if b + 1 < len(edges) - 1 else r1
            ax2.axvspan(lo, hi, color="#f3e6c4", lw=0, zorder=0)
    ax2.plot(r, pitch, "o-", ms=3.5, color="#1f2d3d", label="pitch as built (alpha* + phi; held where twist-limited)")
    ax2.plot(r, a_d, "s-", ms=3, color="#c0392b", label="alpha* (design, J-score)")
    if np.isfinite(a_b).any():
        ax2.plot(r, a_b, "D", ms=4, mfc="none", mec="#1f5fa8", mew=1.2,
                 label="alpha as built (what the station meets)")
        ax2.plot(r, pitch - a_b, "^--", ms=3, color="0.45", lw=1,
                 label="inflow phi as built (pitch - alpha)")
    phi_d = np.asarray(t["phi_deg"], dtype=float)
    if lim.any():
        ax2.plot(r[lim], phi_d[lim], "x", ms=5, color="0.45",
                 label="phi that holding alpha* would need")
    if lim.any():
        ax2.plot([], [], color="#f3e6c4", lw=8, label=f"twist-limited ({int(lim.sum())} station{'s' * (int(lim.sum()) > 1)}): pitch held")
    ax2.set_xlabel("radius r [mm]")
    ax2.set_ylabel("angle [deg]")
    ax2.set_xlim(r0 - 12, r1 + 12)
    ax2.grid(alpha=0.3)
    legends.append(ax2.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -LEGEND_DROP), frameon=False,
                              ncol=2))
    tot = pf.totals
    ab = tot.get("as_built") or {}
    ax2.set_title(f"Angles of every station\n({tot['n_wings']} wings: BEM thrust {tot['thrust_N']:.3g} N with "
                  f"alpha* held, {ab.get('thrust_N', tot['thrust_N']):.3g} N as built)", fontsize=10)
    _fit_legends_below(fig, legends)
    return save_figure(fig, path, force=force)


def _fit_legends_below(fig, legends) -> None:
    """Set the bottom margin of the planform figure to fit the taller of ``legends``."""
    import dataclasses

    from airfoil_tool.plots.layout import hung_legend_margin_in, legend_size_in

    m = PLANFORM_MARGINS
    bottom = hung_legend_margin_in(fig, m, "bottom", LEGEND_DROP, legend_size_in(fig, *legends)[1])
    set_margins(fig, dataclasses.replace(m, bottom_in=bottom))


def _view(elev_deg: float, azim_deg: float):
    """Unit vectors (toward the viewer, screen right, screen up) of matplotlib's (elev, azim)."""
    e, a = np.radians(elev_deg), np.radians(azim_deg)
    d = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    up = np.cross(d, right)
    return d, right, up


def shade_raster(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray, view, width_px: int,
                 color=(0.45, 0.62, 0.86), chunk: int = 2_000_000):
    """A z-buffered, Lambert-shaded orthographic raster of a triangle mesh.

    ``view`` is (toward viewer, right, up) of :func:`_view`; ``normals`` are the outward face
    normals. Faces turned away from the viewer are dropped; every pixel centre inside a remaining
    triangle (barycentric coordinates ``l1, l2, l3 >= 0``) takes that triangle's depth, and a pixel
    keeps the nearest one (``np.maximum.at`` on a depth buffer), so the picture is right for any
    face order and any mesh (no painter's-algorithm error). The pixels of a triangle are found row
    by row (scanlines): on the row of pixel centres ``py`` each barycentric coordinate is affine in
    ``px``, ``l = a px + b(py)``, so each ``l >= 0`` bounds ``px`` on one side (or holds on the
    whole row or none of it) and the triangle covers the one run of pixels between the bounds; on
    that run depth and shade are affine in ``px`` too. Shading interpolates area-weighted vertex
    normals across each triangle (smooth, so the facets of the loft do not streak). ``chunk``: at
    most about this many pixels are worked on at once. Returns (RGBA image of ``width_px``
    columns, (x0, x1, y0, y1) extent in mesh units).
    """
    d, right, up = view
    v = np.asarray(vertices, float)
    f = np.asarray(faces)
    n = np.asarray(normals, float)
    area = 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    vn = np.zeros_like(v)
    for k in range(3):
        np.add.at(vn, f[:, k], n * area[:, None])
    vn /= np.maximum(np.linalg.norm(vn, axis=1), 1e-300)[:, None]
    xy = np.stack([v @ right, v @ up], axis=-1)
    depth = v @ d
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    pad = 0.04 * float((hi - lo).max())
    lo, hi = lo - pad, hi + pad
    W = int(width_px)
    scale = W / float(hi[0] - lo[0])
    H = max(1, int(np.ceil((hi[1] - lo[1]) * scale)))
    light = d + 0.6 * up - 0.3 * right
    light /= np.linalg.norm(light)
    lam = vn @ light                                       # per vertex; interpolated below
    P = (xy - lo) * scale                                  # pixel coordinates, y up
    f = f[n @ d > 0]                                       # the faces turned to the viewer
    (ax, ay), (bx, by), (cx, cy) = (P[f[:, k]].T for k in range(3))
    den = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy)
    ok = np.abs(den) > 1e-12
    f, ax, ay, bx, by, cx, cy, den = (q[ok] for q in (f, ax, ay, bx, by, cx, cy, den))
    # the rows of pixel centres each face spans, one run (face, row) per row
    r0 = np.clip(np.ceil(np.minimum(np.minimum(ay, by), cy) - 0.5), 0, H).astype(int)
    r1 = np.clip(np.floor(np.maximum(np.maximum(ay, by), cy) - 0.5), -1, H - 1).astype(int)
    nrow = np.maximum(r1 - r0 + 1, 0)
    face = np.repeat(np.arange(f.shape[0]), nrow)
    py = r0[face] + np.arange(face.size) - np.repeat(np.cumsum(nrow) - nrow, nrow) + 0.5
    ax, ay, bx, by, cx, cy, den = (q[face] for q in (ax, ay, bx, by, cx, cy, den))
    # on the row: l1 = a1 px + b1, l2 = a2 px + b2, l3 = 1 - l1 - l2
    a1, a2 = (by - cy) / den, (cy - ay) / den
    b1 = ((cx - bx) * (py - cy) - (by - cy) * cx) / den
    b2 = ((ax - cx) * (py - cy) - (cy - ay) * cx) / den
    e = -1e-9                                              # a centre on an edge is inside
    lo_x = np.full(face.size, -np.inf)
    hi_x = np.full(face.size, np.inf)
    for a, b in ((a1, b1), (a2, b2), (-(a1 + a2), 1.0 - b1 - b2)):
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (e - b) / a                                # a l >= e bounds px below (a > 0) or above
        lo_x = np.where(a > 0, np.maximum(lo_x, x), lo_x)
        hi_x = np.where(a < 0, np.minimum(hi_x, x), hi_x)
        hi_x = np.where((a == 0) & (b < e), -np.inf, hi_x)
    i0 = np.clip(np.ceil(lo_x - 0.5), 0, W).astype(int)   # pixel columns i0 ... i1 of each run
    i1 = np.clip(np.floor(hi_x - 0.5), -1, W - 1).astype(int)
    count = np.maximum(i1 - i0 + 1, 0)
    keep = count > 0
    face, py, a1, a2, b1, b2, i0, count = (q[keep] for q in (face, py, a1, a2, b1, b2, i0, count))
    # depth and shade on each run: z = z3 + l1 (z1 - z3) + l2 (z2 - z3) = az px + bz, and so the shade
    runs = []
    for val in (depth[f[face]], lam[f[face]]):
        d13, d23 = val[:, 0] - val[:, 2], val[:, 1] - val[:, 2]
        runs += [a1 * d13 + a2 * d23, val[:, 2] + b1 * d13 + b2 * d23]
    az, bz, ac, bc = runs
    base_idx = (H - 1 - py.astype(int)) * W               # the image row of each run, from the top
    zbuf = np.full(H * W, -np.inf)
    cbuf = np.zeros(H * W)
    ends = np.cumsum(count)
    cut = np.searchsorted(ends, np.arange(chunk, int(ends[-1]) if ends.size else 0, chunk), side="right")
    for s0, s1 in zip(np.concatenate([[0], cut]), np.concatenate([cut, [face.size]])):
        if s1 <= s0:
            continue
        cnt = count[s0:s1]
        start = ends[s0:s1] - cnt - (ends[s0] - cnt[0])    # the first pixel of each run in this chunk
        i = np.repeat(i0[s0:s1] - start, cnt) + np.arange(int(cnt.sum()))
        px = i + 0.5
        zs = np.repeat(az[s0:s1], cnt) * px + np.repeat(bz[s0:s1], cnt)
        col = np.repeat(ac[s0:s1], cnt) * px + np.repeat(bc[s0:s1], cnt)
        idx = np.repeat(base_idx[s0:s1], cnt) + i
        np.maximum.at(zbuf, idx, zs)                       # the nearest depth of every pixel
        win = zs >= zbuf[idx]
        cbuf[idx[win]] = col[win]
    hit = np.isfinite(zbuf).reshape(H, W)
    img = np.ones((H, W, 4))
    base = np.asarray(color, float)
    shade = 0.28 + 0.72 * np.clip(cbuf.reshape(H, W), 0.0, 1.0)
    img[..., :3] = np.where(hit[..., None], shade[..., None] * base, 1.0)
    return img, (lo[0], hi[0], lo[1], lo[1] + H / scale)


def render_mesh(mesh, path, force: bool = False, elev: float = 25.0, azim: float = -32.0,
                title: str | None = None) -> Path:
    """Shaded orthographic view of a :class:`~airfoil_tool.loft.WingMesh` (Lambert shading,
    z-buffered raster: :func:`shade_raster`), root and tip named with their radius. The default
    view looks down on the wing from behind its trailing edge, on the root side, so the taper
    and the twist (the pitch steps where the foil changes) both show."""
    from airfoil_tool.plots.figures import check_figure_path, save_figure
    from airfoil_tool.plots.layout import fixed_subplots

    check_figure_path(path, force)
    _pyplot()
    v = np.asarray(mesh.vertices, float)
    view = _view(elev, azim)
    m = RENDER_MARGINS
    width_px = int(round((RENDER_WIDTH_IN - m.left_in - m.right_in) * RENDER_DPI))
    img, ext = shade_raster(v, mesh.faces, mesh.face_normals(), view, width_px=width_px)
    fig, ax = fixed_subplots(figsize=(RENDER_WIDTH_IN, RENDER_WIDTH_IN * img.shape[0] / img.shape[1] + 0.9),
                             margins=m)
    ax.imshow(img, extent=ext, interpolation="nearest")     # one image pixel to one file pixel
    ax.set_aspect("equal")
    ax.axis("off")
    _, right, up = view
    u = mesh.units
    y = v[:, 1]
    labels = []
    for sel, what in ((y <= y.min() + 1e-9, "root"), (y >= y.max() - 1e-9, "tip")):
        p = v[sel]
        q = p[np.argmin(p @ up)]              # the section's lowest point on screen
        labels.append(ax.annotate(f"{what}, r = {q[1]:.0f} {u}" if u == "mm" else f"{what}, r = {q[1]:.3g} {u}",
                                  (q @ right, q @ up), xytext=(0, -10), textcoords="offset points",
                                  ha="center", va="top", fontsize=9, color="0.2", annotation_clip=False,
                                  bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.85)))
    ax.set_title(title or f"Wing loft ({u}): seen from above, behind the trailing edge", fontsize=10)
    _keep_inside(fig, ax, labels)
    return save_figure(fig, path, force=force, dpi=RENDER_DPI)


def _keep_inside(fig, ax, labels, pad_in: float = 0.06) -> None:
    """A label centred under its point that would cross the left (right) edge of ``fig`` begins
    (ends) at the point instead; only the labels are measured."""
    ax.apply_aspect()                          # the picture's place in the figure, as drawn
    renderer = fig.canvas.get_renderer()
    pad = pad_in * fig.dpi
    for lb in labels:
        b = lb.get_window_extent(renderer)
        if b.x1 > fig.bbox.x1 - pad:
            lb.set_horizontalalignment("right")
        elif b.x0 < pad:
            lb.set_horizontalalignment("left")
