"""PolarSet interpolation: linear in alpha, linear in Re, clamping, alpha gaps, foil ids."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings, strategies as st

from airfoil_tool.errors import AirfoilWarning, InputError, collect_warnings
from airfoil_tool.polars import COLUMNS, Polar, PolarSet, read_polar

A = np.arange(-4.0, 10.0001, 0.5)


def lin_polar(foil, re, k, b=0.0, alpha=A, **kw):
    """cl = k*alpha + b, cd = 0.01 + 0.001*k*alpha^2, cpmin = -k*alpha."""
    a = np.asarray(alpha, float)
    return Polar(foil, re, pd.DataFrame({"alpha_deg": a, "cl": k * a + b,
                                         "cd": 0.01 + 0.001 * k * a**2, "cpmin": -k * a}), **kw)


def test_invariant_polar_data_has_all_columns_sorted():
    p = Polar("x", 1e5, pd.DataFrame({"alpha_deg": [3.0, 1.0, 2.0, 2.0], "cl": [3, 1, 2, 9]}))
    assert list(p.data.columns[:len(COLUMNS)]) == COLUMNS
    assert p.data["alpha_deg"].tolist() == [1.0, 2.0, 3.0]          # sorted, duplicate dropped
    assert p.data["cl"].tolist() == [1.0, 2.0, 3.0]                 # first of the duplicates kept
    assert np.isnan(p.data["cpmin"]).all()


def test_golden_linear_in_alpha_inside_one_polar():
    ps = PolarSet([Polar("f", 5e4, pd.DataFrame({"alpha_deg": [0, 1, 2], "cl": [0.0, 0.4, 1.2]}))])
    assert ps.at("f", 5e4, 0.25) == pytest.approx(0.1)
    assert ps.at("f", 5e4, 1.5) == pytest.approx(0.8)
    assert ps.at("f", 5e4, 2.0) == pytest.approx(1.2)
    assert np.isnan(ps.at("f", 5e4, 2.01))     # no extrapolation outside the converged range
    assert np.isnan(ps.at("f", 5e4, -0.01))


def test_golden_linear_in_re_between_bracketing_polars():
    ps = PolarSet([lin_polar("f", 2e4, 0.1), lin_polar("f", 4e4, 0.2), lin_polar("f", 1e5, 0.5)])
    # Re 25k: w = 0.25 between 20k and 40k -> slope 0.125
    assert ps.at("f", 25e3, 4.0) == pytest.approx(0.125 * 4.0)
    # Re 70k: w = 0.5 between 40k and 100k -> slope 0.35
    assert ps.at("f", 7e4, 2.0) == pytest.approx(0.35 * 2.0)
    assert ps.at("f", 4e4, 2.0, "cpmin") == pytest.approx(-0.4)
    # cd is interpolated as a column, not recomputed
    assert ps.at("f", 3e4, 2.0, "cd") == pytest.approx(0.5 * (0.01 + 0.0004) + 0.5 * (0.01 + 0.0008))


def test_invariant_exact_re_uses_that_polar_even_if_neighbour_has_no_point():
    p1 = lin_polar("f", 2e4, 0.1)
    p2 = lin_polar("f", 4e4, 0.2, alpha=np.arange(-4.0, 5.0001, 0.5))
    ps = PolarSet([p1, p2])
    assert ps.at("f", 2e4, 8.0) == pytest.approx(0.8)
    assert np.isnan(ps.at("f", 3e4, 8.0))     # 8 deg exists at 20k only -> no blend


def test_invariant_clamps_outside_re_range_and_warns_once_per_side():
    ps = PolarSet([lin_polar("RG-15 8.9%", 2e4, 0.1), lin_polar("RG-15 8.9%", 4e4, 0.2)])
    with collect_warnings() as w:
        lo1 = ps.at("rg15 8.9%", 1e4, 2.0)
        lo2 = ps.at("rg15 8.9%", 5e3, 2.0)
        hi = ps.at("rg15 8.9%", [5e4, 9e4], 2.0)
    assert lo1 == pytest.approx(0.2) and lo2 == pytest.approx(0.2)
    np.testing.assert_allclose(hi, [0.4, 0.4])
    assert len(w) == 2, w
    assert "RG-15 8.9%" in w[0] and "10000" in w[0] and "below" in w[0]
    assert "RG-15 8.9%" in w[1] and "90000" in w[1] and "above" in w[1]


def test_invariant_a_pickled_set_looks_up_the_same_and_keeps_its_selection_and_warnings():
    import pickle

    ps = PolarSet([lin_polar("f", 2e4, 0.1), lin_polar("f", 4e4, 0.2), lin_polar("f", 4e4, 0.3, ncrit=5.0)],
                  ncrit=9.0)
    with collect_warnings() as w:
        ps.at("f", 1e4, 2.0)                      # below the range: warned once, here
        ps.lookup("f", ["cl", "cd"])(3e4, 2.0)    # a cached lookup (a closure) is not pickled
        back = pickle.loads(pickle.dumps(ps))
        assert back.at("f", 25e3, 4.0) == pytest.approx(0.125 * 4.0)     # the Ncrit 9 polars only
        assert back.at("f", 3e4, 2.0, "cd") == pytest.approx(0.5 * (0.01 + 0.0004) + 0.5 * (0.01 + 0.0008))
        assert back.at("f", 5e3, 2.0) == pytest.approx(0.2)               # clamped, not warned again
    assert len(w) == 1 and "below" in w[0]
    assert back.ncrit == 9.0 and back.mach is None and len(back) == 3 and back.foils == ["f"]


def test_golden_gap_wider_than_1p5_steps_gives_nan_not_a_bridge():
    a = np.array([0.0, 0.5, 1.0, 1.5, 2.5, 3.0, 3.5, 5.0, 5.5])   # 2.0 missing; 4.0, 4.5 missing
    ps = PolarSet([Polar("g", 6e4, pd.DataFrame({"alpha_deg": a, "cl": a * 0.1}))])
    assert ps.at("g", 6e4, 1.25) == pytest.approx(0.125)
    assert np.isnan(ps.at("g", 6e4, 2.0))
    assert np.isnan(ps.at("g", 6e4, 1.6))
    assert ps.at("g", 6e4, 1.5) == pytest.approx(0.15)    # the points bounding a gap stay valid
    assert ps.at("g", 6e4, 2.5) == pytest.approx(0.25)
    assert np.isnan(ps.at("g", 6e4, 4.2))
    # a uniform coarse step is not a gap
    ps2 = PolarSet([Polar("h", 6e4, pd.DataFrame({"alpha_deg": [0.0, 2.0, 4.0], "cl": [0, 2, 4]}))])
    assert ps2.at("h", 6e4, 3.0) == pytest.approx(3.0)


def test_golden_gap_in_one_polar_makes_the_re_blend_nan():
    a = np.array([0.0, 0.5, 1.0, 2.0, 2.5])               # 1.5 missing at the lower Re
    p1 = Polar("g", 2e4, pd.DataFrame({"alpha_deg": a, "cl": a}))
    p2 = lin_polar("g", 4e4, 1.0, alpha=np.arange(0, 2.5001, 0.5))
    ps = PolarSet([p1, p2])
    assert np.isnan(ps.at("g", 3e4, 1.5))
    assert ps.at("g", 3e4, 0.75) == pytest.approx(0.75)
    pr = ps.at_re("g", 3e4)
    assert pr.data["alpha_deg"].tolist() == [0.0, 0.5, 1.0, 2.0, 2.5]


def test_golden_real_rg15_export_has_nan_in_its_missing_points(shared_dir):
    p = read_polar(shared_dir / "polars/xflr5/RG-15 8.9%_T1_Re0.100_M0.00_N9.0.txt")
    ps = PolarSet([p])
    assert np.isnan(ps.at("RG-15 8.9%", 1e5, 13.25))    # 13.5 did not converge
    assert np.isnan(ps.at("RG-15 8.9%", 1e5, 17.0))
    row13 = next(ln.split() for ln in p.source and open(p.source).read().splitlines()
                 if ln.strip().startswith("13.000"))
    assert ps.at("RG-15 8.9%", 1e5, 13.0) == float(row13[1])
    assert ps.at("RG-15 8.9%", 1e5, 0.25) == pytest.approx((0.0869 + 0.1771) / 2)


def test_invariant_broadcasting_and_scalar_return():
    ps = PolarSet([lin_polar("f", 2e4, 0.1), lin_polar("f", 4e4, 0.2)])
    v = ps.at("f", 3e4, 1.0)
    assert isinstance(v, float)
    out = ps.at("f", np.array([2e4, 3e4, 4e4]), np.array([[1.0], [2.0]]))
    assert out.shape == (2, 3)
    np.testing.assert_allclose(out, [[0.1, 0.15, 0.2], [0.2, 0.3, 0.4]])


def test_invariant_lookup_matches_at_and_returns_several_columns():
    ps = PolarSet([lin_polar("f", 2e4, 0.1), lin_polar("f", 4e4, 0.2), lin_polar("f", 8e4, 0.3)])
    rng = np.random.default_rng(1)
    re = rng.uniform(2e4, 8e4, 30)
    al = rng.uniform(-4, 10, 30)
    f = ps.lookup("f", ("cl", "cd"))
    cl, cd = f(re, al)
    np.testing.assert_allclose(cl, ps.at("f", re, al, "cl"))
    np.testing.assert_allclose(cd, ps.at("f", re, al, "cd"))
    assert ps.lookup("f", ("cl", "cd")) is f          # cached
    ratio = ps.at("f", 4e4, 2.0, "cl_cd")
    assert ratio == pytest.approx(0.4 / (0.01 + 0.0008))


def test_golden_at_re_between_polars_and_exact_polar():
    p1, p2 = lin_polar("f", 2e4, 0.1), lin_polar("f", 4e4, 0.3)
    ps = PolarSet([p1, p2])
    assert ps.at_re("f", 2e4) is p1
    p = ps.at_re("f", 3e4)
    assert p.re == 3e4 and p.foil == "f"
    np.testing.assert_allclose(p.data["cl"], 0.2 * A)
    np.testing.assert_allclose(p.data["cpmin"], -0.2 * A)
    assert ps.alpha_range("f", 3e4) == (-4.0, 10.0)


def test_golden_at_re_keeps_only_points_valid_in_both():
    p1 = lin_polar("f", 2e4, 0.1, alpha=np.arange(-2, 6.0001, 1.0))   # step 1
    p2 = lin_polar("f", 4e4, 0.3, alpha=np.arange(0, 8.0001, 0.5))    # step 0.5
    ps = PolarSet([p1, p2])
    p = ps.at_re("f", 3e4)
    np.testing.assert_allclose(p.data["alpha_deg"], np.arange(0, 6.0001, 0.5))
    np.testing.assert_allclose(p.data["cl"], 0.2 * np.arange(0, 6.0001, 0.5))


def test_invariant_at_re_clamps_with_warning():
    p1, p2 = lin_polar("f", 2e4, 0.1), lin_polar("f", 4e4, 0.3)
    ps = PolarSet([p1, p2])
    with collect_warnings() as w:
        assert ps.at_re("f", 1e6) is p2
    assert w and "1000000" in w[0]


def test_invariant_franky_and_franky2_never_confused():
    ps = PolarSet([lin_polar("franky", 4e4, 0.1), lin_polar("franky 2", 4e4, 0.2)])
    assert ps.foils == ["franky", "franky 2"]
    assert ps.resolve("Franky-2") == "franky 2"
    assert ps.resolve("FRANKY") == "franky"
    assert ps.at("franky_2", 4e4, 1.0) == pytest.approx(0.2)
    assert ps.at("franky", 4e4, 1.0) == pytest.approx(0.1)
    assert len(ps.polars_for("franky")) == 1
    with pytest.raises(InputError, match="franky 2"):
        ps.resolve("frank")


def test_invariant_has_cpmin_and_re_range():
    p_no = Polar("x", 5e4, pd.DataFrame({"alpha_deg": [0, 1], "cl": [0, 0.1], "cd": [0.01, 0.01]}))
    ps = PolarSet([lin_polar("f", 2e4, 0.1), lin_polar("f", 9e4, 0.1), p_no])
    assert ps.has_cpmin("f") and not ps.has_cpmin("x")
    assert ps.re_range("f") == (2e4, 9e4)


def test_robust_type4_and_empty_polars_are_not_used_for_interpolation():
    t4 = Polar("f", 2e5, pd.DataFrame({"alpha_deg": [6.5, 6.5], "re": [2e4, 3e4], "cl": [1, 2]}),
               polar_type=4)
    empty = Polar("f", 5e4, pd.DataFrame({"alpha_deg": [], "cl": []}))
    ps = PolarSet([t4, empty, lin_polar("f", 2e4, 0.1)])
    assert [p.re for p in ps.polars_for("f")] == [2e4]
    assert t4.alpha_deg_fixed == 6.5
    only4 = PolarSet([t4])
    with pytest.raises(InputError, match="no fixed-Re polar"):
        only4.re_range("f")


def test_robust_duplicate_re_keeps_the_fuller_polar_and_warns():
    small = lin_polar("f", 2e4, 0.9, alpha=[0.0, 1.0], source="a.txt")
    big = lin_polar("f", 2e4, 0.1, source="b.txt")
    ps = PolarSet([small, big])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        assert ps.at("f", 2e4, 1.0) == pytest.approx(0.1)
    assert any(issubclass(x.category, AirfoilWarning) and "a.txt" in str(x.message) for x in w)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-2, 2), min_size=4, max_size=12), st.lists(st.floats(-2, 2), min_size=4, max_size=12),
       st.floats(0, 1), st.floats(0, 1))
@pytest.mark.slow
def test_invariant_re_blend_is_between_the_bracketing_polars(y1, y2, wr, wa):
    n = min(len(y1), len(y2))
    a = np.arange(n, dtype=float)
    ps = PolarSet([Polar("f", 1e4, pd.DataFrame({"alpha_deg": a, "cl": y1[:n]})),
                   Polar("f", 3e4, pd.DataFrame({"alpha_deg": a, "cl": y2[:n]}))])
    re = 1e4 + wr * 2e4
    al = wa * (n - 1)
    v = ps.at("f", re, al)
    v1, v2 = ps.at("f", 1e4, al), ps.at("f", 3e4, al)
    assert min(v1, v2) - 1e-12 <= v <= max(v1, v2) + 1e-12
    # at the nodes the polar's own values come back exactly
    k = int(round(al))
    assert ps.at("f", 1e4, float(k)) == y1[k]


# ---- one Ncrit and one Mach per foil ----------------------------------------------------------

def test_robust_polarset_refuses_to_mix_ncrit_within_one_foil():
    ps = PolarSet([lin_polar("f", 5e4, 0.1, ncrit=9.0), lin_polar("f", 1e5, 0.2, ncrit=5.0),
                   lin_polar("g", 5e4, 0.3, ncrit=5.0)])
    with pytest.raises(InputError) as e:
        ps.at("f", 7e4, 2.0)
    assert e.value.field == "ncrit" and "foil f" in str(e.value) and "5, 9" in str(e.value)
    assert ps.at("g", 5e4, 2.0) == pytest.approx(0.6)        # another foil at another Ncrit is fine
    # told which to take, the set uses only those polars (here: clamped to the one Ncrit-9 polar)
    with collect_warnings():
        assert PolarSet(ps.polars, ncrit=9.0).at("f", 1e5, 2.0) == pytest.approx(0.2)
        assert ps.select(ncrit=5).at("f", 5e4, 2.0) == pytest.approx(0.4)
    with pytest.raises(InputError, match="no polar at Ncrit 7") as e:
        ps.select(ncrit=7).at("f", 5e4, 2.0)
    assert e.value.field == "ncrit"


def test_robust_polarset_refuses_to_mix_mach_within_one_foil():
    ps = PolarSet([lin_polar("f", 5e4, 0.1, mach=0.0), lin_polar("f", 1e5, 0.2, mach=0.3)])
    with pytest.raises(InputError) as e:
        ps.polars_for("f")
    assert e.value.field == "mach" and "0, 0.3" in str(e.value)
    with collect_warnings():
        assert ps.select(mach=0.3).at("f", 1e5, 1.0) == pytest.approx(0.2)
        assert ps.select(mach=0.0).select(ncrit=9).at("f", 5e4, 1.0) == pytest.approx(0.1)


def test_invariant_bundled_polars_are_one_setting_per_foil_for_every_caller():
    from airfoil_tool.polars.formats import load_polar_set

    ps = load_polar_set()
    assert len(ps.foils) == 10
    for f in ps.foils:
        assert len(ps.polars_for(f)) == 12
    assert load_polar_set(ncrit=9.0).at("sd7037", 6e4, 4.0) == ps.at("sd7037", 6e4, 4.0)
    with pytest.raises(InputError, match="no polar at Ncrit 5"):
        load_polar_set(ncrit=5.0).at("sd7037", 6e4, 4.0)


def test_invariant_each_foils_grid_equals_the_grid_of_only_its_polars():
    # second method: a set holding one foil's polars alone; spellings of one foil id, type-4,
    # empty and duplicate-Re polars interleaved with the other foils'
    rng = np.random.default_rng(3)
    pols = []
    for i, name in enumerate(["Franky", "franky-2", "SD7037", "rg15", "AG14"]):
        for re in (3e4, 6e4, 9e4):
            pols.append(lin_polar(name, re, k=0.05 + 0.01 * i + re / 1e7, b=0.01 * i))
    pols.append(lin_polar("Franky 2", 12e4, k=0.09))              # same foil as franky-2
    pols.append(lin_polar("SD7037", 6e4, k=0.2, alpha=A[:5]))     # duplicate Re, fewer points
    pols.append(Polar("rg15", 5e4, pd.DataFrame({"alpha_deg": [], "cl": [], "cd": []})))
    pols.append(Polar("AG14", 7e4, pd.DataFrame({"alpha_deg": [3.0, 3.0], "cl": [.3, .3], "cd": [.01, .01],
                                                 "re": [5e4, 6e4]}), polar_type=4))
    pols.append(lin_polar("lonely", 5e4, k=0.1, alpha=[0.0, 1.0, 2.0, 5.0, 6.0]))  # a gap
    order = rng.permutation(len(pols))
    mixed = [pols[i] for i in order]
    ps = PolarSet(mixed)
    from airfoil_tool.ids import foil_key

    probe_re = np.array([2.5e4, 4e4, 6e4, 8e4, 1.1e5, 2e5])
    probe_a = np.array([-4.0, -1.25, 0.0, 3.3, 5.5, 9.9])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for f in ps.foils:
            alone = PolarSet([p for p in mixed if foil_key(p.foil) == foil_key(f)])
            assert [id(p) for p in ps.polars_for(f)] == [id(p) for p in alone.polars_for(f)]
            for col in ("cl", "cd", "cpmin"):
                np.testing.assert_array_equal(ps.at(f, probe_re[:, None], probe_a[None, :], col),
                                              alone.at(f, probe_re[:, None], probe_a[None, :], col))
    assert ps.resolve("franky 2") == "franky-2" and len(ps.polars_for("FRANKY_2")) == 4
    assert np.isnan(ps.at("lonely", 5e4, 3.5)) and ps.at("lonely", 5e4, 1.5) == pytest.approx(0.15)


def test_golden_median_steps_is_numpys_median_of_each_runs_steps():
    from airfoil_tool.polars.model import median_steps

    rng = np.random.default_rng(11)
    sizes = [0, 1, 2, 3, 4, 5, 8, 9, 1, 0, 6]
    runs = [np.sort(rng.choice(np.arange(-40, 80) * 0.25, n, replace=False)) for n in sizes]
    alpha = np.concatenate(runs)
    run = np.repeat(np.arange(len(sizes)), sizes)
    got = median_steps(alpha, run, len(sizes))
    for j, a in enumerate(runs):
        if len(a) < 2:
            assert np.isnan(got[j])
        else:
            assert got[j] == np.median(np.diff(a)), j
