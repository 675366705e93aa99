"""Stability of the spinning equilibrium (``airfoil stability``): the closed loop linearized about
the trim, by two independent routes.

**Analytic route** (:func:`attitude_matrix`). Near the trim the body spins at ``Omega`` about its z
axis, level. With the world vertical seen in the body frame ``n = R^T e3`` (``n = (0, 0, 1)`` at the
trim; ``n' = -omega x n``) and the body rates ``p, q``, the tilt dynamics are, to first order
(paper Sec. "Problem Premise", Euler's equations)::

    n_x' = Omega n_y - q                 n_y' = p - Omega n_x
    Ixx p' = M_x - (Izz - Iyy) Omega q   Iyy q' = M_y + (Izz - Ixx) Omega p

(``a = (Izz - Ixx)/Ixx`` is the gyroscopic coupling). The reduced-attitude controller commands
``M_x = -KP n_y - KD p``, ``M_y = KP n_x - KD q`` (its error ``e_z x n``; :mod:`airfoil_tool.sim.control`).
The moments pass through the motors: one controller sample of delay ``T_d`` (first-order Pade,
``(1 - s T_d/2)/(1 + s T_d/2)``) and a first-order motor lag ``tau_m``; each adds two states. Wing
damping of the roll and pitch rates would add ``-D p``, ``-D q``: the toolkit's wing models are
axisymmetric and quasi-steady (their loads depend on the spin rate and the climb speed only), so ``D = 0``.

**Numerical route** (:func:`simulator_jacobian`). The simulator's own right-hand side, the rigid body
(:meth:`airfoil_tool.sim.dynamics.RigidBody.deriv`), the controller
(:meth:`airfoil_tool.sim.control.Controller.command` and its allocation) and the wing loads
(:meth:`airfoil_tool.sim.aero.WingModel.solve`), is differentiated by central finite differences at
the trim, on the states that are constant there (body velocity, altitude, tilt, body rates, and the
delay and lag states of every motor's thrust); the tilt's rate comes from the quaternion derivative
the rigid body returns. Its spectrum holds the attitude modes and the vertical, spin and in-plane
translation modes; the attitude ones must equal the analytic eigenvalues.

The spin limit is the lowest spin rate at which the largest real part of the attitude eigenvalues
crosses zero (:func:`spin_sweep`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airfoil_tool.errors import InputError


@dataclass(frozen=True)
class AttitudeLoop:
    """The parameters of the linear attitude loop (SI): inertias, controller gains, the motor lag
    ``tau_m_s`` and control delay ``delay_s`` (0 = none), wing rate damping ``damping_Nm_s``."""

    Ixx: float
    Iyy: float
    Izz: float
    kp_Nm_rad: float
    kd_Nm_s_rad: float
    tau_m_s: float = 0.0
    delay_s: float = 0.0
    damping_Nm_s: float = 0.0

    def __post_init__(self):
        for f in ("tau_m_s", "delay_s", "damping_Nm_s"):
            v = getattr(self, f)
            if not (math.isfinite(v) and v >= 0):
                raise InputError(f"{v!r} must be a finite number >= 0", field=f)

    @classmethod
    def of(cls, vehicle, *, tau_m_s: float | None = None, delay_s: float | None = None) -> "AttitudeLoop":
        """The loop of ``vehicle`` with its controller's gains (and its motor lag and delay unless given)."""
        from airfoil_tool.sim.control import Controller

        c = Controller(vehicle)
        I = vehicle.inertia_kg_m2
        if any(abs(I[i][j]) > 1e-12 for i in range(3) for j in range(3) if i != j):
            raise InputError("the analytic attitude model needs principal body axes (a diagonal inertia)",
                             field="inertia_kg_m2")
        return cls(I[0][0], I[1][1], I[2][2], c.kp_att, c.kd_att,
                   vehicle.control.motor_time_constant_s if tau_m_s is None else tau_m_s,
                   vehicle.control.control_delay_s if delay_s is None else delay_s)

    @property
    def n_states(self) -> int:
        return 4 + 2 * (self.tau_m_s > 0) + 2 * (self.delay_s > 0)


def attitude_matrix(loop: AttitudeLoop, omega_rad_s: float) -> np.ndarray:
    """The analytic state matrix; states ``(p, q, n_x, n_y[, d_x, d_y][, m_x, m_y])`` (``d``: Pade
    delay states of the commanded moments, ``m``: the lagged moments acting on the body)."""
    W = float(omega_rad_s)
    L = loop
    n = L.n_states
    A = np.zeros((n, n))
    P, Q, NX, NY = 0, 1, 2, 3
    A[NX, NY], A[NX, Q] = W, -1.0
    A[NY, P], A[NY, NX] = 1.0, -W
    A[P, Q] = -(L.Izz - L.Iyy) * W / L.Ixx
    A[Q, P] = (L.Izz - L.Ixx) * W / L.Iyy
    A[P, P] -= L.damping_Nm_s / L.Ixx
    A[Q, Q] -= L.damping_Nm_s / L.Iyy
    # commanded moments, as rows over the states: M_x = -KP n_y - KD p, M_y = KP n_x - KD q
    cmd = np.zeros((2, n))
    cmd[0, NY], cmd[0, P] = -L.kp_Nm_rad, -L.kd_Nm_s_rad
    cmd[1, NX], cmd[1, Q] = L.kp_Nm_rad, -L.kd_Nm_s_rad
    k = 4
    out = cmd                                    # what reaches the next stage
    if L.delay_s > 0:                            # y = 2 d - u,  d' = (2/T)(u - d)
        d = np.zeros((2, n))
        d[0, k], d[1, k + 1] = 1.0, 1.0
        A[k:k + 2] += (2.0 / L.delay_s) * (cmd - d)
        out = 2.0 * d - cmd
        k += 2
    if L.tau_m_s > 0:                            # m' = (u - m) / tau
        m = np.zeros((2, n))
        m[0, k], m[1, k + 1] = 1.0, 1.0
        A[k:k + 2] += (out - m) / L.tau_m_s
        out = m
    A[P] += out[0] / L.Ixx
    A[Q] += out[1] / L.Iyy
    return A


@dataclass(frozen=True)
class Mode:
    """One eigenvalue ``re + i im`` [1/s]: frequency ``|im|/(2 pi)`` [Hz], damping ratio ``-re/|lambda|``."""

    re: float
    im: float

    @property
    def freq_hz(self) -> float:
        return abs(self.im) / (2 * math.pi)

    @property
    def damping(self) -> float:
        a = math.hypot(self.re, self.im)
        return -self.re / a if a > 0 else float("nan")

    def to_dict(self) -> dict:
        return {"re_1_s": self.re, "im_rad_s": self.im, "freq_hz": self.freq_hz, "damping": self.damping}


def modes(A: np.ndarray) -> list[Mode]:
    """Eigenvalues of ``A`` as modes, sorted by real part, largest first."""
    ev = np.linalg.eigvals(A)
    return [Mode(float(e.real), float(e.imag)) for e in sorted(ev, key=lambda z: (-z.real, -z.imag))]


# --------------------------------------------------------------------- the numerical route

def _quat_from_tilt(nx: float, ny: float) -> tuple[float, float, float, float]:
    """Unit quaternion (yaw 0) whose world vertical in the body frame is (nx, ny, n_z)."""
    th = -math.asin(max(-1.0, min(1.0, nx)))
    ph = math.asin(max(-1.0, min(1.0, ny / math.cos(th))))
    cr, sr = math.cos(ph / 2), math.sin(ph / 2)
    cp, sp = math.cos(th / 2), math.sin(th / 2)
    return (cr * cp, sr * cp, cr * sp, -sr * sp)


def _tilt(q) -> tuple[float, float]:
    qw, qx, qy, qz = q
    return 2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx)


STATE_NAMES = ("u", "v", "w", "z", "n_x", "n_y", "p", "q", "r")


def simulator_rhs(vehicle, wing_model, omega_rad_s: float, loop: AttitudeLoop):
    """``(f, x0, names)``: the simulator's closed-loop right-hand side on the states constant at the
    trim (see the module docstring), and the trim state ``x0``."""
    from airfoil_tool.sim.control import Controller
    from airfoil_tool.sim.dynamics import RigidBody

    body = RigidBody(vehicle.mass_kg, vehicle.inertia_kg_m2, vehicle.gravity_m_s2)
    ctl = Controller(vehicle)
    nm = len(vehicle.motors)
    z_ref = vehicle.control.target_altitude_m
    lag, delay = loop.tau_m_s > 0, loop.delay_s > 0

    def wing(r, vz):
        if wing_model is None:
            return 0.0, 0.0
        e = wing_model.solve(abs(r), vz)
        return float(e.lift_N), float(-math.copysign(e.torque_Nm, r))

    def unpack(x):
        k = 9
        d = x[k:k + nm] if delay else None
        k += nm if delay else 0
        m = x[k:k + nm] if lag else None
        return d, m

    def f(x):
        u, v, w, z, nx, ny, p, q, r = x[:9]
        qw, qx, qy, qz = _quat_from_tilt(nx, ny)
        s = [0.0, 0.0, z, u, v, w, qw, qx, qy, qz, p, q, r]
        r20, r21 = 2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx)
        r22 = 1 - 2 * (qx * qx + qy * qy)
        vz = r20 * u + r21 * v + r22 * w
        L, Mz = wing(r, vz)
        cmd = np.array(ctl.command(1e9, s, L, Mz, 0.0))
        d, m = unpack(x)
        out, dd, dm = cmd, None, None
        if delay:
            dd = (2.0 / loop.delay_s) * (cmd - d)
            out = 2.0 * d - cmd
        if lag:
            dm = (out - m) / loop.tau_m_s
            out = m
        loads, _, _ = ctl.motor_loads(list(out))
        loads = (loads[0], loads[1], loads[2] + L, loads[3], loads[4], loads[5] + Mz)
        ds = body.deriv(s, loads)
        dq = ds[6:10]
        h = 1e-7
        qa = np.array([qw, qx, qy, qz]) + h * np.array(dq)
        qb = np.array([qw, qx, qy, qz]) - h * np.array(dq)
        na, nb = _tilt(qa / np.linalg.norm(qa)), _tilt(qb / np.linalg.norm(qb))
        dn = ((na[0] - nb[0]) / (2 * h), (na[1] - nb[1]) / (2 * h))
        parts = [np.array([ds[3], ds[4], ds[5], ds[2], dn[0], dn[1], ds[10], ds[11], ds[12]])]
        if delay:
            parts.append(dd)
        if lag:
            parts.append(dm)
        return np.concatenate(parts)

    # the trim: level, still, at the target altitude, spinning at omega; thrusts of the level command
    x0 = np.array([0.0, 0.0, 0.0, z_ref, 0.0, 0.0, 0.0, 0.0, float(omega_rad_s)])
    L0, Mz0 = wing(omega_rad_s, 0.0)
    f0 = np.array(ctl.command(1e9, [0, 0, z_ref, 0, 0, 0, 1, 0, 0, 0, 0, 0, omega_rad_s], L0, Mz0, 0.0))
    extra = ([f0] if delay else []) + ([f0] if lag else [])
    names = list(STATE_NAMES) + ([f"d_{i + 1}" for i in range(nm)] if delay else []) \
        + ([f"f_{i + 1}" for i in range(nm)] if lag else [])
    return f, np.concatenate([x0] + extra), names


def simulator_jacobian(vehicle, wing_model, omega_rad_s: float, loop: AttitudeLoop,
                       eps: float = 1e-6) -> tuple[np.ndarray, list[str]]:
    """Central-difference Jacobian of :func:`simulator_rhs` at the trim state."""
    f, x0, names = simulator_rhs(vehicle, wing_model, omega_rad_s, loop)
    n = x0.size
    J = np.empty((n, n))
    for j in range(n):
        h = eps * max(1.0, abs(x0[j]))
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (f(xp) - f(xm)) / (2 * h)
    return J, names


def match_modes(analytic: list[Mode], full: list[Mode]) -> list[tuple[Mode, Mode]]:
    """Each analytic mode paired with the nearest mode of the full spectrum (each used once)."""
    pool = list(full)
    out = []
    for a in analytic:
        k = min(range(len(pool)), key=lambda i: abs(complex(pool[i].re, pool[i].im) - complex(a.re, a.im)))
        out.append((a, pool.pop(k)))
    return out


# -------------------------------------------------------------------------- sweeps, limit

@dataclass(frozen=True)
class SpinPoint:
    """The attitude loop at one spin rate."""

    omega_rad_s: float
    modes: tuple[Mode, ...]

    @property
    def max_re_1_s(self) -> float:
        return max(m.re for m in self.modes)

    @property
    def min_damping(self) -> float:
        return min(m.damping for m in self.modes if abs(m.im) > 1e-9 or m.re != 0)

    @property
    def nutation_hz(self) -> float:
        """Frequency of the fastest oscillatory attitude mode (the nutation), Hz."""
        osc = [m.freq_hz for m in self.modes if abs(m.im) > 1e-9]
        return max(osc) if osc else float("nan")

    @property
    def stable(self) -> bool:
        return self.max_re_1_s < 0

    def to_dict(self) -> dict:
        return {"omega_rad_s": self.omega_rad_s, "max_re_1_s": self.max_re_1_s,
                "min_damping": self.min_damping, "nutation_hz": self.nutation_hz, "stable": self.stable,
                "modes": [m.to_dict() for m in self.modes]}


def spin_sweep(loop: AttitudeLoop, omegas) -> list[SpinPoint]:
    """The analytic attitude modes at each spin rate (the loop does not depend on the cant)."""
    return [SpinPoint(float(w), tuple(modes(attitude_matrix(loop, w)))) for w in omegas]


def spin_limit(loop: AttitudeLoop, omega_max_rad_s: float = 100.0) -> float:
    """The lowest spin rate [rad/s] at which the attitude loop loses stability (``inf`` when it is
    stable up to ``omega_max_rad_s``): a scan, then bisection on the largest real part."""
    def g(w):
        return max(m.re for m in modes(attitude_matrix(loop, w)))

    ws = np.linspace(0.0, omega_max_rad_s, 401)
    vals = [g(w) for w in ws]
    for a, b, ga, gb in zip(ws[:-1], ws[1:], vals[:-1], vals[1:]):
        if ga < 0 <= gb:
            for _ in range(60):
                mid = 0.5 * (a + b)
                if g(mid) < 0:
                    a = mid
                else:
                    b = mid
            return 0.5 * (a + b)
    return 0.0 if vals[0] >= 0 else float("inf")


@dataclass(frozen=True)
class StabilityReport:
    """The loop at the trim of one vehicle: both routes' attitude modes, the full spectrum and the
    spin limit of the attitude loop."""

    vehicle: str
    aero: str
    omega_rad_s: float
    loop: AttitudeLoop
    analytic: tuple[Mode, ...]
    numerical: tuple[Mode, ...]        # the full simulator spectrum
    paired: tuple[tuple[Mode, Mode], ...]
    spin_limit_rad_s: float
    trim_ok: bool
    trim_reason: str

    @property
    def max_route_difference(self) -> float:
        """Largest difference between paired eigenvalues: relative where |lambda| > 0.1 1/s, else absolute."""
        out = 0.0
        for a, b in self.paired:
            za, zb = complex(a.re, a.im), complex(b.re, b.im)
            out = max(out, abs(za - zb) / abs(za) if abs(za) > 0.1 else abs(za - zb))
        return out

    @property
    def stable(self) -> bool:
        return all(m.re < 0 for m in self.analytic)

    def to_dict(self) -> dict:
        p = SpinPoint(self.omega_rad_s, self.analytic)
        return {"vehicle": self.vehicle, "aero": self.aero, "omega_rad_s": self.omega_rad_s,
                "trim_ok": self.trim_ok, "trim_reason": self.trim_reason,
                "motor_time_constant_s": self.loop.tau_m_s, "control_delay_s": self.loop.delay_s,
                "gyroscopic_coupling": (self.loop.Izz - self.loop.Ixx) / self.loop.Ixx,
                "stable": self.stable, "max_re_1_s": p.max_re_1_s, "min_damping": p.min_damping,
                "nutation_hz": p.nutation_hz, "spin_limit_rad_s": self.spin_limit_rad_s,
                "route_difference": self.max_route_difference,
                "modes": [dict(a.to_dict(), numerical_re_1_s=b.re, numerical_im_rad_s=b.im)
                          for a, b in self.paired],
                "other_modes": [m.to_dict() for m in self.numerical
                                if all(m is not b for _, b in self.paired)]}


def analyse(vehicle, wing_model, *, tau_m_s: float | None = None, delay_s: float | None = None,
            omega_rad_s: float | None = None) -> StabilityReport:
    """Trim ``vehicle`` (or take ``omega_rad_s``), linearize both ways, pair the modes, find the spin limit."""
    from airfoil_tool.trim import trim

    loop = AttitudeLoop.of(vehicle, tau_m_s=tau_m_s, delay_s=delay_s)
    ok, reason = True, ""
    if omega_rad_s is None:
        t = trim(vehicle, wing_model)
        ok, reason, omega_rad_s = t.ok, t.reason, t.omega_rad_s
        if not math.isfinite(omega_rad_s):
            raise InputError(f"no trim to linearize about: {t.reason}", field="vehicle")
    an = modes(attitude_matrix(loop, omega_rad_s))
    J, _ = simulator_jacobian(vehicle, wing_model, omega_rad_s, loop)
    full = modes(J)
    return StabilityReport(vehicle.name, wing_model.model if wing_model is not None else "none",
                           float(omega_rad_s), loop, tuple(an), tuple(full), tuple(match_modes(an, full)),
                           spin_limit(loop), ok, reason)
