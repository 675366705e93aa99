"""CLI commands of the planform stage: ``airfoil planform``."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import (dumps_json, format_number, format_re, format_span, parse_number_list,
                                     parse_range, parse_weights, print_table, print_warnings)
from airfoil_tool.errors import InputError

EXPORTS = ("csv", "json", "stl", "obj", "ply", "glb", "3mf", "png", "svg")
MESH_FORMATS = ("stl", "obj", "ply", "glb", "3mf")

HELP = """Radial section table of a spinning wing, with pitch from the induced inflow.

At each station r: V = omega*r, Re = rho*V*c/mu (c from the chord law), the foil and alpha*
that maximize the J-score at that Re, Cl and Cd there, the section lift and drag per unit span
(0.5*rho*V^2*c*Cl, ...*Cd), the induced inflow of the hover BEM of --wings wings (Prandtl tip
and root loss) with alpha held at alpha*, and the pitch = alpha* + phi. Totals: lift per wing
and of all wings, drag torque, aerodynamic power = torque*omega, mean induced velocity.

Exports (--export may repeat), named by -o/--out PREFIX: PREFIX.csv (the wing table `airfoil simulate --wing` reads),
PREFIX.json (table, totals, inputs, warnings), PREFIX.stl/.obj/.ply/.glb (the lofted wing,
--units, --winglet, --rotor), PREFIX.png/.svg (dimensioned top view and pitch/alpha vs r).

Example: airfoil planform --omega 9.27 --export csv,stl,png -o wing
"""


def _parse_exports(values: Optional[List[str]]) -> list[str]:
    out: list[str] = []
    for v in values or []:
        for part in str(v).split(","):
            p = part.strip().lower().lstrip(".")
            if not p:
                continue
            if p not in EXPORTS:
                raise InputError(f"'{part}' is not one of {', '.join(EXPORTS)}", option="--export")
            if p not in out:
                out.append(p)
    return out


def _print_planform(pf, file=None) -> None:
    t = pf.table
    rows = []
    for rec in t.records():
        rows.append([rec["r_m"], rec["V_m_s"], format_re(rec["Re"]), rec["foil"], rec["alpha_deg"], rec["phi_deg"],
                     rec["pitch_deg"], rec["chord_m"], rec["cl"], rec["cd"], rec["cl_cd"], rec["lift_N_per_m"],
                     rec["drag_N_per_m"], rec["F"], rec["v_i_m_s"]])
    inp = pf.inputs
    title = (f"Wing sections at omega = {format_number(inp['omega_rad_s'])} rad/s, {inp['n_wings']} wings, "
             f"r = {format_span(inp['r_root_m'], inp['r_tip_m'])} m (V = omega*r, Re = rho*V*c/mu)")
    print_table(rows, ["r_m", "V_m_s", "Re", "foil", "alpha_deg", "phi_deg", "pitch_deg", "chord_m",
                       "cl", "cd", "cl_cd", "lift_N_per_m", "drag_N_per_m", "F", "v_i_m_s"], title=title,
                file=file)
    tot = pf.totals
    import sys

    out = file or sys.stdout
    n = format_number
    out.write(
        f"lift (0.5 rho V^2 c Cl, no inflow): {n(tot['lift_paper_N_per_wing'])} N per wing, "
        f"{n(tot['lift_paper_N'])} N for {tot['n_wings']} wings\n"
        f"BEM thrust (with inflow, tip/root loss): {n(tot['thrust_N_per_wing'])} N per wing, "
        f"{n(tot['thrust_N'])} N for {tot['n_wings']} wings\n"
        f"drag torque {n(tot['drag_torque_Nm'])} N m, aerodynamic power {n(tot['power_W'])} W, "
        f"mean induced velocity {n(tot['mean_v_i_m_s'])} m/s, wing area {n(tot['wing_area_m2'])} m^2\n")
    built = tot.get("as_built")
    if built and any(pf.table["twist_limited"]):
        out.write(f"as built (pitch held; twist-limited stations fly below alpha*): thrust "
                  f"{n(built['thrust_N'])} N, drag torque {n(built['drag_torque_Nm'])} N m, "
                  f"power {n(built['power_W'])} W\n")


#: library fields -> the options of this command (error messages name what the user typed)
FIELDS = {"omega_rad_s": "--omega", "r_root_m": "--r-root", "r_tip_m": "--r-tip",
          "stations_m": "--stations", "n_stations": "--n-stations", "chord_law": "--chord",
          "chord_m": "--chord", "foils": "--foils", "foil": "--foil", "polars": "--polars",
          "paths": "--polars", "n_wings": "--wings", "rho_kg_m3": "--rho", "mu_Pa_s": "--mu",
          "twist_limit_F": "--twist-limit", "weights": "--weights", "cpmin": "--cpmin",
          "norm": "--norm", "alpha_range_deg": "--alpha", "units": "--units", "winglet_m": "--winglet",
          "winglet_height_m": "--winglet", "bed_m": "--bed", "te_min_m": "--te-min", "spar_diameter_m": "--spar",
          "spar_x_c": "--spar-at", "wall_m": "--wall", "mount": "--mount", "split_r_m": "--split",
          "mirror": "--mirror"}


def planform_cmd(
    omega: float = typer.Option(..., "--omega", metavar="RAD_S", help="Design spin rate omega [rad/s] (> 0)."),
    r_root: float = typer.Option(0.40, "--r-root", metavar="M", help="Wing root radius [m]."),
    r_tip: float = typer.Option(0.65, "--r-tip", metavar="M", help="Wing tip radius [m]."),
    stations: Optional[str] = typer.Option(None, "--stations", metavar="M,M,...",
                                           help="Station radii [m]: a list M,M,... or a grid "
                                                "START:STOP:STEP; default every 0.05 m from root to tip."),
    n_stations: Optional[int] = typer.Option(None, "--n-stations", metavar="N",
                                             help="N evenly spaced stations, root and tip included."),
    chord: Optional[str] = typer.Option(None, "--chord", metavar="R:C,...",
                                        help="Chord law, radius R [m] : chord C [m] pairs, linear between "
                                             "(default the paper's 0.40:0.10,0.45:0.19,0.50:0.285,0.65:0.24)."),
    foils: Optional[str] = typer.Option(None, "--foils", metavar="ID,ID,...",
                                        help="Candidate foils (default every foil with polars)."),
    foil: Optional[str] = typer.Option(None, "--foil", metavar="ID",
                                       help="One fixed foil at every station (alpha* still from J)."),
    polars: Optional[List[Path]] = typer.Option(None, "--polars", metavar="PATH",
                                                help="Polar folder or file (repeatable); default: the "
                                                     "bundled data/polars."),
    wings: int = typer.Option(4, "--wings", metavar="N", help="Number of wings B [-]."),
    weights: str = typer.Option("0.5,0.3,0.2", "--weights", metavar="W1,W2,W3",
                                help="J weights of Cl/Cd, Cl, Cp,min [-]."),
    cpmin: str = typer.Option("reward", "--cpmin", metavar="reward|penalize", help="Sense of the Cp,min term."),
    norm: str = typer.Option("max", "--norm", metavar="max|minmax", help="Per-Re normalization."),
    alpha: Optional[str] = typer.Option(None, "--alpha", metavar="MIN:MAX",
                                        help="Angle-of-attack window MIN:MAX [deg] for alpha*; default "
                                             "the whole polar."),
    rho: float = typer.Option(1.225, "--rho", metavar="KG_M3", help="Air density [kg/m^3]."),
    mu: float = typer.Option(1.81e-5, "--mu", metavar="PA_S", help="Dynamic viscosity [Pa s]."),
    twist_limit: float = typer.Option(0.5, "--twist-limit", metavar="F",
                                      help="Hold the inflow angle of the nearest healthy station where "
                                           "Prandtl's F < F x its span maximum (tip, root) [-]; 0 = off."),
    swirl: bool = typer.Option(False, "--swirl/--no-swirl",
                               help="Include the tangential induction in the BEM totals (thrust, torque, as "
                                    "built) as the simulator's bemt model does; the pitch is the same in hover."),
    export: Optional[List[str]] = typer.Option(None, "--export", metavar="FMT",
                                               help="Write PREFIX.FMT; FMT: " + ", ".join(EXPORTS)
                                                    + " (repeat or comma-separate)."),
    out: str = typer.Option("wing", "--out", "-o", metavar="PREFIX",
                            help="Output prefix of the --export files, PREFIX.FMT (a path allowed)."),
    units: str = typer.Option("mm", "--units", metavar="mm|m", help="Length unit of the 3-D mesh."),
    winglet: Optional[float] = typer.Option(None, "--winglet", metavar="M",
                                            help="Winglet height above the chord plane at the tip [m]."),
    rotor: bool = typer.Option(False, "--rotor", help="Mesh: all --wings wings around the hub axis in one file."),
    render: Optional[Path] = typer.Option(None, "--render", metavar="FILE",
                                          help="Also render the lofted mesh to one shaded .png/.svg picture."),
    print_ready: bool = typer.Option(False, "--print", help="Also write print-ready pieces: split to fit --bed, "
                                     "standing on their wide face, trailing edge thickened, optional spar "
                                     "channel, mount and hollow shell (PREFIX-wing-N.stl, PREFIX.3mf, "
                                     "PREFIX-print.json)."),
    bed: str = typer.Option("250x210x210", "--bed", metavar="W,D,H",
                            help="Printer bed width, depth, height [mm] (250x210x210 or 250,210,210; with --print)."),
    te_min: float = typer.Option(0.8, "--te-min", metavar="MM",
                                 help="Least trailing-edge thickness [mm] (with --print)."),
    spar: Optional[float] = typer.Option(None, "--spar", metavar="MM",
                                         help="Carbon spar rod diameter [mm]: a channel along the span "
                                              "(with --print)."),
    spar_at: float = typer.Option(0.3, "--spar-at", metavar="F",
                                  help="Spar position, a fraction of the root chord [-] (with --print)."),
    wall: Optional[float] = typer.Option(None, "--wall", metavar="MM",
                                         help="Hollow shell of this wall [mm] (with --print; default solid)."),
    mount: str = typer.Option("none", "--mount", metavar="none|bolts|tab", help="Root mount (with --print)."),
    mirror: bool = typer.Option(False, "--mirror", help="The wing of the opposite spin direction (with --print)."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object: table, totals, inputs, mesh "
                                 "(or null), files, warnings; see docs/schemas/planform.schema.json."),
) -> None:
    from airfoil_tool.errors import collect_warnings, fields_named
    from airfoil_tool.fileio import check_writable

    units_v = units.strip().lower()
    fmts = _parse_exports(export)
    want_mesh = render is not None or any(f in fmts for f in MESH_FORMATS)
    job_opts = None
    if print_ready:
        with fields_named(FIELDS):
            from airfoil_tool.fabrication.options import FabricationOptions, parse_bed

            job_opts = FabricationOptions(bed_m=parse_bed(bed), te_min_m=te_min * 1e-3,
                                          spar_diameter_m=None if spar is None else spar * 1e-3,
                                          spar_x_c=spar_at, wall_m=None if wall is None else wall * 1e-3,
                                          mount=mount, mirror=mirror)
    if (winglet is not None or rotor or units_v != "mm") and not (want_mesh or print_ready):
        raise InputError("only applies to a mesh export (--export stl|obj|ply|glb)",
                         option="--winglet" if winglet is not None else ("--rotor" if rotor else "--units"))
    if out.endswith(("/", "\\")) or not Path(out).name:
        raise InputError(f"'{out}' is not a file prefix", option="--out")
    paths = {f: Path(f"{out}.{f}") for f in fmts}
    if render is not None:
        if render.suffix.lower() not in (".png", ".svg"):
            raise InputError(f"'{render}' must end in .png or .svg", option="--render")
        paths["render"] = render
    for p in paths.values():
        check_writable(p, force)

    with fields_named(FIELDS), collect_warnings() as warns:
        from airfoil_tool import scoring
        from airfoil_tool.planform import design_planform
        from airfoil_tool.polars.formats import load_polar_set
        from airfoil_tool.rotor import Air, ChordLaw, Rotor

        geometry = Rotor.from_chord_law(
            wings, r_root, r_tip, ChordLaw.parse(chord) if chord is not None else None,
            stations_m=parse_number_list(stations, "--stations") if stations is not None else None,
            n_stations=n_stations)
        opts = scoring.ScoreOptions(weights=parse_weights(weights, "--weights"),
                                    norm=norm.strip().lower(), cpmin=cpmin.strip().lower(),
                                    alpha_range_deg=parse_range(alpha, "--alpha") if alpha is not None
                                    else None).validate()
        foil_list = [f.strip() for f in foils.split(",") if f.strip()] if foils is not None else None
        ps = load_polar_set(polars)
        pf = design_planform(ps, omega, geometry, air=Air(rho, mu), foils=foil_list, foil=foil,
                             score_options=opts, twist_limit_F=twist_limit or None, swirl=swirl)
        mesh = None
        if want_mesh:
            from airfoil_tool.loft import loft_table

            mesh = loft_table(pf.table, units=units_v, winglet_m=winglet, rotor=rotor, n_wings=wings)
        job = None
        if job_opts is not None:
            from airfoil_tool.fabrication.job import fabricate, job_paths

            job = fabricate(pf.table, job_opts, winglet_m=winglet)
            for p in job_paths(job, out).values():
                check_writable(p, force)
    doc = pf.to_dict()
    doc["warnings"] = list(warns)
    doc["mesh"] = None
    if mesh is not None:
        doc["mesh"] = {"units": units_v, "winglet_m": winglet, "rotor": rotor, "faces": int(len(mesh.faces)),
                       "volume": mesh.volume(), "volume_unit": f"{units_v}^3"}
    doc["files"] = {f: str(p) for f, p in paths.items()}
    written = _write_outputs(pf, doc, mesh, paths, force, omega, units_v)
    if job is not None:
        from airfoil_tool.fabrication.job import write_print_job

        try:
            written += write_print_job(job, out, force=force)
        except BaseException:
            for p in written:
                if not force:
                    p.unlink(missing_ok=True)
            raise
    if as_json:
        import sys

        sys.stdout.write(dumps_json(doc) + "\n")
    else:
        _print_planform(pf)
        print_warnings(warns)
        for p in written:
            typer.echo(f"wrote {p}")


def _write_outputs(pf, doc, mesh, paths, force, omega, units_v) -> list[Path]:
    """Write every requested file, or none: the ones written are removed if a later one fails."""
    from airfoil_tool.fileio import write_text

    written = []
    try:
        for f, p in paths.items():
            if f == "csv":
                from airfoil_tool.wingtable import write_wing_table

                write_wing_table(pf.table, p, force=force)
            elif f == "json":
                write_text(p, dumps_json(doc) + "\n", force=force)
            elif f in ("png", "svg"):
                from airfoil_tool.plots.planform import plot_planform

                plot_planform(pf, p, force=force)
            elif f == "render":
                from airfoil_tool.plots.planform import render_mesh

                render_mesh(mesh, p, force=force, title=f"Wing loft at omega = {format_number(omega)} rad/s "
                            f"({', '.join(pf.totals['foils_used'])}; {units_v})")
            else:
                from airfoil_tool.loft import write_mesh

                write_mesh(mesh, p, force=force)
            written.append(p)
    except BaseException:
        for p in written:
            if not force:
                p.unlink(missing_ok=True)
        raise
    return written


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("planform", help=HELP)(planform_cmd)
