"""The steady spin solved directly, without time stepping (``airfoil trim``).

At the spinning equilibrium the vehicle is level, still and at its target altitude; the controller
(:class:`airfoil_tool.sim.control.Controller`) then commands per-motor thrusts ``f = P d`` with ``P``
the pseudo-inverse of the allocation matrix (rows: body force z, roll and pitch moment of 1 N per
motor) and ``d = (W - L(omega), 0, 0)``: the motors carry what the wings do not. Each motor's unit
yaw moment is ``m_z,i = r_i sin(a_i) + k_i cos(a_i)`` (canted thrust on its arm plus the propeller
reaction; :func:`airfoil_tool.sim.control.motor_unit_loads`), so the motors' yaw torque is
``(W - L) g_arm`` with ``g_arm = sum_i m_z,i P_i0`` [m] (``r tan a + k`` for the paper's layout of
equal motors). The spin settles where it balances the wings' drag torque (paper Sec. "Problem
Premise", torque balance)::

    h(omega) = (W - L(omega)) g_arm - Q(omega) - Q_extra(omega) = 0

``L(omega)`` and ``Q(omega)`` are the lift and drag torque of all wings at hover
(:meth:`airfoil_tool.sim.aero.WingModel.solve`, the simulator's own wing loads, either aero model);
``Q_extra`` the vehicle's drag torque besides the wings (:mod:`airfoil_tool.parasitic`: arms, hub,
winglets, the propellers' in-plane drag ``k_H omega (W - L) sum P_i0 r_i^2``).
``h(0) = W g_arm > 0`` and ``h`` falls as the wings load up; the root is bracketed on a grid of spin
rates (one batched solve) and refined by Brent's method, which takes the grid's loads at the bracket
ends (a spin rate solved once is not solved again). Dividing by ``Q`` gives the closed form of
the lift share, exact at the trim: ``L/W = rho_LQ g_arm / (1 + rho_LQ g_arm)`` with ``rho_LQ = L/Q``
[1/m] the rotor's lift-to-torque ratio.

There is no equilibrium when ``g_arm <= 0`` (the motors cannot spin the vehicle up), when ``h`` does
not change sign below :data:`OMEGA_MAX_RAD_S`, or when a motor would need a thrust outside its
limits; the result then says why (``ok`` False, ``reason``).

Given a target spin rate instead, :func:`trim_cant` finds the cant of the canted motors (all alike)
that trims there.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from airfoil_tool.errors import InputError
from airfoil_tool.numerics import find_root

#: the fastest spin the bracket searches [rad/s]
OMEGA_MAX_RAD_S = 60.0
_GRID = 14
#: a jump of the wing torque (a section changing flow branch) up to this fraction of the torque is
#: taken as an equilibrium on the jump (the simulator's load table settles there too)
JUMP_TOLERANCE = 0.02
#: the quantities :func:`sweep` can vary, with their units
SWEEPS = {"cant": "deg", "spin-rate": "rad/s", "mass": "kg", "chord-scale": "-", "pitch-offset": "deg"}


@dataclass(frozen=True)
class Trim:
    """The spinning equilibrium of one vehicle and wing (SI units).

    ``ok`` False means there is no equilibrium (``reason`` says why); the numbers are then those of
    the last state examined (NaN where undefined). With ``ok`` True, ``reason`` may carry a note.
    ``residual_Nm`` is the yaw torque left over (motors minus wings) at the trim.
    """

    vehicle: str
    aero: str
    ok: bool
    reason: str
    omega_rad_s: float
    wing_lift_N: float
    wing_torque_Nm: float
    weight_N: float
    thrust_per_motor_N: tuple[float, ...]
    motor_yaw_torque_Nm: float
    motor_yaw_canted_Nm: float
    motor_yaw_reaction_Nm: float
    g_arm_m: float
    cant_deg: tuple[float, ...]
    power: dict = field(default_factory=dict)
    evaluations: int = 0
    residual_Nm: float = 0.0
    extra_torque_Nm: float = 0.0      # drag torque besides the wings (the vehicle's [drag])

    @property
    def wing_lift_fraction(self) -> float:
        return self.wing_lift_N / self.weight_N

    @property
    def thrust_total_N(self) -> float:
        return float(sum(self.thrust_per_motor_N))

    @property
    def lift_to_torque_1_m(self) -> float:
        """The rotor's lift-to-torque ratio ``rho_LQ = L/Q`` [1/m] at the trim."""
        return self.wing_lift_N / self.wing_torque_Nm if self.wing_torque_Nm > 0 else float("nan")

    @property
    def closed_form_lift_fraction(self) -> float:
        """``rho_LQ g_arm / (1 + rho_LQ g_arm)``: equal to :attr:`wing_lift_fraction` at the trim."""
        x = self.lift_to_torque_1_m * self.g_arm_m
        return x / (1.0 + x) if math.isfinite(x) else float("nan")

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d.update(wing_lift_fraction=self.wing_lift_fraction, thrust_total_N=self.thrust_total_N,
                 lift_to_torque_1_m=self.lift_to_torque_1_m,
                 closed_form_lift_fraction=self.closed_form_lift_fraction,
                 omega_rpm=self.omega_rad_s * 60.0 / (2 * math.pi))
        d["thrust_per_motor_N"] = list(self.thrust_per_motor_N)
        d["cant_deg"] = list(self.cant_deg)
        return d


@dataclass(frozen=True)
class _Allocation:
    """Per-motor thrust per newton of body-z motor force, and the unit yaw moments."""

    share: np.ndarray       # P[:, 0], per motor
    mz: np.ndarray          # total unit yaw moment per motor [m]
    mz_cant: np.ndarray
    mz_react: np.ndarray

    @property
    def g_arm_m(self) -> float:
        return float(self.mz @ self.share)


def allocation(vehicle) -> _Allocation:
    """The controller's allocation at a level trim (see the module docstring)."""
    from airfoil_tool.sim.control import motor_unit_loads

    F, M, mzc, mzr = motor_unit_loads(vehicle)
    B = np.array([[f[2] for f in F], [m[0] for m in M], [m[1] for m in M]], float)
    if np.linalg.matrix_rank(B, tol=1e-9 * max(1.0, np.abs(B).max())) < 3:
        raise InputError(f"vehicle '{vehicle.name}' has no independent vertical force, roll and pitch "
                         "authority (need 3 or more motors at distinct places)", field="vehicle")
    P = np.linalg.pinv(B)
    return _Allocation(P[:, 0].copy(), np.array([m[2] for m in M], float), np.array(mzc, float),
                       np.array(mzr, float))


def _budget(vehicle, T_total, tau_m, tau_w, omega):
    from airfoil_tool.sim.power import power_budget

    return power_budget(T_total, tau_m, tau_w, omega, vehicle.weight_N, vehicle.prop_area_m2,
                        vehicle.air.rho_kg_m3, vehicle.motor_efficiency)


def trim(vehicle, wing_model, *, omega_max_rad_s: float = OMEGA_MAX_RAD_S, xtol_rad_s: float = 1e-6) -> Trim:
    """The steady spin of ``vehicle`` with the wings of ``wing_model`` (a
    :class:`~airfoil_tool.sim.aero.WingModel`, None for no wings); see the module docstring."""
    al = allocation(vehicle)
    W = vehicle.weight_N
    g = al.g_arm_m
    drag = vehicle.drag
    radii2 = np.array([m.radius_m ** 2 for m in vehicle.motors])
    k_prop = drag.prop_drag_s_m * float(al.share @ radii2)   # prop drag torque = k_prop omega (W - L)
    rho = vehicle.air.rho_kg_m3
    B = wing_model.rotor.n_wings if wing_model is not None and hasattr(wing_model, "rotor") else 0
    tip = wing_model.rotor.r_tip_m if B else None

    def extra(omega, L):
        """Drag torque besides the wings at ``omega`` with wing lift ``L`` [N m]."""
        return drag.body_torque_Nm(omega, rho, B, tip) + k_prop * omega * (W - L)
    cants = tuple(m.cant_deg for m in vehicle.motors)
    n_eval = [0]
    aero = wing_model.model if wing_model is not None else "none"

    known: dict[float, tuple[float, float]] = {}    # omega -> (L, Q) solved already

    def loads(omega):
        if wing_model is None:
            return 0.0, 0.0
        hit = known.get(omega)
        if hit is None:
            n_eval[0] += 1
            e = wing_model.solve(omega, 0.0)
            hit = known[omega] = float(e.lift_N), float(e.torque_Nm)
        return hit

    def result(ok, reason, omega, L, Q):
        f = al.share * (W - L)
        tau = float(al.mz @ f)
        q_extra = extra(omega, L) if math.isfinite(omega) else 0.0
        res = tau - Q - q_extra if math.isfinite(omega) else float("nan")
        return Trim(vehicle=vehicle.name, aero=aero, ok=ok, reason=reason, omega_rad_s=float(omega),
                    wing_lift_N=float(L), wing_torque_Nm=float(Q), weight_N=W,
                    thrust_per_motor_N=tuple(float(x) for x in f), motor_yaw_torque_Nm=tau,
                    motor_yaw_canted_Nm=float(al.mz_cant @ f), motor_yaw_reaction_Nm=float(al.mz_react @ f),
                    g_arm_m=g, cant_deg=cants,
                    power=_budget(vehicle, float(np.sum(f)), tau, Q, omega) if ok else {},
                    evaluations=n_eval[0], residual_Nm=res, extra_torque_Nm=q_extra)

    if not g > 0:
        return result(False, f"the motors make no spin-up torque (g_arm = {g:.4g} m): cant them or "
                             "give their propellers a reaction torque", 0.0, 0.0, 0.0)
    if wing_model is None:
        return result(False, "no wings: nothing balances the motors' yaw torque, the spin grows "
                             "without bound", float("inf"), 0.0, 0.0)
    omegas = np.geomspace(0.5, omega_max_rad_s, _GRID)
    L, Q, _ = wing_model.solve_many(omegas, np.zeros_like(omegas))
    n_eval[0] += 1
    known.update((float(w), (float(li), float(qi))) for w, li, qi in zip(omegas, L, Q))
    h = (W - L) * g - Q - np.array([extra(w, li) for w, li in zip(omegas, L)])
    cross = np.flatnonzero((h[:-1] > 0) & (h[1:] <= 0))
    if cross.size == 0 and h[0] <= 0:
        lo, hi = 0.0, omegas[0]
    elif cross.size == 0:
        return result(False, f"the wings' drag torque does not balance the motors below "
                             f"{omega_max_rad_s:g} rad/s", omegas[-1], L[-1], Q[-1])
    else:
        lo, hi = omegas[cross[0]], omegas[cross[0] + 1]

    def hfun(w):
        li, qi = loads(w)
        return (W - li) * g - qi - extra(w, li)

    omega = (find_root(hfun, lo, hi, xtol=xtol_rad_s, rtol=1e-12, field="omega_rad_s")
             if hi > lo else lo)
    Lw, Qw = loads(omega)
    f = al.share * (W - Lw)
    bad = [(i, x, m) for i, (x, m) in enumerate(zip(f, vehicle.motors))
           if not m.thrust_min_N - 1e-9 <= x <= m.thrust_max_N + 1e-9]
    if bad:
        i, x, m = bad[0]
        lim = m.thrust_max_N if x > m.thrust_max_N else m.thrust_min_N
        side = "above thrust_max_N" if x > m.thrust_max_N else "below thrust_min_N"
        return result(False, f"motor {i + 1} would need {x:.3f} N, {side} ({lim:g} N)", omega, Lw, Qw)
    res = (W - Lw) * g - Qw - extra(omega, Lw)
    if abs(res) > JUMP_TOLERANCE * Qw + 1e-9:
        return result(False, f"the wing loads jump at {omega:.4g} rad/s (a section changes flow branch): "
                             f"the torques differ by {res:.3g} N m there, no equilibrium", omega, Lw, Qw)
    note = ("" if abs(res) <= 1e-6 * Qw + 1e-9 else
            f"the equilibrium sits on a jump of the wing loads ({res:.2g} N m: a section changes flow "
            "branch there)")
    return result(True, note, omega, Lw, Qw)


# ----------------------------------------------------------------------------- variations

def _canted(vehicle) -> list[int]:
    idx = [i for i, m in enumerate(vehicle.motors) if m.cant_deg != 0.0]
    return idx or list(range(len(vehicle.motors)))


def with_cant(vehicle, cant_deg: float):
    """The vehicle with every canted motor (all motors when none is canted) at ``cant_deg``."""
    if not (math.isfinite(cant_deg) and 0.0 <= cant_deg < 90.0):
        raise InputError(f"cant {cant_deg!r} deg is outside [0, 90)", field="cant_deg")
    idx = set(_canted(vehicle))
    motors = tuple(dataclasses.replace(m, cant_deg=float(cant_deg)) if i in idx else m
                   for i, m in enumerate(vehicle.motors))
    return dataclasses.replace(vehicle, motors=motors)


def trim_cant(vehicle, wing_model, spin_rate_rad_s: float, *, cant_range_deg=(0.5, 85.0)) -> Trim:
    """The cant of the canted motors (all alike) at which the vehicle trims at ``spin_rate_rad_s``.

    A trimmed spin rate that rises with the cant is bracketed on a scan of cants and refined by
    Brent's method; ``ok`` False (with the reason) when no cant in ``cant_range_deg`` reaches it.
    """
    target = float(spin_rate_rad_s)
    if not (math.isfinite(target) and target > 0):
        raise InputError(f"{spin_rate_rad_s!r} rad/s must be a finite spin rate > 0", field="spin_rate_rad_s")

    def at(c):
        return trim(with_cant(vehicle, c), wing_model)

    scan = np.linspace(cant_range_deg[0], cant_range_deg[1], 18)
    trims = [at(c) for c in scan]
    om = np.array([t.omega_rad_s if math.isfinite(t.omega_rad_s) else np.inf for t in trims])
    d = om - target
    k = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    if k.size == 0:
        reach = [t.omega_rad_s for t in trims if math.isfinite(t.omega_rad_s)]
        best = trims[int(np.argmin(np.abs(d)))]
        return dataclasses.replace(best, ok=False, reason=(
            f"no cant in {cant_range_deg[0]:g}..{cant_range_deg[1]:g} deg trims at {target:g} rad/s "
            f"(reachable {min(reach):.3g}..{max(reach):.3g} rad/s)" if reach else "no cant trims"))
    c = find_root(lambda x: at(x).omega_rad_s - target, scan[k[0]], scan[k[0] + 1], xtol=1e-7,
                  field="cant_deg")
    t = at(c)
    return t if t.ok else dataclasses.replace(t, reason=t.reason + f" (at cant {c:.3f} deg)")


def _scaled_model(wing_model, chord_scale: float = 1.0, pitch_offset_deg: float = 0.0):
    from airfoil_tool.sim.aero import WingModel

    r = wing_model.rotor
    rot = dataclasses.replace(
        r, chord_m=r.chord_m * chord_scale,
        pitch_rad=None if r.pitch_rad is None else r.pitch_rad + math.radians(pitch_offset_deg),
        alpha_design_rad=None if r.alpha_design_rad is None else r.alpha_design_rad + math.radians(pitch_offset_deg))
    return WingModel(rot, wing_model.air, wing_model.section, wing_model.model, swirl=wing_model.swirl,
                     paper_wind=wing_model.paper_wind)


def _sweep_point(vehicle, wing_model, name: str, v: float) -> Trim:
    """The trim at one value ``v`` of the swept quantity ``name`` (see :func:`sweep`)."""
    if name == "cant":
        return trim(with_cant(vehicle, v), wing_model)
    if name == "spin-rate":
        return trim_cant(vehicle, wing_model, v)
    if name == "mass":
        return trim(dataclasses.replace(vehicle, mass_kg=v), wing_model)
    if name == "chord-scale":
        return trim(vehicle, _scaled_model(wing_model, chord_scale=v))
    return trim(vehicle, _scaled_model(wing_model, pitch_offset_deg=v))


def sweep(vehicle, wing_model, name: str, values, executor=None) -> list[tuple[float, Trim]]:
    """Trim at every value of one quantity (:data:`SWEEPS`): ``cant`` [deg] of the canted motors,
    ``spin-rate`` [rad/s] (the cant is trimmed), ``mass`` [kg], ``chord-scale`` [-] of every chord,
    ``pitch-offset`` [deg] added to every section's pitch (and design alpha).

    Every value is checked before any trim. The trims run through ``executor``
    (:mod:`airfoil_tool.executor`; default: one after another in this process), in the order of
    ``values`` whatever order they finish in; a trim that raises is raised here (the first in
    order)."""
    import functools

    from airfoil_tool.executor import SerialExecutor, map_values

    if name not in SWEEPS:
        raise InputError(f"unknown sweep '{name}' (known: {', '.join(SWEEPS)})", field="sweep")
    vals = [float(v) for v in values]
    for v in vals:
        if name == "mass" and not v > 0:
            raise InputError(f"mass {v:g} kg must be > 0", field="sweep")
        if name == "chord-scale" and not v > 0:
            raise InputError(f"chord scale {v:g} must be > 0", field="sweep")
    ex = executor if executor is not None else SerialExecutor()
    trims = map_values(ex, functools.partial(_sweep_point, vehicle, wing_model, name), vals)
    return list(zip(vals, trims))


SWEEP_COLUMNS = ["value", "ok", "omega_rad_s", "cant_deg", "wing_lift_N", "wing_lift_fraction",
                 "thrust_max_motor_N", "thrust_total_N", "wing_torque_Nm", "lift_to_torque_1_m",
                 "wing_W", "thrust_W", "yaw_W", "total_W", "reduction", "reason"]


def sweep_rows(results) -> list[dict]:
    """One flat row per swept value (:data:`SWEEP_COLUMNS`)."""
    rows = []
    for v, t in results:
        p = t.power or {}
        nan = float("nan")
        canted = [c for c in t.cant_deg if c != 0.0]
        rows.append({"value": v, "ok": t.ok, "omega_rad_s": t.omega_rad_s,
                     "cant_deg": canted[0] if canted else 0.0,
                     "wing_lift_N": t.wing_lift_N, "wing_lift_fraction": t.wing_lift_fraction,
                     "thrust_max_motor_N": max(t.thrust_per_motor_N), "thrust_total_N": t.thrust_total_N,
                     "wing_torque_Nm": t.wing_torque_Nm, "lift_to_torque_1_m": t.lift_to_torque_1_m,
                     "wing_W": p.get("wing_W", nan), "thrust_W": p.get("thrust_W", nan),
                     "yaw_W": p.get("yaw_W", nan), "total_W": p.get("total_W", nan),
                     "reduction": p.get("reduction", nan), "reason": t.reason})
    return rows
