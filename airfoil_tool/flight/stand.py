"""Motor command to thrust: a least-squares curve through a thrust-stand table.

The table (CSV) has a ``command`` column (the motor command in the log's units, DSHOT-like) and
``thrust_g`` (grams-force per motor) or ``thrust_N``; an optional ``voltage_V`` column gives the
battery voltage the stand ran at. The curve is the polynomial of ``degree`` (2 by default: thrust
grows with the square of the propeller speed, and the speed about linearly with the command)

    T(c) = sum_k p_k c^k,     s = sqrt( sum (T_i - T(c_i))^2 / (n - degree - 1) )

with ``s``, the residual standard error [N], taken as the 1-sigma thrust uncertainty of one
motor. The curve is used only inside the table's command range: a command outside it is an
:class:`InputError` (no extrapolation). It must increase over that range (so that it has an
inverse, :meth:`ThrustCurve.command_for`).

Battery-voltage correction (optional): at a fixed command the ESC's duty cycle is fixed, the
motor speed scales with the battery voltage and the thrust with its square,

    T(c, V) = k_scale T(c) (V / V_stand)^2,

applied when the stand voltage ``stand_voltage_V`` is known and the log has the battery voltage.
``scale`` (k_scale, 1 by default) is an in-flight calibration factor, e.g. weight over the
table's thrust in a hover without spin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airfoil_tool.errors import InputError

#: one gram-force [N]
GRAM_FORCE_N = 9.80665e-3
#: a thrust-stand table may hold at most this many bytes
MAX_STAND_BYTES = 1024 * 1024


@dataclass(frozen=True)
class ThrustCurve:
    """Thrust per motor [N] against motor command, fitted to a stand table (see the module
    docstring). ``command`` and ``thrust_N`` are the table's points, in increasing command."""

    command: tuple[float, ...]
    thrust_N: tuple[float, ...]
    degree: int = 2
    stand_voltage_V: float | None = None
    scale: float = 1.0
    source: str = ""

    def __post_init__(self):
        c = np.asarray(self.command, float)
        t = np.asarray(self.thrust_N, float)
        if not 1 <= self.degree <= 3:
            raise InputError(f"degree {self.degree} must be 1, 2 or 3", field="degree")
        if len(c) != len(t) or len(c) < self.degree + 2:
            raise InputError(f"{len(c)} points: a curve of degree {self.degree} needs at least "
                             f"{self.degree + 2} (one more than its coefficients, for a residual)",
                             field="thrust_stand")
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(t))):
            raise InputError("commands and thrusts must be finite numbers", field="thrust_stand")
        if np.any(np.diff(c) <= 0):
            raise InputError("commands must be distinct and increasing", field="thrust_stand")
        if np.any(t < 0):
            raise InputError("thrusts must be >= 0", field="thrust_stand")
        if self.stand_voltage_V is not None and not (math.isfinite(self.stand_voltage_V)
                                                     and self.stand_voltage_V > 0):
            raise InputError(f"{self.stand_voltage_V!r} V must be a voltage > 0", field="stand_voltage_V")
        if not (math.isfinite(self.scale) and self.scale > 0):
            raise InputError(f"{self.scale!r} must be a factor > 0", field="scale")
        p = np.polyfit(c, t, self.degree)
        object.__setattr__(self, "_p", p)
        grid = np.linspace(c[0], c[-1], 2001)
        if np.any(np.diff(np.polyval(p, grid)) <= 0):
            raise InputError(f"the fitted curve of degree {self.degree} does not increase over the "
                             f"table's commands {c[0]:g}..{c[-1]:g}; use a lower degree", field="degree")

    # ---------------------------------------------------------------- the fit
    @property
    def coefficients(self) -> tuple[float, ...]:
        """Polynomial coefficients [N per command^k], highest power first (numpy.polyval order)."""
        return tuple(float(x) for x in self._p)

    @property
    def residuals_N(self) -> np.ndarray:
        """Table thrust minus the curve at each table command [N]."""
        return np.asarray(self.thrust_N) - np.polyval(self._p, np.asarray(self.command))

    @property
    def residual_N(self) -> float:
        """The residual standard error s [N]: the 1-sigma thrust uncertainty of one motor."""
        r = self.residuals_N
        return float(math.sqrt(np.sum(r ** 2) / (len(r) - self.degree - 1)))

    @property
    def command_range(self) -> tuple[float, float]:
        return float(self.command[0]), float(self.command[-1])

    # ---------------------------------------------------------------- use
    def voltage_factor(self, voltage_V) -> np.ndarray | float:
        """(V / V_stand)^2, or 1 where the stand voltage or ``voltage_V`` is unknown (NaN)."""
        if self.stand_voltage_V is None or voltage_V is None:
            return 1.0
        v = np.asarray(voltage_V, float)
        f = np.where(np.isfinite(v) & (v > 0), (v / self.stand_voltage_V) ** 2, 1.0)
        return f if f.ndim else float(f)

    def thrust(self, command, voltage_V=None, what: str = "command") -> np.ndarray:
        """Thrust per motor [N] at ``command`` (array), corrected to ``voltage_V`` [V] when the
        stand voltage is known. A command outside the table is an InputError naming ``what``."""
        c = np.asarray(command, float)
        lo, hi = self.command_range
        bad = ~((c >= lo) & (c <= hi))
        if np.any(bad):
            worst = c[bad].flat[0]
            raise InputError(f"{what} {worst:g} is outside the thrust-stand table ({lo:g}..{hi:g}); the "
                             "curve is not extrapolated", field="command")
        return self.scale * np.polyval(self._p, c) * self.voltage_factor(voltage_V)

    def command_for(self, thrust_N, voltage_V=None, what: str = "thrust") -> np.ndarray:
        """The command giving ``thrust_N`` per motor (inverse of :meth:`thrust`, by bisection). A
        thrust outside the table's range is an InputError naming ``what``."""
        target = np.asarray(thrust_N, float) / (self.scale * np.asarray(self.voltage_factor(voltage_V)))
        lo, hi = self.command_range
        t_lo, t_hi = float(np.polyval(self._p, lo)), float(np.polyval(self._p, hi))
        bad = ~((target >= t_lo) & (target <= t_hi))
        if np.any(bad):
            worst = float(np.asarray(thrust_N, float)[bad].flat[0]) if np.ndim(thrust_N) else float(thrust_N)
            raise InputError(f"{what} {worst:.4g} N is outside the thrust-stand table's "
                             f"{self.scale * t_lo:.4g}..{self.scale * t_hi:.4g} N", field="thrust")
        a = np.full(target.shape, lo)
        b = np.full(target.shape, hi)
        for _ in range(60):
            m = 0.5 * (a + b)
            below = np.polyval(self._p, m) < target
            a = np.where(below, m, a)
            b = np.where(below, b, m)
        return 0.5 * (a + b)

    def to_dict(self) -> dict:
        return {"source": self.source, "degree": self.degree, "coefficients_N": list(self.coefficients),
                "residual_N": self.residual_N, "residual_g": self.residual_N / GRAM_FORCE_N,
                "max_residual_g": float(np.max(np.abs(self.residuals_N))) / GRAM_FORCE_N,
                "command_min": self.command_range[0], "command_max": self.command_range[1],
                "stand_voltage_V": self.stand_voltage_V, "scale": self.scale}


def read_thrust_stand(path: str | Path, degree: int = 2, stand_voltage_V: float | None = None,
                      scale: float = 1.0) -> ThrustCurve:
    """The :class:`ThrustCurve` of the stand table CSV ``path`` (see the module docstring).

    ``stand_voltage_V`` overrides the table's ``voltage_V`` column (its mean) when given.
    """
    import csv
    import io

    from airfoil_tool.errors import fields_named
    from airfoil_tool.fileio import read_regular

    p = Path(path)
    raw = read_regular(p, MAX_STAND_BYTES, what="thrust-stand table")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("not a UTF-8 text CSV", path=p) from None
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise InputError("empty file: not a thrust-stand table", path=p)
    head = [h.strip() for h in rows[0]]
    if "command" not in head or not ({"thrust_g", "thrust_N"} & set(head)):
        raise InputError(f"a thrust-stand table needs the columns command and thrust_g (or thrust_N); "
                         f"found {', '.join(head[:6])}", path=p, line=1)
    ic = head.index("command")
    grams = "thrust_g" in head
    it = head.index("thrust_g" if grams else "thrust_N")
    iv = head.index("voltage_V") if "voltage_V" in head else None
    pts, volts = [], []
    for line, r in enumerate(rows[1:], start=2):
        try:
            c = float(r[ic])
            t = float(r[it])
            v = float(r[iv]) if iv is not None and iv < len(r) and r[iv].strip() else float("nan")
        except (ValueError, IndexError):
            raise InputError("command and thrust must be numbers", path=p, line=line) from None
        if not (math.isfinite(c) and math.isfinite(t)) or t < 0:
            raise InputError(f"command {c:g}, thrust {t:g}: need finite numbers and a thrust >= 0",
                             path=p, line=line)
        pts.append((c, t * GRAM_FORCE_N if grams else t))
        volts.append(v)
    pts.sort()
    if any(b[0] == a[0] for a, b in zip(pts, pts[1:])):
        raise InputError("a command appears twice", path=p)
    if stand_voltage_V is None and any(math.isfinite(v) for v in volts):
        stand_voltage_V = float(np.nanmean(volts))
    with fields_named({"thrust_stand": "points"}, as_keys=True, path=p):
        return ThrustCurve(tuple(c for c, _ in pts), tuple(t for _, t in pts), degree=degree,
                           stand_voltage_V=stand_voltage_V, scale=scale, source=p.name)
