"""Hover BEM (airfoil_tool.bem): momentum = blade element, closed forms, limits.

The golden tests solve the BEM's defining equation per station with scipy's brentq and a Prandtl
loss written here from the textbook formula, so a change of the solver's residual, its loss
(shape, exponent, annulus average) or its annulus widths fails them.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from airfoil_tool.bem import annulus_edges, prandtl_loss, solve_hover
from airfoil_tool.errors import InputError
from airfoil_tool.rotor import Air, Rotor

RHO = 1.225
AIR = Air()
R0, R1 = 0.40, 0.65
R = np.linspace(R0, R1, 30)
C = np.interp(R, [0.40, 0.45, 0.50, 0.65], [0.10, 0.19, 0.285, 0.24])
ROTOR = Rotor(4, R0, R1, R, C)


def thin_airfoil(re, a):
    return 2 * np.pi * np.asarray(a), 0.015 + 0.0 * np.asarray(a) + 1e4 / np.asarray(re) * 0.01


def solve(r, c, omega, B, r0, r1, coeffs, pitch_rad=None, **kw):
    """The BEM of B wings with stations r, chords c (pitch held when given, else alpha_rad)."""
    rot = Rotor(B, r0, r1, r, c, pitch_rad=pitch_rad)
    return solve_hover(rot, AIR, coeffs, omega, **kw)


def momentum_all_wings(res, v_axial=0.0):
    U = v_axial + res.v_i_m_s
    return 4 * np.pi * RHO * res.r_m * res.F * np.abs(U) * res.v_i_m_s


def blade_element_all_wings(res, B):
    W2 = (res.omega_rad_s * res.r_m) ** 2 + (res.v_i_m_s + 0.0) ** 2
    return B * 0.5 * RHO * W2 * np.interp(res.r_m, R, C) * (
        res.cl * np.cos(res.phi_rad) - res.cd * np.sin(res.phi_rad))


def textbook_F(r, phi, B=4, r_root=R0, r_tip=R1):
    """Prandtl's tip x root factor, written here (Glauert; CCBlade's hub form)."""
    s = abs(np.sin(phi))
    f_tip = B / 2 * (r_tip - r) / (r * s)
    f_root = B / 2 * (r - r_root) / (r_root * s)
    return (2 / np.pi * np.arccos(np.exp(-f_tip))) * (2 / np.pi * np.arccos(np.exp(-f_root)))


def section_cl_cd(alpha):
    """A cambered thin section with quadratic drag (scalar alpha, rad)."""
    return 0.3 + 5.7 * alpha, 0.012 + 0.4 * alpha ** 2


def coeffs(re, a):
    cl, cd = section_cl_cd(np.asarray(a, float))
    return cl, cd


def closed_form_phi(r, c, B, alpha_of_phi, F_of_phi):
    """Root of F sin^2(phi) = sigma Cn / 4 in (0, pi/2), Cn = Cl cos(phi) - Cd sin(phi)."""
    sigma = B * c / (2 * np.pi * r)

    def g(phi):
        cl, cd = section_cl_cd(alpha_of_phi(phi))
        return F_of_phi(phi) * np.sin(phi) ** 2 - sigma * (cl * np.cos(phi) - cd * np.sin(phi)) / 4

    return brentq(g, 1e-9, 0.5 * np.pi - 1e-9, xtol=1e-14)


def test_golden_hover_no_loss_alpha_held_is_the_closed_form():
    alpha = np.radians(6.0)
    res = solve_hover(ROTOR, AIR, coeffs, 9.27, alpha_rad=alpha, tip_loss=False, root_loss=False)
    expect = [closed_form_phi(r, c, 4, lambda p: alpha, lambda p: 1.0) for r, c in zip(R, C)]
    np.testing.assert_allclose(res.phi_rad, expect, rtol=1e-8)
    np.testing.assert_allclose(res.v_i_m_s, 9.27 * R * np.tan(expect), rtol=1e-8)


def test_golden_hover_point_loss_pitch_held_is_the_closed_form():
    pitch = np.radians(np.linspace(32.0, 24.0, R.size))
    rot = Rotor(4, R0, R1, R, C, pitch_rad=pitch)
    res = solve_hover(rot, AIR, coeffs, 9.27, loss_average=False)
    inner = range(1, R.size - 1)   # the point factor is 0 at the root and the tip
    for i in inner:
        phi = closed_form_phi(R[i], C[i], 4, lambda p, i=i: pitch[i] - p,
                              lambda p, i=i: textbook_F(R[i], p))
        assert res.phi_rad[i] == pytest.approx(phi, rel=1e-8), i
        assert res.F[i] == pytest.approx(textbook_F(R[i], phi), rel=1e-8)


def test_golden_hover_annulus_loss_is_the_annulus_mean_of_prandtl():
    from scipy.integrate import quad

    alpha = np.radians(7.0)
    res = solve_hover(ROTOR, AIR, coeffs, 9.27, alpha_rad=alpha)
    edges = np.concatenate(([R0], 0.5 * (R[1:] + R[:-1]), [R1]))
    for i in (0, 7, 18, R.size - 1):
        lo, hi = edges[i], edges[i + 1]

        def F_mean(phi, lo=lo, hi=hi):
            return quad(lambda x: textbook_F(x, phi), lo, hi, epsabs=1e-12)[0] / (hi - lo)

        phi = closed_form_phi(R[i], C[i], 4, lambda p: alpha, F_mean)
        # 6-point Gauss against adaptive quadrature: close, not identical, at the end annuli
        assert res.phi_rad[i] == pytest.approx(phi, rel=2e-3 if i in (0, R.size - 1) else 1e-6), i
    assert res.dr_m == pytest.approx(np.diff(edges))


@pytest.mark.parametrize("kw", [
    dict(alpha_rad=np.radians(8.0)),
    dict(alpha_rad=np.radians(8.0), re_speed="omega_r"),
    dict(pitch_rad=np.radians(22.0)),
    dict(pitch_rad=np.radians(np.linspace(30, 15, 30))),
    dict(alpha_rad=np.radians(8.0), loss_average=False),
    dict(pitch_rad=np.radians(20.0), tip_loss=False, root_loss=False),
])
@pytest.mark.parametrize("omega", [3.0, 9.27, 12.0])
def test_invariant_momentum_equals_blade_element_every_station(kw, omega):
    res = solve(R, C, omega, 4, R0, R1, thin_airfoil, **kw)
    mom = momentum_all_wings(res)
    # independent blade-element evaluation from the returned state
    be = blade_element_all_wings(res, 4)
    np.testing.assert_allclose(mom, be, rtol=1e-6, atol=1e-6 * np.abs(be).max())
    np.testing.assert_allclose(4 * res.dT_dr_N_per_m, be, rtol=1e-9, atol=1e-12)
    # pitch - alpha = phi and phi = atan2(v_i, omega r)
    np.testing.assert_allclose(res.pitch_rad - res.alpha_rad, res.phi_rad, atol=1e-12)
    np.testing.assert_allclose(np.tan(res.phi_rad) * omega * R, res.v_i_m_s, rtol=1e-9)
    inner = slice(None) if kw.get("loss_average", True) else slice(1, -1)  # point F is 0 at the ends
    assert np.all((res.F[inner] > 0) & (res.F[inner] <= 1))
    assert np.all(res.v_i_m_s > 0)
    # totals are the annulus sums of the per-station terms
    assert res.thrust_N == pytest.approx(np.sum(mom * res.dr_m), rel=1e-6)
    assert res.power_W == pytest.approx(res.torque_Nm * omega, rel=1e-12)


def test_invariant_momentum_equals_blade_element_in_climb_and_descent():
    for va in (1.5, -0.3):
        res = solve(R, C, 9.27, 4, R0, R1, thin_airfoil, pitch_rad=np.radians(25.0),
                          v_axial_m_s=va)
        U = va + res.v_i_m_s
        W2 = (9.27 * R) ** 2 + U ** 2
        be = 4 * 0.5 * RHO * W2 * C * (res.cl * np.cos(res.phi_rad) - res.cd * np.sin(res.phi_rad))
        np.testing.assert_allclose(momentum_all_wings(res, va), be, rtol=1e-6,
                                   atol=1e-6 * np.abs(be).max())
        np.testing.assert_allclose(np.arctan2(U, 9.27 * R), res.phi_rad, atol=1e-12)


def test_golden_constant_cl_no_drag_no_loss_closed_form():
    # 4 pi r v^2 = B/2 c Cl W^2 cos(phi), W = omega r / cos(phi), tan(phi) = v/(omega r)
    # -> with s = sin(phi): s^2 = k sqrt(1 - s^2), k = B c Cl / (8 pi r)
    cl = 0.9
    res = solve(R, C, 9.27, 4, R0, R1, lambda re, a: (cl + 0 * a, 0 * a),
                      alpha_rad=0.1, tip_loss=False, root_loss=False)
    k = 4 * C * cl / (8 * np.pi * R)
    s2 = 0.5 * (np.sqrt(k ** 4 + 4 * k ** 2) - k ** 2)
    phi = np.arcsin(np.sqrt(s2))
    np.testing.assert_allclose(res.phi_rad, phi, rtol=1e-8)
    np.testing.assert_allclose(res.v_i_m_s, 9.27 * R * np.tan(phi), rtol=1e-8)
    np.testing.assert_array_equal(res.F, 1.0)


def test_golden_small_loading_matches_classical_hover_inflow():
    # light loading: v_i ~ sqrt(dT / (4 pi rho r)) with dT = B 0.5 rho (omega r)^2 c Cl
    cl = 0.01
    res = solve(R, C, 9.27, 4, R0, R1, lambda re, a: (cl + 0 * a, 0 * a),
                      alpha_rad=0.0, tip_loss=False, root_loss=False)
    v = np.sqrt(4 * 0.5 * (9.27 * R) ** 2 * C * cl / (4 * np.pi * R))
    np.testing.assert_allclose(res.v_i_m_s, v, rtol=2e-3)


def test_invariant_zero_lift_gives_zero_inflow_and_pitch_equals_alpha():
    res = solve(R, C, 9.27, 4, R0, R1, lambda re, a: (0 * a, 0.02 + 0 * a),
                      alpha_rad=np.radians(3.0))
    np.testing.assert_array_equal(res.v_i_m_s, 0.0)
    np.testing.assert_allclose(res.pitch_rad, np.radians(3.0), atol=0)
    assert res.thrust_N == pytest.approx(0.0, abs=1e-15)
    assert res.torque_Nm > 0  # drag still costs torque


def test_invariant_negative_lift_gives_downwash_of_opposite_sign():
    pos = solve(R, C, 9.27, 4, R0, R1, thin_airfoil, alpha_rad=np.radians(6.0))
    neg = solve(R, C, 9.27, 4, R0, R1, thin_airfoil, alpha_rad=np.radians(-6.0))
    assert np.all(neg.v_i_m_s < 0) and neg.thrust_N < 0
    assert pos.thrust_N > 0


def test_invariant_prandtl_factor_range_and_limits():
    r = np.linspace(R0, R1, 101)
    for phi in (0.05, 0.3, 1.0):
        F = prandtl_loss(r, R0, R1, 4, phi)
        assert np.all((F[1:-1] > 0) & (F[1:-1] <= 1))
        assert F[0] == 0.0 and F[-1] == 0.0
        # F -> 0 towards the tip, monotonically over the last stations
        assert np.all(np.diff(F[-10:]) < 0)
    # no inflow: no loss (handled without dividing by zero)
    np.testing.assert_allclose(prandtl_loss(r[1:-1], R0, R1, 4, 0.0), 1.0)
    # tip factor alone against the textbook formula
    f = 4 / 2 * (R1 - 0.6) / (0.6 * np.sin(0.2))
    assert prandtl_loss(0.6, 0.0, R1, 4, 0.2) == pytest.approx(2 / np.pi * np.arccos(np.exp(-f)))


def test_robust_no_rotation_no_induced_velocity():
    res = solve(R, C, 0.0, 4, R0, R1, thin_airfoil, pitch_rad=0.3)
    np.testing.assert_array_equal(res.v_i_m_s, 0.0)
    assert res.thrust_N == 0.0 and res.power_W == 0.0
    res = solve(R, C, 0.0, 4, R0, R1, thin_airfoil, pitch_rad=0.3, v_axial_m_s=2.0)
    assert np.all(np.isfinite(res.dT_dr_N_per_m)) and np.all(res.v_i_m_s == 0)


def test_robust_single_station_and_end_stations_are_finite():
    res = solve([0.55], [0.25], 9.27, 4, R0, R1, thin_airfoil, alpha_rad=0.15)
    assert res.dr_m[0] == pytest.approx(R1 - R0)
    assert 0 < res.F[0] < 1 and np.isfinite(res.v_i_m_s[0])
    res = solve(R, C, 9.27, 4, R0, R1, thin_airfoil, alpha_rad=0.15)
    assert np.all(np.degrees(res.phi_rad) < 60)


@pytest.mark.parametrize("make,field", [
    (lambda: solve(R, C, 9.0, 4, R0, R1, thin_airfoil), "pitch_rad"),
    (lambda: solve(R[::-1], C, 9.0, 4, R0, R1, thin_airfoil, alpha_rad=0.1), "stations_m"),
    (lambda: solve(R, -C, 9.0, 4, R0, R1, thin_airfoil, alpha_rad=0.1), "chord_m"),
    (lambda: solve(R + 0.1, C, 9.0, 4, R0, R1, thin_airfoil, alpha_rad=0.1), "stations_m"),
    (lambda: solve(R, C, 9.0, 0, R0, R1, thin_airfoil, alpha_rad=0.1), "n_wings"),
    (lambda: solve(R, C, 9.0, 4, R1, R0, thin_airfoil, alpha_rad=0.1), "r_tip_m"),
    (lambda: solve(R, C, float("nan"), 4, R0, R1, thin_airfoil, alpha_rad=0.1), "omega_rad_s"),
])
def test_robust_bad_arguments_are_input_errors_naming_the_field(make, field):
    with pytest.raises(InputError) as e:
        make()
    assert e.value.field == field


def test_invariant_a_batch_of_states_equals_one_solve_per_state():
    rot = ROTOR.with_pitch(np.radians(np.linspace(34, 26, R.size)))
    om = np.array([0.0, 4.0, 9.27, 12.5])
    va = np.array([0.0, 0.2, 0.0, -0.3])
    batch = solve_hover(rot, AIR, thin_airfoil, om, v_axial_m_s=va)
    for k in range(om.size):
        one = solve_hover(rot, AIR, thin_airfoil, om[k], v_axial_m_s=va[k])
        assert batch.thrust_N[k] == pytest.approx(one.thrust_N, rel=1e-9, abs=1e-12)
        assert batch.torque_Nm[k] == pytest.approx(one.torque_Nm, rel=1e-9, abs=1e-12)
        np.testing.assert_allclose(batch.phi_rad[k], one.phi_rad, atol=1e-9)


def test_invariant_annulus_edges_tile_the_wing():
    e = annulus_edges(R, R0, R1)
    assert e[0] == R0 and e[-1] == R1 and np.all(np.diff(e) > 0)
    assert np.sum(np.diff(e)) == pytest.approx(R1 - R0)


def test_invariant_pitch_held_solve_takes_the_attached_branch_past_a_stall_drop():
    # Cl rises 2*pi*alpha to 1.6 at 14 deg, then drops to 0.8: at a pitch of 30 deg a station has
    # a stalled root (small inflow, alpha past 14 deg) and an attached root (alpha below 14 deg)
    def coeffs(re, a):
        a = np.asarray(a, float)
        cl = np.where(a < np.radians(14.0), 2 * np.pi * a, 0.8)
        return np.minimum(cl, 1.6), np.full(a.shape, 0.02)

    r = np.array([0.5])
    c = np.array([0.25])
    res = solve(r, c, 9.0, 4, 0.4, 0.65, coeffs, pitch_rad=np.radians([30.0]),
                tip_loss=False, root_loss=False)
    alpha = np.degrees(res.alpha_rad[0])
    assert alpha < 14.0                                   # attached
    # and it is a true root: momentum (all wings) equals blade element (per wing x B)
    np.testing.assert_allclose(res.momentum_dT_dr(), 4 * res.dT_dr_N_per_m, rtol=1e-6)
    # the stalled root exists too (the scan skipped it): g changes sign at small inflow
    phi = np.radians(np.linspace(0.5, 30.0, 600))
    a = np.radians(30.0) - phi
    cl, cd = coeffs(None, a)
    mom = 4 * np.pi * 0.5 * np.sin(phi) ** 2
    be = 0.5 * 4 * 0.25 * (cl * np.cos(phi) - cd * np.sin(phi))
    roots = np.flatnonzero(np.diff(np.sign(mom - be)) != 0)
    assert roots.size >= 2 and np.degrees(phi[roots[0]]) < 30.0 - 14.0


def test_golden_swirl_in_hover_is_the_angular_momentum_closed_form():
    # hover, no loss, alpha held, Re from omega r: phi from sin^2 = sigma Cn / 4 as without swirl; the
    # disc swirl w_t = x W with x = B c Ct / (8 pi r sin phi) slows the tangential wind to
    # W cos(phi) = omega r - w_t, so W = omega r / (cos phi + x) and dT = 1/2 rho W^2 c Cn per wing
    alpha = np.radians(7.0)
    base = solve_hover(ROTOR, AIR, coeffs, 9.27, alpha_rad=alpha, tip_loss=False, root_loss=False,
                       re_speed="omega_r")
    sw = solve_hover(ROTOR, AIR, coeffs, 9.27, alpha_rad=alpha, tip_loss=False, root_loss=False,
                     re_speed="omega_r", swirl=True)
    cl, cd = section_cl_cd(alpha)
    for i, (r, c) in enumerate(zip(R, C)):
        phi = closed_form_phi(r, c, 4, lambda p: alpha, lambda p: 1.0)
        s, co = np.sin(phi), np.cos(phi)
        x = 4 * c * (cl * s + cd * co) / (8 * np.pi * r * s)
        W = 9.27 * r / (co + x)
        assert sw.phi_rad[i] == pytest.approx(phi, rel=1e-8)
        assert sw.dT_dr_N_per_m[i] == pytest.approx(0.5 * RHO * W ** 2 * c * (cl * co - cd * s), rel=1e-7)
        assert sw.dQ_dr_Nm_per_m[i] == pytest.approx(0.5 * RHO * W ** 2 * c * (cl * s + cd * co) * r, rel=1e-7)
        assert sw.a_tangential[i] == pytest.approx(x / (co + x), rel=1e-7)
    assert 0.05 < sw.a_tangential.mean() < 0.5
    assert sw.thrust_N < base.thrust_N and sw.torque_Nm < base.torque_Nm


def test_invariant_swirl_satisfies_both_momentum_balances_in_climb():
    rot = ROTOR.with_pitch(np.radians(np.linspace(34, 26, R.size)))
    for va in (0.0, 0.6, -0.2):
        res = solve_hover(rot, AIR, thin_airfoil, 9.27, v_axial_m_s=va, swirl=True)
        U = va + res.v_i_m_s
        w_t = res.a_tangential * 9.27 * R
        # axial: 4 pi r rho F |U| v_i = B dT'; angular: 4 pi r^2 rho F U w_t = B dQ'
        np.testing.assert_allclose(4 * np.pi * R * RHO * res.F * np.abs(U) * res.v_i_m_s,
                                   4 * res.dT_dr_N_per_m, rtol=1e-6)
        ok = res.a_tangential < 0.5 - 1e-9   # where the swirl is not held at its cap
        np.testing.assert_allclose((4 * np.pi * R ** 2 * RHO * res.F * U * w_t)[ok],
                                   (4 * res.dQ_dr_Nm_per_m)[ok], rtol=1e-6)
        np.testing.assert_allclose(np.arctan2(U, 9.27 * R - w_t), res.phi_rad, atol=1e-10)


def test_golden_hover_element_closed_form_is_the_bem_root_without_losses_and_its_merit_is_r_dl_dq():
    from airfoil_tool.bem import hover_inflow_rad, lift_to_torque_merit

    cl, cd = 1.1, 0.03

    def section(re, alpha):
        return np.full(np.shape(alpha), cl), np.full(np.shape(alpha), cd)

    res = solve_hover(ROTOR, Air(), section, 9.27, alpha_rad=np.radians(6.0), tip_loss=False, root_loss=False,
                      re_speed="omega_r")
    sigma = 4 * C / (2 * np.pi * R)
    np.testing.assert_allclose(hover_inflow_rad(cl, cd, sigma), res.phi_rad, rtol=0, atol=1e-9)
    np.testing.assert_allclose(lift_to_torque_merit(cl, cd, sigma), R * res.dT_dr_N_per_m / res.dQ_dr_Nm_per_m,
                               rtol=1e-8)
    # more lift coefficient tilts the wind further: a lower merit at the same Cd
    assert lift_to_torque_merit(1.5, cd, 0.3) < lift_to_torque_merit(0.8, cd, 0.3)
    assert np.isnan(hover_inflow_rad(-0.2, cd, 0.3)) and np.isnan(lift_to_torque_merit(0.5, cd, 0.0))
