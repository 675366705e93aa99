"""Physics of the spinning-hover simulator against independent answers (analytic cases, a second
integrator, momentum theory by hand)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.errors import InputError
from airfoil_tool.polars.model import Polar, PolarSet
from airfoil_tool.sim import load_vehicle, vehicle_from_dict
from airfoil_tool.polars.section import SectionPolars
from airfoil_tool.rotor import Air
from airfoil_tool.sim.aero import WingLoadTable, WingModel, wing_rotor
from airfoil_tool.sim.control import Controller, motor_unit_loads
from airfoil_tool.sim.dynamics import G, RigidBody, initial_state
from airfoil_tool.sim.power import power_budget
from airfoil_tool.sim.run import compiled_available, simulate

PAPER_I = [[0.0319, 0, 0], [0, 0.0320, 0], [0, 0, 0.0598]]


def linear_polars(foils=("sd7037", "franky"), res=(20e3, 40e3, 60e3, 80e3, 100e3, 150e3),
                  cl_of=None, cd_of=None, a_lo=-6.0, a_hi=16.0):
    """A hand-made PolarSet: Cl, Cd smooth in alpha and Re (or given functions of alpha)."""
    out = []
    for f in foils:
        for re in res:
            a = np.arange(a_lo, a_hi + 1e-9, 0.5)
            cl = cl_of(a) if cl_of else 0.4 + 0.1 * a * (1 + 0.1 * np.log(re / 6e4))
            cd = cd_of(a) if cd_of else 0.015 + 0.0008 * a ** 2 * (6e4 / re) ** 0.3
            out.append(Polar(foil=f, re=re, data=pd.DataFrame({"alpha_deg": a, "cl": cl, "cd": cd})))
    return PolarSet(out)


def paper_table():
    return pd.DataFrame({"r_m": [0.40, 0.45, 0.50, 0.55, 0.60, 0.65],
                         "chord_m": [0.10, 0.19, 0.285, 0.27, 0.255, 0.24],
                         "foil": ["sd7037"] + ["franky"] * 5,
                         "alpha_deg": [8.6, 10.5, 10.0, 10.0, 10.0, 10.0],
                         "pitch_deg": [18.0, 19.0, 17.0, 16.0, 15.5, 15.0]})


def wing_model(table, ps, model, n_wings=4, elements=30):
    rotor = wing_rotor(table, n_wings, elements)
    return WingModel(rotor, Air(), SectionPolars(ps, rotor.foil), model)


def wingless(**over):
    doc = {"name": "bare", "mass_kg": 0.8, "inertia_kg_m2": [0.0319, 0.032, 0.0598],
           "motors": [{"position_m": [0.4 * math.cos(math.radians(a)), 0.4 * math.sin(math.radians(a)), 0.0],
                       "cant_deg": 44.0, "thrust_max_N": 4.0, "prop_diameter_m": 0.1}
                      for a in (45, 135, 225, 315)]}
    for k, v in over.items():
        doc[k] = v
    return vehicle_from_dict(doc)


# ------------------------------------------------------------------ rigid body

def test_golden_free_fall_with_motors_off():
    b = RigidBody(0.8, PAPER_I)
    s = initial_state(100.0)
    for _ in range(1000):
        s = b.step(s, 1e-3, lambda st: (0, 0, 0, 0, 0, 0))
    assert s[2] == pytest.approx(100.0 - 0.5 * G * 1.0 ** 2, abs=1e-9)
    assert s[5] == pytest.approx(-G * 1.0, abs=1e-9)


@pytest.mark.slow
def test_invariant_torque_free_body_conserves_momentum_and_energy():
    b = RigidBody(0.8, PAPER_I)
    s = initial_state(0.0)
    s[10:13] = [0.3, -0.2, 9.27]
    H0 = np.array(b.angular_momentum_world(s))
    E0 = b.rotational_energy(s)
    zero = (0, 0, 0, 0, 0, 0)
    for _ in range(10000):  # 10 s at 1 ms
        s = b.step(s, 1e-3, lambda st: zero)
    H = np.array(b.angular_momentum_world(s))
    assert np.linalg.norm(H - H0) / np.linalg.norm(H0) < 1e-6
    assert abs(b.rotational_energy(s) - E0) / E0 < 1e-6
    # the body really precesses (the test is not trivial)
    assert abs(s[10] - 0.3) > 1e-3 or abs(s[11] + 0.2) > 1e-3


@pytest.mark.slow
def test_golden_spin_up_against_quadratic_drag_settles_at_sqrt_tau_over_k():
    b = RigidBody(0.8, PAPER_I)
    tau, k = 1.0, 0.0125
    s = initial_state(0.0)
    for _ in range(8000):
        s = b.step(s, 1e-3, lambda st: (0, 0, 0, 0, 0, tau - k * st[12] * abs(st[12])))
    assert s[12] == pytest.approx(math.sqrt(tau / k), rel=1e-6)
    # and the transient matches the closed form omega = w_inf tanh(t sqrt(tau k) / I)
    s = initial_state(0.0)
    for _ in range(300):
        s = b.step(s, 1e-3, lambda st: (0, 0, 0, 0, 0, tau - k * st[12] * abs(st[12])))
    w_inf = math.sqrt(tau / k)
    assert s[12] == pytest.approx(w_inf * math.tanh(0.3 * math.sqrt(tau * k) / 0.0598), rel=1e-8)


# ------------------------------------------------------------------ motors, control

def test_golden_paper_yaw_moment_per_newton():
    v = load_vehicle("paper-sim")
    F, M, mzc, mzr = motor_unit_loads(v)
    a = math.radians(44)
    for i in range(4):
        assert F[i][2] == pytest.approx(math.cos(a))                      # F_z = f cos(a)
        assert mzc[i] == pytest.approx(0.40 * math.sin(a), rel=1e-5)      # f sin(a) l
        assert mzr[i] == pytest.approx(0.015 * math.cos(a), rel=1e-5)     # 0.015 m f cos(a)
    assert sum(F[i][0] for i in range(4)) == pytest.approx(0, abs=1e-12)  # tangential forces cancel


ENGINES = ["python", pytest.param("compiled", marks=pytest.mark.skipif(not compiled_available(),
                                                                     reason="numba is not installed"))]


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.slow
def test_golden_hover_without_wings_needs_thrust_equal_weight(engine):
    v = wingless(initial={"altitude_m": 1.5})
    r = simulate(v, duration_s=2.0, engine=engine)
    assert r.info["engine"] == engine
    W = 0.8 * G
    assert r.steady["motor_thrust_vertical_N"] == pytest.approx(W, rel=1e-9)
    assert r.steady["motor_thrust_total_N"] == pytest.approx(W / math.cos(math.radians(44)), rel=1e-9)
    assert r.steady["altitude_m"] == pytest.approx(1.5, abs=1e-9)
    assert r.steady["wing_lift_N"] == 0.0


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.slow
def test_golden_altitude_step_matches_a_second_integrator(engine):
    from scipy.integrate import solve_ivp

    v = wingless(initial={"altitude_m": 1.0})
    r = simulate(v, duration_s=8.0, engine=engine)
    kp, kd, m = 5.0, 20.0, 0.8

    def f(t, y):
        x = min(max(t / 3.0, 0.0), 1.0)
        s = x * x * (3 - 2 * x)
        return [y[1], s * (kp * (1.5 - y[0]) - kd * y[1]) / m]

    sol = solve_ivp(f, (0, 8.0), [1.0, 0.0], rtol=1e-10, atol=1e-12, dense_output=True)
    h = r.history
    for t in (2.0, 5.0, 8.0):
        z = float(h.loc[(h["t_s"] - t).abs().idxmin(), "z_m"])
        assert z == pytest.approx(float(sol.sol(t)[0]), abs=2e-5)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.slow
def test_golden_altitude_step_with_motor_lag_matches_a_second_integrator(engine):
    # the vertical force lags the altitude loop's demand: tau T' = u - T, T(0) = u(0) = m g
    from scipy.integrate import solve_ivp

    tau = 0.08
    v = wingless(initial={"altitude_m": 1.0}, control={"motor_time_constant_s": tau})
    r = simulate(v, duration_s=8.0, engine=engine)
    kp, kd, m = 5.0, 20.0, 0.8

    def f(t, y):
        x = min(max(t / 3.0, 0.0), 1.0)
        s = x * x * (3 - 2 * x)
        u = m * G + s * (kp * (1.5 - y[0]) - kd * y[1])
        return [y[1], (y[2] - m * G) / m, (u - y[2]) / tau]

    sol = solve_ivp(f, (0, 8.0), [1.0, 0.0, m * G], rtol=1e-10, atol=1e-12, dense_output=True)
    h = r.history
    for t in (2.0, 5.0, 8.0):
        z = float(h.loc[(h["t_s"] - t).abs().idxmin(), "z_m"])
        assert z == pytest.approx(float(sol.sol(t)[0]), abs=2e-5)
        fz = float(h.loc[(h["t_s"] - t).abs().idxmin(), "motor_thrust_vertical_N"])
        assert fz == pytest.approx(float(sol.sol(t)[2]), abs=1e-4)


def test_robust_a_delay_off_the_time_step_is_rounded_with_a_warning():
    v = wingless(initial={"altitude_m": 1.5}, control={"control_delay_s": 0.0123})
    r = simulate(v, duration_s=0.1, engine="python")
    assert any("12 steps" in w for w in r.warnings)


def test_invariant_controller_holds_altitude_after_a_step():
    v = wingless(initial={"altitude_m": 1.0},
                 control={"altitude_kp_N_m": 20.0, "altitude_kd_N_s_m": 8.0, "gain_ramp_s": 0.5})
    r = simulate(v, duration_s=6.0)
    late = r.history[r.history["t_s"] > 4.0]
    assert (late["z_m"] - 1.5).abs().max() < 0.005


def test_invariant_reduced_attitude_recovers_a_tilt_while_spinning():
    v = wingless()
    ctl = Controller(v)
    b = RigidBody(v.mass_kg, v.inertia_kg_m2)
    s = initial_state(1.5, 9.0)
    h = math.radians(8) / 2  # 8 deg roll
    s[6], s[7] = math.cos(h), math.sin(h)
    s[10] = 0.5
    k_drag = None
    for k in range(4000):
        f = ctl.command(k * 1e-3, s, 0.0, 0.0, 1e-3)
        m, _, _ = ctl.motor_loads(f)
        if k_drag is None:  # a drag k*omega^2 that balances the motors at the start rate
            k_drag = m[5] / 9.0 ** 2
        s = b.step(s, 1e-3, lambda st: (m[0], m[1], m[2], m[3], m[4], m[5] - k_drag * st[12] ** 2))
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, 1 - 2 * (s[7] ** 2 + s[8] ** 2)))))
    assert tilt < 0.1
    assert abs(s[12] - 9.0) < 0.5


def test_robust_spin_rate_loop_refused_without_independent_yaw_authority():
    from airfoil_tool.errors import InputError

    with pytest.raises(InputError, match="no yaw torque independent of thrust") as e:
        Controller(load_vehicle("paper-sim"), spin_rate_rad_s=8.0)
    assert e.value.field == "spin_rate_rad_s" and e.value.option is None   # the library names its field
    Controller(load_vehicle("config-1"), spin_rate_rad_s=8.0)  # different cants: fine
    from inproc import invoke

    r = invoke("simulate", "--vehicle", "paper-sim", "--spin-rate", "8", "--duration", "0.1")
    assert r.returncode == 2 and r.stderr.startswith("airfoil: error: option --spin-rate: vehicle")


# ------------------------------------------------------------------ wing aerodynamics

@pytest.mark.parametrize("model", ["paper", "bemt"])
def test_golden_wings_at_zero_spin_give_zero_lift(model):
    wm = wing_model(paper_table(), linear_polars(), model)
    e = wm.solve(0.0, 0.0)
    assert e.lift_N == 0.0 and e.torque_Nm == 0.0
    L, Mz, _ = WingLoadTable(wm)(0.0, 0.0)
    assert L == 0.0 and Mz == 0.0


def test_golden_paper_model_small_chord_gives_the_lift_equation():
    # vanishing chord -> vanishing inflow: L = sum 1/2 rho (omega r)^2 c Cl dr (paper Eq. lift)
    tab = paper_table().assign(chord_m=1e-6)
    ps = linear_polars(cl_of=lambda a: 1.2 + 0 * a, cd_of=lambda a: 0.03 + 0 * a)
    wm = wing_model(tab, ps, "paper")
    geom = wm.rotor
    e = wm.solve(9.27, 0.0)
    expect = 4 * np.sum(0.5 * 1.225 * (9.27 * geom.r_m) ** 2 * geom.chord_m * 1.2 * geom.dr_m)
    assert e.lift_N == pytest.approx(expect, rel=1e-4)


def test_invariant_paper_model_induced_velocity_is_its_momentum_fixed_point():
    wm = wing_model(paper_table(), linear_polars(), "paper")
    e = wm.solve(9.27, 0.0)
    assert e.v_i_m_s == pytest.approx(math.sqrt(e.lift_N / (2 * 1.225 * math.pi * 0.65 ** 2)), abs=1e-5)
    # climbing adds to the inflow: less lift
    assert wm.solve(9.27, 0.5).lift_N < e.lift_N


@pytest.mark.parametrize("model", ["paper", "bemt"])
def test_invariant_load_table_matches_direct_solution(model):
    wm = wing_model(paper_table(), linear_polars(), model)
    tab = WingLoadTable(wm)
    for om, v in ((9.13, 0.0), (6.61, 0.23), (11.3, -0.17)):
        e = wm.solve(om, v)
        L, Mz, _ = tab(om, v)
        assert L == pytest.approx(e.lift_N, rel=5e-3)
        assert -Mz == pytest.approx(e.torque_Nm, rel=5e-3)


def test_robust_post_stall_lookup_is_finite_and_flagged():
    ps = linear_polars()
    co = SectionPolars(ps, ["franky"] * 3).evaluate(np.array([6e4, 6e4, 1e4]), np.radians([10.0, 40.0, 10.0]))
    cl, cd, a_ok, r_ok = co.cl, co.cd, co.alpha_ok, co.re_ok
    assert np.all(np.isfinite(cl)) and np.all(cd > 0)
    assert cl[1] == pytest.approx(2 * math.sin(math.radians(40)) * math.cos(math.radians(40)), rel=1e-6)
    assert list(a_ok) == [True, False, True]
    assert list(r_ok) == [True, True, False]


# ------------------------------------------------------------------ coupled run, power

@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.slow
def test_invariant_coupled_run_balances_torque_and_weight(engine):
    v = load_vehicle("paper-sim")
    v = vehicle_from_dict({**_doc(v), "initial": {"altitude_m": 1.5}})
    r = simulate(v, paper_table(), linear_polars(), aero="paper", duration_s=5.0, engine=engine)
    s = r.steady
    assert abs(s["residual_torque_Nm"]) < 0.01 * s["wing_drag_torque_Nm"]
    assert s["wing_lift_N"] + s["motor_thrust_vertical_N"] == pytest.approx(s["weight_N"], rel=2e-3)
    assert 0.3 < s["wing_lift_fraction"] < 0.9
    assert s["yaw_rate_rad_s"] > 5
    names = [c["name"] for c in r.checks]
    assert names == ["steady_spin", "steady_altitude", "spin_rate", "altitude_error", "thrust_limits", "alpha_in_range",
                     "re_in_range", "mass", "arm"]


def _doc(v):
    """A TOML-like dict of a Vehicle (for small variations in tests)."""
    return {"name": v.name, "mass_kg": v.mass_kg, "inertia_kg_m2": [list(r) for r in v.inertia_kg_m2],
            "motors": [{"position_m": list(m.position_m), "cant_deg": m.cant_deg,
                        "thrust_max_N": m.thrust_max_N, "prop_diameter_m": m.prop_diameter_m}
                       for m in v.motors],
            "wings": {"count": v.wings.count, "table": v.wings.table, "r_tip_m": 0.65}}


def test_golden_power_budget_reproduces_the_paper():
    a = math.radians(44)
    p = power_budget(2.58 / math.cos(a), 1.033, 1.043, 9.27, 7.85, 4 * math.pi * 0.05 ** 2)
    assert p["wing_W"] == pytest.approx(9.7, abs=0.05)
    assert p["motor_induced_velocity_m_s"] == pytest.approx(6.82, abs=0.01)
    assert p["thrust_W"] == pytest.approx(37.6, abs=0.1)
    assert p["yaw_W"] == pytest.approx(14.7, abs=0.05)
    assert p["total_W"] == pytest.approx(52.3, abs=0.15)
    assert p["baseline_W"] == pytest.approx(122.0, abs=0.1)
    assert p["reduction"] == pytest.approx(0.571, abs=0.002)


def test_golden_power_terms_of_a_history_are_the_momentum_budget_of_each_state():
    from airfoil_tool.sim.power import power_terms

    rng = np.random.default_rng(3)
    n = 200
    T = rng.uniform(-1.0, 8.0, n)            # a negative total thrust counts as none
    tm, tw = rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n)
    w = rng.uniform(-12.0, 12.0, n)
    A, rho, eta = 4 * math.pi * 0.05 ** 2, 1.2, 0.7
    got = power_terms(T, tm, tw, w, A, rho, eta)
    for i in range(n):                        # P = T sqrt(T / (2 rho A)) / eta + |tau_m| |omega| / eta
        t = max(T[i], 0.0)
        p_t = t * math.sqrt(t / (2 * rho * A)) / eta
        p_y = abs(tm[i]) * abs(w[i]) / eta
        assert got["total_W"][i] == pytest.approx(p_t + p_y, rel=1e-14, abs=1e-14)
        assert got["thrust_W"][i] == pytest.approx(p_t, rel=1e-14, abs=1e-14)
        assert got["wing_W"][i] == pytest.approx(abs(tw[i]) * abs(w[i]), rel=1e-14)


def test_invariant_spin_rate_loop_reaches_a_reachable_target():
    v = load_vehicle("config-1")
    v = vehicle_from_dict({**_doc(v), "motors": [{"position_m": list(m.position_m), "cant_deg": m.cant_deg,
                                                  "thrust_max_N": m.thrust_max_N, "prop_diameter_m": 0.127}
                                                 for m in v.motors],
                           "initial": {"altitude_m": 1.5}})
    r = simulate(v, paper_table(), linear_polars(), aero="paper", duration_s=6.0, spin_rate_rad_s=5.0)
    assert r.steady["yaw_rate_rad_s"] == pytest.approx(5.0, abs=0.02)
    assert r.steady["altitude_m"] == pytest.approx(1.5, abs=0.01)


def test_golden_paper_model_with_the_resultant_wind_takes_its_dynamic_pressure():
    # with paper_wind = "resultant" each element's dynamic pressure is 1/2 rho W^2 c with
    # W^2 = (omega r)^2 + U^2 = (omega r / cos phi)^2; with "omega_r" it is 1/2 rho (omega r)^2 c
    rotor = wing_rotor(paper_table(), 4, 30)
    ps = linear_polars()
    for wind in ("omega_r", "resultant"):
        wm = WingModel(rotor, Air(), SectionPolars(ps, rotor.foil), "paper", paper_wind=wind)
        e = wm.solve(9.27, 0.0)
        V = 9.27 * rotor.r_m
        W2 = V ** 2 / np.cos(e.phi_rad) ** 2 if wind == "resultant" else V ** 2
        q = 0.5 * 1.225 * W2 * rotor.chord_m
        np.testing.assert_allclose(e.dT_dr_N_per_m, q * (e.cl * np.cos(e.phi_rad) - e.cd * np.sin(e.phi_rad)),
                                   rtol=1e-9)
        assert e.v_i_m_s == pytest.approx(math.sqrt(e.lift_N / (2 * 1.225 * math.pi * 0.65 ** 2)), abs=1e-5)


def test_invariant_vehicle_switches_reach_the_wing_model(tmp_path):
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim import with_swirl
    from airfoil_tool.sim.run import build_wing_model
    from airfoil_tool.trim import trim

    src = open(load_vehicle("paper-sim").source).read()
    p = tmp_path / "v.toml"
    p.write_text(src.replace("[wings]\n", "[wings]\nswirl = false\npaper_wind = \"resultant\"\n", 1))
    v, vs = load_vehicle("paper-sim"), load_vehicle(str(p))
    assert v.wings.swirl, "swirl is the default of a vehicle file that does not set it"
    assert not vs.wings.swirl and vs.wings.paper_wind == "resultant"
    ps = load_polar_set(None)
    m1, m0 = build_wing_model(v, None, ps, "bemt"), build_wing_model(vs, None, ps, "bemt")
    assert m1.swirl and not m0.swirl
    # swirl lowers lift and torque at a given spin alike, so the spin rises at the trim
    assert m1.solve(9.0).lift_N < 0.8 * m0.solve(9.0).lift_N
    assert trim(v, m1).omega_rad_s > 1.05 * trim(vs, m0).omega_rad_s
    # the command-line switch overrides the file both ways and leaves everything else as it was
    off, on = with_swirl(v, False), with_swirl(vs, True)
    assert not off.wings.swirl and on.wings.swirl and with_swirl(v, None) is v
    assert dataclasses.replace(off.wings, swirl=True) == v.wings
    # (paper_wind touches only the paper model: the bemt loads are the file's swirl-free ones)
    assert build_wing_model(off, None, ps, "bemt").solve(9.0).lift_N == pytest.approx(m0.solve(9.0).lift_N,
                                                                                       rel=1e-9)
    bad = tmp_path / "b.toml"
    bad.write_text(src.replace("[wings]\n", "[wings]\npaper_wind = \"sideways\"\n", 1))
    with pytest.raises(InputError) as e:
        load_vehicle(str(bad))
    assert "paper_wind" in str(e.value)
