"""CLI command ``airfoil trim``: the steady spin solved directly, and sweeps of it."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import (swirl_option, aero_option, polars_option, scheduler_option, vehicle_option, wing_option,
                                     workers_option)
from airfoil_tool.errors import InputError

HELP = """The spinning equilibrium without time stepping.

Solves the torque balance (W - L(omega)) g_arm = Q(omega) of the vehicle's motors (the
controller's allocation) against its wings (the simulator's wing loads), and prints the spin rate,
wing lift and its share of the weight, thrust per motor, the torques and the paper's power budget.
With --spin-rate it finds the cant of the canted motors that trims there. --sweep NAME=START:STOP:STEP
varies cant [deg], spin-rate [rad/s], mass [kg], chord-scale [-] or pitch-offset [deg] and prints one
row per value. Exit 1 when there is no equilibrium (every swept value, for a sweep).

Example: airfoil trim --vehicle paper-sim --sweep cant=10:70:5 --plot cant.png
"""

FIELDS = {"aero": "--aero", "polars": "--polars", "paths": "--polars", "vehicle": "--vehicle",
          "spin_rate_rad_s": "--spin-rate", "sweep": "--sweep", "cant_deg": "--sweep", "wing": "--wing",
          "path": "--plot", "workers": "--workers", "scheduler": "--scheduler"}

ROW_HEADERS = ["value", "ok", "omega_rad_s", "cant_deg", "wing_lift_N", "lift_%W", "thrust_max_N",
               "total_W", "reduction_%"]


def _parse_sweep(text: str):
    from airfoil_tool.cli.common import parse_number_list

    name, eq, grid = str(text).partition("=")
    if not eq or not grid.strip():
        raise InputError(f"'{text}' is not NAME=START:STOP:STEP", option="--sweep")
    return name.strip().lower(), parse_number_list(grid, "--sweep")


def trim_cmd(
    vehicle: str = vehicle_option(),
    wing: Optional[Path] = wing_option(),
    polars: Optional[List[str]] = polars_option(),
    aero: str = aero_option(),
    swirl: Optional[bool] = swirl_option(),
    spin_rate: Optional[float] = typer.Option(None, "--spin-rate", metavar="RAD_S",
                                              help="Target spin rate [rad/s]: find the cant that trims there."),
    sweep: Optional[str] = typer.Option(None, "--sweep", metavar="NAME=START:STOP:STEP",
                                        help="Sweep cant [deg], spin-rate [rad/s], mass [kg], chord-scale [-] "
                                             "or pitch-offset [deg] (grid, STOP included)."),
    plot: Optional[Path] = typer.Option(None, "--plot", metavar="FILE",
                                        help="Figure of the sweep (.png, .svg or .pdf)."),
    csv: Optional[Path] = typer.Option(None, "--csv", metavar="FILE", help="Sweep table as CSV (SI columns)."),
    workers: int = workers_option(1, "the trims of a sweep"),
    scheduler: Optional[str] = scheduler_option("the trims of a sweep"),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
) -> None:
    from airfoil_tool.errors import collect_warnings, fields_named
    from airfoil_tool.fileio import check_writable

    if spin_rate is not None and sweep is not None:
        raise InputError("give --spin-rate or --sweep, not both", option="--sweep")
    if plot is not None and sweep is None:
        raise InputError("draws a sweep: give --sweep too", option="--plot")
    if scheduler is not None and sweep is None:
        raise InputError("runs the trims of a sweep: give --sweep too", option="--scheduler")
    sweep_def = _parse_sweep(sweep) if sweep is not None else None
    for p in (plot, csv):
        if p is not None:
            check_writable(p, force)
    with fields_named(FIELDS), collect_warnings() as warns:
        from airfoil_tool import trim as T
        from airfoil_tool.polars.formats import load_polar_set
        from airfoil_tool.sim import load_vehicle, with_swirl
        from airfoil_tool.sim.run import build_wing_model

        if sweep_def is not None and sweep_def[0] not in T.SWEEPS:
            raise InputError(f"unknown sweep '{sweep_def[0]}' (known: {', '.join(T.SWEEPS)})", field="sweep")
        veh = with_swirl(load_vehicle(vehicle), swirl)
        wing_table = None
        if wing is not None:
            from airfoil_tool.sim.vehicle import with_wing_table
            from airfoil_tool.wingtable import read_wing_columns

            wing_table = read_wing_columns(wing)
            veh = with_wing_table(veh, wing_table)   # an airframe mass flies the given wing's mass
        ps = load_polar_set(polars) if veh.wings.count else None
        model = build_wing_model(veh, wing_table, ps, aero)
        if sweep_def is not None:
            from airfoil_tool.executor_dask import executor_from

            results = T.sweep(veh, model, *sweep_def, executor=executor_from(workers, scheduler))
        elif spin_rate is not None:
            results = [(spin_rate, T.trim_cant(veh, model, spin_rate))]
        else:
            results = [(None, T.trim(veh, model))]
        rows = T.sweep_rows([(v if v is not None else float("nan"), t) for v, t in results])
        if csv is not None:
            import pandas as pd

            from airfoil_tool.fileio import atomic_path

            with atomic_path(csv, force) as tmp:
                pd.DataFrame(rows, columns=T.SWEEP_COLUMNS).to_csv(tmp, index=False, float_format="%.6g")
        if plot is not None:
            from airfoil_tool.plots.trim import plot_sweep

            name = sweep_def[0]
            plot_sweep(rows, name, T.SWEEPS[name], plot, force=force,
                       title=f"{veh.name}, {aero} aero: trim against {name}",
                       thrust_max_N=min(m.thrust_max_N for m in veh.motors))
    _report(veh, aero, sweep_def, results, rows, list(warns), as_json, csv, plot)
    if not any(t.ok for _, t in results):
        raise typer.Exit(1)


def _report(veh, aero, sweep_def, results, rows, warns, as_json, csv, plot):
    import sys

    from airfoil_tool.cli.common import print_json, print_table

    if as_json:
        print_json({"vehicle": veh.name, "aero": aero, "sweep": sweep_def[0] if sweep_def else None,
                    "results": [dict(t.to_dict(), value=v) for v, t in results], "warnings": warns})
        return
    for w in warns:
        print(f"airfoil: warning: {w}", file=sys.stderr)
    if sweep_def is None:
        t = results[0][1]
        if not t.ok:
            print(f"airfoil: no equilibrium: {t.reason}", file=sys.stderr)
            return
        p = t.power
        canted = sorted({c for c in t.cant_deg if c})
        print(f"trim of {veh.name} ({veh.mass_kg:g} kg), {aero} aero"
              + (f", cant {', '.join(f'{c:.3f}' for c in canted)} deg" if canted else ""))
        body = [("spin rate", t.omega_rad_s, "rad/s"), ("spin rate", t.omega_rad_s * 30 / 3.141592653589793, "rpm"),
                ("wing lift", t.wing_lift_N, "N"), ("wing lift / weight", 100 * t.wing_lift_fraction, "%"),
                ("wing drag torque", t.wing_torque_Nm, "N m"),
                ("lift / torque L/Q", t.lift_to_torque_1_m, "1/m"), ("g_arm", t.g_arm_m, "m"),
                ("closed form L/W", 100 * t.closed_form_lift_fraction, "%")]
        body += [(f"motor {i + 1} thrust", f, "N") for i, f in enumerate(t.thrust_per_motor_N)]
        body += [("motor yaw torque", t.motor_yaw_torque_Nm, "N m"),
                 ("  canted thrust part", t.motor_yaw_canted_Nm, "N m"),
                 ("  reaction part", t.motor_yaw_reaction_Nm, "N m"),
                 ("P_wing", p["wing_W"], "W"), ("P_thrust", p["thrust_W"], "W"), ("P_yaw", p["yaw_W"], "W"),
                 ("P_total", p["total_W"], "W"), ("P_baseline (motor-only)", p["baseline_W"], "W"),
                 ("power reduction", 100 * p["reduction"], "%")]
        print_table(body, ["quantity", "trim", "unit"])
        if t.reason:
            print(f"note: {t.reason}")
        return
    name = sweep_def[0]
    from airfoil_tool.trim import SWEEPS

    print_table([(r["value"], "yes" if r["ok"] else "no", r["omega_rad_s"], r["cant_deg"], r["wing_lift_N"],
                  100 * r["wing_lift_fraction"], r["thrust_max_motor_N"], r["total_W"], 100 * r["reduction"])
                 for r in rows], [f"{name} [{SWEEPS[name]}]"] + ROW_HEADERS[1:],
                title=f"trim of {veh.name}, {aero} aero, against {name}")
    for r in rows:
        if not r["ok"]:
            print(f"  {name} = {r['value']:g}: no equilibrium: {r['reason']}")
    for p in (csv, plot):
        if p is not None:
            print(f"wrote {p}")


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("trim", help=HELP)(trim_cmd)
