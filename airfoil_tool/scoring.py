"""Per-Reynolds operating-point scoring: the paper's composite score J, alpha*, and screening.

Paper, Sec. "Reynolds number-Specific Operating-Point Optimization" (Eq. "performance score")::

    J = 0.50 n(Cl/Cd) + 0.30 n(Cl) + 0.20 n(Cp,min)

For one Reynolds number every selected foil's polar is brought to that Re
(:meth:`PolarSet.at_re`: the file at that Re or a point-by-point interpolation between the two
bracketing polars, clamped with a warning outside the covered range). Every converged
(foil, alpha) point of all the selected foils is pooled into one *group*; each metric is
normalized over the group, J is computed on every point, and the angle of attack that
maximizes J is each foil's operating point alpha* at that Re. Foils are ranked by J* = J(alpha*).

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
from typing import Iterable, Sequence

import numpy as np
import pandas as pd

from airfoil_tool.errors import InputError, collect_warnings, warn
from airfoil_tool.ids import resolve_foil
from airfoil_tool.numfmt import format_re, format_span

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


@dataclass
class ScoreResult:
    """Scores of one Reynolds-number group.

    points: every pooled point; columns :data:`POINT_COLUMNS` (``n_*`` are the normalized terms,
        ``n_cpmin`` NaN for foils without Cp,min).
    best: one row per foil at alpha*, sorted by J descending; columns :data:`BEST_COLUMNS`
        (``flags`` is a list of strings, see module docstring).
    warnings: the warnings raised while scoring this group (also re-emitted through ``warn``).
    """

    re: float
    options: ScoreOptions
    points: pd.DataFrame
    best: pd.DataFrame
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        """This group as a JSON-ready dict: re, weights, norm, cpmin, results (one per foil at
        alpha*, best first) and warnings."""
        rows = []
        for r in self.best.itertuples(index=False):
            rows.append({"foil": r.foil, "alpha_deg": float(r.alpha_deg), "cl": float(r.cl),
                         "cd": float(r.cd), "cl_cd": float(r.cl_cd), "cpmin": float(r.cpmin),
                         "J": float(r.J), "flags": list(r.flags)})
        re = float(self.re)
        return {"re": int(re) if re.is_integer() else re,
                "weights": [float(w) for w in self.options.weights],
                "norm": self.options.norm, "cpmin": self.options.cpmin,
                "results": rows, "warnings": list(self.warnings)}

    @property
    def winner(self) -> str | None:
        return None if self.best.empty else str(self.best["foil"].iloc[0])


# ----------------------------------------------------------------------------------------------
# normalization
# ----------------------------------------------------------------------------------------------

def _minmax(x: np.ndarray) -> np.ndarray:
    lo, hi = np.nanmin(x), np.nanmax(x)
    if not hi > lo:
        return np.ones_like(x)
    return (x - lo) / (hi - lo)


def normalize_term(x: np.ndarray, norm: str, what: str, re: float) -> np.ndarray:
    """Normalize a 'bigger is better' metric over the group (Cl/Cd or Cl)."""
    x = np.asarray(x, dtype=float)
    if norm == "minmax":
        return _minmax(x)
    ref = np.nanmax(x)
    if not ref > 0:
        warn(f"Re {format_re(re)}: max {what} of the group is {ref:.4g} <= 0; {what} normalized min-max instead")
        return _minmax(x)
    return x / ref


def normalize_cpmin(cp: np.ndarray, norm: str, sense: str, re: float) -> np.ndarray:
    """Normalize Cp,min over the group in the given sense (see module docstring)."""
    cp = np.asarray(cp, dtype=float)
    if norm == "max":
        if sense == "reward":
            ref = np.nanmin(cp)
            if ref < 0:
                return cp / ref
        else:
            ref = np.nanmax(cp)
            if ref < 0:
                return ref / cp
        warn(f"Re {format_re(re)}: Cp,min reference {ref:.4g} is not negative; Cp,min ({sense}) "
             "normalized min-max instead")
    if not np.nanmax(cp) > np.nanmin(cp):
        return np.ones_like(cp)  # constant over the group: every point is the best
    n = _minmax(-cp)  # suction magnitude: most negative Cp,min -> 1
    return n if sense == "reward" else 1.0 - n


# ----------------------------------------------------------------------------------------------
# scoring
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
            name = resolve_foil(f, ps.foils, field="foils")
            if not ps.polars_for(name):
                raise InputError(f"foil '{name}' has no fixed-Re (type 1/2) polar with data",
                                 field="foils")
            if name not in names:
                names.append(name)
    if not names:
        raise InputError("no foil with a fixed-Re polar to score", field="ps")
    return names


def polar_arrays(ps, foil: str, re: float) -> dict[str, np.ndarray]:
    """Converged points of ``foil`` at ``re`` as arrays alpha_deg, cl, cd, cpmin (sorted by alpha).

    The same points as ``ps.at_re(foil, re).data`` (the exact polar at a file's Re, or the union
    of both bracketing polars' alpha values inside their common range, valid in both, linear in
    Re; clamped outside the Re range), computed through the model's fast ``lookup`` interpolant
    instead of building a Polar (about 10x faster; scoring calls this foils x Re times).
    """
    pols = ps.polars_for(foil)
    if not pols:
        raise InputError(f"foil '{foil}' has no fixed-Re polar with data")
    R = np.array([p.re for p in pols])
    rc = float(np.clip(re, R[0], R[-1]))
    on = np.flatnonzero(np.isclose(R, rc, rtol=1e-12, atol=0.0))
    if on.size:
        grid = pols[int(on[0])].data["alpha_deg"].to_numpy(dtype=float)
    else:
        j = int(np.searchsorted(R, rc) - 1)
        a0 = pols[j].data["alpha_deg"].to_numpy(dtype=float)
        a1 = pols[j + 1].data["alpha_deg"].to_numpy(dtype=float)
        lo, hi = max(a0[0], a1[0]), min(a0[-1], a1[-1])
        grid = np.unique(np.round(np.concatenate([a0, a1]), 9))
        grid = grid[(grid >= lo) & (grid <= hi)]
    cl, cd, cp = ps.lookup(foil, ("cl", "cd", "cpmin"))(re, grid)
    ok = np.isfinite(cl)  # the support indicator, as in PolarSet.at_re
    return {"alpha_deg": grid[ok], "cl": cl[ok], "cd": cd[ok], "cpmin": cp[ok]}


def _foil_points(ps, foil: str, re: float, options: ScoreOptions):
    """Converged points of ``foil`` at ``re`` (clamped/interpolated), inside the alpha window.

    Returns (dict of arrays alpha_deg, cl, cd, cpmin, cl_cd; full converged alpha array;
    has Cp,min; flags).
    """
    flags: list[str] = []
    lo, hi = ps.re_range(foil)
    if re < lo * (1 - 1e-9) or re > hi * (1 + 1e-9):
        flags.append("re-clamped")
        # the polar model warns once per foil and side per set; we say it for every Re, once
        with collect_warnings() as inner:
            d = polar_arrays(ps, foil, re)
        for m in inner:
            if "polar range" not in m:
                warn(m)
        to = lo if re < lo else hi
        warn(f"{foil}: Re {format_re(re)} is outside its polar range {format_span(lo, hi, re=True)}; "
             f"clamped to the Re {format_re(to)} polar")
    else:
        d = polar_arrays(ps, foil, re)
    alpha, cl, cd, cp = d["alpha_deg"], d["cl"], d["cd"], d["cpmin"]
    ok = np.isfinite(alpha) & np.isfinite(cl) & np.isfinite(cd) & (cd > 0)
    if not ok.all():
        alpha, cl, cd, cp = alpha[ok], cl[ok], cd[ok], cp[ok]
    full_alpha = alpha.copy()
    has_cp = bool(np.isfinite(cp).any())
    if options.alpha_range_deg is not None:
        a0, a1 = options.alpha_range_deg
        w = (alpha >= a0 - 1e-9) & (alpha <= a1 + 1e-9)
        alpha, cl, cd, cp = alpha[w], cl[w], cd[w], cp[w]
    if has_cp:
        miss = ~np.isfinite(cp)
        if miss.any():
            warn(f"{foil} at Re {format_re(re)}: {int(miss.sum())} point(s) without Cp,min left out")
            alpha, cl, cd, cp = alpha[~miss], cl[~miss], cd[~miss], cp[~miss]
    else:
        flags.append("no-cpmin")
        cp = np.full(alpha.shape, np.nan)
    pts = {"alpha_deg": alpha, "cl": cl, "cd": cd, "cl_cd": cl / cd, "cpmin": cp}
    return pts, full_alpha, has_cp, flags


def _alpha_flags(a_star: float, full_alpha: np.ndarray, window) -> list[str]:
    """Flags of alpha* against the foil's converged alpha set (see module docstring)."""
    flags = []
    tol = 1e-9
    if full_alpha.size == 0:
        return flags
    if abs(a_star - full_alpha[0]) < tol or abs(a_star - full_alpha[-1]) < tol:
        flags.append("alpha-edge")
    elif window is not None:
        inside = full_alpha[(full_alpha >= window[0] - tol) & (full_alpha <= window[1] + tol)]
        if inside.size and (abs(a_star - inside[0]) < tol or abs(a_star - inside[-1]) < tol):
            flags.append("window-edge")
    if full_alpha.size >= 3:
        steps = np.diff(full_alpha)
        med = float(np.median(steps))
        i = int(np.argmin(np.abs(full_alpha - a_star)))
        left = steps[i - 1] if i > 0 else 0.0
        right = steps[i] if i < steps.size else 0.0
        if med > 0 and max(left, right) > GAP_FACTOR * med:
            flags.append("gap")
    return flags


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
    names = _select_foils(ps, foils)
    w = np.asarray(options.weights, dtype=float)
    with collect_warnings() as caught:
        parts, info = [], []
        for name in names:
            d, full_alpha, has_cp, flags = _foil_points(ps, name, re, options)
            if d["alpha_deg"].size == 0:
                warn(f"{name} at Re {format_re(re)}: no converged point"
                     + (" in the alpha window" if options.alpha_range_deg else "") + "; left out")
                continue
            if not has_cp:
                if w[0] + w[1] <= 0:
                    raise InputError(f"{name} has no Cp,min and weights Cl/Cd + Cl = {w[0] + w[1]:g} "
                                     "cannot be renormalized", field="weights")
                warn(f"{name}: polar has no Cp,min; term dropped, weights renormalized to "
                     + ",".join(f"{x:.4g}" for x in _renorm(w)))
            parts.append(d)
            info.append((name, full_alpha, flags))
        if not parts:
            win = options.alpha_range_deg
            raise InputError(f"no converged polar point at Re {format_re(re)}"
                             + (f" for alpha {win[0]:g}..{win[1]:g} deg" if win else ""),
                             field="alpha_range_deg" if win else "re")
        col = {c: np.concatenate([d[c] for d in parts]) for c in ("alpha_deg", "cl", "cd", "cl_cd", "cpmin")}
        sizes = [d["alpha_deg"].size for d in parts]
        bounds = np.concatenate([[0], np.cumsum(sizes)])
        n1 = normalize_term(col["cl_cd"], options.norm, "Cl/Cd", re)
        n2 = normalize_term(col["cl"], options.norm, "Cl", re)
        cp = col["cpmin"]
        has = np.isfinite(cp)
        n3 = np.full(cp.shape, np.nan)
        if has.any():
            n3[has] = normalize_cpmin(cp[has], options.norm, options.cpmin, re)
        J = w[0] * n1 + w[1] * n2 + w[2] * np.nan_to_num(n3)
        if not has.all():  # foils without Cp,min: renormalized weights (validated above)
            wr = _renorm(w)
            J = np.where(has, J, wr[0] * n1 + wr[1] * n2)
        foil_col = np.repeat(np.array([i[0] for i in info], dtype=object), sizes)
        pts = pd.DataFrame({"foil": foil_col, **col, "n_cl_cd": n1, "n_cl": n2, "n_cpmin": n3, "J": J})
        pts = pts[POINT_COLUMNS]

        rows = []
        for (name, full_alpha, flags), i0, i1 in zip(info, bounds[:-1], bounds[1:]):
            k = int(i0 + np.nanargmax(J[i0:i1]))  # first maximum (lowest alpha) on ties
            a_star = float(col["alpha_deg"][k])
            rows.append((name, a_star, float(col["cl"][k]), float(col["cd"][k]), float(col["cl_cd"][k]),
                         float(cp[k]), float(J[k]),
                         _alpha_flags(a_star, full_alpha, options.alpha_range_deg) + flags))
        rows.sort(key=lambda r: -r[6])  # stable: equal J keep the foil order
        best = pd.DataFrame(rows, columns=BEST_COLUMNS)
    for msg in caught:  # hand them on to the caller's channel too
        warn(msg)
    return ScoreResult(re=re, options=options, points=pts.reset_index(drop=True), best=best,
                       warnings=list(caught))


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
    return [score_at_re(ps, r, foils, options) for r in res]


@dataclass(frozen=True)
class ScoreStudy:
    """A scoring run: the optional screening table, then one :class:`ScoreResult` per Re.

    screening: the :func:`screen` table (``None`` when the run did not screen).
    results: the scored groups in the order of the Reynolds numbers asked for.
    foils: the foils that were scored (the screened ones; ``None`` = every foil of the set).
    options: how J was built (weights, normalization, Cp,min sense, alpha window).
    screen_k, min_cl: the screening step's "keep the best K" and minimum Cl (``None`` = unset).
    """

    screening: pd.DataFrame | None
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
                         "rows": self.screening.to_dict(orient="records")}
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
        foils = [str(f) for f in table.loc[table["kept"], "foil"]]
    results = tuple(score(ps, res, foils, options))
    return ScoreStudy(table, results, None if foils is None else tuple(foils), options,
                      screen_k, min_cl)


RESULT_COLUMNS = ["re", "rank", *BEST_COLUMNS, "weights", "norm", "cpmin_sense"]


def results_table(results: Sequence[ScoreResult]) -> pd.DataFrame:
    """One row per (Re, foil) at alpha* over several results: columns :data:`RESULT_COLUMNS`
    (``rank`` 1 = best J* at that Re, ``flags`` and ``weights`` joined with ``;``)."""
    frames = []
    for res in results:
        b = res.best.copy()
        b.insert(0, "rank", range(1, len(b) + 1))
        b.insert(0, "re", res.re)
        b["flags"] = [";".join(f) for f in b["flags"]]
        b["weights"] = ";".join(f"{w:g}" for w in res.options.weights)
        b["norm"] = res.options.norm
        b["cpmin_sense"] = res.options.cpmin
        frames.append(b)
    if not frames:
        return pd.DataFrame(columns=RESULT_COLUMNS)
    return pd.concat(frames, ignore_index=True)[RESULT_COLUMNS]


def sweep_table(results: Sequence[ScoreResult]) -> pd.DataFrame:
    """Long table of J* and alpha* per (re, foil) over several results: re, foil, alpha_deg, J, rank."""
    return results_table(results)[["re", "foil", "alpha_deg", "J", "rank"]]


# ----------------------------------------------------------------------------------------------
# screening
# ----------------------------------------------------------------------------------------------

def screen(ps, re_range: tuple[float, float], alpha_range_deg: tuple[float, float] | None,
           min_cl: float | None = None, k: int | None = None, foils: list[str] | None = None,
           n_re: int = 5) -> pd.DataFrame:
    """The paper's screening step (Sec. "Candidate Airfoils and Screening Procedure").

    Each foil is rated by its best Cl/Cd inside the operating envelope: at ``n_re`` Reynolds
    numbers spread evenly over ``re_range`` (one when lo == hi), the maximum Cl/Cd over the
    converged points with alpha in ``alpha_range_deg`` (all when None) and Cl >= ``min_cl``.
    ``cl_cd_mean`` is the mean of these maxima (an Re where no point qualifies counts 0), the
    ranking metric; ``cl_cd_min`` the worst of them; ``cl_cd_peak`` / ``alpha_peak_deg`` /
    ``re_peak`` the best point of the envelope; ``n_re_ok`` how many Re had a qualifying point.
    The best ``k`` (all when None) are marked ``kept``. Columns :data:`SCREEN_COLUMNS`, sorted
    by ``cl_cd_mean`` descending.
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
        rows.append({"foil": name, "cl_cd_mean": float(np.where(ok, b, 0.0).mean()),
                     "cl_cd_min": float(np.nanmin(b)) if ok.all() else 0.0,
                     "cl_cd_peak": peak[0] if ok.any() else np.nan, "alpha_peak_deg": peak[1],
                     "re_peak": peak[2], "n_re_ok": int(ok.sum()), "n_re": int(grid.size)})
        if not ok.all():
            warn(f"screen: {name} has no point in the envelope at {int((~ok).sum())} of {grid.size} Re "
                 f"({', '.join(format_re(x) for x in grid[~ok])})")
    df = pd.DataFrame(rows)
    df = df.sort_values("cl_cd_mean", ascending=False, kind="stable").reset_index(drop=True)
    df.insert(0, "rank", np.arange(1, len(df) + 1))
    df["kept"] = df["rank"] <= (k if k is not None else len(df))
    return df[SCREEN_COLUMNS]
