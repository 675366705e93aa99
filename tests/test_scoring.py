"""Scoring (paper Sec. "Reynolds number-Specific Operating-Point Optimization") on hand-made polars.

Every expected J below is written out with plain arithmetic from the table in this file, not
with the library's formulas.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.errors import AirfoilWarning, InputError
from airfoil_tool.polars.model import Polar, PolarSet
from airfoil_tool.scoring import ScoreOptions, score, score_at_re, screen


def pol(foil, re, alpha, cl, cd, cpmin=None):
    d = {"alpha_deg": alpha, "cl": cl, "cd": cd}
    if cpmin is not None:
        d["cpmin"] = cpmin
    return Polar(foil=foil, re=re, data=pd.DataFrame(d))


# The two-foil table at Re 50 000:
#   A: alpha 0, 2, 4   cl .2 .6 1.0   cd .02 .03 .04    -> Cl/Cd 10 20 25   Cpmin -.5 -1 -3
#   B: alpha 0, 2, 4   cl .4 .8 1.2   cd .025 .032 .08  -> Cl/Cd 16 25 15   Cpmin -.8 -1 -4
# group: max Cl/Cd 25, min 10; max Cl 1.2, min .2; Cpmin most negative -4, mildest -.5
def two_foils():
    return PolarSet([
        pol("A", 50e3, [0, 2, 4], [.2, .6, 1.0], [.02, .03, .04], [-.5, -1.0, -3.0]),
        pol("B", 50e3, [0, 2, 4], [.4, .8, 1.2], [.025, .032, .08], [-.8, -1.0, -4.0]),
    ])


EXPECTED = {
    ("max", "reward"): {
        ("A", 0): .5 * 10 / 25 + .3 * .2 / 1.2 + .2 * (-.5) / (-4),
        ("A", 2): .5 * 20 / 25 + .3 * .6 / 1.2 + .2 * (-1) / (-4),
        ("A", 4): .5 * 25 / 25 + .3 * 1.0 / 1.2 + .2 * (-3) / (-4),
        ("B", 0): .5 * 16 / 25 + .3 * .4 / 1.2 + .2 * (-.8) / (-4),
        ("B", 2): .5 * 25 / 25 + .3 * .8 / 1.2 + .2 * (-1) / (-4),
        ("B", 4): .5 * 15 / 25 + .3 * 1.2 / 1.2 + .2 * (-4) / (-4),
    },
    ("max", "penalize"): {
        ("A", 0): .5 * 10 / 25 + .3 * .2 / 1.2 + .2 * (-.5) / (-.5),
        ("A", 2): .5 * 20 / 25 + .3 * .6 / 1.2 + .2 * (-.5) / (-1),
        ("A", 4): .5 * 25 / 25 + .3 * 1.0 / 1.2 + .2 * (-.5) / (-3),
        ("B", 0): .5 * 16 / 25 + .3 * .4 / 1.2 + .2 * (-.5) / (-.8),
        ("B", 2): .5 * 25 / 25 + .3 * .8 / 1.2 + .2 * (-.5) / (-1),
        ("B", 4): .5 * 15 / 25 + .3 * 1.2 / 1.2 + .2 * (-.5) / (-4),
    },
    # minmax: Cl/Cd (x-10)/15, Cl (x-.2)/1, suction s=-Cpmin in .5..4: reward (s-.5)/3.5,
    # penalize (4-s)/3.5
    ("minmax", "reward"): {
        ("A", 0): .5 * 0 / 15 + .3 * 0 / 1 + .2 * 0 / 3.5,
        ("A", 2): .5 * 10 / 15 + .3 * .4 / 1 + .2 * .5 / 3.5,
        ("A", 4): .5 * 15 / 15 + .3 * .8 / 1 + .2 * 2.5 / 3.5,
        ("B", 0): .5 * 6 / 15 + .3 * .2 / 1 + .2 * .3 / 3.5,
        ("B", 2): .5 * 15 / 15 + .3 * .6 / 1 + .2 * .5 / 3.5,
        ("B", 4): .5 * 5 / 15 + .3 * 1.0 / 1 + .2 * 3.5 / 3.5,
    },
    ("minmax", "penalize"): {
        ("A", 0): .5 * 0 / 15 + .3 * 0 / 1 + .2 * 3.5 / 3.5,
        ("A", 2): .5 * 10 / 15 + .3 * .4 / 1 + .2 * 3.0 / 3.5,
        ("A", 4): .5 * 15 / 15 + .3 * .8 / 1 + .2 * 1.0 / 3.5,
        ("B", 0): .5 * 6 / 15 + .3 * .2 / 1 + .2 * 3.2 / 3.5,
        ("B", 2): .5 * 15 / 15 + .3 * .6 / 1 + .2 * 3.0 / 3.5,
        ("B", 4): .5 * 5 / 15 + .3 * 1.0 / 1 + .2 * 0 / 3.5,
    },
}

# hand-read from EXPECTED: (winner, alpha* of A, alpha* of B)
#   max/reward:     A4 .9,   B4 .8 (B2 .75)          -> A wins, A 4, B 4
#   max/penalize:   A4 .7833, B2 .8                 -> B wins, A 4, B 2
#   minmax/reward:  A4 .8829, B2 .7086, B4 .6667    -> A wins, A 4, B 2
#   minmax/penalize: A4 .7971, B2 .8514             -> B wins, A 4, B 2
WINNERS = {("max", "reward"): ("A", 4, 4), ("max", "penalize"): ("B", 4, 2),
           ("minmax", "reward"): ("A", 4, 2), ("minmax", "penalize"): ("B", 4, 2)}


@pytest.mark.parametrize("norm,sense", list(EXPECTED))
def test_golden_hand_computed_J_every_point(norm, sense):
    r = score_at_re(two_foils(), 50e3, options=ScoreOptions(norm=norm, cpmin=sense))
    got = {(f, round(a)): j for f, a, j in zip(r.points["foil"], r.points["alpha_deg"], r.points["J"])}
    assert set(got) == set(EXPECTED[norm, sense])
    for k, v in EXPECTED[norm, sense].items():
        assert got[k] == pytest.approx(v, abs=1e-12), k


@pytest.mark.parametrize("norm,sense", list(WINNERS))
def test_golden_hand_computed_alpha_star_and_ranking(norm, sense):
    r = score_at_re(two_foils(), 50e3, options=ScoreOptions(norm=norm, cpmin=sense))
    win, a_a, a_b = WINNERS[norm, sense]
    assert r.winner == win
    best = r.best.by("foil")
    assert best["A"]["alpha_deg"] == a_a and best["B"]["alpha_deg"] == a_b
    assert list(r.best["J"]) == sorted(r.best["J"], reverse=True)
    assert best["A"]["J"] == pytest.approx(EXPECTED[norm, sense][("A", a_a)])
    # the best row carries the polar values at alpha*
    assert best["B"]["cl_cd"] == pytest.approx({4: 15, 2: 25}[a_b])


def test_golden_weights_used_as_given_not_divided_by_their_sum():
    r = score_at_re(two_foils(), 50e3, options=ScoreOptions(weights=(1.0, 0.0, 0.0)))
    j = dict(zip(zip(r.points["foil"], r.points["alpha_deg"]), r.points["J"]))
    assert j[("A", 0)] == pytest.approx(10 / 25)
    r2 = score_at_re(two_foils(), 50e3, options=ScoreOptions(weights=(2.0, 0.0, 0.0)))
    assert r2.points["J"].max() == pytest.approx(2.0)


def test_golden_polar_without_cpmin_drops_term_and_renormalizes():
    # C has no Cp,min: its J uses weights .5/.8 and .3/.8 (sum stays 1)
    ps = PolarSet(list(two_foils().polars)
                  + [pol("C", 50e3, [0, 2], [.5, .9], [.025, .045])])  # Cl/Cd 20, 20
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = score_at_re(ps, 50e3)
    assert any("C" in str(x.message) and "Cp,min" in str(x.message) for x in w)
    c = r.points[r.points["foil"] == "C"]
    # group max Cl/Cd 25, max Cl 1.2
    assert list(c["J"]) == pytest.approx([.625 * 20 / 25 + .375 * .5 / 1.2, .625 * 20 / 25 + .375 * .9 / 1.2])
    assert math.isnan(c["n_cpmin"][0])
    row = r.best.by("foil")["C"]
    assert "no-cpmin" in row["flags"] and row["alpha_deg"] == 2
    assert any("no Cp,min" in m for m in r.warnings)
    # the other foils' Cp,min normalization is unchanged by C
    a4 = r.points[(r.points["foil"] == "A") & (r.points["alpha_deg"] == 4)]["J"][0]
    assert a4 == pytest.approx(EXPECTED["max", "reward"][("A", 4)])


def test_invariant_sense_of_cpmin_in_both_norms():
    # one foil, equal Cl/Cd and Cl everywhere: only Cp,min decides
    ps = PolarSet([pol("X", 1e5, [0, 1, 2], [.5, .5, .5], [.01, .01, .01], [-.4, -2.0, -1.0])])
    for norm in ("max", "minmax"):
        rew = score_at_re(ps, 1e5, options=ScoreOptions(norm=norm, cpmin="reward"))
        pen = score_at_re(ps, 1e5, options=ScoreOptions(norm=norm, cpmin="penalize"))
        assert rew.best["alpha_deg"][0] == 1  # most negative Cp,min scores 1
        assert pen.best["alpha_deg"][0] == 0  # mildest scores 1
        assert rew.points["n_cpmin"].max() == pytest.approx(1.0)
        assert pen.points["n_cpmin"].max() == pytest.approx(1.0)


def test_robust_cpmin_not_negative_falls_back_to_minmax_with_warning():
    # penalize with max Cp,min = +0.1: the ratio max/Cp would flip signs -> min-max instead
    ps = PolarSet([pol("X", 1e5, [0, 1, 2], [.5, .5, .5], [.01, .01, .01], [.1, -2.0, -1.0])])
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        r = score_at_re(ps, 1e5, options=ScoreOptions(cpmin="penalize"))
    assert any("not negative" in m for m in r.warnings)
    n = dict(zip(r.points["alpha_deg"], r.points["n_cpmin"]))
    # suction s = -.1, 2, 1 ; penalize min-max: (2 - s)/2.1
    assert n[0] == pytest.approx(1.0) and n[1] == pytest.approx(0.0) and n[2] == pytest.approx(1 / 2.1)
    # reward keeps the ratio (reference -2 < 0): the positive point just scores below 0
    r2 = score_at_re(ps, 1e5, options=ScoreOptions(cpmin="reward"))
    n2 = dict(zip(r2.points["alpha_deg"], r2.points["n_cpmin"]))
    assert n2[0] == pytest.approx(.1 / -2.0) and n2[1] == pytest.approx(1.0)
    assert not any("not negative" in m for m in r2.warnings)


def test_golden_re_interpolation_between_two_polars():
    # L at 40k and 80k; at 60k every point is the mean of the two (w = 0.5), at 50k w = .25
    ps = PolarSet([
        pol("L", 40e3, [0, 2, 4], [.2, .5, .8], [.04, .04, .05], [-.6, -1.0, -1.6]),
        pol("L", 80e3, [0, 2, 4], [.3, .7, 1.0], [.02, .02, .04], [-.8, -1.2, -2.0]),
        pol("M", 60e3, [0, 2, 4], [.25, .55, .85], [.03, .03, .03], [-.7, -1.1, -1.5]),
    ])
    r = score_at_re(ps, 60e3)
    L = r.points[r.points["foil"] == "L"]
    assert list(L["cl"]) == pytest.approx([.25, .6, .9])
    assert list(L["cd"]) == pytest.approx([.03, .03, .045])
    assert list(L["cpmin"]) == pytest.approx([-.7, -1.1, -1.8])
    # Cl/Cd of the interpolated polar = interpolated Cl / interpolated Cd
    assert L.by("alpha_deg")[2]["cl_cd"] == pytest.approx(.6 / .03)
    r50 = score_at_re(ps, 50e3, foils=["L"])
    L50 = r50.points.by("alpha_deg")
    assert L50[4]["cl"] == pytest.approx(.75 * .8 + .25 * 1.0)
    assert not any("re-clamped" in f for fl in r.best["flags"] for f in fl)


def test_robust_re_outside_every_polar_is_clamped_flagged_and_warned():
    ps = PolarSet([
        pol("L", 40e3, [0, 2, 4], [.2, .5, .8], [.04, .04, .05], [-.6, -1.0, -1.6]),
        pol("L", 80e3, [0, 2, 4], [.3, .7, 1.0], [.02, .02, .04], [-.8, -1.2, -2.0]),
    ])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = score_at_re(ps, 10e3)
    assert any(issubclass(x.category, AirfoilWarning) for x in w)
    assert r.warnings, "clamping must be reported in the result"
    assert list(r.points["cl"]) == pytest.approx([.2, .5, .8])  # the 40k polar
    assert "re-clamped" in r.best["flags"][0]
    with pytest.warns(AirfoilWarning, match=r"Re 500k is outside its polar range 40k\.\.80k; "
                                            r"clamped to the Re 80k polar"):
        hi = score_at_re(ps, 500e3)
    assert list(hi.points["cl"]) == pytest.approx([.3, .7, 1.0])
    assert "re-clamped" in hi.best["flags"][0]
    assert any("clamp" in m.lower() or "range" in m for m in hi.warnings)


def test_invariant_franky_and_franky_2_stay_apart():
    ps = PolarSet([
        pol("Franky", 60e3, [0, 2], [.5, .9], [.02, .03], [-1., -2.]),
        pol("Franky-2", 60e3, [0, 2], [.4, .7], [.02, .02], [-.9, -1.5]),
    ])
    for spelling in ("franky 2", "Franky-2", "franky_2", "FRANKY2"):
        r = score_at_re(ps, 60e3, foils=[spelling])
        assert list(r.best["foil"]) == ["Franky-2"]
        assert list(r.points["cl"]) == pytest.approx([.4, .7])
    r = score_at_re(ps, 60e3, foils=["franky"])
    assert list(r.best["foil"]) == ["Franky"]
    both = score_at_re(ps, 60e3, foils=["franky", "franky 2", "Franky"])  # duplicates collapse
    assert sorted(both.best["foil"]) == ["Franky", "Franky-2"]
    with pytest.raises(InputError, match="Franky-2"):  # unknown id lists the known ones
        score_at_re(ps, 60e3, foils=["frank"])


def test_golden_flags_alpha_edge_window_edge_and_gap():
    # G: J grows with alpha up to 3, then points 4 and 5 are missing (non-converged)
    ps = PolarSet([
        pol("E", 1e5, [0, 1, 2, 3], [.2, .4, .6, .8], [.02, .02, .02, .02], [-1, -1, -1, -1]),
        pol("G", 1e5, [0, 1, 2, 3, 6, 7], [.2, .4, .6, .9, .3, .2], [.02, .02, .02, .02, .1, .1],
            [-1, -1, -1, -1, -1, -1]),
    ])
    r = score_at_re(ps, 1e5)
    f = {k: row["flags"] for k, row in r.best.by("foil").items()}
    assert "alpha-edge" in f["E"]          # best at the last computed alpha
    assert "gap" in f["G"] and "alpha-edge" not in f["G"]
    w = score_at_re(ps, 1e5, options=ScoreOptions(alpha_range_deg=(0, 2)))
    fw = {k: row["flags"] for k, row in w.best.by("foil").items()}
    assert fw["E"] == ["window-edge"] and w.best.by("foil")["E"]["alpha_deg"] == 2
    # points outside the window never enter the group: max Cl of the group is .6
    assert w.points["cl"].max() == pytest.approx(.6)


def test_robust_bad_options():
    ps = two_foils()
    for bad in [ScoreOptions(weights=(0.5, -0.5, 0.0)), ScoreOptions(weights=(0, 0, 0)),
                ScoreOptions(weights=(1, float("nan"), 0)), ScoreOptions(norm="mean"),
                ScoreOptions(cpmin="ignore")]:
        with pytest.raises(InputError):
            score_at_re(ps, 50e3, options=bad)
    with pytest.raises(InputError):
        score(ps, [])
    with pytest.raises(InputError, match="alpha"):
        score_at_re(ps, 50e3, options=ScoreOptions(alpha_range_deg=(20, 30)))


def test_invariant_score_many_re_matches_one_by_one():
    ps = two_foils()
    many = score(ps, [50e3, 50e3])
    one = score_at_re(ps, 50e3)
    assert len(many) == 2
    assert many[0].best.equals(one.best)
    d = one.to_dict()
    assert d["re"] == 50000 and d["weights"] == [.5, .3, .2] and d["norm"] == "max"
    assert [x["foil"] for x in d["results"]] == list(one.best["foil"])
    assert set(d["results"][0]) == {"foil", "alpha_deg", "cl", "cd", "cl_cd", "cpmin", "J", "flags"}


def test_golden_screen_ranks_by_cl_cd_in_envelope():
    ps = PolarSet([
        pol("A", 40e3, [0, 2, 4, 6], [.2, .6, 1.0, 1.2], [.02, .03, .04, .1], [-1] * 4),
        pol("A", 80e3, [0, 2, 4, 6], [.2, .6, 1.0, 1.2], [.01, .02, .04, .1], [-1] * 4),
        pol("B", 40e3, [0, 2, 4, 6], [.4, .8, 1.2, 1.3], [.02, .04, .06, .05], [-1] * 4),
        pol("B", 80e3, [0, 2, 4, 6], [.4, .8, 1.2, 1.3], [.02, .04, .06, .05], [-1] * 4),
    ])
    # Re 40k, 80k; alpha 0..4: A max Cl/Cd 25 (40k: 10,20,25) and 30 (80k: 20,30,25); B 20 / 20
    df = screen(ps, (40e3, 80e3), (0, 4), n_re=2)
    assert list(df["foil"]) == ["A", "B"]
    assert df.by("foil")["A"]["cl_cd_mean"] == pytest.approx((25 + 30) / 2)
    assert df.by("foil")["A"]["alpha_peak_deg"] == 2
    assert df.by("foil")["A"]["re_peak"] == 80e3
    # with alpha up to 6 B reaches 1.3/.05 = 26 at both Re; min Cl 1.1 leaves A only 1.2/.1 = 12
    df2 = screen(ps, (40e3, 80e3), (0, 6), min_cl=1.1, k=1, n_re=2)
    assert list(df2["foil"]) == ["B", "A"]
    assert list(df2["kept"]) == [True, False]
    assert df2.by("foil")["B"]["cl_cd_mean"] == pytest.approx(26)
    assert df2.by("foil")["A"]["cl_cd_mean"] == pytest.approx(12)
    # the CSV of screen.csv: ints as ints, kept as True/False, floats in their shortest form; B peaks at
    # 1.3/.05 at alpha 6 at both Re (the first, 40k, is kept), A at 1.2/.1
    b, a = 1.3 / .05, 1.2 / .1
    assert df2.to_csv() == ("rank,foil,cl_cd_mean,cl_cd_min,cl_cd_peak,alpha_peak_deg,re_peak,n_re_ok,n_re,kept\n"
                            f"1,B,{b!r},{b!r},{b!r},6.0,40000.0,2,2,True\n2,A,{a!r},{a!r},{a!r},6.0,40000.0,2,2,False\n")


def test_invariant_fast_polar_arrays_equal_polarset_at_re():
    # scoring reads points through the model's lookup; they must be at_re's points exactly,
    # including uneven alpha grids and a gap (non-converged 5..6 deg) in one polar
    from airfoil_tool.scoring import polar_arrays

    ps = PolarSet([
        pol("L", 40e3, [-2, 0, 1, 2, 3, 4, 7, 8], [0, .2, .3, .4, .5, .6, .9, .95],
            [.03] * 8, [-.5, -.6, -.7, -.8, -.9, -1, -1.5, -1.6]),
        pol("L", 70e3, [-1, 0, 2, 4, 6, 8, 10], [.1, .25, .45, .65, .85, 1.0, 1.05],
            [.02] * 7, [-.5, -.6, -.8, -1, -1.3, -1.6, -2]),
    ])
    for re in (30e3, 40e3, 50e3, 63e3, 70e3, 90e3):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            d = polar_arrays(ps, "l", re)
            q = ps.at_re("L", re).data
        for c in ("alpha_deg", "cl", "cd", "cpmin"):
            np.testing.assert_allclose(d[c], q[c], err_msg=f"{re} {c}")
