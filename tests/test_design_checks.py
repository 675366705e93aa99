"""Design-point checks (flown design against its design point) and the spin-matching loop.

The checks run on hand-built planform tables and steady states whose differences are written in
the test; the loop runs on analytic spin maps (flown spin as a function of the design spin) whose
fixed point, or jump, is known.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from airfoil_tool import design as D
from airfoil_tool.design_checks import SpinMatch, SpinPass, Tolerances, design_point_checks
from airfoil_tool.errors import AirfoilWarning

REPO = Path(__file__).resolve().parents[1]


def planform(omega=7.6, thrust=4.6, as_built=4.3, alpha=(5.5, 7.0, 10.0, 11.0),
             built=(5.5, 7.0, 10.0, 11.0), limited=(False, False, False, False)):
    t = pd.DataFrame({"r_m": np.linspace(0.40, 0.65, len(alpha)), "alpha_deg": alpha,
                      "alpha_built_deg": built, "twist_limited": limited})
    totals = {"omega_rad_s": omega, "thrust_N": thrust,
              "as_built": None if as_built is None else {"thrust_N": as_built}}
    return SimpleNamespace(table=t, totals=totals)


def steady(spin, lift):
    return {"yaw_rate_rad_s": spin, "wing_lift_N": lift}


def by_name(checks):
    return {c.name: c for c in checks}


# ---------------------------------------------------------------------------- the checks

def test_golden_open_chain_fails_the_spin_and_lift_checks_with_their_numbers():
    # the paper's open chain: a wing designed at 9.27 rad/s (7.005 N as built) flies at 7.314 rad/s, 4.274 N
    c = by_name(design_point_checks(planform(9.27, 7.53, 7.005), steady(7.314, 4.274), Tolerances(),
                                    open_chain_hint=" (open chain)"))
    spin, lift = c["design_spin"], c["design_lift"]
    assert spin.value == pytest.approx((7.314 - 9.27) / 9.27, rel=1e-12) and not spin.ok
    assert spin.limit == 0.02 and spin.key == "[checks] spin_tolerance"
    assert "7.314 rad/s" in spin.text and "9.270 rad/s" in spin.text and "-21.1 %" in spin.text
    assert "never flown there" in spin.text and spin.text.endswith("(open chain)")
    assert lift.value == pytest.approx((4.274 - 7.005) / 7.005, rel=1e-12) and not lift.ok
    # why: the spin differs by -21.1 %, so the lift by (1 - 0.211)^2 - 1 = -37.7 %
    assert "-37.7 % in lift" in lift.text
    assert "spin_match" not in c        # the loop did not run


@pytest.mark.parametrize("rel, ok", [(0.0199, True), (-0.0199, True), (0.0201, False), (-0.0201, False)])
def test_golden_spin_check_passes_inside_its_tolerance_only(rel, ok):
    c = by_name(design_point_checks(planform(8.0), steady(8.0 * (1 + rel), 4.3), Tolerances(spin=0.02)))
    assert c["design_spin"].ok is ok and c["design_spin"].value == pytest.approx(rel, rel=1e-9)


def test_golden_lift_check_compares_with_the_as_built_lift_not_the_alpha_held_thrust():
    c = by_name(design_point_checks(planform(thrust=4.6, as_built=4.3), steady(7.6, 4.33), Tolerances(lift=0.05)))
    assert c["design_lift"].value == pytest.approx(0.03 / 4.3, rel=1e-12) and c["design_lift"].ok
    # no twist-limited station: the as-built thrust is the design thrust
    c = by_name(design_point_checks(planform(thrust=4.6, as_built=None), steady(7.6, 4.33), Tolerances(lift=0.05)))
    assert c["design_lift"].value == pytest.approx(-0.27 / 4.6, rel=1e-12) and not c["design_lift"].ok
    assert "nearly the design spin rate" in c["design_lift"].text


def test_invariant_alpha_check_leaves_twist_limited_stations_out_unless_asked():
    pf = planform(alpha=(5.5, 7.0, 10.0, 11.0), built=(5.4, 6.7, 10.0, 0.0), limited=(False, False, False, True))
    c = by_name(design_point_checks(pf, steady(7.6, 4.3), Tolerances(alpha_deg=0.5)))["design_alpha"]
    assert c.value == pytest.approx(0.3, abs=1e-12) and c.ok and c.unit == "deg"
    assert "3 stations that hold alpha*" in c.text and "1 twist-limited stations (r = 0.65 m)" in c.text
    assert "11.0 deg below alpha*" in c.text
    c = by_name(design_point_checks(pf, steady(7.6, 4.3), Tolerances(alpha_deg=0.5, alpha_twist_limited=True)))
    a = c["design_alpha"]
    assert a.value == pytest.approx(11.0) and not a.ok
    assert "the worst is r = 0.65 m: designed for 11.00 deg, meets 0.00 deg" in a.text


def test_robust_a_wing_without_an_as_built_solution_fails_the_alpha_check():
    pf = planform(built=(np.nan,) * 4)
    a = by_name(design_point_checks(pf, steady(7.6, 4.3), Tolerances()))["design_alpha"]
    assert not a.ok and "no as-built solution" in a.text


def test_invariant_tolerances_come_from_the_design_files_checks_section():
    from airfoil_tool.designcfg import validate

    checks = validate({"checks": {"spin_tolerance": 0.05, "alpha_twist_limited": True}})["checks"]
    t = Tolerances.from_config(checks)
    assert (t.spin, t.lift, t.alpha_deg, t.alpha_twist_limited) == (0.05, 0.05, 0.5, True)


# ------------------------------------------------------------------------- the spin loop

def _loop(spin_map, omega0=9.27, **kw):
    """Run the loop on ``spin_map`` (reached spin of a design at omega), each pass flown: returns
    (kept pf, its flight, SpinMatch, every design rate flown)."""
    flown = []

    def build(om):
        return SimpleNamespace(table=("table", om))

    def reach(table):
        flown.append(table[1])
        return D.Reached(spin_map(table[1]), "flight", "", SimpleNamespace(design=table[1]))

    lines = []
    pf, sim, m = D._match_spin(build, omega0, reach, lines.append, **kw)
    return pf, sim, m, flown, lines


def test_golden_spin_loop_converges_to_the_fixed_point_of_a_contracting_map():
    # f(w) = 7.6 - 0.5 (w - 7.6): fixed point 7.6; the relaxed step shrinks the error x0.25 per pass
    pf, sim, m, flown, lines = _loop(lambda w: 7.6 - 0.5 * (w - 7.6))
    assert m.status == "converged" and m.converged
    assert abs(m.kept_pass.residual_rad_s) <= 0.01
    assert m.kept_pass.design_omega_rad_s == pytest.approx(7.6, abs=0.01 / 1.5)
    # the wing kept is the one of the kept pass, and the flight returned is that wing's
    assert pf.table[1] == m.kept_pass.design_omega_rad_s == sim.design == flown[m.kept]
    assert len(m.passes) == 5 and "converged in 5 passes" in lines[-1]


def test_golden_spin_loop_brackets_a_steep_map_and_lands_on_its_root():
    # f(w) = 7.6 - 3 (w - 7.6): the relaxed step overshoots (g changes sign), then false position
    # on the bracket is exact for a linear map
    pf, sim, m, flown, _ = _loop(lambda w: 7.6 - 3.0 * (w - 7.6))
    assert m.status == "converged"
    assert m.kept_pass.design_omega_rad_s == pytest.approx(7.6, abs=1e-6)
    assert len(m.passes) <= 4


def test_golden_spin_loop_stops_on_a_jump_and_keeps_the_better_design():
    # a foil change at 7.62 rad/s: below it the wing flies 0.04 rad/s faster than designed, above it
    # 0.03 rad/s slower, so no design flies at its own rate (the plain loop would alternate)
    pf, sim, m, flown, lines = _loop(lambda w: w + 0.04 if w < 7.62 else w - 0.03, omega0=7.66)
    assert m.status == "cycle" and m.converged
    k, o = m.kept_pass, m.passes[m.partner]
    assert k.residual_rad_s == pytest.approx(-0.03) and o.residual_rad_s == pytest.approx(0.04)
    assert abs(k.design_omega_rad_s - o.design_omega_rad_s) <= 0.01
    assert k.design_omega_rad_s >= 7.62 > o.design_omega_rad_s
    assert pf.table[1] == k.design_omega_rad_s == sim.design
    text = lines[-1]
    assert "stopped on a cycle" in text and "kept the better of the two" in text
    assert f"designed at {k.design_omega_rad_s:.3f} rad/s" in text


def test_robust_spin_loop_that_cannot_converge_warns_and_says_so():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pf, sim, m, flown, _ = _loop(lambda w: w + 1.0, max_passes=5)
    assert m.status == "not converged" and not m.converged and len(m.passes) == 5
    assert any(issubclass(w.category, AirfoilWarning) and "did not converge in 5 passes" in str(w.message)
               for w in caught)
    c = by_name(design_point_checks(planform(), steady(7.6, 4.3), Tolerances(), m))["spin_match"]
    assert not c.ok and c.value == 5 and c.limit == 5


def test_invariant_spin_loop_reports_the_warnings_of_the_wing_it_keeps_once():
    from airfoil_tool.errors import warn

    def build(om):
        warn(f"station note of the wing designed at {om:.4f} rad/s")
        warn("a note every wing has")
        return SimpleNamespace(table=("table", om))

    def reach(table):
        warn(f"flight note at {table[1]:.4f} rad/s")
        om = table[1]
        return D.Reached(7.6 - 0.5 * (om - 7.6), "flight", "", SimpleNamespace(design=om))

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pf, sim, m = D._match_spin(build, 9.27, reach, lambda line: None)
    notes = [str(w.message) for w in caught if issubclass(w.category, AirfoilWarning)]
    kept = f"{m.kept_pass.design_omega_rad_s:.4f}"
    assert len(m.passes) > 2
    assert notes == [f"station note of the wing designed at {kept} rad/s", "a note every wing has",
                     f"flight note at {kept} rad/s"]


def test_invariant_spin_match_describes_the_pass_it_keeps():
    m = SpinMatch((SpinPass(9.27, 7.31, "flight"), SpinPass(8.29, 7.30, "flight"), SpinPass(7.61, 7.609, "flight")),
                  2, "converged", 0.01, 8)
    assert m.describe().endswith("kept pass 3: designed at 7.610 rad/s, flies at 7.609 rad/s")
    assert "by flight" in m.describe()
    d = m.to_dict()
    assert d["kept_pass"] == 3 and d["passes"][0] == {"design_omega_rad_s": 9.27, "reached_omega_rad_s": 7.31,
                                                      "method": "flight", "reason": ""}


def test_invariant_a_trimmed_pass_says_trimmed_and_its_flight_is_quoted_beside_it():
    m = SpinMatch((SpinPass(9.27, 7.31), SpinPass(7.61, 7.609)), 1, "converged", 0.01, 8, flown_omega_rad_s=7.612)
    assert m.describe().endswith("kept pass 2: designed at 7.610 rad/s, trimmed at 7.609 rad/s, "
                                 "flown at 7.612 rad/s")
    assert "by trim" in m.describe() and "flies at" not in m.describe()
    assert m.to_dict()["passes"][1]["method"] == "trim" and m.to_dict()["flown_omega_rad_s"] == 7.612


def test_robust_a_trimmed_match_whose_flight_lands_elsewhere_fails_the_spin_match_check():
    # the kept design trims at 7.609 rad/s (1 mrad/s from its design rate) but its flight settles
    # 0.05 rad/s away: the trim did not stand in for the flight, so the match is not real
    passes = (SpinPass(9.27, 7.31), SpinPass(7.61, 7.609))
    good = SpinMatch(passes, 1, "converged", 0.01, 8, flown_omega_rad_s=7.6095)
    bad = SpinMatch(passes, 1, "converged", 0.01, 8, flown_omega_rad_s=7.659)
    ok = by_name(design_point_checks(planform(), steady(7.6, 4.3), Tolerances(), good))["spin_match"]
    c = by_name(design_point_checks(planform(), steady(7.6, 4.3), Tolerances(), bad))["spin_match"]
    assert ok.ok and not c.ok
    assert "+0.050 rad/s from its trim" in c.text and "does not stand in" in c.text
    # a kept pass that was flown is its own flight: nothing to compare
    flown = SpinMatch((SpinPass(7.61, 7.609, "flight"),), 0, "converged", 0.01, 8, flown_omega_rad_s=7.609)
    assert by_name(design_point_checks(planform(), steady(7.6, 4.3), Tolerances(), flown))["spin_match"].ok


# --------------------------------------------------------------------------- CLI and JSON

SMALL = """
[planform]
n_stations = 6
{extra}
[simulate]
vehicle = "config-1"
aero = ["paper"]
duration_s = 0.1
"""


@pytest.mark.slow
def test_e2e_no_match_spin_runs_the_open_chain_exits_1_and_says_why(tmp_path, quick_figures):
    from inproc import invoke

    p = tmp_path / "d.toml"
    p.write_text(SMALL.format(extra=""))
    r = invoke("design", p, "--out", tmp_path / "out", "--no-match-spin", "-q")
    assert r.returncode == 1, r.stderr
    line = next(ln for ln in r.stderr.splitlines() if "design_spin" in ln)
    assert line.startswith("airfoil: check failed: design_spin: ") and "never flown there" in line
    assert "[planform] match_spin = false" in line and line.endswith("(--no-match-spin)")
    assert (tmp_path / "out" / "report.html").is_file()        # the report is written all the same
    md = (tmp_path / "out" / "report.md").read_text()
    assert "**Open chain.**" in md and "| design_spin | FAIL |" in md


@pytest.mark.slow
def test_e2e_design_json_validates_against_its_schema(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    from inproc import invoke

    p = tmp_path / "d.toml"
    p.write_text(SMALL.format(extra="match_spin = true"))
    r = invoke("design", p, "--out", tmp_path / "out", "--json")
    assert r.returncode in (0, 1), r.stderr
    doc = json.loads(r.stdout)
    schema = json.loads((REPO / "docs" / "schemas" / "design.schema.json").read_text())
    errors = list(jsonschema.Draft202012Validator(schema).iter_errors(doc))
    assert not errors, errors[0].message
    assert doc["spin_match"]["passes"][0]["design_omega_rad_s"] == pytest.approx(9.27)
    assert [c["name"] for c in doc["design_checks"]] == ["design_spin", "design_lift", "design_alpha", "spin_match"]
    assert r.returncode == (1 if doc["failed_checks"] else 0)
    assert all(f"design point: {c['name']}" in doc["failed_checks"] for c in doc["design_checks"] if not c["ok"])
