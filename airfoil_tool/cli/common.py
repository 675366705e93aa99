"""Helpers shared by the command modules: option parsing and output.

Kept light at import time (no numpy/pandas at top level).
"""

from __future__ import annotations

import math
import sys
from typing import Any, Iterable, Sequence

from airfoil_tool.errors import InputError
from airfoil_tool.jsonio import dumps_json  # noqa: F401  (the one JSON writer; re-exported for the commands)


def parse_float(text: str, option: str) -> float:
    """Parse one finite float, or raise an InputError naming ``option``."""
    try:
        v = float(str(text).strip())
    except ValueError:
        raise InputError(f"'{text}' is not a number", option=option) from None
    if not math.isfinite(v):
        raise InputError(f"'{text}' is not a finite number", option=option)
    return v


def parse_number_list(text: str, option: str) -> list[float]:
    """Parse ``"V"``, ``"A,B,C"`` or ``"START:STOP:STEP"`` (STOP included) into floats.

    Thousands may be written with a ``k`` suffix (``30k`` = 30000).
    """
    s = str(text).strip()
    if not s:
        raise InputError("is empty", option=option)

    def num(t: str) -> float:
        t = t.strip()
        mult = 1.0
        if t.lower().endswith("k"):
            t, mult = t[:-1], 1e3
        return parse_float(t, option) * mult

    if ":" in s:
        parts = s.split(":")
        if len(parts) != 3:
            raise InputError(f"'{text}' is not START:STOP:STEP", option=option)
        a, b, step = (num(p) for p in parts)
        if step <= 0:
            raise InputError(f"step in '{text}' must be positive", option=option)
        if b < a:
            raise InputError(f"STOP < START in '{text}'", option=option)
        n = int(math.floor((b - a) / step + 1e-9)) + 1
        if n > 100000:
            raise InputError(f"'{text}' gives {n} values; too many", option=option)
        return [round(a + i * step, 10) for i in range(n)]
    return [num(p) for p in s.split(",") if p.strip()]


def parse_range(text: str, option: str) -> tuple[float, float]:
    """Parse ``"MIN:MAX"`` into a (min, max) pair."""
    parts = str(text).split(":")
    if len(parts) != 2:
        raise InputError(f"'{text}' is not MIN:MAX", option=option)
    lo, hi = parse_float(parts[0], option), parse_float(parts[1], option)
    if hi < lo:
        raise InputError(f"MAX < MIN in '{text}'", option=option)
    return lo, hi


def parse_weights(text: str, option: str) -> tuple[float, float, float]:
    """Parse ``"W1,W2,W3"`` into three floats (their meaning is checked by the library)."""
    parts = str(text).split(",")
    if len(parts) != 3 or not all(p.strip() for p in parts):
        raise InputError(f"'{text}' is not three comma-separated weights W_CLCD,W_CL,W_CPMIN",
                         option=option)
    return tuple(parse_float(p, option) for p in parts)  # type: ignore[return-value]


def parse_id_list(text: str | None, option: str) -> list[str] | None:
    """Parse ``"ID,ID,..."`` into a list of ids (``None`` stays ``None``); an empty list is refused."""
    if text is None:
        return None
    ids = [f.strip() for f in str(text).split(",") if f.strip()]
    if not ids:
        raise InputError("is empty", option=option)
    return ids


def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON (:func:`airfoil_tool.jsonio.dumps_json`) on stdout."""
    sys.stdout.write(dumps_json(obj) + "\n")


def fmt(v: Any, digits: int = 4) -> str:
    """Format a cell: floats to ``digits`` significant figures, NaN as '-'."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if isinstance(v, int) or (f.is_integer() and abs(f) >= 1000):
        return f"{int(f)}"
    if not math.isfinite(f):
        return "-"
    return f"{f:.{digits}g}"


def print_table(rows: Iterable[Sequence[Any]], headers: Sequence[str], title: str | None = None,
                digits: int = 4, file=None) -> None:
    """Print a plain aligned text table (no colours; safe to pipe)."""
    out = file or sys.stdout
    cells = [[fmt(c, digits) for c in r] for r in rows]
    widths = [len(h) for h in headers]
    for r in cells:
        for i, c in enumerate(r):
            widths[i] = max(widths[i], len(c))
    if title:
        out.write(title + "\n")
    out.write("  ".join(h.rjust(w) for h, w in zip(headers, widths)) + "\n")
    out.write("  ".join("-" * w for w in widths) + "\n")
    for r in cells:
        out.write("  ".join(c.rjust(w) for c, w in zip(r, widths)) + "\n")


def progress(iterable=None, total: int | None = None, desc: str = "", disable: bool | None = None):
    """A small stderr progress bar (no dependency). Disabled when stderr is not a TTY."""
    return _Progress(iterable, total, desc, disable)


class _Progress:
    def __init__(self, iterable, total, desc, disable):
        self.iterable = iterable
        self.total = total if total is not None else (len(iterable) if hasattr(iterable, "__len__") else None)
        self.desc = desc
        self.n = 0
        self.disable = (not sys.stderr.isatty()) if disable is None else disable

    def __iter__(self):
        for x in self.iterable:
            yield x
            self.update()
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def update(self, k: int = 1) -> None:
        self.n += k
        if self.disable:
            return
        if self.total:
            frac = min(1.0, self.n / self.total)
            bar = "#" * int(30 * frac)
            sys.stderr.write(f"\r{self.desc} [{bar:<30}] {self.n}/{self.total}")
        else:
            sys.stderr.write(f"\r{self.desc} {self.n}")
        sys.stderr.flush()

    def close(self) -> None:
        if not self.disable and self.n:
            sys.stderr.write("\n")
            sys.stderr.flush()
        self.disable = True
