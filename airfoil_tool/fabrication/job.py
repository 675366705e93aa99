"""One call from a wing table to print-ready pieces: :func:`fabricate` -> :class:`PrintJob`,
written by :func:`write_print_job`.

Steps (mm, the loft's frame: span +Y, leading edge -X, up +Z):

1. loft the table with the minimum trailing-edge thickness (:func:`airfoil_tool.loft.thicken_te`)
   and the winglet, if any, inside ``r_tip``;
2. place and check the spar channel, the root mount and the joints (where the wing is cut: at
   the largest chord, then into equal parts wherever a piece would be taller than the bed) and
   their alignment pins (:mod:`airfoil_tool.fabrication.features`); check that every piece fits
   the bed in its orientation before any boolean operation;
3. add the tab, cut the channel, the holes and the pin holes (manifold booleans), cut the wing
   into pieces at the joints, hollow each piece if a wall is asked for, mirror for the opposite
   spin direction;
4. stand each piece on the bed (:mod:`airfoil_tool.fabrication.orient`) and report everything:
   origin, units, transforms, features, the measured trailing-edge thickness, the mass
   (:mod:`airfoil_tool.mass`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from airfoil_tool.errors import InputError, SolverError
from airfoil_tool.fabrication.options import FabricationOptions

PRINT_FRAME = ("print frame: millimetres, origin at the bed's front-left corner, +X along the bed's "
               "width, +Y along its depth, +Z up from the bed")
WING_FRAME = ("wing frame: millimetres, origin on the spin axis at the hub, +Y along the span (radius), "
              "leading edge towards -X (+X when mirrored), +Z up (thrust)")
PIECE_FORMATS = ("stl", "obj", "ply", "glb")
JOB_FORMATS = PIECE_FORMATS + ("3mf",)


@dataclass(frozen=True)
class Piece:
    """One printable piece: ``name``, its span ``r_range_m``, the closed mesh in the print frame
    (``mesh``, trimesh, mm) and in the wing frame (``wing_mesh``), its ``volume_mm3`` and
    ``area_mm2``."""

    name: str
    r_range_m: tuple
    mesh: object
    wing_mesh: object
    volume_mm3: float
    area_mm2: float


@dataclass(frozen=True)
class PrintJob:
    """The result of :func:`fabricate`: ``pieces`` (root to tip), their ``placements``
    (:class:`~airfoil_tool.fabrication.orient.Placement`), the ``options``, the ``mass``
    (:class:`~airfoil_tool.mass.WingMass` of one wing, all pieces and the spar), the features
    (``spar``, ``pins``, ``mount``) and ``report`` (JSON-ready)."""

    pieces: tuple
    placements: tuple
    options: FabricationOptions
    mass: object
    spar: object
    pins: tuple
    mount: object
    report: dict


def _joints(sections, opts: FabricationOptions, y_lo: float, y_hi: float) -> list[float]:
    """Cut radii (mm): the options' ``split_r_m``, or at the largest chord and then into equal
    parts of at most the bed's height."""
    if opts.split_r_m is not None:
        cuts = [r * 1000.0 for r in opts.split_r_m]
        for r, y in zip(opts.split_r_m, cuts):
            if not y_lo + 1.0 < y < y_hi - 1.0:
                raise InputError(f"a cut at r = {r:g} m is not inside the wing (r = {y_lo / 1000:g}.."
                                 f"{y_hi / 1000:g} m)", field="split_r_m")
        return cuts
    cuts = []
    straight_end = sections[-1].y_mm
    j = int(np.argmax([s.chord_mm for s in sections]))
    y_star = sections[j].y_mm
    if sections[0].y_mm + 5.0 < y_star < straight_end - 5.0:
        cuts.append(y_star)
    if opts.orientation == "flight":
        return cuts
    H = opts.bed_m[2] * 1000.0 - 0.5
    out = []
    for a, b in zip([y_lo] + cuts, cuts + [y_hi]):
        n = max(1, math.ceil((b - a) / H))
        out += [a + (b - a) * k / n for k in range(1, n)]
        if b != y_hi:
            out.append(b)
    return sorted(out)


def _piece_outline(sections, mesh_v, a, b, last):
    """Vertices that bound a piece spanning ``a..b`` (mm) before any boolean: its rings (the
    winglet's too for the last piece)."""
    from airfoil_tool.fabrication.geometry import dense_sections

    lo, hi = max(a, sections[0].y_mm), min(b, sections[-1].y_mm)
    pts = [np.column_stack([s.xz[:, 0], np.full(len(s.xz), s.y_mm), s.xz[:, 1]])
           for s in dense_sections(sections, lo, hi, per_gap=0)]
    if last:
        pts.append(mesh_v[mesh_v[:, 1] > sections[-1].y_mm])
    return np.concatenate(pts)


def _mirror(tm):
    m = tm.copy()
    m.vertices[:, 0] *= -1.0
    m.invert()
    return m


def fabricate(table, options: FabricationOptions | None = None, *, winglet_m: float | None = None,
              foil_coords=None, points_per_side: int = 61, blend_sections: int = 8,
              material=None) -> PrintJob:
    """Print-ready pieces of the wing ``table`` (columns ``r_m``, ``chord_m``, ``foil``,
    ``pitch_deg``; see :func:`airfoil_tool.loft.loft_table`) for ``options`` (see the module
    docstring). ``material``: :class:`airfoil_tool.mass.PrintMaterial` of the mass model.

    Raises :class:`InputError` naming the option field (and the station) when the wing cannot be
    made so; :class:`~airfoil_tool.errors.EnvironmentProblem` when manifold3d is missing.
    """
    import trimesh

    from airfoil_tool.fabrication import boolean
    from airfoil_tool.fabrication.features import cavity, place_mount, place_pins, place_spar
    from airfoil_tool.fabrication.geometry import cylinder, lofted_sections, slab
    from airfoil_tool.fabrication.orient import place
    from airfoil_tool.loft import loft_table
    from airfoil_tool.mass import SparRod, mesh_mass

    opts = options if options is not None else FabricationOptions()
    boolean.require_backend()
    mesh = loft_table(table, units="mm", winglet_m=winglet_m, te_min_m=opts.te_min_m, foil_coords=foil_coords,
                      points_per_side=points_per_side, blend_sections=blend_sections)
    secs = lofted_sections(mesh)
    r_tip_mm = float(np.max(table["r_m"])) * 1000.0
    spar = place_spar(secs, opts, secs[0].y_mm)
    mount = place_mount(secs, opts, spar)
    y_lo = mount.y_min_mm if mount is not None else secs[0].y_mm
    joints = _joints(secs, opts, y_lo, r_tip_mm)
    pins = place_pins(secs, opts, joints, spar)
    bounds = [y_lo] + joints + [r_tip_mm]
    bed_mm = tuple(b * 1000.0 for b in opts.bed_m)
    margin = opts.bed_margin_m * 1000.0
    chords = np.array([s.chord_mm for s in secs])
    ys = np.array([s.y_mm for s in secs])

    def wide_at_top(a, b):
        from airfoil_tool.fabrication.geometry import section_at

        ca = section_at(secs, max(a, secs[0].y_mm)).chord_mm
        cb = section_at(secs, min(b, secs[-1].y_mm)).chord_mm
        return cb > ca

    # every piece must fit before the booleans are run
    for i, (a, b) in enumerate(zip(bounds, bounds[1:])):
        last = i == len(bounds) - 2
        v = _piece_outline(secs, mesh.vertices, a, b, last)
        if opts.mirror:
            v = v * np.array([-1.0, 1.0, 1.0])
        pl = place(v, np.zeros((0, 3), dtype=np.int64), opts.orientation, a, b, wide_at_top(a, b), bed_mm, margin)
        if pl.fits:
            continue
        inside = (ys >= a) & (ys <= b)
        j = int(np.argmax(np.where(inside, chords, -1))) if inside.any() else 0
        name = _piece_name(opts, i)
        what = (f"piece {name} (r = {max(a, secs[0].y_mm) / 1000:.3f}..{b / 1000:.3f} m) standing on its "
                f"{pl.stands_on}" if opts.orientation != "flight" else f"piece {name} in the flight frame")
        if pl.height_mm > bed_mm[2] and opts.split_r_m is not None:
            raise InputError(f"{what} is {pl.height_mm:.0f} mm tall, more than the bed's {bed_mm[2]:g} mm; "
                             "cut it shorter", field="split_r_m")
        raise InputError(
            f"a {bed_mm[0]:g} x {bed_mm[1]:g} x {bed_mm[2]:g} mm bed (less its {margin:g} mm margin) is smaller than "
            f"{what}: its smallest footprint is {pl.footprint_mm[0]:.0f} x {pl.footprint_mm[1]:.0f} mm "
            f"(turned {pl.turn_deg:g} deg), {pl.height_mm:.0f} mm tall, set by the section at station "
            f"r = {secs[j].r_m:.3f} m ({secs[j].chord_mm:.0f} mm chord)", field="bed_m")

    part = mesh.to_trimesh()
    if mount is not None and mount.add:
        part = boolean.union([part, *mount.add])
    cuts = ([spar.solid()] if spar is not None else []) + [p.solid() for p in pins] + \
        (list(mount.cut) if mount is not None else [])
    part = boolean.difference(part, cuts)
    size = 4.0 * float(np.max(np.ptp(mesh.vertices, axis=0))) + 100.0
    wall = opts.wall_m * 1000.0 if opts.wall_m is not None else None
    pieces, placements = [], []
    for i, (a, b) in enumerate(zip(bounds, bounds[1:])):
        first, last = i == 0, i == len(bounds) - 2
        lo = a - 5.0 if first else a
        hi = b + 5.0 if last else b
        pc = boolean.intersection(part, slab(lo, hi, size))
        if wall is not None:
            up = opts.orientation != "flight" and not (opts.orientation == "auto" and wide_at_top(a, b))
            pc = _hollow(pc, secs, opts, spar, a, b, first, last, wall, up, cavity, cylinder, boolean)
        if opts.mirror:
            pc = _mirror(pc)
        name = _piece_name(opts, i)
        _check_piece(pc, name)
        pl = place(np.asarray(pc.vertices), np.asarray(pc.faces), opts.orientation, a, b, wide_at_top(a, b),
                   bed_mm, margin)
        placed = pc.copy()
        placed.apply_transform(pl.transform)
        pieces.append(Piece(name, (max(a, secs[0].y_mm) / 1000, b / 1000), placed, pc, float(pc.volume),
                            float(pc.area)))
        placements.append(pl)
    if opts.mirror:
        spar, pins, mount = _mirror_features(spar, pins, mount)
    rod = None
    if spar is not None:
        rod = SparRod(opts.spar_diameter_m, (spar.y1_mm - spar.y0_mm) / 1000.0, opts.spar_density_kg_m3)
    mass = mesh_mass([p.wing_mesh for p in pieces], "mm", material, rod)
    report = _report(opts, mesh, secs, spar, pins, mount, pieces, placements, mass, winglet_m, trimesh)
    return PrintJob(tuple(pieces), tuple(placements), opts, mass, spar, tuple(pins), mount, report)


def _mirror_features(spar, pins, mount):
    """The features in the mirrored wing's frame (x -> -x)."""
    from dataclasses import replace

    def flip(v):
        return [-v[0], *v[1:]]

    spar = replace(spar, x_mm=-spar.x_mm) if spar is not None else None
    pins = [replace(p, x_mm=-p.x_mm) for p in pins]
    if mount is not None:
        info = dict(mount.info, axis=flip(mount.info["axis"]),
                    holes=[dict(h, center_mm=flip(h["center_mm"])) for h in mount.info["holes"]])
        mount = replace(mount, info=info, add=tuple(_mirror(m) for m in mount.add),
                        cut=tuple(_mirror(m) for m in mount.cut))
    return spar, pins, mount


def _piece_name(opts, i: int) -> str:
    return f"{opts.name}{'-mirrored' if opts.mirror else ''}-{i + 1}"


def _hollow(pc, secs, opts, spar, a, b, first, last, wall, up, cavity, cylinder, boolean):
    """The piece ``pc`` (spanning a..b mm) with its inside taken out but for a ``wall``-thick
    shell, solid bulkheads at both ends (deep enough for the pin holes at a joint, the bolt holes
    at the root) and a tube of ``min_wall_m`` around the spar channel; ``up``: the piece prints
    with +Y up (the cavity is kept printable in that direction)."""
    w_min = opts.min_wall_m * 1000.0
    joint_bulk = opts.pin_depth_m * 1000.0 + w_min
    root_bulk = wall
    if opts.mount == "bolts":
        root_bulk = opts.bolt_inset_m * 1000.0 + opts.bolt_diameter_m * 500.0 + wall
    y0 = max(a, secs[0].y_mm) + (root_bulk if first else joint_bulk)
    y1 = min(b, secs[-1].y_mm) - (wall if last else joint_bulk)
    if y1 - y0 < 2.0:
        return pc
    cav = cavity(secs, y0, y1, wall, max(1.0, 2.5 * opts.nozzle_m * 1000.0), up_toward_y1=up)
    if spar is not None and spar.y1_mm > y0:
        tube = cylinder([spar.x_mm, y0 - 1.0, spar.z_mm], [spar.x_mm, min(spar.y1_mm + w_min, y1 + 1.0), spar.z_mm],
                        spar.hole_radius_mm + w_min)
        cav = boolean.difference(cav, [tube])
    return boolean.difference(pc, [cav])


def _check_piece(pc, name: str) -> None:
    if not pc.is_watertight or not pc.is_winding_consistent or pc.volume <= 0:
        raise SolverError(f"piece {name} came out of the boolean operations not closed "
                          f"(watertight {pc.is_watertight}, volume {pc.volume:.3g} mm^3)")


def _shells(tm) -> dict:
    """``shells``: closed surfaces of the piece; ``bodies``: those enclosing material (positive
    volume; a hollow piece's cavity is a shell that is no body)."""
    parts = tm.split(only_watertight=False)
    return {"shells": len(parts), "bodies": int(sum(1 for q in parts if q.volume > 0))}


def _te_measured(secs) -> float:
    return float(min(np.hypot(*(s.xz[0] - s.xz[-1])) for s in secs))


def _report(opts, mesh, secs, spar, pins, mount, pieces, placements, mass, winglet_m, trimesh) -> dict:
    out = {
        "units": "mm", "print_frame": PRINT_FRAME, "wing_frame": WING_FRAME,
        "bed_mm": [b * 1000 for b in opts.bed_m], "orientation": opts.orientation,
        "options": opts.to_dict(),
        "trailing_edge": {"rule": "t' = t + w(x) ((t^4 + t_min^4)^(1/4) - t), camber kept, w: 0 at 30 % to 1 at "
                                  "50 % chord", "min_mm": opts.te_min_m * 1000,
                          "measured_min_mm": _te_measured(secs), "nozzle_mm": opts.nozzle_m * 1000},
        "winglet": mesh.info.get("winglet"), "mirror": opts.mirror,
        "loft": {"section_r_m": [s.r_m for s in secs], "section_chord_mm": [s.chord_mm for s in secs],
                 "section_pitch_deg": [math.degrees(s.pitch_rad) for s in secs]},
        "spar": spar.to_dict() if spar is not None else None,
        "pins": [p.to_dict() for p in pins],
        "mount": mount.info if mount is not None else None,
        "pieces": [],
        "mass": mass.to_dict(),
    }
    for p, pl in zip(pieces, placements):
        out["pieces"].append({"name": p.name, "r_range_m": list(p.r_range_m), "volume_mm3": p.volume_mm3,
                              "area_mm2": p.area_mm2, **_shells(p.wing_mesh),
                              "watertight": bool(p.wing_mesh.is_watertight), **pl.to_dict()})
    return out


# ------------------------------------------------------------------------------- writing

def job_paths(job: PrintJob, out_prefix, formats: Sequence[str] = ("stl", "3mf")) -> dict:
    """The files :func:`write_print_job` writes: ``{label: Path}`` (per-piece meshes
    ``PREFIX-NAME.FMT``, all pieces in ``PREFIX.3mf``, the report ``PREFIX-print.json``)."""
    fm = []
    for f in formats:
        f = str(f).lower().lstrip(".")
        if f not in JOB_FORMATS:
            raise InputError(f"'{f}' is not one of {', '.join(JOB_FORMATS)}", field="formats")
        if f not in fm:
            fm.append(f)
    pre = str(out_prefix)
    paths = {}
    for f in fm:
        if f == "3mf":
            paths["3mf"] = Path(f"{pre}.3mf")
        else:
            for p in job.pieces:
                paths[f"{p.name}.{f}"] = Path(f"{pre}-{p.name}.{f}")
    paths["report"] = Path(f"{pre}-print.json")
    return paths


def write_print_job(job: PrintJob, out_prefix, force: bool = False,
                    formats: Sequence[str] = ("stl", "3mf")) -> list[Path]:
    """Write the pieces (in the print frame, mm; GLB in metres) and the report; every file or
    none (the ones written are removed when a later one fails). Nothing is replaced without
    ``force``."""
    from airfoil_tool.fileio import check_writable, write_bytes, write_text
    from airfoil_tool.jsonio import dumps_json
    from airfoil_tool.loft import WingMesh, mesh_bytes, stl_bytes, three_mf_bytes

    paths = job_paths(job, out_prefix, formats)
    for p in paths.values():
        check_writable(p, force)
    by_name = {p.name: p for p in job.pieces}
    written: list[Path] = []
    try:
        for label, p in paths.items():
            if label == "report":
                doc = dict(job.report, files={k: Path(v).name for k, v in paths.items()})
                write_text(p, dumps_json(doc) + "\n", force=force)
            elif label == "3mf":
                objs, offs, x = [], [], 0.0
                for pc in job.pieces:
                    v = np.asarray(pc.mesh.vertices)
                    objs.append((pc.name, v, np.asarray(pc.mesh.faces)))
                    offs.append((x - float(v[:, 0].min()) if x else 0.0, 0.0, 0.0))
                    x = (offs[-1][0] + float(v[:, 0].max())) + 10.0
                write_bytes(p, three_mf_bytes(objs, offs), force=force)
            else:
                name, fmt = label.rsplit(".", 1)
                pc = by_name[name]
                wm = WingMesh(np.asarray(pc.mesh.vertices, float), np.asarray(pc.mesh.faces), "mm")
                data = (stl_bytes(wm, f"airfoil {name}; units: mm; print frame, origin bed corner, +Z up")
                        if fmt == "stl" else mesh_bytes(wm, "." + fmt, name))
                write_bytes(p, data, force=force)
            written.append(p)
    except BaseException:
        if not force:
            for p in written:
                p.unlink(missing_ok=True)
        raise
    return written


__all__ = ["Piece", "PrintJob", "fabricate", "write_print_job", "job_paths"]
