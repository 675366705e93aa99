"""CLI commands of the geometry stage: ``blend``, ``info``, ``plot``.

Each command parses its options, calls one library function and prints; the library checks
the values and names the field it checked, which :func:`~airfoil_tool.errors.fields_named` maps
to the option the user typed. Only typer/pathlib/stdlib at import time; numpy/scipy/matplotlib
are imported inside the command functions (through :mod:`airfoil_tool.geometry` and
:mod:`airfoil_tool.plots.geometry`).
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.errors import fields_named

_INFO_HEADERS = ["foil", "name", "points", "t_max_%c", "x_t_max_%c", "camber_max_%c",
                 "x_camber_max_%c", "te_gap_%c", "le_radius_%c", "area_c2"]

#: library field -> option of `airfoil blend`
BLEND_OPTIONS = {"ratio": "--ratio", "method": "--method", "points": "--points", "path": "--out"}
#: library field -> option of `airfoil plot`
PLOT_OPTIONS = {"path": "--out"}

_OLD_OUTPUT = "Deprecated spelling of -o/--out."


def _table_row(d: dict) -> list:
    return [d["foil"], d["name"], d["points"], 100 * d["max_thickness"], 100 * d["x_max_thickness"],
            100 * d["max_camber"], 100 * d["x_max_camber"], 100 * d["te_gap"],
            100 * d["le_radius"], d["area"]]


def _label(arg: str) -> str:
    p = Path(arg)
    return p.stem if p.suffix else arg


def blend_cmd(
    foil_a: str = typer.Argument(..., metavar="A", help="First foil: a .dat file or a bundled id "
                                 "(its weight is --ratio)."),
    foil_b: str = typer.Argument(..., metavar="B", help="Second foil: a .dat file or a bundled id."),
    ratio: float = typer.Option(..., "--ratio", "-r", metavar="F", help="Weight F of the FIRST foil, "
                                "0..1 (paper: Franky = 0.26 S1223 + 0.74 SD7037) [-]."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", metavar="FILE",
                                       help="Output Selig .dat file (required)."),
    method: str = typer.Option("arc", "--method", "-m", metavar="arc|camber-thickness",
                               help="arc (XFOIL INTE / XFLR5: blend points at equal normalized arc "
                                    "length from the LE) or camber-thickness."),
    points: Optional[int] = typer.Option(None, "--points", "-n", metavar="N", help="Repanel the "
                                         "result to N points (cosine clustered); default: keep A's nodes."),
    name: Optional[str] = typer.Option(None, "--name", metavar="NAME", help="Name put in front of the "
                                       "name line, e.g. franky -> 'franky: 26% S1223 + 74% SD7037 (arc)'."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite an existing output file."),
    output: Optional[Path] = typer.Option(None, "--output", hidden=True, help=_OLD_OUTPUT),
) -> None:
    """Blend two airfoils: F * A + (1 - F) * B, written as a Selig .dat file.

    Example: airfoil blend s1223 sd7037 --ratio 0.26 --name franky -o franky.dat
    """
    from airfoil_tool.cli.common import deprecated_alias, required
    from airfoil_tool.geometry import blend_file

    output = required(deprecated_alias(out, output, new="--out", old="--output"), "-o/--out")
    with fields_named(BLEND_OPTIONS):
        out = blend_file(foil_a, foil_b, ratio, output, method=method, points=points, name=name,
                         force=force)
    t, xt = out.max_thickness
    c, xc = out.max_camber
    print(f"wrote {output}: '{out.name}', {out.n_points} points; max t/c {100 * t:.2f}% at "
          f"x/c {100 * xt:.1f}%, max camber {100 * c:.2f}% at x/c {100 * xc:.1f}%")


def info_cmd(
    foils: List[str] = typer.Argument(..., metavar="FOIL...", help="Foil .dat files or bundled ids "
                                      "(ag14 rg14 rg15 s1223 sd7032 sd7037 sd7062 naca4412 franky "
                                      "franky-2)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON (fractions of chord) instead "
                                 "of a table (percent of chord)."),
) -> None:
    """Geometry of airfoils: points, max thickness and camber with their x, TE gap, LE radius, area.

    The table is in percent of chord (%c); --json gives fractions of chord.
    """
    from airfoil_tool.cli.common import print_json, print_table
    from airfoil_tool.errors import collect_warnings
    from airfoil_tool.geometry import load_foil

    rows = []
    with collect_warnings() as warns:
        for arg in foils:
            foil = load_foil(arg)
            rows.append({"foil": _label(arg), "path": foil.source or None, **foil.summary()})
    if as_json:
        print_json({"foils": rows, "warnings": warns,
                    "units": {"max_thickness": "t/c", "x_max_thickness": "x/c",
                              "max_camber": "camber/c", "x_max_camber": "x/c", "te_gap": "gap/c",
                              "le_radius": "r/c", "area": "area/c^2"}})
        return
    print_table([_table_row(d) for d in rows], _INFO_HEADERS)
    for w in warns:
        typer.echo(f"airfoil: warning: {w}", err=True)


def plot_cmd(
    foils: List[str] = typer.Argument(..., metavar="FOIL...", help="Foil .dat files or bundled ids."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", metavar="FILE", help="Figure file "
                                       "(required); format by extension: .png, .svg or .pdf."),
    camber: bool = typer.Option(True, "--camber/--no-camber", help="Draw the camber lines (dashed)."),
    title: Optional[str] = typer.Option(None, "--title", metavar="TEXT", help="Figure title."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite an existing output file."),
    output: Optional[Path] = typer.Option(None, "--output", hidden=True, help=_OLD_OUTPUT),
) -> None:
    """Overlay airfoil outlines at equal axis scale, with their camber lines."""
    from airfoil_tool.cli.common import deprecated_alias, required
    from airfoil_tool.geometry import load_foil
    from airfoil_tool.plots.geometry import plot_outlines

    output = required(deprecated_alias(out, output, new="--out", old="--output"), "-o/--out")
    with fields_named(PLOT_OPTIONS):
        loaded = [load_foil(f) for f in foils]
        labels = [f"{_label(arg)}: {f.name}" if _label(arg).lower() not in f.name.lower() else f.name
                  for arg, f in zip(foils, loaded)]
        plot_outlines(loaded, output, labels=labels, camber=camber, title=title, force=force)
    print(f"wrote {output}: {len(loaded)} foil(s)")


def register(app: typer.Typer) -> None:
    """Attach this module's commands to ``app``."""
    app.command("blend")(blend_cmd)
    app.command("info")(info_cmd)
    app.command("plot")(plot_cmd)
