"""``simulate``: couple the rigid body, the wing model, the controller and the power budget.

Time stepping: fixed-step RK4 (``dt_s``, 1 ms by default). The controller runs once per step and its
motor thrust commands are held over the step (a 1 kHz digital controller); the motors follow them
with the vehicle's lag and delay (:mod:`airfoil_tool.sim.motors`; none by default); the
wing loads are re-evaluated at every RK stage from the cached (omega, v_axial) table
(:class:`~airfoil_tool.sim.aero.WingLoadTable`), so the free dynamics stay 4th order. A simple ground
keeps z >= 0 (the vehicle starts at rest near the ground). History is recorded every
``record_dt_s`` (10 ms).

Steady state = the mean over the last 15 % of the run (:data:`STEADY_FRACTION`).

Engines (``engine=``): ``python`` is the reference loop in plain Python floats
(:meth:`RigidBody.step`, :meth:`Controller.command`, :meth:`WingLoadTable.__call__`);
``compiled`` is the same loop compiled by numba (:mod:`airfoil_tool.sim.fastloop`, the ``fast``
extra), equal to the reference to rounding and about 20x faster in the loop; ``auto`` (default)
takes ``AIRFOIL_SIM_ENGINE`` when set, else ``compiled`` when numba is importable (short runs in a
process without numba loaded stay in Python: :func:`resolve_engine`). The loop needs no pandas:
:func:`integrate` returns plain arrays and :func:`simulate` keeps them as a
:class:`~airfoil_tool.columns.Columns` table (:attr:`SimResult.records`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable

import numpy as np

from airfoil_tool.columns import Columns
from airfoil_tool.errors import EnvironmentProblem, InputError, collect_warnings, warn
from airfoil_tool.sim.aero import MODELS, WingLoadTable, WingModel, derive_pitch, wing_rotor
from airfoil_tool.sim.checks import run_checks
from airfoil_tool.sim.control import Controller
from airfoil_tool.sim.dynamics import RigidBody, initial_state, rotation
from airfoil_tool.sim.events import (allocation_epochs, effectiveness, first_time, gusts, losses,
                                     reference_schedule, summarize)
from airfoil_tool.sim.motors import delay_steps, lag_weights
from airfoil_tool.sim.power import power_budget

STEADY_FRACTION = 0.15
SETTLE_BAND = 0.02
#: long enough for paper-sim's altitude loop (KP 5, KD 20) to settle (about 16 s)
DEFAULT_DURATION_S = 30.0
#: the most time steps one run may take unless the caller raises ``max_steps``
MAX_STEPS = 2_000_000
ENGINES = ("auto", "compiled", "python")
#: environment variable that sets what ``engine="auto"`` means
ENGINE_ENV = "AIRFOIL_SIM_ENGINE"
#: ``auto`` runs shorter than this in the Python loop unless numba is loaded already (break-even
#: of numba's start-up against the Python loop's 15-20 us per step)
AUTO_MIN_STEPS = 20_000
#: the history columns, in order (then one thrust column per motor, f1_N .. fn_N)
HISTORY_COLUMNS = ("t_s", "x_m", "y_m", "z_m", "vz_m_s", "roll_deg", "pitch_deg", "yaw_rate_rad_s",
                   "p_rad_s", "q_rad_s", "wing_lift_N", "wing_drag_torque_Nm",
                   "wing_induced_velocity_m_s", "motor_thrust_total_N", "motor_thrust_vertical_N",
                   "motor_yaw_torque_Nm", "motor_yaw_canted_Nm", "motor_yaw_reaction_Nm",
                   "residual_torque_Nm")


def compiled_available() -> bool:
    """numba is importable (checked without importing it)."""
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def resolve_engine(engine: str = "auto", n_steps: int | None = None) -> str:
    """``"compiled"`` or ``"python"`` for ``engine`` in :data:`ENGINES`.

    ``auto`` takes the environment variable ``AIRFOIL_SIM_ENGINE`` when it is set (``compiled``
    or ``python``), else ``compiled`` when numba is importable, except for a run of fewer than
    :data:`AUTO_MIN_STEPS` steps (``n_steps``) in a process that has not imported numba yet: the
    Python loop finishes that before numba has started (about 0.4 s). ``compiled`` without numba
    is an :class:`EnvironmentProblem`.
    """
    import os
    import sys

    if engine not in ENGINES:
        raise InputError(f"unknown engine '{engine}' (known: {', '.join(ENGINES)})", field="engine")
    if engine == "auto":
        env = os.environ.get(ENGINE_ENV, "").strip().lower()
        if env and env not in ENGINES:
            raise InputError(f"{ENGINE_ENV}={env!r} is not one of {', '.join(ENGINES)}", field="engine")
        engine = env or "auto"
    if engine == "python":
        return engine
    if compiled_available():
        if (engine == "auto" and n_steps is not None and n_steps < AUTO_MIN_STEPS
                and "numba" not in sys.modules):
            return "python"
        return "compiled"
    if engine == "compiled":
        raise EnvironmentProblem("the compiled engine needs numba (pip install 'airfoil-tool[fast]')",
                                 field="engine")
    return "python"


@dataclass
class SimResult:
    """Outcome of :func:`simulate`.

    ``records``: one row per record instant (a :class:`~airfoil_tool.columns.Columns` table);
    columns t_s, x_m, y_m, z_m, vz_m_s (world), roll_deg, pitch_deg, yaw_rate_rad_s, p_rad_s,
    q_rad_s, wing_lift_N, wing_drag_torque_Nm, wing_induced_velocity_m_s, motor_thrust_total_N,
    motor_thrust_vertical_N, motor_yaw_torque_Nm, motor_yaw_canted_Nm, motor_yaw_reaction_Nm,
    residual_torque_Nm, f1_N .. fn_N. :attr:`history` is the same table as a pandas DataFrame
    (built on first use; it imports pandas: the toolkit itself reads :attr:`records`).
    ``steady``: the summary of the settled state (the ``steady`` block of ``--json``). ``checks``: list of
    {name, ok, value, limit}. ``elements``: per-element table at the steady state (Columns).
    """
    records: Columns
    steady: dict
    checks: list[dict]
    warnings: list[str]
    vehicle: str = ""
    aero: str = ""
    duration_s: float = 0.0
    elements: Columns | None = None
    wall_s: float = 0.0
    info: dict = field(default_factory=dict)

    @cached_property
    def history(self) -> "pd.DataFrame":  # noqa: F821
        """:attr:`records` as a pandas DataFrame."""
        return self.records.to_frame()

    def to_json(self) -> dict:
        return {"vehicle": self.vehicle, "aero": self.aero, "duration_s": self.duration_s,
                "steady": self.steady, "checks": self.checks, "warnings": self.warnings}


def build_wing_model(vehicle, wing, polars, aero: str = "bemt") -> WingModel | None:
    """The wing model of a vehicle (None when it has no wings). ``wing`` overrides its table.

    The rotor has the vehicle's wing count, tip radius and blade elements (``[wings]``), the air is
    the vehicle's (``[air]``); a table without ``pitch_deg`` gets the planform's pitch rule at the
    vehicle's ``design_omega_rad_s``. A wing foil without polars is reported against the wing file.
    With ``[wings] slipstream`` (bemt) the model carries the propellers' inflow on its elements at the
    vehicle's trim (:func:`airfoil_tool.slipstream.trim_with_slipstream`), held for every state.
    """
    from airfoil_tool.polars.section import SectionPolars

    if aero not in MODELS:
        raise InputError(f"unknown aero model '{aero}' (known: {', '.join(MODELS)})", field="aero")
    n = vehicle.wings.count
    if n == 0:
        return None
    from airfoil_tool.wingtable import table_source

    wing_file = table_source(wing) if wing is not None else vehicle.wings.table
    if wing is None:
        from airfoil_tool.wingtable import read_wing_columns

        wing = read_wing_columns(vehicle.wings.table)
    if polars is None:
        raise InputError("the wings need polars (no bundled polars found)", field="polars")
    has = lambda c: c in wing.columns and np.all(np.isfinite(np.asarray(wing[c], dtype=float)))  # noqa: E731
    try:
        if aero == "bemt" and not has("pitch_deg"):
            if not has("alpha_deg"):
                raise InputError("the wing table needs pitch_deg or alpha_deg", field="wing")
            warn(f"wing table has no pitch_deg: using the planform's pitch rule (alpha + phi of a hover "
                 f"BEM) at {vehicle.wings.design_omega_rad_s:g} rad/s")
            wing = derive_pitch(wing, polars, n, vehicle.wings.design_omega_rad_s, vehicle.air,
                                vehicle.wings.r_tip_m)
        if aero == "paper" and not has("alpha_deg"):
            raise InputError("the paper aero model needs an alpha_deg column in the wing table",
                             field="wing")
        rotor = wing_rotor(wing, n, vehicle.wings.elements, vehicle.wings.r_tip_m, vehicle.wings.winglet_height_m)
        section = SectionPolars(polars, rotor.foil)
    except InputError as e:
        if wing_file and e.field in ("foil", "wing"):
            raise e.renamed(path=wing_file, option=None) from None
        raise
    model = WingModel(rotor, vehicle.air, section, aero, swirl=vehicle.wings.swirl,
                      paper_wind=vehicle.wings.paper_wind)
    if vehicle.wings.slipstream and aero == "bemt":
        from airfoil_tool.slipstream import trim_with_slipstream

        model = trim_with_slipstream(vehicle, model)[1]
    return model


def body_drag_torque(vehicle):
    """``omega -> Q`` [N m] of the vehicle's arms, hub and winglets (its ``[drag]`` table), or None
    when it declares none; the wing-load table adds it to the wings' drag torque."""
    d = vehicle.drag
    if not (d.arm_count and d.arm_cd and d.arm_width_m) and not d.hub_cd_area_m2 and not d.winglet_cd_area_m2:
        return None
    rho, n, tip = vehicle.air.rho_kg_m3, vehicle.wings.count, vehicle.wings.r_tip_m
    return lambda omega: d.body_torque_Nm(omega, rho, n, tip)


def load_engine(engine: str = "auto", n_steps: int | None = None) -> str:
    """Load the engine a run of ``n_steps`` steps would take (:func:`resolve_engine`) and return
    its name: for ``compiled``, numba and the kernels (:mod:`airfoil_tool.sim.fastloop`). Loaded
    before other work of the process, it has that work's BEM solves take the compiled scan as well
    (``scan="auto"`` of :func:`airfoil_tool.bem.solve_hover`), at the start-up the run would pay
    anyway."""
    engine = resolve_engine(engine, n_steps)
    if engine == "compiled":
        import airfoil_tool.sim.fastloop  # noqa: F401
    return engine


def simulate(vehicle, wing=None, polars=None, aero: str = "bemt",
             duration_s: float = DEFAULT_DURATION_S, dt_s: float = 1e-3, progress: Callable | None = None,
             spin_rate_rad_s: float | None = None, record_dt_s: float = 0.01,
             wing_model: WingModel | None = None, max_steps: int = MAX_STEPS,
             engine: str = "auto", table: WingLoadTable | None = None, events=(),
             waypoints=()) -> SimResult:
    """Simulate spinning hover of ``vehicle`` (see the module docstring).

    ``wing``: a wing table (:class:`~airfoil_tool.columns.Columns`, e.g. ``Planform.table``, or a
    DataFrame) replacing the vehicle's; ``wing_model``: a built
    :class:`WingModel` (then ``wing``, ``polars`` and ``aero`` are not used to build one);
    ``table``: a :class:`WingLoadTable` of that model to reuse (its solved nodes are kept, so
    runs of one wing share them). ``progress(k)`` is called with the number of steps done every
    1000 steps. ``engine``: ``auto``, ``compiled`` or ``python`` (:func:`resolve_engine`).
    ``events``: events besides the vehicle's ``[[events]]`` (:mod:`airfoil_tool.sim.events`); with
    any, ``steady["events"]`` is :func:`airfoil_tool.sim.events.summarize` of the run.
    ``waypoints``: fly these points (:mod:`airfoil_tool.sim.waypoints`); ``steady["waypoints"]`` is
    the tracking error of each leg (:func:`airfoil_tool.sim.waypoints.tracking`).
    """
    import time

    if not (math.isfinite(duration_s) and duration_s > 0):
        raise InputError(f"{duration_s!r} s must be a finite duration > 0", field="duration_s")
    if not (math.isfinite(dt_s) and 0 < dt_s <= 0.05):
        raise InputError(f"{dt_s!r} s must be in (0, 0.05] s", field="dt_s")
    if dt_s > duration_s:
        raise InputError(f"the time step {dt_s:g} s is longer than the run ({duration_s:g} s)",
                         field="dt_s")
    n_steps = duration_s / dt_s
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise InputError(f"{max_steps!r} must be a whole number of steps >= 1", field="max_steps")
    if n_steps > max_steps:
        raise InputError(f"{duration_s:g} s at {dt_s:g} s per step is {n_steps:.3g} steps, more than the "
                         f"cap of {max_steps:,} steps (a larger max_steps lifts it)", field="duration_s")
    if spin_rate_rad_s is not None and not (math.isfinite(spin_rate_rad_s) and spin_rate_rad_s > 0):
        raise InputError(f"{spin_rate_rad_s!r} rad/s must be a finite spin rate > 0", field="spin_rate_rad_s")
    engine = resolve_engine(engine, int(round(n_steps)))
    t_wall = time.perf_counter()
    with collect_warnings() as warns:
        if table is not None:
            model = table.model
        else:
            model = wing_model if wing_model is not None else build_wing_model(vehicle, wing, polars, aero)
            table = (WingLoadTable(model, extra_torque=body_drag_torque(vehicle))
                     if model is not None else None)
        if vehicle.drag.prop_drag_s_m:
            warn("the propellers' in-plane drag ([drag] prop_drag_s_m) is balanced by `airfoil trim`; the "
                 "time-stepped simulation leaves it out")
        if model is not None:
            aero = model.model
        clamped0 = table.clamped if table is not None else 0
        all_events = tuple(vehicle.events) + tuple(events)
        for e in all_events:
            if getattr(e, "motor", 1) > len(vehicle.motors):
                raise InputError(f"motor {e.motor} is not a motor of this vehicle (1..{len(vehicle.motors)})",
                                 field="motor")
            if e.at_s > duration_s:
                warn(f"the {e.kind} event at {e.at_s:g} s is after the end of the run ({duration_s:g} s)")
        cols, info = integrate(vehicle, table, duration_s, dt_s, spin_rate_rad_s, record_dt_s,
                               progress, engine, events=all_events, waypoints=tuple(waypoints))
        hist = Columns(cols)
        if info["saturated_steps"]:
            warn(f"motor thrust saturated in {info['saturated_steps']} of {info['steps']} steps")
        if table is not None and table.clamped > clamped0:
            warn(f"wing table clamped in {table.clamped - clamped0} evaluations (state outside its grid)")
        if (hist["yaw_rate_rad_s"] < -0.05).any():
            warn("the vehicle spun backwards (omega < 0): wing loads use |omega| there")
        sched = reference_schedule(all_events, waypoints, vehicle.control.target_altitude_m)
        z_ref_end = [r[3] for r in sched if r[0] <= duration_s][-1]
        steady, elements = _steady(vehicle, hist, model, duration_s, z_ref_end)
        if waypoints:
            from airfoil_tool.sim.waypoints import tracking, total_s

            steady["waypoints"] = tracking(hist, waypoints)
            if total_s(waypoints) > duration_s + 1e-9:
                warn(f"the run ({duration_s:g} s) ends before the last waypoint's hold "
                     f"({total_s(waypoints):g} s)")
        if all_events:
            steady["events"] = summarize(vehicle, hist, all_events, STEADY_FRACTION,
                                         info["saturated_after_event_steps"] * dt_s, waypoints)
            if not steady["events"]["recovered"]:
                warn(f"the vehicle did not recover from the events: {steady['events']['reason']}")
        checks = run_checks(vehicle, hist, steady, elements, duration_s)
        settled = {c["name"]: c["ok"] for c in checks}
        steady["settled"] = bool(settled.get("steady_spin") and settled.get("steady_altitude"))
        if not steady["settled"]:
            warn(f"the run has not settled in {duration_s:g} s (spin or altitude still moving in the last "
                 f"{100 * STEADY_FRACTION:.0f} %): its 'steady' values are the mean of that window, not a "
                 "steady state; simulate longer")
    return SimResult(records=hist, steady=steady, checks=checks, warnings=list(warns),
                     vehicle=vehicle.name, aero=aero if model is not None else "none",
                     duration_s=float(duration_s), elements=elements,
                     wall_s=time.perf_counter() - t_wall, info=info)


def integrate(vehicle, table: WingLoadTable | None, duration_s: float, dt_s: float = 1e-3,
              spin_rate_rad_s: float | None = None, record_dt_s: float = 0.01,
              progress: Callable | None = None, engine: str = "auto", state0=None, events=(),
              waypoints=()):
    """Time-step ``vehicle`` (see the module docstring); no pandas.

    Returns ``(columns, info)``: ``columns`` maps each :data:`HISTORY_COLUMNS` name, then
    ``f1_N .. fn_N``, to a 1-D array (one value per record instant); ``info`` has ``steps``,
    ``saturated_steps``, ``final_state`` (13 floats), ``table_nodes``, ``table_solves`` (batched
    solves that filled the table), ``table_fill_s`` (their wall time), ``loop_s`` (the rest of
    the wall time) and ``engine``. ``engine``: see :func:`resolve_engine`. ``state0``: the 13 state
    floats to start from (:mod:`airfoil_tool.sim.dynamics`; default: the vehicle's ``[initial]``).
    ``events``: :mod:`airfoil_tool.sim.events` objects (``info["saturated_after_event_steps"]``
    counts the saturated steps from the first one on); ``waypoints``: points for the position loop
    to fly (:mod:`airfoil_tool.sim.waypoints`).
    """
    import time

    engine = resolve_engine(engine, int(round(duration_s / dt_s)))
    t0 = time.perf_counter()
    fill0 = table.fill_s if table is not None else 0.0
    if engine == "compiled":
        from airfoil_tool.sim.fastloop import integrate_compiled

        rec, frec, info = integrate_compiled(vehicle, table, duration_s, dt_s, spin_rate_rad_s,
                                             record_dt_s, progress, state0, events, waypoints)
        cols = {name: rec[:, c].copy() for c, name in enumerate(HISTORY_COLUMNS)}
        for i in range(frec.shape[1]):
            cols[f"f{i + 1}_N"] = frec[:, i].copy()
    else:
        cols, info = _integrate_python(vehicle, table, duration_s, dt_s, spin_rate_rad_s,
                                       record_dt_s, progress, state0, events, waypoints)
    fill = (table.fill_s - fill0) if table is not None else 0.0
    info.update(engine=engine, table_nodes=table.n_nodes if table is not None else 0,
                table_solves=table.solves if table is not None else 0, table_fill_s=fill,
                loop_s=time.perf_counter() - t0 - fill)
    return cols, info


def _integrate_python(vehicle, table, duration_s, dt, spin_rate, record_dt, progress, state0=None,
                      events=(), waypoints=()):
    """The reference loop in plain Python floats (RigidBody.step, Controller.command), with the
    motor lag and command delay of :mod:`airfoil_tool.sim.motors` and the ``events``
    (:mod:`airfoil_tool.sim.events`), flying the ``waypoints`` (:mod:`airfoil_tool.sim.waypoints`)."""
    body = RigidBody(vehicle.mass_kg, vehicle.inertia_kg_m2, vehicle.gravity_m_s2)
    ctl = Controller(vehicle, spin_rate)
    ctl.pos_on = bool(waypoints)
    epochs = [(t0, ctl.allocation(g)) for t0, g in allocation_epochs(events, len(vehicle.motors))]
    zsched = reference_schedule(events, waypoints, ctl.z_ref)
    loss_list, gust_list = losses(events), gusts(events)
    t_event = first_time(events)
    t_event = math.inf if t_event is None else t_event
    ep = zp = 0
    sat_after = 0
    s = (list(map(float, state0)) if state0 is not None
         else initial_state(vehicle.initial_altitude_m, vehicle.initial_yaw_rate_rad_s))
    n_steps = int(round(duration_s / dt))
    rec_every = max(1, int(round(record_dt / dt)))
    nm = len(vehicle.motors)
    tau = vehicle.control.motor_time_constant_s
    nd = delay_steps(vehicle.control.control_delay_s, dt)
    lag = tau > 0
    wts = lag_weights(tau, dt)
    held = [0.0] * 6
    held_d = [0.0] * 6
    step = body.step
    cols = {k: [] for k in HISTORY_COLUMNS}
    fcols = [[] for _ in range(nm)]

    if lag:
        def loads(st, i):
            w = wts[i]
            L, Mz = (table(st[12], st[5])[:2] if table is not None else (0.0, 0.0))
            return (held[0] + w * held_d[0], held[1] + w * held_d[1], held[2] + w * held_d[2] + L,
                    held[3] + w * held_d[3], held[4] + w * held_d[4], held[5] + w * held_d[5] + Mz)
    elif table is not None:
        def loads(st):
            L, Mz, _ = table(st[12], st[5])
            return (held[0], held[1], held[2] + L, held[3], held[4], held[5] + Mz)
    else:
        def loads(st):
            return held

    motor = buf = None
    for k in range(n_steps + 1):
        t = k * dt
        while ep + 1 < len(epochs) and t >= epochs[ep + 1][0]:
            ep += 1
            ctl.P, ctl.yaw_dir, ctl.mz_unit = epochs[ep][1]
        while zp + 1 < len(zsched) and t >= zsched[zp + 1][0]:
            zp += 1
            _, ctl.x_ref, ctl.y_ref, ctl.z_ref = zsched[zp]
        if table is not None:
            L, Mzw, vi = table(s[12], s[5])
        else:
            L = Mzw = vi = 0.0
        sat0 = ctl.saturated
        f = ctl.command(t, s, L, Mzw, dt)
        if t >= t_event and ctl.saturated > sat0:
            sat_after += 1
        if k == 0:
            motor = list(f)
            buf = [list(f) for _ in range(nd)]
        if nd:
            u = buf[k % nd]
            buf[k % nd] = f
        else:
            u = f
        ug = u
        if loss_list:   # what the motors deliver: g_i times their own (lagging) thrust
            g = [1.0] * nm
            for e in loss_list:
                g[e.motor - 1] *= effectiveness(e, t)
            ug = [g[i] * u[i] for i in range(nm)]
        if lag:
            fa = [g[i] * motor[i] for i in range(nm)] if loss_list else motor
            m, mzc, mzr = ctl.motor_loads(fa)
            held[:] = ctl.motor_loads(ug)[0]
            held_d[:] = ctl.motor_loads([fa[i] - ug[i] for i in range(nm)])[0]
        else:
            fa = ug
            m, mzc, mzr = ctl.motor_loads(fa)
            held[:] = m
        for e in gust_list:   # a world-frame torque, into the body frame: R^T M
            if e.at_s <= t < e.at_s + e.duration_s:
                R = rotation(s)
                Mw = e.torque_N_m
                for a in range(3):
                    held[3 + a] += R[0][a] * Mw[0] + R[1][a] * Mw[1] + R[2][a] * Mw[2]
        if k % rec_every == 0:
            qw, qx, qy, qz = s[6], s[7], s[8], s[9]
            r20 = 2 * (qx * qz - qw * qy); r21 = 2 * (qy * qz + qw * qx)
            r22 = 1 - 2 * (qx * qx + qy * qy)
            roll = math.degrees(math.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy)))
            pitch = math.degrees(math.asin(max(-1.0, min(1.0, 2 * (qw * qy - qz * qx)))))
            c = cols
            c["t_s"].append(t); c["x_m"].append(s[0]); c["y_m"].append(s[1]); c["z_m"].append(s[2])
            c["vz_m_s"].append(r20 * s[3] + r21 * s[4] + r22 * s[5])
            c["roll_deg"].append(roll); c["pitch_deg"].append(pitch)
            c["yaw_rate_rad_s"].append(s[12]); c["p_rad_s"].append(s[10]); c["q_rad_s"].append(s[11])
            c["wing_lift_N"].append(L); c["wing_drag_torque_Nm"].append(-Mzw)
            c["wing_induced_velocity_m_s"].append(vi)
            c["motor_thrust_total_N"].append(sum(fa))
            c["motor_thrust_vertical_N"].append(r20 * m[0] + r21 * m[1] + r22 * m[2])
            c["motor_yaw_torque_Nm"].append(m[5]); c["motor_yaw_canted_Nm"].append(mzc)
            c["motor_yaw_reaction_Nm"].append(mzr); c["residual_torque_Nm"].append(m[5] + Mzw)
            for i in range(nm):
                fcols[i].append(fa[i])
        if k == n_steps:
            break
        s = step(s, dt, loads, lag)
        if lag:
            motor = [u[i] + (motor[i] - u[i]) * wts[3] for i in range(nm)]
        if s[2] < 0.0:  # ground: no penetration, no downward velocity
            s[2] = 0.0
            if s[5] < 0.0:
                s[5] = 0.0
        if progress is not None and (k + 1) % 1000 == 0:
            progress(k + 1)
    out = {k: np.array(v, dtype=float) for k, v in cols.items()}
    for i in range(nm):
        out[f"f{i + 1}_N"] = np.array(fcols[i], dtype=float)
    info = {"steps": n_steps, "saturated_steps": ctl.saturated, "final_state": list(s),
            "saturated_after_event_steps": sat_after}
    return out, info


def _settling(t, y, y_ss, band):
    """First time after which |y - y_ss| <= band for the rest of the record (NaN if never)."""
    out = np.abs(y - y_ss) > band
    if not out.any():
        return float(t[0])
    last = int(np.nonzero(out)[0][-1])
    return float(t[last + 1]) if last + 1 < len(t) else float("nan")


def _steady(vehicle, hist, model, duration_s, z_ref_m):
    """The steady-state summary; ``z_ref_m``: the altitude reference at the end of the run."""
    t = np.array(hist["t_s"])
    win = t >= (1.0 - STEADY_FRACTION) * duration_s - 1e-12
    if not win.any():  # a run shorter than one record interval: its last record
        win[-1] = True
    mean = lambda c: float(np.asarray(hist[c])[win].mean())  # noqa: E731
    omega = mean("yaw_rate_rad_s")
    z = mean("z_m")
    L = mean("wing_lift_N")
    T = mean("motor_thrust_total_N")
    Tv = mean("motor_thrust_vertical_N")
    tau_m = mean("motor_yaw_torque_Nm")
    tau_w = mean("wing_drag_torque_Nm")
    W = vehicle.weight_N
    yaw = np.asarray(hist["yaw_rate_rad_s"])
    settle = _settling(t, yaw, omega, SETTLE_BAND * abs(omega)) if abs(omega) > 1e-9 else float("nan")
    z0 = vehicle.initial_altitude_m
    zs = np.asarray(hist["z_m"])
    z_settle = _settling(t, zs, z, SETTLE_BAND * max(abs(z - z0), 1e-9))
    power = power_budget(T, tau_m, tau_w, omega, W, vehicle.prop_area_m2, vehicle.air.rho_kg_m3,
                         vehicle.motor_efficiency)
    fs = [mean(f"f{i + 1}_N") for i in range(len(vehicle.motors))]
    steady = {
        "yaw_rate_rad_s": omega,
        "yaw_rate_rpm": omega * 60.0 / (2 * math.pi),
        "altitude_m": z,
        "altitude_error_m": z - z_ref_m,
        "wing_lift_N": L,
        "wing_lift_fraction": L / W,
        "weight_N": W,
        "motor_thrust_total_N": T,
        "motor_thrust_vertical_N": Tv,
        "motor_thrust_per_motor_N": fs,
        "motor_yaw_torque_Nm": tau_m,
        "motor_yaw_torque_canted_Nm": mean("motor_yaw_canted_Nm"),
        "motor_yaw_torque_reaction_Nm": mean("motor_yaw_reaction_Nm"),
        "wing_drag_torque_Nm": tau_w,
        "residual_torque_Nm": tau_m - tau_w,
        "wing_lift_to_drag": (L / (tau_w / 0.5)) if tau_w > 0 else float("nan"),
        "wing_induced_velocity_m_s": mean("wing_induced_velocity_m_s"),
        "settling_time_s": settle,
        "altitude_settling_time_s": z_settle,
        "power": power,
    }
    elements = None
    if model is not None:
        vz = mean("vz_m_s")
        e = model.solve(omega, vz)
        g = model.rotor
        elements = Columns({
            "r_m": g.r_m, "chord_m": g.chord_m, "foil": list(model.section.station_foil),
            "V_m_s": abs(omega) * g.r_m, "Re": np.asarray(e.re, float).ravel(),
            "alpha_deg": np.degrees(np.asarray(e.alpha_rad, float).ravel()),
            "phi_deg": np.degrees(np.asarray(e.phi_rad, float).ravel()),
            "cl": np.asarray(e.cl).ravel(), "cd": np.asarray(e.cd).ravel(),
            "lift_N_per_m": np.asarray(e.dT_dr_N_per_m).ravel(),
            "torque_Nm_per_m": np.asarray(e.dQ_dr_Nm_per_m).ravel(),
            "alpha_in_range": np.asarray(e.alpha_ok).ravel(),
            "re_in_range": np.asarray(e.re_ok).ravel()})
        steady["wing_tip_radius_m"] = g.r_tip_m
        steady["wing_lift_direct_N"] = e.lift_N
        steady["wing_drag_torque_direct_Nm"] = e.torque_Nm
    return steady, elements
