"""``airfoil design``: the paper's whole design chain in one command, with a report."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

HELP = """Run the whole design chain and write a report.

Blend the parent foils, make sure polars exist for every foil over the envelope (computing only
the missing ones), screen by Cl/Cd, score J per Re, build the planform (pitch from induced
inflow) for the vehicle's wings and air, redesign it at the spin rate the vehicle reaches with it
until both agree, export the STL, simulate the vehicle under both aero models, check the flown
design against its design point (spin rate, wing lift, angle of attack; tolerances in the design
file's [checks]) and write DIR/report.md and a self-contained DIR/report.html. Every step's
output lands in DIR as CSV, JSON, PNG and STL. With no DESIGN file it runs the paper's design
(data/designs/paper.toml). Everything is checked and computed before the first file is written;
a file already in DIR is refused unless --force.

With --optimize the vehicle-level search of the design file's [optimize] section runs last on the
same vehicle and polars; the report compares its winner with the paper's wing, the built wing and
this chain's wing under the same trim and checks, and its files land in DIR/optimized/.

Exit status: 0 all checks pass; 1 a check failed (a design-point check, a simulator check of the
design wing, a spin-matching loop that did not converge, or with --optimize no feasible winner or a
winner whose 30 s flight leaves its trim by more than 1 %); 2 bad input; 3 environment.
"""


def _progress(quiet: bool):
    """The library's ``progress(stage, done, total)`` as one progress line per stage on stderr
    (a bar on a terminal, a line every few seconds in a log)."""
    from airfoil_tool.cli.common import progress as bar_for

    bars: dict = {}

    def progress(stage: str, done: int, total: int) -> None:
        bar = bars.get(stage)
        if bar is None:
            unit = "steps" if stage.startswith(("simulate", "match spin")) else "polars"
            bar = bars[stage] = bar_for(total=total or None, desc=stage, unit=unit, disable=quiet)
        if total and not bar.total:
            bar.total = total
        if done > bar.n:
            bar.update(done - bar.n)
        if total and done >= total:
            bar.close()

    def close() -> None:
        for b in bars.values():
            b.close()

    progress.close = close  # type: ignore[attr-defined]
    return progress


def design_cmd(
    design: Optional[Path] = typer.Argument(None, metavar="DESIGN",
                                            help="Design file, TOML (default: the paper's, "
                                                 "data/designs/paper.toml)."),
    out: Path = typer.Option(Path("design-out"), "--out", "-o", metavar="DIR",
                             help="Output folder (created; default ./design-out)."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite output files already in DIR."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary instead of the text one "
                                                       "(docs/schemas/design.schema.json)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print only the summary."),
    match_spin: Optional[bool] = typer.Option(
        None, "--match-spin/--no-match-spin",
        help="Redesign the wing at the spin rate the vehicle reaches (bemt) until both agree (the "
             "default, [planform] match_spin = true); --no-match-spin runs the paper's open chain, "
             "whose wing then fails the design-spin check."),
    optimize: bool = typer.Option(False, "--optimize",
                                  help="Also search the wing and cant for the vehicle ([optimize]: objective at "
                                       "the trim, spin band, stall margin, motor margins, mass) and report the "
                                       "winner beside the chain's wing; files in DIR/optimized/."),
    figures: bool = typer.Option(True, "--figures/--no-figures",
                                 help="Draw the PNG figures (in parallel worker processes); --no-figures "
                                      "writes the data files and a report with tables only (batch runs)."),
) -> None:
    import sys

    from airfoil_tool.cli.common import dumps_json, print_table, print_warnings
    from airfoil_tool.numfmt import format_check
    from airfoil_tool.design import run_design
    from airfoil_tool.designcfg import load_design
    from airfoil_tool.errors import collect_warnings

    cfg = load_design(design)
    if match_spin is not None:
        cfg = cfg.with_values({"planform": {"match_spin": match_spin}})

    def log(line: str) -> None:
        if not quiet and not as_json:
            typer.echo(line)

    bars = _progress(quiet or as_json)
    try:
        with collect_warnings() as warns:
            res, files = run_design(cfg, out, force=force, figures=figures, optimize=optimize,
                                    progress=bars, log=log)
    finally:
        bars.close()
    failed = res.failed_checks
    if as_json:
        doc = {
            "design": cfg.source, "out": str(out), "shortlist": list(res.shortlist), "n_wings": res.n_wings,
            "winners": [{"re": r.re, "foil": r.winner, "alpha_deg": float(r.best["alpha_deg"][0])}
                        for r in res.scores],
            "planform": res.planform.totals,
            "spin_match": res.spin_match.to_dict() if res.spin_match is not None else None,
            "design_checks": [c.to_dict() for c in res.design_checks],
            "flown": res.flown_label,
            "simulations": {k: {"steady": r.steady, "checks": r.checks} for k, r in res.sims.items()},
            "failed_checks": failed, "files": {k: str(v) for k, v in files.items()},
            "timings_s": res.timings_s, "warnings": list(warns),
            "optimized": _optimized_json(res.optimized),
        }
        sys.stdout.write(dumps_json(doc) + "\n")
    else:
        print_warnings(warns)
        rows = []
        for label, r in res.sims.items():
            s = r.steady
            rows.append([label.replace(", ", "/").replace(" ", "_"), s["yaw_rate_rad_s"], s["wing_lift_N"],
                         100 * s["wing_lift_fraction"], s["power"]["total_W"], 100 * s["power"]["reduction"],
                         "ok" if all(c["ok"] for c in r.checks) else "FAIL"])
        print_table(rows, ["run", "spin_rad_s", "wing_lift_N", "lift_%W", "power_W", "reduction_%", "checks"],
                    title=f"design '{cfg['design']['name']}' -> {out}")
        typer.echo("")
        print_table([[c.name, "pass" if c.ok else "FAIL", format_check(c.value, c.unit),
                      format_check(c.limit, c.unit, signed=False), c.key] for c in res.design_checks],
                    ["design_point_check", "result", "value", "limit", "key"],
                    title=f"design point ({res.flown_label} against the design)")
        typer.echo(f"report: {files['report_md']} and {files['report_html']}")
        for c in res.design_checks:
            if not c.ok:
                hint = (" (--no-match-spin)" if c.name == "design_spin" and match_spin is False else "")
                typer.echo(f"airfoil: check failed: {c.name}: {c.text}{hint}", err=True)
        other = [f for f in failed if not f.startswith("design point: ")]
        if other:
            typer.echo("airfoil: check failed: " + "; ".join(other), err=True)
    if failed:
        raise typer.Exit(1)


def _optimized_json(found):
    """The search of ``design --optimize`` as JSON (None without it)."""
    if found is None:
        return None
    from airfoil_tool.optimize import describe
    from airfoil_tool.optimize_report import compare_rows

    r, v = found.result, found.verification
    return {"best": describe(r.best), "compare": compare_rows(r, found.design_wing),
            "evaluations": r.n_evaluations, "wall_s": r.wall_s,
            "verification_worst_relative_difference": v.worst_relative_difference if v else None}


def register(app: typer.Typer) -> None:
    """Add ``airfoil design`` to ``app``."""
    app.command("design", help=HELP)(design_cmd)
