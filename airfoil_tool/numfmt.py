"""The one number style of everything the toolkit prints: tables, titles and warnings.

Rules (the table of ``docs/cli.md``):

* Reynolds numbers (:func:`format_re`): below 1e6 and a whole thousand, ``60k``; otherwise
  three significant figures in powers of ten with at least one decimal and the trailing zeros
  dropped: ``2.51e4``, ``6.05e4``, ``1.0e6``, ``1.25e6``.
* Other numbers (:func:`format_number`): ``digits`` significant figures (4 unless a table asks
  for more); a magnitude below :data:`ZERO_TOL` prints as ``0`` (a trailing-edge gap of
  1.11e-14 is a closed edge, not a number to read); whole numbers of 1000 or more print whole
  (``12000``, not ``1.2e+04``); exponents carry no ``+`` and no leading zeros (``1.81e-5``).
* Missing values (None, NaN, inf) print as ``-``; booleans as ``yes`` / ``no``.
* Ranges (:func:`format_span`): ``LO..HI`` with the same rules (``20k..200k``).

Library code (warnings, titles) and the CLI use these same functions; nothing here imports
numpy or the CLI.
"""

from __future__ import annotations

import math
from typing import Any

#: magnitudes below this print as 0 (round-off of a quantity of order 1, in any unit)
ZERO_TOL = 1e-9


def clean_exponent(text: str) -> str:
    """``1.81e-05`` -> ``1.81e-5``, ``2e+04`` -> ``2e4``."""
    if "e" not in text:
        return text
    mant, exp = text.split("e")
    sign = "-" if exp.startswith("-") else ""
    return f"{mant}e{sign}{exp.lstrip('+-').lstrip('0') or '0'}"


def format_re(re: Any) -> str:
    """A Reynolds number in the toolkit's style: ``60k`` below 1e6 when a whole thousand, else
    three significant figures in powers of ten with at least one decimal (``2.51e4``, ``1.0e6``)."""
    try:
        v = float(re)
    except (TypeError, ValueError):
        return str(re)
    if not math.isfinite(v):
        return "-"
    if v == 0:
        return "0"
    k = v / 1000.0
    if abs(v) < 1e6 and abs(k - round(k)) <= 1e-9 * max(1.0, abs(k)):
        return f"{int(round(k))}k"
    mant, exp = f"{v:.2e}".split("e")
    mant = mant.rstrip("0")
    if mant.endswith("."):
        mant += "0"
    return f"{mant}e{int(exp)}"


def format_number(v: Any, digits: int = 4) -> str:
    """One value in the toolkit's style (see the module docstring); strings pass unchanged."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, str):
        return v
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(f):
        return "-"
    if isinstance(v, int) or type(v).__name__.startswith(("int", "uint")):
        return str(int(v))
    if abs(f) < ZERO_TOL:
        return "0"
    if f.is_integer() and abs(f) >= 1000:
        return str(int(f))
    return clean_exponent(f"{f:.{digits}g}")


def format_span(lo: Any, hi: Any, *, re: bool = False, digits: int = 4) -> str:
    """``LO..HI`` in the style of :func:`format_re` (``re=True``) or :func:`format_number`."""
    f = format_re if re else (lambda x: format_number(x, digits))
    return f"{f(lo)}..{f(hi)}"


def format_check(v: Any, unit: str, *, signed: bool = True, sep: str = "") -> str:
    """A design check's number in its unit: a relative difference (unit ``-``) as ``+0.70%``,
    a count of ``passes`` as an integer, anything else as ``0.123deg``; ``sep`` goes between
    the number and its unit. Missing or non-finite values print as ``-``."""
    if v is None:
        return "-"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(f):
        return "-"
    if unit == "-":
        return f"{100 * f:+.2f}{sep}%" if signed else f"{100 * f:.2f}{sep}%"
    if unit == "passes":
        return f"{f:.0f}"
    return f"{f:.3f}{sep}{unit}"
