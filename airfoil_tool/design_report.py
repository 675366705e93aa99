"""The sections of the design report, in the paper's order, from a :class:`DesignResult`.

Summary -> candidates -> blend shapes -> polars -> screening -> J* vs Re -> planform (spin match,
station table, the paper's table beside this run's, drawing, render) -> simulation (the runs on
shared axes) -> design checks -> this run against the paper.

Every claim of the paper (:mod:`airfoil_tool.paper`) is set beside this run's number with a
verdict, ``reproduced`` or ``differs``, and why (from this run's own numbers where they explain
it). Numbers are taken from the result objects, so they are the same as the individual commands
print. Figures are the files of ``files`` (written beside the report); every path shown is
relative.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from airfoil_tool.numfmt import format_check
from airfoil_tool.report import Figure, Section, Table


def _f(x, nd=3):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return x
    return x if not math.isfinite(x) else round(x, nd)


def _rel(a, b) -> str:
    try:
        return f"{100.0 * (float(a) - float(b)) / float(b):+.1f}%"
    except (TypeError, ValueError, ZeroDivisionError):
        return "-"


def _count(items) -> dict:
    out: dict = {}
    for x in items:
        out[x] = out.get(x, 0) + 1
    return out


def _re(re: float) -> str:
    """A Reynolds number as the report writes it: ``60k`` for whole thousands, else 3 figures."""
    v = float(re)
    k = v / 1000.0
    if abs(v) < 1e6 and abs(k - round(k)) < 1e-9 * max(1.0, abs(k)):
        return f"{int(round(k))}k"
    mant, exp = f"{v:.2e}".split("e")
    return f"{mant.rstrip('0').rstrip('.')}e{int(exp)}"


def _ranges(pairs: Sequence[tuple[float, str]], fmt=None, unit: str = "") -> str:
    """``[(30k, rg15), (40k, rg15), (50k, franky)]`` -> ``rg15 at 30k-40k, franky at 50k``
    (``fmt`` formats the numbers, default :func:`_re`; ``unit`` follows each range)."""
    fmt = fmt or _re
    out: list[str] = []
    i = 0
    while i < len(pairs):
        j = i
        while j + 1 < len(pairs) and pairs[j + 1][1] == pairs[i][1]:
            j += 1
        lo, hi = pairs[i][0], pairs[j][0]
        out.append(f"{pairs[i][1]} at {fmt(lo)}" + (f"-{fmt(hi)}" if j > i else "") + unit)
        i = j + 1
    return ", ".join(out)


def _foil_of(res, name: str):
    from airfoil_tool.ids import foil_key

    return res.foils.get(name) or next(v for k, v in res.foils.items() if foil_key(k) == foil_key(name))


def _j_of(result, foil: str):
    """(alpha*, J*) of ``foil`` in a ScoreResult, or None when it was not scored."""
    from airfoil_tool.ids import foil_key

    b = result.best
    hit = [i for i, f in enumerate(b["foil"].tolist()) if foil_key(f) == foil_key(foil)]
    if not hit:
        return None
    return float(b["alpha_deg"][hit[0]]), float(b["J"][hit[0]])


def build_sections(res, files: Mapping[str, Path]) -> list[Section]:
    """The report of ``res`` (a :class:`airfoil_tool.design.DesignResult`).

    ``files`` maps the output keys of :func:`airfoil_tool.design.design_outputs` to the written
    files (figures are shown when their key is present).
    """
    claims: list[list] = []      # (claim, paper, this run, verdict, where) for the summary
    out = [None]                 # the summary goes first, once the claims are known
    out.append(_candidates(res))
    out.append(_blends(res, files))
    out.append(_polars(res, files))
    out.append(_screening(res))
    out.append(_scores(res, files, claims))
    out.append(_planform(res, files, claims))
    out.append(_simulation(res, files))
    out.append(_checks(res))
    out.append(_against_paper(res, claims))
    if res.print_job is not None:
        out.append(_fabrication(res, files))
    if res.optimized is not None:
        out.append(_optimized(res, files))
    tm = res.timings_s
    out.append(Section("Run", [", ".join(f"{k} {v:.2f} s" for k, v in tm.items())
                               + f"; total {sum(tm.values()):.1f} s (computation; writing the files "
                               "comes on top)."]))
    out[0] = _summary(res, claims)
    return out


# ------------------------------------------------------------------------------- summary

def _summary(res, claims) -> Section:
    from airfoil_tool import paper

    cfg = res.config
    pf = res.planform
    fl = res.sims.get(res.flown_label)
    om_d = pf.totals["omega_rad_s"]
    paras = []
    if res.spin_match is not None:
        how = (f"designed at {om_d:.3f} rad/s, the spin rate it reaches "
               f"({res.spin_match.status} after {len(res.spin_match.passes)} spin-matching passes, "
               f"starting from {res.spin_match.passes[0].design_omega_rad_s:g} rad/s)")
    else:
        how = f"designed at {om_d:.3f} rad/s (`[planform] match_spin = false`: the paper's open chain)"
    if fl is not None:
        s = fl.steady
        paras.append(
            f"Design file `{cfg.label}` on vehicle `{res.vehicle.name}` ({res.n_wings} wings). The wing is "
            f"{how}. Flown with the `{fl.aero}` model (the built pitch; the angle of attack follows the "
            f"inflow) it spins at **{s['yaw_rate_rad_s']:.3f} rad/s**, its wings lift "
            f"**{s['wing_lift_N']:.3f} N** ({100 * s['wing_lift_fraction']:.1f} % of the weight) and the "
            f"vehicle draws **{s['power']['total_W']:.1f} W**, {100 * s['power']['reduction']:.1f} % below "
            f"the motor-only baseline. The paper reports {paper.simulation('yaw_rate_rad_s').value:g} rad/s, "
            f"{paper.simulation('wing_lift_N').value:g} N and "
            f"{100 * paper.simulation('reduction').value:.1f} % for its own wing (section 9).")
    failed = res.failed_checks
    n_dp = len(res.design_checks)
    paras.append(("**All checks pass**" if not failed else f"**{len(failed)} check(s) failed:** "
                  + "; ".join(failed) + " (exit status 1)")
                 + f": {n_dp} design-point checks (flown against designed spin, lift and angle of attack) "
                 "and the simulator's checks of the design wing's runs (section 8).")
    verdicts = _count(c[3] for c in claims)
    paras.append(f"The paper's claims below: {verdicts.get('reproduced', 0)} reproduced, "
                 f"{verdicts.get('differs', 0)} differ (with the reason in each section).")
    return Section("Summary", paras, [Table(["paper's claim", "paper", "this run", "verdict", "section"],
                                            claims)])


# ---------------------------------------------------------------------- 1-4: foils, polars

def _candidates(res) -> Section:
    rows = []
    for fid, f in res.foils.items():
        t, xt = f.max_thickness
        c, xc = f.max_camber
        rows.append([fid, f.name, f.n_points, 100 * t, 100 * xt, 100 * c, 100 * xc, 100 * f.te_gap])
    return Section("1. Candidate airfoils", [
        f"Design file: `{res.config.label}`. The paper's eight candidates (Sec. \"Candidate Airfoils and "
        "Screening Procedure\") and the blends of this design."],
        [Table(["foil", "name line", "points", "max t/c [%]", "at x/c [%]", "max camber [%]", "at x/c [%]",
                "TE gap [%c]"], rows)])


def _blends(res, files) -> Section:
    b = res.config["blend"]
    rows = []
    for n, r in zip(b["names"], b["ratios"]):
        f = _foil_of(res, n)
        t, xt = f.max_thickness
        c, xc = f.max_camber
        rows.append([n, f"{100 * r:g}% {b['parent_a']} + {100 * (1 - r):g}% {b['parent_b']}",
                     100 * t, 100 * xt, 100 * c, 100 * xc])
    figs = [Figure(files["blend_shapes"], "Parents and blends at equal axis scale; dashed: camber lines")] \
        if "blend_shapes" in files else []
    return Section("2. Blended sections", [
        f"Method `{b['method']}` (XFOIL INTE / XFLR5 \"Interpolate foils\": the blend ratio is the weight "
        "of the first parent). Coordinates are in `foils/`."],
        [Table(["blend", "recipe", "max t/c [%]", "at x/c [%]", "max camber [%]", "at x/c [%]"], rows)], figs)


def _polars(res, files) -> Section:
    from airfoil_tool.ids import foil_key

    pc = res.config["polars"]
    cov = []
    tot_ok = tot_try = 0
    unknown = 0
    for fid in res.foils:
        prov = [q for q in res.polar_provenance if foil_key(q.foil) == foil_key(fid)]
        got = [q for q in prov if q.origin != "failed"]
        failed = len(prov) - len(got)
        if not got:
            cov.append([fid, 0, failed, "-", "-", "-", "-", "-"])
            continue
        n_ok = sum(q.converged for q in got)
        known = [q for q in got if q.attempted is not None]
        tried = sum(q.attempted for q in known) if len(known) == len(got) else None
        unknown += len(got) - len(known)
        tot_ok += n_ok
        tot_try += tried or 0
        origins = ", ".join(f"{o} {n}" for o, n in _count(q.origin for q in prov).items())
        cov.append([fid, len(got), failed, f"{_re(min(q.re for q in got))}..{_re(max(q.re for q in got))}",
                    origins, n_ok, "-" if tried is None else tried,
                    "-" if tried is None else f"{100 * n_ok / max(1, tried):.1f}%"])
    backends = sorted({f"{q.identity.backend} {q.identity.backend_version}".strip()
                       for q in res.polar_provenance if q.identity is not None and q.origin != "failed"})
    counts = _count(q.origin for q in res.polar_provenance)
    words = {"bundled": "bundled (`data/polars/`)", "user": "from `[polars] paths`",
             "user-unknown": "from `[polars] paths` without a record of their settings",
             "store": "from the polar store", "computed": "computed in this run (copied into `polars/`)",
             "failed": "failed"}
    paras = [
        f"One polar per (foil, Re) at Ncrit {pc['ncrit']:g}, alpha {pc['alpha_deg'][0]:g} to "
        f"{pc['alpha_deg'][1]:g} deg in {pc['alpha_deg'][2]:g} deg steps, backend "
        f"{', '.join(backends) or pc['backend']}; a polar is reused only when all its settings and the foil's "
        "geometry equal these: " + "; ".join(f"{n} {words.get(o, o)}" for o, n in counts.items()) + ".",
        f"Convergence is counted from each polar's record: {tot_ok} of {tot_try} requested points converged "
        f"({100 * tot_ok / max(1, tot_try):.1f} %); the rest are gaps in the polars, never bridged in the "
        "figures, and a station whose alpha* sits next to a gap is flagged `gap`."
        + (f" {unknown} polar(s) have no record of their attempted points." if unknown else "")]
    figs = []
    if "polar_comparison" in files:
        mid = _mid_score(res)
        paras.append(f"The figure shows the shortlisted foils' polars at Re {_re(mid.re)} (the score group nearest "
                     "60k) with each foil's alpha* starred.")
        figs.append(Figure(files["polar_comparison"], f"Polars at Re {_re(mid.re)}: Cl-alpha, drag polar, Cl/Cd-alpha "
                           "and Cp,min-alpha (axis inverted), alpha* starred", wide=True))
    return Section("3. Polars", paras,
                   [Table(["foil", "polars", "failed", "Re range", "from", "converged points",
                           "requested points", "converged"], cov)], figs)


def _mid_score(res):
    return min(res.scores, key=lambda r: abs(r.re - 60000.0))


def _screening(res) -> Section:
    scr = res.screen
    sc = res.config["screen"]
    return Section("4. Screening by Cl/Cd", [
        f"Envelope: Re {_re(sc['re_min'])} to {_re(sc['re_max'])}, alpha {sc['alpha_min_deg']:g} to "
        f"{sc['alpha_max_deg']:g} deg, Cl >= {sc['min_cl']:g}; the best {sc['keep']} are kept"
        + (f", plus {', '.join(sc['always_keep'])}" if sc["always_keep"] else "") + ". "
        f"Shortlist: **{', '.join(res.shortlist)}**."],
        [Table(["rank", "foil", "mean max Cl/Cd", "worst", "peak", "alpha at peak [deg]", "Re at peak", "kept"],
               [[r["rank"], r["foil"], r["cl_cd_mean"], r["cl_cd_min"], r["cl_cd_peak"], r["alpha_peak_deg"],
                 _re(r["re_peak"]), r["kept"]] for r in scr.records()])])


# ------------------------------------------------------------------------------- 5: scores

def _scores(res, files, claims) -> Section:
    from airfoil_tool import paper
    from airfoil_tool.ids import foil_key

    opt = res.scores[0].options
    other = res.scores_other[0].options
    rows = []
    agree = 0
    for a, bb in zip(res.scores, res.scores_other):
        ba, bo = a.best.row(0), bb.best.row(0)
        claim = paper.best_foil(a.re)
        if claim is None:
            verdict, why = "-", ""
        elif foil_key(ba["foil"]) == foil_key(claim.foil):
            verdict, why = "reproduced", ""
            agree += 1
        else:
            verdict = "differs"
            theirs = _j_of(a, claim.foil)
            why = (f"{claim.foil} J* {theirs[1]:.3f} at {theirs[0]:g} deg against {ba['J']:.3f}"
                   if theirs else f"{claim.foil} not on the shortlist")
        rows.append([_re(a.re), ba["foil"], ba["alpha_deg"], ba["J"], claim.foil if claim else "-", verdict, why,
                     bo["foil"], bo["alpha_deg"]])
    winners = _ranges([(r.re, r.winner) for r in res.scores])
    winners_other = _ranges([(r.re, r.winner) for r in res.scores_other])
    sd, fr = paper.BEST_FOIL
    claim_text = (f"The paper ({sd.section}, {sd.part}): {sd.foil.upper()} best up to Re {_re(sd.re_upto)}, "
                  f"then {fr.foil.capitalize()}.")
    paras = [
        f"{opt.header()}. Each term is normalized within its Re group (all shortlisted foils and angles); "
        "alpha* maximizes J for each foil.",
        f"**This run's winners: {winners}** (Cp,min {opt.cpmin}); with Cp,min {other.cpmin}: {winners_other}. "
        f"{claim_text} Verdict: "
        + ("**reproduced** at every Re." if agree == len(rows) else
           f"**differs** at {len(rows) - agree} of {len(rows)} Re groups (reproduced at {agree}): the claimed "
           "foil scores lower there on this run's polars (section 3; the J* of each is in the table). The "
           "paper's polars are XFLR5 exports of its own geometry; between 20k and 60k the laminar "
           "separation bubble makes XFOIL results depend on the panelling and on which points converge.")]
    claims.append(["best J* up to Re 60k / above", f"{sd.foil} / {fr.foil}", winners,
                   "reproduced" if agree == len(rows) else "differs", "5"])
    figs = []
    if "score_plot" in files:
        figs.append(Figure(files["score_plot"], f"J* and alpha* against Re, Cp,min {opt.cpmin}"))
    if "score_plot_other" in files:
        figs.append(Figure(files["score_plot_other"], f"J* and alpha* against Re, Cp,min {other.cpmin}"))
    return Section("5. J-score per Reynolds number", paras,
                   [Table(["Re", f"winner ({opt.cpmin})", "alpha* [deg]", "J*", "paper's best", "verdict",
                           "why (the paper's foil here)", f"winner ({other.cpmin})", "alpha* [deg]"], rows)],
                   figs)


# ----------------------------------------------------------------------------- 6: planform

def _station_rows(t, n_max: int = 14) -> list[int]:
    """Row indices to show: evenly thinned, always the ends and every twist-limited station."""
    n = len(t)
    step = max(1, math.ceil(n / n_max))
    idx = set(range(0, n, step)) | {n - 1}
    if "twist_limited" in t.columns:
        idx |= {i for i, v in enumerate(t["twist_limited"]) if bool(v)}
    return sorted(idx)


def _planform(res, files, claims) -> Section:
    from airfoil_tool import paper
    from airfoil_tool.design_checks import built_lift_N
    from airfoil_tool.ids import foil_key

    pf = res.planform
    t = pf.table
    p = res.config["planform"]
    tt = pf.totals
    paras = []
    tables = []
    sm = res.spin_match
    if sm is not None:
        paras.append(
            f"**Spin matched.** A wing designed at {sm.passes[0].design_omega_rad_s:g} rad/s does not fly there: "
            "the vehicle settles where the motor yaw torque balances the wing's drag torque. The wing is "
            "redesigned at the spin rate it reaches until the two agree (`[planform] match_spin`); each "
            "pass finds that rate by the trim (the torque balance solved directly, `airfoil trim`), or "
            "by a flight where the trim does not stand in for it, and only the kept design is flown; "
            f"the loop {sm.describe()}. The table and figures below are that pass's design.")
        tables.append(Table(["pass", "designed at [rad/s]", "reaches [rad/s]", "by", "difference [rad/s]",
                             "kept"],
                            [[i + 1, q.design_omega_rad_s, q.reached_omega_rad_s,
                              q.method + (f" ({q.reason})" if q.reason else ""), q.residual_rad_s,
                              "kept" if i == sm.kept else ""] for i, q in enumerate(sm.passes)],
                            caption="Spin-matching passes (the "
                                    f"{res.sims[res.flown_label].aero} model)"))
    else:
        paras.append(f"**Open chain.** The wing is designed at `[planform] omega_rad_s` = {tt['omega_rad_s']:g} rad/s "
                     "and not redesigned at the spin rate it reaches (`[planform] match_spin = false`); "
                     "section 8 compares the two.")
    lim = np.asarray(t["twist_limited"], dtype=bool) if "twist_limited" in t.columns else None
    n_lim = int(lim.sum()) if lim is not None else 0
    paras.append(
        f"omega = {tt['omega_rad_s']:.4g} rad/s, {res.n_wings} wings (the vehicle's), r = {p['r_root_m']:g} to "
        f"{p['r_tip_m']:g} m, air {res.rho_kg_m3:g} kg/m^3 and {res.mu_Pa_s:g} Pa s (the vehicle's), "
        f"{len(t)} stations. Foil and alpha* per station from the J-score at the station's Re; pitch = "
        "alpha* + phi from the blade-element momentum balance with Prandtl tip and root loss"
        + (f", except at the {n_lim} twist-limited end stations, where holding alpha* would need an inflow "
           f"angle that grows without bound (Prandtl factor below {p['twist_limit_F']:g} x its span maximum): "
           "they keep the inflow angle of the nearest healthy station and fly below alpha*, as the "
           "`alpha as built` column shows" if n_lim else "") + ".")
    ab = tt.get("as_built") or {}
    paras.append(
        f"Totals: BEM thrust {tt['thrust_N']:.3f} N with alpha* held at every station, "
        f"**{built_lift_N(pf):.3f} N as built** (the wing's real pitch), drag torque "
        f"{ab.get('drag_torque_Nm', tt['drag_torque_Nm']):.3f} N m, power {ab.get('power_W', tt['power_W']):.2f} W "
        f"as built; the paper's formula 0.5 rho V^2 c Cl without inflow gives {tt['lift_paper_N']:.3f} N.")
    rows = _station_rows(t)
    cols = [("r [m]", "r_m"), ("Re", "Re"), ("foil", "foil"), ("alpha* [deg]", "alpha_deg"),
            ("alpha as built [deg]", "alpha_built_deg"), ("phi [deg]", "phi_deg"), ("pitch [deg]", "pitch_deg"),
            ("chord [m]", "chord_m"), ("Cl", "cl"), ("Cl as built", "cl_built"), ("Cl/Cd", "cl_cd"),
            ("lift as built [N/m]", "lift_built_N_per_m"), ("twist-limited", "twist_limited")]
    cols = [(h, c) for h, c in cols if c in t.columns]
    body = []
    for i in rows:
        rec = t.row(i)
        body.append([_re(rec[c]) if c == "Re" else (bool(rec[c]) if c == "twist_limited" else
                     (rec[c] if c == "foil" else _f(rec[c], 4))) for _, c in cols])
    tables.append(Table([h for h, _ in cols], body,
                        caption=f"{len(rows)} of {len(t)} stations (every twist-limited one; all in wing.csv)"))

    # the paper's table beside this run's stations
    r = np.asarray(t["r_m"], dtype=float)
    prow = []
    n_same = 0
    for row in paper.PLANFORM_TABLE:
        i = int(abs(r - row.r_m).argmin())
        rec = t.row(i)
        same = foil_key(rec["foil"]) == foil_key(row.foil)
        n_same += same
        prow.append([row.r_m, row.foil, row.alpha_deg, row.cl, _f(rec["r_m"], 4), rec["foil"], _f(rec["alpha_deg"], 3),
                     _f(rec["cl"], 3), "reproduced" if same else "differs"])
    re_lo, re_hi = float(t["Re"].min()), float(t["Re"].max())
    env = paper.RE_ENVELOPE
    in_env = env[0] <= re_lo and re_hi <= env[1]
    used = _count(str(f) for f in t["foil"])
    main = max(used, key=used.get)
    paras.append(
        f"The paper's table ({paper.PLANFORM_SECTION}) puts "
        + _ranges([(row.r_m, row.foil) for row in paper.PLANFORM_TABLE], fmt=lambda x: f"{x:g}", unit=" m")
        + " (Franky-2 \"was therefore not selected\"). This run's J-score picks "
        + ", ".join(f"{f} at {n} station{'s' * (n > 1)}" for f, n in used.items())
        + f": the foils match at {n_same} of {len(paper.PLANFORM_TABLE)} of the paper's radii. "
        "The choice follows the winners of section 5 at each station's Re, so where those differ from the "
        "paper's, so does the wing.")
    paras.append(
        f"The stations run from Re {_re(re_lo)} to {_re(re_hi)}; the paper says every blade section operates within "
        f"{_re(env[0])}-{_re(env[1])}: " + ("reproduced." if in_env else
                                            "differs (V = omega r and the chord law put the root below it"
                                            + (" and the tip above it" if re_hi > env[1] else "")
                                            + f"; the paper's own table lists {_re(paper.PLANFORM_TABLE[0].re)} at "
                                            f"r = {paper.PLANFORM_TABLE[0].r_m:g} m)."))
    claims.append(["foil on the main span", paper.SELECTED_FOIL, f"{main} ({used[main]} of {len(t)} stations)",
                   "reproduced" if foil_key(main) == foil_key(paper.SELECTED_FOIL) else "differs", "6"])
    claims.append([f"station Re within {_re(env[0])}-{_re(env[1])}", "all", f"{_re(re_lo)}-{_re(re_hi)}",
                   "reproduced" if in_env else "differs", "6"])
    tables.append(Table(["paper r [m]", "paper foil", "paper alpha [deg]", "paper Cl", "our r [m]", "our foil",
                         "our alpha* [deg]", "our Cl", "foil"], prow,
                        caption="The paper's planform table beside this run's nearest station"))
    figs = []
    if "wing_png" in files:
        figs.append(Figure(files["wing_png"], "Planform (mm) and the angles of every station against r",
                           wide=True))
    if "wing_render" in files:
        figs.append(Figure(files["wing_render"], f"The loft (wing.stl, {p['units']})"))
    return Section("6. Wing planform", paras, tables, figs)


# --------------------------------------------------------------------------- 7: simulation

def _simulation(res, files) -> Section:
    rows = []
    for label, r in res.sims.items():
        s = r.steady
        pw = s["power"]
        rows.append([label, s["yaw_rate_rad_s"], s["altitude_m"], s["wing_lift_N"], 100 * s["wing_lift_fraction"],
                     s["motor_thrust_vertical_N"], s["motor_yaw_torque_Nm"], s["wing_drag_torque_Nm"],
                     pw["total_W"], pw["baseline_W"], 100 * pw["reduction"]])
    sim = res.config["simulate"]
    figs = []
    if "sim_compare" in files:
        figs.append(Figure(files["sim_compare"], "The runs on shared axes: spin rate, altitude, wing lift, "
                           "torques and electrical power against time, and the steady power budget", wide=True))
    return Section("7. Spinning-hover simulation", [
        f"Vehicle `{res.vehicle.name}` ({res.n_wings} wings), {sim['duration_s']:g} s at dt {sim['dt_s']:g} s; "
        "steady state = mean of the last 15 % of the run. `paper` aero holds each element at the table's alpha "
        "(the paper's model); `bemt` solves the inflow per element and flies the built pitch, so its spin and "
        "lift are the ones the built wing would have. The last row flies the paper's own wing table with the "
        "paper's model.",
        "Each run's time history is in `sim_<run>.csv`, its steady state and checks in `sim_<run>.json`."],
        [Table(["run", "spin [rad/s]", "altitude [m]", "wing lift [N]", "lift [% W]", "motor vertical [N]",
                "motor torque [N m]", "wing torque [N m]", "power [W]", "baseline [W]", "reduction [%]"], rows)],
        figs)


# ------------------------------------------------------------------------------- 8: checks

def _mass_sentence(res) -> str:
    """Which mass the mass check judged: the airframe plus which wings (empty when the vehicle file states
    only its whole ``mass_kg``)."""
    v, fv = res.vehicle, res.design_vehicle
    if fv.mass_without_wings_kg is None:
        return ""
    txt = (f"The mass check of the design wing's runs judges {1000 * fv.mass_kg:.0f} g: the vehicle file's "
           f"mass_without_wings_kg ({1000 * fv.mass_without_wings_kg:.0f} g) plus {res.n_wings} designed wings "
           f"of {1000 * fv.wings_mass_kg:.0f} g by {fv.wings_mass_basis}")
    if v.wings_mass_kg is not None:
        txt += (f"; the paper-wing run flies {1000 * v.mass_kg:.0f} g, its own wings "
                f"{1000 * v.wings_mass_kg:.0f} g by {v.wings_mass_basis}")
    return txt + "."


def _checks(res) -> Section:
    dp = [[c.name, "pass" if c.ok else "FAIL", format_check(c.value, c.unit, sep=" "),
           format_check(c.limit, c.unit, signed=False, sep=" "), c.key, c.text] for c in res.design_checks]
    labels = list(res.sims)
    names: list[str] = []
    for r in res.sims.values():
        names += [c["name"] for c in r.checks if c["name"] not in names]
    rows = []
    for n in names:
        row: list = [n]
        limit = None
        for label in labels:
            c = next((c for c in res.sims[label].checks if c["name"] == n), None)
            row += ["-", "-"] if c is None else ["pass" if c["ok"] else "FAIL", _f(c.get("value"), 4)]
            limit = c.get("limit") if c is not None and limit is None else limit
        rows.append(row + [limit])
    failed = res.failed_checks
    paras = [
        ("All checks pass." if not failed else f"**Failed:** {'; '.join(failed)} (exit status 1).")
        + " The design-point checks compare the flown design (the "
        f"`{res.flown_label}` run) with the point it was designed for; their limits are the design file's "
        "`[checks]` keys.",
        "The simulator's checks judge each hover on its own; those of the paper-wing run are reported but do "
        "not decide the exit status."]
    mass = _mass_sentence(res)
    if mass:
        paras.append(mass)
    return Section("8. Design checks", paras, [
        Table(["design-point check", "result", "value", "limit", "key", "what was compared"], dp),
        Table(["simulator check"] + [h for lb in labels for h in (lb, "value")] + ["limit"], rows)])


# -------------------------------------------------------------------------- 9: vs the paper

def _why(key: str, verdict: str, run: str, res, value) -> str:
    """Why a run's number differs from the paper's (empty when it reproduces it)."""
    if verdict != "differs":
        return ""
    from airfoil_tool import paper

    if run == "paper":
        ref = res.sims.get("paper wing, paper aero")
        if key in ("altitude_m", "altitude_error_m") and ref is not None:
            t = ref.steady.get("altitude_settling_time_s", float("nan"))
            return (f"the altitude loop settles (2 %) at {t:.1f} s and ends at {ref.steady['altitude_m']:.3f} m; "
                    f"the paper's {paper.simulation('altitude_m').value:g} m is short of its own target")
        if key == "yaw_rate_rad_s":
            return ("our polars (section 3) give the paper's foils other Cl and Cd at its table's alpha, so "
                    "the torque balance settles at another spin")
        return ("our polars (section 3) and the vehicle inputs the paper does not state "
                "(data/vehicles/paper-sim.toml)")
    fl = res.sims.get(res.flown_label)
    om = fl.steady["yaw_rate_rad_s"] if fl is not None else float("nan")
    ratio = (om / paper.SPIN_RATE_RAD_S) ** 2
    if key == "yaw_rate_rad_s":
        return (f"a different wing ({', '.join(res.planform.totals['foils_used'])}), flown with its built "
                "pitch: its drag torque balances the motors at this spin")
    if key in ("wing_lift_N", "wing_lift_fraction"):
        return (f"lift goes with spin squared, ({om:.3f} / {paper.SPIN_RATE_RAD_S:g})^2 = {ratio:.2f} at equal "
                "loading; the design's sections work at higher Cl, which makes up part of it")
    if key in ("motor_thrust_vertical_N", "thrust_W", "motor_induced_velocity_m_s"):
        return "the motors carry the weight the wings do not"
    if key in ("total_W", "reduction", "yaw_W", "motor_yaw_torque_Nm", "wing_drag_torque_Nm", "wing_W"):
        return "follows the spin, the wing drag and the motor thrust above"
    return "a different wing at another spin rate"


def _against_paper(res, claims) -> Section:
    from airfoil_tool import paper

    ref = res.sims.get("paper wing, paper aero")
    des = res.sims.get(res.flown_label)

    def get(r, key):
        if r is None:
            return None
        s = r.steady
        return s["power"].get(key) if key in s["power"] else s.get(key)

    rows = []
    n_ref = n_des = 0
    for q in paper.SIMULATION:
        a, d = get(ref, q.key), get(des, q.key)
        va, vd = q.verdict(a), q.verdict(d)
        n_ref += va == "reproduced"
        n_des += vd == "reproduced"
        rows.append([q.what, q.unit, q.part, q.value, _f(a, 3), _rel(a, q.value), va,
                     _why(q.key, va, "paper", res, a), _f(d, 3), _rel(d, q.value), vd,
                     _why(q.key, vd, "design", res, d)])
    lift = paper.simulation("wing_lift_N")
    pf = res.planform
    from airfoil_tool.design_checks import built_lift_N

    bl = built_lift_N(pf)
    rows.append([f"wing lift, planform as built ({res.n_wings} wings)", lift.unit, lift.part, lift.value, "-", "-",
                 "-", "", _f(bl, 3), _rel(bl, lift.value), lift.verdict(bl),
                 _why("wing_lift_N", lift.verdict(bl), "design", res, bl)])
    claims[:0] = [
        ["the paper's wing, simulated (Sec. V-A numbers)", f"{len(paper.SIMULATION)} numbers",
         f"{n_ref} within {100 * paper.REPRODUCED_WITHIN:g} %",
         "reproduced" if n_ref == len(paper.SIMULATION) else "differs", "9"],
        ["spin rate of the designed wing", f"{paper.SPIN_RATE_RAD_S:g} rad/s",
         f"{get(des, 'yaw_rate_rad_s'):.3f} rad/s" if des is not None else "-",
         paper.simulation("yaw_rate_rad_s").verdict(get(des, "yaw_rate_rad_s")), "9"],
        ["power reduction of the designed wing", f"{100 * paper.simulation('reduction').value:.1f} %",
         f"{100 * get(des, 'reduction'):.1f} %" if des is not None else "-",
         paper.simulation("reduction").verdict(get(des, "reduction")), "9"],
    ]
    within = ", ".join(sorted({f"{100 * q.within:g} %" for q in paper.SIMULATION}))
    headers = ["quantity", "unit", "paper section", "paper", "paper wing, paper aero", "diff", "verdict", "why",
               f"{res.flown_label}", "diff", "verdict", "why"]
    keep = [i for i, h in enumerate(headers) if h != "why" or any(row[i] for row in rows)]
    headers = [headers[i] for i in keep]
    rows = [[row[i] for i in keep] for row in rows]
    return Section("9. This run against the paper", [
        f"Paper: {paper.SIMULATION[0].section} (the paper-sim vehicle: 4 wings, 44 deg cant, XFLR5 polars). "
        f"A number is **reproduced** when a run is within {within} of it (the paper's \"approximately\" "
        "values get the wider band), otherwise it **differs**, and the last column says why. The paper's "
        f"wing flown with the paper's model reproduces {n_ref} of {len(paper.SIMULATION)}; the designed wing "
        f"(`{res.flown_label}`) is a different wing at another spin rate and reproduces {n_des}. "
        f"The paper's power formula: its {paper.simulation('motor_induced_velocity_m_s').value:g} m/s follows from "
        "the total thrust magnitude, not the vertical thrust it names; ours does the same. docs/validation.md "
        "goes through every number of the paper."],
        [Table(headers, rows)])


# ------------------------------------------------------------------------------- 10: optimized

def _optimized(res, files) -> Section:
    """The vehicle-level search beside the chain: every wing on the same vehicle, model and checks."""
    from airfoil_tool.optimize_report import VERIFY_TOLERANCE, compare_rows

    found = res.optimized
    r, b = found.result, found.result.best
    spec = r.spec
    rows = [[c["design"], "yes" if c["feasible"] else "no", c["omega_rad_s"], 100 * c["wing_lift_fraction"],
             c["total_W"], 100 * c["reduction"], c["mass_kg"], c["violations"] or "-"]
            for c in compare_rows(r, found.design_wing)]
    paras = [
        f"Objective `{spec.objective}` at the trim under the `{spec.aero}` model on `{res.vehicle.name}` "
        f"(`[optimize]`): {r.n_evaluations} trims in {r.wall_s:.0f} s, seed {spec.seed}, variables "
        + ", ".join(f"`{n}`" for n in spec.free) + ". Every wing below is trimmed on the same vehicle with the "
        "same checks (spin band, stall margin, Re coverage, motor margins, arm and mass); `design wing` is "
        "this chain's J-designed wing, which the section score picks without looking at the vehicle's "
        "lift-to-torque balance."]
    g = found.grid
    if g is not None:
        paras.append(f"The candidate foils include a grid of {len(g.ratios)} blends of {g.parents[0]} and "
                     f"{g.parents[1]} ({', '.join(f'{100 * x:g} %' for x in g.ratios)} of {g.parents[0]}); "
                     f"{g.computed} of their polars were computed in this run ({g.wall_s:.1f} s), the rest "
                     "came from the polar store.")
    if b.feasible:
        v = b.values
        fi, fo = spec.foils[int(round(v["foil_inner"]))], spec.foils[int(round(v["foil_outer"]))]
        paras.append(
            f"The winner: chord {v['chord_root_m']:.3f} / {v['chord_max_m']:.3f} / {v['chord_tip_m']:.3f} m "
            f"(root / max at {v['r_chord_max']:.2f} of the span / tip), root pitch {v['pitch_root_deg']:.1f} deg with "
            f"{v['twist_deg']:.1f} deg linear and {v['twist_quadratic_deg']:.1f} deg quadratic twist, "
            f"r_root {v['r_root_m']:.3f} m, cant {v['cant_deg']:.1f} deg, {int(round(v['n_wings']))} wings, "
            f"{fi} inboard and {fo} outboard; its files are in `optimized/`.")
        ver = found.verification
        if ver is not None:
            ok = "within" if ver.worst_relative_difference <= VERIFY_TOLERANCE else "OUTSIDE"
            paras.append(f"Flown for 30 s the winner settles at {ver.sim_omega_rad_s:.3f} rad/s, "
                         f"{ver.sim_lift_N:.3f} N of wing lift and {ver.sim_total_W:.2f} W, "
                         f"{100 * ver.worst_relative_difference:.2f} % from its trim ({ok} the "
                         f"{100 * VERIFY_TOLERANCE:g} % tolerance).")
    else:
        paras.append("No candidate met every constraint: " + "; ".join(found.failed_checks) + ".")
    figs = []
    for key, caption in (("optimized_pareto_png", "Lift share against total power of the feasible candidates "
                                                  "(Pareto front)"),
                         ("optimized_convergence_png", "The best score per generation")):
        if key in files:
            figs.append(Figure(files[key], caption))
    return Section("10. Optimized for the vehicle", paras,
                   [Table(["wing", "feasible", "spin [rad/s]", "lift [% W]", "power [W]", "reduction [%]",
                           "mass [kg]", "violated"], rows)], figs)


# ------------------------------------------------------------------------------- print-ready

def _fabrication(res, files) -> Section:
    """The print-ready pieces of ``[fabrication]``: bed, pieces, trailing edge, spar, mass."""
    rep = res.print_job.report
    bed = " x ".join(f"{b:g}" for b in rep["bed_mm"])
    te = rep["trailing_edge"]
    rows = [[p["name"], f"{p['r_range_m'][0]:.3f}..{p['r_range_m'][1]:.3f}", p["volume_mm3"] / 1e3,
             "yes" if p["watertight"] else "NO"] for p in rep["pieces"]]
    m = rep["mass"]
    paras = [f"The designed wing cut to fit a {bed} mm bed ({len(rows)} pieces, each stood on the bed in the "
             f"print frame; {rep['print_frame']}), files in `print/` (one STL per piece, all pieces in "
             "`design.3mf`, everything measured in `design-print.json`).",
             f"Trailing edge thickened to at least {te['min_mm']:g} mm (measured minimum "
             f"{te['measured_min_mm']:.2f} mm; rule: {te['rule']})."]
    sp = rep.get("spar")
    if sp:
        paras.append(f"Spar channel: a {sp['rod_diameter_mm']:g} mm rod in a {sp['hole_diameter_mm']:g} mm "
                     f"channel from r = {sp['from_r_m']:.3f} to {sp['to_r_m']:.3f} m, through every joint, "
                     f"with at least {sp['least_material_mm']:.2f} mm of material around it "
                     f"(least at r = {sp['least_material_at_r_m']:.3f} m).")
    total = m.get("total_kg")
    fv = res.design_vehicle
    if total is not None and fv.mass_without_wings_kg is not None:
        all_w = total * res.n_wings
        flown = abs(fv.wings_mass_kg - all_w) <= 1e-9 * max(all_w, 1e-9)   # the run flew these wings
        paras.append(f"Mass of one printed wing by the mass model (`airfoil_tool.mass`, as these options print "
                     f"it): {1000 * total:.1f} g; {res.n_wings} wings {1000 * all_w:.0f} g. "
                     + (f"The designed vehicle flies them: the vehicle file's mass_without_wings_kg "
                        f"({1000 * fv.mass_without_wings_kg:.0f} g) plus these wings, {1000 * fv.mass_kg:.0f} g, "
                        f"against [checks] max_mass_kg = {1000 * fv.checks.max_mass_kg:.0f} g."
                        if flown else
                        f"The designed vehicle flies {1000 * fv.mass_kg:.0f} g (its airframe plus "
                        f"{1000 * fv.wings_mass_kg:.0f} g of wings by {fv.wings_mass_basis})."))
    elif total is not None:
        all_w = total * res.n_wings
        veh = res.vehicle.mass_kg
        paras.append(f"Mass of one printed wing by the mass model (`airfoil_tool.mass`, as these options print "
                     f"it): {1000 * total:.1f} g; {res.n_wings} wings {1000 * all_w:.0f} g, "
                     + (f"more than the vehicle file's whole mass_kg ({1000 * veh:.0f} g), so the simulated "
                        "vehicle is lighter than one flying these parts would be; a hollow shell "
                        "(`[fabrication] wall_mm`) or vase-mode printing brings them down."
                        if all_w > veh else
                        f"{100 * all_w / veh:.0f} % of the vehicle file's mass_kg ({1000 * veh:.0f} g), "
                        "which is taken as including its wings."))
    sl = res.print_slicing
    if sl is not None:
        mm = f"; the mass model says {1000 * total:.0f} g" if total is not None else ""
        paras.append(f"PrusaSlicer (the shipped profile: 0.2 mm layers, supports where needed) slices the pieces "
                     f"of one wing in {sl['print_time']} of printing with {sl['filament_g']:.0f} g of filament "
                     f"({100 * sl['support_fraction']:.1f} % of it support){mm}.")
        for name, p in sl["pieces"].items():
            rows_by = {r[0]: r for r in rows}
            if name in rows_by:
                rows_by[name] += [p["print_time"], p["filament_g"]]
    head = ["piece", "r [m]", "volume [cm^3]", "watertight"]
    if sl is not None:
        head += ["print time", "filament [g]"]
    return Section("Print-ready wing", paras,
                   [Table(head, rows)], [])
