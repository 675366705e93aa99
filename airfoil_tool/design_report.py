"""The sections of the design report, in the paper's order, from a :class:`DesignResult`.

Candidates -> blend shapes -> polars -> screening -> J* vs Re -> planform table and drawing ->
STL render -> simulation (convergence, lift, power) -> design checks -> this run vs the paper.
Numbers are taken from the result objects, so they are the same as the individual commands print.
Figures are the files of ``files`` (written beside the report); every path shown is relative.
"""

from __future__ import annotations

import math

from pathlib import Path
from typing import Mapping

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


def _count(items) -> dict:
    out: dict = {}
    for x in items:
        out[x] = out.get(x, 0) + 1
    return out


def build_sections(res, files: Mapping[str, Path],
                   sim_figures: Mapping[str, Mapping[str, Path]]) -> list[Section]:
    """The report of ``res`` (a :class:`airfoil_tool.design.DesignResult`).

    ``files`` maps the output keys of :func:`airfoil_tool.design.design_outputs` to the written
    files; ``sim_figures`` maps a simulation run's label to its figures (file stem -> path).
    """
    from airfoil_tool import paper
    from airfoil_tool.ids import foil_key

    cfg = res.config
    out: list[Section] = []

    # 1. candidates
    rows = []
    for fid, f in res.foils.items():
        t, xt = f.max_thickness
        c, xc = f.max_camber
        rows.append([fid, f.name, f.n_points, 100 * t, 100 * xt, 100 * c, 100 * xc, 100 * f.te_gap])
    out.append(Section("1. Candidate airfoils", [
        f"Design file: `{cfg.label}`. The paper's eight candidates (Sec. \"Candidate Airfoils and "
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
        brow.append([n, f"{100 * r:g}% {b['parent_a']} + {100 * (1 - r):g}% {b['parent_b']}",
                     100 * t, 100 * xt, 100 * c, 100 * xc])
    out.append(Section("2. Blended sections", [
        f"Method `{b['method']}` (XFOIL INTE / XFLR5 \"Interpolate foils\": the blend ratio is the weight "
        "of the first parent). Coordinates are in `foils/`."],
        [Table(["blend", "recipe", "max t/c %", "at x/c %", "max camber %", "at x/c %"], brow)],
        [(files["blend_shapes"], "Parents and blends at equal axis scale; dashed: camber lines")]))

    # 3. polars
    from airfoil_tool.ids import foil_key as _k

    pc = cfg["polars"]
    cov = []
    for fid in res.foils:
        prov = [q for q in res.polar_provenance if _k(q.foil) == _k(fid)]
        got = [q for q in prov if q.origin != "failed"]
        if not got:
            cov.append([fid, 0, "-", "-", "-", "-", "-"])
            continue
        n_ok = sum(q.converged for q in got)
        known = [q for q in got if q.attempted is not None]
        tried = sum(q.attempted for q in known) if len(known) == len(got) else None
        origins = ", ".join(f"{o} {n}" for o, n in _count(q.origin for q in prov).items())
        cov.append([fid, len(got), f"{min(q.re for q in got):g}..{max(q.re for q in got):g}", origins, n_ok,
                    "-" if tried is None else tried,
                    "-" if tried is None else f"{100 * n_ok / max(1, tried):.1f}%"])
    backends = sorted({f"{q.identity.backend} {q.identity.backend_version}".strip()
                       for q in res.polar_provenance if q.identity is not None and q.origin != "failed"})
    counts = _count(q.origin for q in res.polar_provenance)
    words = {"bundled": "bundled (`data/polars/`)", "user": "from `[polars] paths`",
             "user-unknown": "from `[polars] paths` without a record of their settings",
             "store": "from the polar store", "computed": "computed in this run (copied into `polars/`)",
             "failed": "failed"}
    out.append(Section("3. Polars", [
        f"One polar per (foil, Re) at Ncrit {pc['ncrit']:g}, alpha {pc['alpha_deg'][0]:g} to "
        f"{pc['alpha_deg'][1]:g} deg in {pc['alpha_deg'][2]:g} deg steps, backend "
        f"{', '.join(backends) or pc['backend']}; a polar is reused only when all its settings and the foil's "
        "geometry equal these: " + "; ".join(f"{n} {words.get(o, o)}" for o, n in counts.items()) + ".",
        "The four-panel comparison below is at the Re group nearest 60 000, with each foil's alpha* marked."],
        [Table(["foil", "polars", "Re range", "from", "converged points", "attempted points", "converged"], cov)],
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
        f"omega = {tt['omega_rad_s']:.4g} rad/s, {res.n_wings} wings (the vehicle's), r = {p['r_root_m']:g} to "
        f"{p['r_tip_m']:g} m, air {res.rho_kg_m3:g} kg/m^3 and {res.mu_Pa_s:g} Pa s (the vehicle's), "
        f"{len(t)} stations (one in {step} shown; all in `wing.csv`). Foil and alpha* per station from the "
        "J-score at the station's Re; pitch = alpha* + phi from the blade-element momentum balance with "
        "Prandtl tip and root loss.",
        f"Totals: BEM thrust {tt['thrust_N']:.3f} N for {res.n_wings} wings "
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
        mine = sim_figures.get(label, {})
        for stem, cap in (("sim_convergence", "yaw rate and altitude"), ("sim_torque", "torque balance"),
                          ("sim_lift", "vertical forces"), ("sim_power", "power budget")):
            if stem in mine:
                figs.append((mine[stem], f"{label}: {cap}"))
    sim = cfg["simulate"]
    out.append(Section("7. Spinning-hover simulation", [
        f"Vehicle `{res.vehicle.name}` ({res.n_wings} wings), {sim['duration_s']:g} s at dt {sim['dt_s']:g} s; steady state = mean of "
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

    def get(r, key):
        if r is None:
            return None
        s = r.steady
        return s["power"].get(key) if key in s["power"] else s.get(key)

    for q in paper.SIMULATION:
        a, d = get(ref, q.key), get(des, q.key)
        rows.append([q.what, q.unit, q.part, q.value, _f(a, 3), _rel(a, q.value), _f(d, 3), _rel(d, q.value)])
    lift = paper.simulation("wing_lift_N")
    rows.append([f"wing lift, planform BEM ({res.n_wings} wings)", lift.unit, lift.part, lift.value, "-", "-",
                 _f(pf.totals["thrust_N"], 3), _rel(pf.totals["thrust_N"], lift.value)])
    out.append(Section("9. This run against the paper", [
        f"Paper: {paper.SIMULATION[0].section} (the paper-sim vehicle: 4 wings, 44 deg cant, XFLR5 polars). "
        "Differences come from "
        f"the polars (ours: section 3, Ncrit {cfg['polars']['ncrit']:g}; the paper's: XFLR5 exports), the paper's "
        "power formula "
        f"(its {paper.simulation('motor_induced_velocity_m_s').value:g} m/s follows from the total thrust "
        "magnitude, not the vertical thrust it names), and, for the "
        "design wing, from pitch built from the induced inflow. See docs/validation.md."],
        [Table(["quantity", "unit", "paper section", "paper", "paper wing + paper aero", "diff",
                "design wing + bemt", "diff"], rows)]))

    tm = res.timings_s
    out.append(Section("Run", [", ".join(f"{k} {v:.2f} s" for k, v in tm.items())
                               + f"; total {sum(tm.values()):.1f} s."]))
    return out
