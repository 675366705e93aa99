"""The rotor core (airfoil_tool.rotor, airfoil_tool.polars.section, the one twist rule): each
concept validated once with errors naming the field, the section evaluator against the polar set,
the pitch derivation of the simulator equal to the planform's."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.errors import InputError
from airfoil_tool.polars.model import Polar, PolarSet
from airfoil_tool.polars.section import SectionPolars, re_bracket
from airfoil_tool.rotor import Air, ChordLaw, Rotor


def polar(name, re, alphas, cl_of, cd_of):
    a = np.asarray(alphas, float)
    return Polar(name, re, pd.DataFrame({"alpha_deg": a, "cl": cl_of(a, re), "cd": cd_of(a, re)}))


def cl_fn(a, re):
    return 0.3 + 0.1 * a - 0.002 * a ** 2 + 0.05 * np.log(re / 5e4)


def cd_fn(a, re):
    return 0.012 + 0.0006 * a ** 2 * (5e4 / re) ** 0.4


@pytest.fixture(scope="module")
def ps():
    a = np.arange(-4.0, 14.01, 0.5)
    gap = np.concatenate([np.arange(-4.0, 3.01, 0.5), np.arange(6.0, 14.01, 0.5)])  # 3..6 missing
    pols = [polar("foilA", re, a, cl_fn, cd_fn) for re in (3e4, 6e4, 1e5)]
    pols += [polar("foilB", re, gap, cl_fn, cd_fn) for re in (3e4, 1e5)]
    return PolarSet(pols)


# ------------------------------------------------------------------------------- Air, Rotor

@pytest.mark.parametrize("kw,field", [
    (dict(rho_kg_m3=0.0), "rho_kg_m3"), (dict(rho_kg_m3=float("nan")), "rho_kg_m3"),
    (dict(mu_Pa_s=-1e-5), "mu_Pa_s"), (dict(mu_Pa_s="thin"), "mu_Pa_s"),
])
def test_robust_air_is_validated_once_naming_the_field(kw, field):
    with pytest.raises(InputError) as e:
        Air(**kw)
    assert e.value.field == field and "--" not in str(e.value)


def test_golden_air_reynolds_number():
    assert Air(1.2, 1.8e-5).reynolds(5.0, 0.2) == pytest.approx(1.2 * 5.0 * 0.2 / 1.8e-5)


@pytest.mark.parametrize("args,kw,field", [
    ((0, 0.4, 0.65, [0.5], [0.2]), {}, "n_wings"),
    ((2.5, 0.4, 0.65, [0.5], [0.2]), {}, "n_wings"),
    ((4, -0.1, 0.65, [0.5], [0.2]), {}, "r_root_m"),
    ((4, 0.4, 0.4, [0.5], [0.2]), {}, "r_tip_m"),
    ((4, 0.4, 0.65, [0.5, 0.5], [0.2, 0.2]), {}, "stations_m"),
    ((4, 0.4, 0.65, [0.3, 0.5], [0.2, 0.2]), {}, "stations_m"),
    ((4, 0.4, 0.65, [0.5, 0.6], [0.2, 0.0]), {}, "chord_m"),
    ((4, 0.4, 0.65, [0.5, 0.6], [0.2, 0.1, 0.3]), {}, "chord_m"),
    ((4, 0.4, 0.65, [0.5, 0.6], [0.2, 0.2]), dict(foil=("a",)), "foil"),
    ((4, 0.4, 0.65, [0.5, 0.6], [0.2, 0.2]), dict(pitch_rad=[0.1, float("inf")]), "pitch_rad"),
])
def test_robust_rotor_is_validated_once_naming_the_field(args, kw, field):
    with pytest.raises(InputError) as e:
        Rotor(*args, **kw)
    assert e.value.field == field


def test_invariant_rotor_annuli_tile_the_wing_and_arrays_are_frozen():
    rot = Rotor.from_chord_law(3, 0.40, 0.65, ChordLaw.default(), n_stations=11)
    e = rot.edges_m
    assert e[0] == 0.40 and e[-1] == 0.65 and np.all(np.diff(e) > 0)
    assert rot.dr_m.sum() == pytest.approx(0.25)
    np.testing.assert_allclose(rot.chord_m, np.interp(rot.r_m, [0.40, 0.45, 0.50, 0.65],
                                                      [0.10, 0.19, 0.285, 0.24]))
    assert rot.area_m2 == pytest.approx(3 * np.sum(rot.chord_m * rot.dr_m))
    np.testing.assert_allclose(rot.solidity, 3 * rot.chord_m / (2 * np.pi * rot.r_m))
    with pytest.raises(ValueError):
        rot.chord_m[0] = 1.0


def test_golden_wing_table_resampled_on_equal_strips():
    tab = pd.DataFrame({"r_m": [0.4, 0.52, 0.65], "chord_m": [0.1, 0.3, 0.2], "foil": ["a", "b", "c"],
                        "pitch_deg": [30.0, 20.0, 10.0], "alpha_deg": [8.0, 9.0, 10.0]})
    rot = Rotor.from_wing_table(tab, 2, elements=5)
    np.testing.assert_allclose(rot.r_m, 0.4 + 0.05 * (np.arange(5) + 0.5))
    np.testing.assert_allclose(rot.dr_m, 0.05)                    # the strips are the annuli
    np.testing.assert_allclose(rot.chord_m, np.interp(rot.r_m, tab.r_m, tab.chord_m))
    np.testing.assert_allclose(np.degrees(rot.pitch_rad), np.interp(rot.r_m, tab.r_m, tab.pitch_deg))
    assert rot.foil == ("a", "b", "b", "b", "c")                  # nearest row
    same = Rotor.from_wing_table(tab, 2)
    np.testing.assert_array_equal(same.r_m, tab.r_m)
    assert same.foil == ("a", "b", "c")


# ------------------------------------------------------------------------- section evaluator

def test_golden_re_bracket_is_linear_between_polars_and_clamps():
    j0, j1, w = re_bracket(np.array([3e4, 6e4, 1e5]), np.array([3e4, 4.5e4, 8e4, 2e5, 1e4]))
    assert list(j0) == [0, 0, 1, 1, 0] and list(j1) == [1, 1, 2, 2, 1]
    np.testing.assert_allclose(w, [0.0, 0.5, 0.5, 1.0, 0.0])


def test_invariant_section_evaluator_agrees_with_the_polar_set_in_the_converged_range(ps):
    rng = np.random.default_rng(7)
    n = 400
    re = rng.uniform(3e4, 1e5, n)
    a = rng.uniform(-4.0, 14.0, n)
    sp = SectionPolars(ps, ["foilA"] * n)
    co = sp.evaluate(re, np.radians(a))
    np.testing.assert_allclose(co.cl, ps.at("foilA", re, a, "cl"), rtol=0, atol=1e-10)
    np.testing.assert_allclose(co.cd, ps.at("foilA", re, a, "cd"), rtol=0, atol=1e-10)
    assert co.ok.all()
    # on the polar nodes it is the polar data itself
    np.testing.assert_allclose(SectionPolars(ps, ["foilA"] * 3)(np.full(3, 6e4), np.radians([0.0, 5.5, 12.0]))[0],
                               cl_fn(np.array([0.0, 5.5, 12.0]), 6e4), atol=1e-12)


def test_invariant_section_evaluator_policy_is_finite_and_flagged(ps):
    sp = SectionPolars(ps, ["foilA", "foilB", "foilA", "foilA"])
    re = np.array([6e4, 6e4, 6e4, 1e4])
    a = np.radians([40.0, 4.5, -90.0, 5.0])
    co = sp.evaluate(re, a)
    assert np.all(np.isfinite(co.cl)) and np.all(co.cd > 0)
    assert list(co.alpha_ok) == [False, True, False, True]       # beyond stall, in range, ...
    assert list(co.in_gap) == [False, True, False, False]        # the 3..6 deg gap of foilB, bridged
    assert list(co.re_ok) == [True, True, True, False]           # Re 1e4 is clamped to 3e4
    # the gap is bridged linearly between its edge points
    lo, hi = ps.at("foilB", 6e4, 3.0, "cl"), ps.at("foilB", 6e4, 6.0, "cl")
    assert co.cl[1] == pytest.approx(lo + (hi - lo) * 0.5, abs=1e-9)
    # 10 deg beyond the last converged alpha (14 deg): the flat plate
    cl24, cd24 = sp(np.full(4, 6e4), np.radians([24.0, 24.0, 24.0, 24.0]))
    r = np.radians(24.0)
    assert cl24[0] == pytest.approx(2 * np.sin(r) * np.cos(r), rel=1e-9)
    assert cd24[0] == pytest.approx(max(2 * np.sin(r) ** 2, cd_fn(np.array(14.0), 6e4)), rel=1e-9)
    # clamped Re gives the edge polar
    assert sp(np.array([1e4] * 4), np.radians([5.0] * 4))[0][0] == pytest.approx(cl_fn(5.0, 3e4), abs=1e-12)


def test_robust_section_evaluator_names_the_foil_without_polars(ps):
    with pytest.raises(InputError) as e:
        SectionPolars(ps, ["foilA", "nosuch"])
    assert e.value.field == "foil" and "nosuch" in str(e.value)


# ----------------------------------------------------------------------- pitch and the twist rule

def test_invariant_simulator_pitch_derivation_is_the_planform_rule(ps):
    from airfoil_tool.planform import design_planform
    from airfoil_tool.sim.aero import derive_pitch

    geo = Rotor.from_chord_law(4, 0.40, 0.65, ChordLaw.default(), n_stations=11)
    pf = design_planform(ps, 9.27, geo, foils=["foilA"])
    tab = pf.table[["r_m", "chord_m", "foil", "alpha_deg"]]
    derived = derive_pitch(tab, ps, 4, 9.27, Air(), elements=None)
    np.testing.assert_allclose(derived["pitch_deg"], pf.table["pitch_deg"], atol=1e-9)
    assert pf.table["twist_limited"].any()          # the rule was exercised at the ends


def test_invariant_as_built_wing_meets_its_design_alpha_where_not_twist_limited(ps):
    from airfoil_tool.bem import solve_hover
    from airfoil_tool.planform import design_planform

    geo = Rotor.from_chord_law(4, 0.40, 0.65, ChordLaw.default(), n_stations=13)
    pf = design_planform(ps, 9.27, geo, foils=["foilA"])
    t = pf.table
    free = ~t["twist_limited"]
    # a second method: fly the built rotor with its pitch held
    built = solve_hover(pf.rotor, Air(), SectionPolars(ps, pf.rotor.foil), 9.27, re_speed="omega_r")
    np.testing.assert_allclose(np.degrees(built.alpha_rad), t["alpha_built_deg"], atol=1e-9)
    np.testing.assert_allclose(t["alpha_built_deg"][free], t["alpha_deg"][free], atol=0.05)
    assert np.all(t["alpha_built_deg"][~free] < t["alpha_deg"][~free])   # limited ends fly below alpha*
    assert pf.totals["as_built"]["thrust_N"] == pytest.approx(built.thrust_N, rel=1e-9)
    # no limit: the built wing is the design, totals equal
    raw = design_planform(ps, 9.27, geo, foils=["foilA"], twist_limit_F=None)
    assert raw.totals["as_built"]["thrust_N"] == pytest.approx(raw.totals["thrust_N"], rel=1e-12)


def test_golden_pitch_rule_reproduces_the_bundled_paper_wing_interior_rows():
    from airfoil_tool.paths import designs_dir
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim.aero import derive_pitch
    from airfoil_tool.wingtable import read_wing_table

    tab = read_wing_table(designs_dir() / "paper-wing.csv")
    got = derive_pitch(tab[["r_m", "chord_m", "foil", "alpha_deg"]], load_polar_set(None), 4, 9.27, Air())
    np.testing.assert_allclose(got["phi_deg"][1:5], tab["phi_deg"][1:5], atol=2e-3)
    np.testing.assert_allclose(got["phi_deg"].iloc[[0, -1]], [19.0, 29.4], atol=0.05)
