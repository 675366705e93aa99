"""Flight controller of the spinning vehicle (paper Sec. "Problem Premise", "MuJoCo Simulation").

* Altitude: the world-vertical force demand is the weight plus a PID on the altitude error,
  ``F_v = m g + s(t) (KP e - KD v_z + KI int e)``, ``e = z_ref - z``, with the gains ramped in by a
  smoothstep ``s(t) = 3 x^2 - 2 x^3``, ``x = t / T_ramp``. The wing lift is fed forward: the motors
  supply ``F_v - L_wing`` vertically, i.e. a body-z motor force ``(F_v / cos(tilt)) - L_wing``
  (= the paper's "total thrust = vertical demand / cos(cant)" once the allocation divides by the
  motors' cant).
* Reduced attitude (roll, pitch): the error between the body z axis b3 and the world vertical
  e3 is ``e = R^T (b3 x e3)``; ``M_xy = KP_att e_xy - KD_att (p, q)``. The reference lives in the
  world frame, so the spin (yaw) never enters (the paper's yaw-reference offset).
* Yaw: not regulated by default. ``spin_rate`` adds a P loop on the spin rate with the wing drag
  torque fed forward; it needs a vehicle whose motors can make yaw torque independently of
  thrust (different cants or arms), else an InputError.
* Position (only when a run flies waypoints, :mod:`airfoil_tool.sim.waypoints`): the world vertical
  in the attitude error is replaced by the desired thrust axis ``d ~ (a_x, a_y, g)``,
  ``a = s(t) (KP_pos (p_ref - p) - KD_pos v)`` capped at ``g tan(max_tilt)``; ``e = R^T (b3 x d)``.
* Allocation: per-motor thrusts ``f = B+ d`` where the rows of B map unit thrusts to
  (F_z, M_x, M_y[, M_z]) in the body frame and B+ is the minimum-norm pseudo-inverse; then each
  f_i is clipped to [thrust_min_N, thrust_max_N]. These are thrust commands; the motor lag and
  command delay between them and the thrust acting on the body are :mod:`airfoil_tool.sim.motors`.
"""

from __future__ import annotations

import math

import numpy as np

from airfoil_tool.errors import InputError


def smoothstep(x: float) -> float:
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


def motor_unit_loads(vehicle):
    """Per motor: body force and moment of 1 N of thrust, split into parts.

    Returns lists ``F[i] = (fx, fy, fz)``, ``M[i] = (mx, my, mz)`` (position x axis plus reaction),
    ``Mz_cant[i]``, ``Mz_react[i]`` (z parts of the two moment terms).
    """
    F, M, mzc, mzr = [], [], [], []
    for m in vehicle.motors:
        ax = m.axis
        x, y, z = m.position_m
        arm = (y * ax[2] - z * ax[1], z * ax[0] - x * ax[2], x * ax[1] - y * ax[0])
        k = m.spin_dir * m.reaction_torque_m
        F.append(ax)
        M.append(tuple(arm[i] + k * ax[i] for i in range(3)))
        mzc.append(arm[2])
        mzr.append(k * ax[2])
    return F, M, mzc, mzr


class Controller:
    """Altitude + reduced-attitude controller with thrust allocation (see module docstring)."""

    def __init__(self, vehicle, spin_rate_rad_s: float | None = None):
        v = vehicle
        c = v.control
        self.m, self.g = v.mass_kg, v.gravity_m_s2
        self.z_ref = c.target_altitude_m
        self.kp, self.kd, self.ki = c.altitude_kp_N_m, c.altitude_kd_N_s_m, c.altitude_ki_N_m_s
        self.t_ramp = c.gain_ramp_s
        Ixy = 0.5 * (v.inertia_kg_m2[0][0] + v.inertia_kg_m2[1][1])
        wn = 10.0
        self.kp_att = c.attitude_kp_Nm_rad if c.attitude_kp_Nm_rad is not None else Ixy * wn * wn
        self.kd_att = (c.attitude_kd_Nm_s_rad if c.attitude_kd_Nm_s_rad is not None
                       else 2 * 0.9 * Ixy * wn)
        self.kp_spin = (c.spin_kp_Nm_s_rad if c.spin_kp_Nm_s_rad is not None
                        else 5.0 * v.inertia_kg_m2[2][2])
        self.spin_ref = spin_rate_rad_s
        F, M, self.mz_cant, self.mz_react = motor_unit_loads(v)
        self.F_unit, self.M_unit = F, M
        B = np.array([[f[2] for f in F], [mm[0] for mm in M], [mm[1] for mm in M]], float)
        if np.linalg.matrix_rank(B, tol=1e-9 * max(1.0, np.abs(B).max())) < 3:
            raise InputError(f"vehicle '{v.name}' has no independent vertical force, roll and pitch "
                             f"authority (need 3 or more motors at distinct places)")
        self.B = B
        self.P, self.yaw_dir, self.mz_unit = self.allocation([1.0] * len(M))
        if spin_rate_rad_s is not None and self.yaw_dir is None:
            raise InputError(f"vehicle '{v.name}' has no yaw torque independent of thrust "
                             f"(all motors share one cant and arm)", field="spin_rate_rad_s")
        self.fmin = [mo.thrust_min_N for mo in v.motors]
        self.fmax = [mo.thrust_max_N for mo in v.motors]
        self.n = len(v.motors)
        # position loop (off unless a run flies waypoints: pos_on, x_ref, y_ref)
        self.pos_on = False
        self.x_ref = self.y_ref = 0.0
        self.kp_pos, self.kd_pos = c.position_kp_1_s2, c.position_kd_1_s
        self.a_max = self.g * math.tan(math.radians(c.max_tilt_deg))
        self.integral = 0.0
        self.saturated = 0

    def allocation(self, effectiveness):
        """``(P, yaw_dir, mz_unit)`` for motors that deliver ``effectiveness[i]`` times their thrust
        command (1 = healthy, 0 = lost): the minimum-norm pseudo-inverse of ``B diag(effectiveness)``
        (a lost motor's column is zero, so it gets no command and the others solve F_z, M_x, M_y), and
        the yaw direction in that matrix's null space (``None`` without spin regulation or when no
        yaw torque is left independent of the other three: the yaw is then free)."""
        g = np.asarray(effectiveness, float)
        B = self.B * g
        on = g > 0
        P = np.zeros((len(g), 3))
        P[on] = np.linalg.pinv(B[:, on])
        P = P.tolist()
        if self.spin_ref is None:
            return P, None, None
        # yaw acts only in the null space of (F_z, M_x, M_y): it never disturbs them
        mz = np.array([mm[2] for mm in self.M_unit], float) * g
        _, sv, vt = np.linalg.svd(B)
        rank = int(np.sum(sv > 1e-9 * max(1.0, float(sv.max()))))
        N = vt[rank:].T
        d = N @ (N.T @ mz) if N.size else np.zeros(len(g))
        gain = float(mz @ d)
        if not gain > 1e-9 * max(1.0, float(np.abs(mz).max()) ** 2):
            return P, None, None
        return P, (d / gain).tolist(), mz.tolist()   # thrust change per N m of extra yaw torque

    def command(self, t: float, s, wing_lift: float, wing_torque: float, dt: float):
        """Per-motor thrusts (N) for state ``s`` at time ``t``; updates the integrator by ``dt``."""
        qw, qx, qy, qz = s[6], s[7], s[8], s[9]
        r02 = 2 * (qx * qz + qw * qy)
        r12 = 2 * (qy * qz - qw * qx)
        r22 = 1 - 2 * (qx * qx + qy * qy)
        r20 = 2 * (qx * qz - qw * qy)
        r21 = 2 * (qy * qz + qw * qx)
        u, v, w = s[3], s[4], s[5]
        vz = r20 * u + r21 * v + r22 * w
        e = self.z_ref - s[2]
        sr = smoothstep(t / self.t_ramp) if self.t_ramp > 0 else 1.0
        self.integral += e * dt
        Fv = self.m * self.g + sr * (self.kp * e - self.kd * vz + self.ki * self.integral)
        ct = r22 if r22 > 0.5 else 0.5
        Fz = Fv / ct - wing_lift
        # reduced attitude: e_w = b3 x e3 = (r12, -r02, 0); body error = R^T e_w
        ex_w, ey_w = r12, -r02
        r00 = 1 - 2 * (qy * qy + qz * qz)
        r10 = 2 * (qx * qy + qw * qz)
        r01 = 2 * (qx * qy - qw * qz)
        r11 = 1 - 2 * (qx * qx + qz * qz)
        if self.pos_on:
            # position loop: the thrust axis to steer to, d ~ (a_x, a_y, g) (module docstring)
            vx = r00 * u + r01 * v + r02 * w
            vy = r10 * u + r11 * v + r12 * w
            ax = sr * (self.kp_pos * (self.x_ref - s[0]) - self.kd_pos * vx)
            ay = sr * (self.kp_pos * (self.y_ref - s[1]) - self.kd_pos * vy)
            ah = math.sqrt(ax * ax + ay * ay)
            if ah > self.a_max:
                ax *= self.a_max / ah
                ay *= self.a_max / ah
            nrm = math.sqrt(ax * ax + ay * ay + self.g * self.g)
            dx, dy, dz = ax / nrm, ay / nrm, self.g / nrm
            ex_w, ey_w, ez_w = r12 * dz - r22 * dy, r22 * dx - r02 * dz, r02 * dy - r12 * dx
            ebx = r00 * ex_w + r10 * ey_w + r20 * ez_w
            eby = r01 * ex_w + r11 * ey_w + r21 * ez_w
        else:
            ebx = r00 * ex_w + r10 * ey_w
            eby = r01 * ex_w + r11 * ey_w
        Mx = self.kp_att * ebx - self.kd_att * s[10]
        My = self.kp_att * eby - self.kd_att * s[11]
        n = self.n
        f = [self.P[i][0] * Fz + self.P[i][1] * Mx + self.P[i][2] * My for i in range(n)]
        if self.yaw_dir is not None:
            want = -wing_torque + self.kp_spin * (self.spin_ref - s[12])
            have = sum(self.mz_unit[i] * f[i] for i in range(n))
            c = want - have
            # the largest part of c that keeps every motor inside its limits (yaw has the lowest priority)
            for i in range(n):
                delta = c * self.yaw_dir[i]
                if delta > 0:
                    lim = self.fmax[i] - f[i]
                elif delta < 0:
                    lim = f[i] - self.fmin[i]
                else:
                    continue
                if abs(delta) > lim:
                    c *= max(lim, 0.0) / abs(delta)
            f = [f[i] + c * self.yaw_dir[i] for i in range(n)]
        sat = False
        for i in range(n):
            if f[i] < self.fmin[i]:
                f[i] = self.fmin[i]; sat = True
            elif f[i] > self.fmax[i]:
                f[i] = self.fmax[i]; sat = True
        if sat:
            self.saturated += 1
        return f

    def motor_loads(self, f):
        """Body force, moment and the z-moment parts (canted thrust, reaction) for thrusts f."""
        Fx = Fy = Fz = Mx = My = Mz = mzc = mzr = 0.0
        for i, fi in enumerate(f):
            a, b = self.F_unit[i], self.M_unit[i]
            Fx += fi * a[0]; Fy += fi * a[1]; Fz += fi * a[2]
            Mx += fi * b[0]; My += fi * b[1]; Mz += fi * b[2]
            mzc += fi * self.mz_cant[i]; mzr += fi * self.mz_react[i]
        return (Fx, Fy, Fz, Mx, My, Mz), mzc, mzr
