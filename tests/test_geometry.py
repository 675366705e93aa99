"""Geometry library: NACA analytic cases, normalize/repanel invariants, blending, Franky."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import DATA
from airfoil_tool.errors import InputError
from airfoil_tool.geometry import (Airfoil, blend, load_foil, naca4, naca4_distributions,
                                   read_airfoil, write_selig)

COORDS = DATA / "coordinates"
CANDIDATES = ["ag14", "rg14", "rg15", "s1223", "sd7032", "sd7037", "sd7062", "naca4412"]


def _dense(foil: Airfoil, n: int = 20001) -> np.ndarray:
    sp = foil._spline
    return sp.eval(np.linspace(sp.s[0], sp.s[-1], n))


def _dist_to_outline(pts: np.ndarray, foil: Airfoil) -> np.ndarray:
    """Distance of each point to the (densely sampled) outline spline polyline."""
    from scipy.spatial import cKDTree

    d = _dense(foil)
    near = cKDTree(d).query(pts)[1]                      # nearest polyline vertex of each point
    best = np.full(len(pts), np.inf)
    for k in (-1, 0):                                    # the two segments that share that vertex
        i = np.clip(near + k, 0, len(d) - 2)
        a, ab = d[i], d[i + 1] - d[i]
        ap = pts - a
        t = np.clip(np.sum(ap * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(ap - t[:, None] * ab).T))
    return best


# ---------------------------------------------------------------- NACA: analytic expectations

def test_golden_naca4412_bundled_thickness_and_camber():
    f = load_foil("naca4412")
    t, xt = f.max_thickness
    c, xc = f.max_camber
    assert round(100 * t, 1) == 12.0
    assert round(100 * c, 1) == 4.0
    assert abs(xc - 0.40) < 0.01
    assert f.camber(np.array([0.4]))[0] == pytest.approx(0.040, abs=2e-4)


@pytest.mark.parametrize("code", ["0012", "0009", "0021"])
def test_golden_naca_symmetric_thickness_distribution_is_analytic(code):
    f = naca4(code, 201)
    x = np.linspace(0.0, 1.0, 97)
    yt, _, _ = naca4_distributions(code, x)
    # the foil is measured in the chord frame: x from its leftmost point to the TE midpoint
    np.testing.assert_allclose(f.thickness(x), 2 * yt, atol=2e-5)
    t, xt = f.max_thickness
    assert t == pytest.approx(int(code[2:]) / 100, abs=2e-4)
    assert xt == pytest.approx(0.30, abs=0.005)
    assert np.max(np.abs(f.camber(x))) < 1e-12


def test_golden_naca4412_generated_same_x_mean_line():
    """Camber = mean of the analytic upper and lower surface at the same x (found by root
    finding on the parametric NACA surfaces); at x = 0.4 the mean-line slope is 0, so 4.0%."""
    from scipy.optimize import brentq

    def surf(xi, sgn):
        yt, yc, d = naca4_distributions("4412", np.array([xi]))
        th = np.arctan(d)
        return float((xi - sgn * yt * np.sin(th))[0]), float((yc + sgn * yt * np.cos(th))[0])

    f = naca4("4412", 201)
    x0 = float(f._spline.eval(f._spline.s_xmin)[0])  # leftmost point of the outline (< 0)
    for xc in (0.05, 0.1, 0.25, 0.4, 0.6, 0.9):
        X = x0 + xc * (1 - x0)                       # chord frame: leftmost point -> 0, TE -> 1
        xu = brentq(lambda s: surf(s, 1)[0] - X, 1e-12, 1.0)
        xl = brentq(lambda s: surf(s, -1)[0] - X, 1e-12, 1.0)
        expect = 0.5 * (surf(xu, 1)[1] + surf(xl, -1)[1]) / (1 - x0)
        assert f.camber(np.array([xc]))[0] == pytest.approx(expect, abs=3e-5)
    assert f.camber(np.array([0.4]))[0] == pytest.approx(0.040, abs=1e-4)


def test_golden_naca_le_radius_and_area():
    t = 0.12
    f = naca4("0012", 301)
    assert f.le_radius == pytest.approx(1.1019 * t * t, rel=0.03)
    # area = 2 * integral of y_t over [0, 1]
    a = 2 * 5 * t * (0.2969 * 2 / 3 - 0.1260 / 2 - 0.3516 / 3 + 0.2843 / 4 - 0.1015 / 5)
    assert f.area == pytest.approx(a, rel=2e-3)
    assert f.te_gap == pytest.approx(2 * 5 * t * (0.2969 - 0.1260 - 0.3516 + 0.2843 - 0.1015), rel=1e-3)


# ---------------------------------------------------------------- normalize / LE / repanel

@pytest.mark.parametrize("foil_id", ["sd7037", "s1223"])
def test_invariant_normalize_undoes_scale_rotation_offset(foil_id):
    f = load_foil(foil_id)
    th, k, off = math.radians(25.0), 0.137, np.array([3.2, -1.1])
    r = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    g = Airfoil("moved", f.coords @ r.T * k + off)
    fn, gn = f.normalize(), g.normalize()
    np.testing.assert_allclose(gn.coords, fn.coords, atol=1e-9)
    np.testing.assert_allclose(gn.leading_edge, [0, 0], atol=1e-9)
    np.testing.assert_allclose(gn.trailing_edge, [1, 0], atol=1e-12)
    n = gn.normalization
    assert n.scale == pytest.approx(fn.normalization.scale / k, rel=1e-9)
    assert n.rotation_rad == pytest.approx(fn.normalization.rotation_rad - th, abs=1e-9)
    np.testing.assert_allclose(n.offset, r @ np.array(fn.normalization.offset) * k + off, atol=1e-9)
    # the LE is on the spline, farthest from the TE midpoint, even though min(x) is elsewhere
    d_le = np.hypot(*(g.leading_edge - g.trailing_edge))
    d_all = np.hypot(*(_dense(g) - g.trailing_edge).T)
    assert d_le >= d_all.max() - 1e-12
    assert np.hypot(*(g.leading_edge - g.coords[np.argmin(g.x)])) > 1e-3 * k   # not min(x)


def test_invariant_repanel_stays_on_outline_and_clusters_at_le_and_te():
    f = load_foil("sd7037")
    r = f.repanel(121)
    assert r.n_points == 121
    np.testing.assert_allclose(r.coords[[0, -1]], f.coords[[0, -1]], atol=0)
    assert _dist_to_outline(r.coords, f).max() < 1e-6
    x = np.linspace(0.01, 0.99, 50)
    np.testing.assert_allclose(r.thickness(x), f.thickness(x), atol=2e-4)
    np.testing.assert_allclose(r.camber(x), f.camber(x), atol=2e-4)
    step = np.hypot(*np.diff(r.coords, axis=0).T)
    ile = int(np.argmin(np.hypot(*(r.coords - f.leading_edge).T)))
    assert np.allclose(r.coords[ile], f.leading_edge, atol=1e-12)      # the LE is a node
    mid = step[ile // 2]
    assert step[0] < mid / 3 and step[-1] < mid / 3                      # clustered at the TE
    assert step[ile - 1] < mid / 3 and step[ile] < mid / 3               # and at the LE


def test_robust_repanel_too_few_points():
    with pytest.raises(InputError):
        load_foil("sd7037").repanel(5)


# ---------------------------------------------------------------- blend

def test_invariant_blend_ratio_one_is_a_ratio_zero_is_b():
    a, b = load_foil("s1223"), load_foil("sd7037")
    np.testing.assert_allclose(blend(a, b, 1.0).coords, a.coords, atol=1e-12)
    z = blend(a, b, 0.0)
    assert z.n_points == a.n_points                       # A's node count kept
    assert _dist_to_outline(z.coords, b).max() < 1e-6      # every node on B's outline
    x = np.linspace(0.02, 0.98, 40)
    np.testing.assert_allclose(z.thickness(x), b.thickness(x), atol=2e-4)
    np.testing.assert_allclose(z.camber(x), b.camber(x), atol=2e-4)


@pytest.mark.parametrize("method", ["arc", "camber-thickness"])
def test_invariant_blend_with_itself_is_itself(method):
    a = load_foil("sd7037")
    m = blend(a, a, 0.37, method=method)
    if method == "arc":
        np.testing.assert_allclose(m.coords, a.coords, atol=1e-12)
    x = np.linspace(0.02, 0.98, 40)
    np.testing.assert_allclose(m.thickness(x), a.thickness(x), atol=3e-4)
    np.testing.assert_allclose(m.camber(x), a.camber(x), atol=3e-4)


def test_golden_camber_thickness_blend_is_linear_in_naca_thickness():
    # NACA thickness is linear in t: 40% of 0012 + 60% of 0008 = 0009.6
    m = blend(naca4("0012", 201), naca4("0008", 201), 0.4, method="camber-thickness", points=201)
    x = np.linspace(0.0, 1.0, 51)
    yt, _, _ = naca4_distributions("0012", x)
    np.testing.assert_allclose(m.thickness(x), 2 * yt * 0.096 / 0.12, atol=3e-5)
    assert m.n_points == 201


def test_golden_blend_name_line_and_points_option():
    a, b = load_foil("s1223"), load_foil("sd7037")
    f = blend(a, b, 0.26, name="franky")
    assert f.name == "franky: 26% S1223 + 74% SD7037 (arc)"
    assert blend(a, b, 0.6).name == "60% S1223 + 40% SD7037 (arc)"
    assert blend(a, b, 0.6, points=141).n_points == 141
    assert blend(a, b, 0.5, method="camber-thickness").name.endswith("(camber-thickness)")


@pytest.mark.parametrize("ratio", [-0.1, 1.5, float("nan"), "abc"])
def test_robust_blend_ratio_outside_0_1_names_the_field_not_a_flag(ratio):
    a = load_foil("sd7037")
    with pytest.raises(InputError, match="ratio") as e:
        blend(a, a, ratio)
    assert e.value.field == "ratio" and e.value.option is None and "--" not in str(e.value)


@pytest.mark.parametrize("kw,field", [({"method": "spline"}, "method"), ({"points": 4}, "points"),
                                      ({"points": "many"}, "points")])
def test_robust_blend_bad_method_or_points_names_the_field(kw, field):
    a = load_foil("sd7037")
    with pytest.raises(InputError) as e:
        blend(a, a, 0.5, **kw)
    assert e.value.field == field and "--" not in str(e.value)


@pytest.mark.parametrize("ratio,fid,t_pct,xt,c_pct,xc", [
    (0.26, "franky", 9.9, 0.24, 4.5, 0.45),
    (0.60, "franky-2", 10.8, 0.22, 6.4, 0.46),
])
def test_golden_franky_rebuilds_the_bundled_file_with_the_papers_geometry(ratio, fid, t_pct, xt, c_pct, xc):
    rebuilt = blend(read_airfoil(COORDS / "s1223.dat"), read_airfoil(COORDS / "sd7037.dat"), ratio, name=fid)
    bundled = read_airfoil(COORDS / f"{fid}.dat")
    assert bundled.name == rebuilt.name
    np.testing.assert_allclose(bundled.coords, rebuilt.coords, atol=1e-6)
    t, x_t = bundled.max_thickness
    c, x_c = bundled.max_camber
    assert abs(100 * t - t_pct) <= 0.1 and abs(x_t - xt) <= 0.02
    assert abs(100 * c - c_pct) <= 0.1 and abs(x_c - xc) <= 0.02


# ---------------------------------------------------------------- bundled set / ids

def test_golden_bundled_candidates_present_and_clean():
    for fid in CANDIDATES + ["franky", "franky-2"]:
        f = read_airfoil(COORDS / f"{fid}.dat")
        first = (COORDS / f"{fid}.dat").read_text().splitlines()[0]
        assert first == first.strip() and first == f.name
        assert f.n_points >= 60
        np.testing.assert_allclose(f.normalize().trailing_edge, [1, 0], atol=1e-12)
        assert 0.05 < f.max_thickness[0] < 0.15


def test_invariant_load_foil_uses_the_foil_id_rule():
    ref = load_foil("franky-2").coords
    for alias in ("Franky-2", "FRANKY_2", "franky 2", str(COORDS / "franky-2.dat")):
        np.testing.assert_array_equal(load_foil(alias).coords, ref)
    with pytest.raises(InputError, match="bundled"):
        load_foil("frank")          # never a prefix match
    with pytest.raises(InputError, match="no such file"):
        load_foil("missing/nothing.dat")


@pytest.mark.parametrize("fid", CANDIDATES + ["franky"])
def test_invariant_write_read_roundtrip(tmp_path, fid):
    f = load_foil(fid)
    p = write_selig(f, tmp_path / "x.dat")
    g = read_airfoil(p)
    assert g.name == f.name
    np.testing.assert_allclose(g.coords, f.coords, atol=1e-6)
    with pytest.raises(InputError, match="exists"):
        write_selig(f, p)
    write_selig(f.with_name("renamed"), p, force=True)
    assert read_airfoil(p).name == "renamed"


def test_robust_blend_warns_when_chords_differ():
    from airfoil_tool.errors import collect_warnings

    a = load_foil("sd7037")
    b = Airfoil("big", a.coords * 150.0)          # e.g. millimetres
    with collect_warnings() as w:
        blend(a, b, 0.5)
    assert len(w) == 1 and "normalize" in w[0]
    with collect_warnings() as w:
        blend(a, b.normalize(), 0.5)
    assert w == []


def test_golden_a_foil_upside_down_has_the_opposite_camber():
    from airfoil_tool.geometry import Airfoil, load_foil

    f = load_foil("s1223")
    xy = np.array(f.coords, float)
    flipped = Airfoil(name="s1223-flipped", coords=np.column_stack([xy[:, 0], -xy[:, 1]])[::-1])
    c, x = f.max_camber
    cf, xf = flipped.max_camber
    assert c > 0.05 and cf == pytest.approx(-c, rel=1e-3) and xf == pytest.approx(x, abs=2e-3)


# ---------------------------------------------------------------- the maximum search

@pytest.mark.parametrize("x0", [0.0, 1e-4, 0.3, 0.61803, 1.0])
def test_golden_maximize_finds_an_analytic_peak_to_its_tolerance(x0):
    from airfoil_tool.numerics import maximize_on_chord as _maximize

    calls = []

    def f(x):
        calls.append(np.size(x))
        return 0.1 - 3.0 * (x - x0) ** 2

    fmax, x = _maximize(f)
    # f is flat to rounding (3 dx^2 < half an ulp of 0.1) within 1.5e-9 of the peak
    assert abs(x - x0) <= 3e-9 and fmax == pytest.approx(0.1, abs=1e-17)
    assert len(calls) <= 6 and min(calls) > 1          # a few vectorized passes, no scalar search


def test_golden_maximize_skips_nan_and_keeps_a_sharp_peak():
    from airfoil_tool.numerics import maximize_on_chord as _maximize

    def f(x):     # a kink at 0.4 (not smooth), undefined beyond 0.9
        y = 0.05 - np.abs(x - 0.4)
        return np.where(x > 0.9, np.nan, y)

    fmax, x = _maximize(f)
    assert abs(x - 0.4) <= 1e-10 and abs(fmax - 0.05) <= 1e-10
    assert np.isnan(_maximize(lambda x: np.full(np.shape(x), np.nan))[0])
