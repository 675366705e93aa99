"""Airfoil geometry: read/write ``.dat`` files, normalize, repanel, thickness/camber, blend.

The one geometry type is :class:`Airfoil`: a name and an ``(N, 2)`` array of coordinates in
**Selig order** (trailing edge -> upper surface -> leading edge -> lower surface -> trailing
edge, i.e. counter-clockwise), in chord units. It is immutable; every method returns a new
object.

Conventions (see ``docs/geometry.md``):

* The outline is interpolated by a cubic spline ``x(s), y(s)`` against the cumulative chord
  length ``s`` of the nodes (XFOIL ``SCALC``/``SPLIND``).
* The leading edge (LE) is the point of that spline farthest from the trailing-edge midpoint
  (XFOIL ``LEFIND``: ``(r(s) - r_TE) . r'(s) = 0``), not simply the node with the smallest x.
* Thickness and camber are measured at the same x of the normalized foil:
  ``t(x) = y_u(x) - y_l(x)`` and ``c(x) = (y_u(x) + y_l(x)) / 2`` (fractions of chord).
* :func:`blend` with ``method="arc"`` is XFOIL's ``INTE`` / XFLR5's "Interpolate foils"
  (paper, Sec. "Custom Airfoil Generation": Franky = 26 % S1223 + 74 % SD7037).

numpy and :mod:`airfoil_tool.numerics` (numpy alone: the outline spline, the bounded searches,
the chordwise maximum) are imported at module level; nothing here imports scipy.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Iterable

import numpy as np

from airfoil_tool.errors import InputError, warn
from airfoil_tool.numerics import NotAKnotSpline, maximize_on_chord, minimize_bounded

__all__ = [
    "Airfoil",
    "Normalization",
    "read_airfoil",
    "parse_airfoil",
    "write_selig",
    "selig_text",
    "blend",
    "blend_file",
    "check_blend_args",
    "load_foil",
    "bundled_foils",
    "naca4",
    "foil_token",
    "MIN_POINTS",
]

#: fewest points accepted in a file or asked of :meth:`Airfoil.repanel`
MIN_POINTS = 10
#: largest coordinate magnitude accepted from a file (after percent-of-chord scaling)
_MAX_ABS = 1e5


# --------------------------------------------------------------------------------------------
# the Airfoil type
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Normalization:
    """The transform applied by :meth:`Airfoil.normalize`.

    ``new = scale * R(rotation_rad) @ (old - offset)`` where ``offset`` is the spline leading
    edge in the old coordinates, ``R`` the counter-clockwise rotation matrix and ``scale`` the
    inverse of the old chord (LE to trailing-edge midpoint).
    """

    scale: float              # 1 / old chord  [1/old length unit]
    offset: tuple[float, float]  # old LE position (x, y) [old length unit]
    rotation_rad: float       # counter-clockwise rotation applied [rad]

    @property
    def chord(self) -> float:
        """Chord of the foil before normalization (old length units)."""
        return 1.0 / self.scale

    @property
    def rotation_deg(self) -> float:
        return math.degrees(self.rotation_rad)


@dataclass(frozen=True, eq=False)
class Airfoil:
    """An immutable airfoil section.

    Attributes
    ----------
    name: the name line, one line, no trailing spaces.
    coords: ``(N, 2)`` float array (read-only), Selig order, chord units.
    source: the file it was read from ("" if built in memory).
    normalization: the transform of the last :meth:`normalize` (``None`` if never normalized).
    """

    name: str
    coords: np.ndarray
    source: str = ""
    normalization: Normalization | None = field(default=None)

    def __post_init__(self) -> None:
        xy = np.array(self.coords, dtype=float, copy=True)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise InputError(f"airfoil '{self.name}': coordinates must be an (N, 2) array, got shape {xy.shape}",
                             field="coords")
        if len(xy) < 3:
            raise InputError(f"airfoil '{self.name}': needs at least 3 points, got {len(xy)}", field="coords")
        if not np.all(np.isfinite(xy)):
            raise InputError(f"airfoil '{self.name}': coordinates contain NaN or inf", field="coords")
        xy.setflags(write=False)
        object.__setattr__(self, "coords", xy)
        object.__setattr__(self, "name", " ".join(str(self.name).split()))

    # ----- basic views ---------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.coords)

    def __repr__(self) -> str:
        return f"Airfoil({self.name!r}, {len(self.coords)} points)"

    @property
    def x(self) -> np.ndarray:
        return self.coords[:, 0]

    @property
    def y(self) -> np.ndarray:
        return self.coords[:, 1]

    @property
    def n_points(self) -> int:
        return len(self.coords)

    def with_name(self, name: str) -> "Airfoil":
        return Airfoil(name, self.coords, self.source, self.normalization)

    # ----- spline of the outline -----------------------------------------------------------
    @cached_property
    def _spline(self) -> "_OutlineSpline":
        return _OutlineSpline(self.coords)

    @property
    def s(self) -> np.ndarray:
        """Cumulative chord length of the nodes, from the first (upper TE) node [chord]."""
        return self._spline.s

    @property
    def s_le(self) -> float:
        """Spline parameter of the leading edge (farthest point from the TE midpoint)."""
        return self._spline.s_le

    @property
    def leading_edge(self) -> np.ndarray:
        """(x, y) of the spline leading edge in this foil's coordinates."""
        return self._spline.eval(self._spline.s_le)

    @property
    def trailing_edge(self) -> np.ndarray:
        """(x, y) of the trailing-edge midpoint (mean of first and last node)."""
        return 0.5 * (self.coords[0] + self.coords[-1])

    @property
    def chord(self) -> float:
        """Distance LE (on the spline) to TE midpoint, in this foil's length units."""
        return float(np.hypot(*(self.trailing_edge - self.leading_edge)))

    def surfaces(self, n: int = 201) -> tuple[np.ndarray, np.ndarray]:
        """Upper and lower surface of the outline, each ``(n, 2)`` from LE to TE.

        Points are spline points cosine-spaced in arc length (this foil's coordinates).
        """
        sp = self._spline
        t = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n)))
        s_up = sp.s_le + (sp.s[0] - sp.s_le) * t
        s_lo = sp.s_le + (sp.s[-1] - sp.s_le) * t
        return sp.eval(s_up), sp.eval(s_lo)

    # ----- transforms ----------------------------------------------------------------------
    def normalize(self) -> "Airfoil":
        """Move the spline LE to (0, 0) and the TE midpoint to (1, 0): unit chord, de-rotated.

        ``new = scale * R(rotation) @ (old - LE)``; the transform is recorded in
        :attr:`normalization`. The nodes are transformed, none added or removed.
        """
        le = self.leading_edge
        te = self.trailing_edge
        d = te - le
        c = float(np.hypot(*d))
        if not c > 1e-12:
            raise InputError(f"airfoil '{self.name}': zero chord (LE and TE coincide)")
        rot = -math.atan2(d[1], d[0])
        ca, sa = math.cos(rot), math.sin(rot)
        r = np.array([[ca, -sa], [sa, ca]])
        xy = (self.coords - le) @ r.T / c
        return Airfoil(self.name, xy, self.source, Normalization(1.0 / c, (float(le[0]), float(le[1])), rot))

    def repanel(self, n: int) -> "Airfoil":
        """``n`` new nodes on the outline spline, cosine-clustered at the LE and at the TE.

        The outline is a cubic spline against arc length; the LE (farthest point from the TE
        midpoint) is a node; each surface gets nodes in proportion to its arc length, spaced
        ``s = s_a + (s_b - s_a) (1 - cos(pi u)) / 2`` with ``u`` uniform, so the spacing is
        finest at both the LE and the TE. The end nodes (TE) are kept exactly.
        """
        n = int(n)
        if n < MIN_POINTS:
            raise InputError(f"repanel needs at least {MIN_POINTS} points, got {n}", field="n")
        if n > MAX_POINTS:
            raise InputError(f"repanel to {n} points is more than the {MAX_POINTS} a foil may have", field="n")
        sp = self._spline
        s0, s1, sle = sp.s[0], sp.s[-1], sp.s_le
        frac_up = (sle - s0) / (s1 - s0)
        n_up = int(round(frac_up * (n - 1))) + 1           # nodes TE..LE including both
        n_up = min(max(n_up, 3), n - 2)
        n_lo = n - n_up + 1                                  # nodes LE..TE including both
        u_up = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n_up)))
        u_lo = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n_lo)))
        s_new = np.concatenate([s0 + (sle - s0) * u_up, (sle + (s1 - sle) * u_lo)[1:]])
        xy = sp.eval(s_new)
        xy[0], xy[-1] = self.coords[0], self.coords[-1]
        return Airfoil(self.name, xy, self.source, self.normalization)

    # ----- distributions (in the chord frame) ----------------------------------------------
    @cached_property
    def _chord_frame(self) -> "Airfoil":
        """This foil shifted and scaled (not rotated) so that the leftmost spline point is at
        x/c = 0 and the TE midpoint at (1, 0): the frame of the measurements."""
        sp = self._spline
        x0 = float(sp.eval(sp.s_xmin)[0])
        te = self.trailing_edge
        c = float(te[0] - x0)
        if not c > 1e-12:
            raise InputError(f"airfoil '{self.name}': zero chord (TE is not right of the LE)")
        xy = (self.coords - np.array([x0, te[1]])) / c
        return Airfoil(self.name, xy, self.source)

    @cached_property
    def _surf_fns(self) -> "_SurfaceFunctions":
        sp = self._chord_frame._spline
        return _SurfaceFunctions(sp, sp.s_xmin)

    def upper(self, x) -> np.ndarray:
        """Upper-surface y/c at x/c in the chord frame (NaN outside the surface)."""
        return self._surf_fns.y_upper(np.asarray(x, dtype=float))

    def lower(self, x) -> np.ndarray:
        """Lower-surface y/c at x/c in the chord frame (NaN outside the surface)."""
        return self._surf_fns.y_lower(np.asarray(x, dtype=float))

    def thickness(self, x) -> np.ndarray:
        """Thickness t/c = y_u(x) - y_l(x) at x/c (chord frame; NaN outside [0, 1])."""
        x = np.asarray(x, dtype=float)
        return self.upper(x) - self.lower(x)

    def camber(self, x) -> np.ndarray:
        """Camber line y/c = (y_u(x) + y_l(x)) / 2 at x/c (chord frame)."""
        x = np.asarray(x, dtype=float)
        return 0.5 * (self.upper(x) + self.lower(x))

    @cached_property
    def max_thickness(self) -> tuple[float, float]:
        """(t/c, x/c) of the maximum thickness."""
        return maximize_on_chord(self.thickness)

    @cached_property
    def max_camber(self) -> tuple[float, float]:
        """(camber/c, x/c) of the largest camber magnitude (sign kept; 0 for a symmetric foil)."""
        cmax, xmax = maximize_on_chord(self.camber)
        cmin, xmin = maximize_on_chord(lambda x: -self.camber(x))
        if cmin > cmax:
            return -cmin, xmin
        return cmax, xmax

    @cached_property
    def te_gap(self) -> float:
        """Trailing-edge gap / c: distance between the first and last node (chord frame)."""
        xy = self._chord_frame.coords
        return float(np.hypot(*(xy[0] - xy[-1])))

    @cached_property
    def le_radius(self) -> float:
        """Leading-edge radius / c: 1 / curvature of the outline spline at the spline LE (the
        point farthest from the TE midpoint), chord frame."""
        sp = self._chord_frame._spline
        k = sp.curvature(sp.s_le)
        return float(1.0 / k) if k > 0 else float("inf")

    @cached_property
    def area(self) -> float:
        """Cross-section area / c^2 (shoelace formula on the densely sampled outline spline)."""
        sp = self._chord_frame._spline
        s = np.linspace(sp.s[0], sp.s[-1], max(2001, 8 * len(sp.s)))
        xy = sp.eval(s)
        return float(abs(_signed_area(xy)))

    def summary(self) -> dict:
        """Geometry figures as a dict (fractions of chord, chord frame)."""
        t, xt = self.max_thickness
        c, xc = self.max_camber
        return {
            "name": self.name,
            "points": self.n_points,
            "max_thickness": t,
            "x_max_thickness": xt,
            "max_camber": c,
            "x_max_camber": xc,
            "te_gap": self.te_gap,
            "le_radius": self.le_radius,
            "area": self.area,
        }


# --------------------------------------------------------------------------------------------
# spline helpers
# --------------------------------------------------------------------------------------------

def _arc_length(xy: np.ndarray) -> np.ndarray:
    d = np.hypot(*np.diff(xy, axis=0).T)
    return np.concatenate([[0.0], np.cumsum(d)])


class _OutlineSpline:
    """Cubic spline x(s), y(s) of an outline against the cumulative chord length s (not-a-knot,
    :class:`~airfoil_tool.numerics.NotAKnotSpline`)."""

    def __init__(self, xy: np.ndarray):
        xy = np.asarray(xy, dtype=float)
        # drop zero-length steps (duplicated points) for the parametrization
        d = np.hypot(*np.diff(xy, axis=0).T)
        keep = np.concatenate([[True], d > 1e-12 * max(1.0, float(np.ptp(xy[:, 0])))])
        xy = xy[keep]
        if len(xy) < 3:
            raise InputError("outline has fewer than 3 distinct points")
        self.xy = xy
        self.s = _arc_length(xy)
        self.cs = NotAKnotSpline(self.s, xy)
        self.d1 = self.cs.derivative(1)
        self.d2 = self.cs.derivative(2)

    def eval(self, s) -> np.ndarray:
        return self.cs(np.asarray(s, dtype=float))

    def curvature(self, s) -> float:
        p1, p2 = self.d1(s), self.d2(s)
        num = abs(p1[0] * p2[1] - p1[1] * p2[0])
        den = (p1[0] ** 2 + p1[1] ** 2) ** 1.5
        return float(num / den) if den > 0 else 0.0

    @cached_property
    def s_le(self) -> float:
        """Arc length of the point farthest from the TE midpoint (XFOIL LEFIND)."""
        te = 0.5 * (self.xy[0] + self.xy[-1])
        d2 = np.sum((self.xy - te) ** 2, axis=1)
        i = int(np.argmax(d2))
        lo = self.s[max(i - 1, 0)]
        hi = self.s[min(i + 1, len(self.s) - 1)]
        if hi <= lo:
            return float(self.s[i])

        def neg_d2(s):
            p = self.cs(s)
            return -((p[0] - te[0]) ** 2 + (p[1] - te[1]) ** 2)

        return minimize_bounded(neg_d2, lo, hi, xatol=1e-12 * max(1.0, self.s[-1]))


    @cached_property
    def s_xmin(self) -> float:
        """Arc length of the leftmost point of the spline (XFOIL XLFIND)."""
        i = int(np.argmin(self.xy[:, 0]))
        lo = self.s[max(i - 1, 0)]
        hi = self.s[min(i + 1, len(self.s) - 1)]
        if hi <= lo:
            return float(self.s[i])
        return minimize_bounded(lambda s: float(self.cs(s)[0]), lo, hi,
                                xatol=1e-12 * max(1.0, self.s[-1]))


class _SurfaceFunctions:
    """y_upper(x), y_lower(x) of an outline spline split at ``s_split`` (spline-exact: Newton
    on x(s) = x from a dense linear-interpolation start)."""

    def __init__(self, sp: _OutlineSpline, s_split: float, m: int = 801):
        self.sp = sp
        self._x_of_s, self._y_of_s = sp.cs.component(0), sp.cs.component(1)
        u = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, m)))
        self.surfs = []
        for s_end in (sp.s[0], sp.s[-1]):
            s = s_split + (s_end - s_split) * u        # LE -> TE
            xy = sp.eval(s)
            x = np.maximum.accumulate(xy[:, 0])       # guard against tiny non-monotonic wiggles
            self.surfs.append((s, x, min(s_split, s_end), max(s_split, s_end)))

    def _y(self, k: int, xq: np.ndarray) -> np.ndarray:
        s, x, smin, smax = self.surfs[k]
        xq = np.asarray(xq, dtype=float)
        out = np.full(xq.shape, np.nan)
        tol = 1e-9
        ok = np.isfinite(xq) & (xq >= x[0] - tol) & (xq <= x[-1] + tol)
        if not np.any(ok):
            return out
        xo = np.clip(xq[ok], x[0], x[-1])
        sq = np.interp(xo, x, s)
        for _ in range(4):  # Newton on x(s) = xq, s kept inside the surface
            xs, dxs = self._x_of_s.value_and_slope(sq)
            step = np.where(np.abs(dxs) > 1e-9, (xs - xo) / np.where(dxs == 0, 1.0, dxs), 0.0)
            sq = np.clip(sq - step, smin, smax)
        out[ok] = self._y_of_s(sq)
        return out

    def y_upper(self, x):
        return self._y(0, x)

    def y_lower(self, x):
        return self._y(1, x)


def _signed_area(xy: np.ndarray) -> float:
    """Shoelace area of the closed polygon (positive when counter-clockwise)."""
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


# --------------------------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------------------------

_NUM = re.compile(r"^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+)?$")
_NONFINITE = re.compile(r"^[+-]?(?:nan|inf|infinity)$", re.IGNORECASE)
_SEP = re.compile(r"[\s,;]+")


def _parse_numbers(text: str) -> list[float] | None:
    """The numbers of a line, or None if it is not purely numeric. Raises on NaN/inf tokens."""
    toks = [t for t in _SEP.split(text.strip()) if t]
    if not toks:
        return None
    vals = []
    for t in toks:
        if _NUM.match(t):
            vals.append(float(t.replace("d", "e").replace("D", "e")))
        elif _NONFINITE.match(t):
            vals.append(float("nan"))
        else:
            return None
    return vals


def _decode_lines(data: bytes, path: str) -> list[str]:
    if data.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in data:
        raise InputError("not a text coordinate file (binary, or UTF-16/32 encoded); "
                         "expected ASCII/UTF-8 'x y' lines", path=path)
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    out = []
    for raw in re.split(rb"\r\n|\r|\n", data):
        try:
            out.append(raw.decode("utf-8"))
        except UnicodeDecodeError:
            out.append(raw.decode("latin-1"))  # e.g. a cp1252 degree or umlaut in the name line
    return out


def parse_airfoil(text: str | bytes, path: str = "<string>", name: str | None = None) -> Airfoil:
    """Parse the content of a Selig or Lednicer ``.dat`` file (format detected by content).

    ``path`` is used in error messages only. See :func:`read_airfoil` for the cases handled.
    """
    data = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    lines = _decode_lines(data, path)

    header: list[str] = []
    rows: list[tuple[int, list[float]]] = []      # (1-based line, values)
    blocks: list[int] = []                        # index in rows where a new blank-separated block starts
    blank_before = True
    mses = False
    for ln, line in enumerate(lines, start=1):
        s = line.strip()
        if not s:
            blank_before = True
            continue
        vals = _parse_numbers(s)
        if vals is None or (not rows and len(vals) != 2 and not header):
            if rows:
                rest = [t.strip() for t in lines[ln:] if t.strip()]
                if any((v := _parse_numbers(t)) is not None and len(v) == 2 for t in rest):
                    raise InputError(f"'{_short(s)}' is not an 'x y' coordinate pair", path=path, line=ln)
                warn(f"{path}:{ln}: ignored {1 + len(rest)} line(s) of text after the coordinates")
                break
            header.append(s)
            blank_before = False
            continue
        if not rows and len(vals) == 4 and len(header) == 1 and not mses:
            mses = True          # an MSES blade file: the name, then the grid domain XINL XOUT YBOT YTOP
            continue
        if mses and len(vals) == 2 and vals[0] == 999.0 and vals[1] == 999.0:
            raise InputError("an MSES blade file with several elements; only single-element foils are read",
                             path=path, line=ln)
        if len(vals) != 2:
            raise InputError(f"expected 2 numbers (x y), found {len(vals)}", path=path, line=ln)
        if not all(math.isfinite(v) for v in vals):
            raise InputError("coordinate is NaN or inf", path=path, line=ln)
        if blank_before or not rows:
            blocks.append(len(rows))
        blank_before = False
        rows.append((ln, vals))

    if not rows:
        raise InputError("no coordinate lines found", path=path)
    fname = name if name is not None else (_clean_name(header[0]) if header else "")
    if not fname:
        fname = Path(path).stem if path and not path.startswith("<") else "airfoil"

    line_no = np.array([r[0] for r in rows])
    xy = np.array([r[1] for r in rows], dtype=float)

    # --- Lednicer: a count line "NU. NL." then an upper LE->TE block and a lower LE->TE block
    a, b = xy[0]
    if (a == int(a) and b == int(b) and a >= 3 and b >= 3):
        nu, nl = int(a), int(b)
        if nu + nl != len(xy) - 1:
            raise InputError(f"Lednicer count line says {nu} + {nl} points but the file has "
                             f"{len(xy) - 1} coordinate lines", path=path, line=int(line_no[0]))
        up, lo = xy[1:1 + nu], xy[1 + nu:]
        lup, llo = line_no[1:1 + nu], line_no[1 + nu:]
        xy = np.concatenate([up[::-1], lo])
        line_no = np.concatenate([lup[::-1], llo])
    elif len(blocks) == 2 and blocks[0] == 0 and 3 <= blocks[1] <= len(xy) - 3 \
            and np.allclose(xy[0], xy[blocks[1]], atol=1e-9 + 1e-6 * np.ptp(xy[:, 0])):
        # two LE->TE blocks without the count line
        k = blocks[1]
        xy = np.concatenate([xy[:k][::-1], xy[k:]])
        line_no = np.concatenate([line_no[:k][::-1], line_no[k:]])

    if len(xy) < 2:
        raise InputError(f"only {len(xy)} coordinate point(s); need at least {MIN_POINTS}", path=path)

    # --- percent of chord
    ext = float(np.ptp(xy[:, 0]))
    if 50.0 <= ext <= 150.0 and float(np.max(np.abs(xy))) <= 200.0:
        xy = xy / 100.0
        ext /= 100.0
    big = np.abs(xy) > _MAX_ABS
    if np.any(big):
        i = int(np.argmax(np.any(big, axis=1)))
        raise InputError(f"coordinate magnitude above {_MAX_ABS:g}", path=path, line=int(line_no[i]))

    # --- drop consecutive duplicated points (e.g. the LE written twice)
    if len(xy) > 1:
        step = np.hypot(*np.diff(xy, axis=0).T)
        keep = np.concatenate([[True], step > 1e-10 * max(ext, 1e-300)])
        xy, line_no = xy[keep], line_no[keep]

    if len(xy) < MIN_POINTS:
        raise InputError(f"only {len(xy)} distinct coordinate points; need at least {MIN_POINTS}",
                         path=path)
    if not ext > 0 or not np.isfinite(ext) or ext < 1e-9 * max(1.0, float(np.max(np.abs(xy)))):
        raise InputError("zero chord: all x coordinates are equal", path=path)

    area = _signed_area(xy)
    if not abs(area) > 1e-12 * ext * ext:
        raise InputError("degenerate outline: zero enclosed area (all points on a line?)", path=path)

    cross = _first_self_intersection(xy)
    if cross is not None:
        i, j = cross
        raise InputError(f"self-intersecting outline: segment at line {int(line_no[i])} crosses "
                         f"segment at line {int(line_no[j % len(line_no)])}", path=path,
                         line=int(line_no[i]))

    # --- Selig order: counter-clockwise, starting at the TE
    if area < 0:
        xy, line_no = xy[::-1], line_no[::-1]
    xy = _start_at_te(xy)
    return Airfoil(fname, xy, source=str(path) if not str(path).startswith("<") else "")


#: the largest coordinate file read [bytes] (100 000 points of text take about 4 MB)
MAX_COORDINATE_BYTES = 8 << 20


def read_airfoil(path) -> Airfoil:
    """Read a Selig or Lednicer ``.dat`` file (format detected by content).

    Handled: Lednicer count line (``61. 61.``) and its two LE->TE blocks; a duplicated LE point;
    name lines with digits (``NACA 4412``); tab/comma/semicolon separators; blank and trailing
    lines; coordinates in percent of chord (x extent 50..150 -> divided by 100); files that
    start on the lower surface or run clockwise (reordered to Selig); non-UTF-8 bytes in the
    name line (read as Latin-1). A file without a name line gets the file stem as name.

    Raises :class:`InputError` naming the file (and line) for: unreadable file, binary or
    UTF-16 content, non-numeric or wrong-count lines, NaN/inf, fewer than 10 points, zero
    chord or area, a self-intersecting outline.
    """
    from airfoil_tool.fileio import read_regular

    p = Path(path)
    data = read_regular(p, MAX_COORDINATE_BYTES, "coordinate file")
    return parse_airfoil(data, path=str(p))


def _short(s: str, n: int = 40) -> str:
    return s if len(s) <= n else s[: n - 3] + "..."


def _clean_name(s: str) -> str:
    s = "".join(ch if ch.isprintable() else " " for ch in s)
    return " ".join(s.split())


def _first_self_intersection(xy: np.ndarray) -> tuple[int, int] | None:
    """First pair (i, j), i < j, of non-adjacent segments of the closed polygon that properly cross.

    A sweep in x: segments sorted by their left end; segment a can only meet the segments whose left
    end lies inside a's x-extent, found by binary search, so an outline of n points costs about
    O(n log n + n k) with k the few segments sharing an x-interval (upper and lower surface), not
    O(n^2). The candidate pairs are tested in vectorized chunks with the orientation predicate.
    """
    n = len(xy)
    p = xy
    q = np.roll(xy, -1, axis=0)            # segment k: p[k] -> q[k]; k = n-1 is the closing one
    seg_len = np.hypot(*(q - p).T)
    scale = max(float(np.ptp(xy[:, 0])), float(np.ptp(xy[:, 1])), 1e-300)
    eps = 1e-12 * scale * scale
    lo = np.minimum(p[:, 0], q[:, 0])
    hi = np.maximum(p[:, 0], q[:, 0])
    order = np.argsort(lo, kind="mergesort")
    lo_s = lo[order]
    stop = np.searchsorted(lo_s, hi[order], side="right")      # candidates: order[k+1 : stop[k]]
    counts = np.maximum(stop - np.arange(n) - 1, 0)

    def orient(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    best = None
    chunk = 2_000_000
    k0 = 0
    while k0 < n:
        tot = np.cumsum(counts[k0:])
        k1 = k0 + max(1, int(np.searchsorted(tot, chunk, side="right")))
        c = counts[k0:k1]
        if c.sum():
            ka = np.repeat(np.arange(k0, k1), c)
            off = np.arange(c.sum()) - np.repeat(np.cumsum(c) - c, c)
            i = order[ka]
            j = order[ka + 1 + off]
            i, j = np.minimum(i, j), np.maximum(i, j)
            d1 = orient(p[i], q[i], p[j])
            d2 = orient(p[i], q[i], q[j])
            d3 = orient(p[j], q[j], p[i])
            d4 = orient(p[j], q[j], q[i])
            hit = (((d1 > eps) & (d2 < -eps)) | ((d1 < -eps) & (d2 > eps))) & \
                  (((d3 > eps) & (d4 < -eps)) | ((d3 < -eps) & (d4 > eps)))
            adjacent = (np.abs(i - j) <= 1) | (np.abs(i - j) == n - 1)
            hit &= ~adjacent & (seg_len[i] > 0) & (seg_len[j] > 0)
            if hit.any():
                cand = min(zip(i[hit].tolist(), j[hit].tolist()))
                best = cand if best is None or cand < best else best
        k0 = k1
    return best


def _start_at_te(xy: np.ndarray) -> np.ndarray:
    """Rotate a counter-clockwise closed outline so that it starts at the upper TE node."""
    x = xy[:, 0]
    ext = float(np.ptp(x))
    xmax = float(np.max(x))
    tol = 0.05 * ext
    if x[0] >= xmax - tol and x[-1] >= xmax - tol:
        return xy                         # already starts and ends at the TE
    pts = xy
    closed = np.hypot(*(pts[0] - pts[-1])) <= 1e-9 * ext
    if closed:
        pts = pts[:-1]
    n = len(pts)
    i = int(np.argmax(pts[:, 0]))
    nxt = (i + 1) % n
    dx, dy = pts[nxt] - pts[i]
    if abs(dy) > abs(dx) and dy > 0:
        i = nxt                           # blunt TE (a near-vertical base): start at the upper corner
    out = np.roll(pts, -i, axis=0)
    last = out[-1] - out[0]
    if abs(last[0]) > abs(last[1]):       # the closing segment is not a TE base: close sharply
        out = np.vstack([out, out[:1]])
    return out


# --------------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------------

def selig_text(foil: Airfoil, decimals: int = 7) -> str:
    """The Selig ``.dat`` text of ``foil``: the name line, then one ``x y`` line per node."""
    name = _clean_name(foil.name) or "airfoil"
    if _parse_numbers(name) is not None:   # a numeric-looking name would be read back as data
        name = "airfoil " + name
    w = decimals + 4
    body = "\n".join(f"{x:{w}.{decimals}f} {y:{w}.{decimals}f}" for x, y in foil.coords)
    body = body.replace("-0." + "0" * decimals, " 0." + "0" * decimals)
    return f"{name}\n{body}\n"


def write_selig(foil: Airfoil, path, force: bool = False, decimals: int = 7) -> Path:
    """Write ``foil`` as a Selig ``.dat`` file (atomic; an existing file needs ``force``)."""
    from airfoil_tool.fileio import write_text

    return write_text(path, selig_text(foil, decimals), force=force)


# --------------------------------------------------------------------------------------------
# bundled foils
# --------------------------------------------------------------------------------------------

def bundled_foils() -> dict[str, Path]:
    """Bundled coordinate files: ``{id: path}`` for ``data/coordinates/*.dat`` (id = file stem)."""
    from airfoil_tool.paths import coordinates_dir

    d = coordinates_dir()
    if not d.is_dir():
        return {}
    return {p.stem: p for p in sorted(d.glob("*.dat"))}


def load_foil(id_or_path: str | Path) -> Airfoil:
    """A foil from a file path, or a bundled id (``sd7037``, ``Franky-2``; the foil-id rule of
    :mod:`airfoil_tool.ids`: case, spaces, hyphens and underscores ignored, exact match)."""
    from airfoil_tool.ids import resolve_foil

    p = Path(id_or_path)
    if p.is_file():
        return read_airfoil(p)
    s = str(id_or_path)
    looks_like_path = any(c in s for c in "/\\") or p.suffix.lower() in (".dat", ".txt", ".csv")
    known = bundled_foils()
    if looks_like_path:
        if p.exists():
            return read_airfoil(p)
        raise InputError("no such file", path=p)
    try:
        key = resolve_foil(s, known.keys())
    except InputError:
        raise InputError(f"'{s}' is neither a file nor a bundled foil id; bundled: "
                         f"{', '.join(sorted(known)) or 'none'}") from None
    return read_airfoil(known[key])


def foil_token(foil: Airfoil) -> str:
    """Short upper-case id of a foil for blend names: the file stem if read from a file
    (``s1223.dat`` -> ``S1223``), else the first word of its name line."""
    if foil.source:
        return Path(foil.source).stem.upper()
    w = foil.name.split()
    return w[0].rstrip(":") if w else "AIRFOIL"


# --------------------------------------------------------------------------------------------
# NACA 4-digit
# --------------------------------------------------------------------------------------------

def naca4(code: str, n: int = 161, closed_te: bool = False) -> Airfoil:
    """NACA 4-digit section ``MPTT`` from the analytic equations (Abbott & von Doenhoff).

    ``y_t = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - a4 x^4)`` with
    ``a4 = 0.1015`` (open TE) or ``0.1036`` (closed); mean line ``y_c = m/p^2 (2 p x - x^2)``
    for x < p and ``m/(1-p)^2 ((1 - 2p) + 2 p x - x^2)`` beyond; thickness applied normal to
    the mean line. ``n`` points in Selig order, x cosine-spaced.
    """
    code = str(code).strip().upper().replace("NACA", "").strip()
    if not re.fullmatch(r"\d{4}", code):
        raise InputError(f"'{code}' is not a NACA 4-digit code (MPTT)", field="code")
    m, p, t = int(code[0]) / 100.0, int(code[1]) / 10.0, int(code[2:]) / 100.0
    if t <= 0:
        raise InputError(f"NACA {code}: zero thickness", field="code")
    if m > 0 and p <= 0:
        raise InputError(f"NACA {code}: camber without a camber position", field="code")
    nh = (int(n) + 1) // 2
    x = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, nh)))
    yt, yc, dyc = naca4_distributions(code, x, closed_te=closed_te)
    th = np.arctan(dyc)
    xu, yu = x - yt * np.sin(th), yc + yt * np.cos(th)
    xl, yl = x + yt * np.sin(th), yc - yt * np.cos(th)
    xy = np.concatenate([np.column_stack([xu, yu])[::-1], np.column_stack([xl, yl])[1:]])
    return Airfoil(f"NACA {code}", xy)


def naca4_distributions(code: str, x, closed_te: bool = False):
    """Half thickness y_t(x), mean line y_c(x) and its slope of a NACA 4-digit code (chord 1)."""
    code = str(code).strip().upper().replace("NACA", "").strip()
    m, p, t = int(code[0]) / 100.0, int(code[1]) / 10.0, int(code[2:]) / 100.0
    x = np.asarray(x, dtype=float)
    a4 = 0.1036 if closed_te else 0.1015
    yt = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - a4 * x**4)
    if m == 0:
        return yt, np.zeros_like(x), np.zeros_like(x)
    fore = x < p
    yc = np.where(fore, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * ((1 - 2 * p) + 2 * p * x - x**2))
    dyc = np.where(fore, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
    return yt, yc, dyc


# --------------------------------------------------------------------------------------------
# blending
# --------------------------------------------------------------------------------------------

BLEND_METHODS = ("arc", "camber-thickness")


def blend(a: Airfoil, b: Airfoil, ratio: float, method: str = "arc", points: int | None = None,
          name: str | None = None) -> Airfoil:
    """Blend two foils; ``ratio`` F is the weight of the FIRST foil ``a`` (paper: "26% blend
    ratio (S1223-SD7037)" = 26 % S1223 + 74 % SD7037).

    ``method="arc"`` (XFOIL ``INTE``, XFLR5 "Interpolate foils"): both outlines are splined
    against arc length and their LE found on the spline; on each surface the normalized arc
    length ``sigma`` runs from 0 at the LE to 1 at the TE; the blended point is
    ``P(sigma) = F P_a(sigma) + (1 - F) P_b(sigma)`` in x and y, at the ``sigma`` of the nodes of
    ``a`` (``a``'s node distribution is kept). The coordinates are blended as given (like XFOIL
    and XFLR5; the bundled files are already at unit chord).

    ``method="camber-thickness"``: camber c(x) and thickness t(x) of both normalized foils are
    blended at common cosine-spaced stations and the outline rebuilt as ``c +- t/2``.

    ``points`` repanels the result to that many nodes (:meth:`Airfoil.repanel`). The name line
    is ``"<name>: 26% S1223 + 74% SD7037 (arc)"`` (without ``"<name>: "`` when ``name`` is None);
    the foil tokens come from :func:`foil_token`.
    """
    F, method = check_blend_args(ratio, method, points)
    ca, cb = a.chord, b.chord
    if abs(ca - cb) > 1e-2 * max(ca, cb) or np.hypot(*(a.leading_edge - b.leading_edge)) > 1e-2 * max(ca, cb):
        from airfoil_tool.errors import warn

        warn(f"blending '{a.name}' (chord {ca:.4g}) and '{b.name}' (chord {cb:.4g}) whose chords or "
             f"leading edges differ; normalize() them first for a chord-wise blend")
    if method == "arc":
        xy = _blend_arc(a, b, F)
    else:
        nx = (int(points) + 1) // 2 if points is not None else (len(a) + 1) // 2
        xy = _blend_camber_thickness(a, b, F, max(nx, 6))
    label = f"{_pct(F)} {foil_token(a)} + {_pct(1.0 - F)} {foil_token(b)} ({method})"
    full = f"{name}: {label}" if name else label
    out = Airfoil(full, xy)
    if points is not None and not (method == "camber-thickness" and len(out) == int(points)):
        out = out.repanel(int(points))
    return out


#: the most points a blended or repaneled foil may have
MAX_POINTS = 20000


def check_blend_args(ratio, method: str = "arc", points: int | None = None) -> tuple[float, str]:
    """Check the arguments of :func:`blend`; return the ratio as a float and the method's name.

    Raises :class:`InputError` naming the field ``ratio`` (not a number, or outside [0, 1]),
    ``method`` (not one of :data:`BLEND_METHODS`; ``camber_thickness`` and ``ct`` are accepted
    spellings of ``camber-thickness``) or ``points`` (fewer than :data:`MIN_POINTS`).
    """
    try:
        F = float(ratio)
    except (TypeError, ValueError):
        raise InputError(f"blend ratio '{ratio}' is not a number", field="ratio") from None
    if not (0.0 <= F <= 1.0) or not math.isfinite(F):
        raise InputError(f"blend ratio {F:g} is outside [0, 1] (weight of the first foil)",
                         field="ratio")
    m = str(method).strip().lower()
    m = "camber-thickness" if m in ("camber_thickness", "ct") else m
    if m not in BLEND_METHODS:
        raise InputError(f"unknown blend method '{method}'; use one of: {', '.join(BLEND_METHODS)}",
                         field="method")
    if points is not None:
        try:
            n = int(points)
        except (TypeError, ValueError):
            raise InputError(f"'{points}' is not a whole number of points", field="points") from None
        if n < MIN_POINTS:
            raise InputError(f"{points} points is too few; need at least {MIN_POINTS}", field="points")
        if n > MAX_POINTS:
            raise InputError(f"{points} points is more than the {MAX_POINTS} a foil may have", field="points")
    return F, m


def blend_file(foil_a: str | Path, foil_b: str | Path, ratio: float, path: str | Path, *,
               method: str = "arc", points: int | None = None, name: str | None = None,
               force: bool = False) -> Airfoil:
    """Blend two foils given by id or file (:func:`load_foil`) and write the result to ``path``.

    Checks the blend arguments (:func:`check_blend_args`) and that ``path`` may be written
    (an existing file needs ``force``) before anything is read or computed; then
    :func:`blend` ``(load_foil(foil_a), load_foil(foil_b), ratio, ...)`` and
    :func:`write_selig`. Returns the blended foil.
    """
    from airfoil_tool.fileio import check_writable

    check_blend_args(ratio, method, points)
    check_writable(path, force)
    out = blend(load_foil(foil_a), load_foil(foil_b), ratio, method=method, points=points, name=name)
    write_selig(out, path, force=force)
    return out


def _pct(f: float) -> str:
    v = round(100.0 * f, 4)
    return f"{v:g}%"


def _blend_arc(a: Airfoil, b: Airfoil, F: float) -> np.ndarray:
    sa, sb = a._spline, b._spline
    s = sa.s
    sle_a, sle_b = sa.s_le, sb.s_le
    up = s < sle_a
    sig = np.where(up, (s - sle_a) / (s[0] - sle_a), (s - sle_a) / (s[-1] - sle_a))
    st_b = np.where(up, sle_b + sig * (sb.s[0] - sle_b), sle_b + sig * (sb.s[-1] - sle_b))
    pa = sa.xy                         # P_a at its own nodes = the nodes (spline interpolates)
    pb = sb.eval(st_b)
    xy = F * pa + (1.0 - F) * pb
    return xy


def _blend_camber_thickness(a: Airfoil, b: Airfoil, F: float, nx: int) -> np.ndarray:
    x = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, nx)))
    c = F * a.camber(x) + (1.0 - F) * b.camber(x)
    t = F * a.thickness(x) + (1.0 - F) * b.thickness(x)
    c, t = np.nan_to_num(c), np.maximum(np.nan_to_num(t), 0.0)
    t[0] = 0.0
    up = np.column_stack([x, c + t / 2])
    lo = np.column_stack([x, c - t / 2])
    return np.concatenate([up[::-1], lo[1:]])


def blend_name_tokens(foils: Iterable[Airfoil]) -> list[str]:
    return [foil_token(f) for f in foils]
