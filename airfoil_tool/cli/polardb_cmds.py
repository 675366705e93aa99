"""CLI command ``airfoil polars``: summarize (and plot) a polar database."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import number

from airfoil_tool.errors import InputError, warn


def _split_foils(values: list[str] | None) -> list[str]:
    out: list[str] = []
    for v in values or []:
        out += [s.strip() for s in v.split(",") if s.strip()]
    return out


def polars_cmd(
    paths: Optional[List[Path]] = typer.Argument(
        None, help="Polar files or folders (read recursively; layout detected by content). "
        "Default: the bundled data/polars."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object: polars, failures, plot, "
                                  "warnings; see docs/schemas/polars.schema.json."),
    plot: Optional[Path] = typer.Option(
        None, "--plot", metavar="FILE", help="Write a 4-panel figure (Cl-alpha, Cl-Cd, Cl/Cd-alpha, "
        "Cpmin-alpha) to this file (.png/.pdf/.svg); needs --re."),
    re: Optional[float] = typer.Option(
        None, "--re", metavar="RE", parser=number("--re"),
        help="Reynolds number [-] of the plot (e.g. 60000 or 60k); polars are interpolated linearly in "
             "Re, clamped outside their range."),
    foils: Optional[List[str]] = typer.Option(
        None, "--foils", metavar="ID,ID,...",
        help="Foils to summarize and plot (comma-separated or repeated; default all)."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite the plot file."),
) -> None:
    """Summarize polar files: foil, Re, points, alpha range [deg], max Cl/Cd and its alpha,
    Cl max. Unreadable files are listed as warnings."""
    from airfoil_tool.cli.common import print_json, print_table
    from airfoil_tool.errors import collect_warnings
    from airfoil_tool.paths import polars_dir
    from airfoil_tool.polars import load_polars, summarize

    if re is not None and plot is None:
        raise InputError("--re is only used with --plot", option="--re")
    if plot is not None and re is None:
        raise InputError("--plot needs --re RE (the Reynolds number of the figure)",
                         option="--plot")
    re_val = None
    if re is not None:
        if not re > 0:
            raise InputError(f"'{re:g}' is not a positive Reynolds number", option="--re")
        re_val = float(re)
    src = list(paths) if paths else [polars_dir()]
    if not paths and not src[0].is_dir():
        raise InputError("the bundled polar folder does not exist yet; give a PATH",
                         path=src[0])

    import contextlib

    # JSON carries warnings in its "warnings" list; otherwise they go straight to stderr
    ctx = collect_warnings() if json_out else contextlib.nullcontext([])
    with ctx as warns:
        ps, failures = load_polars(*src)
        for f, why in failures:
            warn(f"{f}: {why}")
        if len(ps) == 0:
            where = ", ".join(str(s) for s in src)
            extra = f" ({len(failures)} file(s) could not be read)" if failures else ""
            raise InputError(f"no polar found in {where}{extra}")
        wanted = _split_foils(foils)
        if wanted:
            names = {ps.resolve(f, option="--foils") for f in wanted}
            table = summarize([p for p in ps.polars if p.foil in names])
        else:
            table = summarize(ps.polars)
        plotted = None
        if plot is not None:
            from airfoil_tool.plots.polars import plot_polars

            plotted = plot_polars(ps, re_val, plot, foils=_split_foils(foils) or None,
                                  force=force)
    if json_out:
        print_json({"polars": table.to_dict(orient="records"),
                    "failures": [{"file": f, "reason": r} for f, r in failures],
                    "plot": str(plotted) if plotted else None,
                    "warnings": warns})
        return
    rows = []
    for r in table.itertuples():
        if r.type == 4:
            re_cell = f"{r.re_min:.0f}..{r.re_max:.0f}"
        else:
            re_cell = r.re
        rng = f"{r.alpha_min_deg:g}..{r.alpha_max_deg:g}" if r.points else "-"
        rows.append([r.foil, r.type, re_cell, r.ncrit, r.points, rng, r.cl_cd_max,
                     r.alpha_cl_cd_max_deg, r.cl_max, r.alpha_cl_max_deg])
    print_table(rows, ["foil", "type", "Re [-]", "Ncrit", "points", "alpha [deg]",
                       "max Cl/Cd", "at alpha [deg]", "Cl max", "at alpha [deg]"],
                title=f"{len(table)} polars, {table['foil'].nunique() if len(table) else 0} foils")
    if plotted:
        print(f"wrote {plotted}")


def register(app: typer.Typer) -> None:
    """Add this module's commands to ``app``."""
    app.command("polars")(polars_cmd)
