"""CLI command ``airfoil simulate``: spinning-hover simulation of a vehicle with its wings."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import swirl_option, aero_option, polars_option, vehicle_option, wing_option
from airfoil_tool.errors import InputError


def _steady_rows(r):
    s = r.steady
    p = s["power"]
    pct = lambda x: 100.0 * x  # noqa: E731
    return [
        ("yaw rate", s["yaw_rate_rad_s"], "rad/s"), ("yaw rate", s["yaw_rate_rpm"], "rpm"),
        ("altitude", s["altitude_m"], "m"), ("wing lift", s["wing_lift_N"], "N"),
        ("wing lift / weight", pct(s["wing_lift_fraction"]), "%"),
        ("motor thrust total", s["motor_thrust_total_N"], "N"),
        ("motor thrust vertical", s["motor_thrust_vertical_N"], "N"),
        ("motor yaw torque", s["motor_yaw_torque_Nm"], "N m"),
        ("  canted thrust part", s["motor_yaw_torque_canted_Nm"], "N m"),
        ("  reaction part", s["motor_yaw_torque_reaction_Nm"], "N m"),
        ("wing drag torque", s["wing_drag_torque_Nm"], "N m"),
        ("residual torque", s["residual_torque_Nm"], "N m"),
        ("wing L/D (L / (tau/0.5 m))", s["wing_lift_to_drag"], "-"),
        ("spin settling time (2 %)", s["settling_time_s"], "s"),
        ("P_wing", p["wing_W"], "W"), ("v_i motor", p["motor_induced_velocity_m_s"], "m/s"),
        ("P_thrust", p["thrust_W"], "W"), ("P_yaw", p["yaw_W"], "W"), ("P_total", p["total_W"], "W"),
        ("P_baseline (motor-only)", p["baseline_W"], "W"), ("power reduction", pct(p["reduction"]), "%"),
    ]


#: library fields -> the options of this command
FIELDS = {"duration_s": "--duration", "dt_s": "--dt", "aero": "--aero", "polars": "--polars",
          "paths": "--polars", "spin_rate_rad_s": "--spin-rate", "wing": "--wing",
          "max_spin_rate_rad_s": "--max-spin-rate", "vehicle": "--vehicle", "motor": "--fail-motor",
          "at_s": "--at", "fade_s": "--fade", "remaining": "--remaining", "waypoints": "--waypoints",
          "stand_voltage_V": "--stand-voltage", "max_steps": "--max-steps"}


def _event_rows(e):
    yes = lambda b: "yes" if b else "no"  # noqa: E731
    return [("first event at", e["first_at_s"], "s"), ("altitude loss", e["altitude_loss_m"], "m"),
            ("largest shortfall below the reference", e["altitude_shortfall_max_m"], "m"),
            ("tilt max", e["tilt_max_deg"], "deg"), ("tilt mean", e["tilt_mean_deg"], "deg"),
            ("tilt at the end", e["tilt_end_deg"], "deg"), ("horizontal drift", e["drift_m"], "m"),
            ("horizontal drift max", e["drift_max_m"], "m"), ("thrust saturated", e["saturation_s"], "s"),
            ("spin rate at the event", e["spin_start_rad_s"], "rad/s"),
            ("spin rate at the end", e["spin_end_rad_s"], "rad/s"),
            ("spin bounded", yes(e["spin_bounded"]), "-"), ("recovered", yes(e["recovered"]), "-")]


def simulate_cmd(
    vehicle: str = vehicle_option(),
    wing: Optional[Path] = wing_option(),
    polars: Optional[List[str]] = polars_option(),
    aero: str = aero_option(),
    swirl: Optional[bool] = swirl_option(),
    duration: Optional[float] = typer.Option(None, "--duration", metavar="S",
                                             help="Simulated time [s]; default 30 s, long enough for "
                                                  "paper-sim's altitude loop to settle."),
    dt: float = typer.Option(1e-3, "--dt", metavar="S", help="RK4 time step [s]."),
    spin_rate: Optional[float] = typer.Option(None, "--spin-rate", metavar="RAD_S",
                                              help="Regulate the spin to this yaw rate [rad/s] (needs "
                                                   "independent yaw authority; default: yaw free)."),
    max_spin_rate: Optional[float] = typer.Option(None, "--max-spin-rate", metavar="RAD_S",
                                                  help="Spin-rate check limit [rad/s] (default: the "
                                                       "vehicle's, 10)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object: steady state, checks, "
                                 "failed_checks, warnings, mass; see docs/schemas/simulate.schema.json."),
    csv: Optional[Path] = typer.Option(None, "--csv", metavar="FILE",
                                       help="Write the time history (SI columns) to this CSV file."),
    plots: Optional[Path] = typer.Option(None, "--plots", metavar="DIR",
                                         help="Write the figures (sim_*.png) into this folder."),
    check: bool = typer.Option(False, "--check", help="Exit 1 when a design check fails."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
    plot_old: Optional[Path] = typer.Option(None, "--plot", hidden=True,
                                            help="Deprecated spelling of --plots."),
    fail_motor: Optional[int] = typer.Option(None, "--fail-motor", metavar="N",
                                             help="Lose motor N (1..n, the vehicle file's [[motors]] "
                                                  "order) at --at; the controller drops it from its "
                                                  "allocation."),
    at: Optional[float] = typer.Option(None, "--at", metavar="S", help="Time of the motor loss [s]."),
    fade: float = typer.Option(0.0, "--fade", metavar="S",
                               help="Duration of the motor's logistic fade [s] (0 = at once)."),
    remaining: float = typer.Option(0.0, "--remaining", metavar="FRACTION",
                                    help="Fraction of its thrust the motor keeps (0 = full loss)."),
    waypoints: Optional[Path] = typer.Option(None, "--waypoints", metavar="FILE",
                                             help="Fly these points: a CSV with columns x_m, y_m, z_m, "
                                                  "hold_s (the default --duration is their total hold)."),
    log: Optional[Path] = typer.Option(None, "--log", metavar="FILE",
                                       help="Also write the flight as a telemetry log (.csv, the MAVLink "
                                            "export's columns, or .ulg) that `airfoil flight` reads: "
                                            "attitude, yaw rate, motor commands through --thrust-stand."),
    thrust_stand: Optional[Path] = typer.Option(None, "--thrust-stand", metavar="FILE",
                                                help="Thrust-stand table CSV (command, thrust_g) turning the "
                                                     "simulated thrust into motor commands for --log."),
    stand_voltage: Optional[float] = typer.Option(None, "--stand-voltage", metavar="V",
                                                  help="Battery voltage of the stand table [V] (default: its "
                                                       "voltage_V column)."),
    max_steps: int = typer.Option(2_000_000, "--max-steps", metavar="N",
                                  help="Refuse a run of more time steps than this [-] (--duration / --dt); "
                                       "raise it for a longer run."),
) -> None:
    """Simulate spinning hover: rigid body, canted motors, BEMT wings, altitude control, power budget."""
    import dataclasses

    from airfoil_tool.cli.common import (deprecated_alias, format_number, print_json, print_table,
                                         print_warnings, progress)
    from airfoil_tool.errors import collect_warnings, fields_named
    from airfoil_tool.fileio import atomic_path, check_writable

    plot = deprecated_alias(plots, plot_old, new="--plots", old="--plot")
    if csv is not None:
        check_writable(csv, force)
    plot_files = []
    if plot is not None:
        if plot.exists() and not plot.is_dir():
            raise InputError("is a file, not a folder", option="--plots")
        from airfoil_tool.plots.sim import FIGURES

        plot_files = [plot / f for f in FIGURES]
        for f in plot_files:
            check_writable(f, force)

    curve = None
    if (log is None) != (thrust_stand is None):
        raise InputError("a simulated log needs the thrust-stand table and the log file together",
                         option="--thrust-stand" if thrust_stand is None else "--log")
    if stand_voltage is not None and thrust_stand is None:
        raise InputError("applies to a thrust-stand table: give --thrust-stand too", option="--stand-voltage")
    if log is not None:
        from airfoil_tool.flight.stand import read_thrust_stand
        from airfoil_tool.flight.synthetic import check_log_path

        with fields_named({"path": "--log"}):
            check_log_path(log, force)
        with fields_named(FIELDS):
            curve = read_thrust_stand(thrust_stand, stand_voltage_V=stand_voltage)

    from airfoil_tool.sim import load_vehicle, with_swirl
    from airfoil_tool.sim.checks import failed
    from airfoil_tool.sim.run import DEFAULT_DURATION_S, simulate

    if (fail_motor is None) != (at is None):
        raise InputError("give the motor and the time of its loss together",
                         option="--fail-motor" if fail_motor is None else "--at")
    with fields_named(FIELDS), collect_warnings() as warns:
        veh = with_swirl(load_vehicle(vehicle), swirl)
        events = ()
        if fail_motor is not None:
            from airfoil_tool.sim.events import motor_loss

            events = (motor_loss(fail_motor, at, fade, remaining, len(veh.motors)),)
        if max_spin_rate is not None:
            veh = dataclasses.replace(
                veh, checks=dataclasses.replace(veh.checks, max_spin_rate_rad_s=max_spin_rate))
        wing_table = None
        if wing is not None:
            from airfoil_tool.sim.vehicle import with_wing_table
            from airfoil_tool.wingtable import read_wing_columns

            wing_table = read_wing_columns(wing)
            veh = with_wing_table(veh, wing_table)   # an airframe mass flies the given wing's mass
            if veh.wings.count == 0:
                raise InputError(f"vehicle '{veh.name}' has no wings ([wings] count = 0)", option="--wing")
        from airfoil_tool.polars.formats import load_polar_set

        ps = load_polar_set(polars) if veh.wings.count else None
        wps = ()
        if waypoints is not None:
            from airfoil_tool.sim.waypoints import read_waypoints, total_s

            wps = read_waypoints(waypoints)
        if duration is None:
            duration = total_s(wps) if wps else DEFAULT_DURATION_S
        n_steps = int(round(duration / dt)) if dt > 0 else 0
        bar = progress(total=n_steps, desc="simulate", unit="steps", disable=n_steps < 1000)
        done = [0]

        def tick(k):
            bar.update(k - done[0])
            done[0] = k

        res = simulate(veh, wing_table, ps, aero=aero, duration_s=duration, dt_s=dt, progress=tick,
                       spin_rate_rad_s=spin_rate, events=events, waypoints=wps, max_steps=max_steps)
        tick(n_steps)  # the simulator reports in blocks of steps; the run is complete
        bar.close()
        from airfoil_tool.fileio import all_or_none

        with all_or_none(csv, *plot_files, log):
            if log is not None:
                from airfoil_tool.flight.synthetic import write_sim_log

                write_sim_log(res, curve, log, force=force)
            if csv is not None:
                with atomic_path(csv, force) as tmp:
                    tmp.write_text(res.records.to_csv("%.6g"), encoding="utf-8")
            if plot is not None:
                from airfoil_tool.plots import sim as sim_plots

                sim_plots.write_figures(res, veh, plot, force=force)
    all_warn = list(dict.fromkeys(list(warns) + res.warnings))
    bad = failed(res.checks)
    if as_json:
        out = res.to_json()
        out["warnings"] = all_warn
        out["failed_checks"] = bad
        out["mass"] = veh.mass_parts()
        print_json(out)
    else:
        print_warnings(all_warn)
        mp = veh.mass_parts()
        mass = format_number(mp["mass_kg"]) + " kg" + (
            "" if mp["wings_mass_kg"] is None else
            f" = {format_number(mp['mass_without_wings_kg'])} kg without wings + "
            f"{format_number(mp['wings_mass_kg'])} kg of {veh.wings.count} wings by {mp['wings_mass_basis']}")
        print(f"vehicle {res.vehicle} ({mass}), aero {res.aero}, "
              f"{format_number(res.duration_s)} s simulated in {res.wall_s:.2f} s "
              f"(steady = mean of the last 15 %)")
        print_table(_steady_rows(res), ["quantity", "steady", "unit"])
        print()
        if "waypoints" in res.steady:
            print_table([(w["leg"], w["x_m"], w["y_m"], w["z_m"], w["start_s"], w["rms_error_m"],
                          w["max_error_m"], w["end_error_m"], w["reach_s"]) for w in res.steady["waypoints"]],
                        ["leg", "x_m", "y_m", "z_m", "start_s", "rms_error_m", "max_error_m",
                         "end_error_m", "reach_s"], title="waypoints (error = distance to the leg's point)")
            print()
        if "events" in res.steady:
            ev = res.steady["events"]
            print_table(_event_rows(ev), ["after_the_events", "value", "unit"], title="events")
            if ev["reason"]:
                print(f"not recovered: {ev['reason']}")
            print()
        print_table([(c["name"], "ok" if c["ok"] else "FAIL", c["value"], c["limit"])
                     for c in res.checks], ["check", "result", "value", "limit"], title="checks")
        if csv is not None:
            print(f"wrote {csv}")
        if log is not None:
            print(f"wrote {log}")
        for f in plot_files:
            print(f"wrote {f}")
    if check and bad:
        import sys

        print(f"airfoil: check failed: {', '.join(bad)}", file=sys.stderr)
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("simulate")(simulate_cmd)
