"""The numbers the paper reports, each with the section that reports it.

Paper: "Spinning Quadrotor: Hover Thrust Augmentation with Passive Lifting Surfaces". These are
the published results the toolkit compares itself against (the design report's last section,
``docs/validation.md``); the paper's *inputs* (blend ratios, chord law, score weights, vehicle
constants) live where they are used as defaults (``designcfg``, ``rotor``, ``data/vehicles``).

Every number is a :class:`Reported`: the value in SI units (fractions as fractions, 0.571 for
57.1 %), the unit, the section, ``key``, the name of the same quantity in the simulator's
steady state (:attr:`airfoil_tool.sim.run.SimResult.steady`, or its ``power`` table), and
``within``, the relative difference up to which a run is said to reproduce it. The paper's
claims that are not single numbers are :class:`BestFoil` (which foil scores best where),
:class:`TableRow` (its planform table) and :data:`RE_ENVELOPE`.
"""

from __future__ import annotations

from dataclasses import dataclass

_SIM = "Sec. V-A, MuJoCo Simulation"
_SCORE = "Sec. IV-C, Reynolds number-Specific Operating-Point Optimization"
_PLANFORM = "Sec. IV-D, Wing Planform Design for Spinning Hover"

#: a run whose value is within this relative difference of the paper's reproduces it
REPRODUCED_WITHIN = 0.02


@dataclass(frozen=True)
class Reported:
    """One number of the paper: ``value`` [``unit``] of quantity ``key`` (``what``), reported in
    ``section`` under the heading ``part``."""

    key: str
    value: float
    unit: str
    what: str
    section: str
    part: str
    within: float = REPRODUCED_WITHIN

    def verdict(self, ours: float | None) -> str:
        """``reproduced`` when ``ours`` is within :attr:`within` of the paper's value (relative),
        ``differs`` otherwise, ``not run`` when there is no number."""
        if ours is None or ours != ours:
            return "not run"
        return "reproduced" if abs(ours - self.value) <= self.within * abs(self.value) else "differs"


#: the steady spinning hover of the simulated vehicle (``paper-sim``), Sec. V-A
SIMULATION: tuple[Reported, ...] = (
    Reported("yaw_rate_rad_s", 9.27, "rad/s", "steady spin rate (88.5 rpm)", _SIM,
             "Altitude and yaw rate convergence"),
    Reported("altitude_m", 1.473, "m", "steady altitude (target 1.5 m)", _SIM,
             "Altitude and yaw rate convergence"),
    Reported("wing_lift_N", 5.27, "N", "wing lift", _SIM,
             "Lift distribution (also Table lift_comparison)"),
    Reported("wing_lift_fraction", 0.672, "-", "wing lift / weight (weight 7.85 N)", _SIM,
             "Lift distribution"),
    Reported("motor_thrust_vertical_N", 2.58, "N", "vertical motor thrust", _SIM,
             "Lift distribution"),
    Reported("motor_yaw_torque_Nm", 1.033, "N m", "motor yaw torque", _SIM,
             "Torque balance and spin equilibrium"),
    Reported("wing_drag_torque_Nm", 1.043, "N m", "wing drag torque", _SIM,
             "Torque balance and spin equilibrium"),
    Reported("wing_lift_to_drag", 2.5, "-", "wing lift-to-drag ratio, L / (tau / 0.5 m) "
             "(\"approximately 2.5\")", _SIM, "Wing aerodynamic performance", within=0.05),
    Reported("wing_W", 9.7, "W", "wing power tau_wing omega", _SIM,
             "Power analysis"),
    Reported("motor_induced_velocity_m_s", 6.82, "m/s", "motor induced velocity", _SIM,
             "Power analysis"),
    Reported("thrust_W", 37.6, "W", "electrical thrust power", _SIM,
             "Power analysis"),
    Reported("yaw_W", 14.7, "W", "electrical yaw power", _SIM,
             "Power analysis"),
    Reported("total_W", 52.3, "W", "total electrical power", _SIM,
             "Power analysis"),
    Reported("baseline_W", 122.0, "W", "motor-only hover power", _SIM,
             "Power analysis"),
    Reported("reduction", 0.571, "-", "power reduction against the motor-only baseline", _SIM,
             "Power analysis"),
)


def simulation(key: str) -> Reported:
    """The entry of :data:`SIMULATION` for steady-state quantity ``key`` (KeyError if absent)."""
    for r in SIMULATION:
        if r.key == key:
            return r
    raise KeyError(key)


#: the spin rate the paper's wing is designed and flown at [rad/s] (the default design spin rate)
SPIN_RATE_RAD_S: float = simulation("yaw_rate_rad_s").value
#: the simulated wing lift [N] (also the "BEMT simulation" row of Table "lift_comparison")
WING_LIFT_N: float = simulation("wing_lift_N").value


@dataclass(frozen=True)
class BestFoil:
    """The paper's claim that ``foil`` has the best optimal score J* for Re in
    (``re_above``, ``re_upto``] [-]."""

    foil: str
    re_above: float
    re_upto: float
    section: str
    part: str

    def covers(self, re: float) -> bool:
        return self.re_above < re <= self.re_upto


#: "SD7037 outperforming up to 6.0e4, after which Franky performs the best overall" (Sec. IV-C)
BEST_FOIL: tuple[BestFoil, ...] = (
    BestFoil("sd7037", 0.0, 6.0e4, _SCORE, "Fig. optimal_cost_comp"),
    BestFoil("franky", 6.0e4, float("inf"), _SCORE, "Fig. optimal_cost_comp"),
)
#: the foil the paper selects for the wing; Franky-2 "was therefore not selected" (Sec. IV-B)
SELECTED_FOIL = "franky"


def best_foil(re: float) -> BestFoil | None:
    """The paper's claimed best foil at Reynolds number ``re`` (None outside every claim)."""
    return next((b for b in BEST_FOIL if b.covers(re)), None)


@dataclass(frozen=True)
class TableRow:
    """One row of the paper's Table "wing_radial_sections" (Sec. IV-D), as printed."""

    r_m: float
    V_m_s: float
    re: float
    foil: str
    alpha_deg: float
    chord_m: float
    cl: float
    cl_cd: float


#: Table "wing_radial_sections": radial operating points and section performance (Sec. IV-D)
PLANFORM_TABLE: tuple[TableRow, ...] = (
    TableRow(0.40, 3.2, 2.2e4, "sd7037", 8.6, 0.10, 0.83, 9.3),
    TableRow(0.45, 3.6, 4.6e4, "franky", 10.5, 0.19, 1.00, 6.3),
    TableRow(0.50, 4.4, 8.5e4, "franky", 10.0, 0.29, 1.79, 39.6),
    TableRow(0.55, 4.8, 8.8e4, "franky", 10.0, 0.27, 1.79, 39.6),
    TableRow(0.60, 5.2, 9.0e4, "franky", 10.0, 0.26, 1.79, 39.6),
    TableRow(0.65, 5.6, 9.1e4, "franky", 10.0, 0.24, 1.79, 39.6),
)
PLANFORM_SECTION = _PLANFORM

#: "all blade sections operate entirely within" Re 0.040-0.090e6 (Sec. IV-C)
RE_ENVELOPE: tuple[float, float] = (4.0e4, 9.0e4)
