"""The paper's idealized power budget of steady spinning hover (Sec. "Power analysis").

Momentum theory with ideal actuator disks and a constant motor efficiency ``eta_m``::

    P_wing     = tau_wing * omega                      (aerodynamic power into the wake; inside P_yaw)
    v_i,motor  = sqrt(T / (2 rho A_props))             (A_props: total propeller disk area)
    P_thrust   = T * v_i,motor / eta_m
    P_yaw      = tau_motor * omega / eta_m
    P_total    = P_thrust + P_yaw
    P_baseline = W * sqrt(W / (2 rho A_props)) / eta_m (motor-only quadrotor in hover)
    reduction  = 1 - P_total / P_baseline

``T`` is the total motor thrust MAGNITUDE (sum of the rotor thrusts). The paper's formula names the
vertical thrust, but its numbers (v_i = 6.82 m/s, P_thrust = 37.6 W) follow from the magnitude
(2.58 N / cos 44 deg = 3.59 N); the vertical thrust would give 5.79 m/s. We use the magnitude.
"""

from __future__ import annotations

import math

import numpy as np


def power_terms(thrust_total_N, motor_yaw_torque_Nm, wing_drag_torque_Nm, yaw_rate_rad_s,
                prop_area_m2: float, rho: float = 1.225, eta_m: float = 0.65) -> dict:
    """The state-dependent terms of the budget, elementwise over arrays of states (a flight's
    history) or for one state: wing_W, motor_induced_velocity_m_s, thrust_W, yaw_W, total_W [W,
    m/s], as arrays."""
    T = np.maximum(np.asarray(thrust_total_N, dtype=float), 0.0)
    w = np.abs(np.asarray(yaw_rate_rad_s, dtype=float))
    vi = np.sqrt(T / (2.0 * rho * prop_area_m2))
    p_thrust = T * vi / eta_m
    p_yaw = np.abs(np.asarray(motor_yaw_torque_Nm, dtype=float)) * w / eta_m
    return {"wing_W": np.abs(np.asarray(wing_drag_torque_Nm, dtype=float)) * w, "motor_induced_velocity_m_s": vi,
            "thrust_W": p_thrust, "yaw_W": p_yaw, "total_W": p_thrust + p_yaw}


def power_budget(thrust_total_N: float, motor_yaw_torque_Nm: float, wing_drag_torque_Nm: float,
                 yaw_rate_rad_s: float, weight_N: float, prop_area_m2: float, rho: float = 1.225,
                 eta_m: float = 0.65) -> dict:
    """The budget of one state as a dict with keys wing_W, motor_induced_velocity_m_s, thrust_W,
    yaw_W, total_W (:func:`power_terms`), baseline_W, reduction (fraction, 0.571 = 57.1 %)."""
    out = {k: float(v) for k, v in power_terms(float(thrust_total_N), float(motor_yaw_torque_Nm),
                                               float(wing_drag_torque_Nm), float(yaw_rate_rad_s),
                                               prop_area_m2, rho, eta_m).items()}
    W = float(weight_N)
    baseline = W * math.sqrt(W / (2.0 * rho * prop_area_m2)) / eta_m
    out["baseline_W"] = baseline
    out["reduction"] = 1.0 - out["total_W"] / baseline if baseline > 0 else float("nan")
    return out
