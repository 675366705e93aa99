"""The paper's whole design chain in one call (``airfoil design``).

    DESIGN.toml --load_design--> DesignConfig
      blend parents            -> franky, franky-2 (geometry.blend)              [Sec. Custom Airfoil Generation]
      polars for every foil    -> bundled data/polars, missing (foil, Re) computed [Sec. Candidate Airfoils]
      screen by Cl/Cd          -> shortlist (scoring.screen)
      J-score per Re           -> alpha*, winner per Re (scoring.score)          [Sec. Re-Specific Optimization]
      planform at omega        -> wing table, pitch from induced inflow, STL     [Sec. Wing Planform Design]
      simulate                 -> paper-sim vehicle, both aero models            [Sec. MuJoCo Simulation]
      report                   -> report.md, report.html (+ every step's files)

:func:`run_design` is a pure orchestration of the library functions of each stage; every
intermediate result is returned in :class:`DesignResult` and written as a file in ``out_dir``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from airfoil_tool.designcfg import DesignConfig
from airfoil_tool.errors import InputError, warn
from airfoil_tool.ids import foil_key

# The paper's reported numbers (Sec. "MuJoCo Simulation", Table "wing_radial_sections",
# Table "hover_performance"), for the side-by-side table of the report.
PAPER_SIM = {
    "yaw_rate_rad_s": 9.27, "altitude_m": 1.473, "wing_lift_N": 5.27, "wing_lift_fraction": 0.672,
    "motor_thrust_vertical_N": 2.58, "motor_yaw_torque_Nm": 1.033, "wing_drag_torque_Nm": 1.043,
    "wing_W": 9.7, "motor_induced_velocity_m_s": 6.82, "thrust_W": 37.6, "yaw_W": 14.7, "total_W": 52.3,
    "baseline_W": 122.0, "reduction": 0.571,
}
PAPER_FRANKY = {"franky": (0.099, 0.24, 0.045, 0.45), "franky-2": (0.108, None, 0.064, None)}


@dataclass
class DesignResult:
    """Everything ``airfoil design`` produced. Paths are inside ``out_dir``."""

    out_dir: Path
    config: DesignConfig
    foils: dict                      # display id -> Airfoil (candidates and blends)
    polarset: object                 # the PolarSet every stage used
    polar_runs: list                 # PolarRun of the polars computed in this run (empty when all bundled)
    screen: object                   # DataFrame of scoring.screen
    shortlist: list[str]
    scores: list                     # list[ScoreResult] under the configured Cp,min sense
    scores_other: list               # the same under the other sense (for the report)
    planform: object                 # planform.Planform
    sims: dict                       # label -> SimResult
    files: dict[str, Path] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)
    spin_history: list = field(default_factory=list)   # (design omega, simulated omega) per match-spin pass

    @property
    def failed_checks(self) -> list[str]:
        out = []
        for label, r in self.sims.items():
            if label.startswith("design"):
                out += [f"{label}: {c['name']}" for c in r.checks if not c["ok"]]
        return out


def _foils(cfg: DesignConfig):
    """Candidate foils by id, with the configured blends built from their parents."""
    from airfoil_tool.geometry import blend, load_foil

    b = cfg["blend"]
    a, bb = load_foil(b["parent_a"]), load_foil(b["parent_b"])
    blends = {n: blend(a, bb, r, method=b["method"], name=n) for n, r in zip(b["names"], b["ratios"])}
    foils = {}
    for fid in cfg["candidates"]["foils"]:
        hit = [n for n in blends if foil_key(n) == foil_key(fid)]
        foils[fid] = blends[hit[0]] if hit else load_foil(fid)
    for n, f in blends.items():  # blends are part of the study even when not listed
        if not any(foil_key(n) == foil_key(k) for k in foils):
            foils[n] = f
    return a, bb, blends, foils


def _bundled_matches(fid: str, foil) -> bool:
    """True when the bundled coordinates of ``fid`` are this foil (so its bundled polars apply)."""
    from airfoil_tool.geometry import bundled_foils, read_airfoil

    files = {foil_key(k): v for k, v in bundled_foils().items()}
    p = files.get(foil_key(fid))
    if p is None:
        return False
    ref = read_airfoil(p)
    return ref.coords.shape == foil.coords.shape and bool(np.allclose(ref.coords, foil.coords, atol=2e-6))


def _polar_set(cfg: DesignConfig, foils: dict, out_dir: Path, progress: Callable | None):
    """Bundled (and configured) polars, plus computed ones for every missing (foil, Re)."""
    from airfoil_tool.paths import polars_dir
    from airfoil_tool.polars.formats import load_polars, write_xflr5, xflr5_filename
    from airfoil_tool.polars.model import PolarSet

    pc = cfg["polars"]
    srcs = [polars_dir()] + [cfg.base_dir / p for p in pc["paths"]]
    srcs = [s for s in srcs if Path(s).exists()]
    computed_dir = out_dir / "polars"
    if computed_dir.is_dir():
        srcs.append(computed_dir)  # resume: polars computed by an earlier run of this design
    base, failures = load_polars(*srcs) if srcs else (PolarSet([]), [])
    for f, why in failures:
        warn(f"skipped polar file {f}: {why}")
    # a blend whose geometry differs from the bundled file of the same name must not use its polars
    stale = {foil_key(fid) for fid, f in foils.items()
             if not _bundled_matches(fid, f) and foil_key(fid) in {foil_key(x) for x in base.foils}}
    polars = [p for p in base.polars
              if p.key not in stale or (computed_dir in Path(p.source).parents if p.source else False)]
    a0, a1, da = pc["alpha_deg"]
    alphas = tuple(float(x) for x in np.round(np.arange(a0, a1 + 1e-9, da), 6))
    have: dict[str, list[float]] = {}
    for p in polars:
        if p.polar_type in (1, 2) and not p.empty:
            have.setdefault(p.key, []).append(p.re)
    from airfoil_tool.polars.xfoil import PolarJob

    jobs = []
    for fid, f in foils.items():
        got = np.array(have.get(foil_key(fid), []))
        for re in pc["re"]:
            if got.size == 0 or np.min(np.abs(got - re) / re) > 5e-3:
                jobs.append(PolarJob(f, float(re), alphas, tag=fid))
    runs = []
    if jobs:
        from airfoil_tool.polars.backends import compute_polars

        warn(f"computing {len(jobs)} missing polars with {pc['backend']} "
             f"({', '.join(sorted({j.tag for j in jobs}))})")
        done = []

        def on_done(run):
            done.append(run)
            if progress is not None:
                progress(len(done), len(jobs))

        runs = compute_polars(jobs, pc["backend"], ncrit=pc["ncrit"],
                              workers=pc["workers"] or None, on_done=on_done)
        for job, run in zip(jobs, runs):
            if run.polar is None:
                warn(f"polar of {job.tag} at Re {job.re:g} failed: {run.error}")
                continue
            pol = run.polar
            if foil_key(pol.foil) != foil_key(job.tag):
                from dataclasses import replace

                pol = replace(pol, foil=job.tag)
            d = computed_dir / foil_key(job.tag)
            d.mkdir(parents=True, exist_ok=True)
            write_xflr5(pol, d / xflr5_filename(pol), force=True)
            polars.append(pol)
    return PolarSet(polars), runs


def _match_spin(build, pf, omega0, vehicle, ps, sim, say, relax=0.5, tol_rad_s=0.01, max_iter=8):
    """Redesign the wing at the spin rate it reaches until the two agree.

    The wing is designed at omega_k; the vehicle flies it (``bemt`` model: the built pitch) and
    settles at the spin rate where motor yaw torque balances the wing drag torque, omega_sim. The
    next design rate is omega_k + relax*(omega_sim - omega_k) (relaxed: the foil choice per
    station changes in steps, which makes the plain iteration oscillate). Stops when
    |omega_sim - omega_k| <= tol_rad_s or after ``max_iter`` passes (with a warning).
    Returns the last planform and the (omega_k, omega_sim) history.
    """
    from airfoil_tool.sim.run import simulate

    aero = "bemt" if "bemt" in sim["aero"] else sim["aero"][0]
    om, hist = float(omega0), []
    for _ in range(max_iter):
        r = simulate(vehicle, wing=pf.table, polars=ps, aero=aero, duration_s=sim["duration_s"],
                     dt_s=sim["dt_s"])
        w = float(r.steady["yaw_rate_rad_s"])
        hist.append((om, w))
        say(f"match spin: designed at {om:.3f} rad/s, flies at {w:.3f} rad/s ({aero})")
        if abs(w - om) <= tol_rad_s:
            return pf, hist
        om = om + relax * (w - om)
        pf = build(om)
    warn(f"match spin: design and flown spin rate still differ after {max_iter} passes "
         f"({hist[-1][0]:.3f} vs {hist[-1][1]:.3f} rad/s)")
    return pf, hist


def _other_sense(opts):
    from dataclasses import replace

    return replace(opts, cpmin="penalize" if opts.cpmin == "reward" else "reward")


def run_design(cfg: DesignConfig, out_dir: str | Path, *, force: bool = False,
               progress: Callable[[str, int, int], None] | None = None,
               log: Callable[[str], None] | None = None) -> DesignResult:
    """Run the design chain of ``cfg`` and write every step's output into ``out_dir``.

    ``progress(stage, done, total)`` reports long steps (polar generation, simulation);
    ``log(line)`` receives one line per finished stage.
    """

    from airfoil_tool import scoring
    from airfoil_tool.fileio import write_text
    from airfoil_tool.cli.common import dumps_json
    from airfoil_tool.geometry import write_selig
    from airfoil_tool.planform import design_planform
    from airfoil_tool.plots.geometry import plot_outlines
    from airfoil_tool.plots.scoring import plot_comparison, plot_sweep
    from airfoil_tool.wingtable import write_wing_table

    from airfoil_tool.sim.vehicle import load_vehicle

    sim = cfg["simulate"]
    veh_path = cfg.base_dir / sim["vehicle"]
    try:  # bad vehicle input fails before anything is written
        vehicle = load_vehicle(str(veh_path) if veh_path.suffix == ".toml" and veh_path.is_file()
                               else sim["vehicle"])
    except InputError as e:
        raise InputError(f"[simulate] vehicle: {e}", path=cfg.source) from None
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", path=out)
    if out.is_dir() and (out / "report.md").exists() and not force:
        raise InputError("already holds a design report; use --force to overwrite it", path=out)
    out.mkdir(parents=True, exist_ok=True)
    say = log or (lambda s: None)
    files: dict[str, Path] = {}
    timings: dict[str, float] = {}
    t0 = time.perf_counter()

    def lap(name):
        nonlocal t0
        t = time.perf_counter()
        timings[name] = t - t0
        t0 = t

    # 1. blends ------------------------------------------------------------------------------
    pa, pb, blends, foils = _foils(cfg)
    (out / "foils").mkdir(exist_ok=True)
    for n, f in blends.items():
        files[f"foil_{n}"] = write_selig(f, out / "foils" / f"{n}.dat", force=True)
    files["blend_shapes"] = plot_outlines([pa, pb, *blends.values()], out / "blend_shapes.png",
                                          labels=[cfg["blend"]["parent_a"], cfg["blend"]["parent_b"], *blends],
                                          title="Parents and blends")
    lap("blend")
    say(f"blend: {', '.join(f'{n} ({100 * f.max_thickness[0]:.1f}% thick, {100 * f.max_camber[0]:.1f}% camber)' for n, f in blends.items())}")

    # 2. polars ------------------------------------------------------------------------------
    ps, runs = _polar_set(cfg, foils, out, (lambda d, n: progress("polars", d, n)) if progress else None)
    study = [ps.resolve(fid, option="[candidates] foils") for fid in foils]
    lap("polars")
    say(f"polars: {len(ps.polars)} polars for {len(study)} foils ({len(runs)} computed now)")

    # 3. screening ---------------------------------------------------------------------------
    sc = cfg["screen"]
    scr = scoring.screen(ps, (sc["re_min"], sc["re_max"]), (sc["alpha_min_deg"], sc["alpha_max_deg"]),
                         min_cl=sc["min_cl"] or None, k=sc["keep"], foils=study)
    kept = list(scr.loc[scr["kept"], "foil"])
    for extra in sc["always_keep"]:
        name = ps.resolve(extra, option="[screen] always_keep")
        if name not in kept:
            kept.append(name)
    shortlist = kept
    files["screen"] = write_text(out / "screen.csv", scr.to_csv(index=False), force=True)
    lap("screen")
    say(f"screen: kept {', '.join(shortlist)}")

    # 4. J-score per Re ------------------------------------------------------------------------
    s = cfg["score"]
    opts = scoring.ScoreOptions(weights=tuple(s["weights"]), norm=s["norm"], cpmin=s["cpmin"]).validate()
    res_list = list(np.round(np.arange(s["re_start"], s["re_stop"] + 0.5 * s["re_step"], s["re_step"]), 6))
    scores = scoring.score(ps, res_list, foils=shortlist, options=opts)
    scores_other = scoring.score(ps, res_list, foils=shortlist, options=_other_sense(opts))
    files["score_json"] = write_text(out / "score.json", dumps_json([r.to_dict() for r in scores]) + "\n", force=True)
    files["score_csv"] = write_text(out / "score.csv", scoring.sweep_table(scores).to_csv(index=False), force=True)
    files["score_plot"] = plot_sweep(scores, out / "score_vs_re.png", force=True,
                                     title=f"J* vs Re ({opts.header()})")
    files["score_plot_other"] = plot_sweep(scores_other, out / "score_vs_re_other.png", force=True,
                                           title=f"J* vs Re ({_other_sense(opts).header()})")
    mid = min(scores, key=lambda r: abs(r.re - 60000.0))
    files["polar_comparison"] = plot_comparison(ps, mid, out / "polar_comparison.png", force=True)
    lap("score")
    say("score: " + ", ".join(f"{r.re / 1e3:g}k {r.winner}" for r in scores))

    # 5. planform and loft -----------------------------------------------------------------------
    p = cfg["planform"]

    def build(omega):
        return design_planform(ps, omega, r_root_m=p["r_root_m"], r_tip_m=p["r_tip_m"],
                               n_stations=p["n_stations"], chord_law=list(zip(p["chord_r_m"], p["chord_m"])),
                               foils=shortlist, n_wings=p["wings"], score_options=opts,
                               twist_limit_F=p["twist_limit_F"] or None)

    pf = build(p["omega_rad_s"])
    spin_history: list[tuple[float, float]] = []
    if p["match_spin"]:
        pf, spin_history = _match_spin(build, pf, p["omega_rad_s"], vehicle, ps, sim, say)
    files["wing_csv"] = write_wing_table(pf.table, out / "wing.csv", force=True)
    files["wing_json"] = write_text(out / "wing.json", dumps_json(pf.to_dict()) + "\n", force=True)
    from airfoil_tool.loft import loft_table, write_mesh
    from airfoil_tool.plots.planform import plot_planform

    files["wing_png"] = plot_planform(pf, out / "wing.png", force=True)
    by_key = {foil_key(k): np.asarray(f.coords) for k, f in foils.items()}  # the design's own blends

    def coords(fid: str):
        hit = by_key.get(foil_key(fid))
        if hit is not None:
            return hit
        from airfoil_tool.loft import default_foil_coords

        return default_foil_coords(fid)

    mesh = loft_table(pf.table, units=p["units"], winglet_m=p["winglet_height_m"] or None, foil_coords=coords)
    files["wing_stl"] = write_mesh(mesh, out / "wing.stl", force=True)
    try:
        from airfoil_tool.plots.planform import render_mesh

        files["wing_render"] = render_mesh(mesh, out / "wing_render.png", force=True)
    except ImportError:  # pragma: no cover - renderer not available
        pass
    lap("planform")
    say(f"planform: {pf.totals['thrust_N']:.2f} N from {p['wings']} wings at {pf.totals['omega_rad_s']:.4g} rad/s")

    # 6. simulation --------------------------------------------------------------------------
    from airfoil_tool.plots.sim import write_figures
    from airfoil_tool.sim.run import simulate

    sims = {}
    plan = [(f"design wing, {a} aero", pf.table, a) for a in sim["aero"]]
    plan.append(("paper wing, paper aero", None, "paper"))   # the paper's own table: the reproduction
    for label, wing, aero in plan:
        tag = label.replace(",", "").replace(" ", "_")
        n_steps = int(round(sim["duration_s"] / sim["dt_s"]))
        cb = (lambda k, _l=label: progress(f"simulate ({_l})", k, n_steps)) if progress else None
        r = simulate(vehicle, wing=wing, polars=ps, aero=aero, duration_s=sim["duration_s"],
                     dt_s=sim["dt_s"], progress=cb)
        sims[label] = r
        files[f"sim_{tag}_json"] = write_text(out / f"sim_{tag}.json", dumps_json(r.to_json()) + "\n", force=True)
        files[f"sim_{tag}_csv"] = write_text(out / f"sim_{tag}.csv", r.history.to_csv(index=False), force=True)
        figs = write_figures(r, vehicle, out / f"sim_{tag}", force=True)
        for fpath in figs:
            files[f"sim_{tag}_{Path(fpath).stem}"] = Path(fpath)
        st = r.steady
        say(f"simulate ({label}): {st['yaw_rate_rad_s']:.2f} rad/s, wing lift {st['wing_lift_N']:.2f} N "
            f"({100 * st['wing_lift_fraction']:.1f}%), power {st['power']['total_W']:.1f} W")
    lap("simulate")

    result = DesignResult(out, cfg, foils, ps, runs, scr, shortlist, scores, scores_other, pf, sims, files,
                          timings_s=timings, spin_history=spin_history)
    from airfoil_tool.design_report import build_sections

    from airfoil_tool.report import write_report

    md, ht = write_report(out, f"airfoil design: {cfg['design']['name']}", build_sections(result), force=True)
    files["report_md"], files["report_html"] = md, ht
    lap("report")
    return result
