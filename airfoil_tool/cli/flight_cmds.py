"""CLI command ``airfoil flight``: what the hardware's flight logs say (spin, attitude, thrust, wing
lift)."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

HELP = """Analyse flight logs: MAVLink telemetry CSV exports or PX4 ULog files.

Per log: the armed intervals (motor outputs non-zero), the steady-spin windows (spin at least
--min-spin, within --band of its level, tilt at most --max-tilt, for at least --min-window), and per
window the spin rate (the log's yaw-rate column, else the unwrapped yaw; aliasing flagged), roll and
pitch, the mean motor command, the thrust through the --thrust-stand curve (optionally corrected to
the logged battery voltage with --stand-voltage) and the wing lift L = m g - sum T_i cos(cant_i) of
the --vehicle (the logs do not say which vehicle flew), with its 1-sigma uncertainty (the curve's
residual and the window's spread). Then the mean and std over all windows (trials).

A file that is not a readable log is refused; among several logs it is skipped with a warning.

Example: airfoil flight log1.csv log2.csv --vehicle config-1 --thrust-stand stand.csv --plots figs
"""

FIELDS = {"vehicle": "--vehicle", "min_spin_rad_s": "--min-spin", "band": "--band",
          "min_window_s": "--min-window", "max_tilt_deg": "--max-tilt", "degree": "--fit-degree",
          "stand_voltage_V": "--stand-voltage", "scale": "--thrust-scale", "path": "--plots"}

HEADERS = ["log", "window_s", "spin_rad_s", "roll_std_deg", "pitch_std_deg", "tilt_max_deg", "n_out",
           "command", "thrust_g", "lift_g", "sigma_g", "lift_%W"]
CSV_COLUMNS = ["log", "t_start_s", "t_end_s", "duration_s", "spin_rate_rad_s", "spin_source",
               "spin_rate_yaw_fit_rad_s", "aliasing", "roll_mean_deg", "roll_std_deg", "pitch_mean_deg",
               "pitch_std_deg", "tilt_max_deg", "n_outputs", "command_mean", "voltage_mean_V",
               "motor_thrust_total_N", "motor_thrust_vertical_N", "wing_lift_N", "wing_lift_sigma_N",
               "wing_lift_fraction", "notes"]


def flight_cmd(
    logs: List[Path] = typer.Argument(..., metavar="LOG", help="Flight logs (.csv MAVLink export or .ulg)."),
    vehicle: str = typer.Option(..., "--vehicle", metavar="NAME|FILE",
                                help="The vehicle that flew: preset (config-1, config-2, paper-sim) or a "
                                     "vehicle .toml (mass, gravity, motor cants)."),
    thrust_stand: Optional[Path] = typer.Option(None, "--thrust-stand", metavar="FILE",
                                                help="Thrust-stand table CSV (command, thrust_g); without it "
                                                     "no thrust and no lift."),
    fit_degree: int = typer.Option(2, "--fit-degree", metavar="N", help="Degree of the thrust curve [-]."),
    stand_voltage: Optional[float] = typer.Option(None, "--stand-voltage", metavar="V",
                                                  help="Battery voltage of the stand table [V]: thrust "
                                                       "scaled by (V_log / V)^2."),
    thrust_scale: float = typer.Option(1.0, "--thrust-scale", metavar="FACTOR",
                                       help="Factor on the table's thrust (an in-flight calibration) [-]."),
    min_spin: float = typer.Option(1.0, "--min-spin", metavar="RAD_S",
                                   help="Least spin rate of a steady-spin window [rad/s]."),
    band: float = typer.Option(0.10, "--band", metavar="F",
                               help="Max - min of the spin rate in a window, as a fraction of its level [-]."),
    min_window: float = typer.Option(3.0, "--min-window", metavar="S",
                                     help="Shortest steady-spin window [s]."),
    max_tilt: float = typer.Option(15.0, "--max-tilt", metavar="DEG", help="Largest tilt in a window [deg]."),
    csv: Optional[Path] = typer.Option(None, "--csv", metavar="FILE", help="Window table as CSV (SI columns)."),
    plots: Optional[Path] = typer.Option(None, "--plots", metavar="DIR",
                                         help="Folder for one figure per log (flight_LOG.png)."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
) -> None:
    from airfoil_tool.errors import AirfoilError, collect_warnings, fields_named, warn
    from airfoil_tool.fileio import check_writable

    if csv is not None:
        check_writable(csv, force)
    if plots is not None and plots.exists() and not plots.is_dir():
        from airfoil_tool.errors import InputError

        raise InputError("is a file, not a folder", option="--plots")
    with fields_named(FIELDS), collect_warnings() as warns:
        from airfoil_tool.flight.analysis import analyze_log, summarize_trials
        from airfoil_tool.flight.logfile import read_log
        from airfoil_tool.flight.stand import read_thrust_stand
        from airfoil_tool.sim import load_vehicle

        veh = load_vehicle(vehicle)
        curve = None
        if thrust_stand is not None:
            curve = read_thrust_stand(thrust_stand, degree=fit_degree, stand_voltage_V=stand_voltage,
                                      scale=thrust_scale)
        elif stand_voltage is not None or thrust_scale != 1.0:
            from airfoil_tool.errors import InputError

            raise InputError("applies to a thrust-stand table: give --thrust-stand too",
                             option="--stand-voltage" if stand_voltage is not None else "--thrust-scale")
        pairs, refused = [], []
        for p in logs:
            try:
                log = read_log(p)
            except AirfoilError as e:
                if len(logs) == 1:
                    raise
                refused.append((p, e))
                warn(f"{e}; skipped")
                continue
            a = analyze_log(log, veh, curve, min_spin_rad_s=min_spin, band=band, min_window_s=min_window,
                            max_tilt_deg=max_tilt)
            pairs.append((log, a))
        if not pairs:
            raise refused[0][1]
        summary = summarize_trials([w for _, a in pairs for w in a.windows])
        figs = []
        if plots is not None:  # every figure target is checked before the first file is written
            from airfoil_tool.plots.flight import write_flight_figures

            figs = write_flight_figures(pairs, plots, force)
        if csv is not None:
            _write_csv(csv, [a for _, a in pairs], force)
    _report(veh, curve, [a for _, a in pairs], refused, summary, list(warns), as_json, csv, figs)


def _window_rows(a):
    from airfoil_tool.flight.stand import GRAM_FORCE_N

    g = lambda v: None if v is None else v / GRAM_FORCE_N  # noqa: E731
    if not a.windows:
        return [(a.name, "-", None, None, None, None, None, None, None, None, None, None)]
    return [(a.name, f"{w.t_start_s:.1f}-{w.t_end_s:.1f}", w.spin_rate_rad_s, w.roll_std_deg, w.pitch_std_deg,
             w.tilt_max_deg, w.n_outputs, w.command_mean, g(w.motor_thrust_total_N), g(w.wing_lift_N),
             g(w.wing_lift_sigma_N), None if w.wing_lift_fraction is None else 100 * w.wing_lift_fraction)
            for w in a.windows]


def _write_csv(path, analyses, force):
    import csv as csvmod
    import io

    from airfoil_tool.fileio import write_text

    buf = io.StringIO()
    w = csvmod.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for a in analyses:
        for win in a.windows:
            d = win.to_dict()
            d["log"] = a.name
            d["notes"] = "; ".join(win.notes + ((win.thrust_error,) if win.thrust_error else ()))
            w.writerow(["" if d.get(c) is None else (f"{d[c]:.6g}" if isinstance(d[c], float) else d[c])
                        for c in CSV_COLUMNS])
    write_text(path, buf.getvalue(), force)


def _report(veh, curve, analyses, refused, summary, warns, as_json, csv, figs):
    import sys

    from airfoil_tool.cli.common import fmt, print_json, print_table
    from airfoil_tool.flight.stand import GRAM_FORCE_N

    if as_json:
        print_json({"vehicle": veh.name, "mass_kg": veh.mass_kg,
                    "thrust_stand": curve.to_dict() if curve is not None else None,
                    "logs": [a.to_dict() for a in analyses],
                    "refused": [{"log": str(p), "error": e.message} for p, e in refused],
                    "trials": summary.to_dict(), "warnings": warns})
        return
    for m in warns:
        print(f"airfoil: warning: {m}", file=sys.stderr)
    head = f"flight logs against {veh.name} ({veh.mass_kg * 1000:g} g)"
    if curve is not None:
        d = curve.to_dict()
        head += (f"; thrust curve of degree {curve.degree} through {d['source']}, residual "
                 f"{fmt(d['residual_g'])} g per motor, commands {fmt(d['command_min'])}..{fmt(d['command_max'])}")
        if curve.stand_voltage_V:
            head += f", corrected to the log's voltage from {fmt(curve.stand_voltage_V)} V"
        if curve.scale != 1.0:
            head += f", x {fmt(curve.scale)}"
    else:
        head += "; no thrust-stand table: spin and attitude only"
    rows = [r for a in analyses for r in _window_rows(a)]
    print_table(rows, HEADERS, title=head)
    for a in analyses:
        lines = [f"attitude {fmt(a.attitude_rate_hz, 3)} Hz, motor outputs {fmt(a.output_rate_hz, 3)} Hz, "
                 f"spin from the {a.yaw_source}"]
        lines += list(a.notes)
        for w in a.windows:
            extra = list(w.notes) + ([f"no lift: {w.thrust_error}"] if w.thrust_error else [])
            lines += [f"{w.t_start_s:.1f}-{w.t_end_s:.1f} s: {n}" for n in extra]
        print(f"{a.name}:")
        for ln in lines:
            print(f"  {ln}")
    s = summary
    if s.n_windows:
        txt = f"trials: {s.n_windows} window(s), spin {fmt(s.spin_rate_mean_rad_s)}"
        txt += f" +- {fmt(s.spin_rate_std_rad_s)}" if s.spin_rate_std_rad_s is not None else ""
        txt += " rad/s"
        if s.n_lift:
            txt += (f"; {s.n_lift} with lift: command {fmt(s.command_mean)}, thrust "
                    f"{fmt(s.motor_thrust_mean_N / GRAM_FORCE_N)} g, wing lift {fmt(s.wing_lift_mean_N / GRAM_FORCE_N)}")
            txt += f" +- {fmt(s.wing_lift_std_N / GRAM_FORCE_N)}" if s.wing_lift_std_N is not None else ""
            txt += f" g ({fmt(100 * s.wing_lift_mean_N / (veh.mass_kg * veh.gravity_m_s2))} % of the weight)"
        print(txt)
    else:
        print("trials: no steady-spin window in any log")
    for p in ([csv] if csv is not None else []) + list(figs):
        print(f"wrote {p}")


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("flight", help=HELP)(flight_cmd)
