"""Where the propellers' slipstreams meet the wings of a spinning vehicle, and how fast they blow there.

Each propeller ``i`` (body position: radius ``r_i``, azimuth ``psi_i``, height ``h_i`` above the wing
plane ``z = 0``; thrust ``T_i``; disc radius ``R = D/2``, area ``A = pi R^2``) drives a wake. By
momentum theory of the actuator disc the air crosses the disc at ``v_i = sqrt(T / (2 rho A))`` and,
along the wake's axis, moves at

    w(z) = v_i (1 + z / sqrt(z^2 + R^2))          (z: distance travelled below the disc)

(the axial induction of a uniformly loaded disc), from ``v_i`` at the disc to ``2 v_i`` far
downstream; continuity contracts the tube to ``R(z) = R sqrt(v_i / w(z))``.

On a vehicle spinning at ``omega`` about ``z`` the air outside the wakes stands still, so in the body
frame it streams backwards at ``omega r``. A wake element leaving disc ``i`` at time 0 therefore lags
the propeller by the azimuth ``dpsi = omega t`` when it has descended ``z(t)``, with
``t(z) = integral_0^z dz' / w(z')``, and the tube is a descending helix at the radius ``r_i`` whose
slope against the horizontal is ``gamma = atan(w / (omega r_i))``. The wing at azimuth ``psi_w``
(every wing element is at ``z = 0``) lies ``dpsi_k = s (psi_i - psi_w) mod 2 pi + 2 pi k`` behind
propeller ``i`` (``s`` the spin's sign, ``k = 0, 1, ...`` the turns the wake has made). Its element
at radius ``r`` is inside that wake when the tube's cut by the wing's vertical plane, an ellipse of
half-axes ``R(z)`` (radial) and ``R(z) / cos gamma`` (vertical), holds the point, ``rho^2 < 1`` with

    rho^2 = ((r - r_i) / R(z))^2 + ((z(dpsi_k / omega) - h_i) cos(gamma) / R(z))^2.

Inside, the element meets air that comes down along the propeller's axis at ``2 w(z) (1 - rho^2)``,
a parabolic profile across the tube whose mean over its section is the momentum theory's ``w`` (it
makes the inflow continuous in the wake's place, so that the trim's fixed point exists).
:func:`wing_inflow` returns the part of it normal to the wing plane, ``2 w (1 - rho^2) cos(cant)``;
the tangential part (``sin(cant)``, 17 % at a 10 deg cant) and the propeller's own swirl are left
out. The wings' own induced flow is not added to the wake's convection (it is small against
``omega r``).

For the BEM the inflow of an element is the mean over the wings (the annulus carries all of them);
it enters as a local climb speed of the element (the air comes from above at ``v_axial + v_i``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from airfoil_tool.errors import InputError

#: turns of the wake followed below the disc (each drops it by about ``2 pi v_i / omega``)
MAX_TURNS = 8


@dataclass(frozen=True)
class Propeller:
    """One propeller as the slipstream sees it (SI; azimuth in rad, height above the wing plane)."""

    r_m: float
    azimuth_rad: float
    height_m: float
    diameter_m: float
    cant_rad: float = 0.0


def induced_velocity_m_s(thrust_N: float, diameter_m: float, rho_kg_m3: float) -> float:
    """Momentum theory's velocity through a hovering disc [m/s]: ``v_i = sqrt(T / (2 rho A))``."""
    if not (diameter_m > 0 and rho_kg_m3 > 0):
        raise InputError("must be > 0", field="prop_diameter_m" if not diameter_m > 0 else "density_kg_m3")
    return math.sqrt(max(float(thrust_N), 0.0) / (2.0 * rho_kg_m3 * math.pi * (0.5 * diameter_m) ** 2))


def wake_descent_time_s(z_m, v_i_m_s: float, radius_m: float):
    """Time [s] the wake's air takes to descend ``z_m`` [m] below the disc, ``t = int_0^z dz / w(z)``.

    With ``z = R x`` and ``s = sqrt(1 + x^2)``, ``1 / (1 + x / s) = 1 + x^2 - x s``, so
    ``t = (R / v_i) (x + x^3 / 3 - s^3 / 3 + 1 / 3)``: ``z / v_i`` near the disc, ``z / (2 v_i)`` far below.
    """
    x = np.asarray(z_m, float) / radius_m
    s = np.sqrt(1.0 + x * x)
    return (radius_m / v_i_m_s) * (x + x ** 3 / 3.0 - s ** 3 / 3.0 + 1.0 / 3.0)


def wake_depth_m(t_s, v_i_m_s: float, radius_m: float):
    """Depth [m] below the disc reached in ``t_s`` [s]: :func:`wake_descent_time_s` inverted (Newton,
    from the far-wake guess ``2 v_i t``; ``dt/dz = 1 / w(z) > 0``, so the root is unique)."""
    t = np.asarray(t_s, float)
    z = 2.0 * v_i_m_s * t
    for _ in range(60):
        x = z / radius_m
        w = v_i_m_s * (1.0 + x / np.sqrt(1.0 + x * x))
        step = (wake_descent_time_s(z, v_i_m_s, radius_m) - t) * w
        z = np.maximum(z - step, 0.0)
        if np.all(np.abs(step) <= 1e-12 * (1.0 + np.abs(z))):
            break
    return z


def wake_speed_m_s(z_m, v_i_m_s: float, radius_m: float):
    """Axial speed of the wake [m/s] at depth ``z_m`` below the disc: ``v_i (1 + z / sqrt(z^2 + R^2))``."""
    z = np.asarray(z_m, float)
    return v_i_m_s * (1.0 + z / np.sqrt(z * z + radius_m ** 2))


@dataclass(frozen=True)
class WakeCrossing:
    """Where one propeller's wake passes one wing (the first turn that reaches the wing's plane)."""

    propeller: int
    wing: int
    lag_rad: float          # azimuth the wake lags the propeller when it passes the wing
    depth_m: float          # how far below the disc it is there
    offset_m: float         # its centre against the wing plane (+ below the wing)
    radius_m: float         # the tube's radius there
    speed_m_s: float        # its axial speed there


def wing_inflow(propellers: Sequence[Propeller], thrusts_N: Sequence[float], wing_azimuth_rad: Sequence[float],
                r_m, omega_rad_s: float, rho_kg_m3: float, *, spin_sign: int = 1
                ) -> tuple[np.ndarray, list[WakeCrossing]]:
    """The slipstream's inflow [m/s] normal to the wing plane (down, + as in a climb) on every wing
    element, shape ``(n_wings, n_elements)``, and where each wake passes each wing (module docstring).

    r_m: element radii [m]; omega_rad_s: spin rate (its magnitude; ``spin_sign`` its sign about +z).
    """
    r = np.asarray(r_m, float)
    out = np.zeros((len(wing_azimuth_rad), r.size))
    crossings: list[WakeCrossing] = []
    om = abs(float(omega_rad_s))
    if om <= 0:
        return out, crossings
    for i, (p, T) in enumerate(zip(propellers, thrusts_N)):
        if T <= 0:
            continue
        R = 0.5 * p.diameter_m
        v = induced_velocity_m_s(T, p.diameter_m, rho_kg_m3)
        for j, psi_w in enumerate(wing_azimuth_rad):
            base = (spin_sign * (p.azimuth_rad - psi_w)) % (2.0 * math.pi)
            lags = base + 2.0 * math.pi * np.arange(MAX_TURNS)
            z = wake_depth_m(lags / om, v, R)
            dz = z - p.height_m                       # the tube's centre below the wing plane
            w = wake_speed_m_s(z, v, R)
            Rz = R * np.sqrt(v / w)
            cos_g = np.cos(np.arctan2(w, om * max(p.r_m, 1e-9)))
            k = int(np.argmin(np.abs(dz)))
            crossings.append(WakeCrossing(i, j, float(lags[k]), float(z[k]), float(dz[k]), float(Rz[k]),
                                          float(w[k])))
            for zk, dzk, wk, Rk, ck in zip(z, dz, w, Rz, cos_g):
                rho2 = ((r - p.r_m) / Rk) ** 2 + (dzk * ck / Rk) ** 2
                out[j] += np.where(rho2 < 1.0, 2.0 * wk * (1.0 - rho2), 0.0) * math.cos(p.cant_rad)
    return out, crossings


def vehicle_propellers(vehicle) -> list[Propeller]:
    """The propellers of a :class:`~airfoil_tool.sim.vehicle.Vehicle` (the wing plane at the body's z = 0)."""
    return [Propeller(r_m=m.radius_m, azimuth_rad=math.atan2(m.position_m[1], m.position_m[0]),
                      height_m=float(m.position_m[2]), diameter_m=m.prop_diameter_m,
                      cant_rad=math.radians(m.cant_deg)) for m in vehicle.motors]


def spin_sign(vehicle) -> int:
    """The sense of the spin about +z that the vehicle's motors drive (+1 or -1)."""
    from airfoil_tool.trim import allocation

    return -1 if allocation(vehicle).g_arm_m < 0 else 1


def element_inflow(vehicle, r_m, thrusts_N, omega_rad_s: float) -> np.ndarray:
    """The slipstream's inflow [m/s] on each blade element at radius ``r_m``, the mean over the
    vehicle's wings (the BEM annulus carries all of them), at these motor thrusts and spin rate."""
    az = [math.radians(a) for a in vehicle.wings.azimuth_deg]
    if not az:
        return np.zeros(np.size(r_m))
    inflow, _ = wing_inflow(vehicle_propellers(vehicle), thrusts_N, az, r_m, omega_rad_s,
                            vehicle.air.rho_kg_m3, spin_sign=spin_sign(vehicle))
    return inflow.mean(axis=0)


#: the fixed point of :func:`trim_with_slipstream` holds when the trim's inflow is within this of the flown one [m/s]
SLIPSTREAM_TOL_M_S = 1e-6
#: the share of the change of the inflow taken at each round of :func:`trim_with_slipstream`
SLIPSTREAM_RELAX = 0.5


def trim_with_slipstream(vehicle, wing_model, *, max_rounds: int = 60, **trim_kw):
    """The trim of ``vehicle`` with its propellers' slipstream on the wings (bemt), and the wing
    model carrying the inflow at that trim.

    The inflow depends on the thrusts and the spin rate the trim finds, so the trim is repeated with
    the inflow of the previous one, under-relaxed by :data:`SLIPSTREAM_RELAX`, until the inflow of the
    trim's own thrusts and spin is within :data:`SLIPSTREAM_TOL_M_S` of the one it flew (a fixed
    point; with no element inside a wake the first trim is the answer).
    """
    from airfoil_tool.trim import trim

    model = wing_model
    tr = trim(vehicle, model, **trim_kw)
    flown = np.zeros(model.rotor.n_stations)
    for _ in range(max_rounds):
        if not tr.ok:
            return tr, model
        target = element_inflow(vehicle, model.rotor.r_m, tr.thrust_per_motor_N, tr.omega_rad_s)
        if np.max(np.abs(target - flown)) < SLIPSTREAM_TOL_M_S:
            return tr, model
        flown = flown + SLIPSTREAM_RELAX * (target - flown)
        model = wing_model.with_inflow(flown)
        tr = trim(vehicle, model, **trim_kw)
    return dataclasses.replace(tr, ok=False, reason=f"the slipstream's inflow and the trim did not settle in "
                                                    f"{max_rounds} rounds"), model
