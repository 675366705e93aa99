"""Screening a whole folder of airfoil coordinate files in two stages.

1. **Read** every ``*.dat`` of the folder (:func:`read_database`). A file that cannot be read
   (not coordinates, too few points, self-intersecting, a foil id that is not a plain name or
   repeats another's) is listed with the reason, and the screen goes on.
2. **Pre-screen** each foil with a cheap analysis: XFOIL on a coarse alpha grid (every
   ``coarse_step_deg`` over the alpha window) at the two ends of the Reynolds window
   (``prescreen="xfoil-coarse"``), or NeuralFoil (``"neuralfoil"``). The polars go through the
   polar farm (:func:`airfoil_tool.polars.farm.farm_polars`: any executor, every polar kept in
   the polar store as it arrives, a rerun computes only what is missing).
3. **Rank** by a merit averaged over the envelope's Reynolds numbers (``rank_by``): ``clcd``, the
   paper's screening metric (:func:`airfoil_tool.scoring.screen`, Sec. "Candidate Airfoils and
   Screening Procedure"), the best Cl/Cd with alpha inside ``alpha_range_deg``; ``j``, the paper's
   J-score at alpha* (:func:`airfoil_tool.scoring.score`, normalized over the screened foils);
   ``lq``, the rotor-level merit: the best lift-to-torque ratio ``r dL/dQ`` of a hovering blade
   element of local solidity ``solidity`` (:func:`airfoil_tool.bem.lift_to_torque_merit`), the
   quantity the vehicle's trim rewards.
4. **Confirm** the best ``top_k`` with XFOIL at full resolution (``full_alphas_deg`` at
   ``n_re_confirm`` Reynolds numbers spread over the window) and rank them again by the same
   merit.

:func:`write_screen` writes the ranked table (CSV), the unreadable files (CSV), the confirmed
polars (XFLR5) and a figure into a folder the caller names.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from airfoil_tool.errors import AirfoilError, InputError

#: the pre-screen analyses
PRESCREENS = ("xfoil-coarse", "neuralfoil")
#: the full-resolution alpha grid of the confirmation [deg] (the ``airfoil polar`` default)
FULL_ALPHAS_DEG = tuple(float(a) for a in np.arange(-4.0, 20.0 + 1e-9, 0.5))
#: columns of :attr:`DatabaseScreen.table`
TABLE_COLUMNS = ("rank", "foil", "file", "confirmed", "merit", "cl_cd_mean", "cl_cd_min", "alpha_peak_deg",
                 "re_peak", "prescreen_rank", "prescreen_merit")
#: the merits a screen ranks by (see the module docstring)
RANKINGS = ("clcd", "j", "lq")
#: the axis label of each merit
MERIT_LABELS = {"clcd": "mean best Cl/Cd over the envelope [-]",
                "j": "mean J* over the envelope [-]",
                "lq": "mean best r dL/dQ of a hovering element over the envelope [-]"}
#: the local solidity B c / (2 pi r) of the ``lq`` merit by default: the paper's four wings at their
#: largest chord, 0.285 m at r = 0.50 m (paper Sec. IV-D table)
PAPER_SOLIDITY = 4 * 0.285 / (2 * np.pi * 0.50)


@dataclass(frozen=True)
class DatabaseScreen:
    """The result of :func:`screen_database`.

    ``table``: one row per analysed foil (columns :data:`TABLE_COLUMNS`): the confirmed foils
    first, ranked by their full-resolution ``merit`` (of ``rank_by``), then the rest in
    pre-screen order (their ``merit`` and ``cl_cd_*`` are the pre-screen's); ``unreadable``: (file name,
    reason) per file that could not be read; ``failed``: (foil, reason) per foil whose analysis
    gave no polar; ``confirmed``: the full-resolution polars (a PolarSet); ``prescreen``,
    ``re_range`` [-] and ``alpha_range_deg`` [deg] as requested.
    """

    table: object
    unreadable: tuple[tuple[str, str], ...]
    failed: tuple[tuple[str, str], ...]
    confirmed: object
    prescreen: str
    re_range: tuple[float, float]
    alpha_range_deg: tuple[float, float]
    rank_by: str = "clcd"


def read_database(folder: str | os.PathLike) -> tuple[dict[str, object], list[tuple[str, str]]]:
    """The foils of every ``*.dat`` in ``folder`` (sorted by name, keyed by file stem) and the
    files that could not be read, each with the one-line reason (``line N: ...`` when the reader
    located the fault in the file)."""
    from airfoil_tool.geometry import read_airfoil
    from airfoil_tool.ids import foil_key
    from airfoil_tool.polars.store import _check_folder_name

    root = Path(folder)
    if not root.is_dir():
        raise InputError("is not a folder of .dat files", path=root)
    foils: dict[str, object] = {}
    keys: dict[str, str] = {}
    bad: list[tuple[str, str]] = []
    for f in sorted(p for p in root.iterdir() if p.suffix.lower() == ".dat"):
        fid = f.stem
        try:
            _check_folder_name(fid)
            if foil_key(fid) in keys:
                raise InputError(f"same foil id as {keys[foil_key(fid)]}")
            foil = read_airfoil(f).with_name(fid)
        except AirfoilError as e:
            where = f"line {e.line}: " if e.line is not None else ""
            bad.append((f.name, where + e.message))
            continue
        foils[fid] = foil
        keys[foil_key(fid)] = f.name
    return foils, bad


def _grid(re_range: tuple[float, float], n: int) -> list[float]:
    lo, hi = re_range
    return [float(lo)] if hi == lo else [float(r) for r in np.linspace(lo, hi, max(2, int(n)))]


def rank_polars(ps, re_range, alpha_range_deg, min_cl=None, n_re: int = 5, rank_by: str = "clcd",
                solidity: float = PAPER_SOLIDITY, *, k: int | None = None, foils=None):
    """The foils of the PolarSet ``ps`` ranked by ``rank_by`` (:data:`RANKINGS`): the table of
    :func:`airfoil_tool.scoring.screen` (Cl/Cd statistics over the envelope) with a ``merit``
    column, the mean over ``n_re`` Reynolds numbers of the window of the best merit with alpha in
    ``alpha_range_deg`` and Cl >= ``min_cl`` (an Re without a qualifying point counts 0), sorted by
    it (best first; ties keep the Cl/Cd order) and ranked again; the best ``k`` (all when None) are
    ``kept``. ``foils``: the ids to rank (default every foil of ``ps``). Returns a
    :class:`~airfoil_tool.columns.Columns` table."""
    from airfoil_tool.scoring import ScoreOptions, polar_arrays, score, screen

    if rank_by not in RANKINGS:
        raise InputError(f"unknown ranking '{rank_by}'; choose {', '.join(RANKINGS)}", field="rank_by")
    if rank_by == "lq" and not (np.isfinite(solidity) and 0 < solidity < 2):
        raise InputError(f"local solidity {solidity!r} must be in (0, 2)", field="solidity")
    t = screen(ps, re_range, alpha_range_deg, min_cl=min_cl, n_re=n_re, k=k, foils=foils)
    lo, hi = (float(v) for v in re_range)
    grid = [lo] if hi == lo else [float(r) for r in np.linspace(lo, hi, max(2, int(n_re)))]
    names = [str(f) for f in t["foil"].tolist()]
    if rank_by == "clcd":
        merit = np.asarray(t["cl_cd_mean"], dtype=float)
    elif rank_by == "j":
        opts = ScoreOptions(alpha_range_deg=tuple(alpha_range_deg) if alpha_range_deg else None)
        total = dict.fromkeys(names, 0.0)
        for r in score(ps, grid, foils=names, options=opts):
            for f, j in zip(r.best["foil"].tolist(), r.best["J"].tolist()):
                total[f] += float(j)
        merit = np.array([total[f] / len(grid) for f in names])
    else:
        from airfoil_tool.bem import lift_to_torque_merit

        merit = np.zeros(len(names))
        for i, f in enumerate(names):
            for re in grid:
                d = polar_arrays(ps, f, re)
                a, cl, cd = d["alpha_deg"], d["cl"], d["cd"]
                m = np.isfinite(a) & np.isfinite(cl) & np.isfinite(cd) & (cd > 0) & (cl > 0)
                if alpha_range_deg is not None:
                    m &= (a >= alpha_range_deg[0] - 1e-9) & (a <= alpha_range_deg[1] + 1e-9)
                if min_cl is not None:
                    m &= cl >= min_cl
                if m.any():
                    merit[i] += float(np.max(lift_to_torque_merit(cl[m], cd[m], solidity))) / len(grid)
    t = t.with_column("merit", merit).sort_by("merit", descending=True)
    t = t.with_column("rank", np.arange(1, len(t) + 1))
    return t.with_column("kept", t["rank"] <= (k if k is not None else len(t)))


def _rank(polars, re_range, alpha_range_deg, min_cl, n_re, rank_by, solidity):
    from airfoil_tool.polars.model import PolarSet

    return rank_polars(PolarSet(polars), re_range, alpha_range_deg, min_cl, n_re, rank_by, solidity)


def screen_database(folder: str | os.PathLike, re_range: tuple[float, float],
                    alpha_range_deg: tuple[float, float], *, executor=None,
                    prescreen: str = "xfoil-coarse", top_k: int = 5, min_cl: float | None = None,
                    coarse_step_deg: float = 2.0, n_re_prescreen: int = 2,
                    full_alphas_deg: Sequence[float] = FULL_ALPHAS_DEG, n_re_confirm: int = 5,
                    ncrit: float = 9.0, store=None, compute: Callable | None = None,
                    confirm_compute: Callable | None = None, version: str | None = None,
                    on_done: Callable | None = None, rank_by: str = "clcd",
                    solidity: float = PAPER_SOLIDITY) -> DatabaseScreen:
    """Screen every foil of ``folder`` over the envelope (see the module docstring).

    ``re_range``: (min, max) chord Reynolds number [-]; ``alpha_range_deg``: (min, max) [deg];
    ``executor``: any :class:`~airfoil_tool.executor.Executor` (default: the local pool);
    ``store``: the polar store (default the user's); ``compute`` / ``confirm_compute``: the
    analyses of the two stages (``compute(foil, re, settings) -> Polar``, default the backend's
    and XFOIL's) with ``version`` their backend version; ``on_done(result)`` per computed polar;
    ``rank_by`` the merit (:data:`RANKINGS`) and ``solidity`` the local solidity of the ``lq`` merit.
    """
    from airfoil_tool.polars.farm import farm_polars
    from airfoil_tool.polars.identity import PolarSettings

    lo, hi = (float(v) for v in re_range)
    if not (np.isfinite(hi) and lo > 0 and hi >= lo):
        raise InputError(f"bad Reynolds window {lo:g}..{hi:g} (need 0 < MIN <= MAX)",
                         field="re_range")
    a0, a1 = (float(v) for v in alpha_range_deg)
    if not (np.isfinite(a0) and np.isfinite(a1) and a1 >= a0):
        raise InputError(f"bad alpha window {a0:g}..{a1:g} deg (need MIN <= MAX)",
                         field="alpha_range_deg")
    if prescreen not in PRESCREENS:
        raise InputError(f"unknown pre-screen '{prescreen}'; choose {' or '.join(PRESCREENS)}",
                         field="prescreen")
    if isinstance(top_k, bool) or int(top_k) != top_k or top_k < 1:
        raise InputError(f"must confirm at least 1 foil, not {top_k!r}", field="top_k")
    if not (np.isfinite(coarse_step_deg) and coarse_step_deg > 0):
        raise InputError("must be positive", field="coarse_step_deg")
    if rank_by not in RANKINGS:
        raise InputError(f"unknown ranking '{rank_by}'; choose {', '.join(RANKINGS)}", field="rank_by")
    if rank_by == "lq" and not (np.isfinite(solidity) and 0 < solidity < 2):
        raise InputError(f"local solidity {solidity!r} must be in (0, 2)", field="solidity")

    foils, unreadable = read_database(folder)
    coarse = tuple(float(a) for a in np.arange(a0, a1 + 1e-9, coarse_step_deg)) or (a0,)
    backend = "neuralfoil" if prescreen == "neuralfoil" else "xfoil"
    s1 = PolarSettings(alphas_deg=coarse, ncrit=ncrit, backend=backend)
    res1 = _grid((lo, hi), n_re_prescreen)
    stage1 = farm_polars(foils, res1, s1, executor=executor, store=store, compute=compute,
                         version=version, on_done=on_done)
    failed: dict[str, str] = {}
    polars = []
    for r in stage1:
        if r.polar is None:
            failed.setdefault(r.foil, r.error or "no polar")
        else:
            polars.append(r.polar)
    ok_foils = {f for f in foils if f not in failed}
    polars = [p for p in polars if p.foil in ok_foils]
    failed_rows = tuple(sorted(failed.items()))
    import pandas as pd

    if not polars:
        return DatabaseScreen(pd.DataFrame(columns=list(TABLE_COLUMNS)), tuple(unreadable),
                              failed_rows, _empty_set(), prescreen, (lo, hi), (a0, a1), rank_by)
    pre = _rank(polars, (lo, hi), (a0, a1), min_cl, len(res1), rank_by, solidity).to_frame()
    pre = pre.rename(columns={"rank": "prescreen_rank", "merit": "prescreen_merit"})
    best = list(pre["foil"][: int(top_k)])

    s2 = PolarSettings(alphas_deg=tuple(full_alphas_deg), ncrit=ncrit, backend="xfoil")
    res2 = _grid((lo, hi), n_re_confirm)
    names = {k.lower(): k for k in foils}
    chosen = {names.get(str(f).lower(), f): foils[names.get(str(f).lower(), f)] for f in best}
    stage2 = farm_polars(chosen, res2, s2, executor=executor, store=store,
                         compute=confirm_compute, version=version, on_done=on_done)
    conf_polars = [r.polar for r in stage2 if r.polar is not None]
    from airfoil_tool.polars.model import PolarSet

    confirmed_set = PolarSet(conf_polars) if conf_polars else _empty_set()
    rows = []
    if conf_polars:
        conf = _rank(conf_polars, (lo, hi), (a0, a1), min_cl, len(res2), rank_by, solidity).to_frame()
        for r in conf.itertuples(index=False):
            rows.append({"foil": r.foil, "confirmed": True, "merit": r.merit, "cl_cd_mean": r.cl_cd_mean,
                         "cl_cd_min": r.cl_cd_min, "alpha_peak_deg": r.alpha_peak_deg,
                         "re_peak": r.re_peak})
    done = {str(r["foil"]).lower() for r in rows}
    for r in pre.itertuples(index=False):
        if str(r.foil).lower() not in done:
            rows.append({"foil": r.foil, "confirmed": False, "merit": r.prescreen_merit,
                         "cl_cd_mean": r.cl_cd_mean,
                         "cl_cd_min": r.cl_cd_min, "alpha_peak_deg": r.alpha_peak_deg,
                         "re_peak": r.re_peak})
    table = pd.DataFrame(rows)
    pre_by = {str(f).lower(): (int(k), float(m)) for f, k, m in
              zip(pre["foil"], pre["prescreen_rank"], pre["prescreen_merit"])}
    table["foil"] = [names.get(str(f).lower(), f) for f in table["foil"]]
    table.insert(0, "rank", np.arange(1, len(table) + 1))
    table["file"] = [Path(foils[f].source).name if foils[f].source else "" for f in table["foil"]]
    table["prescreen_rank"] = [pre_by[str(f).lower()][0] for f in table["foil"]]
    table["prescreen_merit"] = [pre_by[str(f).lower()][1] for f in table["foil"]]
    return DatabaseScreen(table[list(TABLE_COLUMNS)], tuple(unreadable), failed_rows,
                          confirmed_set, prescreen, (lo, hi), (a0, a1), rank_by)


def _empty_set():
    from airfoil_tool.polars.model import PolarSet

    return PolarSet([])


def write_screen(result: DatabaseScreen, out_dir: str | os.PathLike, *,
                 force: bool = False) -> list[Path]:
    """Write ``screen.csv`` (the ranked table), ``unreadable.csv`` (file, reason; analysis
    failures too, with reason prefixed ``analysis:``), the confirmed polars under ``polars/``
    and ``screen.png`` (Cl/Cd of the best foils, pre-screen beside confirmation) into
    ``out_dir`` (created if missing, not its parents). Nothing is replaced without ``force``."""
    import csv
    import io

    from airfoil_tool.fileio import check_writable, write_text
    from airfoil_tool.polars.formats import write_xflr5, xflr5_filename

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", path=out)
    targets = [out / "screen.csv", out / "unreadable.csv", out / "screen.png"]
    pol_paths = [out / "polars" / xflr5_filename(p) for p in result.confirmed.polars]
    for t in targets + pol_paths:
        check_writable(t, force)
    parent = out.parent if str(out.parent) else Path(".")
    if not out.exists() and not parent.is_dir():
        raise InputError(f"folder {parent} does not exist (create it first)", path=out)
    out.mkdir(exist_ok=True)
    write_text(targets[0], result.table.to_csv(index=False, float_format="%.6g"), force)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["file", "reason"])
    for name, why in result.unreadable:
        w.writerow([name, why])
    for foil, why in result.failed:
        w.writerow([foil, f"analysis: {why}"])
    write_text(targets[1], buf.getvalue(), force)
    written = targets[:2]
    if pol_paths:
        (out / "polars").mkdir(exist_ok=True)
        for p, path in zip(result.confirmed.polars, pol_paths):
            written.append(write_xflr5(p, path, force))
    written.append(_figure(result, targets[2], force))
    return written


def _figure(result: DatabaseScreen, path: Path, force: bool) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.figures import save_figure

    t = result.table.head(20)
    fig, ax = plt.subplots(figsize=(8, 0.35 * max(len(t), 4) + 1.2))
    y = np.arange(len(t))[::-1]
    ax.barh(y + 0.2, t["prescreen_merit"], height=0.4, color="#bbbbbb", label="pre-screen")
    conf = t["confirmed"].to_numpy(dtype=bool)
    ax.barh(y[conf] - 0.2, t["merit"][conf], height=0.4, color="#1f77b4",
            label="XFOIL, full resolution")
    ax.set_yticks(y, list(t["foil"]))
    lo, hi = result.re_range
    a0, a1 = result.alpha_range_deg
    ax.set_xlabel(MERIT_LABELS[result.rank_by])
    ax.set_title(f"Re {lo:,.0f}..{hi:,.0f}, alpha {a0:g}..{a1:g} deg ({result.prescreen})")
    ax.legend(loc="lower right")
    fig.tight_layout()
    return save_figure(fig, path, force)
