"""A picture of a print job: the pieces cut open along the spar and the joint face.

Left: every piece, exploded along the span, cut by the plane through the spar axis that holds
the span and the root chord (the half on the pressure side kept) and seen from the cut, so the
spar channel shows as a groove running through the joints, with the pin and bolt holes.
Without a spar the cut goes through the root's quarter chord. Right: the joint face of the
first joint (or the root face of a single piece) with its holes, dimensioned in mm.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def render_job(job, path, force: bool = False, gap_mm: float = 40.0, title: str | None = None) -> Path:
    """Draw ``job`` (:class:`~airfoil_tool.fabrication.PrintJob`) into ``path`` (.png/.svg/.pdf)."""
    import trimesh

    from airfoil_tool.fabrication import boolean
    from airfoil_tool.plots.figures import check_figure_path, save_figure
    from airfoil_tool.plots.planform import _pyplot, shade_raster

    check_figure_path(path, force)
    pieces = job.pieces
    T0 = pieces[0].wing_mesh
    # the cutting plane: through the spar axis, holding +Y and the root chord
    loft = job.report["loft"]
    th = math.radians(float(np.interp(pieces[0].r_range_m[0], loft["section_r_m"], loft["section_pitch_deg"])))
    sgn = -1.0 if job.options.mirror else 1.0
    n = np.array([sgn * math.sin(th), 0.0, math.cos(th)])
    a = np.array([job.spar.x_mm, 0.0, job.spar.z_mm]) if job.spar is not None else np.zeros(3)
    size = 4.0 * float(np.max(T0.extents)) + 400.0
    T = np.eye(4)
    T[:3, :3] = _align(np.array([0.0, 0.0, 1.0]), n)
    T[:3, 3] = a - n * size / 2
    big = trimesh.creation.box(extents=[size, size, size], transform=T)   # the half-space n.(p - a) <= 0
    verts, faces = [], []
    off = 0
    for i, p in enumerate(pieces):
        half = boolean.intersection(p.wing_mesh, big)
        v = np.asarray(half.vertices) + np.array([0.0, i * gap_mm, 0.0])
        verts.append(v)
        faces.append(np.asarray(half.faces) + off)
        off += len(v)
    V = np.concatenate(verts)
    F = np.concatenate(faces)
    tri = V[F]
    nr = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nr /= np.maximum(np.linalg.norm(nr, axis=1), 1e-300)[:, None]
    d = n / np.linalg.norm(n)
    right = np.array([0.0, 1.0, 0.0])
    up = np.cross(d, right)
    img, ext = shade_raster(V, F, nr, (d, right, up), width_px=1400)

    plt = _pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13.0, 5.2), gridspec_kw={"width_ratios": [2.3, 1.0]})
    ax.imshow(img, extent=ext, interpolation="antialiased")
    ax.set_aspect("equal")
    ax.axis("off")
    for i, p in enumerate(pieces):
        yc = 0.5 * sum(p.r_range_m) * 1000 + i * gap_mm
        ax.annotate(f"{p.name}\nr = {p.r_range_m[0]:.3f}..{p.r_range_m[1]:.3f} m", (yc, ext[2]), xytext=(0, -4),
                    textcoords="offset points", ha="center", va="top", fontsize=8, color="0.2")
    spar = job.spar
    ax.set_title(title or ("Pieces cut open along the spar channel" + (
        f" ({spar.rod_diameter_mm:g} mm rod, {spar.hole_radius_mm * 2:g} mm hole, r = "
        f"{spar.y0_mm / 1000:.2f}..{spar.y1_mm / 1000:.2f} m)" if spar is not None else "")), fontsize=10)

    # the joint face
    yj = pieces[0].r_range_m[1] * 1000 - 0.05 if len(pieces) > 1 else pieces[0].r_range_m[0] * 1000 + 0.05
    sec = pieces[0].wing_mesh.section(plane_origin=[0, yj, 0], plane_normal=[0, 1, 0])
    loops = sorted((np.asarray(q)[:, [0, 2]] for q in sec.discrete), key=lambda q: -np.ptp(q[:, 0]))
    for k, q in enumerate(loops):
        bx.fill(q[:, 0], q[:, 1], color=(0.45, 0.62, 0.86) if k == 0 else "white",
                ec="0.2", lw=0.6, zorder=1 + k)
    for pin in job.pins:
        if abs(pin.y_mm - yj) < 1.0:
            bx.annotate(f"pin {2 * pin.radius_mm:.2f} mm", (pin.x_mm, pin.z_mm), xytext=(6, -12),
                        textcoords="offset points", fontsize=7)
    if spar is not None and spar.y0_mm < yj < spar.y1_mm:
        bx.annotate(f"spar {2 * spar.hole_radius_mm:.2f} mm", (spar.x_mm, spar.z_mm), xytext=(6, 8),
                    textcoords="offset points", fontsize=7)
    bx.set_aspect("equal")
    bx.set_xlabel("x [mm] (wing frame)")
    bx.set_ylabel("z [mm]")
    bx.set_title(f"{'joint' if len(pieces) > 1 else 'root'} face at r = {yj / 1000:.3f} m", fontsize=10)
    bx.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path, force=force)


def _align(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The rotation taking unit vector ``u`` to unit vector ``v``."""
    u = u / np.linalg.norm(u)
    v = v / np.linalg.norm(v)
    w = np.cross(u, v)
    c = float(u @ v)
    if np.linalg.norm(w) < 1e-12:
        return np.eye(3) if c > 0 else -np.eye(3)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)
