"""The wing table: the radial section table that ``airfoil planform`` writes and
``airfoil simulate --wing`` reads (paper Sec. "Wing Planform Design for Spinning Hover",
Table "wing_radial_sections", extended with the inflow angle and the pitch).

Columns (SI, angles in degrees as named):

=================  ===========================================================
``r_m``            station radius from the hub (spin) axis, m
``V_m_s``          tangential speed omega*r, m/s
``Re``             Reynolds number rho*V*c/mu (V = omega*r), -
``foil``           foil id of the section
``alpha_deg``      angle of attack held at the station (alpha*), deg
``phi_deg``        inflow angle atan2(v_i, omega*r) from the hover BEM, deg
``pitch_deg``      geometric pitch (twist) alpha + phi, deg
``chord_m``        chord, m
``cl``, ``cd``     section coefficients at (Re, alpha), -
``cl_cd``          cl/cd, -
``lift_N_per_m``   0.5*rho*V^2*c*cl, N/m (per unit span, V = omega*r)
``drag_N_per_m``   0.5*rho*V^2*c*cd, N/m
=================  ===========================================================

Files: CSV with a header row (the columns above first, then any extra columns such as
``F`` and ``v_i_m_s``), or the JSON written by ``airfoil planform --export json`` (its
``table`` list of row objects).
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from airfoil_tool.columns import Columns
from airfoil_tool.errors import InputError
from airfoil_tool.fileio import atomic_path

WING_COLUMNS = ["r_m", "V_m_s", "Re", "foil", "alpha_deg", "phi_deg", "pitch_deg", "chord_m",
                "cl", "cd", "cl_cd", "lift_N_per_m", "drag_N_per_m"]

#: the minimum a table must carry (plus one of ``pitch_deg`` / ``alpha_deg``)
REQUIRED_COLUMNS = ["r_m", "chord_m", "foil"]
#: the largest wing table read [bytes]
MAX_TABLE_BYTES = 4 << 20
_TEXT_COLUMNS = {"foil"}


def _rows_from_csv(text: str, path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    lines = text.splitlines()
    reader = csv.reader(io.StringIO("\n".join(lines) + "\n", newline=""))   # any line ends
    header: list[str] | None = None
    rows: list[tuple[int, list[str]]] = []
    while True:
        try:
            row = next(reader)
        except StopIteration:
            break
        except csv.Error as e:
            raise InputError(f"not a readable CSV row ({e})", path=path, line=reader.line_num) from None
        lineno = reader.line_num
        if not row or all(not c.strip() for c in row):
            continue
        if row[0].lstrip().startswith("#"):
            continue
        if header is None:
            header = [c.strip() for c in row]
            continue
        rows.append((lineno, [c.strip() for c in row]))
    if header is None:
        raise InputError("empty wing table (no header row)", path=path, line=1 if lines else None)
    return header, rows


def _rows_from_json(text: str, path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"not valid JSON: {e.msg}", path=path, line=e.lineno) from None
    table = obj.get("table") if isinstance(obj, dict) else obj
    if not isinstance(table, list) or not all(isinstance(r, dict) for r in table):
        raise InputError("JSON wing table needs a 'table' list of row objects", path=path)
    header: list[str] = []
    for r in table:
        for k in r:
            if k not in header:
                header.append(k)
    rows = []
    for i, r in enumerate(table):
        rows.append((i + 1, ["" if r.get(k) is None else str(r.get(k)) for k in header]))
    return header, rows


def read_wing_table(path) -> "pd.DataFrame":  # noqa: F821
    """Read a wing table (CSV, or the planform JSON) into a DataFrame sorted by ``r_m``, its
    ``attrs["source"]`` the file: :func:`read_wing_columns` as a pandas DataFrame."""
    df = read_wing_columns(path).to_frame()
    df.attrs["source"] = str(Path(path))
    return df


def read_wing_columns(path) -> Columns:
    """Read a wing table (CSV, or the planform JSON) into a :class:`~airfoil_tool.columns.Columns`
    table sorted by ``r_m`` (without pandas).

    Needs at least ``r_m``, ``chord_m``, ``foil`` and one of ``pitch_deg`` / ``alpha_deg``.
    Every numeric cell must be a finite number (empty cells become NaN only in optional
    columns), ``r_m`` >= 0 and unique, ``chord_m`` > 0. Raises :class:`InputError` naming
    the file and the line (for JSON: the row number) otherwise. A column that is not all
    numbers is kept as text (``foil``, ``profile`` and extra columns).
    """
    from airfoil_tool.fileio import read_regular

    p = Path(path)
    data = read_regular(p, MAX_TABLE_BYTES, "wing table")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("is not UTF-8 text", path=p) from None
    if p.suffix.lower() == ".json" or text.lstrip().startswith(("{", "[")):
        header, rows = _rows_from_json(text, p)
        hdr_line = None
    else:
        header, rows = _rows_from_csv(text, p)
        hdr_line = 1
    dup = {c for c in header if header.count(c) > 1}
    if dup:
        raise InputError(f"duplicate column(s) {', '.join(sorted(dup))}", path=p, line=hdr_line)
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise InputError(f"missing column(s) {', '.join(missing)} (a wing table needs r_m, chord_m, "
                         f"foil and pitch_deg or alpha_deg)", path=p, line=hdr_line)
    if "pitch_deg" not in header and "alpha_deg" not in header:
        raise InputError("needs a pitch_deg or an alpha_deg column", path=p, line=hdr_line)
    if not rows:
        raise InputError("wing table has no rows", path=p, line=hdr_line)
    must = set(REQUIRED_COLUMNS) | ({"pitch_deg"} if "pitch_deg" in header else {"alpha_deg"})
    data: dict[str, list] = {c: [] for c in header}
    seen_r: dict[float, int] = {}
    for lineno, row in rows:
        if len(row) != len(header):
            raise InputError(f"{len(row)} fields, the header has {len(header)}", path=p, line=lineno)
        for c, cell in zip(header, row):
            if c in _TEXT_COLUMNS:
                if c in must and not cell:
                    raise InputError(f"empty {c}", path=p, line=lineno)
                data[c].append(cell)
                continue
            if cell == "" or cell.lower() in ("nan", "null", "none"):
                if c in must:
                    raise InputError(f"empty {c}", path=p, line=lineno)
                data[c].append(float("nan"))
                continue
            try:
                v = float(cell)
            except ValueError:
                if c in WING_COLUMNS:
                    raise InputError(f"{c} '{cell}' is not a number", path=p, line=lineno) from None
                data[c].append(cell)  # extra text column: keep as is
                continue
            if not math.isfinite(v):
                raise InputError(f"{c} '{cell}' is not a finite number", path=p, line=lineno)
            data[c].append(v)
        r = data["r_m"][-1]
        if r < 0:
            raise InputError(f"r_m {r:g} < 0", path=p, line=lineno)
        if r in seen_r:
            raise InputError(f"r_m {r:g} repeats the station at line {seen_r[r]}", path=p, line=lineno)
        seen_r[r] = lineno
        if not data["chord_m"][-1] > 0:
            raise InputError(f"chord_m {data['chord_m'][-1]:g} must be > 0", path=p, line=lineno)
    cols = {}
    for c in header:
        v = data[c]
        if c not in _TEXT_COLUMNS and all(isinstance(x, float) for x in v):
            cols[c] = np.array(v, dtype=float)
        else:
            cols[c] = np.array(v, dtype=object)
    order = np.argsort(cols["r_m"], kind="stable")
    return Columns({c: v[order] for c, v in cols.items()}, source=str(p))


def table_source(table) -> str | None:
    """The file a wing table was read from: a :class:`~airfoil_tool.columns.Columns` table's
    ``source``, a DataFrame's ``attrs["source"]`` (:func:`read_wing_table`), else None."""
    return getattr(table, "source", None) or getattr(table, "attrs", {}).get("source")


def write_wing_table(table, path, force: bool = False) -> Path:
    """Write ``table`` (:class:`~airfoil_tool.columns.Columns`, or a pandas DataFrame) as a
    wing-table CSV sorted by ``r_m``: the :data:`WING_COLUMNS` present first, then extras.

    Floats are written at full precision (``repr``), so :func:`read_wing_columns` gives the
    same numbers back. Atomic; refuses to overwrite unless ``force``.
    """
    t = Columns.of(table)
    missing = [c for c in REQUIRED_COLUMNS if c not in t.columns]
    if missing or ("pitch_deg" not in t.columns and "alpha_deg" not in t.columns):
        raise InputError(f"wing table lacks column(s) {', '.join(missing or ['pitch_deg/alpha_deg'])}")
    cols = [c for c in WING_COLUMNS if c in t.columns] + [c for c in t.columns if c not in WING_COLUMNS]
    text = t[cols].sort_by("r_m").to_csv()
    with atomic_path(path, force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
