"""CLI command ``airfoil optimize``: the wing and cant that save the most power on the vehicle."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import swirl_option, polars_option, scheduler_option, workers_option
from airfoil_tool.errors import InputError

HELP = """Design the wing for the vehicle: search the chord law, pitch law, span, cant, wing count
and foils for the most power saved at the trim (not for section Cl/Cd).

Each candidate is trimmed (`airfoil trim`); infeasible ones (no trim, spin above the spin band,
an element's alpha within --alpha-margin of its polar's converged range, Re outside the polars,
motor thrust within the margin of its limits, a tip beyond the arm limit) are driven back by a
penalty. Differential evolution (seeded) then a local polish; the winner is flown for 30 s to check
its trim. Writes into DIR: wing.csv, vehicle.toml, optimized.toml, wing.stl, pareto.csv/png,
history.csv, convergence.png, compare.csv, summary.json. Exit 1 when no feasible design is found.

Example: airfoil optimize --vehicle paper-sim -o best
"""

FIELDS = {"objective": "--objective", "aero": "--aero", "variables": "--free", "foils": "--foils",
          "bounds": "--bound", "popsize": "--popsize", "maxiter": "--maxiter", "seed": "--seed",
          "alpha_margin_deg": "--alpha-margin", "vehicle": "--vehicle", "polars": "--polars", "paths": "--polars",
          "elements": "--elements", "workers": "--workers", "scheduler": "--scheduler"}


def optimize_cmd(
    design: Optional[Path] = typer.Argument(None, metavar="DESIGN",
                                            help="A design file (TOML): its [optimize] section and its [simulate] "
                                                 "vehicle (options given on the command line win)."),
    vehicle: Optional[str] = typer.Option(None, "--vehicle", metavar="NAME|FILE",
                                          help="Preset name (paper-sim, config-1, config-2) or a vehicle .toml "
                                               "file (default paper-sim)."),
    polars: Optional[List[str]] = polars_option(),
    aero: Optional[str] = typer.Option(None, "--aero", metavar="bemt|paper", help="Wing model (default bemt)."),
    swirl: Optional[bool] = swirl_option(),
    objective: Optional[str] = typer.Option(None, "--objective", metavar="power_reduction|lift_share|power_total",
                                            help="What to optimize at the trim (default power_reduction)."),
    free: Optional[str] = typer.Option(None, "--free", metavar="NAME,NAME,...",
                                       help="Variables to search (default: chord law, pitch law, root radius, "
                                            "cant, foils)."),
    bound: Optional[List[str]] = typer.Option(None, "--bound", metavar="NAME=MIN:MAX",
                                              help="Bounds of a variable (repeatable)."),
    foils: Optional[str] = typer.Option(None, "--foils", metavar="ID,ID,...", help="Candidate foils."),
    alpha_margin: Optional[float] = typer.Option(None, "--alpha-margin", metavar="DEG",
                                                 help="Stall margin inside each polar's converged range [deg] "
                                                      "(default 1)."),
    popsize: Optional[int] = typer.Option(None, "--popsize", metavar="N", help="Population per variable [-] "
                                                                               "(default 10)."),
    maxiter: Optional[int] = typer.Option(None, "--maxiter", metavar="N", help="Generations [-] (default 30)."),
    seed: Optional[int] = typer.Option(None, "--seed", metavar="N", help="Random seed [-] (default 1)."),
    workers: int = workers_option(2, "the trims of each generation"),
    scheduler: Optional[str] = scheduler_option("the trims of each generation"),
    blend: Optional[str] = typer.Option(None, "--blend", metavar="A,B",
                                        help="Add a grid of blends of foils A and B to the candidates (the "
                                             "blend ratio becomes a variable); their polars are computed once "
                                             "with XFOIL into the polar store."),
    blend_ratios: Optional[str] = typer.Option(None, "--blend-ratios", metavar="LIST|START:STOP:STEP",
                                               help="The grid's weights of A [-] (default 0.1:0.9:0.1)."),
    out: Path = typer.Option(Path("optimized"), "-o", "--out", metavar="DIR", help="Output folder."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
) -> None:
    import dataclasses

    import sys

    from airfoil_tool.cli.common import (parse_id_list, parse_number_list, parse_range, print_json, print_table,
                                         progress)
    from airfoil_tool.errors import collect_warnings, fields_named

    bounds = {}
    for b in bound or []:
        name, eq, rng = b.partition("=")
        if not eq:
            raise InputError(f"'{b}' is not NAME=MIN:MAX", option="--bound")
        bounds[name.strip()] = parse_range(rng, "--bound")
    with collect_warnings() as warns:
        from airfoil_tool import optimize as O
        from airfoil_tool.optimize_report import OUTPUTS, run_search, write_optimize
        from airfoil_tool.polars.formats import load_polar_set
        from airfoil_tool.sim import load_vehicle, with_swirl

        base = O.OptimizeSpec()
        veh_name = "paper-sim"
        if design is not None:
            from airfoil_tool.designcfg import load_design

            cfg = load_design(design)
            base = O.spec_from_design(cfg)
            veh_name = cfg["simulate"]["vehicle"]
        with fields_named(FIELDS):
            over = {k: v for k, v in (("objective", objective), ("aero", aero), ("alpha_margin_deg", alpha_margin),
                                      ("popsize", popsize), ("maxiter", maxiter), ("seed", seed)) if v is not None}
            if free is not None:
                over["free"] = tuple(parse_id_list(free, "--free"))
            if foils is not None:
                over["foils"] = tuple(parse_id_list(foils, "--foils"))
            if bounds:
                over["bounds"] = {**base.bounds, **bounds}
            spec = dataclasses.replace(base, **over) if over else base
            veh = with_swirl(load_vehicle(vehicle if vehicle is not None else veh_name), swirl)
            ps = load_polar_set(polars)
            for f in spec.foils:
                ps.resolve(f, field="foils")
            from airfoil_tool.fileio import check_writable

            if out.exists() and not out.is_dir():
                raise InputError("exists and is not a folder", option="--out")
            for name in OUTPUTS:
                if out.is_dir():
                    check_writable(out / name, force)
            from airfoil_tool.blend_grid import grid_of_design
            from airfoil_tool.design import polar_settings
            from airfoil_tool.designcfg import load_design as _load

            if blend_ratios is not None and blend is None:
                raise InputError("sets the grid of --blend: give --blend A,B too", option="--blend-ratios")
            parents = parse_id_list(blend, "--blend") if blend is not None else None
            ratios = parse_number_list(blend_ratios, "--blend-ratios") if blend_ratios is not None else None
            gbar = progress(total=0, desc="blend grid", unit="polars")
            with fields_named({"parents": "--blend", "ratios": "--blend-ratios"}):
                gcfg = cfg if design is not None else _load(None)
                grid = grid_of_design(gcfg, polar_settings(gcfg), parents, ratios,
                                      on_done=lambda run: gbar.update(1))
            gbar.close()
            if grid is not None:
                print(f"blend grid: {len(grid.ratios)} blends of {grid.parents[0]} and {grid.parents[1]}, "
                      f"{grid.computed} polars computed in {grid.wall_s:.1f} s", file=sys.stderr)
            bar = progress(total=spec.maxiter, desc="optimize", unit="generation")
            from airfoil_tool.executor_dask import executor_from

            ex = executor_from(workers, scheduler)
            found = run_search(veh, ps, spec, executor=ex, progress=lambda g, s: bar.update(1), grid=grid)
            bar.close()
            res, ver = found.result, found.verification
            paths = write_optimize(res, veh, ps, out, force=force, verification=ver,
                                   foils=grid.foils if grid is not None else None) if res.best.feasible else {}
    b, r = res.best, res.reference
    if as_json:
        from airfoil_tool.optimize import describe

        print_json({"best": describe(b), "reference": describe(r), "evaluations": res.n_evaluations,
                    "wall_s": res.wall_s, "verification_worst_relative_difference":
                        ver.worst_relative_difference if ver else None,
                    "files": {k: str(v) for k, v in paths.items()}, "warnings": list(warns)})
    else:
        for w in warns:
            print(f"airfoil: warning: {w}", file=sys.stderr)
        print(f"optimize {spec.objective} of {veh.name} under {spec.aero}: {res.n_evaluations} trims in "
              f"{res.wall_s:.0f} s")
        print_table([(label, "yes" if e.feasible else "no", e.omega_rad_s, 100 * e.wing_lift_fraction, e.total_W,
                      100 * e.reduction, ",".join(sorted(e.violations)) or "-")
                     for label, e in (("paper wing", r), *res.others.items(), ("optimized", b))],
                    ["design", "feasible", "omega_rad_s", "lift_%W", "total_W", "reduction_%", "violated"],
                    title="on the same vehicle, model and checks")
        print("winner: " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                     for k, v in b.values.items()))
        if ver is not None:
            print(f"30 s simulation of the winner: {ver.sim_omega_rad_s:.4g} rad/s, {ver.sim_lift_N:.4g} N, "
                  f"{ver.sim_total_W:.4g} W; worst difference from its trim {100 * ver.worst_relative_difference:.2f} %")
        for p in paths.values():
            print(f"wrote {p}")
    if not b.feasible:
        worst = max(b.violations.items(), key=lambda kv: kv[1])[0] if b.violations else b.reason
        print(f"airfoil: no feasible design found; the least-violated constraint of the best candidate: {worst}",
              file=sys.stderr)
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("optimize", help=HELP)(optimize_cmd)
