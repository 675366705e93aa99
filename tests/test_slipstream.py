"""Golden and invariant tests of the propeller-slipstream geometry (airfoil_tool/slipstream.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airfoil_tool.slipstream import (Propeller, induced_velocity_m_s, wake_depth_m, wake_descent_time_s,
                                     wake_speed_m_s, wing_inflow)

RHO = 1.225


def test_golden_induced_velocity_is_momentum_theory():
    # T = 2 rho A v^2: 1 N on a 0.127 m disc
    v = induced_velocity_m_s(1.0, 0.127, RHO)
    assert 2 * RHO * math.pi * 0.0635 ** 2 * v ** 2 == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("z", [0.0, 0.003, 0.05, 0.4, 3.0])
def test_golden_descent_time_closed_form_equals_the_quadrature_of_one_over_the_wake_speed(z):
    from scipy.integrate import quad

    v, R = 6.4, 0.0635
    ref = quad(lambda s: 1.0 / wake_speed_m_s(s, v, R), 0.0, z, epsabs=1e-14, epsrel=1e-12)[0]
    assert wake_descent_time_s(z, v, R) == pytest.approx(ref, rel=1e-9, abs=1e-15)


def test_invariant_depth_inverts_the_descent_time_and_tends_to_the_far_wake():
    v, R = 5.0, 0.05
    t = np.array([0.0, 1e-4, 0.01, 0.2, 2.0])
    z = wake_depth_m(t, v, R)
    assert np.allclose(wake_descent_time_s(z, v, R), t, rtol=1e-10, atol=1e-14)
    # near the disc the air moves at v_i; far below at 2 v_i, so z / t -> 2 v_i
    assert z[1] / t[1] == pytest.approx(v, rel=1e-2)
    assert wake_speed_m_s(1e3, v, R) == pytest.approx(2 * v, rel=1e-6)
    assert (z[4] - z[3]) / (t[4] - t[3]) == pytest.approx(2 * v, rel=1e-3)


def _placed(height_m, cant_deg=0.0):
    """One propeller at r = 0.5 m, azimuth 90 deg; one wing at azimuth 0 (a quarter turn behind)."""
    return Propeller(r_m=0.5, azimuth_rad=math.pi / 2, height_m=height_m, diameter_m=0.127,
                     cant_rad=math.radians(cant_deg))


def test_golden_a_wing_where_the_wake_passes_gets_the_wake_speed_inside_its_tube_only():
    T, om = 1.2, 10.0
    v = induced_velocity_m_s(T, 0.127, RHO)
    t = (math.pi / 2) / om
    z = float(wake_depth_m(t, v, 0.0635))
    w = float(wake_speed_m_s(z, v, 0.0635))
    Rz = 0.0635 * math.sqrt(v / w)              # continuity: R^2 w = R_disc^2 v_i
    r = np.array([0.30, 0.5 - 0.9 * Rz, 0.5, 0.5 + 0.9 * Rz, 0.5 + 1.1 * Rz, 0.65])
    for cant in (0.0, 10.0):
        inflow, cross = wing_inflow([_placed(z, cant)], [T], [0.0], r, om, RHO, spin_sign=1)
        assert cross[0].lag_rad == pytest.approx(math.pi / 2) and abs(cross[0].offset_m) < 1e-9
        expect = np.where(np.abs(r - 0.5) < Rz, w * math.cos(math.radians(cant)), 0.0)
        assert inflow[0] == pytest.approx(expect, rel=1e-12)


def test_invariant_the_wake_goes_against_the_spin():
    # spinning the other way the wing at azimuth 0 lies three quarters of a turn behind the propeller
    T, om = 1.2, 10.0
    v = induced_velocity_m_s(T, 0.127, RHO)
    z = float(wake_depth_m((math.pi / 2) / om, v, 0.0635))
    r = np.array([0.5])
    assert wing_inflow([_placed(z)], [T], [0.0], r, om, RHO, spin_sign=1)[0][0, 0] > 0
    inflow, cross = wing_inflow([_placed(z)], [T], [0.0], r, om, RHO, spin_sign=-1)
    assert inflow[0, 0] == 0.0 and cross[0].lag_rad == pytest.approx(1.5 * math.pi)


def test_invariant_a_wake_that_passes_above_or_below_its_tube_blows_nothing():
    T, om = 1.2, 10.0
    v = induced_velocity_m_s(T, 0.127, RHO)
    z = float(wake_depth_m((math.pi / 2) / om, v, 0.0635))
    r = np.array([0.5])
    for h in (z - 0.2, z + 0.2, 0.0):
        assert wing_inflow([_placed(h)], [T], [0.0], r, om, RHO)[0][0, 0] == 0.0


@pytest.mark.parametrize("vehicle", ["paper-sim", "config-1", "config-2"])
def test_golden_on_the_presets_every_wake_passes_a_metre_or_more_below_the_next_wing(vehicle):
    """With the propellers in the wing plane, the wake of each propeller has dropped far below its
    tube's radius by the time it reaches the next wing behind it (at the trim's spin and thrust); a
    propeller on a wing's own arm (no lag) is inboard of the wing's root by more than its radius."""
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.run import build_wing_model
    from airfoil_tool.slipstream import vehicle_propellers
    from airfoil_tool.trim import trim

    veh = load_vehicle(vehicle)
    tr = trim(veh, build_wing_model(veh, None, load_polar_set(None), "bemt"))
    assert tr.ok
    props = vehicle_propellers(veh)
    r = np.linspace(0.40, veh.wings.r_tip_m, 26)
    az = [math.radians(a) for a in veh.wings.azimuth_deg]
    for sign in (1, -1):
        inflow, cross = wing_inflow(props, tr.thrust_per_motor_N, az, r, tr.omega_rad_s, veh.air.rho_kg_m3,
                                    spin_sign=sign)
        assert not inflow.any()
        for c in cross:
            p = props[c.propeller]
            if c.lag_rad == 0.0:
                assert r[0] - p.r_m > 0.5 * p.diameter_m
                continue
            v = induced_velocity_m_s(tr.thrust_per_motor_N[c.propeller], props[c.propeller].diameter_m,
                                     veh.air.rho_kg_m3)
            t = c.lag_rad / tr.omega_rad_s
            assert v * t <= c.depth_m <= 2 * v * t          # between the disc's and the far wake's speed
            assert c.depth_m > 10 * c.radius_m
