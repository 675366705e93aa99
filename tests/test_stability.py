"""Stability of the spinning equilibrium (airfoil_tool.stability): the analytic linearization
against the simulator's own Jacobian, a closed form, and a perturbed time-stepped run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airfoil_tool.errors import InputError
from airfoil_tool.sim import load_vehicle
from airfoil_tool.stability import (AttitudeLoop, attitude_matrix, match_modes, modes, simulator_jacobian,
                                    spin_limit)


@pytest.fixture(scope="module")
def ps():
    from airfoil_tool.polars.formats import load_polar_set

    return load_polar_set(None)


def test_golden_no_lag_attitude_modes_are_the_roots_of_the_complex_characteristic():
    # nu = n_x + i n_y, w = p + i q:  nu' = -i W nu + i w,  w' = (i KP nu - KD w)/I + i a W w
    # -> s^2 + (c + i W - i a W) s + (i W)(c - i a W) + k = 0, c = KD/I, k = KP/I
    v = load_vehicle("paper-sim")
    loop = AttitudeLoop.of(v, tau_m_s=0.0, delay_s=0.0)
    assert loop.Ixx == loop.Iyy or abs(loop.Ixx - loop.Iyy) / loop.Ixx < 0.01
    I = loop.Ixx
    W = 8.0
    loop = AttitudeLoop(I, I, loop.Izz, loop.kp_Nm_rad, loop.kd_Nm_s_rad)
    a, c, k = (loop.Izz - I) / I, loop.kd_Nm_s_rad / I, loop.kp_Nm_rad / I
    roots = np.roots([1.0, c + 1j * W - 1j * a * W, 1j * W * (c - 1j * a * W) + k])
    expect = np.concatenate([roots, roots.conj()])
    got = np.linalg.eigvals(attitude_matrix(loop, W))
    for z in expect:
        assert np.min(np.abs(got - z)) < 1e-9 * abs(z)


@pytest.mark.parametrize("vehicle", ["paper-sim", "config-1", "config-2"])
@pytest.mark.parametrize("lag,delay", [(0.0, 0.0), (0.03, 0.0), (0.0, 0.01), (0.03, 0.02)])
def test_invariant_analytic_and_simulator_jacobian_eigenvalues_agree(ps, vehicle, lag, delay):
    from airfoil_tool.sim.run import build_wing_model
    from airfoil_tool.trim import trim

    v = load_vehicle(vehicle)
    m = build_wing_model(v, None, ps, "paper")
    omega = trim(v, m).omega_rad_s
    loop = AttitudeLoop.of(v, tau_m_s=lag, delay_s=delay)
    an = modes(attitude_matrix(loop, omega))
    J, names = simulator_jacobian(v, m, omega, loop)
    assert len(an) == loop.n_states
    for a, b in match_modes(an, modes(J)):
        za, zb = complex(a.re, a.im), complex(b.re, b.im)
        assert abs(za - zb) <= (0.01 * abs(za) if abs(za) > 0.1 else 0.01)


def test_golden_slow_mode_decay_rate_matches_a_perturbed_time_stepped_run(ps):
    from airfoil_tool.sim.control import Controller
    from airfoil_tool.sim.dynamics import RigidBody
    from airfoil_tool.sim.run import build_wing_model
    from airfoil_tool.stability import _quat_from_tilt
    from airfoil_tool.trim import trim

    v = load_vehicle("paper-sim")
    m = build_wing_model(v, None, ps, "paper")
    t = trim(v, m)
    slow = max(modes(attitude_matrix(AttitudeLoop.of(v), t.omega_rad_s)), key=lambda x: x.re)
    body = RigidBody(v.mass_kg, v.inertia_kg_m2, v.gravity_m_s2)
    ctl = Controller(v)
    q = _quat_from_tilt(0.0, 0.02)
    s = [0.0, 0.0, v.control.target_altitude_m, 0.0, 0.0, 0.0, *q, 0.0, 0.0, t.omega_rad_s]
    L, Mz = t.wing_lift_N, -t.wing_torque_Nm
    dt, tilt, times = 1e-3, [], []
    for k in range(3000):
        f = ctl.command(1e9, s, L, Mz, 0.0)
        loads, _, _ = ctl.motor_loads(f)
        loads = (loads[0], loads[1], loads[2] + L, loads[3], loads[4], loads[5] + Mz)
        s = body.step(s, dt, lambda st: loads)
        qw, qx, qy, qz = s[6:10]
        tilt.append(math.hypot(2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx)))
        times.append((k + 1) * dt)
    t_arr, y = np.array(times), np.log(np.array(tilt))
    late = t_arr > 1.0                                     # the fast mode (-15.7 1/s) has died out
    rate = np.polyfit(t_arr[late], y[late], 1)[0]
    assert rate == pytest.approx(slow.re, rel=0.03)


def test_invariant_lag_and_delay_bring_the_spin_limit_down():
    v = load_vehicle("paper-sim")
    assert spin_limit(AttitudeLoop.of(v, tau_m_s=0.0, delay_s=0.0)) == float("inf")
    lims = [spin_limit(AttitudeLoop.of(v, tau_m_s=tau, delay_s=0.0)) for tau in (0.01, 0.03, 0.05)]
    assert lims[0] > lims[1] > lims[2] > 0
    # at the limit the largest real part crosses zero
    loop = AttitudeLoop.of(v, tau_m_s=0.03, delay_s=0.02)
    w = spin_limit(loop)
    assert max(x.re for x in modes(attitude_matrix(loop, w - 0.05))) < 0
    assert max(x.re for x in modes(attitude_matrix(loop, w + 0.05))) > 0


def test_robust_bad_lag_delay_values_are_refused():
    v = load_vehicle("paper-sim")
    with pytest.raises(InputError) as e:
        AttitudeLoop.of(v, tau_m_s=-0.01)
    assert e.value.field == "tau_m_s"
    with pytest.raises(InputError) as e:
        AttitudeLoop.of(v, delay_s=float("nan"))
    assert e.value.field == "delay_s"
