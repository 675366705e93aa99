"""A flight log from a simulated flight, in the schema of the hardware's telemetry.

:func:`log_from_history` resamples a simulator history (:attr:`SimResult.history
<airfoil_tool.sim.run.SimResult>`: ``t_s``, ``roll_deg``, ``pitch_deg``, ``yaw_rate_rad_s``,
``z_m``, ``f1_N`` .. ``fn_N``) at the telemetry's rates, with the sample-time jitter and sensor
noise of :class:`LogNoise`, and turns each motor's thrust into a motor command through the
inverse of the thrust-stand curve (:meth:`ThrustCurve.command_for`, at the logged battery
voltage when the curve has a stand voltage), rounded to a whole command as the autopilot
reports it. The yaw is the integral of the yaw rate (trapezoid rule), wrapped to [-pi, pi).
The log opens with ``disarmed_s`` of disarmed samples (outputs 0, vehicle at rest) and closes
with one disarmed output sample, like a real flight's arming and disarming.

:func:`write_sim_log` writes it as ``.csv`` (MAVLink CSV schema) or ``.ulg`` (ULog).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airfoil_tool.errors import InputError
from airfoil_tool.flight.log import FlightLog
from airfoil_tool.flight.stand import ThrustCurve


@dataclass(frozen=True)
class LogRates:
    """Message rates [Hz] of the hardware's telemetry exports (measured on them: attitude about
    4.3 Hz, servo outputs and local position about 0.29 Hz, battery about 0.14 Hz)."""
    attitude_hz: float = 4.3
    output_hz: float = 0.29
    battery_hz: float = 0.14
    position_hz: float = 0.29


@dataclass(frozen=True)
class LogNoise:
    """1-sigma noise of the synthetic sensors and sample times (0 everywhere: an exact log)."""
    time_jitter_s: float = 0.02
    attitude_rad: float = 0.001
    yaw_rad: float = 0.003
    yaw_rate_rad_s: float = 0.02
    command: float = 1.0
    voltage_V: float = 0.01
    altitude_m: float = 0.02


EXACT = LogNoise(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def _times(t0: float, t1: float, rate_hz: float, jitter_s: float, rng) -> np.ndarray:
    dt = 1.0 / rate_hz
    t = np.arange(t0 + 0.5 * dt, t1, dt)
    if jitter_s > 0 and len(t):
        t = t + np.clip(rng.normal(0.0, jitter_s, len(t)), -0.4 * dt, 0.4 * dt)
    return t[(t >= t0) & (t <= t1)]


def log_from_history(history, curve: ThrustCurve, *, name: str = "simulated", t0_unix_s: float = 1.7e9,
                     rates: LogRates = LogRates(), noise: LogNoise = LogNoise(), seed: int = 0,
                     voltage_V: float = 11.8, yaw_rate_column: bool = True,
                     disarmed_s: float = 5.0) -> FlightLog:
    """The :class:`FlightLog` of a simulator ``history`` (see the module docstring).

    ``voltage_V``: the battery voltage logged (constant, with noise). ``yaw_rate_column``:
    whether the log carries the yaw rate (as some of the hardware's exports do) or only the yaw.
    ``seed`` fixes the noise. A thrust outside the thrust-stand table is an InputError naming the
    motor and the time.
    """
    cols = [c for c in history.columns if c.startswith("f") and c.endswith("_N") and c[1:-2].isdigit()]
    cols.sort(key=lambda c: int(c[1:-2]))
    for c in ("t_s", "roll_deg", "pitch_deg", "yaw_rate_rad_s", "z_m"):
        if c not in history.columns:
            raise InputError(f"the history has no column {c}", field="history")
    if not cols:
        raise InputError("the history has no motor thrust columns f1_N ..", field="history")
    for k, v in (("attitude_hz", rates.attitude_hz), ("output_hz", rates.output_hz),
                 ("battery_hz", rates.battery_hz), ("position_hz", rates.position_hz)):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"{v!r} Hz must be a rate > 0", field=k)
    if not (math.isfinite(disarmed_s) and disarmed_s >= 0):
        raise InputError(f"{disarmed_s!r} s must be >= 0", field="disarmed_s")
    rng = np.random.default_rng(seed)
    ts = history["t_s"].to_numpy(float)
    T = float(ts[-1] - ts[0])
    pre = float(disarmed_s)
    sim_t = ts - ts[0] + pre                         # log time of each history row
    w = history["yaw_rate_rad_s"].to_numpy(float)
    yaw_sim = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(sim_t))])
    end = pre + T
    ta = _times(0.0, end, rates.attitude_hz, noise.time_jitter_s, rng)
    at = lambda c: np.interp(ta, sim_t, history[c].to_numpy(float))  # noqa: E731
    roll = np.radians(at("roll_deg")) + rng.normal(0, noise.attitude_rad, len(ta))
    pitch = np.radians(at("pitch_deg")) + rng.normal(0, noise.attitude_rad, len(ta))
    yaw_true = np.interp(ta, sim_t, yaw_sim)
    yaw = (yaw_true + rng.normal(0, noise.yaw_rad, len(ta)) + math.pi) % (2 * math.pi) - math.pi
    rate = np.interp(ta, sim_t, w) * (ta >= pre) + rng.normal(0, noise.yaw_rate_rad_s, len(ta))
    to = _times(0.0, end, rates.output_hz, noise.time_jitter_s, rng)
    to = np.append(to, end + 0.5 / rates.output_hz)   # the disarmed sample after landing
    tb = _times(0.0, end, rates.battery_hz, noise.time_jitter_s, rng)
    volts = voltage_V + rng.normal(0, noise.voltage_V, len(tb))
    v_at_out = np.interp(to, tb, volts) if len(tb) else np.full(len(to), voltage_V)
    out = np.zeros((len(to), len(cols)))
    armed = (to >= pre) & (to <= end)
    for k, c in enumerate(cols):
        f = np.interp(to[armed], sim_t, history[c].to_numpy(float))
        try:
            cmd = curve.command_for(f, v_at_out[armed] if curve.stand_voltage_V else None,
                                    what=f"thrust of motor {k + 1}")
        except InputError as e:
            raise InputError(f"{e.message} (at some of t = {', '.join(f'{x - pre:.1f}' for x in to[armed][:3])}"
                             " s ...): the log cannot represent it", field="thrust") from None
        cmd = cmd + rng.normal(0, noise.command, len(cmd))
        lo, hi = curve.command_range
        out[armed, k] = np.clip(np.round(cmd), math.ceil(lo), math.floor(hi))
    tz = _times(0.0, end, rates.position_hz, noise.time_jitter_s, rng)
    z = np.interp(tz, sim_t, history["z_m"].to_numpy(float)) + rng.normal(0, noise.altitude_m, len(tz))
    return FlightLog(name=name, format="mavlink-csv", t0_unix_s=t0_unix_s, attitude_t_s=ta, roll_rad=roll,
                     pitch_rad=pitch, yaw_rad=yaw, yaw_rate_rad_s=rate if yaw_rate_column else None,
                     output_t_s=to, outputs=out, output_names=tuple(f"Servo{k + 1} Output" for k in range(len(cols))),
                     voltage_t_s=tb, voltage_V=volts, altitude_t_s=tz, altitude_m=z)


def log_from_sim(result, curve: ThrustCurve, **kw) -> FlightLog:
    """:func:`log_from_history` of a :class:`~airfoil_tool.sim.run.SimResult` (named after its
    vehicle)."""
    kw.setdefault("name", f"simulated {result.vehicle}")
    return log_from_history(result.history, curve, **kw)


#: the formats a simulated log is written in, by the file's extension
LOG_SUFFIXES = (".csv", ".ulg")


def check_log_path(path: str | Path, force: bool = False) -> Path:
    """``path`` as a Path when a simulated log may be written there: a known extension
    (:data:`LOG_SUFFIXES`, else an InputError naming ``path``), and no existing file unless ``force``."""
    from airfoil_tool.fileio import check_writable

    p = Path(path)
    if p.suffix.lower() not in LOG_SUFFIXES:
        raise InputError(f"'{p.name}': unknown log format '{p.suffix}'; use .csv or .ulg", field="path")
    return check_writable(p, force)


def write_sim_log(result, curve: ThrustCurve, path: str | Path, force: bool = False, **kw) -> Path:
    """Write :func:`log_from_sim` of ``result`` to ``path`` (``.csv`` or ``.ulg``; atomic, an
    existing file only with ``force``). Keywords go to :func:`log_from_history`."""
    from airfoil_tool.flight.logfile import write_log

    p = check_log_path(path, force)
    log = log_from_sim(result, curve, name=p.name, **kw)
    return write_log(log, p, force)
