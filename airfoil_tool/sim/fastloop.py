"""The compiled simulation loop: the RK4 rigid body, the controller and the wing-load table of
:mod:`airfoil_tool.sim.run` in one numba kernel (the ``compiled`` engine of
:func:`~airfoil_tool.sim.run.simulate`).

It is a line-by-line transcription of the pure-Python reference (:meth:`RigidBody.deriv`,
:meth:`RigidBody.step`, :meth:`Controller.command`, :meth:`Controller.motor_loads`,
:meth:`WingLoadTable.__call__` and the step loop of ``run._integrate_python``) with the same
operations in the same order, so both engines agree to rounding (the tests hold them to 1e-9
relative on 30 s runs). The parameters come from the same :class:`Controller`,
:class:`RigidBody` and :class:`WingLoadTable` objects the reference uses.

The table stays lazily filled: the kernel reads the dense ``coef``/``filled`` arrays of
:class:`~airfoil_tool.sim.aero.WingLoadTable`; when a step needs a cell that is not filled it
returns (state, controller integral and counters untouched since the start of that step) with
the cell's index. The caller then runs the kernel in look-ahead mode from the same state: the
same loop, nothing recorded, unfilled cells answered by a provisional value (the filled cell it
read last, scaled like a rotor load with ``omega^2``) and collected until those values come from
too far or nothing new turns up. All of them are filled in one batched solve and the real run
resumes at the start of the step it left, so the step is re-done exactly; the look-ahead only
decides which nodes are solved together, and a node's value does not depend on that
(:class:`~airfoil_tool.sim.aero.WingLoadTable`).

numba is an optional dependency (the ``fast`` extra;
:func:`airfoil_tool.sim.run.compiled_available` says whether it is importable, without importing
it). The JIT cache is kept on disk (:func:`airfoil_tool.jit.njit`), so only the first run after
an install or a change of this file compiles (about 5 s); later processes load it. Importing this
module starts numba (:func:`airfoil_tool.jit.setup`: about 0.45 s to import it and 0.35 s to set
its CPU target up, here).

The history columns are :data:`airfoil_tool.sim.run.HISTORY_COLUMNS`, in the order
:func:`_record` writes them.
"""

from __future__ import annotations

import math

import numpy as np

from airfoil_tool.jit import njit, setup

#: kernel return status
DONE, MISS, LOOKAHEAD_FULL = 0, 1, 2
#: columns of a record row (:func:`_record`)
N_RECORD = 19
_DEG_PER_RAD_DIV = math.pi / 180.0   # math.degrees(x) is x / (pi / 180)
#: look-ahead search radius (cells) for a filled cell to scale a provisional value from
_NEAR = 12
#: a look-ahead ends where its provisional values come from a cell farther than this (cells),
#: or after this many steps without a new unfilled cell
_REACH = 8
_IDLE = 500

_jit = njit()
setup()


@_jit
def _deriv(s, Fx, Fy, Fz, Mx, My, Mz, body, out):
    """RigidBody.deriv: ``body`` = (m, g, I[9], Iinv[9]) row-major."""
    u, v, w = s[3], s[4], s[5]
    qw, qx, qy, qz, p, q, r = s[6], s[7], s[8], s[9], s[10], s[11], s[12]
    m = body[0]
    g = body[1]
    r00 = 1 - 2 * (qy * qy + qz * qz); r01 = 2 * (qx * qy - qw * qz); r02 = 2 * (qx * qz + qw * qy)
    r10 = 2 * (qx * qy + qw * qz); r11 = 1 - 2 * (qx * qx + qz * qz); r12 = 2 * (qy * qz - qw * qx)
    r20 = 2 * (qx * qz - qw * qy); r21 = 2 * (qy * qz + qw * qx); r22 = 1 - 2 * (qx * qx + qy * qy)
    du = Fx / m - g * r20 - (q * w - r * v)
    dv = Fy / m - g * r21 - (r * u - p * w)
    dw = Fz / m - g * r22 - (p * v - q * u)
    dx = r00 * u + r01 * v + r02 * w
    dy = r10 * u + r11 * v + r12 * w
    dz = r20 * u + r21 * v + r22 * w
    dqw = 0.5 * (-qx * p - qy * q - qz * r)
    dqx = 0.5 * (qw * p + qy * r - qz * q)
    dqy = 0.5 * (qw * q + qz * p - qx * r)
    dqz = 0.5 * (qw * r + qx * q - qy * p)
    Lx = body[2] * p + body[3] * q + body[4] * r
    Ly = body[5] * p + body[6] * q + body[7] * r
    Lz = body[8] * p + body[9] * q + body[10] * r
    tx = Mx - (q * Lz - r * Ly)
    ty = My - (r * Lx - p * Lz)
    tz = Mz - (p * Ly - q * Lx)
    out[0] = dx; out[1] = dy; out[2] = dz; out[3] = du; out[4] = dv; out[5] = dw
    out[6] = dqw; out[7] = dqx; out[8] = dqy; out[9] = dqz
    out[10] = body[11] * tx + body[12] * ty + body[13] * tz
    out[11] = body[14] * tx + body[15] * ty + body[16] * tz
    out[12] = body[17] * tx + body[18] * ty + body[19] * tz


@_jit
def _cell_value(coef, a, b, jv, x, y, out):
    """Cell ``(a, b - jv)`` at its point nearest (x, y), L and Q scaled by (x / x0)^2 and v_i by
    x / x0 (x0 that point's omega / d_omega): a rotor's loads at one inflow ratio."""
    tx = min(max(x - a, 0.0), 1.0)
    ty = min(max(y - (b - jv), 0.0), 1.0)
    txy = tx * ty
    c = coef[a, b]
    L = c[0] + c[1] * tx + c[2] * ty + c[3] * txy
    Q = c[4] + c[5] * tx + c[6] * ty + c[7] * txy
    vi = c[8] + c[9] * tx + c[10] * ty + c[11] * txy
    x0 = a + tx
    if x0 > 0.0:
        k = x / x0
        out[0] = L * k * k
        out[1] = Q * k * k
        out[2] = vi * k
    else:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0


@_jit
def _provisional(coef, filled, i, j, x, y, jv, last, out):
    """Look-ahead value of an unfilled cell, scaled (:func:`_cell_value`) from the filled cell
    this look-ahead read last (``last[0]`` = flat index, -1 for none yet), else from the nearest
    filled cell within :data:`_NEAR` rings, else zero. ``last[1]`` is set to 1 when the cell
    scaled from is more than :data:`_REACH` cells away (the look-ahead stops there)."""
    nv = filled.shape[1]
    if last[0] >= 0:
        a = last[0] // nv
        b = last[0] - a * nv
        if abs(i - a) > _REACH or abs(j + jv - b) > _REACH:
            last[1] = 1   # too far from any filled cell to trust: the look-ahead ends here
        _cell_value(coef, a, b, jv, x, y, out)
        return
    nw = filled.shape[0]
    for d in range(1, _NEAR + 1):
        for di in range(-d, d + 1):
            for dj in range(-d, d + 1):
                if abs(di) != d and abs(dj) != d:
                    continue
                a = i + di
                b = j + dj + jv
                if a < 0 or a >= nw or b < 0 or b >= nv or not filled[a, b]:
                    continue
                _cell_value(coef, a, b, jv, x, y, out)
                return
    out[0] = 0.0
    out[1] = 0.0
    out[2] = 0.0


@_jit
def _table(omega, v_axial, tab, coef, filled, look, stamp, stamp_id, req, nreq, cnt, last, out):
    """WingLoadTable.__call__ into ``out`` = (L, Mz, v_i). Returns -1, or the flat index
    ``i * nv + (j + jv)`` of a missing cell (real run). In look-ahead mode a missing cell is
    appended to ``req`` (once per look-ahead, by ``stamp``) and answered provisionally
    (:func:`_provisional`); ``last[0]`` keeps the filled cell read last.
    ``cnt[0]`` counts clamped evaluations."""
    dw, dv = tab[0], tab[1]
    iw_max = int(tab[2])
    jv_max = int(tab[3])
    w = omega if omega >= 0.0 else -omega
    x = w / dw
    y = v_axial / dv
    i = int(x)
    if i >= iw_max:
        i = iw_max - 1
        x = float(iw_max)
        cnt[0] += 1
    j = int(math.floor(y))
    if j < -jv_max or j >= jv_max:
        j = -jv_max if j < -jv_max else jv_max - 1
        y = min(max(y, float(-jv_max)), float(jv_max))
        cnt[0] += 1
    jj = j + jv_max
    if not filled[i, jj]:
        if not look:
            return i * filled.shape[1] + jj
        if stamp[i, jj] != stamp_id:
            stamp[i, jj] = stamp_id
            if nreq[0] < req.shape[0]:
                req[nreq[0], 0] = i
                req[nreq[0], 1] = j
                nreq[0] += 1
        _provisional(coef, filled, i, j, x, y, jv_max, last, out)
        if omega >= 0.0:
            out[1] = -out[1]
        return -1
    if look:
        last[0] = i * filled.shape[1] + jj
    c = coef[i, jj]
    tx = x - i
    ty = y - j
    txy = tx * ty
    L = c[0] + c[1] * tx + c[2] * ty + c[3] * txy
    Q = c[4] + c[5] * tx + c[6] * ty + c[7] * txy
    vi = c[8] + c[9] * tx + c[10] * ty + c[11] * txy
    out[0] = L
    out[1] = -Q if omega >= 0.0 else Q
    out[2] = vi
    return -1


@_jit
def _smoothstep(x):
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


@_jit
def _command(t, s, wing_lift, wing_torque, dt, ctl, integ, P, ydir, mzu, fmin, fmax, f):
    """Controller.command into ``f``; ``integ[0]`` is the altitude integral (updated). Returns
    True when a thrust was clipped. ``ctl`` = (m, g, z_ref, kp, kd, ki, t_ramp, kp_att, kd_att,
    kp_spin, spin_ref, has_yaw, pos_on, kp_pos, kd_pos, a_max, x_ref, y_ref)."""
    qw, qx, qy, qz = s[6], s[7], s[8], s[9]
    r02 = 2 * (qx * qz + qw * qy)
    r12 = 2 * (qy * qz - qw * qx)
    r22 = 1 - 2 * (qx * qx + qy * qy)
    r20 = 2 * (qx * qz - qw * qy)
    r21 = 2 * (qy * qz + qw * qx)
    u, v, w = s[3], s[4], s[5]
    vz = r20 * u + r21 * v + r22 * w
    e = ctl[2] - s[2]
    sr = _smoothstep(t / ctl[6]) if ctl[6] > 0 else 1.0
    integ[0] += e * dt
    Fv = ctl[0] * ctl[1] + sr * (ctl[3] * e - ctl[4] * vz + ctl[5] * integ[0])
    ct = r22 if r22 > 0.5 else 0.5
    Fz = Fv / ct - wing_lift
    ex_w, ey_w = r12, -r02
    r00 = 1 - 2 * (qy * qy + qz * qz)
    r10 = 2 * (qx * qy + qw * qz)
    r01 = 2 * (qx * qy - qw * qz)
    r11 = 1 - 2 * (qx * qx + qz * qz)
    if ctl[12] != 0.0:
        vx = r00 * u + r01 * v + r02 * w
        vy = r10 * u + r11 * v + r12 * w
        ax = sr * (ctl[13] * (ctl[16] - s[0]) - ctl[14] * vx)
        ay = sr * (ctl[13] * (ctl[17] - s[1]) - ctl[14] * vy)
        ah = math.sqrt(ax * ax + ay * ay)
        if ah > ctl[15]:
            ax *= ctl[15] / ah
            ay *= ctl[15] / ah
        nrm = math.sqrt(ax * ax + ay * ay + ctl[1] * ctl[1])
        dx = ax / nrm
        dy = ay / nrm
        dz = ctl[1] / nrm
        ex_w = r12 * dz - r22 * dy
        ey_w = r22 * dx - r02 * dz
        ez_w = r02 * dy - r12 * dx
        ebx = r00 * ex_w + r10 * ey_w + r20 * ez_w
        eby = r01 * ex_w + r11 * ey_w + r21 * ez_w
    else:
        ebx = r00 * ex_w + r10 * ey_w
        eby = r01 * ex_w + r11 * ey_w
    Mx = ctl[7] * ebx - ctl[8] * s[10]
    My = ctl[7] * eby - ctl[8] * s[11]
    n = f.shape[0]
    for i in range(n):
        f[i] = P[i, 0] * Fz + P[i, 1] * Mx + P[i, 2] * My
    if ctl[11] != 0.0:
        want = -wing_torque + ctl[9] * (ctl[10] - s[12])
        have = 0.0
        for i in range(n):
            have += mzu[i] * f[i]
        c = want - have
        for i in range(n):
            delta = c * ydir[i]
            if delta > 0:
                lim = fmax[i] - f[i]
            elif delta < 0:
                lim = f[i] - fmin[i]
            else:
                continue
            if abs(delta) > lim:
                c *= max(lim, 0.0) / abs(delta)
        for i in range(n):
            f[i] = f[i] + c * ydir[i]
    sat = False
    for i in range(n):
        if f[i] < fmin[i]:
            f[i] = fmin[i]
            sat = True
        elif f[i] > fmax[i]:
            f[i] = fmax[i]
            sat = True
    return sat


@_jit
def _motor_loads(f, Fu, Mu, mzc_u, mzr_u, out):
    """Controller.motor_loads into ``out`` = (Fx, Fy, Fz, Mx, My, Mz, mz_canted, mz_reaction)."""
    Fx = 0.0; Fy = 0.0; Fz = 0.0; Mx = 0.0; My = 0.0; Mz = 0.0; mzc = 0.0; mzr = 0.0
    for i in range(f.shape[0]):
        fi = f[i]
        Fx += fi * Fu[i, 0]; Fy += fi * Fu[i, 1]; Fz += fi * Fu[i, 2]
        Mx += fi * Mu[i, 0]; My += fi * Mu[i, 1]; Mz += fi * Mu[i, 2]
        mzc += fi * mzc_u[i]; mzr += fi * mzr_u[i]
    out[0] = Fx; out[1] = Fy; out[2] = Fz; out[3] = Mx; out[4] = My; out[5] = Mz
    out[6] = mzc; out[7] = mzr


@_jit
def _effectiveness(at_s, fade_s, remaining, t):
    """airfoil_tool.sim.events.effectiveness of one motor loss at time ``t``."""
    if t < at_s:
        return 1.0
    if fade_s <= 0.0 or t >= at_s + fade_s:
        return remaining
    x = 10.0 * (t - at_s) / fade_s - 5.0
    lo = 1.0 / (1.0 + math.exp(5.0))
    S = (1.0 / (1.0 + math.exp(-x)) - lo) / (1.0 - 2.0 * lo)
    return remaining + (1.0 - remaining) * (1.0 - S)


@_jit
def _stage(held, hd, w, lag, out):
    """The motor loads at one RK4 stage: ``held + w hd`` with a lagging thrust, else ``held``."""
    if lag:
        for j in range(6):
            out[j] = held[j] + w * hd[j]
    else:
        for j in range(6):
            out[j] = held[j]


@_jit
def run_steps(k0, k_stop, n_steps, dt, rec_every, look, s, integ, counters, body, ctl, P, ydir,
              mzu, fmin, fmax, Fu, Mu, mzc_u, mzr_u, has_table, tab, coef, filled, stamp, stamp_id,
              req, nreq, rec, frec, lag, wts, nd, motor, buf, ep_t, ep_P, ep_y, ep_mzu, ep_yaw, zs_t,
              zs_z, loss, gust, t_event):
    """Steps ``k0 <= k < k_stop`` of the loop of ``run._integrate_python``.

    ``s`` (13), ``integ`` (1), ``counters`` (saturated steps, clamped evaluations), ``motor`` (the
    lagging thrusts, with ``lag``) and ``buf`` (``nd`` delayed commands) hold the state at the start
    of step ``k0`` and are advanced in place, one committed step at a time. ``wts``: the lag's
    weights at the four RK4 stages (:func:`airfoil_tool.sim.motors.lag_weights`). Events
    (:mod:`airfoil_tool.sim.events`): allocation epochs from ``ep_t`` (``ep_P``, ``ep_y``, ``ep_mzu``,
    ``ep_yaw`` replace ``P``, ``ydir``, ``mzu`` and the yaw flag), the altitude reference ``zs_z``
    from ``zs_t``, motor losses ``loss`` rows (motor index, at_s, fade_s, remaining), gust torques
    ``gust`` rows (at_s, duration_s, world torque); ``counters[2]`` counts the saturated steps from
    ``t_event`` on.
    Real run (``look`` False): records every ``rec_every`` steps into ``rec``/``frec`` and returns
    ``(DONE, k_stop, -1)`` or ``(MISS, k, cell)`` with the flat index of the missing cell and the
    state still that of the start of step ``k``. Look-ahead (``look`` True): works on the given
    arrays (pass copies), records nothing, collects missing cells in ``req``/``nreq`` and returns
    ``(LOOKAHEAD_FULL, k, -1)`` when ``req`` is full or the provisional values come from too far
    (:data:`_REACH`), and ``(DONE, k, -1)`` at ``k_stop`` or after :data:`_IDLE` steps without a
    new cell.
    """
    nm = fmin.shape[0]
    f = np.empty(nm)
    u = np.empty(nm)
    dif = np.empty(nm)
    held = np.empty(6)
    hd = np.zeros(6)
    m8 = np.empty(8)
    mrec = np.empty(8)
    st6 = np.empty(6)
    g = np.ones(nm)
    ug = np.empty(nm)
    fa = np.empty(nm)
    cl = ctl.copy()
    n_ep = ep_t.shape[0]
    n_zs = zs_t.shape[0]
    n_loss = loss.shape[0]
    n_gust = gust.shape[0]
    tabv = np.empty(3)
    cnt = np.zeros(1, dtype=np.int64)
    k1 = np.empty(13); k2 = np.empty(13); k3 = np.empty(13); k4 = np.empty(13)
    s2 = np.empty(13); s3 = np.empty(13); s4 = np.empty(13); o = np.empty(13)
    ig = np.empty(1)
    last = np.full(2, -1, dtype=np.int64)
    last[1] = 0
    n_seen = nreq[0]
    k_seen = k0
    for k in range(k0, k_stop):
        t = k * dt
        e = 0
        while e + 1 < n_ep and t >= ep_t[e + 1]:
            e += 1
        cl[11] = ep_yaw[e]
        zi = 0
        while zi + 1 < n_zs and t >= zs_t[zi + 1]:
            zi += 1
        cl[16] = zs_z[zi, 0]
        cl[17] = zs_z[zi, 1]
        cl[2] = zs_z[zi, 2]
        cnt[0] = counters[1]
        ig[0] = integ[0]
        if has_table:
            miss = _table(s[12], s[5], tab, coef, filled, look, stamp, stamp_id, req, nreq, cnt, last, tabv)
            if miss >= 0:
                return MISS, k, miss
            L = tabv[0]
            Mzw = tabv[1]
            vi = tabv[2]
        else:
            L = 0.0
            Mzw = 0.0
            vi = 0.0
        sat = _command(t, s, L, Mzw, dt, cl, ig, ep_P[e], ep_y[e], ep_mzu[e], fmin, fmax, f)
        if k == 0:
            for i in range(nm):
                motor[i] = f[i]
                for j in range(nd):
                    buf[j, i] = f[i]
        # the delayed command uc, what the motors deliver of it ucg, and the thrusts acting (fs)
        slot = k % nd if nd > 0 else 0
        uc = f
        if nd > 0:
            for i in range(nm):
                u[i] = buf[slot, i]
            uc = u
        ucg = uc
        if n_loss > 0:
            for i in range(nm):
                g[i] = 1.0
            for j in range(n_loss):
                mi = int(loss[j, 0])
                g[mi] *= _effectiveness(loss[j, 1], loss[j, 2], loss[j, 3], t)
            for i in range(nm):
                ug[i] = g[i] * uc[i]
            ucg = ug
        if lag:
            for i in range(nm):
                fa[i] = g[i] * motor[i] if n_loss > 0 else motor[i]
            fs = fa
            _motor_loads(fs, Fu, Mu, mzc_u, mzr_u, mrec)
            _motor_loads(ucg, Fu, Mu, mzc_u, mzr_u, m8)
            for j in range(6):
                held[j] = m8[j]
            for i in range(nm):
                dif[i] = fs[i] - ucg[i]
            _motor_loads(dif, Fu, Mu, mzc_u, mzr_u, m8)
            for j in range(6):
                hd[j] = m8[j]
        else:
            fs = ucg
            _motor_loads(fs, Fu, Mu, mzc_u, mzr_u, mrec)
            for j in range(6):
                held[j] = mrec[j]
        for j in range(n_gust):
            if gust[j, 0] <= t < gust[j, 0] + gust[j, 1]:
                qw, qx, qy, qz = s[6], s[7], s[8], s[9]
                R00 = 1 - 2 * (qy * qy + qz * qz); R01 = 2 * (qx * qy - qw * qz); R02 = 2 * (qx * qz + qw * qy)
                R10 = 2 * (qx * qy + qw * qz); R11 = 1 - 2 * (qx * qx + qz * qz); R12 = 2 * (qy * qz - qw * qx)
                R20 = 2 * (qx * qz - qw * qy); R21 = 2 * (qy * qz + qw * qx); R22 = 1 - 2 * (qx * qx + qy * qy)
                M0 = gust[j, 2]; M1 = gust[j, 3]; M2 = gust[j, 4]
                held[3] += R00 * M0 + R10 * M1 + R20 * M2
                held[4] += R01 * M0 + R11 * M1 + R21 * M2
                held[5] += R02 * M0 + R12 * M1 + R22 * M2
        if k == n_steps:
            if not look and k % rec_every == 0:
                _record(rec, frec, k // rec_every, t, s, L, Mzw, vi, fs, mrec, mrec[6], mrec[7])
            counters[0] += 1 if sat else 0
            counters[2] += 1 if (sat and t >= t_event) else 0
            counters[1] = cnt[0]
            integ[0] = ig[0]
            return DONE, k + 1, -1
        # RK4 (RigidBody.step) with the wing loads at every stage
        hs = held
        if lag:
            _stage(held, hd, wts[0], lag, st6)
            hs = st6
        if has_table:
            miss = _table(s[12], s[5], tab, coef, filled, look, stamp, stamp_id, req, nreq, cnt, last, tabv)
            if miss >= 0:
                return MISS, k, miss
            _deriv(s, hs[0], hs[1], hs[2] + tabv[0], hs[3], hs[4], hs[5] + tabv[1], body, k1)
        else:
            _deriv(s, hs[0], hs[1], hs[2], hs[3], hs[4], hs[5], body, k1)
        h2 = 0.5 * dt
        for a in range(13):
            s2[a] = s[a] + h2 * k1[a]
        hs = held
        if lag:
            _stage(held, hd, wts[1], lag, st6)
            hs = st6
        if has_table:
            miss = _table(s2[12], s2[5], tab, coef, filled, look, stamp, stamp_id, req, nreq, cnt, last, tabv)
            if miss >= 0:
                return MISS, k, miss
            _deriv(s2, hs[0], hs[1], hs[2] + tabv[0], hs[3], hs[4], hs[5] + tabv[1], body, k2)
        else:
            _deriv(s2, hs[0], hs[1], hs[2], hs[3], hs[4], hs[5], body, k2)
        for a in range(13):
            s3[a] = s[a] + h2 * k2[a]
        hs = held
        if lag:
            _stage(held, hd, wts[2], lag, st6)
            hs = st6
        if has_table:
            miss = _table(s3[12], s3[5], tab, coef, filled, look, stamp, stamp_id, req, nreq, cnt, last, tabv)
            if miss >= 0:
                return MISS, k, miss
            _deriv(s3, hs[0], hs[1], hs[2] + tabv[0], hs[3], hs[4], hs[5] + tabv[1], body, k3)
        else:
            _deriv(s3, hs[0], hs[1], hs[2], hs[3], hs[4], hs[5], body, k3)
        for a in range(13):
            s4[a] = s[a] + dt * k3[a]
        hs = held
        if lag:
            _stage(held, hd, wts[3], lag, st6)
            hs = st6
        if has_table:
            miss = _table(s4[12], s4[5], tab, coef, filled, look, stamp, stamp_id, req, nreq, cnt, last, tabv)
            if miss >= 0:
                return MISS, k, miss
            _deriv(s4, hs[0], hs[1], hs[2] + tabv[0], hs[3], hs[4], hs[5] + tabv[1], body, k4)
        else:
            _deriv(s4, hs[0], hs[1], hs[2], hs[3], hs[4], hs[5], body, k4)
        h6 = dt / 6.0
        for a in range(13):
            o[a] = s[a] + h6 * (k1[a] + 2.0 * (k2[a] + k3[a]) + k4[a])
        nq = math.sqrt(o[6] ** 2 + o[7] ** 2 + o[8] ** 2 + o[9] ** 2)
        o[6] /= nq; o[7] /= nq; o[8] /= nq; o[9] /= nq
        # the step is complete: record its start, then commit
        if not look and k % rec_every == 0:
            _record(rec, frec, k // rec_every, t, s, L, Mzw, vi, fs, mrec, mrec[6], mrec[7])
        for a in range(13):
            s[a] = o[a]
        if nd > 0:
            for i in range(nm):
                buf[slot, i] = f[i]
        if lag:
            for i in range(nm):
                motor[i] = uc[i] + (motor[i] - uc[i]) * wts[3]
        if s[2] < 0.0:
            s[2] = 0.0
            if s[5] < 0.0:
                s[5] = 0.0
        counters[0] += 1 if sat else 0
        counters[2] += 1 if (sat and t >= t_event) else 0
        counters[1] = cnt[0]
        integ[0] = ig[0]
        if look:
            if nreq[0] >= req.shape[0] or last[1] != 0:
                return LOOKAHEAD_FULL, k + 1, -1
            if nreq[0] > n_seen:
                n_seen = nreq[0]
                k_seen = k
            elif k - k_seen > _IDLE:  # in filled cells for a while: nothing more to collect
                return DONE, k + 1, -1
    return DONE, k_stop, -1


@_jit
def _record(rec, frec, row, t, s, L, Mzw, vi, f, m, mzc, mzr):
    qw, qx, qy, qz = s[6], s[7], s[8], s[9]
    r20 = 2 * (qx * qz - qw * qy)
    r21 = 2 * (qy * qz + qw * qx)
    r22 = 1 - 2 * (qx * qx + qy * qy)
    roll = math.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy)) / _DEG_PER_RAD_DIV
    pitch = math.asin(max(-1.0, min(1.0, 2 * (qw * qy - qz * qx)))) / _DEG_PER_RAD_DIV
    tot = 0.0
    for i in range(f.shape[0]):
        tot += f[i]
        frec[row, i] = f[i]
    r = rec[row]
    r[0] = t; r[1] = s[0]; r[2] = s[1]; r[3] = s[2]
    r[4] = r20 * s[3] + r21 * s[4] + r22 * s[5]
    r[5] = roll; r[6] = pitch
    r[7] = s[12]; r[8] = s[10]; r[9] = s[11]
    r[10] = L; r[11] = -Mzw; r[12] = vi
    r[13] = tot
    r[14] = r20 * m[0] + r21 * m[1] + r22 * m[2]
    r[15] = m[5]; r[16] = mzc; r[17] = mzr; r[18] = m[5] + Mzw


#: look-ahead: at most this many steps, and this many cells per batched fill
LOOKAHEAD_STEPS = 5000
LOOKAHEAD_CELLS = 96


def controller_arrays(ctl) -> tuple:
    """The kernel's view of a :class:`~airfoil_tool.sim.control.Controller`:
    ``(ctl, P, ydir, mzu, fmin, fmax, Fu, Mu, mzc_u, mzr_u)``."""
    n = ctl.n
    has_yaw = ctl.yaw_dir is not None
    c = np.array([ctl.m, ctl.g, ctl.z_ref, ctl.kp, ctl.kd, ctl.ki, ctl.t_ramp, ctl.kp_att,
                  ctl.kd_att, ctl.kp_spin, ctl.spin_ref if has_yaw else 0.0, 1.0 if has_yaw else 0.0,
                  1.0 if ctl.pos_on else 0.0, ctl.kp_pos, ctl.kd_pos, ctl.a_max, ctl.x_ref, ctl.y_ref],
                 dtype=float)
    return (c, np.array(ctl.P, dtype=float).reshape(n, 3),
            np.array(ctl.yaw_dir if has_yaw else [0.0] * n, dtype=float),
            np.array(ctl.mz_unit if has_yaw else [0.0] * n, dtype=float),
            np.array(ctl.fmin, dtype=float), np.array(ctl.fmax, dtype=float),
            np.array(ctl.F_unit, dtype=float).reshape(n, 3),
            np.array(ctl.M_unit, dtype=float).reshape(n, 3),
            np.array(ctl.mz_cant, dtype=float), np.array(ctl.mz_react, dtype=float))


def body_array(body) -> np.ndarray:
    """The kernel's view of a :class:`~airfoil_tool.sim.dynamics.RigidBody`: (m, g, I, Iinv)."""
    return np.array([body.m, body.g, *[x for row in body.I for x in row],
                     *[x for row in body.Iinv for x in row]], dtype=float)


def event_arrays(ctl, events, waypoints=()) -> tuple:
    """The kernel's view of ``events`` and ``waypoints`` for controller ``ctl``: ``(ep_t, ep_P, ep_y,
    ep_mzu, ep_yaw, zs_t, zs_z, loss, gust, t_event)`` (see :func:`run_steps`)."""
    from airfoil_tool.sim.events import allocation_epochs, first_time, gusts, losses, reference_schedule

    n = ctl.n
    eps = [(t0, ctl.allocation(g)) for t0, g in allocation_epochs(events, n)]
    ep_t = np.array([t0 for t0, _ in eps], dtype=float)
    ep_P = np.array([a[0] for _, a in eps], dtype=float).reshape(len(eps), n, 3)
    ep_y = np.array([a[1] if a[1] is not None else [0.0] * n for _, a in eps], dtype=float)
    ep_mzu = np.array([a[2] if a[2] is not None else [0.0] * n for _, a in eps], dtype=float)
    ep_yaw = np.array([1.0 if a[1] is not None else 0.0 for _, a in eps], dtype=float)
    zs = reference_schedule(events, waypoints, ctl.z_ref)
    zs_t = np.array([r[0] for r in zs], dtype=float)
    zs_z = np.array([r[1:] for r in zs], dtype=float).reshape(-1, 3)
    loss = np.array([[e.motor - 1, e.at_s, e.fade_s, e.remaining] for e in losses(events)],
                    dtype=float).reshape(-1, 4)
    gust = np.array([[e.at_s, e.duration_s, *e.torque_N_m] for e in gusts(events)],
                    dtype=float).reshape(-1, 5)
    t0 = first_time(events)
    return ep_t, ep_P, ep_y, ep_mzu, ep_yaw, zs_t, zs_z, loss, gust, math.inf if t0 is None else float(t0)


def integrate_compiled(vehicle, table, duration_s, dt, spin_rate, record_dt, progress, state0=None,
                       events=(), waypoints=()):
    """The compiled counterpart of ``run._integrate_python``: same arguments; returns
    ``(records, thrusts, info)``, one row per record instant: ``records`` has the columns of
    :data:`airfoil_tool.sim.run.HISTORY_COLUMNS` in order, ``thrusts`` one per motor."""
    from airfoil_tool.errors import AirfoilError
    from airfoil_tool.sim.control import Controller
    from airfoil_tool.sim.dynamics import RigidBody, initial_state
    from airfoil_tool.sim.motors import delay_steps, lag_weights

    body = body_array(RigidBody(vehicle.mass_kg, vehicle.inertia_kg_m2, vehicle.gravity_m_s2))
    ctl = Controller(vehicle, spin_rate)
    carr = controller_arrays(ctl)
    s = np.array(state0 if state0 is not None
                 else initial_state(vehicle.initial_altitude_m, vehicle.initial_yaw_rate_rad_s), dtype=float)
    n_steps = int(round(duration_s / dt))
    rec_every = max(1, int(round(record_dt / dt)))
    nm = ctl.n
    rec = np.zeros((n_steps // rec_every + 1, N_RECORD))
    frec = np.zeros((rec.shape[0], nm))
    integ = np.zeros(1)
    counters = np.zeros(3, dtype=np.int64)
    has_table = table is not None
    if has_table:
        tab = np.array([table.dw, table.dv, table.iw_max, table.jv_max], dtype=float)
        coef, filled = table.coef, table.filled
        stamp = np.zeros(filled.shape, dtype=np.int64)
        counters[1] = table.clamped
    else:
        tab = np.zeros(4)
        coef, filled = np.zeros((1, 1, 12)), np.ones((1, 1), dtype=bool)
        stamp = np.zeros((1, 1), dtype=np.int64)
    req = np.zeros((LOOKAHEAD_CELLS, 2), dtype=np.int64)
    nreq = np.zeros(1, dtype=np.int64)
    stamp_id = 0
    tau = vehicle.control.motor_time_constant_s
    nd = delay_steps(vehicle.control.control_delay_s, dt)
    wts = np.array(lag_weights(tau, dt), dtype=float)
    motor = np.zeros(nm)
    buf = np.zeros((max(nd, 1), nm))
    ctl.pos_on = bool(waypoints)
    carr = controller_arrays(ctl)
    ev = event_arrays(ctl, events, waypoints)

    def run(k0, k_stop, look, s_, integ_, counters_, motor_, buf_):
        return run_steps(k0, k_stop, n_steps, dt, rec_every, look, s_, integ_, counters_, body,
                         *carr, has_table, tab, coef, filled, stamp, stamp_id, req, nreq, rec, frec,
                         tau > 0, wts, nd, motor_, buf_, *ev)

    k = 0
    while k <= n_steps:
        k_stop = n_steps + 1 if progress is None else min(n_steps + 1, (k // 1000 + 1) * 1000)
        status, k_new, cell = run(k, k_stop, False, s, integ, counters, motor, buf)
        if status == MISS:
            i, jj = divmod(int(cell), filled.shape[1])
            j = jj - table.jv_max
            if not filled[max(i - _NEAR, 0):i + _NEAR + 1,
                          max(jj - _NEAR, 0):jj + _NEAR + 1].any():
                table.fill([(i, j)])  # nothing near to scale a provisional value from
            stamp_id += 1
            nreq[0] = 0
            run(k_new, min(n_steps + 1, k_new + LOOKAHEAD_STEPS), True, s.copy(), integ.copy(),
                counters.copy(), motor.copy(), buf.copy())
            ahead = [(int(a), int(b)) for a, b in req[:nreq[0]]]
            try:
                table.fill([(i, j)] + ahead)
            except AirfoilError:  # a look-ahead node the solver refuses: fill what the run needs
                table.fill([(i, j)])
            k = k_new
            continue
        if progress is not None and k_new <= n_steps and k_new % 1000 == 0:
            progress(k_new)
        k = k_new
    if has_table:
        table.clamped = int(counters[1])
    info = {"steps": n_steps, "saturated_steps": int(counters[0]), "final_state": s.tolist(),
            "saturated_after_event_steps": int(counters[2])}
    return rec, frec, info


def warm() -> None:
    """Load (or compile, the first time on this machine) the kernel in this process, with the
    argument types :func:`integrate_compiled` uses, so that later runs and forked workers start
    at once."""
    f, i = np.zeros(1), np.zeros(1, dtype=np.int64)
    m2 = np.zeros((1, 3))
    run_steps(0, 0, 0, 1e-3, 1, False, np.zeros(13), f.copy(), np.zeros(3, dtype=np.int64),
              np.zeros(20), np.zeros(18), m2, f, f, f, f, m2, m2, f, f, False, np.zeros(4),
              np.zeros((1, 1, 12)), np.ones((1, 1), dtype=bool), np.zeros((1, 1), dtype=np.int64), 0,
              np.zeros((1, 2), dtype=np.int64), i, np.zeros((1, N_RECORD)), np.zeros((1, 1)),
              False, np.zeros(4), 0, f.copy(), np.zeros((1, 1)), np.full(1, -np.inf), np.zeros((1, 1, 3)),
              m2[:, :1].copy(), m2[:, :1].copy(), f.copy(), np.full(1, -np.inf), np.zeros((1, 3)),
              np.zeros((0, 4)), np.zeros((0, 5)), np.inf)
