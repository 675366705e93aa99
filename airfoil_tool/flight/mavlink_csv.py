"""The MAVLink telemetry CSV schema: one row per message, read into and written from a FlightLog.

Columns: ``Timestamp`` (Unix seconds; sub-second in most exports, whole seconds in some) and
``Message Type``; every other column is filled only by the messages that carry it. The columns
this reader uses:

=====================  =====================================================================
message                columns
=====================  =====================================================================
``ATTITUDE``           ``Roll``, ``Pitch``, ``Yaw`` [rad]; ``Yaw Rate (rad/s)`` when present
``SERVO_OUTPUT_RAW``   ``Servo<k> Output`` (motor commands, 0 when disarmed), in header order
``BATTERY_STATUS``     ``Voltage (V)``
``LOCAL_POSITION_NED`` ``Local Z (m)`` (down; the altitude is its negative)
``ALTITUDE``           ``Altitude (m)`` (used for the altitude when there is no local position)
=====================  =====================================================================

Other columns of the exports (``Current (A)``, ``Remaining (%)``, ``Acceleration Z (m/s^2)``,
``Local X (m)``, ``Vibration X``, ``ESC Info`` ...) and other message types are read past. A
file without ``Timestamp`` and ``Message Type`` columns, without ATTITUDE rows, or with a value
that is not a number where a number is read, is refused with one line naming the file (and the
line).
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

import numpy as np

from airfoil_tool.errors import InputError
from airfoil_tool.flight.log import FlightLog, spread_whole_seconds

TIMESTAMP = "Timestamp"
MESSAGE_TYPE = "Message Type"
ATTITUDE = "ATTITUDE"
SERVO_OUTPUT = "SERVO_OUTPUT_RAW"
BATTERY = "BATTERY_STATUS"
LOCAL_POSITION = "LOCAL_POSITION_NED"
ALTITUDE = "ALTITUDE"
ROLL, PITCH, YAW, YAW_RATE = "Roll", "Pitch", "Yaw", "Yaw Rate (rad/s)"
VOLTAGE = "Voltage (V)"
LOCAL_Z = "Local Z (m)"
ALTITUDE_COL = "Altitude (m)"
SERVO_COLUMN = re.compile(r"^Servo(\d+) Output$")
#: the columns of the authors' exports that this reader knows (read or read past)
KNOWN_COLUMNS = frozenset({
    TIMESTAMP, MESSAGE_TYPE, ROLL, PITCH, YAW, YAW_RATE, VOLTAGE, "Current (A)", "Remaining (%)",
    ALTITUDE_COL, "Acceleration Z (m/s^2)", "Local X (m)", "Local Y (m)", LOCAL_Z, "Vibration X",
    "Vibration Y", "Vibration Z", "ESC Data", "ESC Info"})
#: a CSV log may hold at most this many bytes
MAX_CSV_BYTES = 64 * 1024 * 1024


def _num(text: str, path, line: int, column: str) -> float:
    if text is None or text == "":
        return float("nan")
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{column}: '{text[:40]}' is not a number", path=path, line=line) from None


def parse_mavlink_csv(text: str, path: str | Path, name: str | None = None) -> FlightLog:
    """The :class:`FlightLog` of the CSV ``text`` of file ``path`` (see the module docstring)."""
    rows = csv.reader(io.StringIO(text))
    try:
        header = next(rows)
    except StopIteration:
        raise InputError("empty file: no header, no messages", path=path) from None
    except csv.Error as e:
        raise InputError(f"not a CSV file ({e})", path=path, line=1) from None
    header = [h.strip() for h in header]
    if TIMESTAMP not in header or MESSAGE_TYPE not in header:
        shown = ", ".join(h for h in header[:6] if h) or "none"
        raise InputError(f"not a MAVLink telemetry CSV: no '{TIMESTAMP}' and '{MESSAGE_TYPE}' columns "
                         f"(columns: {shown}{', ...' if len(header) > 6 else ''})", path=path, line=1)
    col = {h: i for i, h in enumerate(header)}
    servo = sorted(((int(m.group(1)), h) for h in header if (m := SERVO_COLUMN.match(h))),
                   key=lambda x: col[x[1]])
    servo_names = tuple(h for _, h in servo)
    unknown = [h for h in header if h and h not in KNOWN_COLUMNS and not SERVO_COLUMN.match(h)]
    i_t, i_m = col[TIMESTAMP], col[MESSAGE_TYPE]

    def cell(r, name_):
        i = col.get(name_)
        return r[i].strip() if i is not None and i < len(r) else ""

    stamps, att, att_line, outs, volt, loc, alt = [], [], [], [], [], [], []
    counts: dict[str, int] = {}
    n = 0
    try:
        for line, r in enumerate(rows, start=2):
            if not r or all(not c.strip() for c in r):
                continue
            n += 1
            t = _num(r[i_t].strip() if i_t < len(r) else "", path, line, TIMESTAMP)
            if not math.isfinite(t):
                raise InputError(f"{TIMESTAMP}: missing or not finite", path=path, line=line)
            kind = r[i_m].strip() if i_m < len(r) else ""
            counts[kind] = counts.get(kind, 0) + 1
            stamps.append(t)
            if kind == ATTITUDE:
                if ROLL not in col or PITCH not in col or YAW not in col:
                    raise InputError(f"ATTITUDE rows but no '{ROLL}', '{PITCH}' and '{YAW}' columns",
                                     path=path, line=line)
                yr = _num(cell(r, YAW_RATE), path, line, YAW_RATE) if YAW_RATE in col else float("nan")
                att.append((t, _num(cell(r, ROLL), path, line, ROLL), _num(cell(r, PITCH), path, line, PITCH),
                            _num(cell(r, YAW), path, line, YAW), yr))
                att_line.append(line)
            elif kind == SERVO_OUTPUT and servo_names:
                outs.append([t] + [_num(cell(r, h), path, line, h) for h in servo_names])
            elif kind == BATTERY and VOLTAGE in col:
                volt.append((t, _num(cell(r, VOLTAGE), path, line, VOLTAGE)))
            elif kind == LOCAL_POSITION and LOCAL_Z in col:
                loc.append((t, _num(cell(r, LOCAL_Z), path, line, LOCAL_Z)))
            elif kind == ALTITUDE and ALTITUDE_COL in col:
                alt.append((t, _num(cell(r, ALTITUDE_COL), path, line, ALTITUDE_COL)))
    except csv.Error as e:
        raise InputError(f"not a CSV file ({e})", path=path) from None
    if n == 0:
        raise InputError("no messages: the file holds only the header", path=path)
    if not att:
        kinds = ", ".join(f"{k or '(blank)'} {v}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1])[:5])
        raise InputError(f"no ATTITUDE rows among {n} messages ({kinds}): the analysis needs roll, pitch "
                         "and yaw", path=path)
    notes: list[str] = []
    if unknown:
        notes.append(f"columns not read: {', '.join(unknown)}")
    a = np.array(att, dtype=float)
    good = np.all(np.isfinite(a[:, 1:4]), axis=1)
    if not good.any():
        raise InputError(f"none of the {len(a)} ATTITUDE rows has numbers in all of '{ROLL}', '{PITCH}', "
                         f"'{YAW}'", path=path, line=att_line[0])
    if not good.all():
        notes.append(f"{int((~good).sum())} ATTITUDE rows without roll, pitch or yaw dropped")
    a = a[good]
    ts = np.array(stamps)
    whole = bool(np.all(ts == np.round(ts)))
    t0 = float(ts.min())
    if np.any(np.diff(ts) < 0):
        notes.append("messages out of time order: sorted by timestamp")

    def stream(rows_, width):
        x = np.array(rows_, dtype=float).reshape(-1, width) if rows_ else np.zeros((0, width))
        x = x[np.argsort(x[:, 0], kind="stable")]
        t = x[:, 0] - t0
        if whole:
            t = spread_whole_seconds(t)
        return t, x[:, 1:]

    t_att, av = stream(a.tolist(), 5)
    yaw_rate = None
    if YAW_RATE in col:
        if np.all(np.isfinite(av[:, 3])):
            yaw_rate = av[:, 3]
        elif np.any(np.isfinite(av[:, 3])):
            notes.append(f"'{YAW_RATE}' missing in some ATTITUDE rows: not used")
    t_out, ov = stream(outs, 1 + len(servo_names))
    if ov.size:
        ok = np.all(np.isfinite(ov), axis=1)
        if not ok.all():
            notes.append(f"{int((~ok).sum())} {SERVO_OUTPUT} rows with empty outputs dropped")
        t_out, ov = t_out[ok], ov[ok]
    t_v, vv = stream(volt, 2)
    okv = np.isfinite(vv[:, 0]) & (vv[:, 0] > 0)
    t_v, vv = t_v[okv], vv[okv, 0]
    t_z, zv = stream(loc, 2)
    okz = np.isfinite(zv[:, 0])
    if okz.any():
        t_alt, altitude = t_z[okz], -zv[okz, 0]
    else:
        t_a, av2 = stream(alt, 2)
        oka = np.isfinite(av2[:, 0])
        t_alt, altitude = t_a[oka], av2[oka, 0]
        if oka.any():
            notes.append(f"altitude from {ALTITUDE} (no local position)")
    if not servo_names:
        notes.append("no motor-output columns (Servo<k> Output): no thrust, no armed detection")
    if whole:
        notes.append("timestamps in whole seconds: sample times spread evenly inside each second "
                     "(about 0.1 s uncertain each)")
    return FlightLog(name=name or Path(path).name, format="mavlink-csv", t0_unix_s=t0,
                     attitude_t_s=t_att, roll_rad=av[:, 0], pitch_rad=av[:, 1], yaw_rad=av[:, 2],
                     yaw_rate_rad_s=yaw_rate, output_t_s=t_out, outputs=ov, output_names=servo_names,
                     voltage_t_s=t_v, voltage_V=vv, altitude_t_s=t_alt, altitude_m=altitude,
                     time_resolution_s=1.0 if whole else 0.0, notes=tuple(notes))


# --------------------------------------------------------------------------- writing

def _fmt(v: float) -> str:
    return "" if v is None or not math.isfinite(v) else repr(float(v))


def mavlink_csv_text(log: FlightLog) -> str:
    """The CSV text of ``log`` in the schema of the module docstring (one row per message, in time
    order; commands written as whole numbers)."""
    servo = list(log.output_names) or []
    header = [TIMESTAMP, MESSAGE_TYPE, VOLTAGE, *servo, ALTITUDE_COL, ROLL, PITCH, YAW]
    if log.yaw_rate_rad_s is not None:
        header.append(YAW_RATE)
    header.append(LOCAL_Z)
    idx = {h: i for i, h in enumerate(header)}
    rows: list[tuple[float, int, list[str]]] = []

    def row(t, kind, values: dict):
        r = [""] * len(header)
        r[0] = _fmt(log.t0_unix_s + t)
        r[1] = kind
        for k, v in values.items():
            r[idx[k]] = v
        rows.append((t, len(rows), r))

    for i, t in enumerate(log.attitude_t_s):
        v = {ROLL: _fmt(log.roll_rad[i]), PITCH: _fmt(log.pitch_rad[i]), YAW: _fmt(log.yaw_rad[i])}
        if log.yaw_rate_rad_s is not None:
            v[YAW_RATE] = _fmt(log.yaw_rate_rad_s[i])
        row(t, ATTITUDE, v)
    for i, t in enumerate(log.output_t_s):
        row(t, SERVO_OUTPUT, {h: str(int(round(log.outputs[i, k]))) for k, h in enumerate(servo)})
    for t, v in zip(log.voltage_t_s, log.voltage_V):
        row(t, BATTERY, {VOLTAGE: _fmt(v)})
    for t, z in zip(log.altitude_t_s, log.altitude_m):
        row(t, LOCAL_POSITION, {LOCAL_Z: _fmt(-z)})
    rows.sort(key=lambda x: (x[0], x[1]))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(r for _, _, r in rows)
    return buf.getvalue()
