"""Drag torque of everything that spins besides the wings: arms, hub, winglets, propellers.

A vehicle's ``[drag]`` table (:class:`ParasiticDrag`) declares these; each term is off when its
coefficient is 0 (the presets' default), and each value is an estimate with a stated range
(:data:`RANGES`). All terms are in still air at hover (the vehicle's climb speed is small against
``omega r``), as torques opposing the spin [N m]:

* **arms** (``arm_count`` cylinders of width ``arm_width_m`` from ``arm_r_inner_m`` to
  ``arm_r_outer_m``, section drag coefficient ``arm_cd``; a cylinder across the flow at Re ~ 1e4 has
  Cd 1.0-1.2): ``Q = n Cd d rho omega^2 (R2^4 - R1^4) / 8`` (``dQ = 1/2 rho (omega r)^2 Cd d r dr``);
* **hub** (drag area ``hub_cd_area_m2`` at radius ``hub_radius_m``): ``Q = 1/2 rho CdA (omega r_h)^2 r_h``;
* **winglets** (drag area ``winglet_cd_area_m2`` each, one per wing, at the wing tip ``r_tip_m``):
  ``Q = B 1/2 rho CdA (omega r_tip)^2 r_tip``;
* **propeller in-plane drag** (the H-force and blade-flapping drag of a rotor moving edgewise, the
  usual linear "rotor drag" of multirotor models): each propeller moves at ``omega r_i`` and feels
  ``H_i = k_H T_i omega r_i`` against its motion, so ``Q = k_H omega sum T_i r_i^2`` with
  ``k_H = prop_drag_s_m`` [s/m] (0.01-0.06 s/m for small propellers).

The propeller term needs the thrusts; the trim solves it with them (:mod:`airfoil_tool.trim`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from airfoil_tool.errors import InputError

#: stated ranges of the estimates (value low, high), with their units in the key names
RANGES = {"arm_cd": (0.8, 1.3), "prop_drag_s_m": (0.01, 0.06)}


@dataclass(frozen=True)
class ParasiticDrag:
    """The ``[drag]`` table of a vehicle file (SI; 0 switches a term off)."""

    arm_count: int = 0
    arm_width_m: float = 0.0
    arm_r_inner_m: float = 0.0
    arm_r_outer_m: float = 0.0
    arm_cd: float = 0.0
    hub_cd_area_m2: float = 0.0
    hub_radius_m: float = 0.0
    winglet_cd_area_m2: float = 0.0
    prop_drag_s_m: float = 0.0

    def __post_init__(self):
        for f in ("arm_width_m", "arm_r_inner_m", "arm_r_outer_m", "arm_cd", "hub_cd_area_m2",
                  "hub_radius_m", "winglet_cd_area_m2", "prop_drag_s_m"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"{v!r} must be a finite number >= 0", field=f)
        if not (isinstance(self.arm_count, int) and 0 <= self.arm_count <= 64):
            raise InputError(f"{self.arm_count!r} must be a whole number 0..64", field="arm_count")
        if self.arm_count and not self.arm_r_outer_m > self.arm_r_inner_m:
            raise InputError("the arms' outer radius must exceed the inner one", field="arm_r_outer_m")

    @property
    def active(self) -> bool:
        return any((self.arm_count and self.arm_cd and self.arm_width_m, self.hub_cd_area_m2,
                    self.winglet_cd_area_m2, self.prop_drag_s_m))

    def body_torque_Nm(self, omega_rad_s: float, rho_kg_m3: float, n_wings: int = 0,
                       r_tip_m: float | None = None) -> float:
        """Arm, hub and winglet drag torque [N m] at spin rate ``omega_rad_s`` (magnitude)."""
        w2 = float(omega_rad_s) ** 2
        q = 0.0
        if self.arm_count and self.arm_cd and self.arm_width_m:
            q += (self.arm_count * self.arm_cd * self.arm_width_m * rho_kg_m3 * w2
                  * (self.arm_r_outer_m ** 4 - self.arm_r_inner_m ** 4) / 8.0)
        if self.hub_cd_area_m2:
            q += 0.5 * rho_kg_m3 * self.hub_cd_area_m2 * w2 * self.hub_radius_m ** 3
        if self.winglet_cd_area_m2 and n_wings and r_tip_m:
            q += n_wings * 0.5 * rho_kg_m3 * self.winglet_cd_area_m2 * w2 * r_tip_m ** 3
        return q

    def prop_torque_Nm(self, omega_rad_s: float, thrusts_N, radii_m) -> float:
        """Propeller in-plane drag torque [N m]: ``k_H omega sum T_i r_i^2``."""
        if not self.prop_drag_s_m:
            return 0.0
        return self.prop_drag_s_m * abs(float(omega_rad_s)) * sum(
            float(t) * float(r) ** 2 for t, r in zip(thrusts_N, radii_m))
