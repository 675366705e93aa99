"""PX4 ULog files: read into a FlightLog (with pyulog, the optional ``flight`` extra) and written
from one (a minimal ULog v1 writer, no dependency).

Topics read (instance 0 of each):

=========================  ================================================================
topic                      fields
=========================  ================================================================
``vehicle_attitude``       ``q[0..3]`` (Hamilton, body FRD to NED): roll, pitch, yaw (ZYX)
``vehicle_angular_velocity``  ``xyz[2]`` [rad/s]: the yaw rate, at the attitude times
``actuator_outputs``       ``output[k]``: motor commands, the channels up to the last one used
``battery_status``         ``voltage_v`` [V]
``vehicle_local_position`` ``z`` [m, down]: the altitude is its negative
=========================  ================================================================

Times are the ULog microsecond timestamps, in seconds from the first message read
(``t0_unix_s`` is that timestamp: boot time, not Unix time, for a PX4 log). The writer emits the
same topics with only these fields (ULog format: the file header, the flag bits, one format and
one subscription per topic, then the data messages in time order).
"""

from __future__ import annotations

import io
import math
import struct
from pathlib import Path

import numpy as np

from airfoil_tool.errors import EnvironmentProblem, InputError
from airfoil_tool.flight.log import FlightLog

#: the first seven bytes of every ULog file
MAGIC = b"ULog\x01\x12\x35"
#: a ULog file may hold at most this many bytes
MAX_ULOG_BYTES = 256 * 1024 * 1024
TOPICS = ("vehicle_attitude", "vehicle_angular_velocity", "actuator_outputs", "battery_status",
          "vehicle_local_position")
#: outputs per actuator_outputs message (PX4's size)
N_OUTPUTS = 16


def is_ulog(data: bytes) -> bool:
    """The bytes start with the ULog file magic."""
    return data[:7] == MAGIC


def euler_from_quaternion(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll, pitch, yaw [rad] (ZYX Tait-Bryan) of unit quaternions ``q`` (n x 4, w x y z)."""
    w, x, y, z = (q[:, i] for i in range(4))
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def quaternion_from_euler(roll, pitch, yaw) -> np.ndarray:
    """Unit quaternions (n x 4, w x y z) of ZYX angles [rad]; inverse of
    :func:`euler_from_quaternion`."""
    cr, sr = np.cos(np.asarray(roll) / 2), np.sin(np.asarray(roll) / 2)
    cp, sp = np.cos(np.asarray(pitch) / 2), np.sin(np.asarray(pitch) / 2)
    cy, sy = np.cos(np.asarray(yaw) / 2), np.sin(np.asarray(yaw) / 2)
    return np.column_stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def _pyulog():
    try:
        from pyulog import ULog
    except ImportError:
        raise EnvironmentProblem("reading ULog files needs pyulog (pip install 'airfoil-tool[flight]')",
                                 field="log") from None
    return ULog


def parse_ulog(data: bytes, path: str | Path, name: str | None = None) -> FlightLog:
    """The :class:`FlightLog` of the ULog bytes ``data`` of file ``path``."""
    if not is_ulog(data):
        raise InputError("not a ULog file (no ULog header)", path=path)
    ULog = _pyulog()
    try:
        ulog = ULog(io.BytesIO(data), message_name_filter_list=list(TOPICS))
    except Exception as e:  # pyulog raises ULogException, struct.error, IndexError ... on bad files
        raise InputError(f"not a readable ULog file ({type(e).__name__}: {e})", path=path) from None
    sets = {}
    for d in ulog.data_list:
        if d.multi_id == 0 and d.name in TOPICS:
            sets[d.name] = d.data
    if "vehicle_attitude" not in sets or len(sets["vehicle_attitude"]["timestamp"]) == 0:
        found = ", ".join(sorted(sets)) or "none of " + ", ".join(TOPICS)
        raise InputError(f"no vehicle_attitude messages (topics read: {found}): the analysis needs the "
                         "attitude", path=path)
    starts = [float(v["timestamp"][0]) for v in sets.values() if len(v["timestamp"])]
    t0_us = min(starts)
    rel = lambda d: (np.asarray(d["timestamp"], float) - t0_us) * 1e-6  # noqa: E731
    att = sets["vehicle_attitude"]
    q = np.column_stack([np.asarray(att[f"q[{i}]"], float) for i in range(4)])
    n = np.linalg.norm(q, axis=1)
    ok = np.isfinite(n) & (n > 0.5)
    notes = []
    if not ok.all():
        notes.append(f"{int((~ok).sum())} vehicle_attitude samples without a unit quaternion dropped")
    t_att = rel(att)[ok]
    roll, pitch, yaw = euler_from_quaternion(q[ok] / n[ok, None])
    yaw_rate = None
    if "vehicle_angular_velocity" in sets:
        av = sets["vehicle_angular_velocity"]
        tr, r = rel(av), np.asarray(av.get("xyz[2]", []), float)
        if len(tr) >= 2 and len(r) == len(tr):
            yaw_rate = np.interp(t_att, tr, r)
    t_out = np.zeros(0)
    outs = np.zeros((0, 0))
    names: tuple[str, ...] = ()
    if "actuator_outputs" in sets:
        ao = sets["actuator_outputs"]
        cols = [np.asarray(ao[f"output[{k}]"], float) for k in range(N_OUTPUTS) if f"output[{k}]" in ao]
        used = [k for k, c in enumerate(cols) if np.any(np.nan_to_num(c) != 0)]
        last = (max(used) + 1) if used else min(4, len(cols))
        if last:
            t_out = rel(ao)
            outs = np.column_stack(cols[:last])
            names = tuple(f"output[{k}]" for k in range(last))
    else:
        notes.append("no actuator_outputs: no thrust, no armed detection")
    t_v, v = np.zeros(0), np.zeros(0)
    if "battery_status" in sets and "voltage_v" in sets["battery_status"]:
        b = sets["battery_status"]
        t_v, v = rel(b), np.asarray(b["voltage_v"], float)
        okv = np.isfinite(v) & (v > 0)
        t_v, v = t_v[okv], v[okv]
    t_z, alt = np.zeros(0), np.zeros(0)
    if "vehicle_local_position" in sets and "z" in sets["vehicle_local_position"]:
        lp = sets["vehicle_local_position"]
        t_z, alt = rel(lp), -np.asarray(lp["z"], float)
    return FlightLog(name=name or Path(path).name, format="ulog", t0_unix_s=t0_us * 1e-6,
                     attitude_t_s=t_att, roll_rad=roll, pitch_rad=pitch, yaw_rad=yaw,
                     yaw_rate_rad_s=yaw_rate, output_t_s=t_out, outputs=outs, output_names=names,
                     voltage_t_s=t_v, voltage_V=v, altitude_t_s=t_z, altitude_m=alt,
                     notes=tuple(notes))


# --------------------------------------------------------------------------- writing

_FORMATS = {
    "vehicle_attitude": ("uint64_t timestamp;float[4] q;", "<Q4f"),
    "vehicle_angular_velocity": ("uint64_t timestamp;float[3] xyz;", "<Q3f"),
    "actuator_outputs": (f"uint64_t timestamp;uint32_t noutputs;float[{N_OUTPUTS}] output;", f"<QI{N_OUTPUTS}f"),
    "battery_status": ("uint64_t timestamp;float voltage_v;", "<Qf"),
    "vehicle_local_position": ("uint64_t timestamp;float z;", "<Qf"),
}


def _msg(kind: str, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), ord(kind)) + payload


def ulog_bytes(log: FlightLog) -> bytes:
    """A ULog v1 file of ``log`` (the topics of the module docstring; at most 16 outputs)."""
    if log.n_channels > N_OUTPUTS:
        raise InputError(f"{log.n_channels} output channels; a ULog actuator_outputs holds {N_OUTPUTS}",
                         field="outputs")
    us = lambda t: int(round((log.t0_unix_s + float(t)) * 1e6))  # noqa: E731
    out = bytearray(MAGIC + bytes([1]) + struct.pack("<Q", us(0.0)))
    out += _msg("B", bytes(16) + struct.pack("<3Q", 0, 0, 0))
    sys_name = b"airfoil synthetic log"
    key = b"char[%d] sys_name" % len(sys_name)
    out += _msg("I", bytes([len(key)]) + key + sys_name)
    topics = [t for t in TOPICS if t != "vehicle_angular_velocity" or log.yaw_rate_rad_s is not None]
    for t in topics:
        out += _msg("F", f"{t}:{_FORMATS[t][0]}".encode())
    ids = {t: i for i, t in enumerate(topics)}
    for t in topics:
        out += _msg("A", struct.pack("<BH", 0, ids[t]) + t.encode())
    items: list[tuple[int, int, bytes]] = []

    def data(topic, t, *values):
        payload = struct.pack("<H", ids[topic]) + struct.pack(_FORMATS[topic][1], us(t), *values)
        items.append((us(t), len(items), _msg("D", payload)))

    q = quaternion_from_euler(log.roll_rad, log.pitch_rad, log.yaw_rad)
    for i, t in enumerate(log.attitude_t_s):
        data("vehicle_attitude", t, *map(float, q[i]))
        if log.yaw_rate_rad_s is not None:
            data("vehicle_angular_velocity", t, 0.0, 0.0, float(log.yaw_rate_rad_s[i]))
    for i, t in enumerate(log.output_t_s):
        vals = [float(x) for x in log.outputs[i]] + [0.0] * (N_OUTPUTS - log.n_channels)
        data("actuator_outputs", t, log.n_channels, *vals)
    for t, v in zip(log.voltage_t_s, log.voltage_V):
        data("battery_status", t, float(v))
    for t, z in zip(log.altitude_t_s, log.altitude_m):
        data("vehicle_local_position", t, float(-z) if math.isfinite(z) else float("nan"))
    items.sort(key=lambda x: (x[0], x[1]))
    for _, _, b in items:
        out += b
    return bytes(out)
