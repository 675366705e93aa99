"""Polar data model: one :class:`Polar` per (foil, Re, Mach, Ncrit, transition) and a
:class:`PolarSet` that interpolates over many foils and Reynolds numbers.

Interpolation rule (XFLR5's rule):

* inside one polar: linear in angle of attack ``alpha_deg`` between neighbouring converged
  points; no extrapolation (NaN outside the converged alpha range);
* across a gap of missing alpha (non-converged points) wider than 1.5 x the polar's alpha
  step (the median spacing of its points) the answer is NaN instead of a bridge;
* in Reynolds number: linear between the two polars that bracket ``re``,
  ``y = (1 - w) y_lo + w y_hi`` with ``w = (re - Re_lo) / (Re_hi - Re_lo)``;
* outside the Re range: clamped to the nearest polar, with one :func:`~airfoil_tool.errors.warn`
  per foil and side (below / above) per PolarSet, naming foil and Re.

One foil's polars are interpolated only when they share one Ncrit and one Mach: a foil with
polars at several values is refused (InputError naming the foil and the values) unless the set
is told which to take (``PolarSet(polars, ncrit=9.0)`` or ``ps.select(ncrit=9.0, mach=0.0)``).

Units: ``alpha_deg`` in degrees (as in every polar file), ``re`` dimensionless, all
coefficients dimensionless.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Callable, Iterable, Sequence

import numpy as np

from airfoil_tool.columns import Columns
from airfoil_tool.errors import InputError, warn
from airfoil_tool.ids import foil_key, resolve_foil
from airfoil_tool.polars.section import re_bracket

if TYPE_CHECKING:  # pragma: no cover
    from airfoil_tool.polars.identity import PolarIdentity

COLUMNS = ["alpha_deg", "cl", "cd", "cdp", "cm", "xtr_top", "xtr_bot", "cpmin"]
#: extra columns kept when a source has them (written back by the XFLR5 writer)
EXTRA_COLUMNS = ["chinge", "xcp"]
#: derived columns accepted by :meth:`PolarSet.at` / :meth:`PolarSet.lookup`
DERIVED_COLUMNS = ["cl_cd"]

GAP_FACTOR = 1.5


def _as_float(v) -> np.ndarray:
    """``v`` as a float array; entries that are not numbers become NaN."""
    a = np.asarray(v)
    if a.dtype.kind in "fiub":
        return a.astype(float, copy=False)
    out = np.full(a.shape, np.nan)
    for i, x in enumerate(a.reshape(-1)):
        try:
            out.flat[i] = float(x)
        except (TypeError, ValueError):
            pass
    return out


def _normalize_data(data, polar_type: int) -> Columns:
    """Return a float :class:`~airfoil_tool.columns.Columns` table with every COLUMNS entry (NaN
    where absent), sorted by alpha (by re then alpha for type 4), without NaN alpha and without
    duplicate alpha (first kept). ``data``: a mapping of column name to values, a Columns table,
    a pandas DataFrame, or None."""
    src = data if data is not None else {}
    if hasattr(src, "columns") and not isinstance(src, Columns):    # a pandas DataFrame
        names = [str(c) for c in src.columns]
        get = lambda c: src[c].to_numpy()  # noqa: E731
    else:
        names = list(src.columns if isinstance(src, Columns) else src.keys())
        get = lambda c: np.asarray(src[c])  # noqa: E731
    keep = list(COLUMNS)
    if polar_type == 4 or "re" in names:
        keep.append("re")
    keep += [c for c in EXTRA_COLUMNS if c in names]
    n = len(get(names[0])) if names else 0
    cols: dict[str, np.ndarray] = {}
    for c in keep:
        if c in names:
            cols[c] = _as_float(get(c)).reshape(-1)
        else:
            cols[c] = np.full(n, np.nan)
    a = cols["alpha_deg"]
    ok = np.isfinite(a)
    if polar_type == 4:
        r = cols["re"]
        order = np.lexsort((a, r))
        order = order[ok[order]]
        ra, aa = r[order], a[order]
        first = np.ones(len(order), dtype=bool)
        first[1:] = ~((ra[1:] == ra[:-1]) & (aa[1:] == aa[:-1]))
    else:
        order = np.argsort(a, kind="mergesort")
        order = order[ok[order]]
        aa = a[order]
        first = np.ones(len(order), dtype=bool)
        first[1:] = aa[1:] != aa[:-1]
    order = order[first]
    return Columns({c: v[order] for c, v in cols.items()})


@dataclass(frozen=True, eq=False)
class Polar:
    """One polar: aerodynamic coefficients vs angle of attack for one foil and flow setting.

    ``data``: a :class:`~airfoil_tool.columns.Columns` table (built from any mapping of columns
    or a DataFrame given here) with the columns ``alpha_deg`` [deg], ``cl``, ``cd``, ``cdp``, ``cm``, ``xtr_top``,
    ``xtr_bot`` [x/c], ``cpmin`` (NaN where the source has none), sorted by ``alpha_deg``,
    converged points only. Type-4 polars (alpha fixed, Re swept) carry an extra ``re``
    column and are sorted by it. Sources that have them keep ``chinge`` and ``xcp`` too.
    ``identity``: the :class:`~airfoil_tool.polars.identity.PolarIdentity` read from the
    polar file's sidecar, None when unknown (no sidecar, or one that does not describe the file).
    """

    foil: str
    re: float
    data: Columns
    mach: float = 0.0
    ncrit: float = 9.0
    polar_type: int = 1
    source: str = ""
    panels: int | None = None
    alpha_deg_fixed: float | None = None
    n_failed: int = 0
    xtr_forced: tuple[float, float] = (1.0, 1.0)   # forced transition x/c (top, bottom)
    identity: "PolarIdentity | None" = None

    def __post_init__(self):
        object.__setattr__(self, "foil", str(self.foil).strip())
        object.__setattr__(self, "re", float(self.re))
        object.__setattr__(self, "polar_type", int(self.polar_type))
        object.__setattr__(self, "data", _normalize_data(self.data, self.polar_type))
        if self.polar_type == 4 and self.alpha_deg_fixed is None and len(self.data):
            object.__setattr__(self, "alpha_deg_fixed", float(self.data["alpha_deg"][0]))

    @classmethod
    def _restored(cls, data: Columns, **values) -> "Polar":
        """A Polar rebuilt from the parts of one that was built before (the parse cache):
        ``data`` is already normalized, so it is not normalized again."""
        from dataclasses import fields

        obj = object.__new__(cls)
        for f in fields(cls):
            object.__setattr__(obj, f.name, values.get(f.name, f.default))
        object.__setattr__(obj, "data", data)
        return obj

    # -- conveniences -------------------------------------------------------------------
    @property
    def key(self) -> str:
        """The foil-id key (:func:`airfoil_tool.ids.foil_key`) of this polar's foil."""
        return foil_key(self.foil)

    @property
    def empty(self) -> bool:
        return len(self.data) == 0

    @property
    def alpha_step(self) -> float:
        """Nominal alpha step [deg]: the median spacing of the converged points (NaN if < 2)."""
        a = self.data["alpha_deg"]
        if len(a) < 2:
            return float("nan")
        return float(np.median(np.diff(a)))

    def values(self, column: str) -> np.ndarray:
        """One column as a float array; ``cl_cd`` is computed as cl / cd."""
        if column == "cl_cd":
            cl = self.data["cl"]
            cd = self.data["cd"]
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.where(cd > 0, cl / cd, np.nan)
        names = self.data.columns
        if column not in names:
            raise InputError(f"unknown polar column '{column}'; known: "
                             f"{', '.join(list(names) + DERIVED_COLUMNS)}")
        return self.data[column]

    def with_data(self, data, **changes) -> "Polar":
        """A copy with new data (and any metadata changes)."""
        return replace(self, data=data, **changes)

    def __repr__(self) -> str:
        return (f"Polar(foil={self.foil!r}, re={self.re:g}, type={self.polar_type}, "
                f"ncrit={self.ncrit:g}, mach={self.mach:g}, points={len(self.data)}, "
                f"source={self.source!r})")


# ---------------------------------------------------------------------------------------
# fast gap-aware interpolation inside the polars of one foil

def median_steps(alpha: np.ndarray, run: np.ndarray, n_runs: int) -> np.ndarray:
    """The nominal alpha step [deg] of each run of points: ``np.median(np.diff(a))`` of the
    alphas ``a`` of each run (the middle step, or the mean of the two middle ones), NaN for a
    run of fewer than 2 points.

    ``alpha``: every point's alpha [deg], sorted by ``run`` (0..n_runs-1) and by alpha inside
    a run. All runs at once (the polars of a foil, or one foil's points at many Re).
    """
    same = run[1:] == run[:-1]
    steps, sr = np.diff(alpha)[same], run[:-1][same]
    s = steps[np.lexsort((steps, sr))]
    m = np.bincount(sr, minlength=n_runs)
    s0 = np.concatenate([[0], np.cumsum(m)[:-1]]).astype(int)
    med = np.full(n_runs, np.nan)
    odd, even = m % 2 == 1, (m > 0) & (m % 2 == 0)
    med[odd] = s[s0[odd] + m[odd] // 2]
    med[even] = (s[s0[even] + m[even] // 2 - 1] + s[s0[even] + m[even] // 2]) / 2
    return med


class _FoilGrid:
    """Per-foil precomputation for fully vectorized evaluation of all its fixed-Re polars.

    All polars' alpha arrays are concatenated, each shifted by ``j * _SHIFT`` so that one
    ``np.searchsorted`` locates (polar j, alpha) pairs of any mix of polars at once.
    """

    _SHIFT = 4096.0   # > any alpha span [deg]; a power of two keeps the shifted sums exact

    def __init__(self, name: str, polars: list[Polar]):
        self.name = name
        self.polars = polars
        self.re = np.array([p.re for p in polars], dtype=float)
        alphas = [p.values("alpha_deg") for p in polars]
        counts = np.array([len(a) for a in alphas], dtype=int)
        self.start = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(int) if len(counts) \
            else np.zeros(0, int)
        self.end = self.start + counts
        self.a = np.concatenate(alphas) if alphas else np.zeros(0)
        self.a_shift = np.concatenate([a + j * self._SHIFT for j, a in enumerate(alphas)]) \
            if alphas else np.zeros(0)
        gap = np.zeros(len(self.a), dtype=bool)        # gap[k]: interval (k, k+1) is a gap
        if len(self.a) >= 2:
            run = np.repeat(np.arange(len(alphas)), counts)
            inner = run[1:] == run[:-1]                 # steps inside one polar
            d = np.diff(self.a)
            med = median_steps(self.a, run, len(alphas))
            gap[:-1] = inner & (d > GAP_FACTOR * med[run[:-1]] * (1 + 1e-9))
        self.gap = gap
        self._cols: dict[str, np.ndarray] = {}

    def column(self, name: str) -> np.ndarray:
        y = self._cols.get(name)
        if y is None:
            y = (np.concatenate([p.values(name) for p in self.polars]) if self.polars
                 else np.zeros(0))
            self._cols[name] = y
        return y

    def evaluate(self, j: np.ndarray, alpha: np.ndarray, cols: Sequence[str]) -> list[np.ndarray]:
        """Values of ``cols`` of polar ``j[i]`` at ``alpha[i]`` (gap-aware linear, NaN outside)."""
        j = np.asarray(j, dtype=np.intp)
        x = np.asarray(alpha, dtype=float)
        s, e = self.start[j], self.end[j]
        k = np.searchsorted(self.a_shift, x + j * self._SHIFT, side="right") - 1
        k = np.minimum(np.maximum(k, s), np.maximum(e - 2, s))
        k1 = np.minimum(k + 1, e - 1)
        a0, a1 = self.a[k], self.a[k1]
        den = a1 - a0
        den[den == 0.0] = np.inf          # one-point polars: t = 0
        t = (x - a0) / den
        bad = ~((x >= self.a[s]) & (x <= self.a[e - 1]))          # also catches NaN alpha
        bad |= self.gap[k] & (x > a0) & (x < a1)
        any_bad = bad.any()
        out = []
        for c in cols:
            y = self.column(c)
            y0, y1 = y[k], y[k1]
            v = (1.0 - t) * y0 + t * y1       # exact at t = 0 and t = 1 for finite y
            if np.isnan(v).any():             # a NaN neighbour must not spoil a node value
                v = np.where(t == 0.0, y0, np.where(t == 1.0, y1, v))
            if any_bad:
                v[bad] = np.nan
            out.append(v)
        return out


class PolarSet:
    """A set of polars over many foils and Reynolds numbers (see module docstring).

    ``foils`` holds one display name per foil key (the first name seen), sorted.
    ``polars`` holds every polar given (type 4 and empty ones included); interpolation
    uses only non-empty type-1/2 polars. When two such polars of one foil share a Re,
    the one with more points is used and a warning is emitted.

    Ncrit and Mach are never mixed within one foil: ``ncrit`` / ``mach`` select the polars at
    that value (see :meth:`select`); without a selection a foil whose polars carry several
    values is refused when it is first used (InputError naming the foil and the values,
    field ``ncrit`` or ``mach``).

    Clamping warnings are emitted once per foil and side for the lifetime of the set.
    """

    def __init__(self, polars: Iterable[Polar], *, ncrit: float | None = None,
                 mach: float | None = None):
        self.polars: list[Polar] = list(polars)
        self.ncrit = None if ncrit is None else float(ncrit)
        self.mach = None if mach is None else float(mach)
        names: dict[str, str] = {}
        by_key: dict[str, list[Polar]] = {}   # every polar of each foil key, in the given order
        for p in self.polars:
            k = p.key
            names.setdefault(k, p.foil)
            by_key.setdefault(k, []).append(p)
        self._names = names
        self._by_key = by_key
        self.foils: list[str] = sorted(names.values(), key=lambda s: (s.lower(), s))
        self._grids: dict[str, _FoilGrid] = {}
        self._warned: set[tuple[str, str]] = set()
        self._lookups: dict[tuple, Callable] = {}

    def __getstate__(self) -> dict:
        """A set pickles as its polars, its selection and the warnings it gave (not its caches)."""
        return {"polars": self.polars, "ncrit": self.ncrit, "mach": self.mach, "warned": self._warned}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["polars"], ncrit=state["ncrit"], mach=state["mach"])
        self._warned = set(state["warned"])

    def __len__(self) -> int:
        return len(self.polars)

    def __iter__(self):
        return iter(self.polars)

    def __repr__(self) -> str:
        return f"PolarSet({len(self.polars)} polars, foils={self.foils})"

    def select(self, *, ncrit: float | None = None, mach: float | None = None) -> "PolarSet":
        """The same polars with interpolation restricted to ``ncrit`` and/or ``mach``
        (an argument left None keeps this set's selection)."""
        return PolarSet(self.polars, ncrit=self.ncrit if ncrit is None else ncrit,
                        mach=self.mach if mach is None else mach)

    def _one_setting(self, name: str, cand: list[Polar]) -> list[Polar]:
        """``cand`` restricted to the selected Ncrit and Mach; InputError when they mix."""
        for attr, label in (("ncrit", "Ncrit"), ("mach", "Mach")):
            found = sorted({round(getattr(p, attr), 9) for p in cand})
            want = getattr(self, attr)
            if want is not None:
                keep = [p for p in cand if np.isclose(getattr(p, attr), want, rtol=1e-9, atol=1e-12)]
                if cand and not keep:
                    raise InputError(f"foil {name} has no polar at {label} {want:g} (its polars are "
                                     f"at {label} {', '.join(f'{v:g}' for v in found)})", field=attr)
                cand = keep
            elif len(found) > 1:
                raise InputError(f"foil {name} has polars at {label} "
                                 f"{', '.join(f'{v:g}' for v in found)}; they are not mixed: "
                                 f"choose one ({attr}=...)", field=attr)
        return cand

    # -- identification -----------------------------------------------------------------
    def resolve(self, foil: str, option: str | None = None, field: str | None = None) -> str:
        """The display name of ``foil`` by the foil-id rule; InputError listing known foils
        (naming ``field``, or ``option`` where a caller still passes one)."""
        name = self._names.get(foil_key(foil))  # one display name per key: the rule's only match
        if name is not None:
            return name
        return resolve_foil(foil, self.foils, option=option, field=field)

    def _grid(self, foil: str) -> _FoilGrid:
        key = foil_key(foil)
        g = self._grids.get(key)
        if g is not None:
            return g
        name = self.resolve(foil)
        cand = [p for p in self._by_key.get(key, ())
                if p.polar_type in (1, 2) and not p.empty]
        cand = self._one_setting(name, cand)
        cand.sort(key=lambda p: (p.re, -len(p.data)))
        chosen: list[Polar] = []
        for p in cand:
            last = chosen[-1].re if chosen else None   # np.isclose(p.re, last, rtol=1e-9, atol=0)
            if chosen and (p.re == last or abs(p.re - last) <= 1e-9 * abs(last)):
                warn(f"foil {name}: two polars at Re {p.re:g}; using the one with "
                     f"{len(chosen[-1].data)} points ({chosen[-1].source or 'unnamed'}), "
                     f"ignoring {p.source or 'unnamed'}")
                continue
            chosen.append(p)
        g = _FoilGrid(name, chosen)
        self._grids[key] = g
        return g

    def polars_for(self, foil: str) -> list[Polar]:
        """The non-empty type-1/2 polars of ``foil`` used for interpolation, sorted by Re."""
        return list(self._grid(foil).polars)

    def _need(self, foil: str) -> _FoilGrid:
        g = self._grid(foil)
        if not g.polars:
            raise InputError(f"foil '{g.name}' has no fixed-Re polar with data")
        return g

    def re_range(self, foil: str) -> tuple[float, float]:
        """(lowest, highest) Re of the foil's polars."""
        g = self._need(foil)
        return float(g.re[0]), float(g.re[-1])

    def has_cpmin(self, foil: str) -> bool:
        """True when every polar of the foil used for interpolation has Cp,min values."""
        g = self._grid(foil)
        return bool(g.polars) and all(np.isfinite(p.data["cpmin"]).any()
                                      for p in g.polars)

    # -- Re bracketing ------------------------------------------------------------------
    def _clamp_warn(self, g: _FoilGrid, side: str, re_value: float) -> None:
        k = (foil_key(g.name), side)
        if k in self._warned:
            return
        self._warned.add(k)
        lo, hi = g.re[0], g.re[-1]
        to = lo if side == "below" else hi
        warn(f"foil {g.name}: Re {re_value:.0f} is {side} its polar range "
             f"{lo:.0f}..{hi:.0f}; using the Re {to:.0f} polar")

    def _bracket(self, g: _FoilGrid, re: np.ndarray):
        """Indices (j0, j1) and weights w with value = (1-w) v[j0] + w v[j1]."""
        R = g.re
        re = np.asarray(re, dtype=float)
        if re.size == 0:
            z = np.zeros(re.shape, dtype=np.intp)
            return z, z, np.zeros(re.shape)
        rmin, rmax = re.min(), re.max()
        if rmin < R[0]:
            self._clamp_warn(g, "below", float(rmin))
        if rmax > R[-1]:
            self._clamp_warn(g, "above", float(rmax))
        return re_bracket(R, re)

    # -- point queries ------------------------------------------------------------------
    def lookup(self, foil: str, column: str | Sequence[str] = "cl") -> Callable:
        """A fast interpolant ``f(re, alpha_deg) -> ndarray`` (broadcast) for repeated calls.

        ``column`` is one name (f returns one array) or a sequence of names (f returns a
        tuple of arrays, sharing the bracketing work). Columns: COLUMNS minus alpha_deg,
        ``cl_cd`` (= cl/cd per point, then interpolated), and ``re``/extras when present.
        The curves are built once; each call costs one ``np.interp`` per polar and column.
        """
        cols = (column,) if isinstance(column, str) else tuple(column)
        cache_key = (foil_key(foil), cols, isinstance(column, str))
        f = self._lookups.get(cache_key)
        if f is not None:
            return f
        g = self._need(foil)
        single = isinstance(column, str)
        for c in cols:       # validate the names now, not at the first call
            g.column(c)

        def f(re, alpha_deg):
            re_b, al_b = np.broadcast_arrays(np.asarray(re, dtype=float),
                                             np.asarray(alpha_deg, dtype=float))
            shape = re_b.shape
            al_f = al_b.ravel()
            j0, j1, w = self._bracket(g, re_b.ravel())
            n = al_f.size
            vals = g.evaluate(np.concatenate([j0, j1]), np.concatenate([al_f, al_f]), cols)
            outs = []
            for v in vals:
                v0, v1 = v[:n], v[n:]
                val = (1.0 - w) * v0 + w * v1     # exact at w = 0 / 1 for finite values
                if np.isnan(val).any():
                    val = np.where(w == 0.0, v0, np.where(w == 1.0, v1, val))
                outs.append(val.reshape(shape))
            return outs[0] if single else tuple(outs)

        self._lookups[cache_key] = f
        return f

    def at(self, foil: str, re, alpha_deg, column: str = "cl"):
        """Interpolated ``column`` of ``foil`` at Reynolds number ``re`` and ``alpha_deg`` [deg].

        Linear in alpha inside each polar, linear in Re between the bracketing polars, clamped
        (with a warning) outside the Re range, NaN outside the converged alpha range and
        across alpha gaps wider than 1.5 steps. ``re`` and ``alpha_deg`` broadcast; returns a
        float when both are scalars, else an ndarray.
        """
        out = self.lookup(foil, column)(re, alpha_deg)
        if np.ndim(re) == 0 and np.ndim(alpha_deg) == 0:
            return float(out)
        return out

    # -- whole-polar queries ------------------------------------------------------------
    def at_re(self, foil: str, re: float) -> Polar:
        """A polar of ``foil`` at Reynolds number ``re``.

        Exactly at a polar's Re that polar is returned. Between two polars the alpha grid is
        the union of both polars' alpha values inside their common range, keeping only points
        valid (converged, not in a gap) in both; every column is ``(1-w) y_lo + w y_hi``.
        Outside the Re range the nearest polar is returned (with a warning).
        """
        g = self._need(foil)
        re = float(re)
        j0, j1, w = self._bracket(g, np.array([re]))
        j0, j1, w = int(j0[0]), int(j1[0]), float(w[0])
        if w == 0.0 or j0 == j1:
            return g.polars[j0]
        if w == 1.0:
            return g.polars[j1]
        p0, p1 = g.polars[j0], g.polars[j1]
        a0 = p0.data["alpha_deg"]
        a1 = p1.data["alpha_deg"]
        lo, hi = max(a0[0], a1[0]), min(a0[-1], a1[-1])
        grid = np.unique(np.round(np.concatenate([a0, a1]), 9))
        grid = grid[(grid >= lo) & (grid <= hi)]
        names = COLUMNS[1:] + [c for c in EXTRA_COLUMNS
                               if c in p0.data.columns and c in p1.data.columns]
        m = len(grid)
        both = g.evaluate(np.r_[np.full(m, j0), np.full(m, j1)], np.r_[grid, grid],
                          ["alpha_deg"] + names)
        # a point is kept when its alpha is supported (in range, not in a gap) by both polars
        support = both[0]
        valid = np.isfinite(support[:m]) & np.isfinite(support[m:])
        cols = {"alpha_deg": grid[valid]}
        for c, v in zip(names, both[1:]):
            cols[c] = ((1.0 - w) * v[:m] + w * v[m:])[valid]
        same = lambda a, b: a if a == b else float("nan")  # noqa: E731
        return Polar(foil=g.name, re=re, data=cols,
                     mach=same(p0.mach, p1.mach), ncrit=same(p0.ncrit, p1.ncrit),
                     polar_type=1 if p0.polar_type == p1.polar_type == 1 else p0.polar_type,
                     source=f"interpolated between Re {p0.re:g} and {p1.re:g}",
                     panels=p0.panels if p0.panels == p1.panels else None,
                     xtr_forced=p0.xtr_forced)

    def alpha_range(self, foil: str, re: float) -> tuple[float, float]:
        """(min, max) converged alpha [deg] of :meth:`at_re`; (nan, nan) if it has no points."""
        d = self.at_re(foil, re).data["alpha_deg"]
        if len(d) == 0:
            return float("nan"), float("nan")
        return float(d[0]), float(d[-1])


SUMMARY_COLUMNS = ["foil", "type", "re", "re_min", "re_max", "ncrit", "mach", "points",
                   "alpha_min_deg", "alpha_max_deg", "cl_cd_max", "alpha_cl_cd_max_deg",
                   "cl_max", "alpha_cl_max_deg", "has_cpmin", "source"]


def summarize(polars: Iterable[Polar]) -> "pd.DataFrame":  # noqa: F821
    """One row per polar (SUMMARY_COLUMNS), sorted by foil, type, Re.

    ``re`` is the polar's Re (NaN for type 4, whose swept range is ``re_min``..``re_max``);
    ``cl_cd_max`` is the largest Cl/Cd over points with Cd > 0 and ``alpha_cl_cd_max_deg`` its
    alpha [deg]; ``cl_max`` the largest Cl and ``alpha_cl_max_deg`` its alpha [deg].
    """
    import pandas as pd

    rows = []
    for p in polars:
        d = p.data
        a = d["alpha_deg"]
        cl = d["cl"]
        ratio = p.values("cl_cd")
        r = {"foil": p.foil, "type": p.polar_type, "ncrit": p.ncrit, "mach": p.mach,
             "points": int(len(d)), "source": p.source,
             "has_cpmin": bool(np.isfinite(d["cpmin"]).any())}
        if p.polar_type == 4 and "re" in d.columns and len(d):
            r.update(re=np.nan, re_min=float(np.min(d["re"])), re_max=float(np.max(d["re"])))
        else:
            r.update(re=p.re, re_min=p.re, re_max=p.re)
        nan = float("nan")
        r.update(alpha_min_deg=float(a.min()) if len(a) else nan,
                 alpha_max_deg=float(a.max()) if len(a) else nan)
        if np.isfinite(ratio).any():
            k = int(np.nanargmax(ratio))
            r.update(cl_cd_max=float(ratio[k]), alpha_cl_cd_max_deg=float(a[k]))
        else:
            r.update(cl_cd_max=nan, alpha_cl_cd_max_deg=nan)
        if np.isfinite(cl).any():
            k = int(np.nanargmax(cl))
            r.update(cl_max=float(cl[k]), alpha_cl_max_deg=float(a[k]))
        else:
            r.update(cl_max=nan, alpha_cl_max_deg=nan)
        rows.append(r)
    df = pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
    if len(df):
        df["_k"] = [foil_key(f) for f in df["foil"]]
        df = df.sort_values(["_k", "type", "re_min"], kind="mergesort").drop(columns="_k")
    return df.reset_index(drop=True)
