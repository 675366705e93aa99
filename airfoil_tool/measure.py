"""Measure a wing from its mesh: chord, chord-line pitch, t/c, camber and the nearest bundled foil
at stations along the span, as a wing table (:mod:`airfoil_tool.wingtable`).

Method (``docs/measure.md``):

1. **Slice.** The closed triangle mesh is cut exactly by planes normal to a mesh axis
   (:mod:`airfoil_tool.meshcut`: one point per cut edge, loops chained by the mesh's own edge
   topology). The outer loop of a section is the loop of largest area; other loops outside it are
   other bodies (reported).
2. **Span axis.** Unless given, every mesh axis is tried: the mesh is cut at 9 planes between 10 %
   and 90 % of its extent along the axis and each outer loop is rated. A section is *airfoil-like*
   when it is one body, thin (width across the farthest-pair chord below 40 % of it) and clearly
   thicker near one end than near the other (the leading edge, width at 5 % chord from that end at
   least 1.5 times the width at 5 % from the other). The span axis has the most airfoil-like
   sections; a tie goes to the smallest median shape distance to the nearest bundled foil. The
   longest extent plays no part (a wing's chord may exceed its span). A given span axis is refused
   when most of its sections are not airfoil-like, or when another axis is at least three times
   nearer the foils while the given one is beyond :data:`NOT_A_FOIL_DISTANCE`.
3. **Frame.** Of the two other axes, the *motion axis* carries the larger part of the chord lines
   (median over the airfoil-like sections), the *spin axis* the smaller (valid for pitch below
   45 deg). The direction of motion is the side of the leading edges (majority). *Up* (the thrust
   direction) is the side the camber bows toward (the suction side); for a symmetric section
   (median camber below 0.3 % of chord) up follows the right-hand rule ``up = span x motion``, the
   frame of :mod:`airfoil_tool.loft` (wing along +Y, motion -X, up +Z, spin counter-clockwise seen
   from above). The plane of rotation is the plane of the span and motion axes.
4. **Section.** In the section frame ``x = -(p . motion)``, ``y = p . up`` (leading edge left,
   suction side up), the outer loop is turned counter-clockwise and opened at the trailing edge:
   from the farthest-pair end on the trailing-edge side, the TE base is followed both ways while
   its edges are steeper than 60 deg to the chord (a blunt or rounded TE), its two ends being the
   TE corners (one point for a sharp TE). The loop from the upper corner over the leading edge to
   the lower corner is a Selig outline, normalized by :meth:`airfoil_tool.geometry.Airfoil.normalize`
   (the LE the spline point farthest from the TE midpoint): chord = LE to TE midpoint, and the
   chord-line pitch ``theta = atan2(y_LE - y_TE, x_TE - x_LE)``, positive with the leading edge up
   (toward the thrust) for a wing moving toward its leading edge: the ``pitch_deg`` of the wing
   table (the geometric pitch of ``Rotor.pitch_rad``, against the plane of rotation). t/c and
   camber are :attr:`Airfoil.max_thickness` and :func:`signed_camber` of that outline.
5. **Foil.** The shape distance of two unit-chord outlines is the RMS vertical distance of their
   upper and lower surfaces at the same 99 cosine-spaced x/c in [0.005, 0.995] (chord frame,
   :meth:`Airfoil.upper` / :meth:`Airfoil.lower`)::

       d = sqrt( mean_k [ (yu_a(x_k) - yu_b(x_k))^2 + (yl_a(x_k) - yl_b(x_k))^2 ] / 2 )   [chords]

   equal to ``sqrt(mean(dcamber^2 + dthickness^2 / 4))``. The nearest bundled foil has the
   smallest d.

Radius: ``r = s * q + r_offset_m`` where ``q`` is the mesh coordinate along the span axis in
metres and ``s = +1`` or ``-1`` so that r grows away from the mesh origin (the sign of the mesh's
mean span coordinate): by default the mesh coordinate is the radius.

Stations: ``stations`` planes from 1 % of the span inside the root face to 1 % inside the tip
face, evenly spaced (the end faces themselves are not cut), or the radii ``r_m`` given.

numpy at module level; trimesh (reading) and scipy (hull, splines) inside the functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Sequence

import numpy as np

from airfoil_tool.errors import InputError, warn
from airfoil_tool.loft import polygon_area
from airfoil_tool.meshcut import MeshData, as_mesh, cut_section, plane_axes

AXES = ("x", "y", "z")
DEFAULT_STATIONS = 8
MAX_STATIONS = 1000
#: stations start and end this fraction of the span inside the end faces
END_INSET = 0.01

# airfoil-likeness of a section (step 2 of the module docstring)
THIN_MAX = 0.40            # width / chord
LE_TE_RATIO_MIN = 1.5      # width at 5 % from the LE end / width at 5 % from the TE end
DETECT_FRACTIONS = np.linspace(0.1, 0.9, 9)
SYMMETRIC_CAMBER = 0.003   # |median camber| / chord below which the camber does not tell up
TE_STEEP_COS = 0.5         # a TE base edge is steeper than 60 deg to the chord
FOIL_X = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, 101)))[1:-1]
FOIL_X = 0.005 + 0.99 * FOIL_X   # 99 cosine-spaced x/c in (0.005, 0.995)
NOT_A_FOIL_DISTANCE = 0.005      # a station farther than this from every bundled foil is flagged

TABLE_COLUMNS = ["r_m", "chord_m", "foil", "pitch_deg", "t_c", "camber", "foil_distance"]


# ---------------------------------------------------------------------------------------------
# rough shape of a section (any in-plane frame)
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class _Rough:
    chord: float             # farthest-pair distance
    le: np.ndarray           # in-plane (2,) end judged the leading edge
    te: np.ndarray           # the other end
    i_te: int                # its vertex index in the ring
    width: float             # largest width across the chord / chord
    le_te_ratio: float       # width 5 % from the LE end / width 5 % from the TE end
    airfoil_like: bool
    why: str                 # "" or why it is not airfoil-like


def _farthest_pair(P: np.ndarray) -> tuple[int, int]:
    idx = np.arange(len(P))
    if len(P) > 8:
        try:
            from scipy.spatial import ConvexHull

            idx = ConvexHull(P).vertices
        except (ValueError, RuntimeError):  # collinear or degenerate points (QhullError): all of them
            idx = np.arange(len(P))
    H = P[idx]
    d2 = np.sum((H[:, None, :] - H[None, :, :]) ** 2, axis=-1)
    i, j = np.unravel_index(int(np.argmax(d2)), d2.shape)
    return int(idx[i]), int(idx[j])


def _widths(S: np.ndarray, N: np.ndarray, s_q: np.ndarray) -> np.ndarray:
    """Width (max - min of N) of the ring where it crosses each line S = s_q."""
    S2, N2 = np.roll(S, -1), np.roll(N, -1)
    lo, hi = np.minimum(S, S2), np.maximum(S, S2)
    sq = s_q[None, :]
    hit = (lo[:, None] <= sq) & (hi[:, None] > sq)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (sq - S[:, None]) / (S2 - S)[:, None]
    n = N[:, None] + t * (N2 - N)[:, None]
    top = np.where(hit, n, -np.inf).max(axis=0)
    bot = np.where(hit, n, np.inf).min(axis=0)
    w = top - bot
    return np.where(np.isfinite(w), w, 0.0)


def _rough(P: np.ndarray, bodies: int = 1) -> _Rough:
    """Farthest-pair chord, which end is the LE (the thicker), and airfoil-likeness (step 2)."""
    i, j = _farthest_pair(P)
    c = float(np.hypot(*(P[j] - P[i])))
    if not c > 0:
        return _Rough(0.0, P[i], P[j], j, float("inf"), 1.0, False, "a degenerate section")
    u = (P[j] - P[i]) / c
    w = np.array([-u[1], u[0]])
    S = (P - P[i]) @ u
    N = (P - P[i]) @ w
    grid = np.linspace(0.02, 0.98, 49) * c
    width = float(_widths(S, N, grid).max()) / c
    wi, wj = _widths(S, N, np.array([0.05 * c, 0.95 * c]))
    if wi >= wj:
        le, te, i_te, ratio = P[i], P[j], j, wi / max(wj, 1e-12 * c)
    else:
        le, te, i_te, ratio = P[j], P[i], i, wj / max(wi, 1e-12 * c)
    why = ""
    if bodies > 1:
        why = f"{bodies} separate bodies in the section"
    elif width > THIN_MAX:
        why = f"not thin (width {100 * width:.0f} % of its length)"
    elif ratio < LE_TE_RATIO_MIN:
        why = f"no thick leading and thin trailing end (end widths {ratio:.2f} : 1)"
    return _Rough(c, le, te, i_te, width, float(ratio), not why, why)


# ---------------------------------------------------------------------------------------------
# foils and the shape distance
# ---------------------------------------------------------------------------------------------

def signed_camber(foil) -> tuple[float, float]:
    """(camber / c, x/c) of the largest camber magnitude of a normalized foil, sign kept (+ toward
    its +y): :attr:`Airfoil.max_camber` of the foil, or of its mirror image when the camber line
    bows mostly toward -y."""
    from airfoil_tool.geometry import Airfoil

    c = foil.camber(FOIL_X)
    if not np.any(np.isfinite(c)):
        return float("nan"), float("nan")
    if c[int(np.nanargmax(np.abs(c)))] >= 0:
        return foil.max_camber
    mirror = Airfoil(foil.name, foil.coords[::-1] * np.array([1.0, -1.0]))
    cm, xc = mirror.max_camber
    return -cm, xc


def _surfaces(foil) -> np.ndarray:
    """(2, K) upper and lower y/c of a normalized foil at :data:`FOIL_X`."""
    return np.vstack([foil.upper(FOIL_X), foil.lower(FOIL_X)])


def shape_distance(a, b) -> float:
    """RMS vertical distance of the surfaces of two foils, each normalized to unit chord
    (step 5 of the module docstring), in chords. ``a``, ``b``: :class:`~airfoil_tool.geometry.Airfoil`."""
    return _distance(_surfaces(a.normalize()), _surfaces(b.normalize()))


def _distance(sa: np.ndarray, sb: np.ndarray) -> float:
    d2 = (sa - sb) ** 2
    ok = np.all(np.isfinite(d2), axis=0)
    if not np.any(ok):
        return float("inf")
    return float(math.sqrt(np.mean(d2[:, ok]) ))


@lru_cache(maxsize=4)
def _library(ids: tuple[str, ...] | None) -> tuple[tuple[str, np.ndarray], ...]:
    from airfoil_tool.geometry import bundled_foils, load_foil

    names = ids if ids is not None else tuple(bundled_foils())
    return tuple((n, _surfaces(load_foil(n).normalize())) for n in names)


def nearest_foil(foil, foils: Sequence[str] | None = None) -> tuple[str, float]:
    """The foil id (of ``foils``, default every bundled foil) nearest to ``foil`` by
    :func:`shape_distance`, and that distance [chords]."""
    lib = _library(tuple(foils) if foils is not None else None)
    if not lib:
        raise InputError("no bundled foils to compare with", field="foils")
    s = _surfaces(foil.normalize())
    dist = [(_distance(s, ref), name) for name, ref in lib]
    d, name = min(dist)
    return name, d


# ---------------------------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Station:
    """One measured section.

    r_m: radius [m]; q_m: the mesh coordinate of the cut along the span axis [m]; chord_m: LE to
    TE midpoint [m]; pitch_deg: chord-line pitch against the plane of rotation, + LE up [deg];
    t_c, x_t: largest thickness / chord and its x/c; camber, x_camber: largest camber / chord
    (signed, + toward up) and its x/c; te_gap: trailing-edge gap / chord; le_m, te_m: LE and TE
    midpoint in mesh coordinates [m]; foil, foil_distance: nearest bundled foil and its shape
    distance [chords]; airfoil_like: the section passed the airfoil test; note: why not, or "".
    """

    r_m: float
    q_m: float
    chord_m: float
    pitch_deg: float
    t_c: float
    x_t: float
    camber: float
    x_camber: float
    te_gap: float
    le_m: tuple[float, float, float]
    te_m: tuple[float, float, float]
    foil: str
    foil_distance: float
    airfoil_like: bool
    note: str = ""


@dataclass(frozen=True)
class WingMeasurement:
    """A wing measured from its mesh (see the module docstring).

    span_axis: mesh axis of the span (``x``/``y``/``z``); span_detected: found from the sections
    (False: given); motion, up: the direction of motion (toward the LE) and the thrust direction
    as signed mesh axes (``-x``, ``+z``); up_from: ``camber`` or ``right-hand rule``; spin_sense:
    ``ccw`` when the wing spins counter-clockwise seen from above (omega along up), else ``cw``;
    r_offset_m: radius of the mesh origin; r_root_m, r_tip_m: radii of the mesh's end faces;
    axis_scores: per tried axis, (airfoil-like sections of 9, median foil distance);
    warnings: what the user should know (not airfoil-like stations, an open mesh).
    """

    source: str
    span_axis: str
    span_detected: bool
    motion: str
    up: str
    up_from: str
    spin_sense: str
    r_offset_m: float
    r_root_m: float
    r_tip_m: float
    stations: tuple[Station, ...]
    axis_scores: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    def table(self, alpha_from_pitch: bool = False):
        """The wing table (a :class:`~airfoil_tool.columns.Columns` table): ``r_m, chord_m, foil,
        pitch_deg, t_c, camber, foil_distance`` (plus ``alpha_deg = pitch_deg`` with
        ``alpha_from_pitch``), one row per station, sorted by r. ``simulate --wing`` and ``trim``
        read it (pitch held)."""
        from airfoil_tool.columns import Columns

        rows = [(s.r_m, s.chord_m, s.foil, s.pitch_deg, s.t_c, s.camber, s.foil_distance) for s in self.stations]
        t = Columns.from_rows(rows, TABLE_COLUMNS).sort_by("r_m")
        if alpha_from_pitch:
            t = t.with_column("alpha_deg", t["pitch_deg"], at=3)
        return t

    def to_dict(self) -> dict:
        from dataclasses import asdict

        d = asdict(self)
        d["stations"] = [asdict(s) for s in self.stations]
        d["axis_scores"] = {k: {"airfoil_like": v[0], "median_foil_distance": v[1]}
                            for k, v in self.axis_scores.items()}
        d["warnings"] = list(self.warnings)
        return d


# ---------------------------------------------------------------------------------------------
# measuring
# ---------------------------------------------------------------------------------------------

def _axis_index(span_axis) -> int | None:
    if span_axis is None:
        return None
    s = str(span_axis).strip().lower()
    if s not in AXES:
        raise InputError(f"span axis must be x, y or z, not '{span_axis}'", field="span_axis")
    return AXES.index(s)


def _rate_axis(mesh: MeshData, axis: int) -> tuple[int, list]:
    """Cut the mesh at :data:`DETECT_FRACTIONS` of its extent along ``axis``: the number of
    airfoil-like sections and the (cut, rough shape) pairs."""
    lo, hi = mesh.bounds[:, axis]
    a, b = plane_axes(axis)
    cuts = []
    for f in DETECT_FRACTIONS:
        c = cut_section(mesh, axis, lo + f * (hi - lo))
        if c is not None:
            cuts.append((c, _rough(c.outer[:, [a, b]], c.bodies)))
    return sum(1 for _, r in cuts if r.airfoil_like), cuts


def _median_foil_distance(axis: int, cuts: list, foils, most: int = 3) -> float:
    """Median over (at most ``most``) airfoil-like sections of the distance to the nearest foil,
    each the nearer of its two sides taken as up (the mirror image y -> -y has the surfaces
    ``(-y_lower, -y_upper)``)."""
    a, b = plane_axes(axis)
    good = [(c, r) for c, r in cuts if r.airfoil_like]
    if len(good) > most:
        good = [good[i] for i in np.linspace(0, len(good) - 1, most).round().astype(int)]
    lib = _library(tuple(foils) if foils is not None else None)
    dists = []
    for c, r in good:
        try:
            sf = _surfaces(_selig(c.outer[:, [a, b]], r).normalize())
        except InputError:
            continue
        dists.append(min(_distance(s, ref) for s in (sf, -sf[::-1]) for _, ref in lib))
    return float(np.median(dists)) if dists else float("inf")


def _span_axis(md: MeshData, k_given: int | None, foils, where: dict) -> tuple[int, list, dict]:
    """The span axis (step 2), its detection cuts and the scores of the axes tried.

    Every axis is rated; the span axis has the most airfoil-like sections, a tie going to the
    smallest median foil distance. A given axis is refused when most of its sections are not
    airfoil-like, or when another axis is as airfoil-like and at least three times nearer the
    foils while the given one is beyond :data:`NOT_A_FOIL_DISTANCE` (the cuts run across the chord).
    """
    rated = {k: _rate_axis(md, k) for k in range(3)}
    best = max(n for n, _ in rated.values())
    need = (len(DETECT_FRACTIONS) + 1) // 2
    scores: dict[str, tuple[int, float]] = {}
    for k in range(3):   # the shape distance breaks a tie of the counts
        n, cuts = rated[k]
        wanted = n > 0 and (n == best or k == k_given)
        scores[AXES[k]] = (n, _median_foil_distance(k, cuts, foils) if wanted else float("nan"))
    if k_given is None:
        tied = [k for k in range(3) if rated[k][0] == best]
        k = min(tied, key=lambda a: scores[AXES[a]][1])
        if rated[k][0] < need:
            raise InputError("not a wing: along no axis are the sections airfoil-like (one closed, "
                             "thin loop, thick at one end and thin at the other)", **where)
        return k, rated[k][1], scores
    k = k_given
    n, d = scores[AXES[k]]
    if n < need:
        raise InputError(f"not a wing along {AXES[k]}: most sections across that axis are not "
                         "airfoil-like (one closed, thin loop, thick at one end and thin at the other)", **where)
    better = [a for a in range(3) if a != k and rated[a][0] >= n and scores[AXES[a]][1] < d / 3]
    if better and d > NOT_A_FOIL_DISTANCE:
        a = min(better, key=lambda a: scores[AXES[a]][1])
        raise InputError(f"the sections across {AXES[k]} are not airfoils (median distance to the nearest "
                         f"foil {d:.3f} chords), those across {AXES[a]} are ({scores[AXES[a]][1]:.4f}): "
                         f"the span runs along {AXES[a]}", field="span_axis")
    return k, rated[k][1], scores


def _selig(P2: np.ndarray, rough: _Rough):
    """The section as an :class:`Airfoil` in Selig order, in a frame with x from the rough LE to
    the rough TE and y perpendicular to it, opened at the trailing edge (step 4)."""
    u = (rough.te - rough.le) / rough.chord
    w = np.array([-u[1], u[0]])
    X = np.column_stack([(P2 - rough.le) @ u, (P2 - rough.le) @ w])
    i_le = int(np.argmin(np.sum(X ** 2, axis=1)))
    return _open_at_te(X, rough.i_te, i_le)


def _open_at_te(X: np.ndarray, i_te: int, i_le: int):
    """``X``: ring in a frame with the LE left and the TE right; ``i_te``, ``i_le``: the vertices
    of the farthest pair. Turn the ring counter-clockwise, follow the TE base from ``i_te`` both
    ways while its edges are steeper than 60 deg to the chord ``i_le -> i_te`` (and stay within
    10 % of the chord of the TE), and return the Selig outline from the upper TE corner over the
    LE to the lower one (a sharp TE: from the TE point round to itself)."""
    from airfoil_tool.geometry import Airfoil

    n = len(X)
    if polygon_area(X) < 0:
        X = X[::-1]
        i_te, i_le = n - 1 - i_te, n - 1 - i_le
    v = X[i_te] - X[i_le]
    c = float(np.hypot(*v))
    u = v / c
    s = (X - X[i_le]) @ u

    def steep(k, step):
        j = (k + step) % n
        e = X[j] - X[k]
        L = float(np.hypot(*e))
        return L > 0 and abs(float(e @ u)) < TE_STEEP_COS * L and s[j] > 0.9 * c

    fwd = i_te
    for _ in range(n // 4):
        if not steep(fwd, 1):
            break
        fwd = (fwd + 1) % n
    bwd = i_te
    for _ in range(n // 4):
        if not steep(bwd, -1):
            break
        bwd = (bwd - 1) % n
    # counter-clockwise from the TE runs over the upper surface: forward from the upper corner
    if fwd == bwd:   # a sharp TE: one point, first and last
        idx = [(fwd + k) % n for k in range(n)] + [fwd]
    else:
        idx = [(fwd + k) % n for k in range((bwd - fwd) % n + 1)]
    return Airfoil("section", X[idx])


def _stations_q(lo: float, hi: float, stations: int) -> np.ndarray:
    inset = END_INSET * (hi - lo)
    if stations == 1:
        return np.array([0.5 * (lo + hi)])
    return np.linspace(lo + inset, hi - inset, stations)


def measure_wing(mesh, *, units: str = "mm", stations: int = DEFAULT_STATIONS,
                 r_m: Sequence[float] | None = None, span_axis: str | None = None,
                 r_offset_m: float = 0.0, foils: Sequence[str] | None = None) -> WingMeasurement:
    """Measure a wing mesh at stations along its span (the module docstring gives the method).

    mesh: a mesh file path (STL/OBJ/PLY/GLB), a :class:`MeshData` or a loft ``WingMesh``.
    units: length unit of the file, ``mm`` (default) or ``m``. stations: number of evenly spaced
    stations (>= 1; ignored when ``r_m`` is given). r_m: the radii to measure at [m].
    span_axis: ``x``, ``y`` or ``z`` (default: detected from the sections). r_offset_m: radius of
    the mesh origin [m] (r = +-q + r_offset_m). foils: ids to name the nearest of (default every
    bundled foil).

    Raises :class:`InputError` (field named) for bad arguments, an unreadable or empty mesh, and a
    mesh none of whose axes gives airfoil-like sections ("not a wing"). Stations that are not
    airfoil-like are measured all the same, flagged (``Station.note``) and warned about.
    """
    try:
        n_st = int(stations)
        if n_st != stations:
            raise ValueError
    except (TypeError, ValueError):
        raise InputError(f"the number of stations must be a whole number, not {stations!r}",
                         field="stations") from None
    if r_m is None and not 1 <= n_st <= MAX_STATIONS:
        raise InputError(f"the number of stations must be 1..{MAX_STATIONS}, not {n_st}", field="stations")
    off = float(r_offset_m)
    if not math.isfinite(off):
        raise InputError(f"{r_offset_m!r} m is not a finite radius offset", field="r_offset_m")
    k_given = _axis_index(span_axis)
    if r_m is not None:
        radii = np.asarray(list(r_m), dtype=float)
        if radii.size == 0 or radii.size > MAX_STATIONS or not np.all(np.isfinite(radii)):
            raise InputError("the station radii must be 1 to 1000 finite numbers", field="r_m")
    md = as_mesh(mesh, units)
    where = {"path": md.source} if md.source else {"field": "mesh"}
    found: list[str] = []
    if md.open_edges:
        found.append(f"the mesh is not closed ({md.open_edges} edges not shared by exactly two "
                     "faces): open sections are skipped")

    k, cuts, scores = _span_axis(md, k_given, foils, where)
    a, b = plane_axes(k)
    good = [(c, r) for c, r in cuts if r.airfoil_like]

    # the frame (step 3)
    u = np.array([(r.te - r.le) / r.chord for _, r in good])
    mot_is_a = float(np.median(np.abs(u[:, 0]))) >= float(np.median(np.abs(u[:, 1])))
    m_ax, s_ax = (a, b) if mot_is_a else (b, a)
    lo_q, hi_q = md.bounds[:, k]
    span_sign = 1.0 if 0.5 * (lo_q + hi_q) >= 0 else -1.0
    le_side = [np.sign((r.le - r.te)[0 if mot_is_a else 1]) for _, r in good]
    m_sign = 1.0 if sum(le_side) >= 0 else -1.0
    e = np.eye(3)
    d_span, d_mot = span_sign * e[k], m_sign * e[m_ax]
    rh_up = np.cross(d_span, d_mot)
    d_up = e[s_ax] * (1.0 if rh_up[s_ax] > 0 else -1.0)
    cambers = []
    for c, r in good:
        try:
            f = _section_airfoil(c.outer, d_mot, d_up)[0].normalize()
            cl = f.camber(FOIL_X)
            cambers.append(float(cl[int(np.nanargmax(np.abs(cl)))]))
        except InputError:
            continue
    med_camber = float(np.median(cambers)) if cambers else 0.0
    if abs(med_camber) < SYMMETRIC_CAMBER:
        up_from = "right-hand rule"
    else:
        up_from = "camber"
        if med_camber < 0:
            d_up = -d_up
    spin_sense = "ccw" if float(np.dot(rh_up, d_up)) > 0 else "cw"

    def r_of(q):
        return span_sign * q + off

    r_ends = sorted([r_of(lo_q), r_of(hi_q)])
    if r_m is not None:
        qs = (radii - off) / span_sign
        outside = [float(x) for x, q in zip(radii, qs) if not (lo_q < q < hi_q)]
        if outside:
            raise InputError(f"station radius {outside[0]:g} m is outside the wing "
                             f"({r_ends[0]:.4g}..{r_ends[1]:.4g} m)", field="r_m")
    else:
        qs = _stations_q(lo_q, hi_q, n_st)

    out: list[Station] = []
    for q in qs:
        st = _measure_station(md, k, float(q), r_of(float(q)), d_mot, d_up, foils)
        if st is None:
            found.append(f"r = {r_of(float(q)):.4g} m: no closed section")
            continue
        if st.note:
            found.append(f"r = {st.r_m:.4g} m: {st.note}")
        out.append(st)
    if not out:
        raise InputError("no station gave a closed section", **where)
    out.sort(key=lambda s: s.r_m)
    for msg in found:
        warn(msg)

    def name(vec):
        i = int(np.argmax(np.abs(vec)))
        return ("+" if vec[i] > 0 else "-") + AXES[i]

    return WingMeasurement(md.source, AXES[k], k_given is None, name(d_mot), name(d_up), up_from,
                           spin_sense, off, r_ends[0], r_ends[1], tuple(out), scores, tuple(found))


def _section_airfoil(P3: np.ndarray, d_mot: np.ndarray, d_up: np.ndarray):
    """The outer loop in the section frame (x = -p.motion, y = p.up) as a Selig Airfoil (step 4),
    and the loop in that frame."""
    X = np.column_stack([-(P3 @ d_mot), P3 @ d_up])
    # the TE is the farthest-pair end downstream (larger x), whatever the widths say
    i, j = _farthest_pair(X)
    i_te, i_le = (i, j) if X[i, 0] > X[j, 0] else (j, i)
    return _open_at_te(X, i_te, i_le), X


def _measure_station(md: MeshData, k: int, q: float, r: float, d_mot, d_up, foils) -> Station | None:
    cut = cut_section(md, k, q)
    if cut is None:
        return None
    foil, X = _section_airfoil(cut.outer, d_mot, d_up)
    rough = _rough(X, cut.bodies)
    note = ""
    if cut.bodies > 1:
        note = f"{cut.bodies} separate bodies in the section (the largest measured)"
    elif not rough.airfoil_like:
        note = f"not airfoil-like: {rough.why}"
    elif rough.le[0] > rough.te[0]:
        note = "not airfoil-like: its thick end trails the direction of motion"
    nrm = foil.normalize()
    tr = nrm.normalization
    chord = tr.chord
    pitch = math.degrees(tr.rotation_rad)
    le_xy = np.asarray(tr.offset)
    te_xy = foil.trailing_edge

    def to3(xy):
        p = np.zeros(3)
        p[k] = q
        return tuple(float(v) for v in p - xy[0] * d_mot + xy[1] * d_up)

    t, xt = nrm.max_thickness
    cm, xc = signed_camber(nrm)
    name, dist = nearest_foil(nrm, foils)
    if not note and dist > NOT_A_FOIL_DISTANCE:
        note = f"far from every bundled foil (nearest {name} at {dist:.3f} chords)"
    return Station(float(r), float(q), float(chord), float(pitch), float(t), float(xt), float(cm),
                   float(xc), float(nrm.te_gap), to3(le_xy), to3(te_xy), name, float(dist),
                   not note, note)


# ---------------------------------------------------------------------------------------------
# writing
# ---------------------------------------------------------------------------------------------

#: decimals written per column: 1 um, 1e-4 deg, 1e-5 of chord (far below the accuracy of a cut)
WRITE_DECIMALS = {"r_m": 6, "chord_m": 6, "pitch_deg": 4, "alpha_deg": 4, "t_c": 5, "camber": 5,
                  "foil_distance": 6}


def measurement_comments(m: WingMeasurement, source_name: str, alpha_from_pitch: bool = False,
                         command: str | None = None) -> list[str]:
    """The comment lines (without ``#``) that say where a measured table came from and how it
    was measured; ``command`` (the command line that made it) is added when given."""
    n = len(m.stations)
    lines = [f"Wing measured from the mesh {source_name}: {n} sections cut normal to its {m.span_axis} axis "
             f"({'found from the sections' if m.span_detected else 'given'}), radius r = |{m.span_axis}| + "
             f"{m.r_offset_m:g} m (the mesh spans r = {m.r_root_m:.4g}..{m.r_tip_m:.4g} m).",
             f"Motion toward {m.motion}, up {m.up} (from the {m.up_from}), spin {m.spin_sense} seen from above.",
             "chord_m: leading edge (outline point farthest from the trailing-edge midpoint) to the trailing-edge "
             "midpoint; pitch_deg: chord-line angle against the plane of rotation, + leading edge up (pitch held).",
             "foil: nearest bundled foil by the RMS vertical distance of the unit-chord upper and lower "
             "surfaces at 99 x/c (foil_distance, chords); t_c, camber: largest thickness and camber / chord."]
    if alpha_from_pitch:
        lines.append("alpha_deg = pitch_deg: the paper aero model holds the chord-line angle as the angle of "
                     "attack (no inflow twist).")
    if command:
        lines.append(f"Made by: {command}")
    return lines


def write_measured_table(m: WingMeasurement, path, force: bool = False, *, source_name: str | None = None,
                         alpha_from_pitch: bool = False, command: str | None = None) -> Path:
    """Write the measured wing table as CSV (:func:`airfoil_tool.wingtable.write_wing_table`,
    rounded to :data:`WRITE_DECIMALS`) headed by ``#`` comment lines saying where it came from
    (:func:`measurement_comments`). Atomic; refuses to overwrite unless ``force``."""
    from airfoil_tool.fileio import atomic_path
    from airfoil_tool.wingtable import write_wing_table

    name = source_name if source_name is not None else (Path(m.source).name if m.source else "(in memory)")
    head = "".join(f"# {ln}\n" for ln in measurement_comments(m, name, alpha_from_pitch, command))
    t = m.table(alpha_from_pitch)
    for k, v in WRITE_DECIMALS.items():
        if k in t.columns:
            t = t.with_column(k, np.round(np.asarray(t[k], dtype=float), v))
    with atomic_path(path, force) as tmp:
        write_wing_table(t, tmp, force=True)
        tmp.write_text(head + tmp.read_text(encoding="utf-8"), encoding="utf-8")
    return Path(path)
