"""Flight-log files: one reader that tells the format by content, one writer by extension.

:func:`read_log` reads a PX4 ULog file (by its magic bytes, any extension) or a MAVLink
telemetry CSV export (text), refusing with one line naming the file: a missing, empty or
oversized file, a binary that is not a ULog, a CSV that is not the telemetry schema, a log
without attitude. :func:`write_log` writes ``.csv`` (the MAVLink CSV schema) or ``.ulg``.
"""

from __future__ import annotations

from pathlib import Path

from airfoil_tool.errors import InputError
from airfoil_tool.flight.log import FlightLog

#: the log formats by file extension (for writing)
LOG_SUFFIXES = (".csv", ".ulg")


def read_log(path: str | Path, max_bytes: int | None = None) -> FlightLog:
    """The :class:`FlightLog` of the file ``path`` (ULog or MAVLink CSV, told by content).

    ``max_bytes`` caps the file size (default :data:`~airfoil_tool.flight.ulog.MAX_ULOG_BYTES`
    for ``.ulg`` files, :data:`~airfoil_tool.flight.mavlink_csv.MAX_CSV_BYTES` otherwise).
    """
    from airfoil_tool.fileio import read_regular
    from airfoil_tool.flight.mavlink_csv import MAX_CSV_BYTES, parse_mavlink_csv
    from airfoil_tool.flight.ulog import MAX_ULOG_BYTES, is_ulog, parse_ulog

    p = Path(path)
    ulg = p.suffix.lower() == ".ulg"
    cap = max_bytes if max_bytes is not None else (MAX_ULOG_BYTES if ulg else MAX_CSV_BYTES)
    data = read_regular(p, cap, what="flight log")
    if not data:
        raise InputError("empty file: not a flight log", path=p)
    if is_ulog(data):
        return parse_ulog(data, p)
    if ulg:
        raise InputError("not a ULog file (no ULog header)", path=p)
    if b"\x00" in data[:65536]:
        raise InputError("a binary file, neither a MAVLink telemetry CSV nor a ULog file", path=p)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("not UTF-8 text, nor a ULog file", path=p) from None
    return parse_mavlink_csv(text, p)


def write_log(log: FlightLog, path: str | Path, force: bool = False) -> Path:
    """Write ``log`` to ``path``: ``.csv`` the MAVLink CSV schema, ``.ulg`` a ULog file (atomic;
    an existing file only with ``force``)."""
    from airfoil_tool.fileio import write_bytes, write_text

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".csv":
        from airfoil_tool.flight.mavlink_csv import mavlink_csv_text

        return write_text(p, mavlink_csv_text(log), force)
    if suffix == ".ulg":
        from airfoil_tool.flight.ulog import ulog_bytes

        return write_bytes(p, ulog_bytes(log), force)
    raise InputError(f"'{p.name}': unknown log format '{p.suffix}'; use {' or '.join(LOG_SUFFIXES)}",
                     field="path")
