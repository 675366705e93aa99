"""Vehicle description for ``airfoil simulate``: TOML files with SI units in the key names.

A vehicle file (see ``data/vehicles/paper-sim.toml``) has these tables; every key is optional
unless marked *required*; unknown keys and wrong types are an :class:`InputError` naming the key::

    name = "paper-sim"                 description = "..."
    mass_kg = 0.80                     the flying mass, wings included; or instead
    mass_without_wings_kg = 0.53       the airframe (body, motors, battery, arms): the flying mass is
                                       then this + count x the mass model's mass of one wing of the
                                       [wings] table (:func:`airfoil_tool.mass.wings_mass_kg`, printed
                                       as [wings] print_*); exactly one of the two (required)
    inertia_kg_m2 = [Ixx, Iyy, Izz]    or a 3x3 list of lists (required)
    gravity_m_s2 = 9.80665
    estimates = ["inertia_kg_m2", ...] quantities that are estimates, not measured/published

    [air]      density_kg_m3 = 1.225, viscosity_Pa_s = 1.81e-5
    [[motors]] position_m = [x, y, z] (required), cant_deg = 0, cant_sense = 1 (+1 tilts the thrust
               toward the +yaw tangential direction t = (-sin az, cos az, 0); -1 the other way),
               spin_dir = 1 (sign of the propeller reaction torque about +z; +1 adds to the canted-
               thrust yaw torque, as on the paper's vehicle where all props spin the same way),
               thrust_min_N = 0, thrust_max_N (required), reaction_torque_m = 0.015 (reaction torque =
               reaction_torque_m x thrust, about the thrust axis; its z part is k f cos(cant)),
               prop_diameter_m (required)
    [wings]    count = 0, azimuth_deg = [...], table = "paper-wing.csv" (a wing table CSV; relative
               paths are looked up beside the TOML file, then in data/designs), elements = 30,
               r_tip_m (default: the table's last radius), design_omega_rad_s = 9.27 (used to derive
               pitch from alpha when the table has no pitch_deg), swirl = true (the bemt model's
               tangential induction; false for the swirl-free balance), paper_wind = "omega_r",
               slipstream = false (bemt: the propellers' wakes blow on the wing elements they meet,
               :mod:`airfoil_tool.slipstream`, at the trim's thrusts), winglet_height_m = 0 (a winglet
               at each tip: moves the edge of the tip loss out, :attr:`airfoil_tool.rotor.Rotor.tip_loss_radius_m`;
               its drag is ``[drag] winglet_cd_area_m2``), print_infill = 0, print_perimeters = 1, print_density_kg_m3 = 1240 (how the wings are
               printed for their mass, :class:`airfoil_tool.mass.PrintMaterial`; default a single-wall
               PLA shell)
    [control]  target_altitude_m = 1.5, altitude_kp_N_m = 5, altitude_kd_N_s_m = 20,
               altitude_ki_N_m_s = 0, gain_ramp_s = 3 (smoothstep ramp of the altitude PID gains),
               attitude_kp_Nm_rad, attitude_kd_Nm_s_rad, spin_kp_Nm_s_rad (for --spin-rate),
               motor_time_constant_s = 0 (first-order thrust lag), control_delay_s = 0 (command delay;
               both seen by ``airfoil stability``), position_kp_1_s2 = 0.5, position_kd_1_s = 1.2,
               max_tilt_deg = 15 (the position loop of ``simulate --waypoints``)
    [initial]  altitude_m = 0.05, yaw_rate_rad_s = 0
    [power]    motor_efficiency = 0.65
    [checks]   max_spin_rate_rad_s = 10, max_altitude_error_m = 0.05, thrust_margin = 0.10,
               max_mass_kg = 1.0, max_arm_m = 0.65
    [[events]] kind = "motor_loss" (motor, at_s, fade_s = 0, remaining = 0), "altitude_step" (at_s,
               target_m) or "gust_torque" (at_s, duration_s, torque_N_m): :mod:`airfoil_tool.sim.events`
    [drag]     drag torque besides the wings (all 0 = off; :mod:`airfoil_tool.parasitic`): arm_count,
               arm_width_m, arm_r_inner_m, arm_r_outer_m, arm_cd, hub_cd_area_m2, hub_radius_m,
               winglet_cd_area_m2, prop_drag_s_m
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from airfoil_tool.errors import InputError, fields_named
from airfoil_tool.mass import FLIGHT_WING_MATERIAL, PrintMaterial, material_text
from airfoil_tool.paths import designs_dir, vehicles_dir
from airfoil_tool.sim.events import parse_events
from airfoil_tool.parasitic import ParasiticDrag
from airfoil_tool.rotor import Air

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PRESETS = ("paper-sim", "config-1", "config-2")
#: the most blade elements a wing may be split into
MAX_ELEMENTS = 2000

_NUM, _INT, _STR = "number", "integer", "string"

_TOP = {"name": _STR, "description": _STR, "mass_kg": _NUM, "mass_without_wings_kg": _NUM,
        "inertia_kg_m2": "inertia",
        "gravity_m_s2": _NUM, "estimates": ("list", _STR),
        "air": "table", "motors": "motors", "wings": "table", "control": "table",
        "initial": "table", "power": "table", "checks": "table", "drag": "table", "events": "events"}
_TABLES = {
    "air": {"density_kg_m3": (_NUM, 1.225), "viscosity_Pa_s": (_NUM, 1.81e-5)},
    "wings": {"count": (_INT, 0), "azimuth_deg": (("list", _NUM), None), "table": (_STR, None),
              "elements": (_INT, 30), "r_tip_m": (_NUM, None), "design_omega_rad_s": (_NUM, 9.27),
              "swirl": ("boolean", True), "paper_wind": (_STR, "omega_r"), "slipstream": ("boolean", False),
              "winglet_height_m": (_NUM, 0.0), "print_infill": (_NUM, 0.0), "print_perimeters": (_INT, 1), "print_density_kg_m3": (_NUM, 1240.0)},
    "control": {"target_altitude_m": (_NUM, 1.5), "altitude_kp_N_m": (_NUM, 5.0),
                "altitude_kd_N_s_m": (_NUM, 20.0), "altitude_ki_N_m_s": (_NUM, 0.0),
                "gain_ramp_s": (_NUM, 3.0), "attitude_kp_Nm_rad": (_NUM, None),
                "attitude_kd_Nm_s_rad": (_NUM, None), "spin_kp_Nm_s_rad": (_NUM, None),
                "motor_time_constant_s": (_NUM, 0.0), "control_delay_s": (_NUM, 0.0),
                "position_kp_1_s2": (_NUM, 0.5), "position_kd_1_s": (_NUM, 1.2),
                "max_tilt_deg": (_NUM, 15.0)},
    "initial": {"altitude_m": (_NUM, 0.05), "yaw_rate_rad_s": (_NUM, 0.0)},
    "power": {"motor_efficiency": (_NUM, 0.65)},
    "drag": {"arm_count": (_INT, 0), "arm_width_m": (_NUM, 0.0), "arm_r_inner_m": (_NUM, 0.0),
             "arm_r_outer_m": (_NUM, 0.0), "arm_cd": (_NUM, 0.0), "hub_cd_area_m2": (_NUM, 0.0),
             "hub_radius_m": (_NUM, 0.0), "winglet_cd_area_m2": (_NUM, 0.0), "prop_drag_s_m": (_NUM, 0.0)},
    "checks": {"max_spin_rate_rad_s": (_NUM, 10.0), "max_altitude_error_m": (_NUM, 0.05),
               "thrust_margin": (_NUM, 0.10), "max_mass_kg": (_NUM, 1.0), "max_arm_m": (_NUM, 0.65)},
}
_MOTOR = {"position_m": (("list", _NUM, 3), "required"), "cant_deg": (_NUM, 0.0),
          "cant_sense": (_INT, 1), "spin_dir": (_INT, 1), "thrust_min_N": (_NUM, 0.0),
          "thrust_max_N": (_NUM, "required"), "reaction_torque_m": (_NUM, 0.015),
          "prop_diameter_m": (_NUM, "required")}


@dataclass(frozen=True)
class Motor:
    """One rotor, thrust commanded in [thrust_min_N, thrust_max_N] (its lag and delay: ``[control]``)."""
    position_m: tuple[float, float, float]
    cant_deg: float
    cant_sense: int
    spin_dir: int
    thrust_min_N: float
    thrust_max_N: float
    reaction_torque_m: float
    prop_diameter_m: float

    @property
    def radius_m(self) -> float:
        return math.hypot(self.position_m[0], self.position_m[1])

    @property
    def axis(self) -> tuple[float, float, float]:
        """Unit thrust direction in the body frame: sin(a) t_i + cos(a) z (paper Eq. resulting force)."""
        x, y, _ = self.position_m
        rr = math.hypot(x, y)
        tx, ty = (-y / rr, x / rr) if rr > 0 else (0.0, 1.0)
        a = math.radians(self.cant_deg) * self.cant_sense
        return (math.sin(a) * tx, math.sin(a) * ty, math.cos(a))


@dataclass(frozen=True)
class WingSpec:
    count: int = 0
    azimuth_deg: tuple[float, ...] = ()
    table: str | None = None          # resolved path of the wing table CSV
    elements: int = 30
    r_tip_m: float | None = None
    design_omega_rad_s: float = 9.27
    swirl: bool = True                # bemt: tangential induction (angular momentum); on by default
    paper_wind: str = "omega_r"       # paper model: q and Re from omega r or the resultant wind
    slipstream: bool = False          # bemt: the propellers' wakes on the wing elements they meet
    winglet_height_m: float = 0.0     # a winglet at each tip (its tip-loss relief; 0: none)
    material: PrintMaterial = PrintMaterial(**FLIGHT_WING_MATERIAL)   # how the wings print (their mass)


@dataclass(frozen=True)
class Control:
    target_altitude_m: float = 1.5
    altitude_kp_N_m: float = 5.0
    altitude_kd_N_s_m: float = 20.0
    altitude_ki_N_m_s: float = 0.0
    gain_ramp_s: float = 3.0
    attitude_kp_Nm_rad: float | None = None     # default: I_xy * (10 rad/s)^2
    attitude_kd_Nm_s_rad: float | None = None   # default: 2 * 0.9 * I_xy * 10 rad/s
    spin_kp_Nm_s_rad: float | None = None       # default: I_zz * 5 1/s
    motor_time_constant_s: float = 0.0          # first-order thrust lag of the motors (0 = none)
    control_delay_s: float = 0.0                # delay between measurement and thrust command (0 = none)
    position_kp_1_s2: float = 0.5               # waypoints: a_des = KP (p_ref - p) - KD v [1/s^2]
    position_kd_1_s: float = 1.2                # [1/s]
    max_tilt_deg: float = 15.0                  # cap of the commanded tilt (|a_des| <= g tan(cap))


@dataclass(frozen=True)
class Checks:
    max_spin_rate_rad_s: float = 10.0
    max_altitude_error_m: float = 0.05
    thrust_margin: float = 0.10
    max_mass_kg: float = 1.0
    max_arm_m: float = 0.65

    def __post_init__(self):
        for f in ("max_spin_rate_rad_s", "max_altitude_error_m", "max_mass_kg", "max_arm_m"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"{v!r} must be a finite number > 0", field=f)


@dataclass(frozen=True)
class Vehicle:
    """A spinning-quadrotor airframe (all SI).

    ``mass_kg`` is the flying mass, wings included (what the dynamics, the trim and the mass check
    use). When the vehicle file states ``mass_without_wings_kg``, that is ``mass_without_wings_kg``
    and ``mass_kg = mass_without_wings_kg + wings_mass_kg``, with ``wings_mass_basis`` saying how the
    wings' mass was found; otherwise both are None (the wings' part of ``mass_kg`` is unknown).
    """
    name: str
    mass_kg: float
    inertia_kg_m2: tuple[tuple[float, float, float], ...]
    motors: tuple[Motor, ...]
    wings: WingSpec = WingSpec()
    control: Control = Control()
    checks: Checks = Checks()
    air: Air = Air()
    drag: ParasiticDrag = ParasiticDrag()
    gravity_m_s2: float = 9.80665
    motor_efficiency: float = 0.65
    initial_altitude_m: float = 0.05
    initial_yaw_rate_rad_s: float = 0.0
    description: str = ""
    estimates: tuple[str, ...] = ()
    source: str = ""
    events: tuple = ()               # [[events]] (airfoil_tool.sim.events)
    mass_without_wings_kg: float | None = None   # the airframe, when the file states it
    wings_mass_kg: float | None = None           # all wings, when the airframe is known
    wings_mass_basis: str = ""                   # how wings_mass_kg was found

    def mass_parts(self) -> dict:
        """``{"mass_kg", "mass_without_wings_kg", "wings_mass_kg", "wings_mass_basis"}`` (JSON-ready;
        the last three None when only the flying mass is known)."""
        known = self.mass_without_wings_kg is not None
        return {"mass_kg": float(self.mass_kg),
                "mass_without_wings_kg": float(self.mass_without_wings_kg) if known else None,
                "wings_mass_kg": float(self.wings_mass_kg) if known else None,
                "wings_mass_basis": self.wings_mass_basis if known else None}

    @property
    def density_kg_m3(self) -> float:
        """Air density [kg/m^3] (of :attr:`air`)."""
        return self.air.rho_kg_m3

    @property
    def viscosity_Pa_s(self) -> float:
        """Air dynamic viscosity [Pa s] (of :attr:`air`)."""
        return self.air.mu_Pa_s

    @property
    def weight_N(self) -> float:
        return self.mass_kg * self.gravity_m_s2

    @property
    def prop_area_m2(self) -> float:
        """Total propeller disk area (m^2), the paper's A_motor."""
        return sum(math.pi * (m.prop_diameter_m / 2) ** 2 for m in self.motors)

    @property
    def arm_m(self) -> float:
        """Largest radius of any motor or wing tip (m)."""
        r = [m.radius_m for m in self.motors]
        if self.wings.count and self.wings.r_tip_m:
            r.append(self.wings.r_tip_m)
        return max(r) if r else 0.0


# --------------------------------------------------------------------------- loading

def _kind_ok(kind, v) -> bool:
    if kind == "boolean":
        return isinstance(v, bool)
    if kind == _NUM:
        return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    if kind == _INT:
        return isinstance(v, int) and not isinstance(v, bool)
    if kind == _STR:
        return isinstance(v, str)
    if isinstance(kind, tuple) and kind[0] == "list":
        if not isinstance(v, list) or not all(_kind_ok(kind[1], x) for x in v):
            return False
        return len(kind) < 3 or len(v) == kind[2]
    return False


def _kind_name(kind) -> str:
    if isinstance(kind, tuple):
        n = f" of {kind[2]}" if len(kind) > 2 else ""
        return f"a list{n} of {kind[1]}s"
    return f"a{'n' if kind == _INT else ''} {kind}"


def _check(where: str, key: str, kind, v, path) -> Any:
    if not _kind_ok(kind, v):
        raise InputError(f"{where}{key}: expected {_kind_name(kind)}, got {v!r}", path=path)
    return float(v) if kind == _NUM else v


def _table(doc: dict, name: str, path) -> dict:
    raw = doc.get(name, {})
    if not isinstance(raw, dict):
        raise InputError(f"[{name}]: expected a table", path=path)
    schema = _TABLES[name]
    out = {}
    for k, v in raw.items():
        if k not in schema:
            raise InputError(f"[{name}] {k}: unknown key (known: {', '.join(schema)})", path=path)
        out[k] = _check(f"[{name}] ", k, schema[k][0], v, path)
    for k, (_, default) in schema.items():
        out.setdefault(k, default)
    return out


def _inertia(v, path):
    bad = InputError(f"inertia_kg_m2: expected [Ixx, Iyy, Izz] or a 3x3 list of numbers, got {v!r}",
                     path=path)
    if _kind_ok(("list", _NUM, 3), v):
        I = ((float(v[0]), 0.0, 0.0), (0.0, float(v[1]), 0.0), (0.0, 0.0, float(v[2])))
    elif isinstance(v, list) and len(v) == 3 and all(_kind_ok(("list", _NUM, 3), row) for row in v):
        I = tuple(tuple(float(x) for x in row) for row in v)
    else:
        raise bad
    if any(abs(I[i][j] - I[j][i]) > 1e-12 for i in range(3) for j in range(3)):
        raise InputError("inertia_kg_m2: the matrix is not symmetric", path=path)
    if min(I[0][0], I[1][1], I[2][2]) <= 0:
        raise InputError("inertia_kg_m2: diagonal entries must be positive", path=path)
    import numpy as np

    ev = np.linalg.eigvalsh(np.array(I, dtype=float))
    if not ev[0] > 1e-12 * max(1.0, ev[-1]):
        raise InputError(f"inertia_kg_m2: the matrix is not positive definite (principal moments "
                         f"{', '.join(f'{x:.3g}' for x in ev)} kg m^2)", path=path)
    a, b, c = sorted(ev)
    if c > a + b + 1e-9 * c:
        raise InputError(f"inertia_kg_m2: principal moments {a:.3g}, {b:.3g}, {c:.3g} kg m^2 break the "
                         "triangle inequality (no rigid body has them)", path=path)
    return I


def _resolve_table(text: str, base: Path | None, path) -> str:
    p = Path(text).expanduser()
    cands = [p] if p.is_absolute() else ([base / p] if base else []) + [designs_dir() / p, Path.cwd() / p]
    for c in cands:
        if c.is_file():
            return str(c)
    raise InputError(f"[wings] table: wing table '{text}' not found (looked beside the vehicle file "
                     f"and in {designs_dir()})", path=path)


def vehicle_from_dict(doc: dict, path: str | Path | None = None, base: Path | None = None) -> Vehicle:
    """Build and validate a :class:`Vehicle` from a parsed TOML document."""
    for k in doc:
        if k not in _TOP:
            raise InputError(f"{k}: unknown key (known: {', '.join(_TOP)})", path=path)
    n_mass = ("mass_kg" in doc) + ("mass_without_wings_kg" in doc)
    if n_mass != 1:
        raise InputError("mass_kg, mass_without_wings_kg: give exactly one (the flying mass, or the airframe "
                         f"without its wings), not {'both' if n_mass else 'neither'}", path=path,
                         field="mass_without_wings_kg" if n_mass else "mass_kg")
    for k in ("inertia_kg_m2", "motors"):
        if k not in doc:
            raise InputError(f"{k}: required key is missing", path=path)
    top = {}
    for k, kind in _TOP.items():
        if k in doc and kind not in ("table", "motors", "inertia", "events"):
            top[k] = _check("", k, kind, doc[k], path)
    if "mass_kg" in top and top["mass_kg"] <= 0:
        raise InputError("mass_kg: must be positive", path=path, field="mass_kg")
    if "mass_without_wings_kg" in top and top["mass_without_wings_kg"] <= 0:
        raise InputError(f"mass_without_wings_kg: {top['mass_without_wings_kg']:g} kg must be positive",
                         path=path, field="mass_without_wings_kg")
    if "gravity_m_s2" in top and not 0 < top["gravity_m_s2"] <= 100:
        raise InputError(f"gravity_m_s2: {top['gravity_m_s2']:g} m/s^2 must be in (0, 100]", path=path)
    inertia = _inertia(doc["inertia_kg_m2"], path)
    mots = doc["motors"]
    if not isinstance(mots, list) or not mots or not all(isinstance(m, dict) for m in mots):
        raise InputError("motors: expected one or more [[motors]] tables", path=path)
    motors = []
    for i, m in enumerate(mots):
        where = f"[[motors]] #{i + 1} "
        vals = {}
        for k, v in m.items():
            if k not in _MOTOR:
                raise InputError(f"{where}{k}: unknown key (known: {', '.join(_MOTOR)})", path=path)
            vals[k] = _check(where, k, _MOTOR[k][0], v, path)
        for k, (_, default) in _MOTOR.items():
            if k not in vals:
                if default == "required":
                    raise InputError(f"{where}{k}: required key is missing", path=path)
                vals[k] = default
        if vals["cant_sense"] not in (-1, 1) or vals["spin_dir"] not in (-1, 1):
            raise InputError(f"{where}cant_sense/spin_dir: must be 1 or -1", path=path)
        if not 0 <= vals["thrust_min_N"] < vals["thrust_max_N"]:
            raise InputError(f"{where}thrust_max_N: need 0 <= thrust_min_N < thrust_max_N", path=path)
        if vals["prop_diameter_m"] <= 0:
            raise InputError(f"{where}prop_diameter_m: must be positive", path=path)
        vals["position_m"] = tuple(float(x) for x in vals["position_m"])
        if math.hypot(vals["position_m"][0], vals["position_m"][1]) < 1e-6:
            raise InputError(f"{where}position_m: a motor on the spin axis (radius 0) has no tangential "
                             "direction to cant toward; give it a radius > 0", path=path)
        if not 0.0 <= vals["cant_deg"] < 90.0:
            raise InputError(f"{where}cant_deg: {vals['cant_deg']:g} deg is outside [0, 90)", path=path)
        if not vals["reaction_torque_m"] >= 0:
            raise InputError(f"{where}reaction_torque_m: must be >= 0 (the sign is spin_dir)", path=path)
        motors.append(Motor(**vals))
    air = _table(doc, "air", path)
    wt = _table(doc, "wings", path)
    ctl = _table(doc, "control", path)
    ini = _table(doc, "initial", path)
    pw = _table(doc, "power", path)
    ck = _table(doc, "checks", path)
    if wt["count"] < 0:
        raise InputError("[wings] count: must be >= 0", path=path)
    if wt["paper_wind"] not in ("omega_r", "resultant"):
        raise InputError(f"[wings] paper_wind: '{wt['paper_wind']}' is not omega_r or resultant", path=path)
    table = None
    if wt["count"] > 0:
        if not wt["table"]:
            raise InputError("[wings] table: required when count > 0", path=path)
        table = _resolve_table(wt["table"], base, path)
    az = wt["azimuth_deg"]
    if az is None:
        az = [360.0 * k / wt["count"] for k in range(wt["count"])] if wt["count"] else []
    if len(az) != wt["count"]:
        raise InputError(f"[wings] azimuth_deg: {len(az)} values for count = {wt['count']}", path=path)
    if not 2 <= wt["elements"] <= MAX_ELEMENTS:
        raise InputError(f"[wings] elements: {wt['elements']} is outside 2..{MAX_ELEMENTS}", path=path)
    h = wt["winglet_height_m"]
    if not (math.isfinite(h) and 0 <= h and (wt["r_tip_m"] is None or h < wt["r_tip_m"])):
        raise InputError(f"[wings] winglet_height_m: {h:g} m must be >= 0 and less than the tip radius",
                         path=path)
    for k in ("altitude_kp_N_m", "altitude_kd_N_s_m", "altitude_ki_N_m_s", "gain_ramp_s",
              "attitude_kp_Nm_rad", "attitude_kd_Nm_s_rad", "spin_kp_Nm_s_rad", "motor_time_constant_s",
              "control_delay_s", "position_kp_1_s2", "position_kd_1_s"):
        if ctl[k] is not None and ctl[k] < 0:
            raise InputError(f"[control] {k}: {ctl[k]:g} must be >= 0 (a negative gain destabilizes "
                             "the loop)", path=path)
    if not 0 < ctl["max_tilt_deg"] < 90:
        raise InputError(f"[control] max_tilt_deg: {ctl['max_tilt_deg']:g} deg is outside (0, 90)", path=path)
    if ini["altitude_m"] < 0:
        raise InputError(f"[initial] altitude_m: {ini['altitude_m']:g} m is below the ground (z = 0)",
                         path=path)
    for k in ("max_spin_rate_rad_s", "max_mass_kg", "max_arm_m"):
        if not ck[k] > 0:
            raise InputError(f"[checks] {k}: must be > 0", path=path)
    if not (ck["max_altitude_error_m"] > 0 and 0 <= ck["thrust_margin"] < 1):
        raise InputError("[checks] max_altitude_error_m must be > 0 and thrust_margin in [0, 1)", path=path)
    if not 0 < pw["motor_efficiency"] <= 1:
        raise InputError("[power] motor_efficiency: must be in (0, 1]", path=path)
    with fields_named({"rho_kg_m3": "[air] density_kg_m3", "mu_Pa_s": "[air] viscosity_Pa_s"},
                      as_keys=True, path=path):
        air_v = Air(air["density_kg_m3"], air["viscosity_Pa_s"])
    dr = _table(doc, "drag", path)
    with fields_named({k: f"[drag] {k}" for k in dr}, as_keys=True, path=path):
        drag_v = ParasiticDrag(**dr)
    with fields_named({"infill": "[wings] print_infill", "perimeters": "[wings] print_perimeters",
                       "density_kg_m3": "[wings] print_density_kg_m3"}, as_keys=True, path=path):
        material = PrintMaterial(density_kg_m3=wt["print_density_kg_m3"], infill=wt["print_infill"],
                                 perimeters=wt["print_perimeters"])
    wings = WingSpec(count=wt["count"], azimuth_deg=tuple(float(a) for a in az), table=table,
                     elements=wt["elements"], r_tip_m=wt["r_tip_m"],
                     design_omega_rad_s=wt["design_omega_rad_s"], swirl=wt["swirl"],
                     paper_wind=wt["paper_wind"], slipstream=wt["slipstream"],
                     winglet_height_m=float(wt["winglet_height_m"]), material=material)
    airframe = top.get("mass_without_wings_kg")
    wings_kg = None
    if airframe is not None:
        with fields_named({"wing": "[wings] table", "r_tip_m": "[wings] r_tip_m", "foils": "[wings] table"},
                          as_keys=True, path=path):
            wings_kg = table_wings_mass_kg(wings) if wings.count else 0.0
    return Vehicle(
        name=top.get("name", Path(path).stem if path else "vehicle"),
        description=top.get("description", ""),
        mass_kg=top["mass_kg"] if airframe is None else airframe + wings_kg,
        inertia_kg_m2=inertia, motors=tuple(motors), wings=wings,
        control=Control(**ctl), checks=Checks(**ck),
        air=air_v, drag=drag_v,
        gravity_m_s2=top.get("gravity_m_s2", 9.80665), motor_efficiency=pw["motor_efficiency"],
        initial_altitude_m=ini["altitude_m"], initial_yaw_rate_rad_s=ini["yaw_rate_rad_s"],
        estimates=tuple(top.get("estimates", ())), source=str(path) if path else "",
        events=parse_events(doc["events"], len(motors), path) if "events" in doc else (),
        mass_without_wings_kg=airframe, wings_mass_kg=wings_kg,
        wings_mass_basis="" if airframe is None else _table_basis(Path(table).name, material) if table
        else "no wings")


def table_wings_mass_kg(wings: WingSpec, table=None, coords=None) -> float:
    """Mass of all ``wings.count`` wings [kg] of the wing table ``table`` (default ``wings.table``),
    on the simulator's blade elements (``wings.elements`` strips to ``wings.r_tip_m``):
    :func:`airfoil_tool.mass.wings_mass_kg`, printed as ``wings.material``. ``coords``: foil
    outlines of foils that are not bundled (:func:`airfoil_tool.loft.foil_coords_from`)."""
    from airfoil_tool.mass import wings_mass_kg
    from airfoil_tool.rotor import Rotor

    if table is None:
        from airfoil_tool.wingtable import read_wing_columns

        table = read_wing_columns(wings.table)
    rotor = Rotor.from_wing_table(table, wings.count, elements=wings.elements, r_tip_m=wings.r_tip_m)
    return wings_mass_kg(rotor, coords, wings.material)


def with_wings_mass(vehicle: Vehicle, wings_mass_kg: float, basis: str) -> Vehicle:
    """``vehicle`` flying wings of ``wings_mass_kg`` (all of them) found by ``basis``: its flying mass
    becomes ``mass_without_wings_kg + wings_mass_kg``. A vehicle that states only its flying mass
    (``mass_kg``, wings included in an unknown part) is returned unchanged."""
    import dataclasses

    if vehicle.mass_without_wings_kg is None:
        return vehicle
    w = float(wings_mass_kg)
    if not (math.isfinite(w) and w >= 0):
        raise InputError(f"{w!r} kg must be a finite mass >= 0", field="wings_mass_kg")
    return dataclasses.replace(vehicle, mass_kg=vehicle.mass_without_wings_kg + w, wings_mass_kg=w,
                               wings_mass_basis=basis)


def with_wing_table(vehicle: Vehicle, table, coords=None, basis: str | None = None) -> Vehicle:
    """``vehicle`` flying the wing table ``table`` in place of its own: when it states its airframe
    mass, its flying mass becomes airframe + :func:`table_wings_mass_kg` of ``table``; otherwise it
    is unchanged (its ``mass_kg`` is taken as including whatever wings it flies)."""
    if vehicle.mass_without_wings_kg is None or not vehicle.wings.count:
        return vehicle
    from airfoil_tool.wingtable import table_source

    src = table_source(table)
    return with_wings_mass(vehicle, table_wings_mass_kg(vehicle.wings, table, coords),
                           basis or _table_basis(Path(src).name if src else "the flown wing table",
                                                 vehicle.wings.material))


def _table_basis(name: str, material: PrintMaterial) -> str:
    return f"the mass model of {name}, {material_text(material)}"


def with_swirl(vehicle: Vehicle, swirl: bool | None) -> Vehicle:
    """``vehicle`` with its ``[wings] swirl`` set to ``swirl`` (``None`` keeps the vehicle's own).

    Swirl is the tangential induction of the ``bemt`` model (angular momentum per annulus,
    ``dQ = 4 pi rho r^2 F U w_t dr``; :func:`airfoil_tool.bem.swirl_ratio`); it is on unless the
    vehicle file says ``swirl = false`` or a command is given ``--no-swirl``.
    """
    import dataclasses

    if swirl is None or bool(swirl) == vehicle.wings.swirl:
        return vehicle
    return dataclasses.replace(vehicle, wings=dataclasses.replace(vehicle.wings, swirl=bool(swirl)))


def load_vehicle(name_or_path: str) -> Vehicle:
    """A preset by name (``paper-sim``, ``config-1``, ``config-2``) or a TOML file path."""
    text = str(name_or_path)
    p = Path(text).expanduser()
    if not p.suffix and not p.exists():
        cand = vehicles_dir() / f"{text}.toml"
        if not cand.is_file():
            known = sorted(x.stem for x in vehicles_dir().glob("*.toml")) or list(PRESETS)
            raise InputError(f"unknown vehicle '{text}' (presets: {', '.join(known)}; or give a "
                             f".toml file)", field="vehicle")
        p = cand
    if not p.exists():
        raise InputError("vehicle file not found", path=p)
    from airfoil_tool.fileio import read_regular

    try:
        doc = tomllib.loads(read_regular(p, 1 << 20, "vehicle file").decode("utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"not valid TOML: {e}", path=p) from None
    except UnicodeDecodeError:
        raise InputError("not a UTF-8 text file", path=p) from None
    return vehicle_from_dict(doc, path=p, base=p.parent)
