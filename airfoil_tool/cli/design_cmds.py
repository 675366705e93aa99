"""``airfoil design``: the paper's whole design chain in one command, with a report."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

HELP = """Run the whole design chain and write a report.

Blend the parent foils, make sure polars exist for every foil over the envelope (computing only
the missing ones), screen by Cl/Cd, score J per Re, build the planform at the design spin rate
(pitch from induced inflow) for the vehicle's wings and air, export the STL, simulate the vehicle
under both aero models, and write DIR/report.md and a self-contained DIR/report.html. Every
step's output lands in DIR as CSV, JSON, PNG and STL. With no DESIGN.toml it runs the paper's
design (data/designs/paper.toml). Everything is checked and computed before the first file is
written; a file already in DIR is refused unless --force.

Exit status: 0 all design checks pass; 1 a design check failed; 2 bad input.
"""


def _progress(quiet: bool):
    import sys

    def progress(stage: str, done: int, total: int) -> None:
        if not sys.stderr.isatty() or quiet:
            return
        if total <= 0:   # not known in advance
            sys.stderr.write(f"\r{stage:<40} {done} done")
            sys.stderr.flush()
            return
        frac = min(1.0, done / max(1, total))
        sys.stderr.write(f"\r{stage:<40} [{'#' * int(30 * frac):<30}] {done}/{total}")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return progress


def design_cmd(
    design: Optional[Path] = typer.Argument(None, metavar="[DESIGN.toml]",
                                            help="Design file (default: the paper's, data/designs/paper.toml)."),
    out: Path = typer.Option(Path("design-out"), "--out", "-o", metavar="DIR",
                             help="Output folder (created; default ./design-out)."),
    force: bool = typer.Option(False, "--force", help="Overwrite output files already in DIR."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary instead of the text one."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print only the summary."),
    match_spin: bool = typer.Option(False, "--match-spin",
                                    help="Redesign the wing at the spin rate the vehicle reaches (bemt) "
                                         "until both agree ([planform] match_spin)."),
) -> None:
    import sys

    from airfoil_tool.cli.common import dumps_json, print_table
    from airfoil_tool.design import run_design
    from airfoil_tool.designcfg import load_design
    from airfoil_tool.errors import collect_warnings

    cfg = load_design(design)
    if match_spin:
        cfg = cfg.with_values({"planform": {"match_spin": True}})

    def log(line: str) -> None:
        if not quiet and not as_json:
            typer.echo(line)

    with collect_warnings() as warns:
        res, files = run_design(cfg, out, force=force, progress=_progress(quiet), log=log)
    failed = res.failed_checks
    if as_json:
        doc = {
            "design": cfg.source, "out": str(out), "shortlist": list(res.shortlist), "n_wings": res.n_wings,
            "winners": [{"re": r.re, "foil": r.winner, "alpha_deg": float(r.best["alpha_deg"].iloc[0])}
                        for r in res.scores],
            "planform": res.planform.totals,
            "spin_history": [{"design_omega_rad_s": a, "flown_omega_rad_s": b} for a, b in res.spin_history],
            "simulations": {k: {"steady": r.steady, "checks": r.checks} for k, r in res.sims.items()},
            "failed_checks": failed, "files": {k: str(v) for k, v in files.items()},
            "timings_s": res.timings_s, "warnings": list(warns),
        }
        sys.stdout.write(dumps_json(doc) + "\n")
    else:
        for w in warns:
            typer.echo(f"airfoil: warning: {w}", err=True)
        rows = []
        for label, r in res.sims.items():
            s = r.steady
            rows.append([label, s["yaw_rate_rad_s"], s["wing_lift_N"], 100 * s["wing_lift_fraction"],
                         s["power"]["total_W"], 100 * s["power"]["reduction"],
                         "ok" if all(c["ok"] for c in r.checks) else "FAIL"])
        print_table(rows, ["run", "yaw_rad_s", "wing_lift_N", "lift_%W", "power_W", "reduction_%", "checks"],
                    title=f"design '{cfg['design']['name']}' -> {out}")
        typer.echo(f"report: {files['report_md']} and {files['report_html']}")
        if failed:
            typer.echo("failed checks: " + "; ".join(failed), err=True)
    if failed:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add ``airfoil design`` to ``app``."""
    app.command("design", help=HELP)(design_cmd)
