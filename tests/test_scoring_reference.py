"""The array scoring core against a plain reference of the paper's J, and its invariants.

The reference below is written from docs/scoring.md and the paper's Eq. (performance score),
J = 0.50 n(Cl/Cd) + 0.30 n(Cl) + 0.20 n(Cp,min), one foil and one point at a time with Python
floats; its points are the polars of ``PolarSet.at_re`` (the whole-polar path of the model), not
the fast lookup the library scores through.
"""

from __future__ import annotations

import statistics
import warnings

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.polars.model import Polar, PolarSet
from airfoil_tool.scoring import ScoreOptions, score, score_at_re, score_groups

RES = (20e3, 45e3, 60e3, 100e3, 145e3, 200e3)


@pytest.fixture(scope="module")
def bundled():
    from airfoil_tool.polars.formats import load_polar_set

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_polar_set()


def _n_ratio_or_minmax(xs):
    """docs/scoring.md 'max' for Cl/Cd and Cl: x / max, min-max when max <= 0."""
    hi = max(xs)
    if hi > 0:
        return [x / hi for x in xs]
    return _n_minmax(xs)


def _n_minmax(xs):
    lo, hi = min(xs), max(xs)
    return [1.0 if not hi > lo else (x - lo) / (hi - lo) for x in xs]


def reference_scores(ps, foils, re, norm="max", sense="reward", weights=(0.5, 0.3, 0.2), window=None):
    """{foil: (alpha*, J*, flags)} at ``re``, straight from the documented method."""
    pts = []  # (foil, alpha, cl, cd, cpmin)
    full = {}
    for f in foils:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            d = ps.at_re(f, re).data
        rows = [(float(a), float(cl), float(cd), float(cp))
                for a, cl, cd, cp in zip(d["alpha_deg"], d["cl"], d["cd"], d["cpmin"])
                if np.isfinite(cl) and np.isfinite(cd) and cd > 0]
        full[f] = [r[0] for r in rows]
        for a, cl, cd, cp in rows:
            if window is None or window[0] - 1e-9 <= a <= window[1] + 1e-9:
                pts.append((f, a, cl, cd, cp))
    w1, w2, w3 = weights
    n1 = (_n_minmax if norm == "minmax" else _n_ratio_or_minmax)([cl / cd for _, _, cl, cd, _ in pts])
    n2 = (_n_minmax if norm == "minmax" else _n_ratio_or_minmax)([cl for _, _, cl, _, _ in pts])
    cps = [cp for *_, cp in pts]
    if norm == "max" and sense == "reward" and min(cps) < 0:
        n3 = [cp / min(cps) for cp in cps]                     # most negative scores 1
    elif norm == "max" and sense == "penalize" and max(cps) < 0:
        n3 = [max(cps) / cp for cp in cps]                     # mildest scores 1
    else:
        s = _n_minmax([-cp for cp in cps])                     # suction magnitude
        n3 = s if sense == "reward" else [1.0 - x for x in s]
    best = {}
    for (f, a, *_), j in zip(pts, (w1 * a + w2 * b + w3 * c for a, b, c in zip(n1, n2, n3))):
        if f not in best or j > best[f][1]:                    # lowest alpha on a tie
            best[f] = (a, j)
    out = {}
    for f, (a, j) in best.items():
        alphas = full[f]
        flags = []
        if a in (alphas[0], alphas[-1]):
            flags.append("alpha-edge")
        elif window is not None:
            inside = [x for x in alphas if window[0] - 1e-9 <= x <= window[1] + 1e-9]
            if a in (inside[0], inside[-1]):
                flags.append("window-edge")
        if len(alphas) >= 3:
            steps = [y - x for x, y in zip(alphas, alphas[1:])]
            i = alphas.index(a)
            near = [steps[i - 1] if i > 0 else 0.0, steps[i] if i < len(steps) else 0.0]
            if max(near) > 1.5 * statistics.median(steps):
                flags.append("gap")
        lo, hi = ps.re_range(f)
        if not lo <= re <= hi:
            flags.append("re-clamped")
        out[f] = (a, j, flags)
    return out


@pytest.mark.parametrize("norm,sense,window", [("max", "reward", None), ("max", "penalize", None),
                                                ("minmax", "reward", None), ("minmax", "penalize", (2, 12)),
                                                ("max", "reward", (-2, 8))])
def test_golden_bundled_polars_match_the_reference_j_at_every_re(bundled, norm, sense, window):
    opts = ScoreOptions(norm=norm, cpmin=sense, alpha_range_deg=window)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = score(bundled, RES, options=opts)
    for re, r in zip(RES, results):
        ref = reference_scores(bundled, bundled.foils, re, norm, sense, window=window)
        best = r.best.by("foil")
        assert set(best) == set(ref)
        for f, (a, j, flags) in ref.items():
            assert best[f]["alpha_deg"] == a, (re, f)
            assert best[f]["J"] == pytest.approx(j, rel=1e-9, abs=1e-12), (re, f)
            assert list(best[f]["flags"]) == flags, (re, f)
        ranked = sorted(ref, key=lambda f: -ref[f][1])
        assert list(r.best["foil"]) == ranked


def test_golden_weights_other_than_the_paper_match_the_reference(bundled):
    foils = ["franky", "sd7037", "s1223", "rg15"]
    for weights in ((1.0, 0.0, 0.0), (0.2, 0.2, 0.6), (0.0, 1.0, 0.0)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rs = score(bundled, [30e3, 75e3], foils, ScoreOptions(weights=weights))
        for r in rs:
            ref = reference_scores(bundled, foils, r.re, weights=weights)
            got = {row["foil"]: (row["alpha_deg"], row["J"]) for row in r.best.records()}
            for f, (a, j, _) in ref.items():
                assert got[f][0] == a and got[f][1] == pytest.approx(j, rel=1e-9)


def test_invariant_foil_order_does_not_change_any_result(bundled):
    names = list(bundled.foils)
    rng = np.random.default_rng(7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = score_groups(bundled, RES, names)
        b = score_groups(bundled, RES, list(rng.permutation(names)))
    for k in range(len(RES)):
        ra = a.result(k).best.sort_by("foil")
        rb = b.result(k).best.sort_by("foil")
        assert ra.equals(rb)


def test_invariant_many_re_at_once_equal_each_re_alone(bundled):
    # one group's normalization must never see another group's points
    opts = ScoreOptions(cpmin="penalize")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        many = score_groups(bundled, RES[::-1], None, opts)
        for k, re in enumerate(RES[::-1]):
            one = score_at_re(bundled, re, None, opts)
            assert many.result(k).best.equals(one.best)
            assert many.result(k).points.equals(one.points)


def _copy(p: Polar, foil: str, cd_factor: float = 1.0) -> Polar:
    d = p.data.to_frame()
    d["cd"] = d["cd"] * cd_factor
    return Polar(foil, p.re, d, mach=p.mach, ncrit=p.ncrit)


def test_invariant_one_cd_factor_for_every_foil_changes_nothing(bundled):
    # Cl/Cd is normalized by the group's max: halving every Cd (exact in binary) leaves J alone
    foils = ["franky", "sd7037", "ag14"]
    keep = [p for p in bundled.polars if p.foil in foils]
    halved = PolarSet([_copy(p, p.foil, 0.5) for p in keep])
    base = PolarSet(keep)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for re in (40e3, 55e3):
            a, b = score_at_re(base, re), score_at_re(halved, re)
            np.testing.assert_array_equal(a.best["J"], b.best["J"])
            assert list(a.best["foil"]) == list(b.best["foil"])
            assert list(a.best["alpha_deg"]) == list(b.best["alpha_deg"])


def test_invariant_a_copy_with_half_the_drag_ranks_first_by_a_known_margin(bundled):
    # with J = n(Cl/Cd) only, the copy of the group's best Cl/Cd foil with Cd / 2 owns the
    # group maximum (J* = 1) and the original scores exactly 1/2 at the same alpha*
    keep = [p for p in bundled.polars if p.foil in ("franky-2", "sd7037", "rg15")]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = score_at_re(PolarSet(keep), 60e3, options=ScoreOptions(weights=(1, 0, 0)))
        top = plain.winner
        twin = [_copy(p, "twin", 0.5) for p in keep if p.foil == top]
        r = score_at_re(PolarSet(keep + twin), 60e3, options=ScoreOptions(weights=(1, 0, 0)))
        best = r.best.by("foil")
        assert r.winner == "twin" and best["twin"]["J"] == 1.0
        assert best[top]["J"] == pytest.approx(0.5, rel=1e-12)
        assert best[top]["alpha_deg"] == best["twin"]["alpha_deg"]
        # with the paper's weights the twin still beats its original (more Cl/Cd, same Cl, Cp,min)
        r2 = score_at_re(PolarSet(keep + twin), 60e3)
        order = list(r2.best["foil"])
        assert order.index("twin") < order.index(top)


def test_golden_left_out_foil_and_clamped_re_in_the_groups_arrays():
    # Q has points only at alpha 0..2 (window 5..8 leaves it out); P's range is 40k..80k
    ps = PolarSet([
        Polar("P", 40e3, pd.DataFrame({"alpha_deg": [4, 6, 8], "cl": [.5, .7, .8], "cd": [.02, .02, .04],
                                       "cpmin": [-1, -2, -3]})),
        Polar("P", 80e3, pd.DataFrame({"alpha_deg": [4, 6, 8], "cl": [.6, .8, .9], "cd": [.02, .02, .04],
                                       "cpmin": [-1, -2, -3]})),
        Polar("Q", 60e3, pd.DataFrame({"alpha_deg": [0, 1, 2], "cl": [.2, .3, .4], "cd": [.01, .01, .01],
                                       "cpmin": [-1, -1, -1]})),
    ])
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        g = score_groups(ps, [30e3, 60e3], None, ScoreOptions(alpha_range_deg=(5, 8)))
    assert g.foils == ("P", "Q")
    assert (g.star[:, 1] == -1).all()                 # Q never has a point in the window
    # Re 30k: P clamped to its 40k polar: Cl/Cd 35 (6 deg) and 20 (8 deg); J at 6 deg:
    j6 = .5 * 1 + .3 * .7 / .8 + .2 * 2 / 3
    assert g.J[g.star[0, 0]] == pytest.approx(j6) and g.alpha_deg[g.star[0, 0]] == 6
    assert "re-clamped" in g.flags[0][0] and "re-clamped" not in g.flags[1][0]
    assert any("Q at Re 30k: no converged point in the alpha window" in m for m in g.warnings[0])
    assert any("outside its polar range" in m for m in g.warnings[0])
    assert not any("outside" in m for m in g.warnings[1])
