"""The compiled simulation loop against the pure-Python reference loop, the batched fill of the
wing-load table, and simulate_many against one-at-a-time runs."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from airfoil_tool.errors import EnvironmentProblem, InputError
from airfoil_tool.executor import LocalExecutor, SerialExecutor
from airfoil_tool.sim import load_vehicle, vehicle_from_dict
from airfoil_tool.sim import run as simrun
from airfoil_tool.sim.aero import WingLoadTable
from airfoil_tool.sim.batch import SimCase, simulate_many
from airfoil_tool.sim.run import build_wing_model, compiled_available, simulate

from test_sim import _doc, linear_polars, paper_table

needs_numba = pytest.mark.skipif(not compiled_available(), reason="numba is not installed")
REL = 1e-9


@pytest.fixture(scope="module")
def ps():
    return linear_polars()


@pytest.fixture(scope="module")
def bundled():
    from airfoil_tool.paths import polars_dir
    from airfoil_tool.polars.formats import load_polars

    if not any(polars_dir().rglob("*.txt")):
        pytest.skip("no bundled polars")
    return load_polars(polars_dir())[0]


def paper_sim(**over):
    v = load_vehicle("paper-sim")
    doc = {**_doc(v), "initial": {"altitude_m": 0.05}}
    doc.update(over)
    return vehicle_from_dict(doc)


def assert_same_run(a, b, rel=REL):
    """Every history column within ``rel`` of the column's magnitude, and the same counts."""
    assert list(a.history.columns) == list(b.history.columns)
    assert len(a.history) == len(b.history)
    for c in a.history.columns:
        x, y = a.history[c].to_numpy(), b.history[c].to_numpy()
        scale = max(float(np.max(np.abs(y))), 1e-300)
        assert np.max(np.abs(x - y)) <= rel * scale, c
    fa, fb = np.array(a.info["final_state"]), np.array(b.info["final_state"])
    assert np.all(np.abs(fa - fb) <= rel * np.maximum(np.abs(fb), 1.0))
    assert a.info["saturated_steps"] == b.info["saturated_steps"]
    assert a.warnings == b.warnings


def same_steady(a: dict, b: dict) -> bool:
    for k, v in a.items():
        w = b[k]
        if isinstance(v, dict):
            if not same_steady(v, w):
                return False
        elif isinstance(v, float) and math.isnan(v):
            if not (isinstance(w, float) and math.isnan(w)):
                return False
        elif v != w:
            return False
    return set(a) == set(b)


# ------------------------------------------------------------------ compiled == reference

@needs_numba
@pytest.mark.parametrize("aero", ["paper", "bemt"])
@pytest.mark.slow
def test_golden_compiled_loop_equals_the_python_loop_on_a_short_run(ps, aero):
    v = paper_sim()
    a = simulate(v, paper_table(), ps, aero=aero, duration_s=2.0, engine="compiled")
    b = simulate(v, paper_table(), ps, aero=aero, duration_s=2.0, engine="python")
    assert a.info["engine"] == "compiled" and b.info["engine"] == "python"
    assert_same_run(a, b)
    assert a.steady["yaw_rate_rad_s"] > 5.0   # the wings spin up: the table is really used


@needs_numba
@pytest.mark.slow
@pytest.mark.parametrize("aero", ["paper", "bemt"])
def test_golden_compiled_loop_equals_the_python_loop_on_30_s(bundled, aero):
    v = load_vehicle("paper-sim")
    a = simulate(v, None, bundled, aero=aero, duration_s=30.0, engine="compiled")
    b = simulate(v, None, bundled, aero=aero, duration_s=30.0, engine="python")
    assert_same_run(a, b)
    for k in ("yaw_rate_rad_s", "wing_lift_N", "motor_thrust_total_N", "wing_drag_torque_Nm"):
        assert a.steady[k] == pytest.approx(b.steady[k], rel=REL)


@needs_numba
@pytest.mark.slow
def test_golden_compiled_spin_rate_loop_and_saturation_equal_the_python_loop(ps):
    c1 = load_vehicle("config-1")
    doc = {**_doc(c1), "motors": [{"position_m": list(m.position_m), "cant_deg": m.cant_deg,
                                   "thrust_max_N": m.thrust_max_N, "prop_diameter_m": 0.127}
                                  for m in c1.motors], "initial": {"altitude_m": 1.5}}
    v = vehicle_from_dict(doc)
    a = simulate(v, paper_table(), ps, aero="paper", duration_s=3.0, spin_rate_rad_s=5.0, engine="compiled")
    b = simulate(v, paper_table(), ps, aero="paper", duration_s=3.0, spin_rate_rad_s=5.0, engine="python")
    assert_same_run(a, b)
    # a motor limit the controller runs into: the same steps saturate in both loops
    weak = vehicle_from_dict({**_doc(load_vehicle("paper-sim")),
                              "motors": [{"position_m": [0.4 * math.cos(math.radians(t)),
                                                         0.4 * math.sin(math.radians(t)), 0.0],
                                          "cant_deg": 44.0, "thrust_max_N": 1.2, "prop_diameter_m": 0.1}
                                         for t in (45, 135, 225, 315)]})
    a = simulate(weak, paper_table(), ps, aero="paper", duration_s=2.0, engine="compiled")
    b = simulate(weak, paper_table(), ps, aero="paper", duration_s=2.0, engine="python")
    assert b.info["saturated_steps"] > 0
    assert_same_run(a, b)


@needs_numba
@pytest.mark.parametrize("lag,delay", [(0.04, 0.0), (0.0, 0.015), (0.04, 0.015)])
@pytest.mark.slow
def test_golden_compiled_loop_with_motor_lag_and_delay_equals_the_python_loop(ps, lag, delay):
    v = paper_sim(control={"motor_time_constant_s": lag, "control_delay_s": delay, "gain_ramp_s": 1.0})
    a = simulate(v, paper_table(), ps, aero="paper", duration_s=2.0, engine="compiled")
    b = simulate(v, paper_table(), ps, aero="paper", duration_s=2.0, engine="python")
    assert_same_run(a, b)
    # the motor dynamics are really on: the run differs from the one without them
    c = simulate(paper_sim(control={"gain_ramp_s": 1.0}), paper_table(), ps, aero="paper", duration_s=2.0,
                 engine="python")
    assert np.max(np.abs(b.history["z_m"].to_numpy() - c.history["z_m"].to_numpy())) > 1e-4


@needs_numba
@pytest.mark.slow
def test_golden_compiled_loop_equals_the_python_loop_on_an_asymmetric_vehicle(ps):
    # motors off their symmetric places, products of inertia, an altitude integral term: every
    # term of the body, the attitude loop and the allocation is exercised (roll, pitch, x, y move)
    motors = [{"position_m": [r * math.cos(math.radians(t)), r * math.sin(math.radians(t)), z],
               "cant_deg": c, "thrust_max_N": 4.0, "prop_diameter_m": 0.1}
              for r, t, z, c in ((0.40, 40, 0.01, 44), (0.42, 137, 0.0, 40), (0.38, 226, -0.01, 46),
                                 (0.41, 318, 0.0, 44))]
    doc = {**_doc(load_vehicle("paper-sim")), "motors": motors,
           "inertia_kg_m2": [[0.0319, 0.0012, -0.0008], [0.0012, 0.0320, 0.0005], [-0.0008, 0.0005, 0.0598]],
           "control": {"altitude_ki_N_m_s": 0.8, "gain_ramp_s": 0.5}}
    v = vehicle_from_dict(doc)
    a = simulate(v, paper_table(), ps, aero="paper", duration_s=3.0, engine="compiled")
    b = simulate(v, paper_table(), ps, aero="paper", duration_s=3.0, engine="python")
    for c in ("roll_deg", "pitch_deg", "x_m", "y_m", "p_rad_s", "q_rad_s"):
        assert np.max(np.abs(b.history[c].to_numpy())) > 1e-4, c
    assert_same_run(a, b)


@needs_numba
def test_golden_compiled_loop_counts_the_same_clamped_evaluations(ps):
    v = paper_sim()
    counts = []
    for engine in ("compiled", "python"):
        table = WingLoadTable(build_wing_model(v, paper_table(), ps, "paper"), omega_max=4.0)
        r = simulate(v, polars=ps, duration_s=1.0, engine=engine, table=table)
        counts.append(table.clamped)
        assert any("clamped" in w for w in r.warnings)
    assert counts[0] == counts[1] > 0


@needs_numba
@pytest.mark.slow
def test_golden_compiled_loop_reports_progress_as_the_python_loop(ps):
    calls = {"compiled": [], "python": []}
    for engine, seen in calls.items():
        simulate(paper_sim(), paper_table(), ps, aero="paper", duration_s=3.0, engine=engine,
                 progress=seen.append)
    assert calls["compiled"] == calls["python"] == [1000, 2000, 3000]


# ------------------------------------------------------------------ the lazily filled table

@needs_numba
@pytest.mark.parametrize("aero", ["paper", "bemt"])
@pytest.mark.slow
def test_invariant_a_step_that_meets_an_unfilled_cell_is_redone_exactly(ps, aero):
    v = paper_sim()
    table = WingLoadTable(build_wing_model(v, paper_table(), ps, aero))
    lazy = simulate(v, polars=ps, duration_s=2.0, engine="compiled", table=table)
    assert lazy.info["table_solves"] >= 2            # it did stop for cells it had to fill
    solves = table.solves
    full = simulate(v, polars=ps, duration_s=2.0, engine="compiled", table=table)
    assert table.solves == solves                    # the second run never stopped
    for c in lazy.history.columns:
        assert np.array_equal(lazy.history[c].to_numpy(), full.history[c].to_numpy()), c


@pytest.mark.parametrize("aero", ["paper", "bemt"])
@pytest.mark.slow
def test_invariant_batched_fill_gives_each_node_its_solo_solution(ps, aero):
    model = build_wing_model(paper_sim(), paper_table(), ps, aero)
    table = WingLoadTable(model)
    cells = [(i, j) for i in (0, 5, 20, 36, 37) for j in (-2, 0, 1)]
    table.fill(cells)
    assert table.solves == 1
    o = table.jv_max
    for i, j in cells:
        for a, b in ((i, j), (i + 1, j + 1)):
            L, Q, vi = model.solve_many([a * table.dw], [b * table.dv])
            assert table.node_values[a, b + o].tolist() == [L[0], Q[0], vi[0]], (a, b)


def test_golden_table_returns_the_node_solution_at_its_nodes(ps):
    model = build_wing_model(paper_sim(), paper_table(), ps, "bemt")
    table = WingLoadTable(model)
    for om, va in ((9.0, 0.0), (6.5, 0.3), (9.25, -0.2)):
        e = model.solve(om, va)
        L, Mz, vi = table(om, va)
        assert L == pytest.approx(e.lift_N, rel=1e-9)
        assert -Mz == pytest.approx(e.torque_Nm, rel=1e-9)
        assert vi == pytest.approx(e.v_i_m_s, rel=1e-9)


@needs_numba
@pytest.mark.parametrize("aero", ["paper", "bemt"])
@pytest.mark.slow
def test_invariant_compiled_run_fills_its_table_in_a_few_batched_solves(ps, aero):
    v = paper_sim()
    a = simulate(v, paper_table(), ps, aero=aero, duration_s=2.5, engine="compiled")
    b = simulate(v, paper_table(), ps, aero=aero, duration_s=2.5, engine="python")
    assert b.info["table_solves"] > 20                         # the reference: one cell per solve
    assert a.info["table_solves"] <= 10
    assert a.info["table_nodes"] <= 1.25 * b.info["table_nodes"]  # and few nodes nobody needed


# ------------------------------------------------------------------ engine choice, imports

def test_robust_unknown_engine_is_refused_naming_the_field(ps):
    with pytest.raises(InputError) as e:
        simulate(paper_sim(), paper_table(), ps, duration_s=0.1, engine="fortran")
    assert e.value.field == "engine"


def test_robust_without_numba_auto_is_the_python_loop_and_compiled_is_refused(ps, monkeypatch):
    monkeypatch.setattr(simrun, "compiled_available", lambda: False)
    r = simulate(paper_sim(), paper_table(), ps, aero="paper", duration_s=0.2)
    assert r.info["engine"] == "python"
    with pytest.raises(EnvironmentProblem) as e:
        simulate(paper_sim(), paper_table(), ps, aero="paper", duration_s=0.2, engine="compiled")
    assert e.value.field == "engine" and "numba" in str(e.value)


def test_robust_environment_variable_chooses_what_auto_means(ps, monkeypatch):
    monkeypatch.setenv(simrun.ENGINE_ENV, "python")
    assert simrun.resolve_engine("auto") == "python"
    assert simrun.resolve_engine("python") == "python"
    monkeypatch.setenv(simrun.ENGINE_ENV, "gpu")
    with pytest.raises(InputError) as e:
        simrun.resolve_engine("auto")
    assert e.value.field == "engine"


@needs_numba
def test_golden_auto_keeps_short_runs_in_python_until_numba_is_loaded(monkeypatch):
    import numba  # noqa: F401

    monkeypatch.delenv(simrun.ENGINE_ENV, raising=False)
    assert simrun.resolve_engine("auto", simrun.AUTO_MIN_STEPS - 1) == "compiled"   # numba loaded
    assert simrun.resolve_engine("auto") == "compiled"
    monkeypatch.delitem(sys.modules, "numba")
    assert simrun.resolve_engine("auto", simrun.AUTO_MIN_STEPS - 1) == "python"
    assert simrun.resolve_engine("auto", simrun.AUTO_MIN_STEPS) == "compiled"
    assert simrun.resolve_engine("compiled", 10) == "compiled"


@pytest.mark.parametrize("engine", ["python", pytest.param("compiled", marks=needs_numba)])
@pytest.mark.slow
def test_invariant_the_loop_imports_no_pandas(engine):
    code = ("import sys\n"
            "from airfoil_tool.sim import load_vehicle\n"
            "from airfoil_tool.sim.run import integrate\n"
            "cols, info = integrate(load_vehicle('paper-sim'), None, 0.5, engine=%r)\n"
            "assert info['engine'] == %r and len(cols['t_s']) == 51\n"
            "print('pandas' in sys.modules)\n" % (engine, engine))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


# ------------------------------------------------------------------ simulate_many

def _members(ps):
    v = paper_sim()
    c1 = load_vehicle("config-1")
    c1 = vehicle_from_dict({**_doc(c1), "motors": [{"position_m": list(m.position_m), "cant_deg": m.cant_deg,
                                                    "thrust_max_N": m.thrust_max_N, "prop_diameter_m": 0.127}
                                                   for m in c1.motors], "initial": {"altitude_m": 1.5}})
    narrow = paper_table().assign(chord_m=paper_table()["chord_m"] * 0.8)
    thin_air = vehicle_from_dict({**_doc(v), "initial": {"altitude_m": 0.05}, "air": {"density_kg_m3": 1.0}})
    return v, [(v, paper_table()), (v, narrow), SimCase(c1, paper_table(), spin_rate_rad_s=5.0),
               (v, paper_table()), (thin_air, paper_table())]


def _solo(ps, member, **kw):
    if isinstance(member, SimCase):
        return simulate(member.vehicle, member.wing, ps, spin_rate_rad_s=member.spin_rate_rad_s, **kw)
    return simulate(member[0], member[1], ps, **kw)


@pytest.mark.parametrize("executor", [SerialExecutor(), LocalExecutor(2)], ids=["serial", "local2"])
@pytest.mark.slow
def test_golden_simulate_many_equals_one_at_a_time_runs(ps, executor):
    _, members = _members(ps)
    kw = dict(aero="paper", duration_s=2.0)
    outs = simulate_many(members, polars=ps, executor=executor, **kw)
    assert [o.index for o in outs] == list(range(len(members)))
    for o, m in zip(outs, members):
        assert o.ok, o.error
        solo = _solo(ps, m, **kw)
        assert o.value.history.equals(solo.history)
        assert same_steady(o.value.steady, solo.steady)
        assert o.value.checks == solo.checks and o.value.warnings == solo.warnings
    # the two members that fly the same wing got the same run, and the other wing another one
    assert outs[0].value.history.equals(outs[3].value.history)
    assert not outs[0].value.history.equals(outs[1].value.history)
    assert not outs[0].value.history.equals(outs[4].value.history)   # same wing, other air


def test_robust_simulate_many_reports_a_failing_member_and_runs_the_others(ps):
    v, members = _members(ps)
    bad = paper_table().assign(foil="nofoil")
    got = []
    outs = simulate_many([members[0], (v, bad), members[1]], polars=ps, aero="paper", duration_s=0.5,
                         executor=SerialExecutor(), on_done=got.append)
    assert [o.ok for o in outs] == [True, False, True]
    assert outs[1].error.type == "InputError" and "nofoil" in outs[1].error.message
    with pytest.raises(InputError):
        outs[1].unwrap()
    assert sorted(o.index for o in got) == [0, 1, 2]


def test_robust_simulate_many_refuses_a_wing_without_a_vehicle(ps):
    with pytest.raises(InputError) as e:
        simulate_many([paper_table()], polars=ps)
    assert e.value.field == "vehicle"
    with pytest.raises(InputError) as e:
        simulate_many([42], polars=ps)
    assert e.value.field == "members"


@pytest.mark.slow
def test_invariant_load_engine_starts_numba_only_for_a_run_that_takes_the_compiled_engine():
    import os

    pytest.importorskip("numba")
    code = ("import sys; from airfoil_tool.sim.run import load_engine; "
            "print(load_engine('auto', 10), 'numba' in sys.modules); "
            "print(load_engine('auto', 30000), 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600,
                         env={**os.environ, "AIRFOIL_SIM_ENGINE": ""})
    assert out.stdout.split("\n")[:2] == ["python False", "compiled True"], out.stderr
