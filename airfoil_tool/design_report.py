"""The sections of the design report, in the paper's order, from a :class:`DesignResult`.

Candidates -> blend shapes -> polars -> screening -> J* vs Re -> planform table and drawing ->
STL render -> simulation (convergence, lift, power) -> design checks -> this run vs the paper.
Numbers are taken from the result objects, so they are the same as the individual commands print.
"""

from __future__ import annotations

import math

from airfoil_tool.report import Section, Table


def _f(x, nd=3):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return x
    return x if not math.isfinite(x) else round(x, nd)


def _rel(a, b):
    try:
        return f"{100.0 * (float(a) - float(b)) / float(b):+.1f}%"
    except (TypeError, ValueError, ZeroDivisionError):
        return "-"


def build_sections(res) -> list[Section]:
    from airfoil_tool.design import PAPER_FRANKY, PAPER_SIM
    from airfoil_tool.ids import foil_key

    cfg = res.config
    out: list[Section] = []
    files = res.files

    # 1. candidates
    rows = []
    for fid, f in res.foils.items():
        t, xt = f.max_thickness
        c, xc = f.max_camber
        rows.append([fid, f.name, f.n_points, 100 * t, 100 * xt, 100 * c, 100 * xc, 100 * f.te_gap])
    out.append(Section("1. Candidate airfoils", [
        f"Design file: `{cfg.source}`. The paper's eight candidates (Sec. \"Candidate Airfoils and "
        "Screening Procedure\") and the blends of this design."],
        [Table(["foil", "name line", "points", "max t/c %", "at x/c %", "max camber %", "at x/c %",
                "TE gap %c"], rows)]))

    # 2. blends
    b = cfg["blend"]
    brow = []
    for n, r in zip(b["names"], b["ratios"]):
        f = res.foils.get(n) or next(v for k, v in res.foils.items() if foil_key(k) == foil_key(n))
        t, xt = f.max_thickness
        c, xc = f.max_camber
        ref = PAPER_FRANKY.get(n, (None,) * 4)
        brow.append([n, f"{100 * r:g}% {b['parent_a']} + {100 * (1 - r):g}% {b['parent_b']}",
                     100 * t, 100 * xt, 100 * c, 100 * xc,
                     "-" if ref[0] is None else f"{100 * ref[0]:.1f}% / {100 * ref[2]:.1f}%"])
    out.append(Section("2. Blended sections", [
        f"Method `{b['method']}` (XFOIL INTE / XFLR5 \"Interpolate foils\": the blend ratio is the weight "
        "of the first parent). Coordinates are in `foils/`."],
        [Table(["blend", "recipe", "max t/c %", "at x/c %", "max camber %", "at x/c %",
                "issue's expectation t/c / camber"], brow)],
        [(files["blend_shapes"], "Parents and blends at equal axis scale; dashed: camber lines")]))

    # 3. polars
    from airfoil_tool.ids import foil_key as _k

    cov = []
    for fid in res.foils:
        pols = [q for q in res.polarset.polars if q.key == _k(fid) and q.polar_type in (1, 2) and not q.empty]
        if not pols:
            cov.append([fid, 0, "-", "-", "-", "-"])
            continue
        n_ok = sum(len(q.data) for q in pols)
        n_bad = sum(q.n_failed for q in pols)
        cov.append([fid, len(pols), f"{min(q.re for q in pols):g}..{max(q.re for q in pols):g}", n_ok, n_bad,
                    f"{100 * n_ok / max(1, n_ok + n_bad):.1f}%"])
    out.append(Section("3. Polars", [
        "Polars: bundled `data/polars/` (XFOIL 6.99, Ncrit 9, XFLR5 format)"
        + (f"; {len(res.polar_runs)} polars computed in this run into `polars/`." if res.polar_runs
           else "; every (foil, Re) of the envelope was already present, none computed."),
        "The four-panel comparison below is at the Re group nearest 60 000, with each foil's alpha* marked."],
        [Table(["foil", "polars", "Re range", "converged points", "non-converged", "converged"], cov)],
        [(files["polar_comparison"], "Cl-alpha, Cl/Cd-alpha, Cpmin-alpha and Cl-Cd with alpha* marked")]))

    # 4. screening
    scr = res.screen
    sc = cfg["screen"]
    out.append(Section("4. Screening by Cl/Cd", [
        f"Envelope: Re {sc['re_min']:g} to {sc['re_max']:g}, alpha {sc['alpha_min_deg']:g} to "
        f"{sc['alpha_max_deg']:g} deg, Cl >= {sc['min_cl']:g}; the best {sc['keep']} are kept"
        + (f", plus {', '.join(sc['always_keep'])}" if sc["always_keep"] else "") + ". "
        f"Shortlist: **{', '.join(res.shortlist)}**."],
        [Table(["rank", "foil", "mean max Cl/Cd", "worst", "peak", "alpha at peak deg", "Re at peak", "kept"],
               [[r.rank, r.foil, r.cl_cd_mean, r.cl_cd_min, r.cl_cd_peak, r.alpha_peak_deg, r.re_peak, r.kept]
                for r in scr.itertuples(index=False)])]))

    # 5. J-score
    opt = res.scores[0].options
    rows = []
    for a, bb in zip(res.scores, res.scores_other):
        ba, bo = a.best.iloc[0], bb.best.iloc[0]
        rows.append([int(a.re), ba.foil, ba.alpha_deg, ba.J, bo.foil, bo.alpha_deg])
    out.append(Section("5. J-score per Reynolds number", [
        f"{opt.header()}. Each term is normalized within its Re group (all shortlisted foils and angles); "
        "alpha* maximizes J for each foil. The paper reports SD7037 best up to Re 6.0e4 and Franky above. "
        "The other Cp,min sense is shown for comparison (see docs/scoring.md for why there are two)."],
        [Table(["Re", f"winner ({opt.cpmin})", "alpha* deg", "J*",
                f"winner ({res.scores_other[0].options.cpmin})", "alpha* deg"], rows)],
        [(files["score_plot"], f"J* against Re, Cp,min {opt.cpmin}"),
         (files["score_plot_other"], f"J* against Re, Cp,min {res.scores_other[0].options.cpmin}")]))

    # 6. planform
    pf = res.planform
    t = pf.table
    p = cfg["planform"]
    cols = ["r_m", "V_m_s", "Re", "foil", "alpha_deg", "phi_deg", "pitch_deg", "chord_m", "cl", "cd", "cl_cd",
            "lift_N_per_m"]
    step = max(1, len(t) // 10)
    sel = t.iloc[::step]
    if sel.index[-1] != t.index[-1]:
        import pandas as pd

        sel = pd.concat([sel, t.iloc[[-1]]])
    tt = pf.totals
    out.append(Section("6. Wing planform", [
        f"omega = {tt['omega_rad_s']:.4g} rad/s, {p['wings']} wings, r = {p['r_root_m']:g} to {p['r_tip_m']:g} m, "
        f"{len(t)} stations (one in {step} shown; all in `wing.csv`). Foil and alpha* per station from the "
        "J-score at the station's Re; pitch = alpha* + phi from the blade-element momentum balance with "
        "Prandtl tip and root loss.",
        f"Totals: BEM thrust {tt['thrust_N']:.3f} N for {p['wings']} wings "
        f"(paper's formula 0.5 rho V^2 c Cl without inflow: {tt['lift_paper_N']:.3f} N), drag torque "
        f"{tt['drag_torque_Nm']:.3f} N m, aerodynamic power {tt['power_W']:.2f} W, mean v_i "
        f"{tt['mean_v_i_m_s']:.3f} m/s."
        + (f" As built (pitch held; the {int(t['twist_limited'].sum())} twist-limited end stations fly below "
           f"alpha*): thrust {tt['as_built']['thrust_N']:.3f} N, drag torque "
           f"{tt['as_built']['drag_torque_Nm']:.3f} N m, power {tt['as_built']['power_W']:.2f} W."
           if tt.get("as_built") and t["twist_limited"].any() else "")]
        + ([f"Spin matched: the wing was redesigned at the spin rate the vehicle reaches with it "
            f"({len(res.spin_history)} passes: "
            + ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in res.spin_history)
            + f" rad/s); the table is the design at {tt['omega_rad_s']:.3f} rad/s."] if res.spin_history else []),
        [Table(cols, [[_f(getattr(r, c), 4) if c != "foil" else r.foil for c in cols]
                      for r in sel.itertuples(index=False)])],
        [(files["wing_png"], "Planform (mm) and pitch/alpha against r")]
        + ([(files["wing_render"], f"STL loft ({p['units']}), wing.stl")] if "wing_render" in files else [])))

    # 7. simulation
    rows = []
    for label, r in res.sims.items():
        s = r.steady
        pw = s["power"]
        rows.append([label, s["yaw_rate_rad_s"], s["altitude_m"], s["wing_lift_N"], 100 * s["wing_lift_fraction"],
                     s["motor_thrust_vertical_N"], s["motor_yaw_torque_Nm"], s["wing_drag_torque_Nm"],
                     pw["total_W"], pw["baseline_W"], 100 * pw["reduction"]])
    figs = []
    for label in res.sims:
        tag = label.replace(",", "").replace(" ", "_")
        for stem, cap in (("sim_convergence", "yaw rate and altitude"), ("sim_torque", "torque balance"),
                          ("sim_lift", "vertical forces"), ("sim_power", "power budget")):
            k = f"sim_{tag}_{stem}"
            if k in files:
                figs.append((files[k], f"{label}: {cap}"))
    sim = cfg["simulate"]
    out.append(Section("7. Spinning-hover simulation", [
        f"Vehicle `{sim['vehicle']}`, {sim['duration_s']:g} s at dt {sim['dt_s']:g} s; steady state = mean of "
        "the last 15% of the run. `paper` aero holds each element at the table's alpha (the paper's model); "
        "`bemt` solves the inflow per element and flies the built pitch. The last row flies the paper's own "
        "wing table with the paper's model (the reproduction)."],
        [Table(["run", "yaw rad/s", "altitude m", "wing lift N", "lift %W", "motor vert N", "motor torque N m",
                "wing torque N m", "power W", "baseline W", "reduction %"], rows)], figs))

    # 8. checks
    rows = []
    for label, r in res.sims.items():
        for c in r.checks:
            rows.append([label, c["name"], "pass" if c["ok"] else "FAIL", _f(c.get("value"), 4), c.get("limit")])
    failed = res.failed_checks
    out.append(Section("8. Design checks", [
        "All design checks pass." if not failed else f"**Failed:** {'; '.join(failed)} (exit status 1). "
        "Checks on the paper-wing reproduction are reported but do not decide the exit status."],
        [Table(["run", "check", "result", "value", "limit"], rows)]))

    # 9. vs paper
    ref = res.sims.get("paper wing, paper aero")
    des = next((r for k, r in res.sims.items() if k.startswith("design") and "bemt" in k), None)
    rows = []
    for key, val in PAPER_SIM.items():
        def get(r):
            if r is None:
                return None
            s = r.steady
            return s["power"].get(key) if key in s["power"] else s.get(key)
        a, d = get(ref), get(des)
        rows.append([key, val, _f(a, 3), _rel(a, val), _f(d, 3), _rel(d, val)])
    rows.append(["wing lift, planform BEM (N)", 5.27, "-", "-", _f(pf.totals["thrust_N"], 3),
                 _rel(pf.totals["thrust_N"], 5.27)])
    out.append(Section("9. This run against the paper", [
        "Paper: Sec. \"MuJoCo Simulation\" (paper-sim vehicle, 44 deg cant, XFLR5 polars). Differences come from "
        "the polars (ours: repaneled XFOIL 6.99, Ncrit 9; the paper's: XFLR5 exports), the paper's power formula "
        "(its 6.82 m/s follows from the total thrust magnitude, not the vertical thrust it names), and, for the "
        "design wing, from pitch built from the induced inflow. See docs/validation.md."],
        [Table(["quantity", "paper", "paper wing + paper aero", "diff", "design wing + bemt", "diff"], rows)]))

    tm = res.timings_s
    out.append(Section("Run", [", ".join(f"{k} {v:.2f} s" for k, v in tm.items())
                               + f"; total {sum(tm.values()):.1f} s."]))
    return out
