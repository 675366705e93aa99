"""CLI command ``airfoil stability``: the spinning equilibrium's attitude modes and spin limit."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import swirl_option, aero_option, polars_option, vehicle_option, wing_option
from airfoil_tool.errors import InputError

HELP = """Stability of the spinning equilibrium: the closed loop linearized about the trim.

Trims the vehicle, linearizes its attitude loop (gyroscopic coupling, the reduced-attitude
controller, motor lag and control delay) analytically and the simulator's own right-hand side by
finite differences, and prints the eigenvalues of both routes, the damping and nutation frequency,
and the spin rate at which the loop loses stability. --sweep spin-rate=START:STOP:STEP (the cant
trimmed at each point) or cant=START:STOP:STEP [deg] prints one row per value; --plot draws the
eigenvalues against the spin rate. Exit 1 when the trim is unstable.

Example: airfoil stability --vehicle paper-sim --motor-lag 0.03 --delay 0.02
"""

FIELDS = {"aero": "--aero", "polars": "--polars", "paths": "--polars", "vehicle": "--vehicle",
          "tau_m_s": "--motor-lag", "delay_s": "--delay", "sweep": "--sweep", "cant_deg": "--sweep",
          "spin_rate_rad_s": "--sweep", "wing": "--wing", "path": "--plot"}


def stability_cmd(
    vehicle: str = vehicle_option(),
    wing: Optional[Path] = wing_option(),
    polars: Optional[List[str]] = polars_option(),
    aero: str = aero_option(),
    swirl: Optional[bool] = swirl_option(),
    motor_lag: Optional[float] = typer.Option(None, "--motor-lag", metavar="S",
                                              help="First-order motor thrust lag [s] (default the vehicle's, 0)."),
    delay: Optional[float] = typer.Option(None, "--delay", metavar="S",
                                          help="Control delay [s] (default the vehicle's, 0)."),
    sweep: Optional[str] = typer.Option(None, "--sweep", metavar="NAME=START:STOP:STEP",
                                        help="spin-rate [rad/s] or cant [deg] (grid, STOP included)."),
    plot: Optional[Path] = typer.Option(None, "--plot", metavar="FILE",
                                        help="Eigenvalues against the spin rate (.png, .svg or .pdf)."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
) -> None:
    from airfoil_tool.cli.common import parse_number_list
    from airfoil_tool.errors import collect_warnings, fields_named
    from airfoil_tool.fileio import check_writable

    grid = None
    if sweep is not None:
        name, eq, text = sweep.partition("=")
        name = name.strip().lower()
        if not eq or name not in ("spin-rate", "cant"):
            raise InputError(f"'{sweep}' is not spin-rate=START:STOP:STEP or cant=START:STOP:STEP",
                             option="--sweep")
        grid = (name, parse_number_list(text, "--sweep"))
    if plot is not None:
        check_writable(plot, force)
    with fields_named(FIELDS), collect_warnings() as warns:
        from airfoil_tool import stability as S
        from airfoil_tool import trim as T
        from airfoil_tool.polars.formats import load_polar_set
        from airfoil_tool.sim import load_vehicle, with_swirl
        from airfoil_tool.sim.run import build_wing_model

        veh = with_swirl(load_vehicle(vehicle), swirl)
        wing_table = None
        if wing is not None:
            from airfoil_tool.sim.vehicle import with_wing_table
            from airfoil_tool.wingtable import read_wing_columns

            wing_table = read_wing_columns(wing)
            veh = with_wing_table(veh, wing_table)   # an airframe mass flies the given wing's mass
        model = build_wing_model(veh, wing_table, load_polar_set(polars) if veh.wings.count else None, aero)
        rep = S.analyse(veh, model, tau_m_s=motor_lag, delay_s=delay)
        rows = []
        if grid is not None:
            name, values = grid
            for x in values:
                t = T.trim_cant(veh, model, x) if name == "spin-rate" else T.trim(T.with_cant(veh, x), model)
                w = x if name == "spin-rate" else t.omega_rad_s
                pt = S.spin_sweep(rep.loop, [w])[0] if w == w and w != float("inf") else None
                rows.append({"value": x, "trim_ok": t.ok, "omega_rad_s": w,
                             "cant_deg": next((c for c in t.cant_deg if c), 0.0),
                             **({k: v for k, v in pt.to_dict().items() if k != "modes"} if pt else {}),
                             "reason": t.reason})
        if plot is not None:
            from airfoil_tool.plots.stability import plot_root_locus

            import numpy as np

            top = max(15.0, 1.5 * rep.spin_limit_rad_s if rep.spin_limit_rad_s < 1e3 else 15.0)
            plot_root_locus(S.spin_sweep(rep.loop, np.linspace(0.0, top, 121)), rep, plot, force=force)
    _print(rep, rows, grid, list(warns), as_json, plot)
    if not rep.stable:
        raise typer.Exit(1)


def _print(rep, rows, grid, warns, as_json, plot):
    import sys

    from airfoil_tool.cli.common import print_json, print_table

    if as_json:
        print_json({**rep.to_dict(), "sweep": grid[0] if grid else None, "rows": rows, "warnings": warns})
        return
    for w in warns:
        print(f"airfoil: warning: {w}", file=sys.stderr)
    L = rep.loop
    print(f"stability of {rep.vehicle} at its {rep.aero} trim, omega = {rep.omega_rad_s:.4g} rad/s "
          f"(a = (Izz - Ixx)/Ixx = {(L.Izz - L.Ixx) / L.Ixx:.3f}; KP {L.kp_Nm_rad:.3g} N m/rad, "
          f"KD {L.kd_Nm_s_rad:.3g} N m s/rad; motor lag {L.tau_m_s:g} s, delay {L.delay_s:g} s)")
    print_table([(a.re, a.im, a.freq_hz, a.damping, b.re, b.im) for a, b in rep.paired],
                ["re_1_s", "im_rad_s", "freq_Hz", "damping", "numerical_re_1_s", "numerical_im_rad_s"],
                title="attitude modes (analytic | simulator Jacobian)")
    lim = rep.spin_limit_rad_s
    print(f"routes agree to {rep.max_route_difference:.2g}; the attitude loop is "
          f"{'stable' if rep.stable else 'UNSTABLE'} at the trim; it loses stability at "
          + (f"{lim:.3g} rad/s" if lim < float('inf') else "no spin rate below 100 rad/s"))
    if grid is not None:
        name = grid[0]
        print_table([(r["value"], "yes" if r["trim_ok"] else "no", r["omega_rad_s"], r["cant_deg"],
                      r.get("max_re_1_s"), r.get("min_damping"), r.get("nutation_hz"),
                      "yes" if r.get("stable") else "no") for r in rows],
                    [f"{name} [{'rad/s' if name == 'spin-rate' else 'deg'}]", "trim", "omega_rad_s", "cant_deg",
                     "max_re_1_s", "min_damping", "nutation_Hz", "stable"], title=f"against {name}")
    if plot is not None:
        print(f"wrote {plot}")


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("stability", help=HELP)(stability_cmd)
