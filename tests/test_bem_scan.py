"""The hover branch scan of the pitch-held BEM (airfoil_tool.bem.bracket) and the section evaluator it
leans on (airfoil_tool.polars.section).

In hover the scan evaluates only the points whose sign the envelope of the polars over Re leaves
open; the second method is the same solve with the section handed over as a plain function, which
has no envelope, so every one of the scan's points is evaluated. The two must give the same root
on the paper's wing with the bundled polars, with and without swirl, attached, stalled and
negatively loaded, one state or a batch; and the fast path's root must satisfy both momentum
balances written here (so dropping the swirl term from the residual fails too).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.bem import BRANCH_SCAN_POINTS, solve_hover
from airfoil_tool.polars.model import Polar, PolarSet
from airfoil_tool.polars.section import SectionPolars

SPINS = (2.0, 9.27, 20.0)
#: pitch changes [deg] of the paper's wing, root to tip: as designed, stalled, twisted down to a
#: negative loading outboard
OFFSETS = ((0.0, 0.0), (12.0, 12.0), (0.0, -45.0))


def with_offset(rotor, offset_deg):
    x = (rotor.r_m - rotor.r_root_m) / (rotor.r_tip_m - rotor.r_root_m)
    return rotor.with_pitch(rotor.pitch_rad + np.radians(np.interp(x, [0.0, 1.0], offset_deg)))


@pytest.fixture(scope="module")
def paper_wing():
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.run import build_wing_model

    v = load_vehicle("paper-sim")
    m = build_wing_model(v, None, load_polar_set(None), "bemt")
    return m.rotor, v.air, m.section


class Counting:
    """The section, counting the points it is asked for; ``envelope`` False hides its Re envelope."""

    def __init__(self, section, envelope: bool):
        self.section, self.points = section, 0
        if envelope:
            self.re_envelope = section.re_envelope

    def __call__(self, re, alpha):
        self.points += np.size(re)
        return self.section(re, alpha)


def both(rotor, air, section, omega, swirl):
    fast, full = Counting(section, True), Counting(section, False)
    a = solve_hover(rotor, air, fast, omega, swirl=swirl, tol=1e-8)
    b = solve_hover(rotor, air, full, omega, swirl=swirl, tol=1e-8)
    return a, b, fast.points, full.points


def scan_sign_changes(rotor, air, section, omega, swirl):
    """Sign changes per station of the BEM's residual on the scan's points in [0, pi/2)."""
    from airfoil_tool.bem import _Problem, residual

    n = rotor.n_stations
    omr = np.array([[omega]]) * rotor.r_m
    prob = _Problem(rotor=rotor, air=air, section=section, held=np.asarray(rotor.pitch_rad, float),
                    hold_alpha=False, re_speed="W", swirl=swirl, tip=True, root=True, average=True,
                    omr=omr, va=np.zeros((1, 1)), turning=omr > 0, lam=np.zeros((1, n)),
                    four_pi_r=4 * np.pi * rotor.r_m, half_bc=0.5 * rotor.n_wings * rotor.chord_m,
                    re_fixed=air.rho_kg_m3 * omr * rotor.chord_m / air.mu_Pa_s)
    phi = np.linspace(0.0, 0.5 * np.pi, BRANCH_SCAN_POINTS + 1)[:-1, None, None] * np.ones((1, 1, n))
    g = residual(phi, prob)[0][:, 0, :]
    return np.sum(np.diff(np.sign(g), axis=0) != 0, axis=0)


@pytest.mark.parametrize("swirl", [True, False])
@pytest.mark.parametrize("offset_deg", OFFSETS)
@pytest.mark.slow
def test_golden_hover_scan_finds_the_full_scans_root_on_the_paper_wing(paper_wing, swirl, offset_deg):
    rotor, air, section = paper_wing
    rot = with_offset(rotor, offset_deg)
    evaluated = []
    for omega in (*SPINS, np.geomspace(0.5, 60.0, 14)):
        a, b, n_fast, n_full = both(rot, air, section, omega, swirl)
        np.testing.assert_allclose(a.phi_rad, b.phi_rad, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.thrust_N, b.thrust_N, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(a.torque_Nm, b.torque_Nm, rtol=1e-12, atol=1e-15)
        evaluated.append(n_fast / n_full)
    assert max(evaluated) < 0.5, evaluated    # the envelope settles most of the scan's points


def test_invariant_the_scan_cases_include_several_roots_and_negative_loading(paper_wing):
    # the cases above are not all single-rooted: the stalled wing has stations with several sign
    # changes on the scan (the attached root is the one nearest pi/2), the twisted-down one has
    # stations with negative loading (the scan runs towards -pi/2)
    rotor, air, section = paper_wing
    stalled = with_offset(rotor, OFFSETS[1])
    assert np.any(scan_sign_changes(stalled, air, section, 9.27, True) >= 2)
    down = with_offset(rotor, OFFSETS[2])
    res = solve_hover(down, air, section, 9.27, swirl=True, tol=1e-8)
    assert np.any(res.phi_rad < 0) and np.any(res.phi_rad > 0)


@pytest.mark.parametrize("offset_deg", OFFSETS[:2])
def test_invariant_hover_scan_root_satisfies_both_momentum_balances_with_swirl(paper_wing, offset_deg):
    rotor, air, section = paper_wing
    rot = with_offset(rotor, offset_deg)
    B, rho, r, om = rot.n_wings, air.rho_kg_m3, rot.r_m, 9.27
    res = solve_hover(rot, air, section, om, swirl=True, tol=1e-10)
    U = res.v_i_m_s
    w_t = res.a_tangential * om * r
    # axial: 4 pi r rho F |U| v_i = B dT'; angular: 4 pi r^2 rho F U w_t = B dQ' (swirl below its cap)
    np.testing.assert_allclose(4 * np.pi * r * rho * res.F * np.abs(U) * res.v_i_m_s,
                               B * res.dT_dr_N_per_m, rtol=1e-6, atol=1e-9)
    ok = res.a_tangential < 0.5 - 1e-9
    assert ok.sum() >= rot.n_stations - 2
    np.testing.assert_allclose((4 * np.pi * r ** 2 * rho * res.F * U * w_t)[ok], (B * res.dQ_dr_Nm_per_m)[ok],
                               rtol=1e-6, atol=1e-9)
    assert np.all(res.a_tangential[ok] > 0.01)       # the swirl is there
    # the coefficients are the section's at the Re of one swirl update: Re of omega r / cos(phi), its
    # swirl ratio x, then the Re of W = omega r / (cos(phi) + x)
    s, co = np.sin(res.phi_rad), np.cos(res.phi_rad)
    c, mu = rot.chord_m, air.mu_Pa_s
    cl1, cd1 = section(rho * om * r / co * c / mu, res.alpha_rad)
    x1 = B * c * (cl1 * s + cd1 * co) / (8 * np.pi * r * res.F * s)
    x1 = np.clip(x1, -np.abs(co), np.abs(co))
    cl2, cd2 = section(rho * om * r / (co + x1) * c / mu, res.alpha_rad)
    np.testing.assert_allclose(res.cl, cl2, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.cd, cd2, rtol=1e-9, atol=1e-12)
    assert np.max(np.abs(cl2 - cl1)) > 1e-3          # (and that Re matters here)


# ------------------------------------------------------------------------- section evaluator

def _polar(name, re, alphas, k):
    a = np.asarray(alphas, float)
    cl = k * (0.3 + 0.1 * a - 0.004 * a ** 2) + 0.05 * np.log(re / 5e4) * np.cos(a / 3.0)
    cd = 0.012 + 0.0006 * a ** 2 * (5e4 / re) ** (0.4 * k)
    return Polar(name, re, pd.DataFrame({"alpha_deg": a, "cl": cl, "cd": cd}))


@pytest.fixture(scope="module")
def two_foils():
    a = np.arange(-6.0, 14.01, 0.5)
    nodes = (3e4, 5e4, 8e4, 1.2e5)
    return PolarSet([_polar("foilA", re, a, 1.0) for re in nodes] + [_polar("foilC", re, a, 1.6) for re in nodes])


def test_golden_foils_sharing_re_nodes_are_each_their_own_polars(two_foils):
    rng = np.random.default_rng(4)
    re = rng.uniform(1e4, 2e5, (50, 4))
    al = np.radians(rng.uniform(-40.0, 40.0, (50, 4)))
    mixed = SectionPolars(two_foils, ["foilA", "foilC", "foilC", "foilA"])
    only_a = SectionPolars(two_foils, ["foilA"] * 4)
    only_c = SectionPolars(two_foils, ["foilC"] * 4)
    pick = np.array([True, False, False, True])
    got = mixed.evaluate(re, al)
    for name in ("cl", "cd", "alpha_ok", "re_ok", "in_gap"):
        a, c = getattr(only_a.evaluate(re, al), name), getattr(only_c.evaluate(re, al), name)
        np.testing.assert_array_equal(getattr(got, name), np.where(pick, a, c))
    # and on a node, inside the range, it is the polar's own value
    cl = mixed(np.full(4, 5e4), np.radians(np.full(4, 4.5)))[0]
    assert cl[1] == pytest.approx(1.6 * (0.3 + 0.45 - 0.004 * 4.5 ** 2), abs=1e-9)
    assert cl[0] == pytest.approx(0.3 + 0.45 - 0.004 * 4.5 ** 2, abs=1e-9)


def test_golden_re_envelope_is_the_extremes_over_the_polars_and_bounds_every_re(two_foils):
    rng = np.random.default_rng(5)
    sp = SectionPolars(two_foils, ["foilA", "foilC", "foilA"])
    al = np.radians(rng.uniform(-90.0, 90.0, (200, 3)))
    phi = rng.uniform(-1.5, 1.5, (200, 3))
    a, b = np.cos(phi), -np.sin(phi)
    lo, hi = sp.re_envelope(al, a, b)
    # the extremes are taken on the polars' own Re (the evaluator is linear in Re between them)
    at_nodes = [a * cl + b * cd for cl, cd in (sp(np.full(al.shape, re), al) for re in (3e4, 5e4, 8e4, 1.2e5))]
    np.testing.assert_allclose(lo, np.min(at_nodes, axis=0), rtol=0, atol=1e-14)
    np.testing.assert_allclose(hi, np.max(at_nodes, axis=0), rtol=0, atol=1e-14)
    # and they bound every Re, inside the range and clamped beyond it
    for re in np.geomspace(5e3, 5e5, 61):
        cl, cd = sp(np.full(al.shape, re), al)
        y = a * cl + b * cd
        assert np.all(y >= lo - 1e-12) and np.all(y <= hi + 1e-12)
    assert np.mean(hi - lo) > 1e-3      # the Re dependence is not trivial here


# ------------------------------------------------------------------------- the compiled scan

#: states of the compiled-scan cases: spin rates [rad/s] x climb speeds [m/s] (hover, climb, descent)
STATES = [(w, v) for w in (0.0, 2.0, 9.27, 20.0, 45.0) for v in (-0.6, -0.1, 0.0, 0.05, 0.4)]


def _solve(rotor, air, section, scan, **kw):
    om = np.array([w for w, _ in STATES])
    va = np.array([v for _, v in STATES])
    return solve_hover(rotor, air, section, om, v_axial_m_s=va, tol=1e-8, scan=scan, **kw)


@pytest.mark.parametrize("kw", [dict(swirl=True), dict(swirl=False), dict(swirl=True, loss_average=False),
                                dict(swirl=True, tip_loss=False, root_loss=False),
                                dict(swirl=True, re_speed="omega_r")])
@pytest.mark.parametrize("offset_deg", OFFSETS)
@pytest.mark.slow
def test_golden_compiled_solve_gives_the_numpy_solve_to_rounding(paper_wing, kw, offset_deg):
    # the second method is the numpy solve: the same scan cell, the same secant steps; only libm's
    # sin/exp/acos against numpy's own separate them
    pytest.importorskip("numba")
    rotor, air, section = paper_wing
    rot = with_offset(rotor, offset_deg)
    a = _solve(rot, air, section, "numpy", **kw)
    b = _solve(rot, air, section, "compiled", **kw)
    np.testing.assert_allclose(b.phi_rad, a.phi_rad, rtol=0, atol=1e-11)
    for name in ("v_i_m_s", "thrust_N", "torque_Nm", "cl", "cd", "F", "a_tangential"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-10, atol=1e-13, err_msg=name)
    assert b.residual == pytest.approx(a.residual, rel=1e-6, abs=1e-12)
    # one state at a time gives the batch's numbers (a state's value does not depend on its batch)
    for k in (3, 12, 17):
        one = solve_hover(rot, air, section, STATES[k][0], v_axial_m_s=STATES[k][1], tol=1e-8,
                          scan="compiled", **kw)
        assert one.thrust_N == b.thrust_N[k] and one.torque_Nm == b.torque_Nm[k]


def _problem(rotor, air, section, omega, v_axial, swirl):
    from airfoil_tool.bem import _Problem

    n = rotor.n_stations
    omr = np.asarray(omega, float)[:, None] * rotor.r_m
    va = np.asarray(v_axial, float)[:, None]
    return _Problem(rotor=rotor, air=air, section=section, held=np.asarray(rotor.pitch_rad, float),
                    hold_alpha=False, re_speed="W", swirl=swirl, tip=True, root=True, average=True,
                    omr=omr, va=va, turning=omr > 0, lam=va / omr * np.ones((1, n)),
                    four_pi_r=4 * np.pi * rotor.r_m, half_bc=0.5 * rotor.n_wings * rotor.chord_m,
                    re_fixed=air.rho_kg_m3 * omr * rotor.chord_m / air.mu_Pa_s)


@pytest.mark.parametrize("offset_deg", OFFSETS)
@pytest.mark.slow
def test_golden_compiled_scan_index_is_the_last_grid_point_beyond_phi0_on_g0s_side(paper_wing, offset_deg):
    # the second method: the residual on every grid point, one station and state at a time, in a
    # plain loop; the kernel skips the points its Re bounds decide, so this also holds the bounds
    pytest.importorskip("numba")
    from airfoil_tool.bem import compiled_last_on_side, residual, scan_grid

    rotor, air, section = paper_wing
    rot = with_offset(rotor, offset_deg)
    om = np.array([2.0, 9.27, 9.27, 30.0])
    va = np.array([0.3, -0.4, 0.0, 1.5])
    prob = _problem(rot, air, section, om, va, swirl=True)
    phi0 = np.arctan2(va[:, None] * np.ones((1, rot.n_stations)), prob.omr)
    g0 = residual(phi0, prob)[0]
    got = compiled_last_on_side(prob, phi0, g0, np.zeros(phi0.shape, bool))
    Xp = scan_grid(prob)[0]
    hits = 0
    for m in range(len(om)):
        sign = np.where(g0[m] <= 0, 1.0, -1.0)
        one = _problem(rot, air, section, om[m:m + 1], va[m:m + 1], swirl=True)
        G = residual(sign[None, None, :] * Xp[:, None, None], one)[0][:, 0, :]      # every point
        for i in range(rot.n_stations):
            want = -1
            for k in range(Xp.size - 1, -1, -1):
                if not Xp[k] > sign[i] * phi0[m, i]:
                    break
                if np.sign(G[k, i]) == np.sign(g0[m, i]):
                    want = k
                    break
            assert got[m, i] == want, (m, i)
            hits += want >= 0
    assert hits > rot.n_stations     # (the roots are inside the grid, not all at phi0)


def test_robust_scan_option_is_checked_naming_the_field(paper_wing):
    from airfoil_tool.errors import InputError

    rotor, air, section = paper_wing
    with pytest.raises(InputError) as err:
        solve_hover(rotor, air, section, 9.27, scan="fast")
    assert err.value.field == "scan"
    with pytest.raises(InputError) as err:      # a plain function has no tables to compile against
        solve_hover(rotor, air, lambda re, al: section(re, al), 9.27, scan="compiled")
    assert err.value.field == "section"
    # auto with a plain function section is the numpy scan, with no error
    assert solve_hover(rotor, air, lambda re, al: section(re, al), 9.27, scan="auto").thrust_N > 0


@pytest.mark.slow
def test_golden_compiled_solve_with_a_slipstream_inflow_is_the_numpy_solve(paper_wing):
    # an external axial inflow on part of the span (a propeller's wake) makes the climb ratio differ
    # from station to station within one state
    pytest.importorskip("numba")
    rotor, air, section = paper_wing
    inflow = np.where((rotor.r_m > 0.45) & (rotor.r_m < 0.55), 2.5, 0.0)
    kw = dict(v_axial_m_s=np.array([0.0, 0.2, -0.3]), tol=1e-8, swirl=True, v_inflow_m_s=inflow)
    a = solve_hover(rotor, air, section, np.array([6.0, 9.27, 12.0]), scan="numpy", **kw)
    b = solve_hover(rotor, air, section, np.array([6.0, 9.27, 12.0]), scan="compiled", **kw)
    np.testing.assert_allclose(b.phi_rad, a.phi_rad, rtol=0, atol=1e-11)
    np.testing.assert_allclose(b.thrust_N, a.thrust_N, rtol=1e-10)
    np.testing.assert_allclose(b.torque_Nm, a.torque_Nm, rtol=1e-10)
    assert np.ptp(a.phi_rad[1]) > 0.05           # (the wake moves the inflow where it falls)


@pytest.mark.slow
def test_invariant_the_warmed_kernel_serves_every_solve_without_compiling_again(paper_wing):
    # a read-only or non-contiguous argument is another type to numba: a second compile (seconds,
    # in every worker of a batch) would follow the load that warm() made before forking
    pytest.importorskip("numba")
    from airfoil_tool.bemscan import _solve, warm

    rotor, air, section = paper_wing
    warm()
    for kw in (dict(swirl=True), dict(swirl=False, loss_average=False), dict(tip_loss=False, root_loss=False),
               dict(re_speed="omega_r"), dict(v_axial_m_s=np.array([0.3, -0.2]))):
        solve_hover(rotor, air, section, np.array([4.0, 9.27]), tol=1e-8, scan="compiled", **kw)
        solve_hover(rotor, air, section, 9.27, tol=1e-8, scan="compiled", **kw)
    assert len(_solve.signatures) == 1
