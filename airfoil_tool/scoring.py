"""Per-Reynolds operating-point scoring: the paper's composite score J, alpha*, and screening.

Paper, Sec. "Reynolds number-Specific Operating-Point Optimization" (Eq. "performance score")::

    J = 0.50 n(Cl/Cd) + 0.30 n(Cl) + 0.20 n(Cp,min)

For one Reynolds number every selected foil's polar is brought to that Re
(:meth:`PolarSet.at_re`: the file at that Re or a point-by-point interpolation between the two
bracketing polars, clamped with a warning outside the covered range). Every converged
(foil, alpha) point of all the selected foils is pooled into one *group*; each metric is
normalized over the group, J is computed on every point, and the angle of attack that
maximizes J is each foil's operating point alpha* at that Re. Foils are ranked by J* = J(alpha*).
The groups of a run (many Re: a sweep, a planform's stations) are scored together on arrays by
:func:`score_groups` (each group normalized on its own); the per-group tables of
:class:`ScoreResult` are built only when they are read.

Normalization ``n`` (``ScoreOptions.norm``):

``max`` (default)
    ``n(x) = x / max_group(x)`` for Cl/Cd and Cl. For Cp,min the term is built on the
    suction-peak magnitude ``s = -Cp,min``:

    * ``cpmin="reward"`` (default): ``n = Cp,min / min_group(Cp,min)`` (= s / max s): the most
      negative Cp,min of the group scores 1. This reproduces the paper's published ranking.
    * ``cpmin="penalize"``: ``n = max_group(Cp,min) / Cp,min`` (= min s / s): the mildest
      suction peak scores 1; this is the sense the paper's text states ("penalizes operating
      points with aggressive pressure gradients"). Note that this ratio is hyperbolic in Cp,min.

``minmax``
    ``n(x) = (x - min) / (max - min)`` on Cl/Cd, Cl and the suction magnitude ``s = -Cp,min``
    (so with ``reward`` the most negative Cp,min scores 1), reversed (``1 - n``) for Cp,min when
    penalizing (the mildest peak scores 1). A metric constant over the group scores 1 everywhere.

Sign safety: a ratio form needs a reference of the right sign. When max(Cl/Cd) or max(Cl) of
the group is <= 0 (only possible inside a negative-lift ``--alpha`` window), or when the Cp,min
reference is >= 0 (reward: min Cp,min >= 0; penalize: max Cp,min >= 0 — never the case on
real polars, where some surface point always sees suction), that term of that group falls back
to the min-max form of the same sense, with a warning. With ``reward`` and a negative reference,
a point with Cp,min >= 0 simply scores <= 0 (order is preserved).

Weights are used as given (J is *not* divided by their sum); they must be finite and sum to a
positive number. A negative weight turns its term into a penalty. A foil whose polar has no
Cp,min (XFOIL PACC, airfoiltools CSV) gets J = w1' n(Cl/Cd) + w2' n(Cl) with
``w' = w * (w1+w2+w3) / (w1+w2)`` (the Cp,min weight is spread over the other two terms in
proportion, so the weights still sum to the same total); it is flagged ``no-cpmin`` and warned.
Non-converged points never enter a group (the polar model only keeps converged points).

Flags on a foil's alpha*:

``alpha-edge``   alpha* is the first or last converged alpha of the foil's polar at that Re
                 (the true optimum may lie outside the computed range);
``window-edge``  alpha* is at a limit of ``alpha_range_deg`` while the polar continues beyond;
``gap``          a neighbour of alpha* is missing (spacing > 1.5 x the polar's median step),
                 typically non-converged points next to stall;
``re-clamped``   the requested Re is outside the foil's polar Re range (polar clamped);
``no-cpmin``     the Cp,min term was dropped for this foil.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable, Sequence

import numpy as np

from airfoil_tool.columns import Columns
from airfoil_tool.errors import InputError, collect_warnings, warn
from airfoil_tool.numfmt import format_re, format_span
from airfoil_tool.polars.model import median_steps

POINT_COLUMNS = ["foil", "alpha_deg", "cl", "cd", "cl_cd", "cpmin", "n_cl_cd", "n_cl", "n_cpmin", "J"]
BEST_COLUMNS = ["foil", "alpha_deg", "cl", "cd", "cl_cd", "cpmin", "J", "flags"]
SCREEN_COLUMNS = ["rank", "foil", "cl_cd_mean", "cl_cd_min", "cl_cd_peak", "alpha_peak_deg", "re_peak",
                  "n_re_ok", "n_re", "kept"]

NORMS = ("max", "minmax")
SENSES = ("reward", "penalize")
GAP_FACTOR = 1.5  # a spacing larger than this many median steps is a gap


@dataclass(frozen=True)
class ScoreOptions:
    """How J is built.

    weights: (w_Cl/Cd, w_Cl, w_Cpmin), used as given; finite, sum > 0.
    norm: ``"max"`` or ``"minmax"`` (see module docstring).
    cpmin: ``"reward"`` (most negative Cp,min scores 1) or ``"penalize"`` (mildest scores 1).
    alpha_range_deg: optional (min, max) window in degrees; points outside never enter a group.
    """

    weights: tuple[float, float, float] = (0.5, 0.3, 0.2)
    norm: str = "max"
    cpmin: str = "reward"
    alpha_range_deg: tuple[float, float] | None = None

    def validate(self) -> "ScoreOptions":
        """Return self, or raise InputError naming the offending field (``weights``, ``norm``,
        ``cpmin``, ``alpha_range_deg``)."""
        w = tuple(self.weights)
        if len(w) != 3:
            raise InputError(f"needs 3 weights (Cl/Cd, Cl, Cpmin), got {len(w)}", field="weights")
        try:
            wf = [float(x) for x in w]
        except (TypeError, ValueError):
            raise InputError(f"weights {w} are not numbers", field="weights") from None
        if not all(np.isfinite(wf)):
            raise InputError(f"weights {w} are not all finite", field="weights")
        if any(x < 0 for x in wf):
            raise InputError(f"weights {','.join(f'{x:g}' for x in wf)}: each must be >= 0 (a negative "
                             "weight rewards the opposite of its term)", field="weights")
        if sum(wf) <= 0:
            raise InputError(f"weights {','.join(f'{x:g}' for x in wf)} sum to {sum(wf):g}; "
                             "the sum must be positive", field="weights")
        if self.norm not in NORMS:
            raise InputError(f"'{self.norm}' is not one of {', '.join(NORMS)}", field="norm")
        if self.cpmin not in SENSES:
            raise InputError(f"'{self.cpmin}' is not one of {', '.join(SENSES)}", field="cpmin")
        if self.alpha_range_deg is not None:
            try:
                lo, hi = (float(x) for x in self.alpha_range_deg)
            except (TypeError, ValueError):
                raise InputError(f"alpha window {self.alpha_range_deg} is not two numbers MIN, MAX",
                                 field="alpha_range_deg") from None
            if not (np.isfinite(lo) and np.isfinite(hi)) or hi < lo:
                raise InputError(f"bad alpha window {self.alpha_range_deg}", field="alpha_range_deg")
        return self

    def header(self) -> str:
        """One line stating weights, normalization and Cp,min sense (every output starts with it)."""
        w = ",".join(f"{x:g}" for x in self.weights)
        sense = ("reward: most negative Cp,min scores 1" if self.cpmin == "reward"
                 else "penalize: mildest Cp,min scores 1")
        s = f"J = {w} x (Cl/Cd, Cl, Cp,min); norm={self.norm}; cpmin={sense}"
        if self.alpha_range_deg is not None:
            s += f"; alpha {self.alpha_range_deg[0]:g}..{self.alpha_range_deg[1]:g} deg"
        return s


@dataclass(eq=False)
class ScoreResult:
    """Scores of one Reynolds-number group: group ``index`` of a :class:`ScoreGroups`.

    points: every pooled point; a :class:`~airfoil_tool.columns.Columns` table of
        :data:`POINT_COLUMNS` (``n_*`` are the normalized terms, ``n_cpmin`` NaN for foils without
        Cp,min).
    best: one row per foil at alpha*, sorted by J descending; a Columns table of
        :data:`BEST_COLUMNS` (``flags`` is a list of strings per row, see module docstring).
    Both tables are built from the group's arrays on first use (``.to_frame()`` for a DataFrame).
    warnings: the warnings raised while scoring this group (also re-emitted through ``warn``).
    """

    re: float
    options: ScoreOptions
    groups: "ScoreGroups" = field(repr=False)
    index: int = 0
    warnings: list[str] = field(default_factory=list)

    @cached_property
    def points(self) -> Columns:
        return self.groups.points_table(self.index)

    @cached_property
    def best(self) -> Columns:
        return self.groups.best_table(self.index)

    def to_dict(self) -> dict:
        """This group as a JSON-ready dict: re, weights, norm, cpmin, results (one per foil at
        alpha*, best first) and warnings."""
        rows = [{"foil": name, "alpha_deg": a, "cl": cl, "cd": cd, "cl_cd": e, "cpmin": cp, "J": j,
                 "flags": list(fl)}
                for name, a, cl, cd, e, cp, j, fl in self.groups.best_rows(self.index)]
        re = float(self.re)
        return {"re": int(re) if re.is_integer() else re,
                "weights": [float(w) for w in self.options.weights],
                "norm": self.options.norm, "cpmin": self.options.cpmin,
                "results": rows, "warnings": list(self.warnings)}

    def best_rows(self) -> list[tuple]:
        """The ``best`` table as plain rows (:data:`BEST_COLUMNS`, best first)."""
        return self.groups.best_rows(self.index)

    @property
    def winner(self) -> str | None:
        order = self.groups.ranking(self.index)
        return self.groups.foils[order[0]] if order else None


# ----------------------------------------------------------------------------------------------
# foil selection
# ----------------------------------------------------------------------------------------------

def _select_foils(ps, foils: Sequence[str] | None) -> list[str]:
    if foils is None:
        names = []
        for name in ps.foils:
            if ps.polars_for(name):
                names.append(name)
            else:
                warn(f"{name}: no fixed-Re (type 1/2) polar with data; left out")
    else:
        names = []
        for f in foils:
            name = ps.resolve(f, field="foils")
            if not ps.polars_for(name):
                raise InputError(f"foil '{name}' has no fixed-Re (type 1/2) polar with data",
                                 field="foils")
            if name not in names:
                names.append(name)
    if not names:
        raise InputError("no foil with a fixed-Re polar to score", field="ps")
    return names


# ----------------------------------------------------------------------------------------------
# the numeric core: every foil and every Reynolds number at once
# ----------------------------------------------------------------------------------------------

def _clean(message: str) -> str:
    """A warning text as the warning channel records it (whitespace runs collapsed)."""
    return " ".join(str(message).split())


def _group_reduce(ufunc, x: np.ndarray, gid: np.ndarray, n_groups: int, empty: float) -> np.ndarray:
    """``ufunc.reduce`` of ``x`` over each group (``x`` sorted by ``gid``); ``empty`` where a
    group has no element."""
    out = np.full(n_groups, empty)
    if x.size:
        cnt = np.bincount(gid, minlength=n_groups)
        nz = np.flatnonzero(cnt)
        first = np.concatenate([[0], np.cumsum(cnt)[:-1]])[nz]
        out[nz] = ufunc.reduceat(x, first)
    return out


def _minmax_groups(x: np.ndarray, gid: np.ndarray, n_groups: int, groups: np.ndarray | None = None):
    """``(x - min) / (max - min)`` over each group; 1 in a group where x is constant. Only the
    points of ``groups`` (all when None) are written; the others are NaN."""
    lo = _group_reduce(np.minimum, x, gid, n_groups, np.nan)
    hi = _group_reduce(np.maximum, x, gid, n_groups, np.nan)
    flat = ~(hi > lo)
    out = (x - lo[gid]) / (hi - lo)[gid]
    out[flat[gid]] = 1.0
    if groups is not None:
        out[~groups[gid]] = np.nan
    return out


def _normalize_terms(x: np.ndarray, gid: np.ndarray, res: np.ndarray, norm: str, what: str,
                     notes: list[list[str]]) -> np.ndarray:
    """A 'bigger is better' metric (Cl/Cd or Cl) normalized over each group (module docstring):
    ``x / max`` (``max``, min-max with a note in ``notes[k]`` when max <= 0) or min-max."""
    n_groups = res.size
    if norm == "minmax":
        return _minmax_groups(x, gid, n_groups)
    ref = _group_reduce(np.maximum, x, gid, n_groups, np.nan)
    out = x / ref[gid]
    bad = ~(ref > 0)
    if bad.any():
        for k in np.flatnonzero(bad):
            notes[k].append(f"Re {format_re(res[k])}: max {what} of the group is {ref[k]:.4g} <= 0; "
                            f"{what} normalized min-max instead")
        mm = _minmax_groups(x, gid, n_groups, bad)
        sel = bad[gid]
        out[sel] = mm[sel]
    return out


def _normalize_cpmin_groups(cp: np.ndarray, gid: np.ndarray, res: np.ndarray, norm: str, sense: str,
                            notes: list[list[str]]) -> np.ndarray:
    """Cp,min (points that have it, sorted by group) normalized over each group in ``sense``
    (module docstring); a wrong-signed ``max`` reference falls back to min-max with a note."""
    n_groups = res.size
    lo = _group_reduce(np.minimum, cp, gid, n_groups, np.nan)
    hi = _group_reduce(np.maximum, cp, gid, n_groups, np.nan)
    out = np.empty(cp.shape)
    fallback = np.ones(n_groups, dtype=bool)
    if norm == "max":
        ref = lo if sense == "reward" else hi
        good = ref < 0
        sel = good[gid]
        out[sel] = cp[sel] / ref[gid][sel] if sense == "reward" else ref[gid][sel] / cp[sel]
        present = np.zeros(n_groups, dtype=bool)
        present[gid] = True
        for k in np.flatnonzero(present & ~good):
            notes[k].append(f"Re {format_re(res[k])}: Cp,min reference {ref[k]:.4g} is not negative; "
                            f"Cp,min ({sense}) normalized min-max instead")
        fallback = ~good
    if fallback.any():
        sel = fallback[gid]
        n = _minmax_groups(-cp, gid, n_groups)  # suction magnitude: most negative Cp,min -> 1
        if sense != "reward":
            n = 1.0 - n
        n[~(hi > lo)[gid]] = 1.0  # constant over the group: every point is the best
        out[sel] = n[sel]
    return out


def _support_points(ps, foil: str, res: np.ndarray):
    """Converged points of ``foil`` at every Re of ``res``, one Re after the other, each sorted by alpha.

    Returns ``(k, alpha_deg, cl, cd, cpmin)``: ``k`` the index into ``res`` of each point. At a
    polar's Re (after clamping to the foil's Re range) the points are that polar's; between two
    polars the alpha grid is the union of both polars' alphas inside their common range, every
    column linear in Re (the points of ``ps.at_re(foil, re).data``), computed through the model's
    ``lookup`` interpolant in one call for all Re. A point is kept when that interpolant
    supports it (in range, not in a gap, of both polars).
    """
    pols = ps.polars_for(foil)
    if not pols:
        raise InputError(f"foil '{foil}' has no fixed-Re polar with data")
    R = np.array([p.re for p in pols])
    rc = np.clip(res, R[0], R[-1])
    on = np.abs(R[None, :] - rc[:, None]) <= 1e-12 * np.abs(rc[:, None])
    any_on, first_on = on.any(axis=1).tolist(), on.argmax(axis=1).tolist()
    below = (np.searchsorted(R, rc) - 1).tolist()
    cache: dict[tuple[str, int], np.ndarray] = {}
    grids = []
    for hit, i, j in zip(any_on, first_on, below):
        key = ("on", i) if hit else ("between", j)
        g = cache.get(key)
        if g is None:
            if hit:
                g = pols[i].values("alpha_deg")
            else:
                a0, a1 = pols[j].values("alpha_deg"), pols[j + 1].values("alpha_deg")
                lo, hi = max(a0[0], a1[0]), min(a0[-1], a1[-1])
                g = np.unique(np.round(np.concatenate([a0, a1]), 9))
                g = g[(g >= lo) & (g <= hi)]
            cache[key] = g
        grids.append(g)
    sizes = [g.size for g in grids]
    k = np.repeat(np.arange(res.size), sizes)
    alpha = np.concatenate(grids) if grids else np.zeros(0)
    cl, cd, cp = ps.lookup(foil, ("cl", "cd", "cpmin"))(res[k], alpha)
    ok = np.isfinite(cl)  # the support indicator, as in PolarSet.at_re
    return k[ok], alpha[ok], cl[ok], cd[ok], cp[ok]


def polar_arrays(ps, foil: str, re: float) -> dict[str, np.ndarray]:
    """Converged points of ``foil`` at ``re`` as arrays alpha_deg, cl, cd, cpmin (sorted by alpha).

    The same points as ``ps.at_re(foil, re).data`` (the exact polar at a file's Re, or the union
    of both bracketing polars' alpha values inside their common range, valid in both, linear in
    Re; clamped outside the Re range), computed through the model's fast ``lookup`` interpolant
    instead of building a Polar (see :func:`_support_points`, which does many Re at once).
    """
    _, alpha, cl, cd, cp = _support_points(ps, foil, np.array([float(re)]))
    return {"alpha_deg": alpha, "cl": cl, "cd": cd, "cpmin": cp}


@dataclass
class _FoilPoints:
    """One foil's converged points at every Re of a scoring run (see :func:`_foil_points`)."""

    k: np.ndarray            # Re index of each point kept for the groups
    full_index: np.ndarray   # each kept point's index into the full arrays
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cpmin: np.ndarray        # NaN at every point of an Re where the foil has no Cp,min
    full_k: np.ndarray       # Re index of every converged point (before the alpha window)
    full_alpha: np.ndarray   # alpha of every converged point [deg]
    has_cp: np.ndarray       # (n_re,) the foil has Cp,min at that Re
    clamped: np.ndarray      # (n_re,) the Re is outside the foil's polar range
    notes: list[list[str]]   # (n_re,) warnings of this foil at each Re, in order


def _foil_points(ps, foil: str, res: np.ndarray, options: ScoreOptions) -> _FoilPoints:
    """Converged points of ``foil`` at every Re of ``res`` (clamped/interpolated), inside the
    alpha window, with the notes each Re raises (clamping, points without Cp,min)."""
    n_re = res.size
    notes: list[list[str]] = [[] for _ in range(n_re)]
    lo, hi = ps.re_range(foil)
    clamped = (res < lo * (1 - 1e-9)) | (res > hi * (1 + 1e-9))
    parts = []
    # the polar model warns once per foil and side per set; outside the range we say it for
    # every Re, once, so its own words are dropped there
    for mask in (clamped, ~clamped):
        idx = np.flatnonzero(mask)
        if not idx.size:
            continue
        with collect_warnings() as inner:
            k, *cols = _support_points(ps, foil, res[idx])
        kept = [m for m in inner if not (mask is clamped and "polar range" in m)]
        notes[int(idx[0])].extend(kept)
        parts.append((idx[k], *cols))
    if len(parts) == 2:
        k, alpha, cl, cd, cp = (np.concatenate(c) for c in zip(*parts))
        order = np.argsort(k, kind="stable")
        k, alpha, cl, cd, cp = k[order], alpha[order], cl[order], cd[order], cp[order]
    else:
        k, alpha, cl, cd, cp = parts[0]
    for i in np.flatnonzero(clamped):
        to = lo if res[i] < lo else hi
        notes[i].append(f"{foil}: Re {format_re(res[i])} is outside its polar range "
                        f"{format_span(lo, hi, re=True)}; clamped to the Re {format_re(to)} polar")
    ok = np.isfinite(alpha) & np.isfinite(cl) & np.isfinite(cd) & (cd > 0)
    if not ok.all():
        k, alpha, cl, cd, cp = k[ok], alpha[ok], cl[ok], cd[ok], cp[ok]
    has_cp = np.zeros(n_re, dtype=bool)
    has_cp[k[np.isfinite(cp)]] = True
    keep = np.ones(k.shape, dtype=bool)
    if options.alpha_range_deg is not None:
        a0, a1 = options.alpha_range_deg
        keep &= (alpha >= a0 - 1e-9) & (alpha <= a1 + 1e-9)
    row_has = has_cp[k]
    miss = keep & row_has & ~np.isfinite(cp)
    if miss.any():
        counts = np.bincount(k[miss], minlength=n_re)
        for i in np.flatnonzero(counts):
            notes[i].append(f"{foil} at Re {format_re(res[i])}: {int(counts[i])} point(s) without "
                            "Cp,min left out")
        keep &= ~miss
    idx = np.flatnonzero(keep)
    return _FoilPoints(k=k[idx], full_index=idx, alpha_deg=alpha[idx], cl=cl[idx], cd=cd[idx],
                       cpmin=np.where(row_has, cp, np.nan)[idx], full_k=k, full_alpha=alpha,
                       has_cp=has_cp, clamped=clamped, notes=notes)


def _star_flags(fp: _FoilPoints, star_full: dict[int, int], window) -> dict[int, list[str]]:
    """Flags of alpha* (module docstring) of one foil at each Re index of ``star_full``
    (Re index -> index of alpha* in the foil's full arrays), against its converged alphas there."""
    tol = 1e-9
    a, k = fp.full_alpha, fp.full_k
    n_re = fp.has_cp.size
    b0 = np.searchsorted(k, np.arange(n_re), side="left")
    b1 = np.searchsorted(k, np.arange(n_re), side="right")
    med = median_steps(a, k, n_re)
    if window is not None:
        inside = np.flatnonzero((a >= window[0] - tol) & (a <= window[1] + tol))
        ik = k[inside]
        i0 = np.searchsorted(ik, np.arange(n_re), side="left")
        i1 = np.searchsorted(ik, np.arange(n_re), side="right")
    al = a.tolist()
    out: dict[int, list[str]] = {}
    for r, g in star_full.items():
        flags = []
        first, last = int(b0[r]), int(b1[r]) - 1
        a_star = al[g]
        if abs(a_star - al[first]) < tol or abs(a_star - al[last]) < tol:
            flags.append("alpha-edge")
        elif window is not None and i1[r] > i0[r]:
            w0, w1 = al[inside[i0[r]]], al[inside[i1[r] - 1]]
            if abs(a_star - w0) < tol or abs(a_star - w1) < tol:
                flags.append("window-edge")
        if last - first + 1 >= 3:
            left = al[g] - al[g - 1] if g > first else 0.0
            right = al[g + 1] - al[g] if g < last else 0.0
            if med[r] > 0 and max(left, right) > GAP_FACTOR * med[r]:
                flags.append("gap")
        out[r] = flags
    return out


@dataclass(frozen=True, eq=False)
class ScoreGroups:
    """J over every pooled point of several Reynolds-number groups, computed at once
    (:func:`score_groups`); each group is the one :func:`score_at_re` describes.

    res: (n_re,) the Reynolds numbers, in the order asked for.
    foils: the foils scored (display names, in selection order).
    options: how J was built.
    start: (n_re + 1,) group k's points are ``start[k]:start[k+1]`` of every point array; inside
        a group the points run foil by foil (selection order), each by alpha.
    foil: (n,) index into ``foils`` of each point.
    alpha_deg [deg], cl, cd, cl_cd, cpmin: (n,) the points (cpmin NaN for a foil without it).
    n_cl_cd, n_cl, n_cpmin, J: (n,) the normalized terms (n_cpmin NaN without Cp,min) and J.
    star: (n_re, n_foils) index of each foil's alpha* (its first maximum of J, i.e. the lowest
        alpha on a tie) in each group; -1 where the foil has no point in the group.
    flags: per group and foil, the flags of alpha* (see module docstring; empty when left out).
    warnings: per group, the warnings raised while scoring it, in order, each once.
    """

    res: np.ndarray
    foils: tuple[str, ...]
    options: ScoreOptions
    start: np.ndarray
    foil: np.ndarray
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cl_cd: np.ndarray
    cpmin: np.ndarray
    n_cl_cd: np.ndarray
    n_cl: np.ndarray
    n_cpmin: np.ndarray
    J: np.ndarray
    star: np.ndarray
    flags: tuple[tuple[tuple[str, ...], ...], ...]
    warnings: tuple[tuple[str, ...], ...]

    def j_star(self) -> np.ndarray:
        """(n_re, n_foils) J* of each foil in each group; -inf where the foil was left out."""
        return np.where(self.star >= 0, self.J[np.maximum(self.star, 0)], -np.inf)

    def ranking(self, k: int) -> list[int]:
        """Foil indices with a point in group ``k``, by J* descending (equal J* keep the
        selection order)."""
        row = self.star[k]
        present = [i for i in range(len(self.foils)) if row[i] >= 0]
        js = self.J[row[present]].tolist() if present else []
        return [i for _, i in sorted(zip(js, present), key=lambda t: -t[0])]

    def best_rows(self, k: int) -> list[tuple]:
        """Group ``k``'s :data:`BEST_COLUMNS` rows (plain floats), best first."""
        rows = []
        for i in self.ranking(k):
            p = int(self.star[k, i])
            rows.append((self.foils[i], float(self.alpha_deg[p]), float(self.cl[p]), float(self.cd[p]),
                         float(self.cl_cd[p]), float(self.cpmin[p]), float(self.J[p]),
                         list(self.flags[k][i])))
        return rows

    def best_table(self, k: int) -> Columns:
        """Group ``k``'s ``best`` table (see :class:`ScoreResult`)."""
        return Columns.from_rows(self.best_rows(k), BEST_COLUMNS)

    def points_table(self, k: int) -> Columns:
        """Group ``k``'s ``points`` table (see :class:`ScoreResult`)."""
        s = slice(int(self.start[k]), int(self.start[k + 1]))
        names = np.array(self.foils, dtype=object)
        return Columns({"foil": names[self.foil[s]], "alpha_deg": self.alpha_deg[s],
                        "cl": self.cl[s], "cd": self.cd[s], "cl_cd": self.cl_cd[s],
                        "cpmin": self.cpmin[s], "n_cl_cd": self.n_cl_cd[s], "n_cl": self.n_cl[s],
                        "n_cpmin": self.n_cpmin[s], "J": self.J[s]})

    def result(self, k: int) -> ScoreResult:
        """Group ``k`` as a :class:`ScoreResult`."""
        return ScoreResult(re=float(self.res[k]), options=self.options, groups=self, index=k,
                           warnings=list(self.warnings[k]))


def score_groups(ps, res: Iterable[float], foils: Sequence[str] | None = None,
                 options: ScoreOptions = ScoreOptions()) -> ScoreGroups:
    """Score the selected foils of ``ps`` at every Reynolds number of ``res`` at once (paper Eq.
    performance score, one group per Re as in :func:`score_at_re`).

    The points, normalizations, J and alpha* of all groups are computed on arrays; the tables
    are built only when a :class:`ScoreResult` is asked for them. Each group's warnings are
    emitted group after group, in the order of ``res``; when group k cannot be scored (no
    converged point; a foil without Cp,min and Cl/Cd + Cl weights summing to 0) the warnings of
    the groups before it are emitted and InputError is raised. ``res``: finite, > 0 (field
    ``res``); ``foils`` resolved with the foil-id rule (``None`` = every foil of the set).
    """
    options = options.validate()
    try:
        R = np.array([float(r) for r in res], dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"Reynolds numbers {res!r} are not numbers", field="res") from None
    if R.size == 0:
        raise InputError("no Reynolds number given", field="res")
    for r in R:
        if not (np.isfinite(r) and r > 0):
            raise InputError(f"Reynolds number {format_re(r)} must be positive", field="res")
    n_re = R.size
    # selection: its warnings (foils left out) belong to every group; one-time ones (grid
    # building) to the first, so the second call says what every later group would hear
    with collect_warnings() as first:
        names = _select_foils(ps, foils)
    later = first
    if n_re > 1:
        with collect_warnings() as later:
            _select_foils(ps, foils)
    w = np.asarray(options.weights, dtype=float)
    wr = _renorm(w) if w[0] + w[1] > 0 else None
    nf = len(names)
    fps = [_foil_points(ps, name, R, options) for name in names]
    counts = np.array([np.bincount(fp.k, minlength=n_re) for fp in fps]).reshape(nf, n_re)

    # the warnings of each group, in the order score_at_re raises them, and the first group
    # that cannot be scored
    group_notes: list[list[str]] = []
    failure: tuple[int, InputError] | None = None
    renorm = ",".join(f"{x:.4g}" for x in wr) if wr is not None else ""
    win = options.alpha_range_deg
    for k in range(n_re):
        notes = list(first if k == 0 else later)
        error = None
        for i, (name, fp) in enumerate(zip(names, fps)):
            notes.extend(fp.notes[k])
            if counts[i, k] == 0:
                notes.append(f"{name} at Re {format_re(R[k])}: no converged point"
                             + (" in the alpha window" if win else "") + "; left out")
            elif not fp.has_cp[k]:
                if wr is None:
                    error = InputError(f"{name} has no Cp,min and weights Cl/Cd + Cl = {w[0] + w[1]:g} "
                                       "cannot be renormalized", field="weights")
                    break
                notes.append(f"{name}: polar has no Cp,min; term dropped, weights renormalized to "
                             + renorm)
        if error is None and not counts[:, k].any():
            error = InputError(f"no converged polar point at Re {format_re(R[k])}"
                               + (f" for alpha {win[0]:g}..{win[1]:g} deg" if win else ""),
                               field="alpha_range_deg" if win else "re")
        if error is not None:
            failure = (k, error)
            break
        group_notes.append(notes)
    n_ok = len(group_notes)

    # pool: group (Re) by group, foil by foil, alpha by alpha
    fid = np.concatenate([np.full(fp.k.size, i) for i, fp in enumerate(fps)]) if nf else np.zeros(0, int)
    gk = np.concatenate([fp.k for fp in fps])
    order = np.argsort(gk, kind="stable")
    order = order[gk[order] < n_ok]
    gid, fid = gk[order], fid[order]
    cat = {c: np.concatenate([getattr(fp, c) for fp in fps])[order]
           for c in ("alpha_deg", "cl", "cd", "cpmin", "full_index")}
    alpha, cl, cd, cp = cat["alpha_deg"], cat["cl"], cat["cd"], cat["cpmin"]
    cl_cd = cl / cd
    res_ok = R[:n_ok]
    norm_notes: list[list[str]] = [[] for _ in range(n_ok)]
    with np.errstate(divide="ignore", invalid="ignore"):  # flat / wrong-signed groups are replaced
        n1 = _normalize_terms(cl_cd, gid, res_ok, options.norm, "Cl/Cd", norm_notes)
        n2 = _normalize_terms(cl, gid, res_ok, options.norm, "Cl", norm_notes)
        has = np.isfinite(cp)
        n3 = np.full(cp.shape, np.nan)
        if has.any():
            n3[has] = _normalize_cpmin_groups(cp[has], gid[has], res_ok, options.norm, options.cpmin,
                                              norm_notes)
    J = w[0] * n1 + w[1] * n2 + w[2] * np.nan_to_num(n3)
    if not has.all():  # foils without Cp,min: renormalized weights (checked above)
        J = np.where(has, J, wr[0] * n1 + wr[1] * n2)

    # alpha*: the first maximum of J in each (group, foil) run
    seg = gid * max(nf, 1) + fid
    star = np.full((n_re, nf), -1, dtype=np.intp)
    if seg.size:
        bounds = np.flatnonzero(np.r_[True, seg[1:] != seg[:-1]])
        top = np.maximum.reduceat(J, bounds)
        run = np.cumsum(np.r_[True, seg[1:] != seg[:-1]]) - 1
        at_top = np.flatnonzero(J == top[run])
        _, first_top = np.unique(run[at_top], return_index=True)
        p = at_top[first_top]
        star[gid[p], fid[p]] = p
    flags: list[list[tuple[str, ...]]] = [[() for _ in range(nf)] for _ in range(n_ok)]
    for i, fp in enumerate(fps):
        at = {k: int(cat["full_index"][star[k, i]]) for k in range(n_ok) if star[k, i] >= 0}
        for k, fl in _star_flags(fp, at, win).items():
            extra = (["re-clamped"] if fp.clamped[k] else []) + ([] if fp.has_cp[k] else ["no-cpmin"])
            flags[k][i] = tuple(fl + extra)
    warnings_by_group = tuple(tuple(dict.fromkeys(_clean(m) for m in notes + extra))
                              for notes, extra in zip(group_notes, norm_notes))
    for msgs in warnings_by_group:  # group after group, as score_at_re one Re at a time
        for m in msgs:
            warn(m)
    if failure is not None:
        raise failure[1]
    return ScoreGroups(res=R, foils=tuple(names), options=options,
                       start=np.searchsorted(gid, np.arange(n_re + 1), side="left"), foil=fid,
                       alpha_deg=alpha, cl=cl, cd=cd, cl_cd=cl_cd, cpmin=cp, n_cl_cd=n1, n_cl=n2,
                       n_cpmin=n3, J=J, star=star, flags=tuple(tuple(f) for f in flags),
                       warnings=warnings_by_group)


def score_at_re(ps, re: float, foils: list[str] | None = None,
                options: ScoreOptions = ScoreOptions()) -> ScoreResult:
    """Score every selected foil of ``ps`` at Reynolds number ``re`` (paper Eq. performance score).

    ``foils``: ids resolved with the foil-id rule (``None`` = every foil of the set).
    Raises InputError when no foil has a converged point in the window.
    """
    options = options.validate()
    re = float(re)
    if not (np.isfinite(re) and re > 0):
        raise InputError(f"Reynolds number {format_re(re)} must be positive", field="re")
    return score_groups(ps, [re], foils, options).result(0)


def _renorm(w: np.ndarray) -> np.ndarray:
    """Weights of a foil without Cp,min: Cp,min weight spread over the other two, same total."""
    s = w[0] + w[1]
    return np.array([w[0], w[1], 0.0]) * (w.sum() / s)


#: the most Reynolds numbers one scoring run takes
MAX_RE_VALUES = 1000
#: the Reynolds numbers a score or screen accepts (those of a polar, :mod:`airfoil_tool.polars.identity`)
RE_MIN, RE_MAX = 1e3, 1e8


def check_res(res: Iterable[float]) -> list[float]:
    """The Reynolds numbers of ``res`` as floats; InputError (field ``res``) when there is none
    or one is not a finite positive number."""
    try:
        out = [float(r) for r in res]
    except (TypeError, ValueError):
        raise InputError(f"Reynolds numbers {res!r} are not numbers", field="res") from None
    if not out:
        raise InputError("no Reynolds number given", field="res")
    if len(out) > MAX_RE_VALUES:
        raise InputError(f"{len(out)} Reynolds numbers, above the cap of {MAX_RE_VALUES} per run "
                         "(score a coarser grid)", field="res")
    for r in out:
        if not (np.isfinite(r) and r > 0):
            raise InputError(f"Reynolds number {format_re(r)} must be positive", field="res")
        if not RE_MIN <= r <= RE_MAX:
            raise InputError(f"Reynolds number {format_re(r)} is outside {RE_MIN:g}..{RE_MAX:g}", field="res")
    return out


def score(ps, res: Iterable[float], foils: list[str] | None = None,
          options: ScoreOptions = ScoreOptions()) -> list[ScoreResult]:
    """:func:`score_at_re` at each Reynolds number of ``res`` (in the given order).

    Every argument is checked before the first group is scored (:func:`check_res`,
    :meth:`ScoreOptions.validate`).
    """
    res = check_res(res)
    options = options.validate()
    groups = score_groups(ps, res, foils, options)
    return [groups.result(k) for k in range(len(res))]


@dataclass(frozen=True)
class ScoreStudy:
    """A scoring run: the optional screening table, then one :class:`ScoreResult` per Re.

    screening: the :func:`screen` table, Columns (``None`` when the run did not screen).
    results: the scored groups in the order of the Reynolds numbers asked for.
    foils: the foils that were scored (the screened ones; ``None`` = every foil of the set).
    options: how J was built (weights, normalization, Cp,min sense, alpha window).
    screen_k, min_cl: the screening step's "keep the best K" and minimum Cl (``None`` = unset).
    """

    screening: Columns | None
    results: tuple[ScoreResult, ...]
    foils: tuple[str, ...] | None = None
    options: ScoreOptions = ScoreOptions()
    screen_k: int | None = None
    min_cl: float | None = None

    def to_dict(self, warnings: Sequence[str] = ()) -> dict:
        """The study as one JSON-ready document, the same shape for one Re or many (the
        ``airfoil score --json`` document, ``docs/schemas/score.schema.json``).

        Keys: ``weights``, ``norm``, ``cpmin``, ``alpha_range_deg`` (``[MIN, MAX]`` deg or null),
        ``re`` (the Reynolds numbers scored, in order), ``foils`` (those scored, or null for all),
        ``screening`` (null, or ``{"keep", "min_cl", "rows": [...SCREEN_COLUMNS...]}``),
        ``by_re`` (one :meth:`ScoreResult.to_dict` per Re, in order) and ``warnings``: those
        given (e.g. raised while loading the polars) and every group's, each once.
        """
        o = self.options
        groups = [r.to_dict() for r in self.results]
        screening = None
        if self.screening is not None:
            screening = {"keep": self.screen_k, "min_cl": self.min_cl,
                         "rows": self.screening.records()}
        return {"weights": [float(w) for w in o.weights], "norm": o.norm, "cpmin": o.cpmin,
                "alpha_range_deg": None if o.alpha_range_deg is None else [float(x) for x in o.alpha_range_deg],
                "re": [g["re"] for g in groups],
                "foils": None if self.foils is None else list(self.foils),
                "screening": screening, "by_re": groups,
                "warnings": list(dict.fromkeys([*warnings, *(w for g in groups for w in g["warnings"])]))}


def score_study(ps, res: Iterable[float], foils: list[str] | None = None,
                options: ScoreOptions = ScoreOptions(), *, screen_k: int | None = None,
                min_cl: float | None = None) -> ScoreStudy:
    """Score ``foils`` of ``ps`` at every Re of ``res``, after an optional screening step.

    With ``screen_k`` the candidates are first screened (:func:`screen`) by max Cl/Cd over the
    span min(res)..max(res), inside ``options.alpha_range_deg`` and with Cl >= ``min_cl``; only
    the best ``screen_k`` are scored (paper: screening, then the J-score per Re). Arguments are
    checked before anything is computed.
    """
    res = check_res(res)
    options = options.validate()
    table = None
    if screen_k is not None:
        table = screen(ps, (min(res), max(res)), options.alpha_range_deg, min_cl=min_cl, k=screen_k,
                       foils=foils)
        foils = kept_foils(table)
    results = tuple(score(ps, res, foils, options))
    return ScoreStudy(table, results, None if foils is None else tuple(foils), options,
                      screen_k, min_cl)


RESULT_COLUMNS = ["re", "rank", *BEST_COLUMNS, "weights", "norm", "cpmin_sense"]


def results_table(results: Sequence[ScoreResult]) -> Columns:
    """One row per (Re, foil) at alpha* over several results, a Columns table of
    :data:`RESULT_COLUMNS` (``rank`` 1 = best J* at that Re, ``flags`` and ``weights`` joined
    with ``;``)."""
    rows = []
    for res in results:
        o = res.options
        weights = ";".join(f"{w:g}" for w in o.weights)
        for rank, (foil, a, cl, cd, e, cp, j, fl) in enumerate(res.best_rows(), start=1):
            rows.append((float(res.re), rank, foil, a, cl, cd, e, cp, j, ";".join(fl), weights, o.norm, o.cpmin))
    return Columns.from_rows(rows, RESULT_COLUMNS)


def sweep_table(results: Sequence[ScoreResult]) -> Columns:
    """Long table of J* and alpha* per (re, foil) over several results: re, foil, alpha_deg, J, rank."""
    return results_table(results)[["re", "foil", "alpha_deg", "J", "rank"]]


# ----------------------------------------------------------------------------------------------
# screening
# ----------------------------------------------------------------------------------------------

def screen(ps, re_range: tuple[float, float], alpha_range_deg: tuple[float, float] | None,
           min_cl: float | None = None, k: int | None = None, foils: list[str] | None = None,
           n_re: int = 5) -> Columns:
    """The paper's screening step (Sec. "Candidate Airfoils and Screening Procedure").

    Each foil is rated by its best Cl/Cd inside the operating envelope: at ``n_re`` Reynolds
    numbers spread evenly over ``re_range`` (one when lo == hi), the maximum Cl/Cd over the
    converged points with alpha in ``alpha_range_deg`` (all when None) and Cl >= ``min_cl``.
    ``cl_cd_mean`` is the mean of these maxima (an Re where no point qualifies counts 0), the
    ranking metric; ``cl_cd_min`` the worst of them; ``cl_cd_peak`` / ``alpha_peak_deg`` /
    ``re_peak`` the best point of the envelope; ``n_re_ok`` how many Re had a qualifying point.
    The best ``k`` (all when None) are marked ``kept``. A :class:`~airfoil_tool.columns.Columns`
    table of :data:`SCREEN_COLUMNS` (``rank``, ``n_re_ok``, ``n_re`` ints, ``kept`` bools), sorted
    by ``cl_cd_mean`` descending (stably: equal means keep the order of the foils).
    """
    lo, hi = (float(re_range[0]), float(re_range[1]))
    if not (np.isfinite(hi) and lo > 0 and hi >= lo):
        raise InputError(f"bad Reynolds window {format_span(lo, hi, re=True)} (need 0 < MIN <= MAX)",
                         field="re_range")
    if lo < RE_MIN or hi > RE_MAX:
        raise InputError(f"Reynolds window {format_span(lo, hi, re=True)} is outside {RE_MIN:g}..{RE_MAX:g}",
                         field="re_range")
    if alpha_range_deg is not None:
        a0, a1 = (float(x) for x in alpha_range_deg)
        if not (np.isfinite(a0) and np.isfinite(a1) and a1 >= a0):
            raise InputError(f"bad alpha window {a0:g}..{a1:g} deg (need MIN <= MAX)",
                             field="alpha_range_deg")
    if min_cl is not None and not np.isfinite(min_cl):
        raise InputError(f"minimum Cl {min_cl} is not a finite number", field="min_cl")
    if k is not None and k < 1:
        raise InputError(f"must keep at least 1 foil, got {k}", field="k")
    if int(n_re) < 1:
        raise InputError(f"needs at least 1 Reynolds number sample, got {n_re}", field="n_re")
    grid = np.array([lo]) if hi == lo else np.linspace(lo, hi, max(2, int(n_re)))
    names = _select_foils(ps, foils)
    rows = []
    for name in names:
        best_per_re, peak = [], (-np.inf, np.nan, np.nan)
        for re in grid:
            d = polar_arrays(ps, name, float(re))
            a, cl, cd = d["alpha_deg"], d["cl"], d["cd"]
            m = np.isfinite(a) & np.isfinite(cl) & np.isfinite(cd) & (cd > 0)
            if alpha_range_deg is not None:
                m &= (a >= alpha_range_deg[0] - 1e-9) & (a <= alpha_range_deg[1] + 1e-9)
            if min_cl is not None:
                m &= cl >= min_cl
            if not m.any():
                best_per_re.append(np.nan)
                continue
            e = cl[m] / cd[m]
            i = int(np.argmax(e))
            best_per_re.append(float(e[i]))
            if e[i] > peak[0]:
                peak = (float(e[i]), float(a[m][i]), float(re))
        b = np.array(best_per_re)
        ok = np.isfinite(b)
        rows.append((name, float(np.where(ok, b, 0.0).mean()), float(np.nanmin(b)) if ok.all() else 0.0,
                     peak[0] if ok.any() else np.nan, peak[1], peak[2], int(ok.sum()), int(grid.size)))
        if not ok.all():
            warn(f"screen: {name} has no point in the envelope at {int((~ok).sum())} of {grid.size} Re "
                 f"({', '.join(format_re(x) for x in grid[~ok])})")
    t = Columns.from_rows(rows, SCREEN_COLUMNS[1:-1]).sort_by("cl_cd_mean", descending=True)
    t = t.with_column("rank", np.arange(1, len(t) + 1), at=0)
    return t.with_column("kept", t["rank"] <= (k if k is not None else len(t)))


def kept_foils(table: Columns) -> list[str]:
    """The foils a :func:`screen` table keeps (its ``kept`` rows), in rank order."""
    return [str(f) for f, kept in zip(table["foil"].tolist(), table["kept"].tolist()) if kept]
