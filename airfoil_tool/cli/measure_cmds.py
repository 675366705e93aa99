"""CLI command ``airfoil measure``: a wing measured from its mesh, as a wing table."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from airfoil_tool.cli.common import numbers

HELP = """Measure a wing from its mesh (STL, OBJ, PLY or GLB).

Cuts the mesh at stations along its span and prints, per station, the radius, the chord (leading
edge to trailing-edge midpoint), the chord-line pitch against the plane of rotation (+ leading edge
up), t/c, camber, the leading and trailing edge in mesh coordinates and the nearest bundled foil
with its shape distance (RMS vertical distance of the unit-chord surfaces). The span axis is found
from the sections (the axis whose cuts look like airfoils), or given with --span-axis; the
direction of motion is the leading-edge side, up the side the camber bows toward. Stations that are
not airfoil-like (a root fairing, two bodies) are measured and warned about. -o writes the wing
table (r_m, chord_m, foil, pitch_deg, t_c, camber, foil_distance) that simulate --wing and trim
read. A mesh that is not a wing is refused.

Example: airfoil measure wing.stl --r-offset 0.25 -o built-wing.csv
"""

FIELDS = {"units": "--units", "stations": "--stations", "r_m": "--at", "span_axis": "--span-axis",
          "r_offset_m": "--r-offset", "path": "--out"}

HEADERS = ["r_m", "chord_mm", "pitch_deg", "t_c_%", "camber_%", "foil", "distance_%c", "le_mm", "te_mm",
           "airfoil"]


def measure_cmd(
    mesh: Path = typer.Argument(..., metavar="MESH", help="The wing mesh file."),
    units: str = typer.Option("mm", "--units", metavar="mm|m", help="Length unit of the mesh file."),
    stations: int = typer.Option(8, "--stations", metavar="N",
                                 help="Number of evenly spaced stations, 1 % of the span inside the end faces."),
    at: Optional[str] = typer.Option(None, "--at", metavar="R,...", parser=numbers("--at"),
                                     help="Measure at these radii [m] instead (list or grid START:STOP:STEP)."),
    span_axis: Optional[str] = typer.Option(None, "--span-axis", metavar="x|y|z",
                                            help="Span axis of the mesh (default: found from the sections)."),
    r_offset: float = typer.Option(0.0, "--r-offset", metavar="M",
                                   help="Radius of the mesh origin [m]: r = |span coordinate| + M."),
    alpha_from_pitch: bool = typer.Option(False, "--alpha-from-pitch",
                                          help="Also write alpha_deg = pitch_deg (for the paper aero model)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", metavar="FILE", help="Write the wing table CSV."),
    as_json: bool = typer.Option(False, "--json", help="Print the measurement as JSON."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite an existing output file."),
) -> None:
    from airfoil_tool.errors import collect_warnings, fields_named
    from airfoil_tool.fileio import check_writable

    if out is not None:
        check_writable(out, force)
    with fields_named(FIELDS), collect_warnings() as warns:
        from airfoil_tool.measure import measure_wing, write_measured_table

        m = measure_wing(mesh, units=units, stations=stations, r_m=list(at) if at is not None else None,
                         span_axis=span_axis, r_offset_m=r_offset)
        if out is not None:
            write_measured_table(m, out, force, source_name=Path(mesh).name, alpha_from_pitch=alpha_from_pitch,
                                 command=_command_line(Path(mesh).name, units, stations, at, span_axis, r_offset,
                                                       alpha_from_pitch, out))
    _report(m, Path(mesh).name, list(warns), as_json, out)


def _command_line(name, units, stations, at, span_axis, r_offset, alpha_from_pitch, out) -> str:
    """The command that makes the table again (file names without their folders)."""
    parts = ["airfoil measure", name]
    if str(units).strip().lower() != "mm":
        parts.append(f"--units {units}")
    parts.append(f"--at {','.join(f'{r:g}' for r in at)}" if at is not None else f"--stations {stations}")
    if span_axis is not None:
        parts.append(f"--span-axis {span_axis}")
    if r_offset:
        parts.append(f"--r-offset {r_offset:g}")
    if alpha_from_pitch:
        parts.append("--alpha-from-pitch")
    parts.append(f"-o {Path(out).name}")
    return " ".join(parts)


def _report(m, name: str, warns: list, as_json: bool, out: Optional[Path]) -> None:
    from airfoil_tool.cli.common import print_json, print_table, print_warnings

    if as_json:
        doc = m.to_dict()
        doc["source"] = name
        doc["warnings"] = warns
        doc["units"] = {"r_m": "m", "q_m": "m", "chord_m": "m", "pitch_deg": "deg", "le_m": "m", "te_m": "m",
                        "r_offset_m": "m", "r_root_m": "m", "r_tip_m": "m", "t_c": "-", "camber": "-",
                        "foil_distance": "chords"}
        doc["out"] = str(out) if out is not None else None
        print_json(doc)
        return
    print_warnings(warns)

    def mm(p):
        return ",".join(f"{1000 * v:.1f}" for v in p)

    print(f"{name}: span along {m.span_axis} ({'found from the sections' if m.span_detected else 'given'}), "
          f"motion {m.motion}, up {m.up} (from the {m.up_from}), spin {m.spin_sense} seen from above; "
          f"r = |{m.span_axis}| + {m.r_offset_m:g} m, the wing spans {m.r_root_m:.4g}..{m.r_tip_m:.4g} m")
    print_table([(s.r_m, 1000 * s.chord_m, s.pitch_deg, 100 * s.t_c, 100 * s.camber, s.foil,
                  100 * s.foil_distance, mm(s.le_m), mm(s.te_m), "yes" if s.airfoil_like else "no")
                 for s in m.stations], HEADERS)
    if out is not None:
        print(f"wrote {out}")


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("measure", help=HELP)(measure_cmd)
