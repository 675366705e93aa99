"""The numbers the paper reports, each with the section that reports it.

Paper: "Spinning Quadrotor: Hover Thrust Augmentation with Passive Lifting Surfaces". These are
the published results the toolkit compares itself against (the design report's last section,
``docs/validation.md``); the paper's *inputs* (blend ratios, chord law, score weights, vehicle
constants) live where they are used as defaults (``designcfg``, ``rotor``, ``data/vehicles``).

Every entry is a :class:`Reported`: the value in SI units (fractions as fractions, 0.571 for
57.1 %), the unit, the section, and ``key``, the name of the same quantity in the simulator's
steady state (:attr:`airfoil_tool.sim.run.SimResult.steady`, or its ``power`` table).
"""

from __future__ import annotations

from dataclasses import dataclass

_SIM = "Sec. V-A, MuJoCo Simulation"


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
