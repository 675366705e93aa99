"""The one section-polar evaluator of the rotor: ``(Re, alpha_rad) -> Cl, Cd`` per station.

Every stage that turns polars into wing loads (the planform's BEM, the as-built solve, the pitch
derivation, both aero models of the simulator) evaluates them through :class:`SectionPolars`,
with one policy that never answers NaN and always says where it left the data:

* **inside a polar's converged alpha range**: linear in alpha between converged points, exactly as
  :meth:`airfoil_tool.polars.model.PolarSet.at` (XFLR5's rule); the polar is resampled once on a
  regular 0.1 deg grid, which is exact for polars whose alphas are multiples of 0.1 deg (the bundled
  ones, and every XFOIL sweep of this toolkit) and within the linear-interpolation error of that
  grid otherwise;
* **across a gap** (missing points wider than 1.5 alpha steps, where :class:`PolarSet` answers NaN):
  bridged linearly and flagged (``in_gap``);
* **beyond the converged range** (stall, negative stall): blended from the value at the edge of the
  range to the flat plate, ``Cl = 2 sin a cos a``, ``Cd = 2 sin^2 a``, with a smoothstep weight over
  :data:`POST_STALL_BLEND_DEG` beyond the edge, ``Cd`` never below the edge value; flagged
  (``alpha_ok`` False);
* **in Reynolds number**: linear between the two polars that bracket ``Re``
  (:func:`re_bracket`, the rule of :class:`PolarSet`); outside the foil's Re range the nearest polar
  is used and the point flagged (``re_ok`` False).

Callers report the flags (the planform and the simulator's checks name the stations); the
evaluator itself never warns, so the BEM may call it thousands of times. Being linear in Re between
polars, it is bounded at any Re by the polars themselves (:meth:`SectionPolars.re_envelope`), which
the BEM's hover scan uses to skip points whose sign no Re can change.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from airfoil_tool.errors import InputError

POST_STALL_BLEND_DEG = 10.0
GRID_STEP_DEG = 0.1
GAP_FACTOR = 1.5


def re_bracket(re_nodes: np.ndarray, re) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Indices ``(j0, j1)`` and weights ``w`` with ``value = (1 - w) v[j0] + w v[j1]``.

    ``re_nodes``: sorted Reynolds numbers of a foil's polars; ``re`` is clamped to their range
    (the caller flags or warns about clamping). Linear in Re between the bracketing polars.
    """
    R = np.asarray(re_nodes, dtype=float)
    re = np.asarray(re, dtype=float)
    n = R.size
    if n == 1 or re.size == 0:
        z = np.zeros(re.shape, dtype=np.intp)
        return z, z, np.zeros(re.shape)
    rc = np.minimum(np.maximum(re, R[0]), R[-1])
    j0 = np.minimum(np.searchsorted(R, rc, side="right") - 1, n - 2)
    j1 = j0 + 1
    w = (rc - R[j0]) / (R[j1] - R[j0])
    return j0, j1, w


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


@dataclass(frozen=True)
class SectionCoeffs:
    """Coefficients and flags of one evaluation; arrays shaped like the query."""

    cl: np.ndarray
    cd: np.ndarray
    alpha_ok: np.ndarray   # inside the converged alpha range of the (Re-interpolated) polar
    re_ok: np.ndarray      # inside the foil's Re range (not clamped)
    in_gap: np.ndarray     # inside a bridged gap of missing points

    @property
    def ok(self) -> np.ndarray:
        return self.alpha_ok & self.re_ok & ~self.in_gap


def _resample(polar, grid: np.ndarray):
    """(cl, cd, gap) of one polar on ``grid`` [deg] by the module's policy; (lo, hi) its range."""
    d = polar.data
    a = np.asarray(d["alpha_deg"], dtype=float)
    cl_p = np.asarray(d["cl"], dtype=float)
    cd_p = np.asarray(d["cd"], dtype=float)
    ok = np.isfinite(a) & np.isfinite(cl_p) & np.isfinite(cd_p)
    a, cl_p, cd_p = a[ok], cl_p[ok], cd_p[ok]
    if a.size < 2:
        raise InputError(f"the polar of {polar.foil} at Re {polar.re:g} has fewer than 2 points",
                         field="polars")
    lo, hi = float(a[0]), float(a[-1])
    cl = np.interp(grid, a, cl_p)
    cd = np.interp(grid, a, cd_p)
    gr = np.radians(grid)
    cl_fp = 2.0 * np.sin(gr) * np.cos(gr)
    cd_fp = 2.0 * np.sin(gr) ** 2
    above = grid > hi
    w = _smoothstep((grid - hi) / POST_STALL_BLEND_DEG)
    cl = np.where(above, (1 - w) * cl_p[-1] + w * cl_fp, cl)
    cd = np.where(above, (1 - w) * cd_p[-1] + w * np.maximum(cd_fp, cd_p[-1]), cd)
    below = grid < lo
    w = _smoothstep((lo - grid) / POST_STALL_BLEND_DEG)
    cl = np.where(below, (1 - w) * cl_p[0] + w * cl_fp, cl)
    cd = np.where(below, (1 - w) * cd_p[0] + w * np.maximum(cd_fp, cd_p[0]), cd)
    gap = np.zeros(grid.shape, dtype=bool)
    d_a = np.diff(a)
    wide = np.nonzero(d_a > GAP_FACTOR * np.median(d_a) * (1 + 1e-9))[0]
    for k in wide:
        gap |= (grid > a[k]) & (grid < a[k + 1])
    return cl, np.maximum(cd, 0.0), gap, lo, hi


#: polar (held weakly; polars are not changed once loaded) -> its :func:`_resample` on the grid
_RESAMPLED: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _resampled(polar, grid: np.ndarray):
    """:func:`_resample` of ``polar`` on ``grid``, once per polar and grid."""
    try:
        per = _RESAMPLED.setdefault(polar, {})
    except TypeError:              # not weakly referenceable: no cache
        return _resample(polar, grid)
    key = (grid.size, float(grid[0]), float(grid[-1]))
    hit = per.get(key)
    if hit is None:
        hit = per[key] = _resample(polar, grid)
    return hit


@dataclass(frozen=True)
class _Group:
    """The stations whose foils share one set of Re nodes, with those foils' resampled tables
    stacked so one gather serves every station of the group (``flat = (foil * n_re + j) * n_grid + i``)."""

    idx: np.ndarray | None    # the group's stations (None: all stations, in order)
    R: np.ndarray             # Re nodes, sorted
    dR: np.ndarray            # R[j + 1] - R[j]
    row0: np.ndarray          # per station of the group: foil * n_re (the first node's row)
    cl: np.ndarray            # (n_foils * n_re * n_grid,)
    cd: np.ndarray
    gap: np.ndarray
    lo: np.ndarray            # (n_foils * n_re,): converged alpha range [deg]
    hi: np.ndarray

    def bracket(self, re):
        """:func:`re_bracket` of ``re`` on the group's nodes: ``(j0, w)`` (``j1 = j0 + 1``, or
        ``j0`` for a single polar)."""
        R = self.R
        if R.size == 1:
            return np.zeros(re.shape, dtype=np.intp), np.zeros(re.shape)
        rc = np.minimum(np.maximum(re, R[0]), R[-1])
        j0 = np.minimum(R.searchsorted(rc, side="right") - 1, R.size - 2)
        return j0, (rc - R[j0]) / self.dR[j0]


class SectionPolars:
    """Cl, Cd of each station's foil at (Re, alpha_rad) by the module's policy.

    ``polars``: a :class:`~airfoil_tool.polars.model.PolarSet` (anything with ``resolve`` and
    ``polars_for``); ``station_foils``: the foil id of each station, in station order (the foil-id
    rule of :mod:`airfoil_tool.ids`). Queries are arrays whose last axis is the station axis
    (any leading axes broadcast: states, scan points).
    """

    def __init__(self, polars, station_foils):
        if polars is None:
            raise InputError("the wings need polars", field="polars")
        names: list[str] = []
        resolved: dict[str, str] = {}
        for f in station_foils:
            if f not in resolved:
                try:
                    resolved[f] = polars.resolve(f)
                except InputError as err:
                    raise InputError(f"foil '{f}' has no polar ({err.message})", field="foil") from None
            names.append(resolved[f])
        self.station_foil = tuple(names)
        self.foils = sorted(set(names))
        self.grid_deg = np.arange(-180.0, 180.0 + 1e-9, GRID_STEP_DEG)
        self._per = {}
        for f in self.foils:
            pols = polars.polars_for(f)
            if not pols:
                raise InputError(f"foil '{f}' has no fixed-Re polar with data", field="foil")
            rows = [_resampled(p, self.grid_deg) for p in pols]
            idx = np.array([i for i, n in enumerate(names) if n == f], dtype=np.intp)
            self._per[f] = (idx, np.array([p.re for p in pols], float),
                            np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                            np.array([r[2] for r in rows]), np.array([r[3] for r in rows]),
                            np.array([r[4] for r in rows]))
        self._groups = self._group()

    def _group(self) -> tuple[_Group, ...]:
        by_nodes: dict[bytes, list[str]] = {}
        for f in self.foils:
            by_nodes.setdefault(self._per[f][1].tobytes(), []).append(f)
        n = self.n_stations
        groups = []
        for members in by_nodes.values():
            R = self._per[members[0]][1]
            idx = np.sort(np.concatenate([self._per[f][0] for f in members]))
            foil_of = {f: k for k, f in enumerate(members)}
            row0 = np.array([foil_of[self.station_foil[i]] * R.size for i in idx], dtype=np.intp)
            stack = [self._per[f] for f in members]
            groups.append(_Group(
                idx=None if idx.size == n else idx, R=R, dR=np.diff(R), row0=row0,
                cl=np.concatenate([p[2] for p in stack]).ravel(), cd=np.concatenate([p[3] for p in stack]).ravel(),
                gap=np.concatenate([p[4] for p in stack]).ravel(),
                lo=np.concatenate([p[5] for p in stack]), hi=np.concatenate([p[6] for p in stack])))
        return tuple(groups)

    @property
    def n_stations(self) -> int:
        return len(self.station_foil)

    def re_range(self, foil: str) -> tuple[float, float]:
        """(lowest, highest) Re of the polars of ``foil`` (a resolved name)."""
        R = self._per[foil][1]
        return float(R[0]), float(R[-1])

    def evaluate(self, re, alpha_rad) -> SectionCoeffs:
        """Coefficients and flags at ``re`` and ``alpha_rad`` [rad], shaped (..., n_stations)."""
        return self._evaluate(re, alpha_rad, True)

    def _alpha_cell(self, al):
        """Grid cell ``i0`` and weight ``t`` of alphas ``al`` [deg] (clamped to [-180, 180])."""
        x = (np.minimum(np.maximum(al, -180.0), 180.0) - self.grid_deg[0]) / GRID_STEP_DEG
        i0 = np.minimum(np.maximum(np.floor(x).astype(np.intp), 0), self.grid_deg.size - 2)
        return i0, x - i0

    def _query(self, re, alpha_rad):
        re, al = np.asarray(re, float), np.degrees(np.asarray(alpha_rad, float))
        if re.shape != al.shape:
            re, al = np.broadcast_arrays(re, al)
        if re.shape[-1:] != (self.n_stations,):
            raise InputError(f"query for {re.shape[-1:] or 0} stations, the rotor has {self.n_stations}",
                             field="stations_m")
        return re, al

    def _evaluate(self, re, alpha_rad, flags: bool):
        re, al = self._query(re, alpha_rad)
        ng = self.grid_deg.size
        one = len(self._groups) == 1 and self._groups[0].idx is None
        if not one:
            cl = np.empty(re.shape)
            cd = np.empty(re.shape)
        if flags:
            a_ok = np.empty(re.shape, bool)
            r_ok = np.empty(re.shape, bool)
            gap = np.empty(re.shape, bool)
        for g in self._groups:
            rr = re if g.idx is None else re[..., g.idx]
            aa = al if g.idx is None else al[..., g.idx]
            j0, w = g.bracket(rr)
            i0, t = self._alpha_cell(aa)
            n0 = g.row0 + j0
            k0 = n0 * ng + i0                              # (lower Re node, lower alpha)
            k1 = k0 + ng if g.R.size > 1 else k0           # (upper Re node, lower alpha)
            k0p, k1p = k0 + 1, k1 + 1
            u, v = 1 - t, 1 - w
            T = g.cl
            c = v * (T[k0] * u + T[k0p] * t) + w * (T[k1] * u + T[k1p] * t)
            T = g.cd
            d = v * (T[k0] * u + T[k0p] * t) + w * (T[k1] * u + T[k1p] * t)
            if one:
                cl, cd = c, d
            else:
                cl[..., g.idx] = c
                cd[..., g.idx] = d
            if not flags:
                continue
            n1 = n0 + 1 if g.R.size > 1 else n0
            lo = v * g.lo[n0] + w * g.lo[n1]
            hi = v * g.hi[n0] + w * g.hi[n1]
            sl = Ellipsis if g.idx is None else (Ellipsis, g.idx)
            a_ok[sl] = (aa >= lo - 1e-9) & (aa <= hi + 1e-9)
            r_ok[sl] = (rr >= g.R[0] * (1 - 1e-9)) & (rr <= g.R[-1] * (1 + 1e-9))
            near = t >= 0.5
            gap[sl] = (g.gap[k0 + near] & (w < 1.0)) | (g.gap[k1 + near] & (w > 0.0))
        if not flags:
            return cl, cd
        return SectionCoeffs(cl, cd, a_ok, r_ok, gap)

    def flat_tables(self) -> tuple:
        """The evaluator's tables as flat arrays, for a compiled transcription of :meth:`__call__`
        (:mod:`airfoil_tool.bemscan`), built once: ``(group, row0, base, R, dR, nR, cl, cd, ng,
        grid0_deg, step_deg)``. Station ``i`` belongs to group ``group[i]`` whose Re nodes are
        ``R[g, :nR[g]]`` (``dR`` their steps); its value at Re node ``j`` and alpha cell ``k`` is
        ``cl[base[g] + (row0[i] + j) * ng + k]``."""
        hit = getattr(self, "_flat", None)
        if hit is not None:
            return hit
        n, G = self.n_stations, len(self._groups)
        width = max(g.R.size for g in self._groups)
        group = np.empty(n, np.intp)
        row0 = np.empty(n, np.intp)
        base = np.empty(G, np.intp)
        R = np.zeros((G, width))
        dR = np.ones((G, max(width - 1, 1)))
        nR = np.empty(G, np.intp)
        at = 0
        for k, g in enumerate(self._groups):
            idx = np.arange(n) if g.idx is None else g.idx
            group[idx] = k
            row0[idx] = g.row0
            base[k] = at
            at += g.cl.size
            R[k, :g.R.size] = g.R
            dR[k, :g.dR.size] = g.dR
            nR[k] = g.R.size
        cl = np.concatenate([g.cl for g in self._groups])
        cd = np.concatenate([g.cd for g in self._groups])
        self._flat = (group, row0, base, R, dR, nR, cl, cd, self.grid_deg.size,
                      float(self.grid_deg[0]), GRID_STEP_DEG)
        return self._flat

    def re_envelope(self, alpha_rad, a, b) -> tuple[np.ndarray, np.ndarray]:
        """The least and greatest value over all Re of ``a Cl + b Cd`` at ``alpha_rad`` [rad].

        ``a``, ``b`` broadcast with ``alpha_rad`` (shaped (..., n_stations)). The evaluator is linear
        in Re between a foil's polars and holds the end polars beyond them, so the extremes lie on
        the polars themselves: this is the envelope of the foil's polars at that alpha, a bound of
        what :meth:`__call__` answers there at any Re.
        """
        z = np.zeros(np.broadcast_shapes(np.shape(alpha_rad), np.shape(a), np.shape(b)))
        _, al = self._query(z, alpha_rad)
        a = np.broadcast_to(a, z.shape)
        b = np.broadcast_to(b, z.shape)
        ng = self.grid_deg.size
        lo, hi = np.empty(z.shape), np.empty(z.shape)
        for g in self._groups:
            sl = Ellipsis if g.idx is None else (Ellipsis, g.idx)
            i0, t = self._alpha_cell(al[sl])
            j = np.arange(g.R.size).reshape((-1,) + (1,) * i0.ndim)
            k = (g.row0 + j) * ng + i0                      # (n_re, ...)
            u = 1 - t
            y = a[sl] * (g.cl[k] * u + g.cl[k + 1] * t) + b[sl] * (g.cd[k] * u + g.cd[k + 1] * t)
            lo[sl] = y.min(axis=0)
            hi[sl] = y.max(axis=0)
        return lo, hi

    def __call__(self, re, alpha_rad):
        """``(cl, cd)`` at ``re`` and ``alpha_rad`` [rad] (the BEM's coefficient function)."""
        return self._evaluate(re, alpha_rad, False)
