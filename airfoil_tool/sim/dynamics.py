"""6-DOF rigid-body dynamics of the spinning quadrotor (paper Sec. "Dynamics of motion").

State (13 plain floats, SI)::

    x, y, z        position of the centre of mass in the world frame (m), z up
    u, v, w        velocity in the BODY frame (m/s)
    qw, qx, qy, qz unit quaternion, body-to-world rotation R(q)
    p, q, r        angular velocity in the body frame (rad/s); r is the yaw (spin) rate

Equations (the paper's Newton-Euler form in the body frame)::

    m (v' + omega x v) = m R^T g + F            (F: sum of rotor and wing forces, body frame)
    I omega' + omega x (I omega) = M            (M: net moment, body frame)
    p_world' = R v,    q' = 1/2 q (x) (0, omega)

The integrator is a fixed-step classical RK4 written with plain Python floats (no numpy per
stage: a 13-vector is far too small for numpy to pay off). The applied force/moment come from a
callback ``loads(state) -> (Fx, Fy, Fz, Mx, My, Mz)`` evaluated at every RK stage, so forces that
depend on the state (the wing loads) keep the scheme 4th order; inputs that a digital controller
sets (motor thrusts) are simply held constant by the caller over the step (zero-order hold, which is
what a 1 kHz flight controller does). The quaternion is renormalised after each step.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

G = 9.80665  # m/s^2, standard gravity

State = list  # 13 floats


def initial_state(altitude_m: float = 0.0, yaw_rate_rad_s: float = 0.0) -> State:
    """At rest (or spinning at ``yaw_rate_rad_s``), level, at height ``altitude_m``."""
    return [0.0, 0.0, float(altitude_m), 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            float(yaw_rate_rad_s)]


def rotation(s: Sequence[float]):
    """Body-to-world rotation matrix R(q) as a 3x3 tuple of rows."""
    qw, qx, qy, qz = s[6], s[7], s[8], s[9]
    return ((1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)),
            (2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)),
            (2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)))


class RigidBody:
    """Mass properties and the RK4 integrator.

    Parameters
    ----------
    mass_kg: vehicle mass.
    inertia_kg_m2: 3x3 inertia matrix about the centre of mass, body axes.
    g_m_s2: gravity magnitude (world -z).
    """

    def __init__(self, mass_kg: float, inertia_kg_m2, g_m_s2: float = G):
        self.m = float(mass_kg)
        I = [[float(inertia_kg_m2[i][j]) for j in range(3)] for i in range(3)]
        self.I = I
        a, b, c = I[0]
        d, e, f = I[1]
        gg, h, k = I[2]
        det = a * (e * k - f * h) - b * (d * k - f * gg) + c * (d * h - e * gg)
        if not det > 0:
            raise ValueError("inertia matrix is singular")
        self.Iinv = [[(e * k - f * h) / det, (c * h - b * k) / det, (b * f - c * e) / det],
                     [(f * gg - d * k) / det, (a * k - c * gg) / det, (c * d - a * f) / det],
                     [(d * h - e * gg) / det, (b * gg - a * h) / det, (a * e - b * d) / det]]
        self.g = float(g_m_s2)

    def deriv(self, s: Sequence[float], loads: Sequence[float]) -> list:
        """Time derivative of the state for body-frame loads (Fx, Fy, Fz, Mx, My, Mz)."""
        x, y, z, u, v, w, qw, qx, qy, qz, p, q, r = s
        Fx, Fy, Fz, Mx, My, Mz = loads
        m, g = self.m, self.g
        I, Ii = self.I, self.Iinv
        # rotation matrix entries
        r00 = 1 - 2 * (qy * qy + qz * qz); r01 = 2 * (qx * qy - qw * qz); r02 = 2 * (qx * qz + qw * qy)
        r10 = 2 * (qx * qy + qw * qz); r11 = 1 - 2 * (qx * qx + qz * qz); r12 = 2 * (qy * qz - qw * qx)
        r20 = 2 * (qx * qz - qw * qy); r21 = 2 * (qy * qz + qw * qx); r22 = 1 - 2 * (qx * qx + qy * qy)
        # translational, body frame: v' = F/m + R^T g - omega x v ; g = (0, 0, -g)
        du = Fx / m - g * r20 - (q * w - r * v)
        dv = Fy / m - g * r21 - (r * u - p * w)
        dw = Fz / m - g * r22 - (p * v - q * u)
        # position, world frame
        dx = r00 * u + r01 * v + r02 * w
        dy = r10 * u + r11 * v + r12 * w
        dz = r20 * u + r21 * v + r22 * w
        # quaternion kinematics q' = 1/2 q (x) (0, omega)
        dqw = 0.5 * (-qx * p - qy * q - qz * r)
        dqx = 0.5 * (qw * p + qy * r - qz * q)
        dqy = 0.5 * (qw * q + qz * p - qx * r)
        dqz = 0.5 * (qw * r + qx * q - qy * p)
        # rotational: I omega' = M - omega x (I omega)
        Lx = I[0][0] * p + I[0][1] * q + I[0][2] * r
        Ly = I[1][0] * p + I[1][1] * q + I[1][2] * r
        Lz = I[2][0] * p + I[2][1] * q + I[2][2] * r
        tx = Mx - (q * Lz - r * Ly)
        ty = My - (r * Lx - p * Lz)
        tz = Mz - (p * Ly - q * Lx)
        dp = Ii[0][0] * tx + Ii[0][1] * ty + Ii[0][2] * tz
        dq = Ii[1][0] * tx + Ii[1][1] * ty + Ii[1][2] * tz
        dr = Ii[2][0] * tx + Ii[2][1] * ty + Ii[2][2] * tz
        return [dx, dy, dz, du, dv, dw, dqw, dqx, dqy, dqz, dp, dq, dr]

    def step(self, s: Sequence[float], dt: float,
             loads: Callable[..., Sequence[float]], staged: bool = False) -> list:
        """One classical RK4 step of length ``dt``; ``loads(state)`` is called at each stage.

        ``staged``: ``loads(state, i)`` is called with the stage number ``i`` (0..3, at the times
        0, dt/2, dt/2, dt into the step), for loads that change in time within the step (a lagging
        motor's thrust)."""
        f = self.deriv
        if staged:
            l1, l2, l3, l4 = (lambda st: loads(st, 0)), (lambda st: loads(st, 1)), \
                (lambda st: loads(st, 2)), (lambda st: loads(st, 3))
        else:
            l1 = l2 = l3 = l4 = loads
        k1 = f(s, l1(s))
        h2 = 0.5 * dt
        s2 = [a + h2 * b for a, b in zip(s, k1)]
        k2 = f(s2, l2(s2))
        s3 = [a + h2 * b for a, b in zip(s, k2)]
        k3 = f(s3, l3(s3))
        s4 = [a + dt * b for a, b in zip(s, k3)]
        k4 = f(s4, l4(s4))
        h6 = dt / 6.0
        out = [a + h6 * (b + 2.0 * (c + d) + e) for a, b, c, d, e in zip(s, k1, k2, k3, k4)]
        n = math.sqrt(out[6] ** 2 + out[7] ** 2 + out[8] ** 2 + out[9] ** 2)
        out[6] /= n; out[7] /= n; out[8] /= n; out[9] /= n
        return out

    # --- invariants (used by tests) -------------------------------------------------------
    def angular_momentum_world(self, s: Sequence[float]) -> tuple:
        """H = R I omega (kg m^2/s), world frame."""
        I = self.I
        p, q, r = s[10], s[11], s[12]
        L = [I[i][0] * p + I[i][1] * q + I[i][2] * r for i in range(3)]
        R = rotation(s)
        return tuple(R[i][0] * L[0] + R[i][1] * L[1] + R[i][2] * L[2] for i in range(3))

    def rotational_energy(self, s: Sequence[float]) -> float:
        """1/2 omega . I omega (J)."""
        I = self.I
        w = s[10:13]
        return 0.5 * sum(w[i] * I[i][j] * w[j] for i in range(3) for j in range(3))


def world_velocity(s: Sequence[float]) -> tuple:
    """World-frame velocity R v (m/s)."""
    R = rotation(s)
    u, v, w = s[3], s[4], s[5]
    return tuple(R[i][0] * u + R[i][1] * v + R[i][2] * w for i in range(3))


def euler_deg(s: Sequence[float]) -> tuple:
    """(roll, pitch, yaw) in degrees, ZYX convention, from the quaternion."""
    qw, qx, qy, qz = s[6], s[7], s[8], s[9]
    roll = math.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    sp = max(-1.0, min(1.0, 2 * (qw * qy - qz * qx)))
    pitch = math.asin(sp)
    yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    return math.degrees(roll), math.degrees(pitch), math.degrees(yaw)
