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


def test_golden_a_wing_where_the_wake_passes_gets_the_wake_profile_inside_its_tube_only():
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
        rho2 = ((r - 0.5) / Rz) ** 2
        expect = np.where(rho2 < 1, 2 * w * (1 - rho2) * math.cos(math.radians(cant)), 0.0)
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


def _paper_sim_model():
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.run import build_wing_model

    veh = load_vehicle("paper-sim")
    return veh, build_wing_model(veh, None, load_polar_set(None), "bemt")


@pytest.mark.parametrize("swirl", [True, False])
def test_golden_a_uniform_inflow_on_every_element_is_a_climb_at_that_speed(swirl):
    """The BEM with the same inflow V on every element solves the rotor climbing at V (a second
    route through the same momentum balance), with and without swirl."""
    from airfoil_tool.bem import solve_hover

    _, m = _paper_sim_model()
    n = m.rotor.n_stations
    for V in (0.3, -0.2):
        a = solve_hover(m.rotor, m.air, m.section, 9.0, v_inflow_m_s=np.full(n, V), swirl=swirl)
        b = solve_hover(m.rotor, m.air, m.section, 9.0, v_axial_m_s=V, swirl=swirl)
        assert a.thrust_N == pytest.approx(b.thrust_N, rel=1e-9) and a.torque_Nm == pytest.approx(b.torque_Nm, rel=1e-9)
        assert np.allclose(a.phi_rad, b.phi_rad, rtol=0, atol=1e-10)


def test_invariant_a_wake_on_part_of_the_wing_lowers_its_lift_there_only():
    """Air from above lowers the inflow-angle margin of the elements it meets: with a downwash on the
    inner third only, those elements lose lift and the others are as before (to the annulus's
    independence in BEM)."""
    _, m = _paper_sim_model()
    n = m.rotor.n_stations
    inflow = np.where(np.arange(n) < n // 3, 1.5, 0.0)
    a, b = m.solve(9.0), m.with_inflow(inflow).solve(9.0)
    inner = inflow > 0
    assert np.all(b.dT_dr_N_per_m[inner] < a.dT_dr_N_per_m[inner])
    assert np.allclose(b.dT_dr_N_per_m[~inner], a.dT_dr_N_per_m[~inner], rtol=1e-6)
    assert b.lift_N < a.lift_N


def test_golden_the_presets_trim_with_their_slipstream_as_without_it():
    """No element of paper-sim lies in a wake, so the trim with the slipstream on is the plain trim."""
    import dataclasses

    from airfoil_tool.slipstream import trim_with_slipstream
    from airfoil_tool.trim import trim

    veh, m = _paper_sim_model()
    on = dataclasses.replace(veh, wings=dataclasses.replace(veh.wings, slipstream=True))
    tr, model = trim_with_slipstream(on, m)
    assert model.inflow_m_s is None
    assert tr.omega_rad_s == trim(veh, m).omega_rad_s


@pytest.mark.slow
def test_e2e_propellers_above_the_wing_where_their_wakes_pass_trim_at_a_fixed_point_through_the_cli(tmp_path):
    """A vehicle file whose propellers sit as high above the wing plane as their wakes fall by the
    next wing, with ``[wings] slipstream = true``: ``airfoil trim`` settles where the inflow of its
    own thrusts and spin gives back that spin, and its lift differs from the slipstream-free trim."""
    import json
    import re
    import shutil

    from inproc import invoke

    from airfoil_tool.paths import designs_dir, vehicles_dir
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.slipstream import element_inflow
    from airfoil_tool.trim import trim

    veh, m = _paper_sim_model()
    plain = trim(veh, m)
    # each propeller (r 0.4 m) leads the next wing by 45 deg: raise the discs to where that wake
    # crosses the wing plane at the plain trim
    v = induced_velocity_m_s(plain.thrust_per_motor_N[0], veh.motors[0].prop_diameter_m, veh.air.rho_kg_m3)
    h = float(wake_depth_m((math.pi / 4) / plain.omega_rad_s, v, 0.5 * veh.motors[0].prop_diameter_m))
    src = (vehicles_dir() / "paper-sim.toml").read_text()
    src = re.sub(r"(?m)^(position_m = \[[^,]+,[^,]+, )0\.0\]", lambda g: f"{g.group(1)}{h:.6f}]", src)
    src = src.replace('table = "paper-wing.csv"', 'table = "paper-wing.csv"\nslipstream = true')
    shutil.copy(designs_dir() / "paper-wing.csv", tmp_path / "paper-wing.csv")
    (tmp_path / "high.toml").write_text(src)
    (tmp_path / "plain.toml").write_text(src.replace("slipstream = true", "slipstream = false"))
    high = load_vehicle(str(tmp_path / "high.toml"))
    assert high.wings.slipstream and all(mo.position_m[2] == pytest.approx(h, abs=1e-6) for mo in high.motors)

    runs = {}
    for name in ("high", "plain"):
        r = invoke("trim", "--vehicle", tmp_path / f"{name}.toml", "--json")
        assert r.returncode == 0, r.stderr
        runs[name] = json.loads(r.stdout)["results"][0]
    assert runs["plain"]["omega_rad_s"] == pytest.approx(plain.omega_rad_s, rel=1e-9)
    tr = runs["high"]
    # a fixed point: the inflow of the trim's own thrusts and spin, flown, gives back that spin
    inflow = element_inflow(high, m.rotor.r_m, tr["thrust_per_motor_N"], tr["omega_rad_s"])
    assert inflow.max() > 1.0
    assert trim(high, m.with_inflow(inflow)).omega_rad_s == pytest.approx(tr["omega_rad_s"], abs=1e-5)
    assert abs(tr["wing_lift_N"] - runs["plain"]["wing_lift_N"]) > 0.01


def test_invariant_the_momentum_thrust_of_a_solve_with_inflow_counts_the_inflow():
    """The annulus momentum thrust 4 pi rho r F |U| v_i (U = climb + inflow + v_i) matches the blade
    elements' thrust with an inflow on part of the wing, as it does without one."""
    from airfoil_tool.bem import solve_hover

    _, m = _paper_sim_model()
    n = m.rotor.n_stations
    inflow = np.where(np.arange(n) < n // 3, 1.5, 0.0)
    res = solve_hover(m.rotor, m.air, m.section, 9.0, v_inflow_m_s=inflow, tip_loss=False, root_loss=False)
    np.testing.assert_allclose(res.momentum_dT_dr(), m.rotor.n_wings * res.dT_dr_N_per_m, rtol=1e-6)
