"""Planform design (airfoil_tool.planform) and the `airfoil planform` command."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from conftest import run_cli
from inproc import invoke

from airfoil_tool import scoring
from airfoil_tool.errors import InputError, collect_warnings
from airfoil_tool.planform import design_planform
from airfoil_tool.polars.model import Polar, PolarSet
from airfoil_tool.rotor import ChordLaw, Rotor
from airfoil_tool.wingtable import WING_COLUMNS, read_wing_table

RHO, MU = 1.225, 1.81e-5


def geo(n_wings=4, r_root_m=0.40, r_tip_m=0.65, chord_law=None, **kw):
    """The planform geometry (the paper's by default)."""
    law = ChordLaw.from_pairs(chord_law) if isinstance(chord_law, list) else chord_law
    return Rotor.from_chord_law(n_wings, r_root_m, r_tip_m, law, **kw)


def synth_polar(name, re, cl0=0.4, a_stall=12.0, cd0=0.012, k=0.02, zero_lift=False):
    a = np.arange(-4.0, 16.01, 0.5)
    cl = cl0 + 0.09 * a - 0.04 * np.maximum(a - a_stall, 0) ** 2
    cd = (cd0 + k * cl ** 2) * (6e4 / re) ** 0.5 + 0.002 * np.maximum(a - a_stall, 0) ** 2
    if zero_lift:
        cl = 0.0 * a
    return Polar(name, re, pd.DataFrame({"alpha_deg": a, "cl": cl, "cd": cd, "cpmin": -0.5 - 0.9 * np.abs(cl)}))


RES = (2e4, 4e4, 6e4, 8e4, 1e5, 1.2e5)


@pytest.fixture(scope="module")
def ps():
    pols = []
    for re in RES:
        pols.append(synth_polar("SD7037", re, cl0=0.35, cd0=0.009 * (1 + 2e4 / re)))
        pols.append(synth_polar("Franky", re, cl0=0.7, cd0=0.02 * (4e4 / re) ** 1.5, a_stall=10.0))
    return PolarSet(pols)


def test_golden_v_re_chord_law_and_pitch_follow_their_formulas(ps):
    pf = design_planform(ps, 9.27)
    t = pf.table
    r = np.array([0.40, 0.45, 0.50, 0.55, 0.60, 0.65])
    np.testing.assert_allclose(t["r_m"], r, atol=1e-12)
    np.testing.assert_array_equal(t["V_m_s"], 9.27 * t["r_m"])
    np.testing.assert_array_equal(t["Re"], RHO * t["V_m_s"] * t["chord_m"] / MU)
    # the paper's chord law at its nodes, linear in between
    np.testing.assert_allclose(t["chord_m"], [0.10, 0.19, 0.285, 0.27, 0.255, 0.24], rtol=1e-12)
    free = ~t["twist_limited"]
    assert free.sum() >= 3  # only the loss-dominated end stations may be limited
    np.testing.assert_allclose((t["pitch_deg"] - t["alpha_deg"])[free], t["phi_deg"][free], atol=1e-12)
    np.testing.assert_allclose(np.tan(np.radians(t["phi_deg"])) * t["V_m_s"], t["v_i_m_s"], rtol=1e-9)
    q = 0.5 * RHO * t["V_m_s"] ** 2 * t["chord_m"]
    np.testing.assert_allclose(t["lift_N_per_m"], q * t["cl"], rtol=1e-12)
    np.testing.assert_allclose(t["drag_N_per_m"], q * t["cd"], rtol=1e-12)
    np.testing.assert_allclose(t["cl_cd"], t["cl"] / t["cd"], rtol=1e-12)
    assert list(t.columns[: len(WING_COLUMNS)]) == WING_COLUMNS


def test_golden_foil_and_alpha_are_the_j_optimum_at_each_re(ps):
    pf = design_planform(ps, 8.0, geo(n_stations=7))
    for row in pf.table.records():
        best = scoring.score_at_re(ps, row["Re"]).best.row(0)
        assert row["foil"] == best["foil"] and row["alpha_deg"] == best["alpha_deg"]
        assert row["cl"] == pytest.approx(ps.at(row["foil"], row["Re"], row["alpha_deg"], "cl"), rel=1e-9)
        assert row["cd"] == pytest.approx(ps.at(row["foil"], row["Re"], row["alpha_deg"], "cd"), rel=1e-9)
    # with these polars the low-Re root prefers SD7037 and the outer wing Franky (paper's pattern)
    assert pf.table["foil"][0] == "SD7037" and pf.table["foil"][-1] == "Franky"


def test_invariant_momentum_equals_blade_element_at_every_station(ps):
    pf = design_planform(ps, 9.27, geo(n_stations=30))
    t = pf.table
    phi = np.radians(t["phi_deg"])
    mom = 4 * np.pi * RHO * t["r_m"] * t["F"] * t["v_i_m_s"] ** 2
    W2 = t["V_m_s"] ** 2 + t["v_i_m_s"] ** 2
    be = 4 * 0.5 * RHO * W2 * t["chord_m"] * (t["cl"] * np.cos(phi) - t["cd"] * np.sin(phi))
    np.testing.assert_allclose(mom, be, rtol=1e-6)
    assert np.all((t["F"] > 0) & (t["F"] <= 1))
    # totals: annulus sums of the per-station terms
    tot = pf.totals
    assert tot["thrust_N"] == pytest.approx(np.sum(mom * t["dr_m"]), rel=1e-6)
    assert tot["thrust_N"] == pytest.approx(4 * tot["thrust_N_per_wing"])
    assert tot["lift_paper_N_per_wing"] == pytest.approx(np.sum(t["lift_N_per_m"] * t["dr_m"]), rel=1e-12)
    assert tot["lift_paper_N"] == pytest.approx(4 * tot["lift_paper_N_per_wing"])
    assert tot["power_W"] == pytest.approx(tot["drag_torque_Nm"] * 9.27)
    assert np.sum(t["dr_m"]) == pytest.approx(0.25)
    assert 0 < tot["mean_v_i_m_s"] < t["v_i_m_s"].max()


def test_invariant_zero_lift_polars_give_no_inflow_and_pitch_equals_alpha():
    zps = PolarSet([synth_polar("Flat", re, zero_lift=True) for re in RES])
    with collect_warnings():
        pf = design_planform(zps, 9.27)
    np.testing.assert_array_equal(pf.table["v_i_m_s"], 0.0)
    np.testing.assert_array_equal(pf.table["pitch_deg"], pf.table["alpha_deg"])
    assert pf.totals["thrust_N"] == pytest.approx(0.0, abs=1e-12)


def test_golden_fixed_foil_custom_chord_and_stations(ps):
    law = ChordLaw.parse("0.40:0.20,0.65:0.20")
    pf = design_planform(ps, 10.0, geo(stations_m=[0.42, 0.5, 0.6], chord_law=law), foil="franky")
    assert set(pf.table["foil"]) == {"Franky"}
    np.testing.assert_array_equal(pf.table["chord_m"], 0.2)
    assert pf.inputs["fixed_foil"] == "Franky"
    assert pf.totals["wing_area_m2"] == pytest.approx(0.2 * 0.25)


def test_robust_re_outside_coverage_warns_once_with_the_stations(ps):
    with collect_warnings() as w:
        pf = design_planform(ps, 3.0)  # Re ~ 8e3 at the root, below 2e4
    msgs = [m for m in w if "outside the polar coverage" in m]
    assert len(msgs) == 2 and "0.4" in msgs[0]
    assert pf.warnings


@pytest.mark.parametrize("omega,geo_kw,kw,field,what", [
    (0.0, {}, {}, "omega_rad_s", "> 0"),
    (-1.0, {}, {}, "omega_rad_s", "> 0"),
    (9.0, dict(r_tip_m=0.40), {}, "r_tip_m", "greater than the root"),
    (9.0, dict(chord_law=[(0.4, 0.1), (0.65, -0.1)]), {}, "chord_law", "> 0"),
    (9.0, dict(r_root_m=0.30), {}, "chord_law", "outside the chord law"),
    (9.0, dict(stations_m=[0.7]), {}, "stations_m", "outside the wing"),
    (9.0, dict(n_wings=0), {}, "n_wings", ">= 1"),
    (9.0, {}, dict(foil="nosuch"), "foil", "unknown foil"),
])
def test_robust_bad_input_is_one_line_error_naming_the_field(ps, omega, geo_kw, kw, field, what):
    with pytest.raises(InputError) as e:
        design_planform(ps, omega, geo(**geo_kw), **kw)
    assert e.value.field == field and e.value.option is None
    assert what in str(e.value) and "\n" not in str(e.value) and "--" not in str(e.value)


# ----------------------------------------------------------------------------------------- CLI

@pytest.fixture(scope="module")
def polar_dir(tmp_path_factory, ps):
    from airfoil_tool.polars.formats import write_xflr5, xflr5_filename

    d = tmp_path_factory.mktemp("polars")
    for p in ps.polars:
        write_xflr5(p, d / xflr5_filename(p))
    return d


@pytest.mark.slow
def test_e2e_planform_exports_a_table_simulate_can_read(tmp_path, polar_dir):
    out = tmp_path / "w"
    r = run_cli("planform", "--omega", "9.27", "--polars", polar_dir, "--export", "csv,json",
                "--export", "stl", "--export", "png", "--winglet", "0.05", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "pitch_deg" in r.stdout and "BEM thrust" in r.stdout
    df = read_wing_table(f"{out}.csv")
    assert list(df.columns[: len(WING_COLUMNS)]) == WING_COLUMNS and len(df) == 6
    doc = json.loads((tmp_path / "w.json").read_text())
    assert set(doc) >= {"inputs", "totals", "table", "warnings"}
    assert doc["inputs"]["omega_rad_s"] == 9.27 and doc["inputs"]["n_wings"] == 4
    assert doc["table"][0]["pitch_deg"] == pytest.approx(df["pitch_deg"].iloc[0])
    trimesh = pytest.importorskip("trimesh")
    m = trimesh.load(tmp_path / "w.stl")
    assert m.is_watertight and m.is_winding_consistent
    assert (tmp_path / "w.stl").read_bytes()[:80].find(b"units: mm") >= 0
    assert (tmp_path / "w.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # never overwrite without --force
    r2 = run_cli("planform", "--omega", "9.27", "--polars", polar_dir, "--export", "csv", "--out", out)
    assert r2.returncode == 2 and "exists" in r2.stderr


@pytest.mark.slow
def test_e2e_json_output_and_rotor_mesh(tmp_path, polar_dir):
    r = invoke("planform", "--omega", "8", "--polars", polar_dir, "--n-stations", "11", "--json",
               "--export", "obj", "--rotor", "--units", "M", "--out", tmp_path / "rot")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert len(doc["table"]) == 11 and doc["mesh"]["units"] == "m"
    assert (tmp_path / "rot.obj").exists()


@pytest.mark.parametrize("args,needle", [
    (["--omega", "0"], "--omega"),
    (["--omega", "9", "--r-tip", "0.3"], "--r-tip"),
    (["--omega", "9", "--chord", "0.4:0.1,0.65:0"], "--chord"),
    (["--omega", "9", "--stations", "0.38,0.5", "--r-root", "0.35"], "chord law"),
    (["--omega", "9", "--foil", "nosuch"], "nosuch"),
    (["--omega", "9", "--export", "xyz"], "--export"),
    (["--omega", "9", "--winglet", "0.05"], "mesh export"),
    (["--omega", "9", "--wings", "0"], "--wings"),
    (["--omega", "9", "--rho", "0"], "--rho"),
    (["--omega", "9", "--stations", "0.5,0.5"], "--stations"),
])
def test_robust_cli_bad_input_exit_2_one_line_no_file(tmp_path, polar_dir, args, needle):
    r = invoke("planform", *args, "--polars", polar_dir, "--out", tmp_path / "x",
               *([] if "--export" in args else ["--export", "csv"]))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_invariant_twist_limit_holds_the_inflow_of_the_nearest_healthy_station(ps):
    # without the limit pitch = alpha* + phi everywhere (the pure BEM design)
    raw = design_planform(ps, 9.27, geo(n_stations=11), twist_limit_F=None).table
    np.testing.assert_allclose(raw["pitch_deg"] - raw["alpha_deg"], raw["phi_deg"], atol=1e-12)
    assert not raw["twist_limited"].any()
    lim = design_planform(ps, 9.27, geo(n_stations=11), twist_limit_F=0.5).table
    F = lim["F"]
    bad = F < 0.5 * F.max()
    assert bad.any() and (lim["twist_limited"] == bad).all()
    twist = lim["pitch_deg"] - lim["alpha_deg"]
    phi = lim["phi_deg"]
    ok = np.flatnonzero(~bad)
    # limited end stations take the inflow angle of the nearest healthy one
    for i in np.flatnonzero(bad):
        j = ok[np.argmin(np.abs(ok - i))]
        assert twist[i] == pytest.approx(phi[j])
    np.testing.assert_allclose(twist[~bad], phi[~bad], atol=1e-12)


def test_e2e_twist_limit_option_switches_the_limit():
    on = json.loads(invoke("planform", "--omega", "9.27", "--json").stdout)["table"]
    off = json.loads(invoke("planform", "--omega", "9.27", "--json", "--twist-limit", "0").stdout)["table"]
    assert any(r["twist_limited"] for r in on) and not any(r["twist_limited"] for r in off)
    for r in off:  # no limit: pitch = alpha* + phi at every station
        assert r["pitch_deg"] == pytest.approx(r["alpha_deg"] + r["phi_deg"], abs=1e-9)


@pytest.mark.slow
def test_e2e_print_ready_pieces_fit_the_bed_and_are_watertight(tmp_path):
    import trimesh

    r = invoke("planform", "--omega", "9.27", "--print", "--spar", "3", "--bed", "250x210x210",
               "-o", str(tmp_path / "w"))
    assert r.returncode == 0, r.stderr
    pieces = sorted(tmp_path.glob("w-wing-*.stl"))
    assert len(pieces) >= 2 and (tmp_path / "w.3mf").exists() and (tmp_path / "w-print.json").exists()
    for p in pieces:
        m = trimesh.load(p)
        assert m.is_watertight and m.body_count == 1
        ext = np.sort(m.bounds[1] - m.bounds[0])
        assert np.all(ext <= np.sort([250.0, 210.0, 210.0]) + 1e-6)
    again = invoke("planform", "--omega", "9.27", "--print", "-o", str(tmp_path / "w"))
    assert again.returncode == 2 and "exists" in again.stderr


def test_invariant_candidate_order_does_not_change_the_designed_sections(ps):
    with collect_warnings():
        a = design_planform(ps, 9.27, foils=["SD7037", "Franky"])
        b = design_planform(ps, 9.27, foils=["Franky", "SD7037"])
    for col in ("foil", "alpha_deg", "J", "pitch_deg", "cl"):
        assert list(a.table[col]) == list(b.table[col]), col
    assert set(a.table["foil"]) == {"SD7037", "Franky"}  # both foils win somewhere on this span


def test_invariant_swirl_keeps_the_designed_pitch_and_lowers_the_loads_as_the_bem_with_swirl_does(ps):
    from airfoil_tool.bem import solve_hover
    from airfoil_tool.polars.section import SectionPolars
    from airfoil_tool.rotor import Air

    with collect_warnings():
        plain = design_planform(ps, 9.27)
        swirl = design_planform(ps, 9.27, swirl=True)
    # in hover the swirl-free balance sets phi, so the sections and their pitch are the same wing
    assert plain.table[WING_COLUMNS].equals(swirl.table[WING_COLUMNS])
    assert swirl.totals["thrust_N"] < 0.9 * plain.totals["thrust_N"]
    assert swirl.inputs["swirl"] is True and plain.inputs["swirl"] is False
    # the as-built loads are a pitch-held BEM with swirl of the built rotor (a second solve)
    rot = swirl.rotor
    ref = solve_hover(rot, Air(), SectionPolars(ps, rot.foil), 9.27, re_speed="omega_r", swirl=True)
    assert swirl.totals["as_built"]["thrust_N"] == pytest.approx(ref.thrust_N, rel=1e-6)
